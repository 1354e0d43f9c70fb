#include "toptraj/trajectory_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "test_support.hpp"

namespace toptraj {
namespace {

constexpr double kExact = 1e-12;

Eigen::VectorXd vector2(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

// Rest-to-rest cubic q = 3 s^2 - 2 s^3 on one joint over 1 s: peak speed 1.5 at 0.5 s, peak acceleration 6.
Trajectory rest_to_rest_cubic() {
  Trajectory trajectory(1);
  PieceCoefficients piece = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  piece(0, 2) = 3.0;
  piece(0, 3) = -2.0;
  trajectory.append_piece(1.0, piece);
  return trajectory;
}

TEST(TrajectoryCheck, FindsInteriorVelocityPeakExactly) {
  const Problem problem = testing::make_problem({{0.0}, {1.0}}, {1.5}, {6.0});
  const TrajectoryCheck check = check_trajectory(rest_to_rest_cubic(), problem);
  // Sampling at the ends would see zero speed; the roots of the acceleration find the peak at t = 0.5.
  EXPECT_NEAR(check.max_velocity_ratio, 1.0, kExact);
  EXPECT_NEAR(check.max_acceleration_ratio, 1.0, kExact);
  EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);

  const Problem slower = testing::make_problem({{0.0}, {1.0}}, {1.4}, {6.0});
  const TrajectoryCheck violated = check_trajectory(rest_to_rest_cubic(), slower);
  EXPECT_NEAR(violated.max_velocity_ratio, 1.5 / 1.4, kExact);
  EXPECT_NE(violated.first_failure(slower).find("max_velocity_ratio"), std::string::npos);
}

TEST(TrajectoryCheck, MeasuresJumpsAndBoundaryErrors) {
  Trajectory trajectory(2);
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(0, 0), vector2(0, 0), vector2(1, 0)));
  // Starts 0.01 away from where the first piece ends, and with a velocity jump of 0.2.
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(0.51, 0), vector2(0.8, 0), vector2(-0.8, 0)));
  const Problem problem = testing::make_problem({{0, 0}, {0.91, 0}}, {2, 2}, {2, 2});
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_NEAR(check.max_position_jump, 0.01, kExact);
  EXPECT_NEAR(check.max_velocity_jump, 0.2, kExact);
  EXPECT_NEAR(check.max_acceleration_jump, 1.8, kExact);
  EXPECT_NEAR(check.end_position_error, 0.0, kExact);
  EXPECT_NEAR(check.end_velocity_error, 0.0, kExact);
  EXPECT_NE(check.first_failure(problem).find("position jump"), std::string::npos);
}

TEST(TrajectoryCheck, DeviationIsTheMinimumDistanceToTheCurve) {
  // A parabolic corner blend from (-0.5, 0) at velocity (1, 0) to velocity (0, 1) over 1 s passes the corner
  // (0, 0) at distance |dv| t / 8 = sqrt(2) / 8 in its middle.
  Trajectory trajectory(2);
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(-0.5, 0), vector2(1, 0), vector2(-1, 1)));
  trajectory.set_waypoint_times({0.0, 0.5, 1.0});
  const Eigen::VectorXd corner = vector2(0, 0);
  EXPECT_NEAR(distance_to_trajectory(trajectory, corner, 0.0, 1.0), std::sqrt(2.0) / 8.0, kExact);

  Problem problem = testing::make_problem({{-0.5, 0}, {0, 0}, {0, 0.5}}, {1, 1}, {1, 1}, 0.2);
  problem.end_velocity = vector2(0, 1);
  problem.start_velocity = vector2(1, 0);
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_NEAR(check.max_deviation, std::sqrt(2.0) / 8.0, kExact);
  EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);
  problem.tolerance = 0.17;
  EXPECT_NE(check.first_failure(problem).find("max_deviation"), std::string::npos);
}

// One joint through 0, 1, 0.836, 1.7 with a tolerance of 0.05: it turns back at 0.9, 0.1 short of the corner at 1,
// goes down to 0.836 and then up through 1 on its way to 1.7. The corner's position is crossed only after the next
// waypoint, within the corner's search window [0, 2.5] s (the next waypoint's nominal time is late): counted as
// passing the corner, the trajectory passed. In order, the corner is reached at 0.95 rad on the way up, and the next
// waypoint is then 0.114 away. With a tolerance of 0.12 the turn-back point is within it, and the order holds.
TEST(TrajectoryCheck, WaypointsArePassedInOrder) {
  Trajectory trajectory(1);
  PieceCoefficients rise = PieceCoefficients::Zero(1, kMaxPieceDegree + 1), dip_and_rise = rise;
  rise(0, 1) = 1.8, rise(0, 2) = -0.9;  // 0 -> 0.9, ending at rest
  dip_and_rise(0, 0) = 0.9, dip_and_rise(0, 2) = -0.3, dip_and_rise(0, 3) = 0.25;  // down to 0.836 at 0.8 s, up to 1.7
  trajectory.append_piece(1.0, rise);
  trajectory.append_piece(2.0, dip_and_rise);
  trajectory.set_waypoint_times({0.0, 1.0, 2.5, 3.0});
  Problem problem = testing::make_problem({{0.0}, {1.0}, {0.836}, {1.7}}, {2.0}, {3.0}, 0.05);
  problem.start_velocity = problem.end_velocity = Eigen::VectorXd::Constant(1, 1.8);
  ASSERT_NEAR(distance_to_trajectory(trajectory, problem.waypoints.col(1), 0.0, 2.5), 0.0, kExact);  // crossed later

  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_NEAR(check.waypoint_deviations[1], 0.0, kExact);
  EXPECT_NEAR(check.waypoint_deviations[2], 0.95 - 0.836, 1e-8);  // entered at 0.05 rad and the 1e-9 allowed
  EXPECT_NE(check.first_failure(problem).find("max_deviation"), std::string::npos) << check.first_failure(problem);

  problem.tolerance = 0.12;
  const TrajectoryCheck wider = check_trajectory(trajectory, problem);
  EXPECT_NEAR(wider.waypoint_deviations[2], 0.0, kExact);
  EXPECT_TRUE(wider.passes(problem)) << wider.first_failure(problem);
}

TEST(TrajectoryCheck, DeviationAllowsTheRoundingOfHugeCoordinatesOnly) {
  // A line along x at 1 rad/s for 1e9 s, past a waypoint at x = 5e8 rad, off the line in y by the tolerance
  // plus 3e-8 rad: below the resolution of positions near 5e8 rad (an ulp is 6e-8), so rounding; 1e-6 over is not.
  Trajectory trajectory(2);
  trajectory.append_piece(1e9, constant_acceleration_piece(vector2(0, 0), vector2(1, 0), vector2(0, 0)));
  Problem problem = testing::make_problem({{0, 0}, {5e8, 0.3 + 3e-8}, {1e9, 0}}, {1, 1}, {1, 1}, 0.3);
  problem.start_velocity = problem.end_velocity = vector2(1, 0);
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_NEAR(check.max_deviation, 0.3 + 3e-8, 1e-12);
  EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);
  problem.waypoints(1, 1) = 0.3 + 1e-6;
  const std::string failure = check_trajectory(trajectory, problem).first_failure(problem);
  EXPECT_NE(failure.find("max_deviation"), std::string::npos) << failure;
}

TEST(TrajectoryCheck, ContinuityAllowsTheRoundingOfTheTermsAPositionSumsOnly) {
  // Soak problem 1489 of seed 8, one joint: 629 rad/s toward a goal 1 rad away, braked at 0.021 rad/s^2, goes
  // out to P = v^2 / 2a = 9.4e6 rad and returns rest to rest (three pieces). Its breakpoint positions are held to
  // ulps of 1e7 (1.9e-9 rad), above 1e-9 times the waypoints' scale: a jump of 8 ulps of P is rounding, 1e-6 rad
  // is not.
  const double v = 629.1351153842188, a = 0.02107259086306781, goal = 1.0;
  const double out = v / a, far = v * v / (2.0 * a), back = std::sqrt((far - goal) / a);
  auto overshoot = [&](double jump) {
    Trajectory trajectory(1);
    auto scalar = [](double x) { return (Eigen::VectorXd(1) << x).finished(); };
    trajectory.append_piece(out, constant_acceleration_piece(scalar(0.0), scalar(v), scalar(-a)));
    trajectory.append_piece(back, constant_acceleration_piece(scalar(far), scalar(0.0), scalar(-a)));
    trajectory.append_piece(back, constant_acceleration_piece(scalar(far - 0.5 * a * back * back + jump), scalar(-a * back), scalar(a)));
    return trajectory;
  };
  Problem problem = testing::make_problem({{0.0}, {goal}}, {v}, {a});
  problem.start_velocity = (Eigen::VectorXd(1) << v).finished();
  const double ulp = std::nextafter(far, 2.0 * far) - far;
  const TrajectoryCheck rounded = check_trajectory(overshoot(8.0 * ulp), problem);
  EXPECT_GE(rounded.max_position_terms, far);
  EXPECT_GT(rounded.max_position_jump, 1e-9);  // beyond the waypoints' scale alone
  EXPECT_TRUE(rounded.passes(problem)) << rounded.first_failure(problem);
  const std::string failure = check_trajectory(overshoot(1e-6), problem).first_failure(problem);
  EXPECT_NE(failure.find("position jump"), std::string::npos) << failure;
}

TEST(TrajectoryCheck, TermsThatOverflowAllowNoRounding) {
  // An infinite sum of terms must not become an infinite allowance for jumps and end errors.
  const Problem problem = testing::make_problem({{0.0}, {1.0}}, {1.0}, {1.0});
  TrajectoryCheck check;
  check.max_position_terms = check.max_velocity_terms = std::numeric_limits<double>::infinity();
  check.max_position_jump = 1.0;
  EXPECT_NE(check.first_failure(problem).find("position jump"), std::string::npos) << check.first_failure(problem);
  check.max_position_jump = 0.0;
  check.end_velocity_error = std::numeric_limits<double>::infinity();
  EXPECT_NE(check.first_failure(problem).find("end velocity error"), std::string::npos) << check.first_failure(problem);
}

TEST(TrajectoryCheck, PathDeviationOfABlendIsItsDistanceFromBothLines) {
  // The blend above, cut at the corner's time 0.5 s: up to then it is y = t^2/2 <= 1/8 from the incoming line,
  // after it as far from the outgoing one; at 0.5 s it is (-1/8, 1/8), 1/8 from both.
  Trajectory trajectory(2);
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(-0.5, 0), vector2(1, 0), vector2(-1, 1)));
  trajectory.set_waypoint_times({0.0, 0.5, 1.0});
  Problem problem = testing::make_problem({{-0.5, 0}, {0, 0}, {0, 0.5}}, {1, 1}, {1, 1}, 0.2);
  problem.start_velocity = vector2(1, 0);
  problem.end_velocity = vector2(0, 1);
  EXPECT_NEAR(check_trajectory(trajectory, problem).max_path_deviation, 0.125, kExact);
}

TEST(TrajectoryCheck, PathDeviationFindsTheBulgeOfAPieceAndIsZeroOnTheLine) {
  // q(t) = (t, t (1 - t)) over 1 s from (0, 0) to (1, 0): farthest from the line at t = 1/2, by 1/4.
  Trajectory bulge(2);
  PieceCoefficients piece = PieceCoefficients::Zero(2, kMaxPieceDegree + 1);
  piece(0, 1) = 1.0;
  piece(1, 1) = 1.0;
  piece(1, 2) = -1.0;
  bulge.append_piece(1.0, piece);
  bulge.set_waypoint_times({0.0, 1.0});
  const Problem problem = testing::make_problem({{0, 0}, {1, 0}}, {2, 2}, {2, 2});
  EXPECT_NEAR(check_trajectory(bulge, problem).max_path_deviation, 0.25, kExact);
  // Without waypoint times every segment is a candidate: the same here.
  bulge.set_waypoint_times({});
  EXPECT_NEAR(check_trajectory(bulge, problem).max_path_deviation, 0.25, kExact);
  // Along the line, and past its end: the distance from the end point counts.
  Trajectory along(2);
  along.append_piece(1.0, constant_acceleration_piece(vector2(0, 0), vector2(2, 0), vector2(-2, 0)));
  EXPECT_NEAR(check_trajectory(along, problem).max_path_deviation, 0.0, kExact);
  Trajectory past(2);
  past.append_piece(1.0, constant_acceleration_piece(vector2(0, 0), vector2(1.5, 0), vector2(0, 0)));
  EXPECT_NEAR(check_trajectory(past, problem).max_path_deviation, 0.5, kExact);
}

TEST(TrajectoryCheck, NonFiniteCoefficientsFail) {
  Trajectory trajectory(1);
  PieceCoefficients piece = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  piece(0, 1) = std::nan("");
  trajectory.append_piece(1.0, piece);
  const Problem problem = testing::make_problem({{0.0}, {1.0}}, {1}, {1});
  EXPECT_FALSE(check_trajectory(trajectory, problem).passes(problem));
}

// Rest-to-rest quintic q = 10 s^3 - 15 s^4 + 6 s^5 over 1 s: zero end accelerations, jerk 60 (1 - 6 s + 6 s^2)
// peaks at 60 at both ends.
Trajectory rest_to_rest_quintic() {
  Trajectory trajectory(1);
  PieceCoefficients piece = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  piece(0, 3) = 10.0;
  piece(0, 4) = -15.0;
  piece(0, 5) = 6.0;
  trajectory.append_piece(1.0, piece);
  return trajectory;
}

Problem with_jerk(Problem problem, double jerk) {
  problem.limits.jerk = Eigen::VectorXd::Constant(problem.joint_count(), jerk);
  return problem;
}

TEST(TrajectoryCheck, JerkRatioFromTheThirdDerivative) {
  const Problem problem = testing::make_problem({{0.0}, {1.0}}, {2.0}, {6.0});
  EXPECT_TRUE(std::isnan(check_trajectory(rest_to_rest_quintic(), problem).max_jerk_ratio));  // no limit, no ratio

  const Problem limited = with_jerk(problem, 60.0);
  const TrajectoryCheck check = check_trajectory(rest_to_rest_quintic(), limited);
  EXPECT_NEAR(check.max_jerk_ratio, 1.0, kExact);
  EXPECT_EQ(check.worst_jerk_joint, 0);
  EXPECT_NEAR(check.max_acceleration_jump, 0.0, kExact);
  EXPECT_TRUE(check.passes(limited)) << check.first_failure(limited);

  const Problem tighter = with_jerk(problem, 50.0);
  const TrajectoryCheck violated = check_trajectory(rest_to_rest_quintic(), tighter);
  EXPECT_NEAR(violated.max_jerk_ratio, 60.0 / 50.0, kExact);
  EXPECT_NE(violated.first_failure(tighter).find("max_jerk_ratio (joint 0)"), std::string::npos);
}

TEST(TrajectoryCheck, AJerkLimitAllowsNoAccelerationStepAtTheEnds) {
  // The rest-to-rest cubic starts with acceleration 6 and ends with -6: steps from and to zero acceleration.
  const Problem problem = testing::make_problem({{0.0}, {1.0}}, {1.5}, {6.0});
  const TrajectoryCheck check = check_trajectory(rest_to_rest_cubic(), problem);
  EXPECT_NEAR(check.max_acceleration_jump, 6.0, kExact);
  EXPECT_TRUE(check.passes(problem)) << "without a jerk limit the step is reported, not a violation";

  const Problem limited = with_jerk(problem, 24.0);  // constant jerk 12: ratio 0.5
  const TrajectoryCheck jerk_checked = check_trajectory(rest_to_rest_cubic(), limited);
  EXPECT_NEAR(jerk_checked.max_jerk_ratio, 0.5, kExact);
  EXPECT_NE(jerk_checked.first_failure(limited).find("max_acceleration_jump"), std::string::npos)
      << jerk_checked.first_failure(limited);
}

TEST(TrajectoryCheck, AJerkLimitAllowsNoAccelerationStepAtABreakpoint) {
  // A ramp from zero acceleration up to 1 over 1 s (jerk 1), then a piece that starts at acceleration -1 and ramps
  // back to zero: both ends at zero acceleration, every jerk within 1, but a step of 2 at t = 1.
  Trajectory trajectory(1);
  PieceCoefficients ramp = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  ramp(0, 3) = 1.0 / 6.0;  // q = t^3 / 6: acceleration t, jerk 1
  trajectory.append_piece(1.0, ramp);
  PieceCoefficients back = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  back(0, 0) = 1.0 / 6.0;
  back(0, 1) = 0.5;
  back(0, 2) = -0.5;       // acceleration -1 at its start
  back(0, 3) = 1.0 / 6.0;  // jerk 1: acceleration -1 + tau, zero at its end (tau = 1)
  trajectory.append_piece(1.0, back);
  const Eigen::VectorXd end = trajectory.position_at(2.0);
  Problem problem = testing::make_problem({{0.0}, {end(0)}}, {10.0}, {10.0});
  problem.end_velocity = trajectory.velocity_at(2.0);
  const Problem limited = with_jerk(problem, 1.0);
  const TrajectoryCheck check = check_trajectory(trajectory, limited);
  EXPECT_NEAR(check.max_jerk_ratio, 1.0, kExact);
  EXPECT_NEAR(check.max_acceleration_jump, 2.0, kExact);
  EXPECT_NE(check.first_failure(limited).find("max_acceleration_jump"), std::string::npos) << check.first_failure(limited);
  EXPECT_TRUE(check.passes(problem)) << check.first_failure(problem);
}

// distance_to_trajectory() skips the pieces that its lower bound shows cannot come nearer than the nearest so far:
// on random quintic pieces and points near and far from the curve it is never farther than a dense sampling's
// nearest sample (a skipped piece that held the nearest point would make it so), nor nearer than what the speed
// allows between two samples.
TEST(TrajectoryCheck, DistanceWithSkippedPiecesIsTheNearestSample) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0), duration(0.05, 0.5), offset(-0.3, 0.3);
  for (int draw = 0; draw < 10; ++draw) {
    Trajectory trajectory(3);
    for (int piece = 0; piece < 12; ++piece) {
      PieceCoefficients coefficients(3, kMaxPieceDegree + 1);
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k <= kMaxPieceDegree; ++k) coefficients(j, k) = coefficient(rng);
      trajectory.append_piece(duration(rng), coefficients);
    }
    const double end = trajectory.duration();
    constexpr int kSamples = 20000;
    double fastest = 0.0;
    for (int s = 0; s <= kSamples; ++s) fastest = std::max(fastest, trajectory.velocity_at(end * s / kSamples).norm());
    for (int point_draw = 0; point_draw < 5; ++point_draw) {
      Eigen::VectorXd point = trajectory.position_at(end * (point_draw + 0.5) / 5.0);
      for (int j = 0; j < 3; ++j) point(j) += point_draw * offset(rng);
      double nearest_sample = std::numeric_limits<double>::infinity();
      for (int s = 0; s <= kSamples; ++s)
        nearest_sample = std::min(nearest_sample, (trajectory.position_at(end * s / kSamples) - point).norm());
      const double distance = distance_to_trajectory(trajectory, point, 0.0, end);
      EXPECT_LE(distance, nearest_sample + 1e-12) << "draw " << draw << ", point " << point_draw;
      EXPECT_GE(distance, nearest_sample - fastest * end / kSamples) << "draw " << draw << ", point " << point_draw;
    }
  }
}

}  // namespace
}  // namespace toptraj
