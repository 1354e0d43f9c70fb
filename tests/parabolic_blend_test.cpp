#include "toptraj/parabolic_blend.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "test_support.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kExact;
using testing::kLimitRatioSlack;
using testing::make_problem;

// Rounding allowed on durations computed through a chain of square roots and sums.
constexpr double kDurationRounding = 1e-9;
// Largest position jump allowed at a breakpoint of a 10,000-waypoint trajectory (no drift).
constexpr double kNoDrift = 1e-9;
// Relative rounding allowed between a blend's duration and max_j |dv_j| / amax_j recomputed here.
constexpr double kBlendDurationRounding = 1e-12;

constexpr SegmentSpeeds kBothVariants[] = {SegmentSpeeds::constant, SegmentSpeeds::ramped};

std::string name_of(SegmentSpeeds speeds) { return speeds == SegmentSpeeds::constant ? "constant" : "ramped"; }

bool long_tests() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string(value) == "1";
}

void expect_valid(const Trajectory& trajectory, const Problem& problem) {
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);
  EXPECT_LE(check.max_velocity_ratio, 1.0 + kLimitRatioSlack);
  EXPECT_LE(check.max_acceleration_ratio, 1.0 + kLimitRatioSlack);
  EXPECT_LE(check.max_deviation, problem.tolerance + 1e-9);
}

/// Empty when every exact-check property holds for a law's answer: limits, boundary states, tolerance.
std::string first_broken_check(const Problem& problem, const TrajectoryCheck& check) {
  if (!check.passes(problem)) return check.first_failure(problem);
  if (!(check.max_velocity_ratio <= 1.0 + kLimitRatioSlack)) return "velocity ratio " + std::to_string(check.max_velocity_ratio);
  if (!(check.max_acceleration_ratio <= 1.0 + kLimitRatioSlack))
    return "acceleration ratio " + std::to_string(check.max_acceleration_ratio);
  if (!(check.max_deviation <= problem.tolerance + 1e-9)) return "deviation " + std::to_string(check.max_deviation);
  if (!(check.start_velocity_error <= 1e-9 * std::max(1.0, problem.start_velocity.norm()))) return "start velocity";
  if (!(check.end_velocity_error <= 1e-9 * std::max(1.0, problem.end_velocity.norm()))) return "end velocity";
  if (!(check.start_position_error <= 1e-9) || !(check.end_position_error <= 1e-9)) return "boundary position";
  return "";
}

// Square corner (0,0) -> (1,0) -> (1,1), every limit 1, tolerance 0.05. Both lines have speed limit c = 1 and
// acceleration limit 1; at full speed the corner's velocity change is (-1, 1): t_b = 1 s and cut |dv| t_b / 8 =
// sqrt(2)/8. The tolerance scales both speeds by lambda = sqrt(0.05 / (sqrt(2)/8)) = sqrt(0.4 / sqrt(2)) = 0.5318.
//
// Constant speeds (textbook LSPB): both segments run at lambda throughout; the blend lasts lambda s (joint speeds
// change by lambda at acceleration 1). Each segment ramps from rest to lambda (lambda s, lambda^2/2 rad, eqs. 23-24),
// gives the blend its share lambda * lambda / 2 and coasts the rest, (1 - lambda^2) / lambda s (eq. 29): a segment
// takes 1 / lambda s, and T = 2 / lambda + lambda = 4.2924 s.
TEST(ParabolicBlend, SquareCornerWithConstantSpeedsMatchesTheHandComputation) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  const double lambda = std::sqrt(0.4 / std::sqrt(2.0));
  const double expected = 2.0 / lambda + lambda;
  EXPECT_NEAR(expected, 4.29, 0.005);
  const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::constant);
  EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
  ASSERT_EQ(solution.plan.corners.size(), 1u);
  EXPECT_NEAR(solution.plan.corners[0].entry_speed, lambda, kExact);
  EXPECT_NEAR(solution.plan.corners[0].exit_speed, lambda, kExact);
  EXPECT_NEAR(solution.plan.corners[0].duration, lambda, kExact);
  EXPECT_NEAR(solution.plan.segments[0].peak_speed, lambda, kExact);
  EXPECT_NEAR(solution.plan.segments[1].peak_speed, lambda, kExact);
  EXPECT_NEAR(solution.duration, expected, kDurationRounding);
  EXPECT_NEAR(solution.trajectory.duration(), expected, kDurationRounding);
  // The default variant, and the one method `blend` runs.
  EXPECT_NEAR(parabolic_blend(problem).duration, expected, kDurationRounding);
  const SolveResult method = solve(problem, "blend");
  ASSERT_EQ(method.termination, Termination::success) << method.status;
  EXPECT_NEAR(method.trajectory.duration(), expected, kDurationRounding);

  const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
  expect_valid(solution.trajectory, problem);
  EXPECT_NEAR(check.max_deviation, 0.05, 1e-9);  // the tolerance is used in full
  EXPECT_NEAR(check.max_acceleration_ratio, 1.0, kExact);

  // The textbook law's weakness: a tight tolerance slows whole segments, not just the corner. With 0.01,
  // lambda = sqrt(0.08 / sqrt(2)) and T = 2 / lambda + lambda = 8.65 s, more than stopping (4 s, below).
  Problem tight = problem;
  tight.tolerance = 0.01;
  const double tight_lambda = std::sqrt(0.08 / std::sqrt(2.0));
  EXPECT_NEAR(parabolic_blend(tight, SegmentSpeeds::constant).duration, 2.0 / tight_lambda + tight_lambda, kDurationRounding);
}

// Far below the segment lengths the tolerance would make the textbook law crawl: tolerance 1e-8 gives lambda =
// sqrt(8e-8 / sqrt(2)) = 2.4e-4 rad/s and 2 / lambda + lambda = 8409 s, while each segment alone, rest to rest at
// limits 1, takes 1 + 1 = 2 s (and lambda * 2 s is below 1 / 1000 of its length 1 rad). The law stops at the
// corner: two rest-to-rest segments, 4 s. At 1e-300 (speeds 1e-150, segments 1e150 s, which the trajectory's
// breakpoints could not even hold) the same.
TEST(ParabolicBlend, ConstantSpeedsStopWhereTheToleranceWouldMakeThemCrawl) {
  for (const double tolerance : {1e-8, 1e-300}) {
    SCOPED_TRACE(tolerance);
    const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, tolerance);
    const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::constant);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    ASSERT_EQ(solution.plan.corners.size(), 1u);
    EXPECT_EQ(solution.plan.corners[0].duration, 0.0);
    EXPECT_EQ(solution.plan.corners[0].entry_speed, 0.0);
    EXPECT_NEAR(solution.duration, 4.0, kDurationRounding);
    expect_valid(solution.trajectory, problem);
    const SolveResult method = solve(problem, "blend");
    ASSERT_EQ(method.termination, Termination::success) << method.status;
    EXPECT_NEAR(method.trajectory.duration(), 4.0, kDurationRounding);
  }
  // Just below the factor the textbook plan stays: lambda * 2 s = 1.1 / 1000 rad, tolerance lambda^2 sqrt(2) / 8.
  const double lambda = 1.1 / 2000.0;
  const Problem slow = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, lambda * lambda * std::sqrt(2.0) / 8.0);
  EXPECT_NEAR(parabolic_blend(slow, SegmentSpeeds::constant).duration, 2.0 / lambda + lambda, 1e-6 * 2.0 / lambda);
}

// The smallest tolerance a double holds (4.9e-324) on a corner whose cut at full speed, 4 rad/s into a square corner at
// 1 rad/s^2, is 4 sqrt(2) * 4 / 8 = 2.8 rad: the quotient tolerance / cut underflows to 0. The constant law's speeds
// then rounded to 0, a plan that never arrives, and blend failed with an internal error (the fuzz finding kept as
// fuzz/regressions/solve/finding-blend-corner-speed-underflow-at-subnormal-tolerance: 1.3e9-rad segments at 4.2e-314).
// Every variant stops at the corner: two rest-to-rest segments of 100 rad, 100 / 4 + 4 / 1 = 29 s each.
TEST(ParabolicBlend, TheSmallestToleranceStopsAtTheCornerInsteadOfRoundingItsSpeedsToZero) {
  const Problem problem =
      make_problem({{0, 0}, {100, 0}, {100, 100}}, {4, 4}, {1, 1}, std::numeric_limits<double>::denorm_min());
  for (const SegmentSpeeds speeds : {SegmentSpeeds::constant, SegmentSpeeds::ramped, SegmentSpeeds::forward_backward}) {
    SCOPED_TRACE(static_cast<int>(speeds));
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    EXPECT_NEAR(solution.duration, 58.0, kDurationRounding);
    expect_valid(solution.trajectory, problem);
  }
  const SolveResult method = solve(problem, "blend");
  ASSERT_EQ(method.termination, Termination::success) << method.status;
  EXPECT_NEAR(method.trajectory.duration(), 58.0, kDurationRounding);
}

// Ramped speeds on the same corner: each segment ramps 0 -> 1 -> lambda (§3 case 1: ramps (2 - lambda^2)/2 plus the
// blend's share lambda^2/2 fill exactly its length 1, no coast), so T = 2 (1 + (1 - lambda)) + lambda = 4 - lambda =
// 3.468 s, shorter than the constant speeds' 4.29 s; blend() (blend-opt's warm start) is this plan.
TEST(ParabolicBlend, SquareCornerWithRampedSpeedsMatchesTheHandComputation) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  const double lambda = std::sqrt(0.05 / (std::sqrt(2.0) / 8.0));
  const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::ramped);
  EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
  ASSERT_EQ(solution.plan.corners.size(), 1u);
  EXPECT_NEAR(solution.plan.corners[0].entry_speed, lambda, kExact);
  EXPECT_NEAR(solution.plan.corners[0].exit_speed, lambda, kExact);
  EXPECT_NEAR(solution.plan.corners[0].duration, lambda, kExact);
  EXPECT_NEAR(solution.plan.segments[0].peak_speed, 1.0, kExact);
  EXPECT_NEAR(solution.duration, 4.0 - lambda, kDurationRounding);
  EXPECT_NEAR(solution.trajectory.duration(), 4.0 - lambda, kDurationRounding);
  EXPECT_LT(solution.duration, 2.0 / lambda + lambda);
  EXPECT_NEAR(plan_duration(problem, parabolic_blend_plan(problem, SegmentSpeeds::ramped)), 4.0 - lambda, kDurationRounding);

  const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
  expect_valid(solution.trajectory, problem);
  EXPECT_NEAR(check.max_deviation, 0.05, 1e-9);
  EXPECT_NEAR(check.max_acceleration_ratio, 1.0, kExact);
}

// A short segment between two corners has no room for full-speed blends. (0,0) -> (1,0) -> (1,0.25) -> (2,0.25),
// limits 1, tolerance 0.2. At full speeds the cuts fit (sqrt(2)/8 = 0.177), but the middle segment would need
// s_1 t_b / 2 at both ends with t_b = max(s_0, s_1) = 1: 1 rad > 0.25. It lowers its own speed: s_1 max(1, s_1) = 0.25,
// s_1 = 0.25. The corners then change velocity by (-1, 0.25): t_b = 1 s, cut sqrt(1.0625)/8 = 0.129 <= 0.2. The outer
// segments ramp from rest to 1 (1 s, 0.5 rad) and give the blend 0.5 rad: no coast; the middle one is all blend
// shares. T = 1 + 1 + 0 + 1 + 1 = 4 s.
TEST(ParabolicBlend, ShortSegmentLowersItsOwnConstantSpeed) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 0.25}, {2, 0.25}}, {1, 1}, {1, 1}, 0.2);
  const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::constant);
  EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
  ASSERT_EQ(solution.plan.corners.size(), 2u);
  EXPECT_NEAR(solution.plan.segments[0].peak_speed, 1.0, kExact);
  EXPECT_NEAR(solution.plan.segments[1].peak_speed, 0.25, kExact);
  EXPECT_NEAR(solution.plan.segments[2].peak_speed, 1.0, kExact);
  for (const CornerBlend& corner : solution.plan.corners) EXPECT_NEAR(corner.duration, 1.0, kExact);
  EXPECT_NEAR(solution.plan.corners[0].entry_speed, 1.0, kExact);
  EXPECT_NEAR(solution.plan.corners[0].exit_speed, 0.25, kExact);
  EXPECT_NEAR(solution.duration, 4.0, kDurationRounding);
  expect_valid(solution.trajectory, problem);
}

// Tolerance 0 at a real corner: the corner becomes two rest-to-rest trapezoids of 2 s (length 1, vM = aM = 1), in
// both variants.
TEST(ParabolicBlend, ZeroToleranceStopsAtTheCorner) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0);
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    EXPECT_EQ(solution.plan.corners[0].entry_speed, 0.0);
    EXPECT_EQ(solution.plan.corners[0].exit_speed, 0.0);
    EXPECT_EQ(solution.plan.corners[0].duration, 0.0);
    EXPECT_NEAR(solution.duration, 4.0, kDurationRounding);
    ASSERT_EQ(solution.trajectory.waypoint_times().size(), 3u);
    const double corner_time = solution.trajectory.waypoint_times()[1];
    EXPECT_NEAR(corner_time, 2.0, kDurationRounding);
    EXPECT_LT(solution.trajectory.velocity_at(corner_time).norm(), 1e-12);
    EXPECT_LT((solution.trajectory.position_at(corner_time) - problem.waypoint(1)).norm(), 1e-12);
    expect_valid(solution.trajectory, problem);
  }
}

// Collinear waypoints are passed at speed: (0,0) -> (1,0) -> (2,0) times like one segment of length 2,
// 1 s ramp + 1 s coast + 1 s ramp = 3 s (§3 case 1), even with tolerance 0, in both variants.
TEST(ParabolicBlend, CollinearWaypointsArePassedAtSpeed) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {2, 0}}, {1, 1}, {1, 1}, 0.0);
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    EXPECT_NEAR(solution.plan.corners[0].entry_speed, 1.0, kExact);
    EXPECT_NEAR(solution.plan.corners[0].exit_speed, 1.0, kExact);
    EXPECT_NEAR(solution.duration, 3.0, kDurationRounding);
    EXPECT_NEAR(solution.trajectory.velocity_at(solution.trajectory.waypoint_times()[1]).norm(), 1.0, kExact);
    expect_valid(solution.trajectory, problem);
  }
}

// Uneven spacing on a skew line in three joints (directions equal only up to rounding), tolerance 0: no stop.
// Along u = (1,2,3)/sqrt(14) with vmax (1,2,3), amax (1,1,1): c = sqrt(14), a = sqrt(14)/3, total length sqrt(14),
// split 0.3 : 0.05 : 0.65.
// - Ramped: the same as one segment (the ramps run through the corners).
// - Constant: one speed s across both collinear corners; the ramp from rest must fit in the first segment,
//   s^2 / (2a) <= 0.3 sqrt(14), so s = sqrt(2.8) (below c). T = s/a + L/s (eqs. 23-30) = 3/sqrt(5) + sqrt(5) = 8/sqrt(5).
TEST(ParabolicBlend, SkewCollinearWaypointsKeepOneConstantSpeedAcrossTheCorners) {
  const Problem skew = make_problem({{0, 0, 0}, {0.3, 0.6, 0.9}, {0.35, 0.7, 1.05}, {1, 2, 3}}, {1, 2, 3}, {1, 1, 1}, 0.0);
  const Problem one_segment = make_problem({{0, 0, 0}, {1, 2, 3}}, {1, 2, 3}, {1, 1, 1}, 0.0);

  const ParabolicBlendSolution ramped = parabolic_blend(skew, SegmentSpeeds::ramped);
  EXPECT_NEAR(ramped.duration, parabolic_blend(one_segment, SegmentSpeeds::ramped).duration, kDurationRounding);
  for (const CornerBlend& corner : ramped.plan.corners) EXPECT_GT(corner.entry_speed, 0.0);
  expect_valid(ramped.trajectory, skew);

  const ParabolicBlendSolution constant = parabolic_blend(skew, SegmentSpeeds::constant);
  EXPECT_EQ(plan_inconsistency(skew, constant.plan), "");
  const double speed = std::sqrt(2.8);
  for (const CornerBlend& corner : constant.plan.corners) {
    EXPECT_NEAR(corner.entry_speed, speed, kExact);
    EXPECT_NEAR(corner.exit_speed, speed, kExact);
    EXPECT_EQ(corner.duration, 0.0);
  }
  EXPECT_NEAR(constant.duration, 8.0 / std::sqrt(5.0), kDurationRounding);
  expect_valid(constant.trajectory, skew);
}

// One segment is the synchronized trapezoid in both variants, lecture §3 examples 1 and 2: 1 -> 3 rad with aM = 1
// takes 3 s at vM = 1 (case 1) and 2 sqrt(2) s at vM = 2 (case 2, vmax = sqrt(2)).
TEST(ParabolicBlend, SingleSegmentIsTheTrapezoid) {
  const Problem example_1 = make_problem({{1.0}, {3.0}}, {1.0}, {1.0});
  const Problem example_2 = make_problem({{1.0}, {3.0}}, {2.0}, {1.0});
  const Problem two_joints = make_problem({{0, 0}, {2, 1}}, {1, 1}, {1, 1});
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    const ParabolicBlendSolution slow = parabolic_blend(example_1, speeds);
    EXPECT_NEAR(slow.duration, 3.0, kDurationRounding);
    EXPECT_NEAR(slow.plan.segments[0].peak_speed, 1.0, kExact);
    expect_valid(slow.trajectory, example_1);
    const ParabolicBlendSolution fast = parabolic_blend(example_2, speeds);
    EXPECT_NEAR(fast.duration, 2.0 * std::sqrt(2.0), kDurationRounding);
    EXPECT_NEAR(fast.plan.segments[0].peak_speed, std::sqrt(2.0), kExact);
    expect_valid(fast.trajectory, example_2);

    // Two joints: the slower joint sets the line's limits, the other follows in ratio (§4).
    const double length = std::sqrt(5.0), speed_limit = length / 2.0, acceleration_limit = length / 2.0;
    // Case 1 along the line: speed_limit^2 / acceleration_limit = 1.118 <= length.
    const double expected = length / speed_limit + speed_limit / acceleration_limit;
    EXPECT_NEAR(parabolic_blend(two_joints, speeds).duration, expected, kDurationRounding);
  }
}

// Boundary velocities along the line, against it, and at the end: the 1-D optimum of §3 with v0 = 0.5,
// vM = aM = 1 over 2 rad is ta = 0.5, td = 1, tc = (2 - 0.875) / 1 (eqs. 23-30): 2.625 s. Starting backwards at
// -0.5 over 1 rad costs the same: 0.5 s to stop 0.125 rad behind, then a 1.125 rad trapezoid of 2.125 s.
TEST(ParabolicBlend, BoundaryVelocitiesMeetTheOneJointOptimum) {
  Problem along = make_problem({{0.0}, {2.0}}, {1.0}, {1.0});
  along.start_velocity << 0.5;
  Problem backwards = make_problem({{0.0}, {1.0}}, {1.0}, {1.0});
  backwards.start_velocity << -0.5;
  Problem at_end = make_problem({{0.0}, {2.0}}, {1.0}, {1.0});
  at_end.end_velocity << 0.5;
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    for (const Problem& problem : {along, backwards, at_end}) {
      const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
      EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
      EXPECT_NEAR(solution.duration, 2.625, kDurationRounding);
      expect_valid(solution.trajectory, problem);
    }
  }
}

// Boundary velocities across the path in several joints, with corners: the boundary blends meet the
// problem's start and end states exactly and the plan stays a consistent member.
TEST(ParabolicBlend, BoundaryVelocitiesAcrossThePath) {
  Problem problem = make_problem({{0, 0, 0}, {1, 0.5, 0}, {1.5, 1.5, 0.5}, {2, 1, 1}}, {1, 0.8, 1.2}, {2, 1, 1.5}, 0.05);
  problem.start_velocity << 0.2, -0.7, 0.9;
  problem.end_velocity << -0.9, 0.5, 0.3;
  // One segment with both boundary blends: the line is parallel to w1 - w0 - v0 t_s / 2 - vT t_e / 2.
  Problem single = make_problem({{0, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0);
  single.start_velocity << 0.8, -0.6;
  single.end_velocity << -0.5, 0.9;
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    EXPECT_GT(solution.plan.start.duration, 0.0);
    EXPECT_GT(solution.plan.end.duration, 0.0);
    const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
    EXPECT_LT(check.start_velocity_error, 1e-12);
    EXPECT_LT(check.end_velocity_error, 1e-12);
    EXPECT_LT(check.start_position_error, 1e-12);
    EXPECT_LT(check.end_position_error, 1e-12);
    expect_valid(solution.trajectory, problem);

    const ParabolicBlendSolution single_solution = parabolic_blend(single, speeds);
    EXPECT_EQ(plan_inconsistency(single, single_solution.plan), "");
    expect_valid(single_solution.trajectory, single);
  }
}

// A long random walk: 10,000 waypoints build without drift (every piece starts from the geometry).
TEST(ParabolicBlend, TenThousandWaypointsBuildWithoutDrift) {
  std::mt19937_64 rng(20240607);
  std::uniform_real_distribution<double> step(-0.5, 0.5);
  const int waypoint_count = 10000;
  Problem problem = make_problem({{0, 0, 0}, {1, 1, 1}}, {1.0, 0.7, 1.5}, {2.0, 1.0, 3.0}, 0.02);
  problem.waypoints.resize(3, waypoint_count);
  problem.waypoints.col(0).setZero();
  for (int i = 1; i < waypoint_count; ++i)
    for (int j = 0; j < 3; ++j) problem.waypoints(j, i) = problem.waypoints(j, i - 1) + step(rng) + 0.3;
  for (const SegmentSpeeds speeds : kBothVariants) {
    SCOPED_TRACE(name_of(speeds));
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    EXPECT_EQ(plan_inconsistency(problem, solution.plan), "");
    const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
    EXPECT_LT(check.max_position_jump, kNoDrift);
    EXPECT_LT(check.end_position_error, kNoDrift);
    EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);
    EXPECT_NEAR(solution.trajectory.duration(), solution.duration, 1e-9 * solution.duration);
  }
}

testing::RandomProblemOptions random_law_options() {
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.5;
  options.collinear_share = 0.2;
  return options;
}

// Seeded random problems through solve(problem, "blend") (constant speeds), a quarter of them with tolerance 0,
// half with moving boundaries, a fifth of the waypoints on the previous line (passed, or turned back at): every one
// succeeds, its plan is a consistent member, and the trajectory passes the exact check (limits, boundary states,
// tolerance).
TEST(ParabolicBlend, RandomProblemsThroughSolve) {
  std::mt19937_64 rng(77);
  const testing::RandomProblemOptions options = random_law_options();
  const int count = (long_tests() ? 20000 : 1500) / testing::kSanitizerStride;  // the first tenth under a sanitizer
  for (int n = 0; n < count; ++n) {
    const Problem problem = testing::random_problem(rng, options);
    const SolveResult result = solve(problem, "blend");
    ASSERT_EQ(result.termination, Termination::success) << "problem " << n << ": " << result.status;
    ASSERT_EQ(first_broken_check(problem, result.check), "") << "problem " << n;
    ASSERT_EQ(plan_inconsistency(problem, parabolic_blend_plan(problem)), "") << "problem " << n;
  }
}

// The same kind of problems through the ramped variant (blend-opt's warm start).
TEST(ParabolicBlend, RandomProblemsWithRampedSpeeds) {
  std::mt19937_64 rng(78);
  const testing::RandomProblemOptions options = random_law_options();
  const int count = (long_tests() ? 20000 : 1500) / testing::kSanitizerStride;  // the first tenth under a sanitizer
  for (int n = 0; n < count; ++n) {
    const Problem problem = testing::random_problem(rng, options);
    const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::ramped);
    ASSERT_EQ(plan_inconsistency(problem, solution.plan), "") << "problem " << n;
    ASSERT_EQ(first_broken_check(problem, check_trajectory(solution.trajectory, problem)), "") << "problem " << n;
    ASSERT_NEAR(solution.trajectory.duration(), solution.duration, 1e-9 * solution.duration) << "problem " << n;
  }
}

// What makes the constant variant the textbook law, on random problems: every blend lasts exactly the time the joint
// that needs longest needs at its acceleration limit, max_j |dv_j| / amax_j; a segment between two corners that do not
// stop runs at one speed (the exit speed of the corner before = the entry speed of the corner after = its peak);
// corners stop only with tolerance 0 and a turn (no sweep fallback on these problems); nothing is ramped in between.
TEST(ParabolicBlend, ConstantSpeedPlansRunEachSegmentAtOneSpeed) {
  std::mt19937_64 rng(79);
  const testing::RandomProblemOptions options = random_law_options();
  const int count = long_tests() ? 10000 : 1000;
  for (int n = 0; n < count; ++n) {
    const Problem problem = testing::random_problem(rng, options);
    const BlendedPlan plan = parabolic_blend_plan(problem, SegmentSpeeds::constant);
    ASSERT_EQ(plan_inconsistency(problem, plan), "") << "problem " << n;
    const std::vector<SegmentLine> lines = segment_lines(problem, plan);
    auto stops = [&](int corner) { return plan.corners[corner].entry_speed == 0.0 && plan.corners[corner].exit_speed == 0.0; };
    for (int k = 0; k < static_cast<int>(plan.corners.size()); ++k) {
      const CornerBlend& corner = plan.corners[k];
      const Eigen::VectorXd change = corner.exit_speed * lines[k + 1].direction - corner.entry_speed * lines[k].direction;
      const double slowest_joint_time = (change.cwiseAbs().array() / problem.limits.acceleration.array()).maxCoeff();
      const bool collinear = (lines[k + 1].direction - lines[k].direction).norm() <= 1e-12;
      if (!collinear) {
        ASSERT_NEAR(corner.duration, slowest_joint_time, kBlendDurationRounding * std::max(1.0, slowest_joint_time))
            << "problem " << n << ", corner " << k;
      }
      if (stops(k)) {
        ASSERT_TRUE(problem.tolerance == 0.0 && !collinear) << "problem " << n << ", corner " << k;
      }
    }
    for (int i = 1; i + 1 < problem.segment_count(); ++i) {
      if (stops(i - 1) || stops(i)) continue;
      const double speed = plan.corners[i - 1].exit_speed;
      ASSERT_EQ(plan.corners[i].entry_speed, speed) << "problem " << n << ", segment " << i;
      ASSERT_EQ(plan.segments[i].peak_speed, speed) << "problem " << n << ", segment " << i;
    }
  }
}

// Longer paths with moving boundaries: the boundary blends are chosen on a window of the path's ends, and
// the complete plan must still be a consistent member that passes the exact check, in both variants.
TEST(ParabolicBlend, LongPathsWithMovingBoundaries) {
  std::mt19937_64 rng(1234);
  testing::RandomProblemOptions options;
  options.min_waypoints = 18;
  options.max_waypoints = 60;
  options.boundary_velocity_share = 1.0;
  const int count = long_tests() ? 3000 : 200;
  for (int n = 0; n < count; ++n) {
    const Problem problem = testing::random_problem(rng, options);
    const SegmentSpeeds speeds = kBothVariants[n % 2];
    const ParabolicBlendSolution solution = parabolic_blend(problem, speeds);
    ASSERT_EQ(plan_inconsistency(problem, solution.plan), "") << "problem " << n << ", " << name_of(speeds);
    const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
    ASSERT_TRUE(check.passes(problem)) << "problem " << n << ", " << name_of(speeds) << ": " << check.first_failure(problem);
  }
}

// Ramped speeds: a positive tolerance is never slower than a zero one on the same path (the corner speeds only rise
// with the tolerance's closed-form scale). Constant speeds have no such property: a tight tolerance slows whole
// segments (see the square corner at 0.01).
TEST(ParabolicBlend, RampedDurationFallsAsTheToleranceGrows) {
  std::mt19937_64 rng(5);
  testing::RandomProblemOptions options;
  options.max_waypoints = 6;
  for (int n = 0; n < 200; ++n) {
    Problem problem = testing::random_problem(rng, options);
    problem.tolerance = 0.0;
    const double stopped = parabolic_blend(problem, SegmentSpeeds::ramped).duration;
    problem.tolerance = 0.01;
    const double tight = parabolic_blend(problem, SegmentSpeeds::ramped).duration;
    EXPECT_LE(tight, stopped + kDurationRounding) << "problem " << n;
  }
}

TEST(ParabolicBlend, RampsFitTheirLineToRoundingSoThePiecesMeet) {
  // Soak problem 11319 of seed 8: an end velocity of 7.4 rad/s at 0.01 rad/s^2 makes the end blend 720 s long and
  // the line before it 2.7e3 rad. A segment used to fit when its ramps exceeded the line by 1e-12 of its length;
  // the built ramps then overlapped by that much and the trajectory jumped 1.3e-9 rad at their breakpoint.
  Problem problem = testing::make_problem({{0.0033885720872369202, -0.003926385172273207}, {0.0033658953062189034, -0.003524804492733385}},
                                          {5.27552476259356, 7.399565631428045}, {0.010645286352132164, 0.010241159740616033},
                                          5.855082928917014e-13);
  problem.end_velocity = (Eigen::VectorXd(2) << -0.37951713919825236, 7.399565631428045).finished();
  const SolveResult result = solve(problem, "blend");
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_LE(result.check.max_position_jump, 1e-9);
}

TEST(ParabolicBlend, RejectsBadInputNamingTheField) {
  Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  for (const SegmentSpeeds speeds : kBothVariants) {
    Problem bad = problem;
    bad.limits.velocity(1) = -1.0;
    try {
      parabolic_blend(bad, speeds);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("limits.velocity[1]"), std::string::npos) << error.what();
    }
    const Problem repeated = make_problem({{0, 0}, {1, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
    try {
      parabolic_blend_plan(repeated, speeds);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("waypoints 1 and 2"), std::string::npos) << error.what();
    }
  }
  try {
    parabolic_blend_plan(problem, static_cast<SegmentSpeeds>(7));
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("speeds"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("7"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace toptraj
