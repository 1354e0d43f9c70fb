// Seeded randomized property tests of every registered method: on thousands of random problems each
// method's answer must be usable (or fail for a reason named below), keep every limit by the exact check,
// meet the start and end states, pass every interior waypoint within its tolerance, finish all joints
// together and contain no NaN. A failure names the method and the seed that reproduces it.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "test_support.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kLimitRatioSlack;

/// Allowed rounding on boundary states and deviations, relative to the problem's scales (as the exact check).
constexpr double kStateSlack = 1e-9;
constexpr double kDeviationSlack = 1e-9;  ///< [rad] added to the tolerance

bool long_tests() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string_view(value) == "1";
}

/// The NLP methods (named *-opt) are slower; the closed-form ones get ten times as many problems.
int problem_count(std::string_view method) {
  const int base = method.ends_with("-opt") ? 200 : 1500;
  return long_tests() ? 10 * base : base;
}

testing::RandomProblemOptions property_problem_options() {
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.3;
  options.collinear_share = 0.15;
  options.durations_share = 0.1;
  return options;
}

bool has_moving_boundary(const Problem& problem) {
  return problem.start_velocity.cwiseAbs().maxCoeff() > 0.0 || problem.end_velocity.cwiseAbs().maxCoeff() > 0.0;
}

bool starts_with(const std::string& text, std::string_view prefix) { return text.rfind(prefix, 0) == 0; }
bool contains(const std::string& text, std::string_view part) { return text.find(part) != std::string::npos; }

/// Empty when `method` may fail on `problem` with `status`, else why not. The named reasons:
/// - cubic-spline with given durations uses them as they are; when they are too short for the limits the
///   exact check rejects the spline.
/// - cubic-spline with a moving boundary: the boundary velocities alone may drive the spline past a limit at
///   every time scale.
/// - cubic-stop and quintic-stop with a moving boundary: one polynomial per segment must absorb the boundary
///   velocity, and a short segment may leave no duration that keeps the limits.
bool is_allowed_failure(std::string_view method, const Problem& problem, const std::string& status) {
  if (method == "cubic-spline") {
    if (!problem.durations.empty() && starts_with(status, "rejected by the exact check")) return true;
    if (has_moving_boundary(problem) && contains(status, "no time scale keeps the limits")) return true;
  }
  if ((method == "cubic-stop" || method == "quintic-stop") && has_moving_boundary(problem) &&
      contains(status, "a boundary velocity leaves no segment duration"))
    return true;
  return false;
}

bool meets_jerk_limits(std::string_view method) {
  for (const MethodInfo& info : available_methods())
    if (info.name == method) return info.meets_jerk_limits;
  return false;
}

/// With a jerk limit, a method that cannot meet one fails saying so; cubic-spline may fail the same way when its
/// clamped ends start or end with a nonzero acceleration; otherwise the reasons above. (blend-fixed's re-timing
/// includes the jerk of its quintic blends, so it has no jerk-specific excuse.)
bool is_allowed_jerk_limited_failure(std::string_view method, const Problem& problem, const std::string& status) {
  if (contains(status, "cannot meet a jerk limit")) return !meets_jerk_limits(method) || method == "cubic-spline";
  return meets_jerk_limits(method) && is_allowed_failure(method, problem, status);
}

/// Every property of a usable answer; empty when all hold, else the first that does not.
std::string first_broken_property(const Problem& problem, const SolveResult& result) {
  std::ostringstream why;
  why.precision(17);
  const Trajectory& trajectory = result.trajectory;
  if (trajectory.piece_count() == 0) return "the trajectory has no pieces";
  if (trajectory.joint_count() != problem.joint_count()) return "wrong joint count";
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    if (!trajectory.piece_coefficients(piece).allFinite()) {
      why << "piece " << piece << " has a NaN or infinite coefficient";
      return why.str();
    }
    // Pieces keep their own durations, so even one absorbed by the breakpoint sum lasts > 0.
    if (!(trajectory.piece_duration(piece) > 0.0) || !std::isfinite(trajectory.piece_duration(piece))) {
      why << "piece " << piece << " lasts " << trajectory.piece_duration(piece);
      return why.str();
    }
  }
  if (!(trajectory.duration() > 0.0)) return "the trajectory lasts no time";
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  if (!(check.max_velocity_ratio <= 1.0 + kLimitRatioSlack)) {
    why << "velocity ratio " << check.max_velocity_ratio << " on joint " << check.worst_velocity_joint;
    return why.str();
  }
  if (!(check.max_acceleration_ratio <= 1.0 + kLimitRatioSlack)) {
    why << "acceleration ratio " << check.max_acceleration_ratio << " on joint " << check.worst_acceleration_joint;
    return why.str();
  }
  if (problem.limits.has_jerk()) {
    if (!(check.max_jerk_ratio <= 1.0 + kLimitRatioSlack)) {
      why << "jerk ratio " << check.max_jerk_ratio << " on joint " << check.worst_jerk_joint;
      return why.str();
    }
    // Continuous acceleration, zero at both ends: measured here from the states, not taken from the check.
    const double step_slack = kStateSlack * problem.limits.acceleration.maxCoeff();
    const double largest_step = std::max({trajectory.acceleration_at(0.0).cwiseAbs().maxCoeff(),
                                          trajectory.acceleration_at(trajectory.duration()).cwiseAbs().maxCoeff(),
                                          testing::largest_breakpoint_acceleration_step(trajectory)});
    if (!(largest_step <= step_slack)) {
      why << "acceleration step " << largest_step << " with a jerk limit";
      return why.str();
    }
  }
  const double position_scale = std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff());
  const double velocity_scale = std::max(1.0, problem.limits.velocity.maxCoeff());
  const JointState start = trajectory.state_at(0.0);
  const JointState end = trajectory.state_at(trajectory.duration());
  for (int j = 0; j < problem.joint_count(); ++j) {
    // Start state, and every joint at its end state at the common duration: the joints finish together.
    const double start_position_error = std::abs(start.position(j) - problem.waypoints(j, 0));
    const double start_velocity_error = std::abs(start.velocity(j) - problem.start_velocity(j));
    const double end_position_error = std::abs(end.position(j) - problem.waypoints(j, problem.waypoint_count() - 1));
    const double end_velocity_error = std::abs(end.velocity(j) - problem.end_velocity(j));
    if (!(start_position_error <= kStateSlack * position_scale) || !(start_velocity_error <= kStateSlack * velocity_scale)) {
      why << "joint " << j << " does not start at the start state (position error " << start_position_error
          << ", velocity error " << start_velocity_error << ")";
      return why.str();
    }
    if (!(end_position_error <= kStateSlack * position_scale) || !(end_velocity_error <= kStateSlack * velocity_scale)) {
      why << "joint " << j << " is not at the end state at the duration " << trajectory.duration() << " (position error "
          << end_position_error << ", velocity error " << end_velocity_error << ")";
      return why.str();
    }
  }
  for (int i = 1; i + 1 < problem.waypoint_count(); ++i) {
    if (!(check.waypoint_deviations[i] <= problem.tolerance + kDeviationSlack)) {
      why << "waypoint " << i << " missed by " << check.waypoint_deviations[i] << " > tolerance " << problem.tolerance;
      return why.str();
    }
  }
  if (!(check.max_position_jump <= kStateSlack * position_scale) || !(check.max_velocity_jump <= kStateSlack * velocity_scale)) {
    why << "jump at a breakpoint: position " << check.max_position_jump << ", velocity " << check.max_velocity_jump;
    return why.str();
  }
  if (const std::string failure = check.first_failure(problem); !failure.empty()) return "exact check: " + failure;
  return {};
}

std::vector<std::string> registered_method_names() {
  std::vector<std::string> names;
  for (const MethodInfo& info : available_methods()) names.emplace_back(info.name);
  return names;
}

TEST(MethodPropertyCheck, SomeMethodIsRegistered) { ASSERT_FALSE(available_methods().empty()); }

// The property check must be able to fail: a trajectory that stops short of the last waypoint is caught.
TEST(MethodPropertyCheck, BrokenAnswersAreCaught) {
  const Problem problem = testing::make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  SolveResult result;
  result.trajectory = Trajectory(2);
  result.trajectory.append_piece(1.0, constant_acceleration_piece(Eigen::Vector2d(0, 0), Eigen::Vector2d(0.5, 0),
                                                                  Eigen::Vector2d(0, 0)));
  EXPECT_NE(first_broken_property(problem, result), "");
  PieceCoefficients nan_piece = PieceCoefficients::Zero(2, kMaxPieceDegree + 1);
  nan_piece(1, 3) = std::nan("");
  result.trajectory = Trajectory(2);
  result.trajectory.append_piece(1.0, nan_piece);
  EXPECT_NE(first_broken_property(problem, result), "");
}

class MethodProperties : public ::testing::TestWithParam<std::string> {};

TEST_P(MethodProperties, RandomProblemsGiveValidTrajectories) {
  const std::string& method = GetParam();
  const int problems = problem_count(method) / testing::kSanitizerStride;  // the first tenth under a sanitizer
  const testing::RandomProblemOptions options = property_problem_options();
  int usable = 0, allowed_failures = 0, fallbacks = 0, reported = 0;
  for (int seed = 0; seed < problems; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const Problem problem = testing::random_problem(rng, options);
    const SolveResult result = solve(problem, method);
    if (!result.is_usable()) {
      if (is_allowed_failure(method, problem, result.status)) {
        ++allowed_failures;
        continue;
      }
      ADD_FAILURE() << "method " << method << ", seed " << seed << ": failed: " << result.status;
      if (++reported >= 10) break;
      continue;
    }
    ++usable;
    fallbacks += result.termination == Termination::fallback ? 1 : 0;
    if (const std::string broken = first_broken_property(problem, result); !broken.empty()) {
      ADD_FAILURE() << "method " << method << ", seed " << seed << ": " << broken;
      if (++reported >= 10) break;
    }
  }
  RecordProperty("usable", usable);
  RecordProperty("allowed_failures", allowed_failures);
  RecordProperty("fallbacks", fallbacks);
  std::cout << method << ": " << problems << " problems, " << usable << " usable (" << fallbacks << " fallbacks), "
            << allowed_failures << " allowed failures\n";
}

// Jerk-limited random problems: every method answers honestly (a valid jerk-limited trajectory, or a named failure),
// and the methods that declare they meet jerk limits do so on most problems.
TEST_P(MethodProperties, JerkLimitedProblemsGiveValidTrajectoriesOrSaySo) {
  const std::string& method = GetParam();
  const int problems = problem_count(method) / 5;
  testing::RandomProblemOptions options = property_problem_options();
  options.jerk_share = 1.0;
  int usable = 0, reported = 0;
  for (int seed = 0; seed < problems; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const Problem problem = testing::random_problem(rng, options);
    ASSERT_TRUE(problem.limits.has_jerk());
    const SolveResult result = solve(problem, method);
    if (!result.is_usable()) {
      if (is_allowed_jerk_limited_failure(method, problem, result.status)) continue;
      ADD_FAILURE() << "method " << method << ", seed " << seed << ": failed: " << result.status;
      if (++reported >= 10) break;
      continue;
    }
    ++usable;
    if (const std::string broken = first_broken_property(problem, result); !broken.empty()) {
      ADD_FAILURE() << "method " << method << ", seed " << seed << ": " << broken;
      if (++reported >= 10) break;
    }
  }
  if (!meets_jerk_limits(method)) {
    EXPECT_EQ(usable, 0);
  }
  if (method == "quintic-stop") {
    EXPECT_GT(usable, problems / 2);
  }
  std::cout << method << " with jerk limits: " << problems << " problems, " << usable << " usable\n";
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(EveryMethod, MethodProperties, ::testing::ValuesIn(registered_method_names()), test_name);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(MethodProperties);  // an empty table fails SomeMethodIsRegistered

}  // namespace
}  // namespace toptraj
