#include "toptraj/polynomial_segments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "toptraj/polynomial.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kExact;
using testing::kLimitRatioSlack;
using testing::kSanitizerStride;

/// End conditions of random segments: relative to the size of the data.
constexpr double kEndCondition = 1e-10;
/// A closed-form duration and the general search for it agree to rounding.
constexpr double kSameDuration = 1e-11;

// Value of derivative `order` of one coefficient array at tau.
template <std::size_t Size>
double derivative_at(const std::array<double, Size>& coefficients, int order, double tau) {
  std::vector<double> polynomial(coefficients.begin(), coefficients.end());
  for (int i = 0; i < order; ++i) polynomial = differentiate_polynomial(polynomial);
  return evaluate_polynomial(polynomial, tau);
}

// The problem of one segment, for check_piece and the exact check.
Problem segment_problem(const Eigen::VectorXd& start, const Eigen::VectorXd& end, const Eigen::VectorXd& start_velocity,
                              const Eigen::VectorXd& end_velocity, const JointLimits& limits) {
  Problem problem;
  problem.waypoints.resize(start.size(), 2);
  problem.waypoints.col(0) = start;
  problem.waypoints.col(1) = end;
  problem.limits = limits;
  problem.start_velocity = start_velocity;
  problem.end_velocity = end_velocity;
  return problem;
}

// The one-piece trajectory and its problem, for the exact check (roots of the derivatives, not samples).
TrajectoryCheck check_piece(const PieceCoefficients& piece, double duration, const Eigen::VectorXd& start,
                            const Eigen::VectorXd& end, const Eigen::VectorXd& start_velocity,
                            const Eigen::VectorXd& end_velocity, const JointLimits& limits) {
  const Problem problem = segment_problem(start, end, start_velocity, end_velocity, limits);
  Trajectory trajectory(static_cast<int>(start.size()));
  trajectory.append_piece(duration, piece);
  return check_trajectory(trajectory, problem);
}

double worst_ratio(const TrajectoryCheck& check) { return std::max(check.max_velocity_ratio, check.max_acceleration_ratio); }

Eigen::VectorXd random_vector(std::mt19937_64& rng, int size, double low, double high) {
  std::uniform_real_distribution<double> value(low, high);
  Eigen::VectorXd vector(size);
  for (int j = 0; j < size; ++j) vector(j) = value(rng);
  return vector;
}

JointLimits random_limits(std::mt19937_64& rng, int joints) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointLimits limits{Eigen::VectorXd(joints), Eigen::VectorXd(joints)};
  for (int j = 0; j < joints; ++j) {
    limits.velocity(j) = 0.2 * std::pow(10.0, 1.5 * unit(rng));
    limits.acceleration(j) = 0.5 * std::pow(10.0, 1.5 * unit(rng));
  }
  return limits;
}

TEST(LinearSegment, ConstantVelocityZeroAcceleration) {
  // §1, eq. 2-4: q0 = 1, qT = 3 over 4 s moves at 0.5 rad/s.
  const LinearCoefficients c = linear_segment(1.0, 3.0, 4.0);
  EXPECT_NEAR(c[0], 1.0, kExact);
  EXPECT_NEAR(c[1], 0.5, kExact);
  const PieceCoefficients piece = linear_segment_piece(Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(3.0, 1.0), 4.0);
  Trajectory trajectory(2);
  trajectory.append_piece(4.0, piece);
  for (double t : {0.0, 1.3, 4.0}) {
    EXPECT_NEAR(trajectory.velocity_at(t)(1), 0.5, kExact);
    EXPECT_NEAR(trajectory.acceleration_at(t)(0), 0.0, kExact);
  }
  EXPECT_NEAR(trajectory.position_at(4.0)(1), 1.0, kExact);
}

TEST(CubicSegment, ExampleOfSection21) {
  // q0 = 1, qT = 3, v0 = 0, vT = 1, T = 1. By hand from eq. 8-11: d = q0 = 1, c = v0 = 0, then
  // a + b = qT - c - d = 2 and 3a + 2b = vT - c = 1, so a = 1 - 2*2 = -3 and b = 2 - a = 5.
  const CubicCoefficients c = cubic_segment(1.0, 3.0, 0.0, 1.0, 1.0);
  EXPECT_NEAR(c[0], 1.0, kExact);   // d
  EXPECT_NEAR(c[1], 0.0, kExact);   // c
  EXPECT_NEAR(c[2], 5.0, kExact);   // b
  EXPECT_NEAR(c[3], -3.0, kExact);  // a
  // q = -3t^3 + 5t^2 + 1, qd = -9t^2 + 10t, qdd = -18t + 10:
  // t = 0: (1, 0, 10); t = 0.5: (-0.375 + 1.25 + 1 = 1.875, -2.25 + 5 = 2.75, -9 + 10 = 1); t = 1: (3, 1, -8).
  struct Expected {
    double time, position, velocity, acceleration;
  };
  const std::vector<Expected> expected{{0.0, 1.0, 0.0, 10.0}, {0.5, 1.875, 2.75, 1.0}, {1.0, 3.0, 1.0, -8.0}};
  const PieceCoefficients piece = cubic_segment_piece(Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Constant(1, 3.0),
                                                      Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 1.0), 1.0);
  Trajectory trajectory(1);
  trajectory.append_piece(1.0, piece);
  for (const Expected& e : expected) {
    EXPECT_NEAR(derivative_at(c, 0, e.time), e.position, kExact) << "t = " << e.time;
    EXPECT_NEAR(derivative_at(c, 1, e.time), e.velocity, kExact) << "t = " << e.time;
    EXPECT_NEAR(derivative_at(c, 2, e.time), e.acceleration, kExact) << "t = " << e.time;
    const JointState state = trajectory.state_at(e.time);
    EXPECT_NEAR(state.position(0), e.position, kExact) << "t = " << e.time;
    EXPECT_NEAR(state.velocity(0), e.velocity, kExact) << "t = " << e.time;
    EXPECT_NEAR(state.acceleration(0), e.acceleration, kExact) << "t = " << e.time;
  }
}

TEST(CubicSegment, EndConditionsOfRandomSegments) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(-5.0, 5.0), duration(0.01, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double q0 = value(rng), qT = value(rng), v0 = value(rng), vT = value(rng), T = duration(rng);
    const CubicCoefficients c = cubic_segment(q0, qT, v0, vT, T);
    const double position_scale = 5.0 + 5.0 * T;
    EXPECT_NEAR(derivative_at(c, 0, 0.0), q0, kEndCondition * position_scale) << trial;
    EXPECT_NEAR(derivative_at(c, 0, T), qT, kEndCondition * position_scale) << trial;
    EXPECT_NEAR(derivative_at(c, 1, 0.0), v0, kEndCondition * position_scale / T) << trial;
    EXPECT_NEAR(derivative_at(c, 1, T), vT, kEndCondition * position_scale / T) << trial;
  }
}

TEST(QuinticSegment, EndConditionsOfRandomSegments) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> value(-5.0, 5.0), duration(0.01, 10.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double q0 = value(rng), qT = value(rng), v0 = value(rng), vT = value(rng), a0 = value(rng), aT = value(rng);
    const double T = duration(rng);
    const QuinticCoefficients c = quintic_segment(q0, qT, v0, vT, a0, aT, T);
    const double position_scale = 5.0 + 5.0 * T + 5.0 * T * T;
    EXPECT_NEAR(derivative_at(c, 0, 0.0), q0, kEndCondition * position_scale) << trial;
    EXPECT_NEAR(derivative_at(c, 0, T), qT, kEndCondition * position_scale) << trial;
    EXPECT_NEAR(derivative_at(c, 1, 0.0), v0, kEndCondition * position_scale / T) << trial;
    EXPECT_NEAR(derivative_at(c, 1, T), vT, kEndCondition * position_scale / T) << trial;
    EXPECT_NEAR(derivative_at(c, 2, 0.0), a0, kEndCondition * position_scale / (T * T)) << trial;
    EXPECT_NEAR(derivative_at(c, 2, T), aT, kEndCondition * position_scale / (T * T)) << trial;
  }
}

TEST(QuinticSegment, PieceMatchesTheSingleJointLaw) {
  const Eigen::Vector2d q0(0.5, -1.0), qT(2.0, 1.0), v0(0.1, -0.2), vT(0.3, 0.0), a0(1.0, 0.0), aT(-1.0, 2.0);
  const PieceCoefficients piece = quintic_segment_piece(q0, qT, v0, vT, a0, aT, 1.7);
  for (int j = 0; j < 2; ++j) {
    const QuinticCoefficients c = quintic_segment(q0(j), qT(j), v0(j), vT(j), a0(j), aT(j), 1.7);
    for (int k = 0; k < 6; ++k) EXPECT_EQ(piece(j, k), c[k]);
  }
}

TEST(RestToRestDuration, KnownValues) {
  // dq = 2, vmax = 1, amax = 1. Cubic: max(1.5 * 2, sqrt(6 * 2)) = sqrt(12), set by the acceleration.
  EXPECT_NEAR(rest_to_rest_cubic_duration(2.0, 1.0, 1.0), std::sqrt(12.0), kExact);
  // Quintic: max(15/8 * 2 = 3.75, sqrt(20/sqrt(3)) = 3.398...) = 3.75, set by the velocity.
  EXPECT_NEAR(rest_to_rest_quintic_duration(-2.0, 1.0, 1.0), 3.75, kExact);
  EXPECT_EQ(rest_to_rest_cubic_duration(0.0, 1.0, 1.0), 0.0);
}

TEST(RestToRestDuration, PeaksReachTheBindingLimitExactly) {
  // The closed-form peaks (1.5 dq/T, 6 dq/T^2; 15/8 dq/T, 10/sqrt(3) dq/T^2) checked by the exact check.
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 500; ++trial) {
    const int joints = 1 + trial % 7;
    const Eigen::VectorXd start = random_vector(rng, joints, -3.0, 3.0), end = random_vector(rng, joints, -3.0, 3.0);
    const JointLimits limits = random_limits(rng, joints);
    const Eigen::VectorXd rest = Eigen::VectorXd::Zero(joints);
    for (SegmentPolynomial polynomial : {SegmentPolynomial::cubic, SegmentPolynomial::quintic}) {
      const double duration = rest_to_rest_segment_duration(polynomial, start, end, limits);
      const TrajectoryCheck at = check_piece(segment_piece(polynomial, start, end, rest, rest, duration), duration,
                                             start, end, rest, rest, limits);
      EXPECT_NEAR(worst_ratio(at), 1.0, kLimitRatioSlack) << "trial " << trial;
      const double shorter = duration * (1.0 - 1e-6);
      const TrajectoryCheck below = check_piece(segment_piece(polynomial, start, end, rest, rest, shorter), shorter,
                                                start, end, rest, rest, limits);
      EXPECT_GT(worst_ratio(below), 1.0 + 1e-7) << "trial " << trial;
    }
  }
}

TEST(ShortestSegmentDuration, AtRestEqualsTheClosedForm) {
  // The general search (stationarity polynomials) and the closed form are independent derivations. Regression:
  // at rest the stationarity polynomial is amax gamma'^2, whose double roots were missed before derivative roots
  // were added to the candidates.
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 500; ++trial) {
    const int joints = 1 + trial % 7;
    const Eigen::VectorXd start = random_vector(rng, joints, -3.0, 3.0), end = random_vector(rng, joints, -3.0, 3.0);
    const JointLimits limits = random_limits(rng, joints);
    const Eigen::VectorXd rest = Eigen::VectorXd::Zero(joints);
    for (SegmentPolynomial polynomial : {SegmentPolynomial::cubic, SegmentPolynomial::quintic}) {
      const std::optional<double> searched = shortest_segment_duration(polynomial, start, end, rest, rest, limits);
      ASSERT_TRUE(searched.has_value()) << "trial " << trial;
      const double closed = rest_to_rest_segment_duration(polynomial, start, end, limits);
      EXPECT_NEAR(*searched, closed, kSameDuration * closed) << "trial " << trial;
    }
  }
}

TEST(ShortestSegmentDuration, IsTheBoundAboveWhichLimitsHoldWithBoundaryVelocities) {
  // Oracle: the exact check on a fine grid of durations. Feasibility need not be monotone in T; the law must
  // return the largest infeasible duration, so every grid point above it passes and the grid point just below
  // it fails. The test also requires that some cases are non-monotone, so that it exercises that situation.
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int non_monotone_cases = 0;
  constexpr int kGrid = 300;
  const int trials = std::getenv("TOPTRAJ_LONG_TESTS") != nullptr ? 3000 : 300;
  for (int trial = 0; trial < trials; ++trial) {
    const int joints = 1 + trial % 3;
    const Eigen::VectorXd start = random_vector(rng, joints, -3.0, 3.0), end = random_vector(rng, joints, -3.0, 3.0);
    const JointLimits limits = random_limits(rng, joints);
    Eigen::VectorXd start_velocity(joints), end_velocity(joints);
    for (int j = 0; j < joints; ++j) {
      start_velocity(j) = (2.0 * unit(rng) - 1.0) * limits.velocity(j);
      end_velocity(j) = trial % 2 == 0 ? 0.0 : (2.0 * unit(rng) - 1.0) * limits.velocity(j);
    }
    for (SegmentPolynomial polynomial : {SegmentPolynomial::cubic, SegmentPolynomial::quintic}) {
      const std::optional<double> shortest =
          shortest_segment_duration(polynomial, start, end, start_velocity, end_velocity, limits);
      ASSERT_TRUE(shortest.has_value()) << "trial " << trial;
      const auto ratio_at = [&](double duration) {
        return worst_ratio(check_piece(segment_piece(polynomial, start, end, start_velocity, end_velocity, duration),
                                       duration, start, end, start_velocity, end_velocity, limits));
      };
      EXPECT_NEAR(ratio_at(*shortest), 1.0, kLimitRatioSlack) << "trial " << trial;
      const double step = *shortest / kGrid;
      // Under a sanitizer every tenth grid point above (k = 1, the one just above the bound, included).
      for (int k = 1; k <= 4 * kGrid; k += kSanitizerStride)
        ASSERT_LE(ratio_at(*shortest + k * step), 1.0 + kLimitRatioSlack) << "trial " << trial << " k " << k;
      EXPECT_GT(ratio_at(*shortest - step), 1.0) << "trial " << trial;
      bool feasible_seen = false;
      for (int k = 1; k < kGrid; ++k) {
        const bool feasible = ratio_at(k * step) <= 1.0;
        if (!feasible && feasible_seen) {
          ++non_monotone_cases;
          break;
        }
        feasible_seen = feasible_seen || feasible;
      }
    }
  }
  EXPECT_GT(non_monotone_cases, 0);
  std::cout << "non-monotone cases: " << non_monotone_cases << " of " << 2 * trials << "\n";
}

TEST(RestToRestDuration, JerkLimitKnownValues) {
  // dq = 2, vmax = amax = 10, jmax = 1: the jerk binds. Cubic: constant jerk 12 dq / T^3, T = cbrt(24).
  // Quintic: jerk 60 dq / T^3 at both ends, T = cbrt(120).
  EXPECT_NEAR(rest_to_rest_cubic_duration(2.0, 10.0, 10.0, 1.0), std::cbrt(24.0), kExact);
  EXPECT_NEAR(rest_to_rest_quintic_duration(-2.0, 10.0, 10.0, 1.0), std::cbrt(120.0), kExact);
  // Without a jerk limit (the default, infinity) the earlier values stay.
  EXPECT_NEAR(rest_to_rest_quintic_duration(2.0, 1.0, 1.0), 3.75, kExact);
  EXPECT_THROW(rest_to_rest_quintic_duration(2.0, 1.0, 1.0, -1.0), std::invalid_argument);
}

TEST(ShortestSegmentDuration, KeepsAJerkLimitWithBoundaryVelocities) {
  // The quintic with zero end accelerations and a jerk limit: the returned duration keeps every limit (jerk by
  // the exact check's third derivative), is never shorter than without the jerk limit, and at rest equals the
  // closed form (with boundary velocities the jerk bound is conservative, see smallest_admissible_factor()).
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int joints = 1 + trial % 3;
    const Eigen::VectorXd start = random_vector(rng, joints, -3.0, 3.0), end = random_vector(rng, joints, -3.0, 3.0);
    JointLimits limits = random_limits(rng, joints);
    const JointLimits without_jerk = limits;
    limits.jerk.resize(joints);
    Eigen::VectorXd start_velocity(joints), end_velocity(joints);
    for (int j = 0; j < joints; ++j) {
      limits.jerk(j) = std::pow(10.0, 2.0 * unit(rng));
      start_velocity(j) = trial % 3 == 0 ? 0.0 : (2.0 * unit(rng) - 1.0) * limits.velocity(j);
      end_velocity(j) = trial % 3 == 0 ? 0.0 : (2.0 * unit(rng) - 1.0) * limits.velocity(j);
    }
    const SegmentPolynomial quintic = SegmentPolynomial::quintic;
    const std::optional<double> shortest = shortest_segment_duration(quintic, start, end, start_velocity, end_velocity, limits);
    const std::optional<double> unlimited =
        shortest_segment_duration(quintic, start, end, start_velocity, end_velocity, without_jerk);
    ASSERT_TRUE(shortest && unlimited) << "trial " << trial;
    EXPECT_GE(*shortest, *unlimited * (1.0 - kSameDuration)) << "trial " << trial;
    const TrajectoryCheck check = check_piece(segment_piece(quintic, start, end, start_velocity, end_velocity, *shortest),
                                              *shortest, start, end, start_velocity, end_velocity, limits);
    EXPECT_LE(check.max_jerk_ratio, 1.0 + kLimitRatioSlack) << "trial " << trial;
    EXPECT_LE(worst_ratio(check), 1.0 + kLimitRatioSlack) << "trial " << trial;
    EXPECT_TRUE(check.passes(segment_problem(start, end, start_velocity, end_velocity, limits)))
        << "trial " << trial;
    if (trial % 3 == 0) {
      const double closed = rest_to_rest_segment_duration(quintic, start, end, limits);
      EXPECT_NEAR(*shortest, closed, kSameDuration * closed) << "trial " << trial;
    }
  }
}

TEST(SmallestAdmissibleFactor, KnownProfiles) {
  // v = 2 / T with vmax = 1: T* = 2.
  ScalableVelocityPiece constant;
  constant.scaled_part = {2.0};
  constant.velocity_limit = 1.0;
  constant.acceleration_limit = 1.0;
  ASSERT_TRUE(smallest_admissible_factor(std::span(&constant, 1)).has_value());
  EXPECT_NEAR(*smallest_admissible_factor(std::span(&constant, 1)), 2.0, kExact);
  // v = 3 x / T on [0, 1], so a = 3 / T^2; amax = 0.75 gives T* = 2, velocity 1.5 <= vmax = 10.
  ScalableVelocityPiece ramp;
  ramp.scaled_part = {0.0, 3.0};
  ramp.velocity_limit = 10.0;
  ramp.acceleration_limit = 0.75;
  EXPECT_NEAR(*smallest_admissible_factor(std::span(&ramp, 1)), 2.0, kExact);
  // A fixed part beyond the limit: no factor is admissible.
  ScalableVelocityPiece overshoot = ramp;
  overshoot.fixed_part = {-10.5};
  EXPECT_FALSE(smallest_admissible_factor(std::span(&overshoot, 1)).has_value());
}

TEST(SmallestAdmissibleFactor, FixedPartTouchingTheLimitAtAnEnd) {
  // v = -3x/T - 10 + 5x, vmax = 10, amax = 0.75: v = -10 at x = 0 (a boundary speed at its limit). Velocity:
  // v >= -10 iff 5 - 3/T >= 0, T >= 0.6 (the limit 3/5 of the ratio at the touching end). Acceleration
  // a = (5 - 3/T)/T: a <= 0.75 iff 0.75 T^2 - 5 T + 3 >= 0, i.e. T <= 2/3 or T >= 6 (roots (5 -+ 4)/1.5).
  // Feasible at T = 0.62, infeasible on (2/3, 6): non-monotone, and T* = 6.
  ScalableVelocityPiece touching;
  touching.scaled_part = {0.0, -3.0};
  touching.fixed_part = {-10.0, 5.0};
  touching.velocity_limit = 10.0;
  touching.acceleration_limit = 0.75;
  const std::optional<double> factor = smallest_admissible_factor(std::span(&touching, 1));
  ASSERT_TRUE(factor.has_value());
  EXPECT_NEAR(*factor, 6.0, kExact);
  // v = -3x/T - 10 + 5x^2: the margin 5x^2 is of higher order than the push -3x/T, so v < -10 just after x = 0
  // for every T: no factor works (the ratio 3x / 5x^2 is unbounded at the touching end).
  touching.fixed_part = {-10.0, 0.0, 5.0};
  EXPECT_FALSE(smallest_admissible_factor(std::span(&touching, 1)).has_value());
}

TEST(SegmentLaws, BadInputNamesTheArgumentAndValue) {
  const auto message_of = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message_of([] { cubic_segment(0, 1, 0, 0, -1.0); }).find("duration must be finite and > 0, got -1"),
            std::string::npos);
  EXPECT_NE(message_of([] { quintic_segment(0, 1, 0, 0, 0, NAN, 1.0); }).find("end_acceleration"), std::string::npos);
  EXPECT_NE(message_of([] { rest_to_rest_cubic_duration(1.0, 0.0, 1.0); }).find("velocity_limit must be finite and > 0, got 0"),
            std::string::npos);
  EXPECT_NE(message_of([] { linear_segment_piece(Eigen::Vector2d::Zero(), Eigen::Vector3d::Zero(), 1.0); })
                .find("end_position has 3 joints, expected 2"),
            std::string::npos);
  JointLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, -2.0)};
  EXPECT_NE(message_of([&] {
              rest_to_rest_segment_duration(SegmentPolynomial::cubic, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones(), limits);
            }).find("limits.acceleration[1] must be finite and > 0, got -2"),
            std::string::npos);
}

}  // namespace
}  // namespace toptraj
