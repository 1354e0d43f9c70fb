// The forward-backward variant of law 3(b) (SegmentSpeeds::forward_backward, src/laws/corner_speed_pass.cpp):
// always a consistent member of the family that passes the exact check, and on paths whose segments coast it is
// blend-opt's optimum within a hair.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "../bench/arm_walk.hpp"
#include "test_support.hpp"
#include "toptraj/parabolic_blend.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::make_problem;

// Largest relative gap allowed between the plan and blend-opt's NLP optimum on walks whose segments coast
// (measured on these: at most 1.4e-4, at 100 waypoints; 0 to 1e-6 on most: a few segments do not coast).
constexpr double kCoastingWalkGap = 1e-3;
// Rounding allowed on durations computed through a chain of square roots and sums.
constexpr double kDurationRounding = 1e-9;

bool long_tests() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string(value) == "1";
}

// Seeded random problems, a quarter with tolerance 0, half with moving boundaries, a fifth of the waypoints on
// the previous line: every plan is a consistent member whose trajectory passes the exact check.
TEST(ForwardBackwardPlan, RandomProblemsGiveConsistentCheckedPlans) {
  std::mt19937_64 rng(79);
  testing::RandomProblemOptions options;
  options.boundary_velocity_share = 0.5;
  options.collinear_share = 0.2;
  const int count = (long_tests() ? 20000 : 1500) / testing::kSanitizerStride;  // the first tenth under a sanitizer
  for (int n = 0; n < count; ++n) {
    const Problem problem = testing::random_problem(rng, options);
    const ParabolicBlendSolution solution = parabolic_blend(problem, SegmentSpeeds::forward_backward);
    ASSERT_EQ(plan_inconsistency(problem, solution.plan), "") << "problem " << n;
    const TrajectoryCheck check = check_trajectory(solution.trajectory, problem);
    ASSERT_EQ(check.first_failure(problem), "") << "problem " << n;
    ASSERT_NEAR(solution.trajectory.duration(), solution.duration, kDurationRounding * solution.duration) << "problem " << n;
  }
}

// One corner between two long segments (both coast): the corner's own optimum is the family's, so the plan must
// equal blend-opt's NLP optimum. An asymmetric corner with different line limits, so entry and exit speeds differ.
TEST(ForwardBackwardPlan, OneCornerBetweenLongSegmentsIsTheOptimum) {
  const Problem problem = make_problem({{0, 0, 0}, {10, 2, 1}, {12, 12, -3}}, {1.0, 1.5, 0.7}, {2.0, 1.0, 3.0}, 0.05);
  const double plan = parabolic_blend(problem, SegmentSpeeds::forward_backward).duration;
  SolveOptions ipopt;
  ipopt.nlp_solver = NlpSolver::ipopt;
  const SolveResult optimum = solve(problem, "blend-opt", ipopt);
  ASSERT_EQ(optimum.termination, Termination::success) << optimum.status;
  EXPECT_NEAR(plan, optimum.trajectory.duration(), kDurationRounding * plan);
  EXPECT_LT(plan, parabolic_blend(problem, SegmentSpeeds::ramped).duration);
}

// The benchmark's 7-joint walks (segments coast almost everywhere): within kCoastingWalkGap of the NLP optimum.
TEST(ForwardBackwardPlan, ArmWalksAreWithinAHairOfTheNlpOptimum) {
  SolveOptions ipopt;
  ipopt.nlp_solver = NlpSolver::ipopt;
  for (int waypoints : {10, 30, 100}) {
    for (int seed = 0; seed < 3; ++seed) {
      const Problem problem = bench::arm_walk(waypoints, seed);
      const double plan = parabolic_blend(problem, SegmentSpeeds::forward_backward).duration;
      const SolveResult optimum = solve(problem, "blend-opt", ipopt);
      ASSERT_EQ(optimum.termination, Termination::success) << optimum.status;
      EXPECT_LE(plan, optimum.trajectory.duration() * (1.0 + kCoastingWalkGap)) << waypoints << " waypoints, seed " << seed;
      EXPECT_GE(plan, optimum.trajectory.duration() * (1.0 - kDurationRounding)) << waypoints << " waypoints, seed " << seed;
    }
  }
}

}  // namespace
}  // namespace toptraj
