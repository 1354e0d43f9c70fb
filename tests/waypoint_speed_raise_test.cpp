// The raised start (laws/waypoint_speed_raise.hpp): known answers worked by hand (one joint through collinear
// waypoints, where one full raise from the stop timing is the single move's optimum; a joint that sets no segment
// keeps its velocity) and properties on seeded random problems (from any timing, every round passes the exact check
// and no segment gets longer).

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "laws/waypoint_speed_raise.hpp"
#include "laws/waypoint_velocity_timing.hpp"
#include "test_support.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kExact;
using testing::make_problem;
using testing::random_problem;
using testing::RandomProblemOptions;

// A segment of a raised timing may exceed the one it was raised from by rounding only (relative).
constexpr double kRounding = 1e-9;
// A raise stops 1e-9 of the velocity limit short of a row's edge: durations within this of the hand-worked ones [s].
constexpr double kShortOfTheEdge = 1e-8;

TimedWaypointVelocities stop_timing(const Problem& problem) {
  Eigen::MatrixXd stop = stop_waypoint_velocities(problem);
  WaypointVelocityTiming timing = time_waypoint_velocities(problem, stop);
  return {std::move(stop), std::move(timing)};
}

TEST(WaypointSpeedRaise, OneFullRaiseOfACollinearRunIsTheSingleMove) {
  // 0 -> 1 -> 2 -> 3 rad, limits 1 rad/s and 1 rad/s^2, rest to rest. The stop timing: 2 s a segment. Waypoint 1:
  // from rest in 2 s the joint can reach the limit (1 <= 0 + a T) covering at least 0.25 rad <= 1 rad, so 1 rad/s;
  // waypoint 2 then: from 1 rad/s to 1 rad/s its nearest reach is 1 T - a T^2 / 4 = 1 rad <= 1 rad, so 1 rad/s. Timed:
  // ramp 0.5 rad, coast 2 rad, brake 0.5 rad: 4 s, the single move's optimum.
  const Problem problem = make_problem({{0}, {1}, {2}, {3}}, {1}, {1});
  const TimedWaypointVelocities raised = repeatedly_raised_waypoint_velocities(problem, stop_timing(problem), 1, 1.0);
  EXPECT_EQ(raised.velocities(0, 1), 1.0);
  EXPECT_NEAR(raised.velocities(0, 2), 1.0, kShortOfTheEdge);
  EXPECT_NEAR(raised.timing.duration, 4.0, kShortOfTheEdge);
  // Half-way raises approach it from above: 0.5 rad/s at waypoint 1 after the first round.
  const Eigen::MatrixXd half = raised_waypoint_velocities(problem, stop_timing(problem).velocities, stop_timing(problem).timing, 0.5);
  EXPECT_NEAR(half(0, 1), 0.5, kExact);
  const TimedWaypointVelocities rounds = repeatedly_raised_waypoint_velocities(problem, stop_timing(problem), 8, 0.5);
  EXPECT_GT(rounds.timing.duration, 4.0);
  EXPECT_LT(rounds.timing.duration, 4.0 * (1.0 + 1e-2));
}

TEST(WaypointSpeedRaise, TheWaypointAtThePeakOfATriangle) {
  // 0 -> 0.5 -> 1 rad, limits 1 and 1: the stop timing's segments last 2 sqrt(0.5) s; from rest the joint reaches
  // 1 rad/s at waypoint 1 (nearest reach 0.457 rad <= 0.5 rad), then brakes: 2 s.
  const Problem problem = make_problem({{0}, {0.5}, {1}}, {1}, {1});
  EXPECT_NEAR(repeatedly_raised_waypoint_velocities(problem, stop_timing(problem), 1, 1.0).timing.duration, 2.0, kShortOfTheEdge);
}

TEST(WaypointSpeedRaise, AJointThatSetsNoSegmentKeepsItsVelocity) {
  // Joint 1 moves a tenth of joint 0's distances with the same limits: joint 0 sets every segment, joint 1 coasts.
  const Problem problem = make_problem({{0, 0}, {1, 0.1}, {2, 0.2}}, {1, 1}, {1, 1});
  const TimedWaypointVelocities stop = stop_timing(problem);
  const Eigen::MatrixXd raised = raised_waypoint_velocities(problem, stop.velocities, stop.timing, 1.0);
  EXPECT_GT(raised(0, 1), 0.0);
  EXPECT_EQ(raised(1, 1), 0.0);
  EXPECT_EQ(raised.col(0), stop.velocities.col(0));
  EXPECT_EQ(raised.col(2), stop.velocities.col(2));
}

TEST(WaypointSpeedRaise, OnRandomProblemsNoSegmentGetsLongerAndEveryRoundPassesTheCheck) {
  std::mt19937_64 rng(1207);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  RandomProblemOptions options;
  options.max_waypoints = 30;
  options.boundary_velocity_share = 0.3;
  options.collinear_share = 0.3;
  const int count = testing::long_tests() ? 2000 : 200;
  int shorter = 0;
  for (int trial = 0; trial < count; ++trial) {
    Problem problem = random_problem(rng, options);
    problem.durations.clear();
    // From the stop timing, and from random waypoint velocities within the limits.
    Eigen::MatrixXd random_velocities = stop_waypoint_velocities(problem);
    for (int k = 1; k + 1 < problem.waypoint_count(); ++k)
      for (int j = 0; j < problem.joint_count(); ++j) random_velocities(j, k) = unit(rng) * problem.limits.velocity(j);
    WaypointVelocityTiming random_timing = time_waypoint_velocities(problem, random_velocities);
    for (TimedWaypointVelocities start : {stop_timing(problem), TimedWaypointVelocities{random_velocities, random_timing}}) {
      const double fraction = trial % 2 == 0 ? 0.5 : 1.0;
      for (int round = 0; round < 3; ++round) {
        const TimedWaypointVelocities raised = repeatedly_raised_waypoint_velocities(problem, start, 1, fraction);
        for (int i = 0; i < problem.segment_count(); ++i)
          ASSERT_LE(raised.timing.segment_durations[i], start.timing.segment_durations[i] * (1.0 + kRounding))
              << "trial " << trial << " round " << round << " segment " << i;
        ASSERT_TRUE(check_trajectory(waypoint_velocity_trajectory(problem, raised.timing), problem).passes(problem))
            << "trial " << trial << " round " << round;
        if (round == 0 && raised.timing.duration < start.timing.duration * (1.0 - 1e-6)) ++shorter;
        start = raised;
      }
    }
  }
  // Most random problems have a joint that sets a segment and can pass a waypoint faster.
  EXPECT_GT(shorter, count);
}

}  // namespace
}  // namespace toptraj
