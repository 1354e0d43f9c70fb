#include "soak/sampled_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace toptraj::soak {
namespace {

constexpr int kGoldenSectionSteps = 90;  // shrinks the bracket by 0.618^90 ~ 1e-19: to rounding
// A missed passage is searched again with up to this many times the samples per piece.
constexpr int kPassageResamplingFactor = 64;

/// The `order`-th derivative of joint `joint` of a piece at local time tau (Horner on the differentiated
/// coefficients k (k-1) ... c_k).
double piece_derivative(const PieceCoefficients& coefficients, int joint, int order, double tau) {
  double value = 0.0;
  for (int k = kMaxPieceDegree; k >= order; --k) {
    double factor = 1.0;
    for (int m = 0; m < order; ++m) factor *= static_cast<double>(k - m);
    value = value * tau + factor * coefficients(joint, k);
  }
  return value;
}

/// max over pieces and joints of sum_k |d^order/dtau^order of c_k tau^k| at the piece's end: the size of the
/// numbers a breakpoint state is computed from, times `ulps` ulps.
double terms_rounding(const Trajectory& trajectory, int order, double ulps) {
  double largest = 0.0;
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const double tau = trajectory.piece_duration(piece);
    for (int j = 0; j < trajectory.joint_count(); ++j) {
      double sum = 0.0;
      for (int k = order; k <= kMaxPieceDegree; ++k) {
        double term = std::abs(trajectory.piece_coefficients(piece)(j, k));
        for (int m = 0; m < order; ++m) term *= static_cast<double>(k - m);
        for (int m = order; m < k; ++m) term *= tau;
        sum += term;
      }
      largest = std::max(largest, sum);
    }
  }
  return std::isfinite(largest) ? ulps * std::numeric_limits<double>::epsilon() * largest : 0.0;  // overflow allows nothing
}

struct Sample {
  double time = 0.0;  // [s] global
  int piece = 0;
  double tau = 0.0;   // [s] local
};

class SampledTrajectory {
 public:
  SampledTrajectory(const Trajectory& trajectory, int samples_per_piece) : trajectory_(trajectory) {
    for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
      const double duration = trajectory.piece_duration(piece);
      for (int s = 0; s < samples_per_piece; ++s) {
        const double tau = duration * s / (samples_per_piece - 1);
        samples_.push_back({trajectory.piece_start_time(piece) + tau, piece, tau});
      }
    }
  }
  const std::vector<Sample>& samples() const { return samples_; }
  const Trajectory& trajectory() const { return trajectory_; }
  double derivative(const Sample& sample, int joint, int order) const {
    return piece_derivative(trajectory_.piece_coefficients(sample.piece), joint, order, sample.tau);
  }
  /// Position of every joint at global time t (the piece found by linear search from `hint`).
  Eigen::VectorXd position_at(double t, int hint) const {
    int piece = std::clamp(hint, 0, trajectory_.piece_count() - 1);
    while (piece + 1 < trajectory_.piece_count() && t > trajectory_.piece_start_time(piece) + trajectory_.piece_duration(piece)) ++piece;
    while (piece > 0 && t < trajectory_.piece_start_time(piece)) --piece;
    const double tau = std::clamp(t - trajectory_.piece_start_time(piece), 0.0, trajectory_.piece_duration(piece));
    Eigen::VectorXd position(trajectory_.joint_count());
    for (int j = 0; j < trajectory_.joint_count(); ++j) position(j) = piece_derivative(trajectory_.piece_coefficients(piece), j, 0, tau);
    return position;
  }
  Eigen::VectorXd state(const Sample& sample, int order) const {
    Eigen::VectorXd values(trajectory_.joint_count());
    for (int j = 0; j < trajectory_.joint_count(); ++j) values(j) = derivative(sample, j, order);
    return values;
  }

 private:
  const Trajectory& trajectory_;
  std::vector<Sample> samples_;
};

std::string describe(const char* what, double value, double allowed) {
  std::ostringstream text;
  text.precision(17);
  text << what << " " << value << " > allowed " << allowed;
  return text.str();
}

std::string check_pieces(const Trajectory& trajectory) {
  if (trajectory.piece_count() == 0) return "no pieces";
  if (trajectory.joint_count() < 1) return "no joints";
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const double duration = trajectory.piece_duration(piece);
    if (!std::isfinite(duration) || !(duration > 0.0)) return "piece " + std::to_string(piece) + ": duration not finite and > 0";
    if (!trajectory.piece_coefficients(piece).allFinite()) return "piece " + std::to_string(piece) + ": coefficient not finite";
  }
  if (!std::isfinite(trajectory.duration())) return "duration not finite";
  return {};
}

std::string check_boundary(const SampledTrajectory& sampled, const Problem& problem, const SampledCheckOptions& options) {
  const double position_scale = std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff());
  const double speed_scale = std::max(1.0, problem.limits.velocity.maxCoeff());
  const Sample& first = sampled.samples().front();
  const Sample& last = sampled.samples().back();
  const double checks[4] = {
      (sampled.state(first, 0) - problem.waypoints.col(0)).norm(),
      (sampled.state(last, 0) - problem.waypoints.col(problem.waypoint_count() - 1)).norm(),
      (sampled.state(first, 1) - problem.start_velocity).norm(),
      (sampled.state(last, 1) - problem.end_velocity).norm()};
  const char* names[4] = {"start position error", "end position error", "start velocity error", "end velocity error"};
  const double rounding[2] = {terms_rounding(sampled.trajectory(), 0, options.rounding_ulps),
                              terms_rounding(sampled.trajectory(), 1, options.rounding_ulps)};
  for (int c = 0; c < 4; ++c) {
    const double allowed = options.state_slack * (c < 2 ? position_scale : speed_scale) + rounding[c < 2 ? 0 : 1];
    if (!(checks[c] <= allowed)) return describe(names[c], checks[c], allowed);
  }
  if (problem.limits.has_jerk()) {  // the acceleration starts and ends at zero
    const double allowed = options.state_slack * std::max(1.0, problem.limits.acceleration.maxCoeff());
    for (const Sample* end : {&first, &last})
      if (const double acceleration = sampled.state(*end, 2).norm(); !(acceleration <= allowed))
        return describe(end == &first ? "start acceleration" : "end acceleration", acceleration, allowed);
  }
  return {};
}

std::string check_continuity(const SampledTrajectory& sampled, const Problem& problem, const SampledCheckOptions& options) {
  const auto& samples = sampled.samples();
  const double scales[3] = {std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff()), std::max(1.0, problem.limits.velocity.maxCoeff()),
                            std::max(1.0, problem.limits.acceleration.maxCoeff())};
  const int orders = problem.limits.has_jerk() ? 3 : 2;  // a jerk limit also forbids acceleration steps
  const char* names[3] = {"position jump", "velocity jump", "acceleration jump"};
  double rounding[3];
  for (int order = 0; order < 3; ++order) rounding[order] = terms_rounding(sampled.trajectory(), order, options.rounding_ulps);
  for (std::size_t s = 1; s < samples.size(); ++s) {
    if (samples[s].piece == samples[s - 1].piece) continue;
    for (int order = 0; order < orders; ++order) {
      const double jump = (sampled.state(samples[s], order) - sampled.state(samples[s - 1], order)).norm();
      const double allowed = options.state_slack * scales[order] + rounding[order];
      if (!(jump <= allowed)) return describe(names[order], jump, allowed) + " at t = " + std::to_string(samples[s].time);
    }
  }
  return {};
}

std::string check_limits(const SampledTrajectory& sampled, const Problem& problem, const SampledCheckOptions& options) {
  const Eigen::VectorXd* limits[3] = {&problem.limits.velocity, &problem.limits.acceleration, &problem.limits.jerk};
  const char* names[3] = {"velocity ratio", "acceleration ratio", "jerk ratio"};
  const int highest = problem.limits.has_jerk() ? 3 : 2;
  for (const Sample& sample : sampled.samples())
    for (int order = 1; order <= highest; ++order)
      for (int j = 0; j < problem.joint_count(); ++j) {
        const double ratio = std::abs(sampled.derivative(sample, j, order)) / (*limits[order - 1])(j);
        if (!(ratio <= 1.0 + options.limit_slack))
          return describe(names[order - 1], ratio, 1.0 + options.limit_slack) + " at joint " + std::to_string(j) +
                 ", t = " + std::to_string(sample.time);
      }
  return {};
}

/// Smallest distance from `point` to the trajectory over [lower, upper] (and where) by golden-section search.
std::pair<double, double> golden_section_distance(const SampledTrajectory& sampled, const Eigen::VectorXd& point,
                                                  double lower, double upper, int hint) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  auto distance = [&](double t) { return (sampled.position_at(t, hint) - point).norm(); };
  double a = lower, b = upper;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = distance(c), fd = distance(d);
  for (int step = 0; step < kGoldenSectionSteps && b - a > 0.0; ++step) {
    if (fc <= fd) {
      b = d, d = c, fd = fc;
      c = b - ratio * (b - a), fc = distance(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + ratio * (b - a), fd = distance(d);
    }
  }
  double best_time = lower, best = distance(lower);
  for (double t : {upper, c, d})
    if (const double value = distance(t); value < best) best = value, best_time = t;
  return {best, best_time};
}

/// Smallest distance from `point` near the sample at `middle`: each side searched on its own (a curve that
/// overshoots a waypoint and comes back has two minima around it), and the sample itself.
std::pair<double, double> refine_distance(const SampledTrajectory& sampled, const Eigen::VectorXd& point, double lower,
                                          double middle, double upper, int hint) {
  std::pair<double, double> best{(sampled.position_at(middle, hint) - point).norm(), middle};
  for (const auto& side : {golden_section_distance(sampled, point, lower, middle, hint),
                           golden_section_distance(sampled, point, middle, upper, hint)})
    if (side.first < best.first) best = side;
  return best;
}

/// Every interior waypoint within the tolerance of the trajectory, in path order: waypoint i is looked for
/// from the earliest time waypoint i-1 was within its tolerance, and the first sampled local minimum of the
/// distance that refines to within the tolerance counts.
std::string check_passage(const SampledTrajectory& sampled, const Problem& problem, const SampledCheckOptions& options) {
  std::vector<Sample> samples;  // one per instant: a piece's end is the next piece's start
  for (const Sample& sample : sampled.samples())
    if (samples.empty() || sample.time > samples.back().time) samples.push_back(sample);
  const double top_speed = problem.limits.velocity.norm();
  // Positions are sampled at absolute times, whose rounding (an ulp of the duration) moves them by up to the top
  // speed times that: on trajectories of 1e6 s and more (soak problems with tiny accelerations) it exceeds the
  // exact check's 1e-9 rad, which evaluates each piece in its own time.
  const double time_rounding = 4.0 * std::numeric_limits<double>::epsilon() * (samples.empty() ? 0.0 : samples.back().time);
  // And each position carries its piece's evaluation rounding, as at the ends (check_boundary): on a trajectory
  // that swings out to 2e7 rad (soak 9/793049, an end velocity of 642 rad/s at 0.016 rad/s^2) it is 1e-7 rad at
  // a waypoint merged into the end.
  const double allowed = problem.tolerance + options.deviation_slack +
                         2e-12 * std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff()) +  // merged repeats
                         top_speed * time_rounding + terms_rounding(sampled.trajectory(), 0, options.rounding_ulps);
  std::vector<Eigen::VectorXd> positions;
  positions.reserve(samples.size());
  for (const Sample& sample : samples) positions.push_back(sampled.state(sample, 0));
  const double infinity = std::numeric_limits<double>::infinity();
  std::size_t from = 0;  // first sample index of the search
  double found_time = 0.0;
  for (int i = 1; i + 1 < problem.waypoint_count(); ++i) {
    const Eigen::VectorXd point = problem.waypoints.col(i);
    auto distance_at = [&](double t, int hint) { return (sampled.position_at(t, hint) - point).norm(); };
    double nearest = infinity;
    bool passed = false;
    for (std::size_t s = from; s < samples.size() && !passed; ++s) {
      const double here = (positions[s] - point).norm();
      const double before = s > from ? (positions[s - 1] - point).norm() : infinity;
      const double after = s + 1 < samples.size() ? (positions[s + 1] - point).norm() : infinity;
      nearest = std::min(nearest, here);
      if (here > before || here > after) continue;  // not a local minimum of the samples
      // Within the limits (checked before), the trajectory moves at most `reach` from this sample before
      // reaching either neighbour: no passage within the tolerance can hide there when it is farther.
      const double reach = 1.01 * top_speed *
                           std::max(s > 0 ? samples[s].time - samples[s - 1].time : 0.0,
                                    s + 1 < samples.size() ? samples[s + 1].time - samples[s].time : 0.0);
      if (here > allowed + reach) continue;
      const double lower = std::max(found_time, s > 0 ? samples[s - 1].time : 0.0);
      const double upper = std::max(lower, s + 1 < samples.size() ? samples[s + 1].time : samples[s].time);
      const double middle = std::clamp(samples[s].time, lower, upper);
      const auto [distance, time] = refine_distance(sampled, point, lower, middle, upper, samples[s].piece);
      nearest = std::min(nearest, distance);
      if (distance > allowed) continue;
      passed = true;
      // The earliest time within the tolerance (later waypoints keep the most room): bisection between the
      // bracket's start, when it is farther, and the minimum.
      double early = lower, late = time;
      if (distance_at(early, samples[s].piece) <= allowed) late = early;
      for (int step = 0; step < kGoldenSectionSteps && late > early; ++step) {
        const double middle = 0.5 * (early + late);
        if (middle <= early || middle >= late) break;
        (distance_at(middle, samples[s].piece) <= allowed ? late : early) = middle;
      }
      found_time = late;
      from = s > 0 ? s - 1 : 0;
      while (from + 1 < samples.size() && samples[from + 1].time <= found_time) ++from;
    }
    if (!passed) return describe(("waypoint " + std::to_string(i) + ": nearest distance").c_str(), nearest, allowed);
  }
  return {};
}

}  // namespace

std::string sampled_check_failure(const Trajectory& trajectory, const Problem& problem, const SampledCheckOptions& options) {
  if (std::string failure = check_pieces(trajectory); !failure.empty()) return failure;
  if (trajectory.joint_count() != problem.joint_count()) return "joint count differs from the problem's";
  const int samples_per_piece = std::max(2, options.samples_per_piece);
  const SampledTrajectory sampled(trajectory, samples_per_piece);
  for (auto check : {check_boundary, check_continuity, check_limits})
    if (std::string failure = check(sampled, problem, options); !failure.empty()) return failure;
  // The passage search refines each sampled minimum of the distance by golden sections, which can miss a passage
  // where the distance has several minima between two samples (a joint that turns back among its waypoints:
  // soak seed 9, problem 424909, blend-fixed, missed at 16 samples a piece, found at 32). Finer samples can only
  // find passages, never invent one (each is a trajectory point within the tolerance, in path order), so a miss
  // is searched again at up to kPassageResamplingFactor times the samples before it is reported.
  std::string failure = check_passage(sampled, problem, options);
  for (int factor = 4; !failure.empty() && factor <= kPassageResamplingFactor; factor *= 4)
    failure = check_passage(SampledTrajectory(trajectory, samples_per_piece * factor), problem, options);
  return failure;
}

}  // namespace toptraj::soak
