#include "toptraj/trajectory.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace toptraj {
namespace {

constexpr double kExact = 1e-12;

Eigen::VectorXd vector2(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

// Two pieces: accelerate from rest at (1, -1) rad/s^2 for 1 s, then decelerate back to rest.
Trajectory accelerate_then_brake() {
  Trajectory trajectory(2);
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(0, 0), vector2(0, 0), vector2(1, -1)));
  trajectory.append_piece(1.0, constant_acceleration_piece(vector2(0.5, -0.5), vector2(1, -1), vector2(-1, 1)));
  return trajectory;
}

TEST(Trajectory, EvaluatesStateAcrossPieces) {
  const Trajectory trajectory = accelerate_then_brake();
  EXPECT_EQ(trajectory.piece_count(), 2);
  EXPECT_DOUBLE_EQ(trajectory.duration(), 2.0);
  EXPECT_NEAR(trajectory.position_at(0.5)(0), 0.125, kExact);
  EXPECT_NEAR(trajectory.velocity_at(1.0)(0), 1.0, kExact);
  EXPECT_NEAR(trajectory.position_at(1.5)(1), -0.875, kExact);
  EXPECT_NEAR(trajectory.acceleration_at(1.5)(0), -1.0, kExact);
  EXPECT_NEAR(trajectory.jerk_at(1.5)(0), 0.0, kExact);
  // t is clamped to [0, duration].
  EXPECT_NEAR(trajectory.position_at(5.0)(0), 1.0, kExact);
  EXPECT_NEAR(trajectory.position_at(-1.0)(0), 0.0, kExact);
}

TEST(Trajectory, SamplesIncludeTheEnd) {
  const TrajectorySamples samples = accelerate_then_brake().sample(0.3);
  ASSERT_EQ(samples.times.size(), 8);  // 0, 0.3, ..., 1.8 and 2.0
  EXPECT_DOUBLE_EQ(samples.times(7), 2.0);
  EXPECT_NEAR(samples.positions(7, 0), 1.0, kExact);
  EXPECT_NEAR(samples.velocities(1, 1), -0.3, kExact);
  EXPECT_EQ(accelerate_then_brake().sample(0.5).times.size(), 5);  // lands on the end exactly
}

TEST(Trajectory, TimeScalingSlowsDerivatives) {
  const Trajectory slow = accelerate_then_brake().time_scaled(2.0);
  EXPECT_DOUBLE_EQ(slow.duration(), 4.0);
  EXPECT_NEAR(slow.position_at(2.0)(0), 0.5, kExact);
  EXPECT_NEAR(slow.velocity_at(2.0)(0), 0.5, kExact);
  EXPECT_NEAR(slow.acceleration_at(1.0)(0), 0.25, kExact);
}

TEST(Trajectory, TinyPieceAfterALongOneKeepsItsDuration) {
  // 1e-14 s after 1e4 s is absorbed by the breakpoint sum; the piece's own duration must not be.
  Trajectory trajectory(1);
  const PieceCoefficients piece = constant_acceleration_piece(Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1),
                                                              Eigen::VectorXd::Zero(1));
  trajectory.append_piece(1e4, piece);
  trajectory.append_piece(1e-14, piece);
  EXPECT_EQ(trajectory.piece_duration(1), 1e-14);
  EXPECT_EQ(trajectory.duration(), 1e4);
}

TEST(Trajectory, EndStateIsTheLastPieceAtItsOwnDuration) {
  // Coast at 1 rad/s for 1.8e8 s, then brake to rest in 0.6 s. duration() minus the last start time is off
  // the 0.6 s by rounding (an ulp of 1.8e8 s is 3e-8 s), which would leave 5e-8 rad/s at the end.
  Trajectory trajectory(1);
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(1), zero = Eigen::VectorXd::Zero(1);
  const double braking = 0.6;
  trajectory.append_piece(1.8e8, constant_acceleration_piece(zero, one, zero));
  trajectory.append_piece(braking, constant_acceleration_piece(1.8e8 * one, one, -one / braking));
  ASSERT_NE(trajectory.duration() - trajectory.piece_start_time(1), braking);  // the rounding is there
  EXPECT_NEAR(trajectory.velocity_at(trajectory.duration())(0), 0.0, 1e-15);
  EXPECT_EQ(trajectory.acceleration_at(trajectory.duration())(0), -1.0 / braking);
  EXPECT_EQ(trajectory.position_at(trajectory.duration())(0), 1.8e8 + braking / 2.0);
}

TEST(Trajectory, RejectsBadPieces) {
  Trajectory trajectory(2);
  const PieceCoefficients piece = constant_acceleration_piece(vector2(0, 0), vector2(0, 0), vector2(0, 0));
  EXPECT_THROW(trajectory.append_piece(0.0, piece), std::invalid_argument);
  EXPECT_THROW(trajectory.append_piece(std::nan(""), piece), std::invalid_argument);
  EXPECT_THROW(trajectory.append_piece(1.0, PieceCoefficients::Zero(3, kMaxPieceDegree + 1)), std::invalid_argument);
  EXPECT_THROW(trajectory.sample(0.0), std::invalid_argument);
  EXPECT_THROW(Trajectory(0), std::invalid_argument);
}

}  // namespace
}  // namespace toptraj
