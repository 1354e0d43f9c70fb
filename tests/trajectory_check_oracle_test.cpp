// An independent oracle for the exact check: every figure of check_trajectory() against dense sampling
// refined by interval subdivision, with its own polynomial evaluation (no code of the check is used).
// A sampled maximum can only be below the true one and a sampled minimum distance only above it, so the
// exact figures must never come out on the lenient side of the samples, and must agree with the refined
// samples closely. Inputs: random multi-joint polynomial pieces (degree 0 to 5, discontinuous) with random
// waypoints near them, and the trajectories every method returns on random multi-waypoint problems, each with
// and without jerk limits. The path deviation is sampled as its bound is defined (sampled_path_deviation).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

// Samples per piece before refinement, and the subdivision: each level samples this many points between the
// neighbours of the best sample so far, for this many levels (the bracket shrinks 8-fold per level, to 1e-9 of
// the sample spacing).
constexpr int kSamplesPerPiece = 100;
constexpr int kRefinementSamples = 16;
constexpr int kRefinementLevels = 10;
// A sample is a value the exact figure must bound; this much relative rounding is allowed on that bound.
constexpr double kSampleRounding = 1e-12;
// The exact figure and the refined samples agree to this (relative to max(1, value)).
constexpr double kAgreement = 1e-9;

// d^order/dtau^order of sum_k c_k tau^k, evaluated term by term (not Horner, not the check's code).
double oracle_derivative(const PieceCoefficients& coefficients, int joint, int order, double tau) {
  double value = 0.0, power = 1.0;  // power = tau^(k - order)
  for (int k = order; k <= kMaxPieceDegree; ++k, power *= tau) {
    double factor = 1.0;
    for (int m = 0; m < order; ++m) factor *= k - m;
    value += factor * coefficients(joint, k) * power;
  }
  return value;
}

// Coarse and refined extreme of f over [lower, upper] (maximum when `maximize`, else minimum).
struct SampledExtreme {
  double coarse = 0.0;
  double refined = 0.0;
  double refined_at = 0.0;  // where the refined extreme is
};

SampledExtreme sample_extreme(const std::function<double(double)>& f, double lower, double upper, bool maximize) {
  const auto better = [maximize](double a, double b) { return maximize ? a > b : a < b; };
  std::vector<double> values(kSamplesPerPiece + 1);
  for (int s = 0; s <= kSamplesPerPiece; ++s) values[s] = f(lower + (upper - lower) * s / kSamplesPerPiece);
  SampledExtreme extreme;
  extreme.coarse = values[0];
  for (double value : values)
    if (better(value, extreme.coarse)) extreme.coarse = value;
  extreme.refined = extreme.coarse;
  for (int s = 0; s <= kSamplesPerPiece; ++s)
    if (values[s] == extreme.coarse) {
      extreme.refined_at = lower + (upper - lower) * s / kSamplesPerPiece;
      break;
    }
  // Refine around every local extreme of the samples: the global one may sit next to any of them.
  for (int s = 0; s <= kSamplesPerPiece; ++s) {
    const bool local = (s == 0 || !better(values[s - 1], values[s])) && (s == kSamplesPerPiece || !better(values[s + 1], values[s]));
    if (!local) continue;
    const double step = (upper - lower) / kSamplesPerPiece;
    double centre = lower + step * s, half_width = step, best = values[s];
    for (int level = 0; level < kRefinementLevels; ++level) {
      const double from = std::max(lower, centre - half_width), to = std::min(upper, centre + half_width);
      for (int r = 0; r <= kRefinementSamples; ++r) {
        const double t = from + (to - from) * r / kRefinementSamples;
        if (const double value = f(t); better(value, best)) {
          best = value;
          centre = t;
        }
      }
      half_width = (to - from) / kRefinementSamples;
    }
    if (better(best, extreme.refined)) extreme.refined = best, extreme.refined_at = centre;
  }
  return extreme;
}

// Everything the check reports, measured by the oracle.
struct OracleFigures {
  SampledExtreme velocity_ratio{0.0, 0.0}, acceleration_ratio{0.0, 0.0}, jerk_ratio{0.0, 0.0};
  double position_jump = 0.0, velocity_jump = 0.0, acceleration_jump = 0.0;
  double start_position_error = 0.0, start_velocity_error = 0.0, end_position_error = 0.0, end_velocity_error = 0.0;
  std::vector<SampledExtreme> deviations;  // one per waypoint; interior ones measured
  int first_missed = -1;  // the first waypoint farther than allowed: the later ones have no passage to follow
  SampledExtreme path_deviation{0.0, 0.0};
};

Eigen::VectorXd oracle_state(const Trajectory& trajectory, int piece, int order, double tau) {
  Eigen::VectorXd state(trajectory.joint_count());
  for (int j = 0; j < trajectory.joint_count(); ++j) state(j) = oracle_derivative(trajectory.piece_coefficients(piece), j, order, tau);
  return state;
}

// Distance of `point` from the polyline segment from waypoint k to waypoint k + 1.
double distance_from_segment(const Eigen::VectorXd& point, const Problem& problem, int k) {
  const Eigen::VectorXd from = problem.waypoints.col(k), to = problem.waypoints.col(k + 1);
  const double squared_length = (to - from).squaredNorm();
  const double along = squared_length > 0.0 ? std::clamp((point - from).dot(to - from) / squared_length, 0.0, 1.0) : 0.0;
  return (point - (from + along * (to - from))).norm();
}

// TrajectoryCheck::max_path_deviation as its documentation defines it, sampled: every piece is cut at the
// waypoint times inside it; each part's largest distance from a polyline segment is sampled for the segment
// timed at the part's middle and its two neighbours (every segment without waypoint times), and the nearest
// counts.
SampledExtreme sampled_path_deviation(const Trajectory& trajectory, const Problem& problem) {
  const int segments = problem.waypoint_count() - 1;
  const std::vector<double>& times = trajectory.waypoint_times();
  const bool timed = static_cast<int>(times.size()) == problem.waypoint_count();
  SampledExtreme largest{0.0, 0.0};
  for (int p = 0; p < trajectory.piece_count(); ++p) {
    const double start = trajectory.piece_start_time(p), length = trajectory.piece_duration(p);
    std::vector<double> cuts{0.0, length};
    if (timed)
      for (double time : times)
        if (time - start > 0.0 && time - start < length) cuts.push_back(time - start);
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const double lower = cuts[c], upper = cuts[c + 1];
      int segment = 0;
      while (timed && segment + 1 < segments && times[segment + 1] <= start + 0.5 * (lower + upper)) ++segment;
      const int first = timed ? std::max(0, segment - 1) : 0, last = timed ? std::min(segments - 1, segment + 1) : segments - 1;
      SampledExtreme nearest{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
      for (int k = first; k <= last; ++k) {
        const SampledExtreme distance = sample_extreme(
            [&](double tau) { return distance_from_segment(oracle_state(trajectory, p, 0, tau), problem, k); }, lower, upper, true);
        nearest.coarse = std::min(nearest.coarse, distance.coarse);
        nearest.refined = std::min(nearest.refined, distance.refined);
      }
      largest.coarse = std::max(largest.coarse, nearest.coarse);
      largest.refined = std::max(largest.refined, nearest.refined);
    }
  }
  return largest;
}

OracleFigures measure(const Trajectory& trajectory, const Problem& problem) {
  OracleFigures figures;
  const int pieces = trajectory.piece_count(), joints = trajectory.joint_count();
  for (int p = 0; p < pieces; ++p) {
    const PieceCoefficients& c = trajectory.piece_coefficients(p);
    const double length = trajectory.piece_duration(p);
    for (int j = 0; j < joints; ++j) {
      const SampledExtreme velocity = sample_extreme(
          [&](double tau) { return std::abs(oracle_derivative(c, j, 1, tau)) / problem.limits.velocity(j); }, 0.0, length, true);
      const SampledExtreme acceleration = sample_extreme(
          [&](double tau) { return std::abs(oracle_derivative(c, j, 2, tau)) / problem.limits.acceleration(j); }, 0.0, length, true);
      figures.velocity_ratio.coarse = std::max(figures.velocity_ratio.coarse, velocity.coarse);
      figures.velocity_ratio.refined = std::max(figures.velocity_ratio.refined, velocity.refined);
      figures.acceleration_ratio.coarse = std::max(figures.acceleration_ratio.coarse, acceleration.coarse);
      figures.acceleration_ratio.refined = std::max(figures.acceleration_ratio.refined, acceleration.refined);
      if (problem.limits.has_jerk()) {
        const SampledExtreme jerk = sample_extreme(
            [&](double tau) { return std::abs(oracle_derivative(c, j, 3, tau)) / problem.limits.jerk(j); }, 0.0, length, true);
        figures.jerk_ratio.coarse = std::max(figures.jerk_ratio.coarse, jerk.coarse);
        figures.jerk_ratio.refined = std::max(figures.jerk_ratio.refined, jerk.refined);
      }
      if (p + 1 < pieces) {
        const PieceCoefficients& next = trajectory.piece_coefficients(p + 1);
        for (int order = 0; order <= 2; ++order) {
          const double jump = std::abs(oracle_derivative(c, j, order, length) - oracle_derivative(next, j, order, 0.0));
          double& figure = order == 0 ? figures.position_jump : order == 1 ? figures.velocity_jump : figures.acceleration_jump;
          figure = std::max(figure, jump);
        }
      }
    }
  }
  const int last = pieces - 1;
  const double last_tau = trajectory.duration() - trajectory.piece_start_time(last);
  figures.start_position_error = (oracle_state(trajectory, 0, 0, 0.0) - problem.waypoints.col(0)).norm();
  figures.start_velocity_error = (oracle_state(trajectory, 0, 1, 0.0) - problem.start_velocity).norm();
  figures.end_position_error = (oracle_state(trajectory, last, 0, last_tau) - problem.waypoints.col(problem.waypoint_count() - 1)).norm();
  figures.end_velocity_error = (oracle_state(trajectory, last, 1, last_tau) - problem.end_velocity).norm();
  // The arm rests in a steady state before and after: the ends step from and to zero acceleration.
  figures.acceleration_jump = std::max({figures.acceleration_jump, oracle_state(trajectory, 0, 2, 0.0).cwiseAbs().maxCoeff(),
                                        oracle_state(trajectory, last, 2, last_tau).cwiseAbs().maxCoeff()});

  // Waypoint i is searched between the times of waypoints i-1 and i+1 when the trajectory has them, and in order:
  // from the first time waypoint i-1 was within its (refined) deviation or the allowed one.
  const std::vector<double>& times = trajectory.waypoint_times();
  const bool windows = static_cast<int>(times.size()) == problem.waypoint_count();
  figures.deviations.assign(problem.waypoint_count(), SampledExtreme{0.0, 0.0});
  // The first pass within the allowed deviation (the problem's tolerance, 1e-9 rad and 4 ulps of the largest
  // coordinate) counts.
  const double position_scale = std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff());
  double previous_passed = 0.0;
  for (int i = 1; i + 1 < problem.waypoint_count(); ++i) {
    const double begin = std::max(windows ? times[i - 1] : 0.0, previous_passed);
    const double end = std::max(begin, windows ? times[i + 1] : trajectory.duration());
    const auto distance_on = [&](int p) {
      return [&, p](double tau) {
        double squared = 0.0;
        for (int j = 0; j < joints; ++j)
          squared += std::pow(oracle_derivative(trajectory.piece_coefficients(p), j, 0, tau) - problem.waypoints(j, i), 2);
        return std::sqrt(squared);
      };
    };
    struct Window { int piece; double lower, upper; SampledExtreme distance; };
    std::vector<Window> window;
    SampledExtreme nearest{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    for (int p = 0; p < pieces; ++p) {
      const double start = trajectory.piece_start_time(p);
      const double lower = std::max(0.0, begin - start), upper = std::min(trajectory.piece_duration(p), end - start);
      if (lower > upper) continue;
      const SampledExtreme distance = sample_extreme(distance_on(p), lower, upper, false);
      nearest.coarse = std::min(nearest.coarse, distance.coarse);
      nearest.refined = std::min(nearest.refined, distance.refined);
      window.push_back({p, lower, upper, distance});
    }
    figures.deviations[i] = nearest;
    const double allowed = problem.tolerance + 1e-9 + 4.0 * std::numeric_limits<double>::epsilon() * position_scale;
    if (nearest.refined > allowed) {
      figures.first_missed = i;
      break;
    }
    // The first sample within the radius, or else the piece's refined minimum if that is within it; then bisected
    // back to where the distance enters the radius.
    const double radius = allowed;
    for (const Window& w : window) {
      const auto distance = distance_on(w.piece);
      double inside = -1.0, outside = w.lower;
      for (int s = 0; s <= kSamplesPerPiece && inside < 0.0; ++s) {
        const double tau = w.lower + (w.upper - w.lower) * s / kSamplesPerPiece;
        if (distance(tau) <= radius) inside = tau; else outside = tau;
      }
      if (inside < 0.0 && w.distance.refined <= radius) {
        inside = w.distance.refined_at;
        outside = w.lower;
        for (int s = 0; s <= kSamplesPerPiece; ++s)
          if (const double tau = w.lower + (w.upper - w.lower) * s / kSamplesPerPiece; tau < inside) outside = tau;
      }
      if (inside < 0.0) continue;
      for (int step = 0; step < 200 && distance(outside) > radius && inside > outside; ++step) {
        const double middle = 0.5 * (outside + inside);
        if (middle <= outside || middle >= inside) break;
        (distance(middle) <= radius ? inside : outside) = middle;
      }
      previous_passed = trajectory.piece_start_time(w.piece) + inside;
      break;
    }
  }
  figures.path_deviation = sampled_path_deviation(trajectory, problem);
  return figures;
}

// A maximum: exact >= every sample, and close to the refined one.
void expect_maximum(const char* what, double exact, const SampledExtreme& sampled, const std::string& context) {
  const double scale = std::max(1.0, std::abs(sampled.refined));
  EXPECT_GE(exact, sampled.coarse - kSampleRounding * scale) << what << " below the samples, " << context;
  EXPECT_GE(exact, sampled.refined - kSampleRounding * scale) << what << " below the refined samples, " << context;
  EXPECT_LE(exact, sampled.refined + kAgreement * scale) << what << " far above the refined samples, " << context;
}

// A minimum distance: exact <= every sample, and close to the refined one.
void expect_minimum(const char* what, double exact, const SampledExtreme& sampled, const std::string& context) {
  const double scale = std::max(1.0, std::abs(sampled.refined));
  EXPECT_LE(exact, sampled.coarse + kSampleRounding * scale) << what << " above the samples, " << context;
  EXPECT_LE(exact, sampled.refined + kSampleRounding * scale) << what << " above the refined samples, " << context;
  EXPECT_GE(exact, sampled.refined - kAgreement * scale) << what << " far below the refined samples, " << context;
}

void expect_close(const char* what, double exact, double oracle, const std::string& context) {
  EXPECT_NEAR(exact, oracle, kAgreement * std::max(1.0, std::abs(oracle))) << what << ", " << context;
}

void expect_check_matches_oracle(const Trajectory& trajectory, const Problem& problem, const std::string& context) {
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  const OracleFigures oracle = measure(trajectory, problem);
  expect_maximum("max_velocity_ratio", check.max_velocity_ratio, oracle.velocity_ratio, context);
  expect_maximum("max_acceleration_ratio", check.max_acceleration_ratio, oracle.acceleration_ratio, context);
  if (problem.limits.has_jerk()) expect_maximum("max_jerk_ratio", check.max_jerk_ratio, oracle.jerk_ratio, context);
  expect_close("max_position_jump", check.max_position_jump, oracle.position_jump, context);
  expect_close("max_velocity_jump", check.max_velocity_jump, oracle.velocity_jump, context);
  expect_close("max_acceleration_jump", check.max_acceleration_jump, oracle.acceleration_jump, context);
  expect_close("start_position_error", check.start_position_error, oracle.start_position_error, context);
  expect_close("start_velocity_error", check.start_velocity_error, oracle.start_velocity_error, context);
  expect_close("end_position_error", check.end_position_error, oracle.end_position_error, context);
  expect_close("end_velocity_error", check.end_velocity_error, oracle.end_velocity_error, context);
  ASSERT_EQ(check.waypoint_deviations.size(), oracle.deviations.size()) << context;
  double max_deviation = 0.0;
  const int last_compared = oracle.first_missed > 0 ? oracle.first_missed : problem.waypoint_count() - 2;
  for (int i = 1; i <= last_compared; ++i) {
    expect_minimum(("waypoint_deviations[" + std::to_string(i) + "]").c_str(), check.waypoint_deviations[i], oracle.deviations[i], context);
    max_deviation = std::max(max_deviation, oracle.deviations[i].refined);
  }
  // After a missed waypoint the passage has no anchor: both must find one at least as far as the oracle's.
  if (oracle.first_missed > 0) {
    EXPECT_GE(check.max_deviation, max_deviation - kAgreement * std::max(1.0, max_deviation)) << "max_deviation, " << context;
  } else {
    expect_close("max_deviation", check.max_deviation, max_deviation, context);
  }
  expect_maximum("max_path_deviation", check.max_path_deviation, oracle.path_deviation, context);
}

// Random pieces of random degree, discontinuous at the breakpoints, and waypoints near the path.
struct RandomCase {
  Trajectory trajectory;
  Problem problem;
};

RandomCase random_pieces(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> joint_count(1, 4), piece_count(1, 5), degree(0, kMaxPieceDegree), waypoint_count(2, 6);
  std::uniform_real_distribution<double> unit(0.0, 1.0), symmetric(-1.0, 1.0);
  const int joints = joint_count(rng), pieces = piece_count(rng);
  RandomCase random{Trajectory(joints), Problem{}};
  for (int p = 0; p < pieces; ++p) {
    PieceCoefficients coefficients = PieceCoefficients::Zero(joints, kMaxPieceDegree + 1);
    for (int j = 0; j < joints; ++j) {
      const int top = degree(rng);
      for (int k = 0; k <= top; ++k) coefficients(j, k) = 3.0 * symmetric(rng);
    }
    random.trajectory.append_piece(0.05 + 1.5 * unit(rng), coefficients);
  }
  const double duration = random.trajectory.duration();
  const int waypoints = waypoint_count(rng);
  std::vector<double> times{0.0};
  for (int i = 1; i + 1 < waypoints; ++i) times.push_back(duration * unit(rng));
  times.push_back(duration);
  std::sort(times.begin(), times.end());
  Problem& problem = random.problem;
  problem.name = "random pieces";
  problem.waypoints.resize(joints, waypoints);
  for (int i = 0; i < waypoints; ++i)
    for (int j = 0; j < joints; ++j) problem.waypoints(j, i) = random.trajectory.position_at(times[i])(j) + 0.2 * symmetric(rng);
  problem.limits.velocity = Eigen::VectorXd::NullaryExpr(joints, [&] { return 0.5 + 5.0 * unit(rng); });
  problem.limits.acceleration = Eigen::VectorXd::NullaryExpr(joints, [&] { return 0.5 + 20.0 * unit(rng); });
  problem.start_velocity = Eigen::VectorXd::NullaryExpr(joints, [&] { return symmetric(rng); });
  problem.end_velocity = Eigen::VectorXd::NullaryExpr(joints, [&] { return symmetric(rng); });
  if (unit(rng) < 0.5) random.trajectory.set_waypoint_times(times);
  if (unit(rng) < 0.5) problem.tolerance = 0.5 * unit(rng);  // most waypoints passed: their order is checked
  if (unit(rng) < 0.5) problem.limits.jerk = Eigen::VectorXd::NullaryExpr(joints, [&] { return 1.0 + 50.0 * unit(rng); });
  return random;
}

TEST(TrajectoryCheckOracle, RandomPolynomialPiecesAgreeWithRefinedSampling) {
  std::mt19937_64 rng(120301);
  const int cases = (testing::long_tests() ? 3000 : 300) / testing::kSanitizerStride;  // the first tenth under a sanitizer
  for (int c = 0; c < cases; ++c) {
    const RandomCase random = random_pieces(rng);
    expect_check_matches_oracle(random.trajectory, random.problem, "random pieces case " + std::to_string(c));
    if (HasFailure()) return;
  }
}

TEST(TrajectoryCheckOracle, EveryMethodsTrajectoriesOnMultiWaypointPathsAgreeWithRefinedSampling) {
  std::mt19937_64 rng(120302);
  testing::RandomProblemOptions options;
  options.max_joints = 4;
  options.min_waypoints = 3;
  options.max_waypoints = 8;
  options.boundary_velocity_share = 0.3;
  options.collinear_share = 0.2;
  options.jerk_share = 0.3;
  const int problems = testing::long_tests() ? 100 : 10;
  int checked = 0;
  for (int c = 0; c < problems; ++c) {
    const Problem problem = testing::random_problem(rng, options);
    for (const MethodInfo& method : available_methods()) {
      const SolveResult result = solve(problem, method.name);
      if (!result.is_usable()) continue;
      Problem prepared = problem;
      merge_repeated_waypoints(prepared);
      expect_check_matches_oracle(result.trajectory, prepared, std::string(method.name) + " on problem " + std::to_string(c));
      ++checked;
      if (HasFailure()) return;
    }
  }
  EXPECT_GE(checked, problems * static_cast<int>(available_methods().size()) / 2);
}

}  // namespace
}  // namespace toptraj
