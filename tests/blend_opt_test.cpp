// blend-opt: known answers from the lecture notes, the family's members as bounds, back-ends agreeing,
// honest fallbacks and thread safety.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "../bench/arm_walk.hpp"
#include "test_support.hpp"
#include "toptraj/blended_plan.hpp"
#include "toptraj/parabolic_blend.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

using testing::bundled_problems;
using testing::kLimitRatioSlack;
using testing::long_tests;
using testing::make_problem;
using testing::random_problem;
using testing::RandomProblemOptions;

// Durations of a converged NLP: the solver's tolerance (1e-10) plus the repair's rounding.
constexpr double kOptimalDurationTolerance = 1e-7;
// Ipopt and NLopt on the same problem: durations agree to this relative error (the brief's figure).
constexpr double kBackEndAgreement = 1e-6;
// blend-opt may exceed a family member it contains by rounding only.
constexpr double kMemberRounding = 1e-9;
// Problems this large are left out of the quick runs (set TOPTRAJ_LONG_TESTS=1 for all of them).
constexpr int kQuickWaypointLimit = 500;

SolveResult solve_ok(const Problem& problem, const std::string& method, const SolveOptions& options = {}) {
  SolveResult result = solve(problem, method, options);
  EXPECT_TRUE(result.is_usable()) << problem.name << " " << method << ": " << result.status;
  return result;
}

bool has_rest_boundaries(const Problem& problem) {
  return problem.start_velocity.isZero(0.0) && problem.end_velocity.isZero(0.0);
}

bool has_real_corner(const Problem& problem) {
  for (int k = 1; k + 1 < problem.waypoint_count(); ++k) {
    const Eigen::VectorXd incoming = (problem.waypoint(k) - problem.waypoint(k - 1)).normalized();
    const Eigen::VectorXd outgoing = (problem.waypoint(k + 1) - problem.waypoint(k)).normalized();
    if ((incoming - outgoing).norm() > 1e-6) return true;
  }
  return false;
}

TEST(BlendOpt, SingleSegmentFromRestToRestIsTheTrapezoidLaw) {
  // §3 Example 1: q 1 -> 3, vM = aM = 1: t_a = t_d = 1 s, t_c = 1 s, T = 3 s.
  const SolveResult first = solve_ok(make_problem({{1}, {3}}, {1}, {1}), "blend-opt");
  EXPECT_EQ(first.termination, Termination::success) << first.status;
  EXPECT_NEAR(first.trajectory.duration(), 3.0, kOptimalDurationTolerance);
  // §3 Example 2: vM = 2: the peak sqrt(aM dq) = sqrt(2) < 2 (case 2, eq. 32), T = 2 sqrt(2) s.
  const SolveResult second = solve_ok(make_problem({{1}, {3}}, {2}, {1}), "blend-opt");
  EXPECT_EQ(second.termination, Termination::success) << second.status;
  EXPECT_NEAR(second.trajectory.duration(), 2.0 * std::sqrt(2.0), kOptimalDurationTolerance);
}

TEST(BlendOpt, SquareCornerWithToleranceReachesTheFamilysOptimum) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  const SolveResult result = solve_ok(square, "blend-opt");
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  // Symmetric optimum: corner speed s with blend duration b = s (both joints at their acceleration limit),
  // deviation sqrt(2) s b / 8 = tol, so s^2 = 8 tol / sqrt(2); each segment ramps 0 -> 1 -> s with no coast,
  // which fits exactly: (2 - s^2) / 2 + s b / 2 = 1. Duration 2 (2 - s) + s = 4 - s.
  const double corner_speed = std::sqrt(8.0 * 0.05 / std::sqrt(2.0));
  EXPECT_NEAR(corner_speed, 0.5318, 1e-4);
  EXPECT_NEAR(result.trajectory.duration(), 4.0 - corner_speed, kOptimalDurationTolerance);
  EXPECT_LE(result.trajectory.duration(), 3.470);
  EXPECT_LE(result.check.max_deviation, 0.05 + 1e-9);
  EXPECT_LE(result.check.max_velocity_ratio, 1.0 + kLimitRatioSlack);
  EXPECT_LE(result.check.max_acceleration_ratio, 1.0 + kLimitRatioSlack);
  // Constant-velocity blends (blend-fixed) need about 4.29 s here: the optimum is far better.
  const SolveResult fixed = solve(square, "blend-fixed");
  if (fixed.is_usable()) {
    EXPECT_LT(result.trajectory.duration(), fixed.trajectory.duration());
  }
}

TEST(BlendOpt, SquareCornerWithoutToleranceStops) {
  const SolveResult result = solve_ok(make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0), "blend-opt");
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 4.0, kOptimalDurationTolerance);  // two Example-1-like segments of 2 s
}

TEST(BlendOpt, CollinearWaypointsArePassedAtSpeed) {
  // Two collinear segments with tolerance 0 are the single segment (0,0) -> (1,2): along u = (1,2)/sqrt(5) the
  // path limits are V = A = sqrt(5) and L = sqrt(5), so (§3 case 1) T = L / V + V / A = 2 s.
  const SolveResult result = solve_ok(make_problem({{0, 0}, {0.5, 1}, {1, 2}}, {1, 2}, {1, 2}, 0.0), "blend-opt");
  const SolveResult single = solve_ok(make_problem({{0, 0}, {1, 2}}, {1, 2}, {1, 2}, 0.0), "blend-opt");
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), single.trajectory.duration(), kOptimalDurationTolerance);
  EXPECT_NEAR(single.trajectory.duration(), 2.0, kOptimalDurationTolerance);
}

// True when law 3(b) with ramped segments is shorter than `blend` (law 3(b), constant speeds): then the
// family's optimum is certainly below `blend`, so blend-opt must be strictly shorter. (Where it is not, `blend`
// can be optimal: on problems/stress/repeated-waypoints.json, a regular polygon whose corners all bind the
// tolerance, Ipopt and NLopt both end on the `blend` plan.)
bool blend_law_is_beaten_in_closed_form(const Problem& problem) {
  const double constant = plan_duration(problem, parabolic_blend_plan(problem, SegmentSpeeds::constant));
  const double ramped = plan_duration(problem, parabolic_blend_plan(problem, SegmentSpeeds::ramped));
  return ramped < constant * (1.0 - 1e-6);
}

TEST(BlendOpt, NeverLongerThanTheFamilysClosedFormMembersOnBundledProblems) {
  int compared = 0, better_than_stopping = 0, better_than_blend = 0;
  for (const Problem& problem : bundled_problems(long_tests() ? 1 << 30 : kQuickWaypointLimit)) {
    const SolveResult optimized = solve_ok(problem, "blend-opt");
    if (!optimized.is_usable()) continue;
    const bool corners_to_cut = problem.tolerance > 0.0 && has_real_corner(problem);
    // `blend` is a member of the family for every problem; `trapezoid-stop` only with rest boundaries (with
    // moving ends it time-synchronizes the boundary segments, off the straight line).
    const SolveResult blend = solve(problem, "blend");
    if (blend.is_usable()) {
      ++compared;
      EXPECT_LE(optimized.trajectory.duration(), blend.trajectory.duration() * (1.0 + kMemberRounding))
          << problem.name << ": " << optimized.status;
      if (corners_to_cut && blend_law_is_beaten_in_closed_form(problem)) {
        EXPECT_LT(optimized.trajectory.duration(), blend.trajectory.duration() * (1.0 - 1e-6)) << problem.name;
        ++better_than_blend;
      }
    }
    const SolveResult stopping = solve(problem, "trapezoid-stop");
    if (stopping.is_usable() && has_rest_boundaries(problem)) {
      ++compared;
      EXPECT_LE(optimized.trajectory.duration(), stopping.trajectory.duration() * (1.0 + kMemberRounding))
          << problem.name << ": " << optimized.status;
      if (corners_to_cut) {
        EXPECT_LT(optimized.trajectory.duration(), stopping.trajectory.duration() * (1.0 - 1e-6)) << problem.name;
        ++better_than_stopping;
      }
    }
  }
  EXPECT_GE(compared, 40);
  EXPECT_GE(better_than_stopping, 15);
  EXPECT_GE(better_than_blend, 15);
}

TEST(BlendOpt, IpoptAndNloptAgreeWhereBothConverge) {
  SolveOptions ipopt_options, nlopt_options;
  nlopt_options.nlp_solver = NlpSolver::nlopt;
  int agreed = 0;
  for (const Problem& problem : bundled_problems(20)) {  // the dense SLSQP back-end is for small problems
    const SolveResult ipopt = solve(problem, "blend-opt", ipopt_options);
    const SolveResult nlopt = solve(problem, "blend-opt", nlopt_options);
    ASSERT_TRUE(ipopt.is_usable() && nlopt.is_usable()) << problem.name << ": " << ipopt.status << " / " << nlopt.status;
    if (ipopt.termination != Termination::success || nlopt.termination != Termination::success) continue;
    EXPECT_NEAR(nlopt.trajectory.duration(), ipopt.trajectory.duration(), kBackEndAgreement * ipopt.trajectory.duration())
        << problem.name;
    ++agreed;
  }
  EXPECT_GE(agreed, 15);
}

// NlpSolver::automatic: SLSQP on a small walk from its near-optimal forward-backward start, Ipopt on a larger
// one; the back-end used is in the result, and the answers equal Ipopt's.
TEST(BlendOpt, AutomaticSolverChoosesByStartAndSizeAndAgreesWithIpopt) {
  SolveOptions ipopt_options;
  ipopt_options.nlp_solver = NlpSolver::ipopt;
  for (int waypoints : {10, 30}) {
    const Problem walk = bench::arm_walk(waypoints, 1);
    const SolveResult automatic = solve(walk, "blend-opt");
    const SolveResult ipopt = solve(walk, "blend-opt", ipopt_options);
    ASSERT_EQ(automatic.termination, Termination::success) << automatic.status;
    ASSERT_EQ(ipopt.termination, Termination::success) << ipopt.status;
    EXPECT_EQ(automatic.nlp.solver, waypoints == 10 ? "nlopt" : "ipopt");
    EXPECT_EQ(ipopt.nlp.solver, "ipopt");
    EXPECT_LE(automatic.trajectory.duration(), ipopt.trajectory.duration() * (1.0 + kMemberRounding)) << waypoints;
    EXPECT_GE(automatic.trajectory.duration(), ipopt.trajectory.duration() * (1.0 - kMemberRounding)) << waypoints;
  }
  // A bundled problem whose start is not near-optimal (few segments coast) goes to Ipopt.
  const SolveResult lecture = solve(bundled_problems(20).front(), "blend-opt");
  EXPECT_EQ(lecture.nlp.solver, "ipopt");
  EXPECT_EQ(nlp_solver_named("auto"), NlpSolver::automatic);
  EXPECT_EQ(nlp_solver_named("IPOPT"), std::nullopt);
}

// SLSQP stops once its steps change the duration by rounding only (nlopt_backend.cpp, kObjectiveTolerance): on the
// 10-waypoint walk of seed 2 after 3 evaluations, where a tolerance of 5 ulps took 9; Ipopt's answer all the same.
TEST(BlendOpt, SlsqpStopsOnceItsStepsChangeTheDurationByRoundingOnly) {
  const Problem walk = bench::arm_walk(10, 2);
  SolveOptions ipopt_options;
  ipopt_options.nlp_solver = NlpSolver::ipopt;
  const SolveResult automatic = solve(walk, "blend-opt");
  const SolveResult ipopt = solve(walk, "blend-opt", ipopt_options);
  ASSERT_EQ(automatic.termination, Termination::success) << automatic.status;
  ASSERT_EQ(ipopt.termination, Termination::success) << ipopt.status;
  EXPECT_EQ(automatic.nlp.solver, "nlopt");
  EXPECT_LE(automatic.nlp.iterations, 4);
  EXPECT_NEAR(automatic.trajectory.duration(), ipopt.trajectory.duration(), kMemberRounding * ipopt.trajectory.duration());
}

TEST(BlendOpt, IterationLimitFallsBackHonestlyToAFeasibleTrajectory) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 1}, {1, 1}, 0.05);
  SolveOptions options;
  options.max_iterations = 1;
  const SolveResult result = solve(square, "blend-opt", options);
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_EQ(result.termination, Termination::fallback);
  // Under NlpSolver::automatic SLSQP gives a second opinion from the warm start, with the same iteration limit.
  EXPECT_EQ(result.status, "fallback: ipopt returned Maximum_Iterations_Exceeded; then nlopt returned MAXEVAL_REACHED");
  EXPECT_LE(result.trajectory.duration(), result.nlp.warm_start_duration * (1.0 + kMemberRounding));

  options.nlp_solver = NlpSolver::ipopt;
  const SolveResult ipopt = solve(square, "blend-opt", options);
  EXPECT_EQ(ipopt.termination, Termination::fallback);
  EXPECT_EQ(ipopt.status, "fallback: ipopt returned Maximum_Iterations_Exceeded");

  options.nlp_solver = NlpSolver::nlopt;
  const SolveResult nlopt = solve(square, "blend-opt", options);
  ASSERT_TRUE(nlopt.is_usable()) << nlopt.status;
  EXPECT_EQ(nlopt.termination, Termination::fallback);
  EXPECT_EQ(nlopt.status, "fallback: nlopt returned MAXEVAL_REACHED");
}

TEST(BlendOpt, ReportsWarmAndColdStatistics) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 2}, {1, 3}, 0.05);
  SolveOptions options;
  options.measure_cold_start = true;
  const SolveResult result = solve_ok(problem, "blend-opt", options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_GT(result.nlp.warm_iterations, 0);
  EXPECT_GT(result.nlp.cold_iterations, 0);
  EXPECT_GE(result.nlp.warm_solve_time_ms, 0.0);
  EXPECT_GE(result.nlp.cold_solve_time_ms, 0.0);
  EXPECT_EQ(result.nlp.iterations, result.nlp.warm_iterations);
  EXPECT_GT(result.nlp.warm_start_duration, result.trajectory.duration());
  // The cold start reaches the same optimum.
  options.warm_start = false;
  options.measure_cold_start = false;
  const SolveResult cold = solve_ok(problem, "blend-opt", options);
  EXPECT_NEAR(cold.trajectory.duration(), result.trajectory.duration(), kBackEndAgreement * result.trajectory.duration());
  EXPECT_EQ(cold.nlp.warm_iterations, -1);
}

TEST(BlendOpt, RandomProblemsGiveCheckedTrajectoriesNoLongerThanStopping) {
  std::mt19937_64 rng(4602);
  RandomProblemOptions options;
  options.boundary_velocity_share = 0.3;
  const int trials = long_tests() ? 2000 : 150;
  int successes = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Problem problem = random_problem(rng, options);
    const SolveResult optimized = solve(problem, "blend-opt");
    const SolveResult stopping = solve(problem, "trapezoid-stop");
    ASSERT_TRUE(optimized.is_usable()) << "trial " << trial << ": " << optimized.status;
    if (optimized.termination == Termination::success) ++successes;
    if (stopping.is_usable() && has_rest_boundaries(problem)) {
      EXPECT_LE(optimized.trajectory.duration(), stopping.trajectory.duration() * (1.0 + kMemberRounding))
          << "trial " << trial << ": " << optimized.status;
    }
    EXPECT_LE(optimized.trajectory.duration(), optimized.nlp.warm_start_duration * (1.0 + kMemberRounding)) << "trial " << trial;
  }
  EXPECT_GE(successes, trials * 9 / 10) << "most random problems should converge";
}

TEST(BlendOpt, ConcurrentSolvesEqualSerialSolves) {
  std::mt19937_64 rng(31);
  RandomProblemOptions options;
  options.min_waypoints = 6;
  options.max_waypoints = 20;
  std::vector<Problem> problems;
  for (int i = 0; i < 16; ++i) problems.push_back(random_problem(rng, options));
  std::vector<SolveResult> serial;
  for (const Problem& problem : problems) serial.push_back(solve(problem, "blend-opt"));
  for (NlpSolver solver : {NlpSolver::ipopt, NlpSolver::nlopt}) {
    SolveOptions solve_options;
    solve_options.nlp_solver = solver;
    std::vector<SolveResult> reference;
    for (const Problem& problem : problems) reference.push_back(solve(problem, "blend-opt", solve_options));
    std::vector<SolveResult> concurrent(problems.size());
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
      threads.emplace_back([&, t] {
        for (std::size_t i = t; i < problems.size(); i += 4) concurrent[i] = solve(problems[i], "blend-opt", solve_options);
      });
    for (std::thread& thread : threads) thread.join();
    for (std::size_t i = 0; i < problems.size(); ++i) {
      EXPECT_EQ(concurrent[i].status, reference[i].status) << "problem " << i;
      EXPECT_EQ(concurrent[i].trajectory.duration(), reference[i].trajectory.duration()) << "problem " << i;
      EXPECT_EQ(concurrent[i].nlp.iterations, reference[i].nlp.iterations) << "problem " << i;
    }
  }
  for (std::size_t i = 0; i < problems.size(); ++i) EXPECT_TRUE(serial[i].is_usable()) << serial[i].status;
}

}  // namespace
}  // namespace toptraj
