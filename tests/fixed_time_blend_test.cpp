#include "toptraj/fixed_time_blend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>
#include <string>

#include "soak/sampled_check.hpp"
#include "soak/soak_problems.hpp"
#include "test_support.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kLimitRatioSlack;
using testing::make_problem;

/// Allowed rounding on times, speeds and positions computed in closed form below.
constexpr double kClosedForm = 1e-9;
/// The notes' predefined blend half time (§2.4: "0.1s on each side of the waypoint").
constexpr double kHalfTime = 0.1;

// The blend of this law is the quintic of eq. 22 with zero end accelerations between two constant velocities;
// its velocity is a smoothstep, so its acceleration peaks at 1.5 |dv| / T in the middle of the window, and at a
// symmetric right-angle corner with speed s on both sides and half window h it passes the corner at
// (3/16) sqrt(2) h s, also in the middle. A rest-to-rest blend over T reaches speed s with T >= 1.5 s / a.
constexpr double kPeakAccelerationFactor = 1.5;
const double kRightAngleCutFactor = 3.0 / 16.0 * std::sqrt(2.0);

FixedTimeBlendResult run_law(const Problem& problem, double half_time = kHalfTime) {
  FixedTimeBlendResult result = fixed_time_blend(problem, half_time);
  EXPECT_TRUE(result.status.is_ok()) << result.status.message();
  return result;
}

void expect_valid(const Trajectory& trajectory, const Problem& problem) {
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "");
}

TEST(FixedTimeBlend, SquareCornerIsCutWithinTheToleranceAtTheSpeedWhereCutAndAccelerationBothBind) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  const FixedTimeBlendResult result = run_law(problem);
  const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "");
  EXPECT_LE(check.max_deviation, problem.tolerance + 1e-9);
  // With the predefined 0.1 s the corner at full speed would need 7.5x the acceleration limit, and a window
  // long enough for the acceleration (h >= 0.75 s / a) would cut by more than 0.05: both bind, so
  // 0.75 s / a = h and (3/16) sqrt(2) h s = tolerance.
  const double speed = std::sqrt(problem.tolerance * 1.0 / (kPeakAccelerationFactor / 2.0 * kRightAngleCutFactor));
  ASSERT_EQ(result.segment_speeds.size(), 2u);
  EXPECT_NEAR(result.segment_speeds[0], speed, kClosedForm);
  EXPECT_NEAR(result.segment_speeds[1], speed, kClosedForm);
  EXPECT_NEAR(result.blend_half_times[1], kPeakAccelerationFactor / 2.0 * speed, kClosedForm);
  EXPECT_NEAR(check.max_deviation, problem.tolerance, kClosedForm);
  EXPECT_NEAR(check.max_acceleration_ratio, 1.0, kClosedForm);
  // Rest blends at both ends last 1.5 s / a and cover half the distance a constant speed would.
  EXPECT_NEAR(result.trajectory.duration(), 2.0 / speed + kPeakAccelerationFactor * speed, kClosedForm);
  EXPECT_FALSE(result.stops[1]);
}

TEST(FixedTimeBlend, CollinearWaypointPassesAtFullSpeedEvenWithZeroTolerance) {
  const Problem problem = make_problem({{0, 0}, {1, 1}, {2, 2}}, {1, 1}, {1, 1}, 0.0);
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  const double path_speed_limit = std::sqrt(2.0);  // each joint at its limit 1 along (1,1)/sqrt(2)
  EXPECT_FALSE(result.stops[1]);
  EXPECT_NEAR(result.segment_speeds[0], path_speed_limit, kClosedForm);
  EXPECT_NEAR(result.segment_speeds[1], path_speed_limit, kClosedForm);
  EXPECT_NEAR(result.blend_half_times[1], kHalfTime, kClosedForm);  // nothing to re-time: the predefined time
  const double waypoint_time = result.trajectory.waypoint_times()[1];
  EXPECT_NEAR((result.trajectory.position_at(waypoint_time) - problem.waypoint(1)).norm(), 0.0, kClosedForm);
  EXPECT_NEAR(result.trajectory.velocity_at(waypoint_time)(0), 1.0, kClosedForm);
  EXPECT_NEAR(result.trajectory.velocity_at(waypoint_time)(1), 1.0, kClosedForm);
  // Length 2 sqrt(2) at sqrt(2), plus half of each 1.5 s rest blend.
  EXPECT_NEAR(result.trajectory.duration(), 2.0 + kPeakAccelerationFactor, kClosedForm);
}

TEST(FixedTimeBlend, ZeroToleranceAtARealCornerStopsThere) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0);
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  EXPECT_TRUE(result.stops[1]);
  const double stop_time = result.trajectory.waypoint_times()[1];
  EXPECT_NEAR((result.trajectory.position_at(stop_time) - problem.waypoint(1)).norm(), 0.0, kClosedForm);
  EXPECT_NEAR(result.trajectory.velocity_at(stop_time).norm(), 0.0, kClosedForm);
  // Each unit segment is two rest blends with no coast: s * T = 1 with T = 1.5 s, i.e. 2 T = 2 sqrt(1.5).
  EXPECT_NEAR(result.segment_speeds[0], std::sqrt(1.0 / kPeakAccelerationFactor), kClosedForm);
  EXPECT_NEAR(result.trajectory.duration(), 4.0 * std::sqrt(kPeakAccelerationFactor), kClosedForm);
}

TEST(FixedTimeBlend, CornerWhosePassWouldCrawlBecomesAStop) {
  // Cutting a right angle by at most 1e-4 would hold both segments at sqrt(1e-4 / 0.1989) = 0.022 rad/s (89 s);
  // stopping takes the tolerance-0 time 4 sqrt(1.5) = 4.9 s, so the corner is tried as a stop and kept.
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 1e-4);
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  EXPECT_TRUE(result.stops[1]);
  EXPECT_FALSE(result.stopped_everywhere);
  EXPECT_NEAR(result.trajectory.duration(), 4.0 * std::sqrt(kPeakAccelerationFactor), kClosedForm);
}

TEST(FixedTimeBlend, SingleJointRestToRestCoastsAtTheLimit) {
  const Problem problem = make_problem({{1}, {3}}, {1}, {1});
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  EXPECT_NEAR(result.segment_speeds[0], 1.0, kClosedForm);
  // 2 rad at 1 rad/s plus half of each 1.5 s ramp: 3.5 s, against 3 s for bang-coast-bang (§3, example 1).
  EXPECT_NEAR(result.trajectory.duration(), 3.5, kClosedForm);
  EXPECT_NEAR(check_trajectory(result.trajectory, problem).max_acceleration_ratio, 1.0, kClosedForm);
}

// A rest blend over T reaching speed s has jerk 6 s / T^2 at its ends (the smoothstep's third derivative), so
// a jerk limit J needs T >= sqrt(6 s / J); here it binds (1.5 s / a = 0.015 s, sqrt(6 / 1) = 2.45 s).
TEST(FixedTimeBlend, SingleJointRestToRestMeetsAJerkLimit) {
  Problem problem = make_problem({{0}, {10}}, {1}, {100});
  problem.limits.jerk = Eigen::VectorXd::Constant(1, 1.0);
  const FixedTimeBlendResult result = run_law(problem);
  const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "");
  EXPECT_NEAR(result.segment_speeds[0], 1.0, kClosedForm);
  EXPECT_NEAR(check.max_jerk_ratio, 1.0, kClosedForm);
  EXPECT_LE(check.max_acceleration_jump, kClosedForm);
  // The two blends cover s T between them in 2 T: 10 rad at 1 rad/s plus T.
  EXPECT_NEAR(result.trajectory.duration(), 10.0 + std::sqrt(6.0), kClosedForm);
}

// Corners where the jerk, not the acceleration, sets the blend window, and random problems with jerk limits: the
// re-timing meets every jerk limit, so the exact check passes with continuous acceleration, zero at both ends.
TEST(FixedTimeBlend, RandomJerkLimitedProblemsPassTheExactCheck) {
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.3;
  options.jerk_share = 1.0;
  int stopped_everywhere = 0;
  const int problems = 400;
  for (int seed = 0; seed < problems; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(50000 + seed));
    const Problem problem = testing::random_problem(rng, options);
    ASSERT_TRUE(problem.limits.has_jerk());
    const FixedTimeBlendResult result = fixed_time_blend(problem, kHalfTime);
    ASSERT_TRUE(result.status.is_ok()) << "seed " << seed << ": " << result.status.message();
    const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
    ASSERT_EQ(check.first_failure(problem), "") << "seed " << seed;
    stopped_everywhere += result.stopped_everywhere ? 1 : 0;
  }
  EXPECT_LE(stopped_everywhere, problems / 100) << stopped_everywhere << " of " << problems;
}

TEST(FixedTimeBlend, GentleCornerKeepsThePredefinedBlendTime) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {2, 0.1}}, {1, 1}, {1, 1}, 0.3);
  for (const double half_time : {0.1, 0.2}) {
    const FixedTimeBlendResult result = run_law(problem, half_time);
    expect_valid(result.trajectory, problem);
    EXPECT_NEAR(result.blend_half_times[1], half_time, kClosedForm) << "half time " << half_time;
    const double middle = result.trajectory.waypoint_times()[1];
    EXPECT_NEAR(result.trajectory.piece_duration(result.trajectory.piece_index_at(middle)), 2.0 * half_time,
                kClosedForm);
  }
}

TEST(FixedTimeBlend, ShortSegmentSlowsDownSoThatItsBlendWindowsDoNotOverlap) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 0.05}, {2, 0.05}}, {1, 1}, {10, 10}, 0.2);
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  const double short_length = 0.05;
  EXPECT_LE(result.segment_speeds[1] * (result.blend_half_times[1] + result.blend_half_times[2]),
            short_length * (1.0 + 1e-12));
  EXPECT_LT(result.segment_speeds[1], 0.5);  // far below its speed limit of 1
}

TEST(FixedTimeBlend, MovingStartAndEndAreMetExactly) {
  Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 2}, {1, 3}, 0.1);
  problem.start_velocity = Eigen::Vector2d(0.0, 1.5);  // across the first segment
  problem.end_velocity = Eigen::Vector2d(-0.8, 0.5);   // partly backwards
  const FixedTimeBlendResult result = run_law(problem);
  const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "");
  EXPECT_LE(check.start_velocity_error, kClosedForm);
  EXPECT_LE(check.end_velocity_error, kClosedForm);
  EXPECT_LE(check.end_position_error, kClosedForm);
}

TEST(FixedTimeBlend, StartVelocityTowardsANearWaypointOvershootsAndComesBack) {
  Problem problem = make_problem({{0}, {0.01}}, {1}, {1});
  problem.start_velocity = Eigen::VectorXd::Constant(1, 1.0);  // braking distance 0.5 >> 0.01
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
}

TEST(FixedTimeBlend, AccelerationIsContinuous) {
  const Problem problem = make_problem({{0, 0, 0}, {1, 0.5, 0}, {0.2, 1, 0.3}, {1, 1, 1}}, {1, 2, 1}, {1, 1, 3}, 0.1);
  const FixedTimeBlendResult result = run_law(problem);
  const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "");
  EXPECT_LE(check.max_acceleration_jump, kClosedForm);  // every blend starts and ends with zero acceleration
}

TEST(FixedTimeBlend, InvalidArgumentsThrowNamingTheArgument) {
  const Problem problem = make_problem({{0, 0}, {1, 0}}, {1, 1}, {1, 1});
  for (const double half_time : {0.0, -0.1, std::nan("")}) {
    try {
      fixed_time_blend(problem, half_time);
      ADD_FAILURE() << "no exception for half time " << half_time;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("blend_half_time"), std::string::npos) << error.what();
    }
  }
  Problem bad_limit = problem;
  bad_limit.limits.velocity(1) = -1.0;
  try {
    fixed_time_blend(bad_limit, kHalfTime);
    ADD_FAILURE() << "no exception for a negative velocity limit";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("limits.velocity[1]"), std::string::npos) << error.what();
  }
  const Problem repeated = make_problem({{0, 0}, {1, 0}, {1, 0}}, {1, 1}, {1, 1});
  EXPECT_THROW(fixed_time_blend(repeated, kHalfTime), std::invalid_argument);
}

TEST(FixedTimeBlend, MethodSetsWaypointTimesAndPassesTheCheck) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, {1, 1}, {1, 1}, 0.05);
  const SolveResult result = solve(problem, "blend-fixed");
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_EQ(result.termination, Termination::success);
  ASSERT_EQ(result.trajectory.waypoint_times().size(), 4u);
  for (int i = 0; i + 1 < 4; ++i)
    EXPECT_LT(result.trajectory.waypoint_times()[i], result.trajectory.waypoint_times()[i + 1]);
  EXPECT_LE(result.check.max_velocity_ratio, 1.0 + kLimitRatioSlack);
}

// Regressions: seeds whose passing plan once failed and fell back to stopping everywhere: 87 (a velocity
// ratio of 1 + 1e-16 skipped the window update), 17381 (tolerance 3e-6: the exact cut's rounding jitter kept the
// windows changing), 6913 (a moving end: window, line and speed crept towards each other for 200 rounds).
TEST(FixedTimeBlend, FormerFallbackSeedsPassTheirCorners) {
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.5;
  for (const int seed : {87, 6913, 15132, 17381, 19004}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const Problem problem = testing::random_problem(rng, options);
    const FixedTimeBlendResult result = run_law(problem);
    EXPECT_FALSE(result.stopped_everywhere) << "seed " << seed;
    expect_valid(result.trajectory, problem);
  }
}

TEST(FixedTimeBlend, LongPathPassesTheExactCheck) {
  testing::RandomProblemOptions options;
  options.min_waypoints = options.max_waypoints = 2000;
  options.min_joints = options.max_joints = 6;
  std::mt19937_64 rng(1);
  Problem problem = testing::random_problem(rng, options);
  problem.tolerance = 0.1;
  const FixedTimeBlendResult result = run_law(problem);
  expect_valid(result.trajectory, problem);
  EXPECT_FALSE(result.stopped_everywhere);
}

// Seeded random problems: the law's own answer must pass the exact check, keep every speed within its
// line's limit, and fit its blend windows on its segments.
TEST(FixedTimeBlend, RandomProblemsPassTheExactCheck) {
  const bool long_run = std::getenv("TOPTRAJ_LONG_TESTS") != nullptr && std::string(std::getenv("TOPTRAJ_LONG_TESTS")) == "1";
  const int problems = long_run ? 20000 : 1500;
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.5;
  options.collinear_share = 0.2;
  int stopped_everywhere = 0;
  for (int seed = 0; seed < problems; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    const Problem problem = testing::random_problem(rng, options);
    const FixedTimeBlendResult result = fixed_time_blend(problem, kHalfTime);
    ASSERT_TRUE(result.status.is_ok()) << "seed " << seed << ": " << result.status.message();
    const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
    ASSERT_EQ(check.first_failure(problem), "") << "seed " << seed;
    ASSERT_LE(check.max_acceleration_jump, 1e-9 * problem.limits.acceleration.maxCoeff()) << "seed " << seed;
    for (int k = 1; k + 1 < problem.waypoint_count(); ++k) {
      if (!result.stops[k]) continue;  // a stop is at rest exactly at its waypoint
      const double stop_time = result.trajectory.waypoint_times()[k];
      ASSERT_LE((result.trajectory.position_at(stop_time) - problem.waypoint(k)).norm(), kClosedForm) << "seed " << seed;
      ASSERT_LE(result.trajectory.velocity_at(stop_time).norm(), kClosedForm) << "seed " << seed;
    }
    for (int i = 1; i + 2 < problem.waypoint_count(); ++i) {  // interior segments run waypoint to waypoint
      if (result.stops[i] || result.stops[i + 1]) continue;
      const double length = (problem.waypoint(i + 1) - problem.waypoint(i)).norm();
      ASSERT_LE(result.segment_speeds[i] * (result.blend_half_times[i] + result.blend_half_times[i + 1]),
                length * (1.0 + 1e-9))
          << "seed " << seed << " segment " << i;
    }
    stopped_everywhere += result.stopped_everywhere ? 1 : 0;
  }
  // The fallback to stopping everywhere is allowed but must stay rare.
  EXPECT_LE(stopped_everywhere, problems / 100) << stopped_everywhere << " of " << problems;
}

// Soak seed 9, problem 192109 (2 joints, 33 waypoints, tolerance 5.9e-8 rad): joint 1 runs at its velocity limit of
// 3.3e-4 rad/s on every segment and ends at it, over 8.5e5 s, at positions of ~1e2 rad. Blends spanning 3e-5 rad
// took their distance as a difference of such positions, and its rounding bent joint 1's velocity to 1 + 2.9e-9 of
// the limit in the last one, with and without the stops: the method failed. The blend's distance is now its own.
TEST(FixedTimeBlend, ShortBlendsFarFromTheOriginKeepAVelocityAtItsLimit) {
  const Problem problem = soak::draw_soak_problem(9, 192109).problem;
  const SolveResult result = solve(problem, "blend-fixed");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_LE(result.check.max_velocity_ratio, 1.0 + 1e-12);
}

// Soak seed 9, problem 619807 (1 joint, 44 waypoints, near-repeated, tolerance 8.7e-9 rad): at the turn-back corner
// 0.902276 -> 0.90227597 the passing plan turned back 1.1e-8 rad short of the corner, crept down to the next
// waypoint and crossed the corner's position on its way up. The exact check counted that crossing as the corner's
// passage and the plan came out `ok`; the sampled check, which searches the waypoints in order, found the next
// waypoint after the corner missed. The exact check now keeps the order, and both agree on what is returned.
// The law had taken that corner's cut as 8.3e-9 rad, from the value of the expanded squared distance, whose terms
// (the blend moves 0.2 rad) swamp a square of 1e-16; from the differences themselves it is 1.1e-8 rad, so the law
// now narrows that blend and the passing plan holds the tolerance instead of falling back to a stop everywhere.
TEST(FixedTimeBlend, ATurnBackCornerCutByMoreThanTheToleranceIsNotReturned) {
  const Problem problem = soak::draw_soak_problem(9, 619807).problem;
  const SolveResult result = solve(problem, "blend-fixed");
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_EQ(soak::sampled_check_failure(result.trajectory, problem.with_defaults()), "") << result.status;
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_LE(result.check.max_deviation, problem.tolerance) << result.status;
}

// A corner's windows come from its blend at a half window of 1 s, not from the current blend: computed through the
// current window, the cut's rounding at tolerances of 1e-8 rad and below moved them from round to round and the
// passing plan never settled (soak seed 9, problem 40, tolerance 2.2e-8 rad: 200 rounds, then the fallback). And
// whether a corner is cut at all no longer depends on its window: at a tolerance below the former absolute
// threshold of 1e-12 rad (problem 25, 3.0e-13 rad) two windows swung between the cut's and the predefined one.
TEST(FixedTimeBlend, CornerWindowsAtTinyTolerancesSettle) {
  for (const std::int64_t index : {40, 25}) {
    const Problem problem = soak::draw_soak_problem(9, index).problem;
    const FixedTimeBlendResult result = fixed_time_blend(problem, SolveOptions{}.blend_fixed_half_time);
    ASSERT_TRUE(result.status) << index << ": " << result.status.message();
    EXPECT_FALSE(result.stopped_everywhere) << index << ": " << result.passing_failure;
  }
}

// Passing a corner within a tolerance of 1e-7 rad needs its segments slowed to about sqrt(8 tol amax), so a plan
// that passes the corners can take far longer than stopping at each waypoint; the law returns the shorter (soak seed
// 9, problem 60, tolerance 8.7e-8 rad: the passing plan took 7,664 s, stopping at every waypoint takes 12.7 s).
TEST(FixedTimeBlend, NeverSlowerThanStoppingAtEveryTurningWaypoint) {
  const Problem problem = soak::draw_soak_problem(9, 60).problem;
  Problem stopping = problem;
  stopping.tolerance = 0.0;  // a stop wherever the path turns
  const FixedTimeBlendResult result = fixed_time_blend(problem, SolveOptions{}.blend_fixed_half_time);
  const FixedTimeBlendResult stopped = fixed_time_blend(stopping, SolveOptions{}.blend_fixed_half_time);
  ASSERT_TRUE(result.status) << result.status.message();
  ASSERT_TRUE(stopped.status) << stopped.status.message();
  EXPECT_FALSE(result.stopped_everywhere) << result.passing_failure;
  EXPECT_LE(result.trajectory.duration(), stopped.trajectory.duration() * (1.0 + 1e-12));
}

// Where neighbouring corners bind together the speeds they share converge geometrically, slowly: soak seed 9,
// problems 5971, 7736 and 9826 need 200-438 rounds per phase. With a limit of 200 they stopped at every waypoint
// (28.5, 20.0 and 40.8 s instead of 21.5, 13.1 and 24.4 s).
TEST(FixedTimeBlend, SlowlyConvergingSpeedsSettleWithinTheRoundLimit) {
  for (const std::int64_t index : {5971, 7736, 9826}) {
    const Problem problem = soak::draw_soak_problem(9, index).problem;
    const FixedTimeBlendResult result = fixed_time_blend(problem, SolveOptions{}.blend_fixed_half_time);
    ASSERT_TRUE(result.status) << index << ": " << result.status.message();
    EXPECT_FALSE(result.stopped_everywhere) << index << ": " << result.passing_failure;
  }
}

}  // namespace
}  // namespace toptraj
