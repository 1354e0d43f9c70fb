// Tests of the single-joint bang-coast-bang law (§3): known solutions from the lecture notes, hand-derived
// blocked intervals, and an independent brute-force reachability reference on seeded random boundary states.

#include "toptraj/bang_coast_bang.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "test_support.hpp"
#include "toptraj/synchronization.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::kExact;

/// Allowed disagreement between two closed-form routes to the same duration, relative to the time scale.
constexpr double kClosedFormAgreement = 1e-9;

double time_scale(const BangCoastBangInput& input) {
  return input.max_velocity / input.max_acceleration + std::abs(input.displacement) / input.max_velocity +
         std::abs(input.start_velocity - input.end_velocity) / input.max_acceleration;
}

// ---------------------------------------------------------------------------------------------------------
// Brute-force reference, written without the law's case analysis. The admissible velocity profiles on [0, T]
// (|v| <= vM, |dv/dt| <= aM, v(0) = v0, v(T) = vT) form a convex set and the distance is linear in v, so the
// distances reachable in exactly T form an interval. Every admissible v lies below the pointwise envelope
// min(vM, v0 + aM t, vT + aM (T - t)) and above max(-vM, v0 - aM t, vT - aM (T - t)); both envelopes are
// themselves admissible once T >= |vT - v0| / aM. The interval's ends are their integrals, computed here by
// the midpoint rule on `cells` cells. The envelopes are piecewise linear with at most four kinks whose slope
// changes by at most 2 aM, so the quadrature error is below aM h^2 (h the cell width); `resolution` doubles it.
struct BruteForceReach {
  bool velocity_reachable = false;  // T >= |vT - v0| / aM
  double shortest = 0.0;            // [rad]
  double longest = 0.0;             // [rad]
  double resolution = 0.0;          // [rad] bound on the quadrature error of either end
};

BruteForceReach brute_force_reach(const BangCoastBangInput& input, double duration, int cells) {
  BruteForceReach reach;
  const double v0 = input.start_velocity, vT = input.end_velocity, vM = input.max_velocity, aM = input.max_acceleration;
  reach.velocity_reachable = duration * aM >= std::abs(vT - v0);
  if (!reach.velocity_reachable || duration == 0.0) return reach;
  const double cell = duration / cells;
  for (int i = 0; i < cells; ++i) {
    const double t = (i + 0.5) * cell;
    reach.longest += std::min({vM, v0 + aM * t, vT + aM * (duration - t)}) * cell;
    reach.shortest += std::max({-vM, v0 - aM * t, vT - aM * (duration - t)}) * cell;
  }
  reach.resolution = 2.0 * aM * cell * cell + 1e-12 * (std::abs(input.displacement) + vM * duration);
  return reach;
}

// Certainly feasible: dq inside the reachable interval by more than the resolution.
bool brute_force_certainly_feasible(const BruteForceReach& reach, double displacement) {
  return reach.velocity_reachable && displacement >= reach.shortest + reach.resolution &&
         displacement <= reach.longest - reach.resolution;
}

// Certainly infeasible: velocity change impossible, or dq outside the interval by more than the resolution.
bool brute_force_certainly_infeasible(const BruteForceReach& reach, double displacement) {
  return !reach.velocity_reachable || displacement < reach.shortest - reach.resolution ||
         displacement > reach.longest + reach.resolution;
}

// ---------------------------------------------------------------------------------------------------------

Problem single_joint_problem(const BangCoastBangInput& input) {
  Problem problem;
  problem.name = "single joint";
  problem.waypoints = Eigen::MatrixXd::Zero(1, 2);
  problem.waypoints(0, 1) = input.displacement;
  problem.limits.velocity = Eigen::VectorXd::Constant(1, input.max_velocity);
  problem.limits.acceleration = Eigen::VectorXd::Constant(1, input.max_acceleration);
  problem.start_velocity = Eigen::VectorXd::Constant(1, input.start_velocity);
  problem.end_velocity = Eigen::VectorXd::Constant(1, input.end_velocity);
  return problem;
}

// A profile exists as claimed: phases consistent, and its trajectory passes the exact check (limits from the
// polynomial pieces, continuity, boundary states).
void expect_valid_profile(const BangCoastBangInput& input, const BangCoastBangProfile& profile, double expected_duration,
                          const std::string& context) {
  const double slack = 1e-12 * time_scale(input);
  EXPECT_NEAR(profile.duration(), expected_duration, slack) << context;
  double position = 0.0, velocity = input.start_velocity, elapsed = 0.0;
  for (int phase = 0; phase < 3; ++phase) {
    const double duration = profile.phase_durations[phase], acceleration = profile.phase_accelerations[phase];
    EXPECT_GE(duration, 0.0) << context << " phase " << phase;
    EXPECT_TRUE(acceleration == 0.0 || std::abs(acceleration) == input.max_acceleration) << context << " phase " << phase;
    EXPECT_NEAR(profile.phase_start_times[phase], elapsed, slack) << context;
    EXPECT_NEAR(profile.phase_start_velocities[phase], velocity, 1e-12 * input.max_velocity) << context;
    position += velocity * duration + 0.5 * acceleration * duration * duration;
    velocity += acceleration * duration;
    elapsed += duration;
  }
  EXPECT_EQ(profile.phase_accelerations[1], 0.0) << context;
  EXPECT_LE(std::abs(profile.coast_velocity()), input.max_velocity) << context;
  EXPECT_NEAR(position, input.displacement, 1e-10 * (std::abs(input.displacement) + input.max_velocity * elapsed)) << context;
  EXPECT_NEAR(velocity, input.end_velocity, 1e-10 * input.max_velocity) << context;
  if (profile.duration() <= 0.0) return;
  const Problem problem = single_joint_problem(input);
  const TrajectoryCheck check = check_trajectory(profile_to_trajectory(profile, 0.0), problem);
  EXPECT_EQ(check.first_failure(problem), "") << context;
  EXPECT_LE(check.max_velocity_ratio, 1.0 + testing::kLimitRatioSlack) << context;
  EXPECT_LE(check.max_acceleration_ratio, 1.0 + testing::kLimitRatioSlack) << context;
}

std::string describe(const BangCoastBangInput& input) {
  char text[256];
  std::snprintf(text, sizeof text, "dq=%.17g v0=%.17g vT=%.17g vM=%.17g aM=%.17g", input.displacement, input.start_velocity,
                input.end_velocity, input.max_velocity, input.max_acceleration);
  return text;
}

// Seeded random boundary states, drawn from families that exercise every branch of the law.
enum class StateFamily { general, overshoot, away_pointing, zero_displacement, same_sign_velocities, at_velocity_limit };
constexpr int kStateFamilies = 6;

BangCoastBangInput random_input(std::mt19937_64& rng, StateFamily family) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto sign = [&] { return unit(rng) < 0.5 ? -1.0 : 1.0; };
  BangCoastBangInput input;
  input.max_velocity = 0.2 * std::pow(10.0, 1.2 * unit(rng));
  input.max_acceleration = 0.5 * std::pow(10.0, 1.3 * unit(rng));
  const double vM = input.max_velocity, aM = input.max_acceleration;
  const double stopping_distance = vM * vM / aM;
  switch (family) {
    case StateFamily::general:
      input.displacement = (2.0 * unit(rng) - 1.0) * 3.0;
      input.start_velocity = (2.0 * unit(rng) - 1.0) * vM;
      input.end_velocity = (2.0 * unit(rng) - 1.0) * vM;
      break;
    case StateFamily::overshoot: {  // moving toward the goal too fast to stop before it
      const double direction = sign();
      input.start_velocity = direction * vM * (0.3 + 0.7 * unit(rng));
      const double stop = input.start_velocity * input.start_velocity / (2.0 * aM);
      input.displacement = direction * stop * unit(rng);
      input.end_velocity = (2.0 * unit(rng) - 1.0) * vM * 0.3;
      break;
    }
    case StateFamily::away_pointing: {
      const double direction = sign();
      input.displacement = direction * stopping_distance * 3.0 * unit(rng);
      input.start_velocity = -direction * vM * unit(rng);
      input.end_velocity = (2.0 * unit(rng) - 1.0) * vM;
      break;
    }
    case StateFamily::zero_displacement:
      input.displacement = 0.0;
      input.start_velocity = (2.0 * unit(rng) - 1.0) * vM;
      input.end_velocity = unit(rng) < 0.3 ? input.start_velocity : (2.0 * unit(rng) - 1.0) * vM;
      break;
    case StateFamily::same_sign_velocities: {  // where blocked intervals live
      const double direction = sign();
      input.start_velocity = direction * vM * unit(rng);
      input.end_velocity = direction * vM * unit(rng);
      input.displacement = sign() * stopping_distance * unit(rng);
      break;
    }
    case StateFamily::at_velocity_limit:
      input.start_velocity = sign() * vM;
      input.end_velocity = unit(rng) < 0.5 ? input.start_velocity : sign() * vM;
      input.displacement = (2.0 * unit(rng) - 1.0) * 2.0 * stopping_distance;
      break;
  }
  return input;
}

// Under a sanitizer the first tenth (every state family still in turn).
int random_case_count() { return (std::getenv("TOPTRAJ_LONG_TESTS") != nullptr ? 60000 : 3000) / testing::kSanitizerStride; }

// --- Known solutions -------------------------------------------------------------------------------------

TEST(BangCoastBang, LectureExample1ReachesTheVelocityLimit) {
  // §3 Example 1: q 1 -> 3 at rest, vM = aM = 1: ta = tc = td = 1 s, T = 3 s (case 1, eqs. 28-30).
  const BangCoastBangProfile profile = minimum_time_profile({2.0, 0.0, 0.0, 1.0, 1.0});
  EXPECT_EQ(profile.profile_case, ProfileCase::velocity_limit);
  EXPECT_NEAR(profile.duration(), 3.0, kExact);
  EXPECT_NEAR(profile.phase_durations[0], 1.0, kExact);
  EXPECT_NEAR(profile.phase_durations[1], 1.0, kExact);
  EXPECT_NEAR(profile.phase_durations[2], 1.0, kExact);
  EXPECT_NEAR(profile.coast_velocity(), 1.0, kExact);
  EXPECT_EQ(profile.phase_accelerations[0], 1.0);
  EXPECT_EQ(profile.phase_accelerations[2], -1.0);
  const ProfileState middle = profile_state_at(profile, 1.5);
  EXPECT_NEAR(middle.position, 1.0, kExact);
  EXPECT_NEAR(middle.velocity, 1.0, kExact);
}

TEST(BangCoastBang, LectureExample2IsTriangular) {
  // §3 Example 2: vM = 2: the ramps meet below the limit at vmax = sqrt(2), T = 2 sqrt(2) s (case 2, eqs. 31-33).
  const BangCoastBangProfile profile = minimum_time_profile({2.0, 0.0, 0.0, 2.0, 1.0});
  EXPECT_EQ(profile.profile_case, ProfileCase::peak);
  EXPECT_NEAR(profile.duration(), 2.0 * std::sqrt(2.0), kExact);
  EXPECT_NEAR(profile.phase_durations[0], std::sqrt(2.0), kExact);
  EXPECT_NEAR(profile.phase_durations[1], 0.0, kExact);
  EXPECT_NEAR(profile.coast_velocity(), std::sqrt(2.0), kExact);
}

TEST(BangCoastBang, LectureExamplesAsTrajectoriesPassTheExactCheck) {
  for (const double vM : {1.0, 2.0}) {
    const BangCoastBangInput input{2.0, 0.0, 0.0, vM, 1.0};
    const BangCoastBangProfile profile = minimum_time_profile(input);
    const Trajectory trajectory = profile_to_trajectory(profile, 1.0);
    EXPECT_NEAR(trajectory.position_at(0.0)(0), 1.0, kExact);
    EXPECT_NEAR(trajectory.position_at(trajectory.duration())(0), 3.0, kExact);
    EXPECT_NEAR(trajectory.velocity_at(trajectory.duration())(0), 0.0, kExact);
    expect_valid_profile(input, profile, profile.duration(), "vM=" + std::to_string(vM));
  }
}

TEST(BangCoastBang, NegativeDisplacementMirrorsThePositiveOne) {
  const BangCoastBangProfile profile = minimum_time_profile({-2.0, 0.0, 0.0, 1.0, 1.0});
  EXPECT_NEAR(profile.duration(), 3.0, kExact);
  EXPECT_NEAR(profile.coast_velocity(), -1.0, kExact);
  EXPECT_EQ(profile.phase_accelerations[0], -1.0);
}

TEST(BangCoastBang, StretchedRestToRestLowersTheCoastSpeed) {
  // dq = 2, vM = aM = 1, T = 4: coast speed vc solves vc T - vc^2 / aM = dq, vc = 2 - sqrt(2).
  const std::optional<BangCoastBangProfile> profile = profile_for_duration({2.0, 0.0, 0.0, 1.0, 1.0}, 4.0);
  ASSERT_TRUE(profile.has_value());
  EXPECT_EQ(profile->profile_case, ProfileCase::coast);
  EXPECT_NEAR(profile->coast_velocity(), 2.0 - std::sqrt(2.0), kExact);
  EXPECT_NEAR(profile->duration(), 4.0, kExact);
  EXPECT_FALSE(profile_for_duration({2.0, 0.0, 0.0, 1.0, 1.0}, 2.9).has_value());
}

TEST(BangCoastBang, BlockedIntervalOfEqualNegativeVelocities) {
  // v0 = vT = -1, dq = -0.9, vM = aM = 1. The shortest distance in T is -T (coast at -vM): T >= 0.9.
  // The longest is -T + T^2/4 for T <= 4 (peak vp = -1 + T/2, eq. 32), >= -0.9 outside (2 - sqrt(0.4), 2 + sqrt(0.4)).
  const BangCoastBangInput input{-0.9, -1.0, -1.0, 1.0, 1.0};
  const FeasibleDurations durations = feasible_durations(input);
  EXPECT_NEAR(durations.minimum, 0.9, kExact);
  ASSERT_TRUE(durations.has_blocked_interval());
  EXPECT_NEAR(durations.blocked_begin, 2.0 - std::sqrt(0.4), kExact);
  EXPECT_NEAR(durations.blocked_end, 2.0 + std::sqrt(0.4), kExact);
  EXPECT_NEAR(minimum_time_profile(input).duration(), 0.9, kExact);
  EXPECT_FALSE(durations.contains(2.0));
  EXPECT_FALSE(profile_for_duration(input, 2.0).has_value());
  EXPECT_TRUE(durations.contains(1.0));
  EXPECT_TRUE(durations.contains(3.0));
  EXPECT_NEAR(durations.earliest_feasible(2.0), 2.0 + std::sqrt(0.4), kExact);
  for (const double duration : {0.9, 1.0, durations.blocked_begin, durations.blocked_end, 3.0, 10.0}) {
    const std::optional<BangCoastBangProfile> profile = profile_for_duration(input, duration);
    ASSERT_TRUE(profile.has_value()) << duration;
    expect_valid_profile(input, *profile, duration, "T=" + std::to_string(duration));
  }
}

TEST(BangCoastBang, ZeroDisplacementWithEqualVelocities) {
  // dq = 0, v0 = vT = 1, vM = aM = 1: standing still in time is T = 0; otherwise the joint must reverse
  // through -vM and come back: the shortest distance T - T^2/4 is > 0 on (0, 4), so (0, 4) is blocked.
  const BangCoastBangInput input{0.0, 1.0, 1.0, 1.0, 1.0};
  const FeasibleDurations durations = feasible_durations(input);
  EXPECT_EQ(durations.minimum, 0.0);
  EXPECT_NEAR(durations.blocked_begin, 0.0, kExact);
  EXPECT_NEAR(durations.blocked_end, 4.0, kExact);
  EXPECT_EQ(minimum_time_profile(input).duration(), 0.0);
  const std::optional<BangCoastBangProfile> reverse = profile_for_duration(input, 4.0);
  ASSERT_TRUE(reverse.has_value());
  EXPECT_NEAR(reverse->coast_velocity(), -1.0, kExact);
  expect_valid_profile(input, *reverse, 4.0, "reverse");
}

TEST(BangCoastBang, TinyDisplacementFarBelowTheLimitsScaleStillMoves) {
  // Soak problem 23419 of seed 8: 4.5e-8 rad rest to rest at vM = 121 rad/s, aM = 0.0057 rad/s^2, so vM^2 / aM
  // is 2.6e6 rad. A slack relative to that scale accepted the zero-duration profile (and the trajectory then
  // started at the second waypoint). The answer is the triangle T = 2 sqrt(dq / aM).
  const BangCoastBangInput input{4.5238411683357072e-08, 0.0, 0.0, 121.46020781435499, 0.005719231107107564};
  const BangCoastBangProfile profile = minimum_time_profile(input);
  const double triangle = 2.0 * std::sqrt(input.displacement / input.max_acceleration);
  EXPECT_EQ(profile.profile_case, ProfileCase::peak);
  EXPECT_NEAR(profile.duration(), triangle, 1e-12 * triangle);
  expect_valid_profile(input, profile, profile.duration(), "minimum time");
  EXPECT_FALSE(profile_for_duration(input, 0.5 * triangle).has_value());
  const std::optional<BangCoastBangProfile> stretched = profile_for_duration(input, 3.0 * triangle);
  ASSERT_TRUE(stretched.has_value());
  expect_valid_profile(input, *stretched, 3.0 * triangle, "stretched");
}

TEST(BangCoastBang, OvershootGoesPastTheGoalAndComesBack) {
  // v0 = 1 toward dq = 0.1 at aM = 1 needs 0.5 rad to stop: brake to a negative peak and return.
  // vp^2 = -aM dq + v0^2 / 2 (eq. 32 with a = -aM) = 0.4: vp = -sqrt(0.4), T = (1 + 2 sqrt(0.4)) s.
  const BangCoastBangProfile profile = minimum_time_profile({0.1, 1.0, 0.0, 1.0, 1.0});
  EXPECT_EQ(profile.profile_case, ProfileCase::peak);
  EXPECT_NEAR(profile.coast_velocity(), -std::sqrt(0.4), kExact);
  EXPECT_NEAR(profile.duration(), 1.0 + 2.0 * std::sqrt(0.4), kExact);
}

TEST(BangCoastBang, RejectsBadInputNamingTheField) {
  auto message_of = [](const BangCoastBangInput& input) {
    try {
      minimum_time_profile(input);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  EXPECT_NE(message_of({1.0, 0.0, 0.0, -1.0, 1.0}).find("max_velocity"), std::string::npos);
  EXPECT_NE(message_of({1.0, 0.0, 0.0, -1.0, 1.0}).find("-1"), std::string::npos);
  EXPECT_NE(message_of({1.0, 0.0, 0.0, 1.0, 0.0}).find("max_acceleration"), std::string::npos);
  EXPECT_NE(message_of({NAN, 0.0, 0.0, 1.0, 1.0}).find("displacement"), std::string::npos);
  EXPECT_NE(message_of({1.0, 1.5, 0.0, 1.0, 1.0}).find("start_velocity"), std::string::npos);
  EXPECT_NE(message_of({1.0, 0.0, -2.0, 1.0, 1.0}).find("end_velocity"), std::string::npos);
  EXPECT_THROW(feasible_durations({1.0, 0.0, 0.0, 1.0, -3.0}), std::invalid_argument);
  EXPECT_THROW(profile_for_duration({1.0, 0.0, 0.0, 1.0, 1.0}, -1.0), std::invalid_argument);
  EXPECT_THROW(profile_for_duration({1.0, 0.0, 0.0, 1.0, 1.0}, INFINITY), std::invalid_argument);
}

// --- Randomized, against the brute force -----------------------------------------------------------------

constexpr int kBruteForceCells = 600;

TEST(BangCoastBang, MinimumTimeIsNeverSlowerThanBruteForceAndAgreesWithIt) {
  std::mt19937_64 rng(20260101);
  const int cases = random_case_count();
  int blocked_cases = 0;
  for (int k = 0; k < cases; ++k) {
    const BangCoastBangInput input = random_input(rng, static_cast<StateFamily>(k % kStateFamilies));
    const std::string context = describe(input);
    const BangCoastBangProfile fastest = minimum_time_profile(input);
    const FeasibleDurations durations = feasible_durations(input);
    const double minimum = fastest.duration();
    // The candidate route and the feasible-set route agree on the minimum.
    ASSERT_NEAR(durations.minimum, minimum, kClosedFormAgreement * time_scale(input)) << context;
    expect_valid_profile(input, fastest, minimum, context);
    if (durations.has_blocked_interval()) ++blocked_cases;
    // The brute force reaches dq at the law's minimum (up to its resolution) ...
    const BruteForceReach at_minimum = brute_force_reach(input, minimum, kBruteForceCells);
    EXPECT_FALSE(brute_force_certainly_infeasible(at_minimum, input.displacement)) << context;
    // ... and certainly not at any duration on a fine grid below it: the law is never slower.
    const int grid = 200;
    for (int i = 0; i < grid && minimum > 0.0; ++i) {
      const double duration = minimum * i / grid;
      const BruteForceReach reach = brute_force_reach(input, duration, kBruteForceCells);
      ASSERT_FALSE(brute_force_certainly_feasible(reach, input.displacement)) << context << " faster T=" << duration;
    }
  }
  // The families must actually produce blocked intervals, or the feasible-set tests below prove little.
  EXPECT_GT(blocked_cases, cases / 20);
  RecordProperty("blocked_intervals", blocked_cases);
}

TEST(BangCoastBang, FeasibleDurationsAgreeWithBruteForceAndEveryProfileExists) {
  std::mt19937_64 rng(77);
  const int cases = random_case_count();
  int confirmed_gaps = 0, gaps = 0, profiles_checked = 0;
  for (int k = 0; k < cases; ++k) {
    const BangCoastBangInput input = random_input(rng, static_cast<StateFamily>(k % kStateFamilies));
    const std::string context = describe(input);
    const FeasibleDurations durations = feasible_durations(input);
    const double horizon = 1.5 * (durations.has_blocked_interval() ? durations.blocked_end : durations.minimum) + 0.5 * time_scale(input);
    const int grid = 120;
    for (int i = 0; i <= grid; ++i) {
      const double duration = horizon * i / grid;
      const BruteForceReach reach = brute_force_reach(input, duration, kBruteForceCells);
      const std::optional<BangCoastBangProfile> profile = profile_for_duration(input, duration);
      if (brute_force_certainly_feasible(reach, input.displacement)) {
        ASSERT_TRUE(durations.contains(duration)) << context << " T=" << duration;
        ASSERT_TRUE(profile.has_value()) << context << " T=" << duration;
      } else if (brute_force_certainly_infeasible(reach, input.displacement)) {
        ASSERT_FALSE(durations.contains(duration)) << context << " T=" << duration;
        ASSERT_FALSE(profile.has_value()) << context << " T=" << duration;
      }
      // The law agrees with itself: a profile exists exactly where the feasible set says (away from its ends).
      const double edge = 1e-9 * time_scale(input);
      const bool near_edge = std::abs(duration - durations.minimum) < edge || std::abs(duration - durations.blocked_begin) < edge ||
                             std::abs(duration - durations.blocked_end) < edge;
      if (!near_edge) {
        ASSERT_EQ(profile.has_value(), durations.contains(duration)) << context << " T=" << duration;
      }
      if (profile) {
        expect_valid_profile(input, *profile, duration, context + " T=" + std::to_string(duration));
        ++profiles_checked;
      }
    }
    // The ends of the feasible set are feasible (closed), the inside of the blocked interval is not.
    for (const double end : {durations.minimum, durations.blocked_begin, durations.blocked_end}) {
      if (!std::isfinite(end)) continue;
      const std::optional<BangCoastBangProfile> profile = profile_for_duration(input, end);
      ASSERT_TRUE(profile.has_value()) << context << " end T=" << end;
      expect_valid_profile(input, *profile, end, context + " end");
    }
    if (durations.has_blocked_interval()) {
      ++gaps;
      const double middle = 0.5 * (durations.blocked_begin + durations.blocked_end);
      EXPECT_FALSE(profile_for_duration(input, middle).has_value()) << context;
      const BruteForceReach reach = brute_force_reach(input, middle, kBruteForceCells);
      EXPECT_FALSE(brute_force_certainly_feasible(reach, input.displacement)) << context << " gap middle";
      if (brute_force_certainly_infeasible(reach, input.displacement)) ++confirmed_gaps;
    }
  }
  // Most detected gaps are deep enough for the brute force to confirm them on its own.
  EXPECT_GT(gaps, cases / 20);
  EXPECT_GT(confirmed_gaps, gaps * 3 / 4);
  RecordProperty("blocked_intervals", gaps);
  RecordProperty("confirmed_by_brute_force", confirmed_gaps);
  RecordProperty("profiles_checked", profiles_checked);
}

TEST(BangCoastBang, MotionsFarBelowTheLimitsScaleKeepTheirProfiles) {
  // Displacements and boundary speeds down to 1e-18 of vM^2 / aM and vM, and the same states rescaled by
  // up to eight decades in distance and six in time: the minimum-time profile is the feasible set's minimum and
  // reaches dq, and every end of the feasible set has a profile (time_synchronize() relies on both).
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int cases = random_case_count();
  for (int k = 0; k < cases; ++k) {
    BangCoastBangInput input = random_input(rng, static_cast<StateFamily>(k % kStateFamilies));
    if (k % 2 == 0) {  // a tiny motion: dq and the boundary speeds shrunk, the limits kept
      const double shrink = std::pow(10.0, -18.0 * unit(rng));
      input.displacement *= shrink;
      input.start_velocity *= std::sqrt(shrink);
      input.end_velocity *= std::sqrt(shrink);
    }
    const double distance = std::pow(10.0, 16.0 * unit(rng) - 8.0), time = std::pow(10.0, 12.0 * unit(rng) - 6.0);
    input.displacement *= distance;
    input.start_velocity *= distance / time;
    input.end_velocity *= distance / time;
    input.max_velocity *= distance / time;
    input.max_acceleration *= distance / (time * time);
    const std::string context = describe(input);
    const FeasibleDurations durations = feasible_durations(input);
    const BangCoastBangProfile fastest = minimum_time_profile(input);
    ASSERT_NEAR(fastest.duration(), durations.minimum, 1e-9 * durations.minimum) << context;
    double position = 0.0, speed_terms = std::abs(input.displacement);
    for (int phase = 0; phase < 3; ++phase) {
      const double step = fastest.phase_durations[phase], v = fastest.phase_start_velocities[phase];
      position += v * step + 0.5 * fastest.phase_accelerations[phase] * step * step;
      speed_terms += (std::abs(v) + std::abs(fastest.phase_start_velocities[phase + 1])) * step;
    }
    ASSERT_NEAR(position, input.displacement, 1e-10 * speed_terms) << context;
    for (const double end : {durations.minimum, durations.blocked_begin, durations.blocked_end}) {
      if (!std::isfinite(end)) continue;
      ASSERT_TRUE(profile_for_duration(input, end).has_value()) << context << " end T=" << end;
    }
    if (durations.minimum > 0.0 && !durations.has_blocked_interval()) {
      ASSERT_FALSE(profile_for_duration(input, 0.5 * durations.minimum).has_value()) << context;
    }
  }
}

TEST(BangCoastBang, StretchedProfileAtTheMinimumIsTheMinimumTimeProfile) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 2000; ++k) {
    const BangCoastBangInput input = random_input(rng, static_cast<StateFamily>(k % kStateFamilies));
    const BangCoastBangProfile fastest = minimum_time_profile(input);
    const std::optional<BangCoastBangProfile> stretched = profile_for_duration(input, fastest.duration());
    ASSERT_TRUE(stretched.has_value()) << describe(input);
    // Same motion: compare the states at a few instants.
    for (const double fraction : {0.1, 0.37, 0.5, 0.81}) {
      const double t = fraction * fastest.duration();
      const double tolerance = 1e-9 * (std::abs(input.displacement) + input.max_velocity * time_scale(input));
      EXPECT_NEAR(profile_state_at(*stretched, t).position, profile_state_at(fastest, t).position, tolerance) << describe(input);
    }
  }
}

// Profiles that share a duration only to within profiles_to_trajectory()'s slack (1e-12 of it, as joints
// synchronized by a numerical search can): joint 1 lasts 5e-13 s longer than joint 0 and ends with a 1e-13-s ramp.
// Its last piece must be that ramp. Its phase was found against the profile's own switch times, which lie past
// the shared duration's breakpoints, and the ramp came out as a coast.
TEST(ProfilesToTrajectory, ALastRampShorterThanTheDurationsSlackStaysARamp) {
  constexpr double kLastRamp = 1e-13, kLonger = 5e-13;
  BangCoastBangProfile coasting;  // 1 rad at 1 rad/s in 1 s
  coasting.phase_durations = {0.0, 1.0, 0.0};
  coasting.phase_start_times = {0.0, 0.0, 1.0, 1.0};
  coasting.phase_start_positions = {0.0, 0.0, 1.0, 1.0};
  coasting.phase_start_velocities = {1.0, 1.0, 1.0, 1.0};
  BangCoastBangProfile ramping;  // ramps at 1 rad/s^2 to 0.5 rad/s, coasts, and ramps on for kLastRamp
  const double coast = 0.5 + kLonger - kLastRamp;
  ramping.phase_durations = {0.5, coast, kLastRamp};
  ramping.phase_accelerations = {1.0, 0.0, 1.0};
  ramping.phase_start_times = {0.0, 0.5, 0.5 + coast, 1.0 + kLonger};
  ramping.phase_start_velocities = {0.0, 0.5, 0.5, 0.5 + kLastRamp};
  ramping.phase_start_positions = {0.0, 0.125, 0.125 + 0.5 * coast, 0.125 + 0.5 * coast + 0.5 * kLastRamp};
  const std::vector<BangCoastBangProfile> profiles{coasting, ramping};
  const Trajectory trajectory = profiles_to_trajectory(profiles, Eigen::VectorXd::Zero(2));
  const int last = trajectory.piece_count() - 1;
  EXPECT_NEAR(trajectory.piece_duration(last), kLastRamp, 1e-15);
  EXPECT_EQ(2.0 * trajectory.piece_coefficients(last)(1, 2), 1.0);  // the ramp's acceleration, not a coast's 0
}

// A first ramp negligible in time (4 ulps of the duration) and in speed has no piece of its own: the piece after it
// starts a little before the coast and must still coast. Joint 0 ramps up and down over 1e5 s; joint 1 ramps for
// 2e-17 s at 10 rad/s^2 and then coasts at 2e-16 rad/s. Its first piece, up to joint 0's switch at 5e4 s, came out
// as a rest at its start velocity, and the next piece began 1e-11 rad (5e4 s of the coast) away from its end.
TEST(ProfilesToTrajectory, APieceAfterADroppedFirstRampCoasts) {
  constexpr double kDuration = 1e5, kHalf = 0.5 * kDuration, kRamp = 2e-17, kCoastVelocity = 10.0 * kRamp;
  BangCoastBangProfile triangle;  // 25,000 rad: up at 1e-5 rad/s^2 to 0.5 rad/s, and down again
  triangle.phase_durations = {kHalf, 0.0, kHalf};
  triangle.phase_accelerations = {1e-5, 0.0, -1e-5};
  triangle.phase_start_times = {0.0, kHalf, kHalf, kDuration};
  triangle.phase_start_velocities = {0.0, 0.5, 0.5, 0.0};
  triangle.phase_start_positions = {0.0, 12500.0, 12500.0, 25000.0};
  BangCoastBangProfile creeping;
  const double ramp_distance = 0.5 * kCoastVelocity * kRamp, coast = kDuration - kRamp;
  creeping.phase_durations = {kRamp, coast, 0.0};
  creeping.phase_accelerations = {10.0, 0.0, 0.0};
  creeping.phase_start_times = {0.0, kRamp, kDuration, kDuration};
  creeping.phase_start_velocities = {0.0, kCoastVelocity, kCoastVelocity, kCoastVelocity};
  creeping.phase_start_positions = {0.0, ramp_distance, ramp_distance + kCoastVelocity * coast, ramp_distance + kCoastVelocity * coast};
  // Too short and too small for a piece of its own.
  ASSERT_LT(kRamp, 4.0 * std::numeric_limits<double>::epsilon() * kDuration);
  ASSERT_LT(kCoastVelocity, 4.0 * std::numeric_limits<double>::epsilon());
  const std::vector<BangCoastBangProfile> profiles{triangle, creeping};
  const Trajectory trajectory = profiles_to_trajectory(profiles, Eigen::VectorXd::Zero(2));
  ASSERT_EQ(trajectory.piece_count(), 2);
  const PieceCoefficients& first = trajectory.piece_coefficients(0);
  EXPECT_EQ(first(1, 1), kCoastVelocity);
  const double first_end = first(1, 0) + first(1, 1) * kHalf + first(1, 2) * kHalf * kHalf;
  EXPECT_NEAR(first_end, trajectory.piece_coefficients(1)(1, 0), 1e-15);
  EXPECT_NEAR(trajectory.position_at(kDuration)(1), creeping.phase_start_positions[3], 1e-15);
}

// Ramps far shorter than 4 ulps of a 1.7e10-s segment still change the speed by far more than a rounding, so each
// keeps a piece of its own, and the pieces between late switches whose times round together are placed by their
// exact times to go. Joint 2 ramps for 1.5e-5 s to its 1.5e-5 rad/s limit, joint 0 for 5.8e-11 s, joint 1 for
// 1.7e-49 s (a fuzz input of session 15, its last segment). Before, the ramps were left out, the velocity stepped
// by 1.5e-5 rad/s at each end, and joint 1's last piece was evaluated 5.8e-11 s back along its 1.7e-49-s last ramp.
TEST(ProfilesToTrajectory, RampsFarBelowTheDurationsUlpsKeepTheirPiecesOnAVeryLongSegment) {
  const std::vector<BangCoastBangInput> inputs{{1.000001907338633, 0.0, 0.0, 1.0, 1.0000000000142675},
                                               {-2.938735888003363e-39, 0.0, 0.0, 1.0, 1.0},
                                               {262144.0000305176, 0.0, 0.0, 1.52587890625e-05, 1.0}};
  std::vector<BangCoastBangProfile> profiles(inputs.size());
  const double duration = time_synchronize(inputs, profiles);
  ASSERT_GT(duration, 1.7e10);
  ASSERT_LT(profiles[2].phase_durations[0], 4.0 * std::numeric_limits<double>::epsilon() * duration);
  const Trajectory trajectory = profiles_to_trajectory(profiles, Eigen::VectorXd::Zero(3));
  for (int piece = 0; piece < trajectory.piece_count(); ++piece) {
    const PieceCoefficients& c = trajectory.piece_coefficients(piece);
    const double h = trajectory.piece_duration(piece);
    const Eigen::VectorXd start_velocity = c.col(1), end_velocity = c.col(1) + 2.0 * h * c.col(2);
    const Eigen::VectorXd expected_start =
        piece == 0 ? Eigen::VectorXd::Zero(3)
                   : Eigen::VectorXd(trajectory.piece_coefficients(piece - 1).col(1) +
                                     2.0 * trajectory.piece_duration(piece - 1) * trajectory.piece_coefficients(piece - 1).col(2));
    EXPECT_LE((start_velocity - expected_start).cwiseAbs().maxCoeff(), 1e-15) << "piece " << piece;
    if (piece + 1 == trajectory.piece_count()) {
      EXPECT_LE(end_velocity.cwiseAbs().maxCoeff(), 1e-15);
    }
  }
}

}  // namespace
}  // namespace toptraj
