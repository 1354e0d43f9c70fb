// Tests of the trapezoid-stop method through toptraj::solve: the lecture example, and seeded random problems
// (rest to rest and with boundary velocities) that must succeed, pass the exact check, stop exactly at every
// waypoint and, rest to rest, run straight at the minimum time of each line.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "test_support.hpp"
#include "toptraj/bang_coast_bang.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

using testing::kExact;

/// [rad] distance allowed between the trajectory and a waypoint it stops at (rounding only).
constexpr double kWaypointRounding = 1e-12;

int random_case_count() { return std::getenv("TOPTRAJ_LONG_TESTS") != nullptr ? 20000 : 2000; }

// The minimum time of segment i on its line, computed here from the path limits of §4.
double straight_segment_minimum_time(const Problem& problem, int segment) {
  const Eigen::VectorXd displacement = problem.waypoint(segment + 1) - problem.waypoint(segment);
  const Eigen::VectorXd direction = displacement.normalized();
  double velocity_limit = INFINITY, acceleration_limit = INFINITY;
  for (int j = 0; j < problem.joint_count(); ++j) {
    if (direction(j) == 0.0) continue;
    velocity_limit = std::min(velocity_limit, problem.limits.velocity(j) / std::abs(direction(j)));
    acceleration_limit = std::min(acceleration_limit, problem.limits.acceleration(j) / std::abs(direction(j)));
  }
  return minimum_time_profile({displacement.norm(), 0.0, 0.0, velocity_limit, acceleration_limit}).duration();
}

void expect_stops_at_every_waypoint(const Problem& problem, const SolveResult& result, const std::string& context) {
  const std::vector<double>& times = result.trajectory.waypoint_times();
  ASSERT_EQ(static_cast<int>(times.size()), problem.waypoint_count()) << context;
  EXPECT_EQ(times.front(), 0.0) << context;
  EXPECT_NEAR(times.back(), result.trajectory.duration(), kExact * std::max(1.0, times.back())) << context;
  const double scale = std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff());
  for (int i = 0; i < problem.waypoint_count(); ++i) {
    EXPECT_LE((result.trajectory.position_at(times[i]) - problem.waypoint(i)).norm(), kWaypointRounding * scale) << context << " waypoint " << i;
    if (i > 0 && i + 1 < problem.waypoint_count()) {
      EXPECT_LE(result.trajectory.velocity_at(times[i]).norm(), 1e-12 * problem.limits.velocity.maxCoeff()) << context << " waypoint " << i;
    }
  }
  EXPECT_LE(result.check.max_deviation, kWaypointRounding * scale) << context;
}

TEST(TrapezoidStop, IsRegistered) {
  EXPECT_TRUE(is_known_method("trapezoid-stop"));
}

TEST(TrapezoidStop, LectureExample1) {
  // §3 Example 1: q 1 -> 3 at rest with vM = aM = 1: T = 3 s.
  const Problem problem = testing::make_problem({{1.0}, {3.0}}, {1.0}, {1.0});
  const SolveResult result = solve(problem, "trapezoid-stop");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 3.0, kExact);
  EXPECT_NEAR(result.trajectory.position_at(1.5)(0), 2.0, kExact);
}

TEST(TrapezoidStop, TwoSegmentsAddTheirMinimumTimes) {
  // 0 -> 2 (Example 1, 3 s), then 2 -> 0 (again 3 s); the middle waypoint is passed at rest at t = 3.
  const Problem problem = testing::make_problem({{0.0}, {2.0}, {0.0}}, {1.0}, {1.0});
  const SolveResult result = solve(problem, "trapezoid-stop");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 6.0, kExact);
  ASSERT_EQ(result.trajectory.waypoint_times().size(), 3u);
  EXPECT_NEAR(result.trajectory.waypoint_times()[1], 3.0, kExact);
}

TEST(TrapezoidStop, RandomRestToRestProblemsRunStraightAtEachLinesMinimumTime) {
  std::mt19937_64 rng(314);
  const int cases = random_case_count();
  for (int k = 0; k < cases; ++k) {
    const Problem problem = testing::random_problem(rng);
    const std::string context = "case " + std::to_string(k);
    const SolveResult result = solve(problem, "trapezoid-stop");
    ASSERT_EQ(result.termination, Termination::success) << context << ": " << result.status;
    expect_stops_at_every_waypoint(problem, result, context);
    double expected_duration = 0.0;
    for (int segment = 0; segment < problem.segment_count(); ++segment)
      expected_duration += straight_segment_minimum_time(problem, segment);
    EXPECT_NEAR(result.trajectory.duration(), expected_duration, 1e-12 * expected_duration) << context;
    // Straight: between consecutive waypoint times the velocity stays parallel to the segment.
    const std::vector<double>& times = result.trajectory.waypoint_times();
    for (int segment = 0; segment < problem.segment_count(); ++segment) {
      const Eigen::VectorXd direction = (problem.waypoint(segment + 1) - problem.waypoint(segment)).normalized();
      for (const double fraction : {0.13, 0.5, 0.77}) {
        const Eigen::VectorXd velocity = result.trajectory.velocity_at(times[segment] + fraction * (times[segment + 1] - times[segment]));
        EXPECT_LE((velocity - velocity.dot(direction) * direction).norm(), 1e-12 * (1.0 + velocity.norm())) << context;
      }
    }
    // A rest-to-rest cubic per segment also runs straight within the same limits, so it cannot be faster.
    if (is_known_method("cubic-stop")) {
      const SolveResult cubic = solve(problem, "cubic-stop");
      if (cubic.is_usable()) {
        EXPECT_LE(result.trajectory.duration(), cubic.trajectory.duration() * (1.0 + 1e-12)) << context;
      }
    }
  }
}

TEST(TrapezoidStop, RandomProblemsWithBoundaryVelocitiesSucceed) {
  std::mt19937_64 rng(2718);
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.8;
  const int cases = random_case_count();
  int with_velocities = 0;
  for (int k = 0; k < cases; ++k) {
    const Problem problem = testing::random_problem(rng, options);
    const std::string context = "case " + std::to_string(k);
    if (problem.start_velocity.norm() > 0.0) ++with_velocities;
    const SolveResult result = solve(problem, "trapezoid-stop");
    ASSERT_EQ(result.termination, Termination::success) << context << ": " << result.status;
    EXPECT_LE(result.check.max_velocity_ratio, 1.0 + testing::kLimitRatioSlack) << context;
    EXPECT_LE(result.check.max_acceleration_ratio, 1.0 + testing::kLimitRatioSlack) << context;
    EXPECT_LE(result.check.start_velocity_error, 1e-12 * problem.limits.velocity.maxCoeff()) << context;
    EXPECT_LE(result.check.end_velocity_error, 1e-12 * problem.limits.velocity.maxCoeff()) << context;
    expect_stops_at_every_waypoint(problem, result, context);
  }
  EXPECT_GT(with_velocities, cases / 2);
}

// A ramp of a few ulps of a long segment's duration can still change the speed by far more than a rounding. The
// fuzzer's problem (session 15): joint 2 crosses 262,144 rad at its 1.5e-5 rad/s limit, so the middle segments last
// 1.7e10 s, and its ramps of 1.5e-5 s at 1 rad/s^2 were below 4 ulps of that (1.53e-5 s). They were left out of the
// trajectory, which then stepped by 3.05e-5 rad/s at the waypoint between them, and the exact check rejected it.
TEST(TrapezoidStop, ShortRampsOnAVeryLongSegmentAreKept) {
  const Problem problem = testing::fuzz_problem_with_short_ramps_on_very_long_segments();
  const SolveResult result = solve(problem, "trapezoid-stop");
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_LE(result.check.max_velocity_jump, 1e-12);  // 3.05e-5 rad/s before
  expect_stops_at_every_waypoint(problem, result, "fuzz finding");
}

}  // namespace
}  // namespace toptraj
