// Tests of time and phase synchronization (§4): known solutions, and seeded random multi-joint states checked
// by the exact trajectory check (limits from the polynomial pieces), equal finish times and straightness.

#include "toptraj/synchronization.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kExact;

/// Relative rounding allowed on durations compared across routes.
constexpr double kDurationRounding = 1e-12;
/// [rad/s] or [rad/s^2] allowed component of a piece's velocity or acceleration across the line.
constexpr double kStraightness = 1e-12;

constexpr double kInfinity() { return std::numeric_limits<double>::infinity(); }

Problem problem_of(const SegmentEnds& ends, const JointLimits& limits) {
  Problem problem;
  problem.name = "segment";
  problem.waypoints.resize(ends.start_position.size(), 2);
  problem.waypoints.col(0) = ends.start_position;
  problem.waypoints.col(1) = ends.end_position;
  problem.limits = limits;
  problem.start_velocity = ends.start_velocity;
  problem.end_velocity = ends.end_velocity;
  return problem;
}

void expect_passes_exact_check(const Trajectory& trajectory, const SegmentEnds& ends, const JointLimits& limits,
                               const std::string& context) {
  const Problem problem = problem_of(ends, limits);
  const TrajectoryCheck check = check_trajectory(trajectory, problem);
  EXPECT_EQ(check.first_failure(problem), "") << context;
  EXPECT_LE(check.max_velocity_ratio, 1.0 + testing::kLimitRatioSlack) << context;
  EXPECT_LE(check.max_acceleration_ratio, 1.0 + testing::kLimitRatioSlack) << context;
}

struct RandomSegment {
  SegmentEnds ends;
  JointLimits limits;
};

// Joints 1-7, positions in [-3, 3], limits over two decades as in random_problem(); boundary velocities drawn
// within the limits, with extra weight on equal-sign velocities (blocked intervals) and on zero displacements.
RandomSegment random_segment(std::mt19937_64& rng, bool with_boundary_velocities) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int joints = 1 + static_cast<int>(unit(rng) * 7.0) % 7;
  RandomSegment segment;
  auto& [ends, limits] = segment;
  limits.velocity.resize(joints);
  limits.acceleration.resize(joints);
  ends.start_position.resize(joints);
  ends.end_position.resize(joints);
  ends.start_velocity = Eigen::VectorXd::Zero(joints);
  ends.end_velocity = Eigen::VectorXd::Zero(joints);
  for (int j = 0; j < joints; ++j) {
    limits.velocity(j) = 0.2 * std::pow(10.0, 1.5 * unit(rng));
    limits.acceleration(j) = 0.5 * std::pow(10.0, 1.5 * unit(rng));
    ends.start_position(j) = 6.0 * unit(rng) - 3.0;
    ends.end_position(j) = unit(rng) < 0.1 ? ends.start_position(j) : 6.0 * unit(rng) - 3.0;
    if (!with_boundary_velocities) continue;
    const double same_sign = unit(rng) < 0.5 ? -1.0 : 1.0;
    if (unit(rng) < 0.4) {
      ends.start_velocity(j) = same_sign * unit(rng) * limits.velocity(j);
      ends.end_velocity(j) = same_sign * unit(rng) * limits.velocity(j);
      // Short moves against or along the velocities, where blocked intervals are wide.
      const double stopping = limits.velocity(j) * limits.velocity(j) / limits.acceleration(j);
      ends.end_position(j) = ends.start_position(j) + (2.0 * unit(rng) - 1.0) * stopping;
    } else {
      ends.start_velocity(j) = (2.0 * unit(rng) - 1.0) * limits.velocity(j);
      ends.end_velocity(j) = (2.0 * unit(rng) - 1.0) * limits.velocity(j);
    }
  }
  return segment;
}

std::vector<BangCoastBangInput> joint_inputs(const SegmentEnds& ends, const JointLimits& limits) {
  std::vector<BangCoastBangInput> inputs;
  for (Eigen::Index j = 0; j < limits.velocity.size(); ++j)
    inputs.push_back({ends.end_position(j) - ends.start_position(j), ends.start_velocity(j), ends.end_velocity(j),
                      limits.velocity(j), limits.acceleration(j)});
  return inputs;
}

int random_case_count() { return std::getenv("TOPTRAJ_LONG_TESTS") != nullptr ? 100000 : 5000; }

// --- Known solutions -------------------------------------------------------------------------------------

TEST(TimeSynchronization, SkipsABlockedInterval) {
  // Joint 0: v0 = vT = -1, dq = -0.9, vM = aM = 1: feasible [0.9, 2 - sqrt(0.4)] and [2 + sqrt(0.4), inf)
  // (see bang_coast_bang_test). Joint 1: rest to rest over 1 rad, triangular, T = 2 s, which is blocked for
  // joint 0: the common duration is the end of joint 0's blocked interval.
  const SegmentEnds ends{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-0.9, 1.0), Eigen::Vector2d(-1.0, 0.0),
                         Eigen::Vector2d(-1.0, 0.0)};
  const JointLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0)};
  const TimeSynchronization result = synchronize_in_time(ends, limits);
  EXPECT_NEAR(result.duration, 2.0 + std::sqrt(0.4), kExact);
  EXPECT_NEAR(result.trajectory.duration(), 2.0 + std::sqrt(0.4), kExact);
  for (const BangCoastBangProfile& profile : result.profiles) EXPECT_NEAR(profile.duration(), result.duration, kExact);
  expect_passes_exact_check(result.trajectory, ends, limits, "known gap");
}

TEST(TimeSynchronization, SynchronizedDurationPassesEveryBlockedInterval) {
  // Chained gaps: the maximum minimum (1) lands in (0.5, 2), whose end lands in (1.5, 3).
  const std::vector<FeasibleDurations> joints{{1.0, kInfinity(), kInfinity()}, {0.2, 0.5, 2.0}, {0.1, 1.5, 3.0}};
  EXPECT_EQ(synchronized_duration(joints), 3.0);
  const std::vector<FeasibleDurations> reversed{{0.1, 1.5, 3.0}, {0.2, 0.5, 2.0}, {1.0, kInfinity(), kInfinity()}};
  EXPECT_EQ(synchronized_duration(reversed), 3.0);
}

TEST(PhaseSynchronization, DiagonalMoveMatchesLectureExample1) {
  // Both joints 0 -> 2 rad with vM = aM = 1: u = (1, 1)/sqrt(2), L = 2 sqrt(2), V = A = sqrt(2):
  // the ramps cover V^2/A = sqrt(2) < L (eq. 28), T = L/V + V/A = 3 s, as in §3 Example 1.
  const SegmentEnds ends{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(2.0, 2.0), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const JointLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0)};
  const PhaseSynchronization line = synchronize_in_phase(ends, limits);
  ASSERT_TRUE(line.is_possible()) << line.status.message();
  EXPECT_NEAR(line.path_velocity_limit, std::sqrt(2.0), kExact);
  EXPECT_NEAR(line.path_acceleration_limit, std::sqrt(2.0), kExact);
  EXPECT_NEAR(line.length, 2.0 * std::sqrt(2.0), kExact);
  EXPECT_NEAR(line.trajectory.duration(), 3.0, kExact);
  EXPECT_NEAR(line.trajectory.position_at(1.5)(0), 1.0, kExact);
  expect_passes_exact_check(line.trajectory, ends, limits, "diagonal");
}

TEST(PhaseSynchronization, SaysWhenItIsImpossible) {
  const JointLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0)};
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  const PhaseSynchronization across = synchronize_in_phase({zero, Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, 0.5), zero}, limits);
  EXPECT_FALSE(across.is_possible());
  EXPECT_NE(across.status.message().find("start velocity is not parallel"), std::string::npos) << across.status.message();
  const PhaseSynchronization away = synchronize_in_phase({zero, Eigen::Vector2d(1.0, 1.0), zero, Eigen::Vector2d(-0.5, -0.5)}, limits);
  EXPECT_FALSE(away.is_possible());
  EXPECT_NE(away.status.message().find("end velocity points away"), std::string::npos) << away.status.message();
  const PhaseSynchronization still = synchronize_in_phase({zero, zero, zero, zero}, limits);
  EXPECT_FALSE(still.is_possible());
  EXPECT_NE(still.status.message().find("displacement is zero"), std::string::npos);
}

TEST(Synchronization, RejectsBadInputNamingTheField) {
  const JointLimits limits{Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(1.0, 1.0)};
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  auto message_of = [&](const SegmentEnds& ends, const JointLimits& bad_limits) {
    try {
      synchronize_in_time(ends, bad_limits);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message_of({zero, Eigen::Vector3d::Zero(), zero, zero}, limits).find("ends.end_position"), std::string::npos);
  EXPECT_NE(message_of({zero, zero, Eigen::Vector2d(0.0, 2.0), zero}, limits).find("ends.start_velocity[1]"), std::string::npos);
  EXPECT_NE(message_of({zero, zero, zero, zero}, {Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(1.0, 1.0)}).find("limits.velocity[1]"),
            std::string::npos);
  EXPECT_THROW(synchronize_in_phase({zero, zero, zero, zero}, {Eigen::Vector2d(1.0, 1.0), Eigen::Vector2d(0.0, 1.0)}),
               std::invalid_argument);
}

// --- Randomized ------------------------------------------------------------------------------------------

TEST(TimeSynchronization, RandomStatesFinishTogetherWithinTheLimitsAtTheSmallestCommonDuration) {
  std::mt19937_64 rng(4602);
  int skipped_gaps = 0;
  const int cases = random_case_count();
  for (int k = 0; k < cases; ++k) {
    const auto [ends, limits] = random_segment(rng, /*with_boundary_velocities=*/k % 4 != 0);
    const std::string context = "case " + std::to_string(k);
    const TimeSynchronization result = synchronize_in_time(ends, limits);
    const double rounding = kDurationRounding * std::max(1.0, result.duration);
    ASSERT_EQ(result.profiles.size(), static_cast<std::size_t>(ends.start_position.size()));
    for (const BangCoastBangProfile& profile : result.profiles) ASSERT_NEAR(profile.duration(), result.duration, rounding) << context;
    ASSERT_NEAR(result.trajectory.duration(), result.duration, rounding) << context;
    if (result.duration > 0.0) expect_passes_exact_check(result.trajectory, ends, limits, context);

    // Smallest: the duration is a joint's minimum or the end of a joint's blocked interval, it is feasible
    // for every joint, and every such candidate below it is infeasible for some joint.
    const std::vector<BangCoastBangInput> inputs = joint_inputs(ends, limits);
    std::vector<double> candidates;
    double largest_minimum = 0.0;
    for (const BangCoastBangInput& input : inputs) {
      const FeasibleDurations durations = feasible_durations(input);
      candidates.push_back(durations.minimum);
      largest_minimum = std::max(largest_minimum, durations.minimum);
      if (durations.has_blocked_interval()) candidates.push_back(durations.blocked_end);
    }
    EXPECT_GE(result.duration, largest_minimum) << context;
    if (result.duration > largest_minimum + rounding) ++skipped_gaps;
    bool is_a_candidate = false;
    for (const double candidate : candidates) {
      if (std::abs(candidate - result.duration) <= rounding) is_a_candidate = true;
      if (candidate >= largest_minimum && candidate < result.duration - rounding) {
        bool blocked_somewhere = false;
        for (const BangCoastBangInput& input : inputs) blocked_somewhere |= !profile_for_duration(input, candidate).has_value();
        EXPECT_TRUE(blocked_somewhere) << context << " a smaller common duration " << candidate << " exists";
      }
    }
    EXPECT_TRUE(is_a_candidate) << context;
  }
  // The random states must exercise the gap skipping.
  EXPECT_GT(skipped_gaps, cases / 100);
}

// The last segments of two soak problems (seed 9, 2269 and 107899, trapezoid-stop): 292 s and 2.8e5 s long, with
// a joint that coasts slowly and ramps in 3.5e-7 s or 2.6e-8 s to an end velocity at its limit. The pieces'
// durations are differences of breakpoint times rounded to their ulps, and a ramp evaluated from its start
// overshot that end velocity by its acceleration times the rounding: 1 + 2.6e-8 and 1 + 5.6e-7 of the limit.
TEST(TimeSynchronization, RampsEndingAtAVelocityLimitStayWithinItOnLongSegments) {
  struct Case {
    std::vector<double> start, end, end_velocity, velocity_limit, acceleration_limit;
  };
  const std::vector<Case> cases{
      {{1.8807904584098278, 3.741631048741501, 0.569158028587627},
       {2.7478414288291653, 3.5068916088025377, 0.5093362433056684},
       {0.00042359319039300404, -0.0039052397494516527, -0.023405857407616592},
       {0.002967139212771475, 0.0039052397494516527, 0.04210779616667638},
       {84.32408572323666, 8835.86231279825, 1.6767174484427787}},
      {{-16.34325242621795, 23.088476413822285},
       {14.960960593376187, 28.686272946539848},
       {0.0003286386387185127, -1.993350819457372e-05},
       {0.0003286386387185127, 1.993350819457372e-05},
       {12.04839402553236, 1521.341032151336}}};
  const auto vector_of = [](const std::vector<double>& values) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const SegmentEnds ends{vector_of(c.start), vector_of(c.end), Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.start.size())),
                           vector_of(c.end_velocity)};
    const JointLimits limits{vector_of(c.velocity_limit), vector_of(c.acceleration_limit)};
    ASSERT_FALSE(synchronize_in_phase(ends, limits).is_possible());
    const TimeSynchronization result = synchronize_in_time(ends, limits);
    const TrajectoryCheck check = check_trajectory(result.trajectory, problem_of(ends, limits));
    EXPECT_LE(check.max_velocity_ratio, 1.0 + 1e-15) << "case " << k;
    expect_passes_exact_check(result.trajectory, ends, limits, "case " + std::to_string(k));
  }
}

// Velocity and acceleration columns of every piece lie along the line; the first piece starts on it.
void expect_straight(const Trajectory& trajectory, const SegmentEnds& ends, const std::string& context) {
  const Eigen::VectorXd displacement = ends.end_position - ends.start_position;
  const Eigen::VectorXd direction = displacement.normalized();
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
    const Eigen::VectorXd offset = coefficients.col(0) - ends.start_position;
    EXPECT_LE((offset - offset.dot(direction) * direction).norm(), kStraightness * (1.0 + displacement.norm())) << context;
    for (int k = 1; k <= kMaxPieceDegree; ++k) {
      const Eigen::VectorXd column = coefficients.col(k);
      EXPECT_LE((column - column.dot(direction) * direction).norm(), kStraightness * (1.0 + column.norm())) << context;
    }
  }
}

TEST(PhaseSynchronization, RandomStatesRunStraightWithinTheLimits) {
  std::mt19937_64 rng(1999);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int cases = random_case_count();
  for (int k = 0; k < cases; ++k) {
    RandomSegment segment = random_segment(rng, false);
    auto& [ends, limits] = segment;
    const std::string context = "case " + std::to_string(k);
    const Eigen::VectorXd displacement = ends.end_position - ends.start_position;
    if (displacement.norm() == 0.0) continue;
    const Eigen::VectorXd direction = displacement.normalized();
    double path_velocity_limit = INFINITY, path_acceleration_limit = INFINITY;
    for (Eigen::Index j = 0; j < direction.size(); ++j) {
      if (direction(j) == 0.0) continue;
      path_velocity_limit = std::min(path_velocity_limit, limits.velocity(j) / std::abs(direction(j)));
      path_acceleration_limit = std::min(path_acceleration_limit, limits.acceleration(j) / std::abs(direction(j)));
    }
    // Half of the cases get boundary velocities along the line, within the path speed limit.
    if (k % 2 == 1) {
      ends.start_velocity = unit(rng) * path_velocity_limit * direction;
      ends.end_velocity = unit(rng) * path_velocity_limit * direction;
    }
    const PhaseSynchronization line = synchronize_in_phase(ends, limits);
    ASSERT_TRUE(line.is_possible()) << context << ": " << line.status.message();
    EXPECT_NEAR(line.path_velocity_limit, path_velocity_limit, 1e-12 * path_velocity_limit) << context;
    EXPECT_NEAR(line.path_acceleration_limit, path_acceleration_limit, 1e-12 * path_acceleration_limit) << context;
    expect_passes_exact_check(line.trajectory, ends, limits, context);
    expect_straight(line.trajectory, ends, context);
    // The line is one of the motions time synchronization chooses from, so it is never faster.
    const double time_synchronized = synchronize_in_time(ends, limits).duration;
    EXPECT_GE(line.trajectory.duration(), time_synchronized * (1.0 - kDurationRounding)) << context;
  }
}

TEST(PhaseSynchronization, AnEndVelocityAtItsLimitAndParallelWithinRoundingRunsOnTheLine) {
  // Soak 9/852189's last segment (trapezoid-stop threw): joint 0 ends at its velocity limit, the end velocity is
  // parallel to the line within 5.9e-13 of its size, and its path speed is 1.007e-12 above the line's limit.
  const SegmentEnds ends{Eigen::Vector3d(0.564668, 0.203798, 0.054394), Eigen::Vector3d(0.523266, 0.177541, 0.125108),
                         Eigen::Vector3d::Zero(),
                         Eigen::Vector3d(-0.047546940813952825, -0.0301540994385377, 0.08120946748277849)};
  const JointLimits limits{Eigen::Vector3d(0.047546940813952825, 0.13988120137860624, 13.014805140710516),
                           Eigen::Vector3d(17.175287625669025, 3.5887943038530548, 0.057221167960785475)};
  const PhaseSynchronization line = synchronize_in_phase(ends, limits);
  ASSERT_TRUE(line.is_possible()) << line.status.message();
  EXPECT_EQ(line.path_profile.phase_start_velocities[3], line.path_velocity_limit);
  expect_passes_exact_check(line.trajectory, ends, limits, "end velocity at the limit");
  expect_straight(line.trajectory, ends, "end velocity at the limit");
}

}  // namespace
}  // namespace toptraj
