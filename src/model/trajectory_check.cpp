#include "toptraj/trajectory_check.hpp"

#include "model/trajectory_check_criteria.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <sstream>
#include <tuple>

#include "toptraj/polynomial.hpp"

namespace toptraj {
namespace {

constexpr int kCoefficientCount = kMaxPieceDegree + 1;
using Row = std::array<double, kCoefficientCount>;

Row joint_row(const PieceCoefficients& coefficients, int joint) {
  Row row;
  for (int k = 0; k < kCoefficientCount; ++k) row[k] = coefficients(joint, k);
  return row;
}

// Coefficients of the `order`-th derivative of a row.
std::array<double, kCoefficientCount> derivative_row(const Row& row, int order) {
  std::array<double, kCoefficientCount> derivative{};
  for (int k = order; k < kCoefficientCount; ++k) {
    double factor = 1.0;
    for (int m = 0; m < order; ++m) factor *= static_cast<double>(k - m);
    derivative[k - order] = factor * row[k];
  }
  return derivative;
}

double evaluate_row(const PieceCoefficients& coefficients, int joint, int order, double tau) {
  const auto derivative = derivative_row(joint_row(coefficients, joint), order);
  return evaluate_polynomial(derivative, tau);
}

double norm_of_difference_at(const Trajectory& trajectory, int piece, double tau, const Eigen::VectorXd& point) {
  const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
  double squared = 0.0;
  for (int j = 0; j < trajectory.joint_count(); ++j) {
    Row shifted = joint_row(coefficients, j);
    shifted[0] -= point(j);
    const double difference = evaluate_polynomial(shifted, tau);
    squared += difference * difference;
  }
  return std::sqrt(squared);
}

// Coefficients of the product of two rows (degree <= 2 kMaxPieceDegree).
using SquareRow = std::array<double, 2 * kMaxPieceDegree + 1>;
void add_product(const Row& first, const Row& second, double factor, SquareRow& sum) {
  for (int a = 0; a < kCoefficientCount; ++a)
    for (int b = 0; b < kCoefficientCount; ++b) sum[a + b] += factor * first[a] * second[b];
}

// A segment of the waypoints' polyline: from `start`, `length` along the unit `direction` (zero when length is 0).
struct LineSegment {
  Eigen::VectorXd start, direction;
  double length = 0.0;
};

LineSegment line_segment(const Eigen::VectorXd& start, const Eigen::VectorXd& end) {
  LineSegment line{start, Eigen::VectorXd::Zero(start.size()), (end - start).norm()};
  if (line.length > 0.0) line.direction = (end - start) / line.length;
  return line;
}

// Distance [rad] of `point` from the line segment (a point when its length is 0).
double distance_to_line_segment(const Eigen::VectorXd& point, const LineSegment& line) {
  const double along = line.length > 0.0 ? std::clamp((point - line.start).dot(line.direction), 0.0, line.length) : 0.0;
  return (point - line.start - along * line.direction).norm();
}

void evaluate_piece(const PieceCoefficients& coefficients, double tau, Eigen::VectorXd& point) {
  for (int j = 0; j < point.size(); ++j) point(j) = evaluate_polynomial(joint_row(coefficients, j), tau);
}

// Largest distance [rad] of one piece over local times [lower, upper] from the line segment, exact up to
// rounding. With g = q - start,
// u the unit direction and p = g.u, the squared distance is |g|^2 - p^2 where 0 <= p <= L, |g|^2 before the
// start and |g|^2 - 2 L p + L^2 after the end: polynomials of the local time. The maximum of the (continuous)
// clamped distance lies at an end of the piece, where p crosses 0 or L, or at a stationary point of one of the
// three; the distance is evaluated directly at every such candidate.
double max_distance_from_line_segment(const Trajectory& trajectory, int piece, double lower, double upper,
                                      const LineSegment& line, Eigen::VectorXd& point) {
  const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
  Row projection{};
  SquareRow squared{};
  for (int j = 0; j < trajectory.joint_count(); ++j) {
    Row shifted = joint_row(coefficients, j);
    shifted[0] -= line.start(j);
    add_product(shifted, shifted, 1.0, squared);
    for (int k = 0; k < kCoefficientCount; ++k) projection[k] += line.direction(j) * shifted[k];
  }
  SquareRow to_line = squared, beyond = squared;
  add_product(projection, projection, -1.0, to_line);
  for (int k = 0; k < kCoefficientCount; ++k) beyond[k] -= 2.0 * line.length * projection[k];
  beyond[0] += line.length * line.length;
  // The candidates in a fixed array (a part is measured thousands of times per check): both ends, each square's
  // extremum candidates, the roots of the projection and of its distance past the end.
  std::array<double, 2 + 3 * (std::tuple_size_v<SquareRow> + 1) + 2 * kCoefficientCount> candidates;
  std::size_t count = 0;
  candidates[count++] = lower;
  candidates[count++] = upper;
  for (const SquareRow* polynomial : {&squared, &to_line, &beyond})
    count += static_cast<std::size_t>(extremum_candidates(*polynomial, lower, upper, std::span(candidates).subspan(count)));
  if (line.length > 0.0) {
    count += static_cast<std::size_t>(real_roots_in_interval(projection, lower, upper, std::span(candidates).subspan(count)));
    Row past_end = projection;
    past_end[0] -= line.length;
    count += static_cast<std::size_t>(real_roots_in_interval(past_end, lower, upper, std::span(candidates).subspan(count)));
  }
  double largest = 0.0;
  for (const double tau : std::span(candidates).first(count)) {
    evaluate_piece(coefficients, tau, point);
    const double distance = distance_to_line_segment(point, line);
    if (!(distance <= largest)) largest = distance;  // a NaN wins and stays
  }
  return largest;
}

// An upper bound [rad] of a piece's path length over its local times [lower, upper] (0 <= lower <= upper): (upper -
// lower) times the largest speed, which per joint is at most the sum of k |c_k| upper^(k-1).
double path_length_bound(const PieceCoefficients& coefficients, int joint_count, double lower, double upper) {
  double squared_speed = 0.0;
  for (int j = 0; j < joint_count; ++j) {
    double speed = 0.0, power = 1.0;
    for (int k = 1; k < kCoefficientCount; ++k, power *= upper) speed += k * std::abs(coefficients(j, k)) * power;
    squared_speed += speed * speed;
  }
  return (upper - lower) * std::sqrt(squared_speed);
}

// An upper bound of max_distance_from_line_segment, from the two ends alone. The distance is 1-Lipschitz in the
// position, so at any time it is at most the distance at one end plus the path length to that end; the mean of
// the two ends' bounds is at most the mean of their distances plus half the path length (path_length_bound).
// Enlarged by a relative 1e-12 for its own rounding.
double distance_bound_from_ends(const Trajectory& trajectory, int piece, double lower, double upper,
                                const LineSegment& line, Eigen::VectorXd& point) {
  const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
  const double path = path_length_bound(coefficients, trajectory.joint_count(), lower, upper);
  evaluate_piece(coefficients, lower, point);
  const double at_lower = distance_to_line_segment(point, line);
  evaluate_piece(coefficients, upper, point);
  const double at_upper = distance_to_line_segment(point, line);
  return 0.5 * (at_lower + at_upper + path) * (1.0 + 1e-12);
}

}  // namespace

// The bound of TrajectoryCheck::max_path_deviation: the trajectory is cut at its breakpoints and at the waypoint
// times; each part is measured against the polyline segment timed there and its two neighbours (against every
// segment when the waypoint times are not set), and the nearest of them counts. The segment timed there is
// measured first; a part that is closer to some segment than the largest distance so far cannot raise it, so
// neither its other segments nor, when its ends' bound (distance_bound_from_ends) already shows that, its exact
// distance are measured (the same bound, with a fraction of the work).
double max_path_deviation(const Trajectory& trajectory, const Problem& problem) {
  const int segments = problem.segment_count();
  if (segments < 1) return 0.0;
  std::vector<LineSegment> lines;
  lines.reserve(static_cast<std::size_t>(segments));
  for (int k = 0; k < segments; ++k) lines.push_back(line_segment(problem.waypoint(k), problem.waypoint(k + 1)));
  const std::vector<double>& times = trajectory.waypoint_times();
  const bool timed = static_cast<int>(times.size()) == problem.waypoint_count();
  Eigen::VectorXd point(trajectory.joint_count());
  double largest = 0.0;
  int segment = 0;  // the segment timed at the current part (timed only)
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const double piece_start = trajectory.piece_start_time(piece), duration = trajectory.piece_duration(piece);
    double lower = 0.0;
    while (lower < duration || (duration == 0.0 && lower == 0.0)) {
      // In the piece's local time, as `upper` below: a part that ended at a waypoint time starts the next segment
      // (compared in absolute time, rounding could keep the segment, give an empty part, and skip the piece's rest).
      while (timed && segment + 1 < segments && times[segment + 1] - piece_start <= lower) ++segment;
      const double upper = timed && segment + 1 < segments ? std::clamp(times[segment + 1] - piece_start, lower, duration) : duration;
      const int first = timed ? std::max(0, segment - 1) : 0, last = timed ? std::min(segments - 1, segment + 1) : segments - 1;
      double nearest = std::numeric_limits<double>::infinity();
      auto measure = [&](int k) {  // false: this part cannot raise the bound
        const double bound = distance_bound_from_ends(trajectory, piece, lower, upper, lines[k], point);
        nearest = std::min(nearest, bound <= largest ? bound
                                                     : max_distance_from_line_segment(trajectory, piece, lower, upper, lines[k], point));
        return nearest > largest;
      };
      if (!timed || measure(segment))
        for (int k = first; k <= last; ++k)
          if ((!timed || k != segment) && !measure(k)) break;
      if (!(nearest <= largest)) largest = nearest;
      if (upper <= lower) break;
      lower = upper;
    }
  }
  return largest;
}

namespace {

std::string joint_label(const char* ratio, int joint) {
  return joint < 0 ? std::string(ratio) : std::string(ratio) + " (joint " + std::to_string(joint) + ")";
}

std::string describe(const char* what, double value, double limit) {
  std::ostringstream message;
  message.precision(12);
  message << what << " " << value << " exceeds " << limit;
  return message.str();
}

// The instants of a piece where the distance to `point` can be extreme, in [lower, upper] of its local time, sorted:
// both ends and the roots of d/dtau |q(tau) - point|^2 / 2 = sum_j g_j g_j', g_j = q_j - point_j. Between two
// consecutive ones the distance is monotone. Returns how many were written.
using DistanceCandidates = std::array<double, 2 * kMaxPieceDegree + 2>;
int distance_candidates(const Trajectory& trajectory, int piece, const Eigen::VectorXd& point, double lower, double upper,
                        DistanceCandidates& candidates) {
  std::array<double, 2 * kMaxPieceDegree> slope{};
  const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
  for (int j = 0; j < trajectory.joint_count(); ++j) {
    Row shifted = joint_row(coefficients, j);
    shifted[0] -= point(j);
    const auto rate = derivative_row(shifted, 1);
    for (int a = 0; a < kCoefficientCount; ++a)
      for (int b = 0; b < kMaxPieceDegree; ++b) slope[a + b] += shifted[a] * rate[b];
  }
  candidates[0] = lower;
  int count = 1 + real_roots_in_interval(slope, lower, upper, std::span(candidates).subspan(1, candidates.size() - 2));
  candidates[count++] = upper;
  std::sort(candidates.begin(), candidates.begin() + count);
  return count;
}

double position_scale_of(const Problem& problem) {
  return std::max(1.0, problem.waypoints.size() > 0 ? problem.waypoints.cwiseAbs().maxCoeff() : 0.0);
}

// [rad] The waypoint deviation first_failure() accepts. A position of size S is held to an ulp of S (1.2e-7 rad at
// 5.6e8 rad), and so is its distance from a waypoint.
double allowed_deviation(const Problem& problem, const CheckTolerances& tolerances) {
  return problem.tolerance + tolerances.deviation + 4.0 * std::numeric_limits<double>::epsilon() * position_scale_of(problem);
}

// Calls visit(piece, lower, upper) for each piece that overlaps [begin_time, end_time], with the overlap in the
// piece's local time.
template <typename Visit>
void for_each_piece_in(const Trajectory& trajectory, double begin_time, double end_time, Visit&& visit) {
  if (trajectory.piece_count() == 0) return;
  begin_time = std::clamp(begin_time, 0.0, trajectory.duration());
  end_time = std::clamp(end_time, begin_time, trajectory.duration());
  for (int piece = trajectory.piece_index_at(begin_time); piece < trajectory.piece_count(); ++piece) {
    const double start = trajectory.piece_start_time(piece);
    if (start > end_time) break;
    const double lower = std::max(0.0, begin_time - start);
    const double upper = std::min(trajectory.piece_duration(piece), end_time - start);
    if (lower > upper) continue;
    if (!visit(piece, lower, upper)) return;
  }
}

// Rounding allowance of distance_lower_bound(), relative to the sizes it is computed from: the distances at the
// candidates are computed with a relative error of a few epsilon of those sizes, many orders of magnitude less.
constexpr double kLowerBoundRounding = 1e-10;

// A lower bound [rad] of the distance from `point` over a piece's local times [lower, upper] (0 <= lower <= upper),
// below every distance norm_of_difference_at() computes there: the distance is 1-Lipschitz in the position, so at
// any time it is at least the distance at either end less the path length to that end; the mean of the two is at
// least the mean of the ends' distances less half the path length (path_length_bound). Less a rounding allowance;
// NaN when the piece or the point is not finite (so that nothing is skipped on its account).
double distance_lower_bound(const Trajectory& trajectory, int piece, double lower, double upper, const Eigen::VectorXd& point) {
  const double path = path_length_bound(trajectory.piece_coefficients(piece), trajectory.joint_count(), lower, upper);
  const double at_lower = norm_of_difference_at(trajectory, piece, lower, point);
  const double at_upper = norm_of_difference_at(trajectory, piece, upper, point);
  const double size = 1.0 + point.cwiseAbs().maxCoeff() + at_lower + at_upper + path;
  return 0.5 * (at_lower + at_upper - path) - kLowerBoundRounding * size;
}

// The smallest distance [rad] from `point` over [begin_time, end_time], as distance_to_trajectory() defines it (the
// least of the distances at every piece's distance_candidates()), the piece at `first_time` measured first. The same
// value whatever `first_time` is: a piece whose distance_lower_bound() exceeds the least distance so far cannot lower
// it and is skipped, and nothing can lower a distance of 0.
double nearest_distance(const Trajectory& trajectory, const Eigen::VectorXd& point, double begin_time, double end_time,
                        double first_time) {
  double best = std::numeric_limits<double>::infinity();
  const auto measure = [&](int piece, double lower, double upper) {
    if (distance_lower_bound(trajectory, piece, lower, upper, point) > best) return;
    DistanceCandidates candidates;
    const int count = distance_candidates(trajectory, piece, point, lower, upper, candidates);
    for (const double tau : std::span(candidates).first(static_cast<std::size_t>(count)))
      best = std::min(best, norm_of_difference_at(trajectory, piece, tau, point));
  };
  int first = -1;  // the piece measured first, once it has been
  if (trajectory.piece_count() > 0) {
    const double begin = std::clamp(begin_time, 0.0, trajectory.duration());
    const int at = trajectory.piece_index_at(std::clamp(first_time, begin, std::clamp(end_time, begin, trajectory.duration())));
    for_each_piece_in(trajectory, begin_time, end_time, [&](int piece, double lower, double upper) {
      if (piece != at) return piece < at;
      measure(piece, lower, upper);
      first = piece;
      return false;
    });
  }
  for_each_piece_in(trajectory, begin_time, end_time, [&](int piece, double lower, double upper) {
    if (piece != first) measure(piece, lower, upper);
    return best != 0.0;
  });
  return best;
}

}  // namespace

double distance_to_trajectory(const Trajectory& trajectory, const Eigen::VectorXd& point, double begin_time,
                              double end_time) {
  return nearest_distance(trajectory, point, begin_time, end_time, begin_time);
}

namespace {

// The earliest time in [begin_time, end_time] at which the trajectory is within `radius` of `point` (end_time when
// it never is): the first monotone stretch of the distance that reaches the radius, bisected to an ulp.
double earliest_time_within(const Trajectory& trajectory, const Eigen::VectorXd& point, double radius, double begin_time,
                            double end_time) {
  double found = std::max(begin_time, std::min(end_time, trajectory.duration()));
  for_each_piece_in(trajectory, begin_time, end_time, [&](int piece, double lower, double upper) {
    // No distance computed on a piece whose lower bound exceeds the radius is within it.
    if (distance_lower_bound(trajectory, piece, lower, upper, point) > radius) return true;
    DistanceCandidates candidates;
    const int count = distance_candidates(trajectory, piece, point, lower, upper, candidates);
    const auto within = [&](double tau) { return norm_of_difference_at(trajectory, piece, tau, point) <= radius; };
    for (int k = 0; k < count; ++k) {
      if (!within(candidates[k])) continue;
      double outside = k > 0 ? candidates[k - 1] : candidates[k], inside = candidates[k];
      while (k > 0) {  // the distance falls from outside to inside the radius between the two
        const double middle = 0.5 * (outside + inside);
        if (middle <= outside || middle >= inside) break;
        (within(middle) ? inside : outside) = middle;
      }
      found = trajectory.piece_start_time(piece) + inside;
      return false;
    }
    return true;
  });
  return found;
}

}  // namespace

TrajectoryCheck check_trajectory(const Trajectory& trajectory, const Problem& problem) {
  TrajectoryCheck check = check_trajectory_criteria(trajectory, problem);
  if (trajectory.piece_count() > 0 && trajectory.joint_count() == problem.joint_count())
    check.max_path_deviation = max_path_deviation(trajectory, problem);
  return check;
}

TrajectoryCheck check_trajectory_criteria(const Trajectory& trajectory, const Problem& problem) {
  TrajectoryCheck check;
  const int joints = trajectory.joint_count();
  const int waypoints = problem.waypoint_count();
  check.waypoint_deviations.assign(static_cast<std::size_t>(std::max(waypoints, 0)), 0.0);
  if (trajectory.piece_count() == 0 || joints != problem.joint_count()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    check.max_velocity_ratio = check.max_acceleration_ratio = nan;
    check.start_position_error = check.end_position_error = nan;
    return check;
  }
  const double not_finite = std::numeric_limits<double>::infinity();
  const bool jerk_limited = problem.limits.has_jerk();
  if (jerk_limited) check.max_jerk_ratio = 0.0;
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
    const double length = trajectory.piece_duration(piece);
    const bool finite = coefficients.allFinite() && std::isfinite(length);
    for (int j = 0; j < joints; ++j) {
      const Row row = joint_row(coefficients, j);
      const double velocity = finite ? max_abs_on_interval(derivative_row(row, 1), 0.0, length) : not_finite;
      const double acceleration = finite ? max_abs_on_interval(derivative_row(row, 2), 0.0, length) : not_finite;
      const double velocity_ratio = velocity / problem.limits.velocity(j);
      const double acceleration_ratio = acceleration / problem.limits.acceleration(j);
      if (!(velocity_ratio <= check.max_velocity_ratio)) {
        check.max_velocity_ratio = velocity_ratio;
        check.worst_velocity_joint = j;
      }
      if (!(acceleration_ratio <= check.max_acceleration_ratio)) {
        check.max_acceleration_ratio = acceleration_ratio;
        check.worst_acceleration_joint = j;
      }
      if (jerk_limited) {
        const double jerk = finite ? max_abs_on_interval(derivative_row(row, 3), 0.0, length) : not_finite;
        if (const double jerk_ratio = jerk / problem.limits.jerk(j); !(jerk_ratio <= check.max_jerk_ratio)) {
          check.max_jerk_ratio = jerk_ratio;
          check.worst_jerk_joint = j;
        }
      }
    }
    for (int j = 0; j < joints; ++j) {
      double position_terms = 0.0, velocity_terms = 0.0, power = 1.0;  // power = length^(k-1) in the loop
      for (int k = 1; k < kCoefficientCount; ++k, power *= length) {
        velocity_terms += k * std::abs(coefficients(j, k)) * power;
        position_terms += std::abs(coefficients(j, k)) * power * length;
      }
      position_terms += std::abs(coefficients(j, 0));
      check.max_position_terms = std::max(check.max_position_terms, finite ? position_terms : not_finite);
      check.max_velocity_terms = std::max(check.max_velocity_terms, finite ? velocity_terms : not_finite);
    }
    if (piece + 1 < trajectory.piece_count()) {
      const PieceCoefficients& next = trajectory.piece_coefficients(piece + 1);
      for (int j = 0; j < joints; ++j) {
        const double position_jump = std::abs(evaluate_row(coefficients, j, 0, length) - next(j, 0));
        const double velocity_jump = std::abs(evaluate_row(coefficients, j, 1, length) - next(j, 1));
        const double acceleration_jump = std::abs(evaluate_row(coefficients, j, 2, length) - 2.0 * next(j, 2));
        check.max_position_jump = std::max(check.max_position_jump, std::isfinite(position_jump) ? position_jump : not_finite);
        check.max_velocity_jump = std::max(check.max_velocity_jump, std::isfinite(velocity_jump) ? velocity_jump : not_finite);
        check.max_acceleration_jump =
            std::max(check.max_acceleration_jump, std::isfinite(acceleration_jump) ? acceleration_jump : not_finite);
      }
    }
  }

  const double end = trajectory.duration();
  const auto error_or_infinity = [&](double error) { return std::isfinite(error) ? error : not_finite; };
  // The arm is at a steady state before and after: the ends step from and to zero acceleration.
  const double end_step = std::max(trajectory.acceleration_at(0.0).cwiseAbs().maxCoeff(),
                                   trajectory.acceleration_at(end).cwiseAbs().maxCoeff());
  check.max_acceleration_jump = std::max(check.max_acceleration_jump, error_or_infinity(end_step));
  check.start_position_error = error_or_infinity((trajectory.position_at(0.0) - problem.waypoints.col(0)).norm());
  check.start_velocity_error = error_or_infinity((trajectory.velocity_at(0.0) - problem.start_velocity).norm());
  check.end_position_error = error_or_infinity((trajectory.position_at(end) - problem.waypoints.col(waypoints - 1)).norm());
  check.end_velocity_error = error_or_infinity((trajectory.velocity_at(end) - problem.end_velocity).norm());

  // Waypoint i is looked for between the nominal times of its neighbours, and not before waypoint i-1 came within
  // its deviation or the allowed one: the waypoints are passed in order. Without that, a trajectory that turned back
  // short of a turn-back corner, passed the next waypoint and crossed the corner's position on its way on counted
  // as passing both (soak, seed 9, problem 619807, blend-fixed: 1.2e-8 rad short, the tolerance 8.7e-9).
  const std::vector<double>& times = trajectory.waypoint_times();
  const bool local_search = static_cast<int>(times.size()) == waypoints;
  // Within the deviation first_failure() allows by default, so that of several passes the first counts.
  const double passage_radius = allowed_deviation(problem, CheckTolerances{});
  double previous_passed = 0.0;
  for (int i = 1; i + 1 < waypoints; ++i) {
    const double begin_time = std::max(local_search ? times[i - 1] : 0.0, previous_passed);
    const double end_time = local_search ? times[i + 1] : end;
    const Eigen::VectorXd point = problem.waypoints.col(i);
    const double deviation = nearest_distance(trajectory, point, begin_time, end_time, local_search ? times[i] : begin_time);
    check.waypoint_deviations[i] = error_or_infinity(deviation);
    check.max_deviation = std::max(check.max_deviation, check.waypoint_deviations[i]);
    if (std::isfinite(deviation))
      previous_passed = earliest_time_within(trajectory, point, std::max(deviation, passage_radius), begin_time, end_time);
  }
  return check;
}

std::string TrajectoryCheck::first_failure(const Problem& problem, const CheckTolerances& tolerances) const {
  const double position_scale = position_scale_of(problem);
  const double velocity_scale = std::max(1.0, problem.limits.velocity.size() > 0 ? problem.limits.velocity.maxCoeff() : 0.0);
  // Horner's rule computes a polynomial of degree d to within gamma_2d ~ d eps times the sum of its terms'
  // magnitudes (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., 2002, eq. 5.3), and a jump or
  // an end error compares two such values. On a trajectory that reaches 1e7 rad on its way (a 629 rad/s start
  // braked at 0.02 rad/s^2) that is 2e-8 rad, above 1e-9 times the waypoints' scale; elsewhere it is negligible.
  const double evaluation_rounding = 2.0 * kMaxPieceDegree * std::numeric_limits<double>::epsilon();
  // Terms that overflowed (or came from non-finite pieces, which fail below anyway) allow nothing.
  const double position_allowance = std::isfinite(max_position_terms) ? evaluation_rounding * max_position_terms : 0.0;
  const double velocity_allowance = std::isfinite(max_velocity_terms) ? evaluation_rounding * max_velocity_terms : 0.0;
  const double ratio_limit = 1.0 + tolerances.limit_ratio;
  if (!(max_velocity_ratio <= ratio_limit))
    return describe(joint_label("max_velocity_ratio", worst_velocity_joint).c_str(), max_velocity_ratio, 1.0);
  if (!(max_acceleration_ratio <= ratio_limit))
    return describe(joint_label("max_acceleration_ratio", worst_acceleration_joint).c_str(), max_acceleration_ratio, 1.0);
  if (problem.limits.has_jerk()) {
    if (!(max_jerk_ratio <= ratio_limit))
      return describe(joint_label("max_jerk_ratio", worst_jerk_joint).c_str(), max_jerk_ratio, 1.0);
    // A jerk limit allows no step: relative to the largest acceleration limit, as velocities to theirs.
    const double allowed_step = tolerances.continuity * problem.limits.acceleration.maxCoeff();
    if (!(max_acceleration_jump <= allowed_step))
      return describe("max_acceleration_jump (a jerk limit allows no acceleration step at a breakpoint or an end)",
                      max_acceleration_jump, allowed_step);
  }
  const double allowed_position_jump = tolerances.continuity * position_scale + position_allowance;
  const double allowed_velocity_jump = tolerances.continuity * velocity_scale + velocity_allowance;
  const double allowed_position_error = tolerances.boundary * position_scale + position_allowance;
  const double allowed_velocity_error = tolerances.boundary * velocity_scale + velocity_allowance;
  if (!(max_position_jump <= allowed_position_jump))
    return describe("position jump at a breakpoint", max_position_jump, allowed_position_jump);
  if (!(max_velocity_jump <= allowed_velocity_jump))
    return describe("velocity jump at a breakpoint", max_velocity_jump, allowed_velocity_jump);
  if (!(start_position_error <= allowed_position_error))
    return describe("start position error", start_position_error, allowed_position_error);
  if (!(end_position_error <= allowed_position_error))
    return describe("end position error", end_position_error, allowed_position_error);
  if (!(start_velocity_error <= allowed_velocity_error))
    return describe("start velocity error", start_velocity_error, allowed_velocity_error);
  if (!(end_velocity_error <= allowed_velocity_error))
    return describe("end velocity error", end_velocity_error, allowed_velocity_error);
  if (!(max_deviation <= allowed_deviation(problem, tolerances)))
    return describe("max_deviation", max_deviation, problem.tolerance);
  return {};
}

}  // namespace toptraj
