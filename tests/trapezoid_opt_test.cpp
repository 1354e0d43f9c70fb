// trapezoid-opt: known answers (one segment, one joint through collinear waypoints, the square corner), the
// optimum of small problems found by a grid over the waypoint velocity, never longer than trapezoid-stop, exact
// passage through every waypoint, back-ends agreeing, honest fallbacks and the warm/cold statistics.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "../bench/arm_walk.hpp"
#include "laws/waypoint_velocity_timing.hpp"
#include "methods/method_registry.hpp"
#include "methods/waypoints_within_tolerance.hpp"
#include "nlp/ipopt/blas_idamax.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/trapezoid_nlp.hpp"
#include "test_support.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/bang_coast_bang.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/synchronization.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::bundled_problems;
using testing::kLimitRatioSlack;
using testing::long_tests;
using testing::make_problem;
using testing::random_problem;
using testing::RandomProblemOptions;

// Durations of a converged NLP, re-timed by the closed form: the solver's tolerance plus rounding.
constexpr double kOptimalDurationTolerance = 1e-7;
// trapezoid-opt may exceed a timing it contains (its warm starts) by rounding only.
constexpr double kMemberRounding = 1e-9;
// Passage through a waypoint: the exact check's own allowance [rad].
constexpr double kPassage = 1e-9;
// Ipopt and NLopt on the same problem, where both converge: relative agreement of the durations.
constexpr double kBackEndAgreement = 1e-6;

SolveResult solve_ok(const Problem& problem, const SolveOptions& options = {}) {
  SolveResult result = solve(problem, "trapezoid-opt", options);
  EXPECT_TRUE(result.is_usable()) << problem.name << ": " << result.status;
  return result;
}

// The shortest closed-form timing over a grid of velocities at the one interior waypoint of a 2-joint problem:
// an upper bound on the optimum of the family, as close to it as the grid is fine.
double grid_optimum(const Problem& problem, int steps) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd velocities = stop_waypoint_velocities(problem);
  for (int a = 0; a <= steps; ++a)
    for (int b = 0; b <= steps; ++b) {
      velocities(0, 1) = (2.0 * a / steps - 1.0) * problem.limits.velocity(0);
      velocities(1, 1) = (2.0 * b / steps - 1.0) * problem.limits.velocity(1);
      best = std::min(best, time_waypoint_velocities(problem, velocities).duration);
    }
  return best;
}

// The time-optimal duration of one segment under box limits: the smallest one every joint can do (§4).
double synchronized_optimum(const Problem& problem) {
  std::vector<FeasibleDurations> joints;
  for (int j = 0; j < problem.joint_count(); ++j)
    joints.push_back(feasible_durations({problem.waypoints(j, 1) - problem.waypoints(j, 0), problem.start_velocity(j),
                                         problem.end_velocity(j), problem.limits.velocity(j), problem.limits.acceleration(j)}));
  return synchronized_duration(joints);
}

TEST(TrapezoidOpt, OneSegmentOfOneJointEqualsTrapezoidStop) {
  // §3 Example 1 (T = 3 s) and Example 2 (T = 2 sqrt(2) s).
  EXPECT_NEAR(solve_ok(make_problem({{1}, {3}}, {1}, {1})).trajectory.duration(), 3.0, kOptimalDurationTolerance);
  EXPECT_NEAR(solve_ok(make_problem({{1}, {3}}, {2}, {1})).trajectory.duration(), 2.0 * std::sqrt(2.0), kOptimalDurationTolerance);
  // One joint has no line to keep: trapezoid-stop's profile is the minimum-time one, and so is trapezoid-opt's.
  std::mt19937_64 rng(815);
  RandomProblemOptions options;
  options.min_waypoints = options.max_waypoints = 2;
  options.min_joints = options.max_joints = 1;
  options.boundary_velocity_share = 0.3;
  for (int trial = 0; trial < 40; ++trial) {
    const Problem problem = random_problem(rng, options);
    const SolveResult stopping = solve(problem, "trapezoid-stop");
    ASSERT_TRUE(stopping.is_usable()) << stopping.status;
    EXPECT_NEAR(solve_ok(problem).trajectory.duration(), stopping.trajectory.duration(),
                kMemberRounding * stopping.trajectory.duration()) << "trial " << trial;
  }
}

TEST(TrapezoidOpt, OneSegmentIsTheTimeOptimalSynchronizedDurationNotTrapezoidStop) {
  // With several joints, trapezoid-stop keeps the straight line (phase synchronization, §4): every joint scaled
  // to the slowest one's profile. trapezoid-opt leaves the line: each joint runs its own profile of the common
  // duration, and that duration is the smallest one every joint can do. That is never longer than trapezoid-stop
  // and shorter whenever the line costs time (e.g. one joint binds the velocity and another the acceleration).
  std::mt19937_64 rng(811);
  RandomProblemOptions options;
  options.min_waypoints = options.max_waypoints = 2;
  options.min_joints = 2;
  options.boundary_velocity_share = 0.3;
  int shorter = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Problem problem = random_problem(rng, options);
    const SolveResult optimized = solve_ok(problem);
    const SolveResult stopping = solve(problem, "trapezoid-stop");
    ASSERT_TRUE(stopping.is_usable()) << stopping.status;
    const double optimum = synchronized_optimum(problem);
    EXPECT_NEAR(optimized.trajectory.duration(), optimum, kMemberRounding * optimum) << "trial " << trial;
    EXPECT_LE(optimized.trajectory.duration(), stopping.trajectory.duration() * (1.0 + kMemberRounding)) << "trial " << trial;
    if (optimized.trajectory.duration() < stopping.trajectory.duration() * (1.0 - 1e-6)) ++shorter;
  }
  std::cout << shorter << " of 100 one-segment problems shorter than trapezoid-stop\n";
  EXPECT_GT(shorter, 10) << "so 'equals trapezoid-stop' does not hold for several joints";
}

TEST(TrapezoidOpt, OneJointThroughCollinearWaypointsIsTheSingleMoveWithoutAStop) {
  struct Case {
    double middle, end, velocity_limit, acceleration_limit;
  };
  // Coasting through the waypoint, the waypoint at the peak of a triangle, inside the first ramp, and a
  // waypoint in the last ramp with unequal limits.
  for (const Case& c : {Case{1.0, 3.0, 1.0, 1.0}, Case{1.0, 2.0, 10.0, 1.0}, Case{0.3, 2.0, 10.0, 1.0},
                        Case{2.7, 3.0, 1.5, 0.8}, Case{-1.0, -4.0, 2.0, 3.0}}) {
    const Problem problem = make_problem({{0.0}, {c.middle}, {c.end}}, {c.velocity_limit}, {c.acceleration_limit});
    const double single = minimum_time_profile({c.end, 0.0, 0.0, c.velocity_limit, c.acceleration_limit}).duration();
    const SolveResult result = solve_ok(problem);
    EXPECT_EQ(result.termination, Termination::success) << result.status;
    EXPECT_NEAR(result.trajectory.duration(), single, kOptimalDurationTolerance) << "waypoint " << c.middle << " of " << c.end;
    EXPECT_LE(result.check.max_deviation, kPassage);
  }
}

TEST(TrapezoidOpt, SquareCornerWithoutToleranceIsShorterThanStopping) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0);
  const SolveResult result = solve_ok(square);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  // trapezoid-stop and blend-opt stop at the corner: 4 s. Passing it at speed is 0.876 s shorter (the value
  // in docs/trapezoid-opt.md), and no velocity on a 401 x 401 grid does better.
  EXPECT_LT(result.trajectory.duration(), 4.0);
  EXPECT_NEAR(result.trajectory.duration(), 3.1245303478, 1e-9);
  EXPECT_LE(result.trajectory.duration(), grid_optimum(square, 400) * (1.0 + kMemberRounding));
  EXPECT_LE(result.check.max_deviation, kPassage);
  // The price: the path leaves the two lines by up to 0.2094 rad (a bound, docs/methods.md "Path deviation"),
  // where trapezoid-stop stays on them.
  EXPECT_NEAR(result.check.max_path_deviation, 0.2093765969, 1e-9);
  EXPECT_LE(solve(square, "trapezoid-stop").check.max_path_deviation, 1e-12);
  EXPECT_LE(result.check.max_velocity_ratio, 1.0 + kLimitRatioSlack);
  EXPECT_LE(result.check.max_acceleration_ratio, 1.0 + kLimitRatioSlack);
}

TEST(TrapezoidOpt, SmallProblemsReachTheGridOptimum) {
  // 2 joints, 3 waypoints: the optimum over the one waypoint velocity is bracketed by a fine grid of
  // closed-form timings; the local NLP must reach it (or beat the grid, which only samples).
  std::mt19937_64 rng(812);
  RandomProblemOptions options;
  options.min_joints = options.max_joints = 2;
  options.min_waypoints = options.max_waypoints = 3;
  const int trials = long_tests() ? 200 : 25;
  int reached = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Problem problem = random_problem(rng, options);
    const SolveResult result = solve_ok(problem);
    if (result.trajectory.duration() <= grid_optimum(problem, 120) * (1.0 + 1e-9)) ++reached;
  }
  EXPECT_GE(reached, trials * 9 / 10) << reached << " of " << trials;
}

TEST(TrapezoidOpt, RandomProblemsPassEveryWaypointAndAreNeverLongerThanTrapezoidStop) {
  std::mt19937_64 rng(813);
  RandomProblemOptions options;
  options.boundary_velocity_share = 0.3;
  options.collinear_share = 0.2;
  const int trials = long_tests() ? 1000 : 100;
  int successes = 0, shorter = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Problem problem = random_problem(rng, options);  // any tolerance: trapezoid-opt passes exactly anyway
    const SolveResult optimized = solve(problem, "trapezoid-opt");
    const SolveResult stopping = solve(problem, "trapezoid-stop");
    ASSERT_TRUE(optimized.is_usable()) << "trial " << trial << ": " << optimized.status;
    ASSERT_TRUE(stopping.is_usable()) << "trial " << trial << ": " << stopping.status;
    if (optimized.termination == Termination::success) ++successes;
    EXPECT_EQ(optimized.check.first_failure(problem), "") << "trial " << trial;
    EXPECT_LE(optimized.check.max_deviation, kPassage) << "trial " << trial;
    EXPECT_LE(optimized.trajectory.duration(), stopping.trajectory.duration() * (1.0 + kMemberRounding))
        << "trial " << trial << ": " << optimized.status;
    EXPECT_LE(optimized.trajectory.duration(), optimized.nlp.warm_start_duration * (1.0 + kMemberRounding)) << "trial " << trial;
    if (problem.waypoint_count() > 2 && optimized.trajectory.duration() < stopping.trajectory.duration() * (1.0 - 1e-6)) ++shorter;
  }
  EXPECT_GE(successes, trials * 8 / 10) << "most random problems should converge";
  EXPECT_GE(shorter, trials / 2) << "passing waypoints at speed should usually pay";
}

TEST(TrapezoidOpt, AtToleranceZeroNoLongerThanBlendOptThroughCollinearRuns) {
  // At tolerance 0 blend-opt stops at every real corner but passes collinear waypoints at speed; each of its
  // segments is a bang-coast-bang along the line, so its trajectory lies in trapezoid-opt's family. No warm start
  // of trapezoid-opt passes collinear waypoints at speed along the line, so this rests on the NLP: measured, not
  // guaranteed by construction.
  std::mt19937_64 rng(816);
  RandomProblemOptions options;
  options.max_waypoints = 10;
  options.collinear_share = 0.6;
  const int trials = long_tests() ? 200 : 30;
  int shorter = 0;
  for (int trial = 0; trial < trials; ++trial) {
    Problem problem = random_problem(rng, options);
    problem.tolerance = 0.0;
    const SolveResult blended = solve(problem, "blend-opt");
    ASSERT_TRUE(blended.is_usable()) << blended.status;
    const double duration = solve_ok(problem).trajectory.duration();
    EXPECT_LE(duration, blended.trajectory.duration() * (1.0 + kMemberRounding)) << "trial " << trial;
    if (duration < blended.trajectory.duration() * (1.0 - 1e-6)) ++shorter;
  }
  std::cout << shorter << " of " << trials << " shorter than blend-opt at tolerance 0\n";
}

TEST(TrapezoidOpt, IpoptAndNloptAgreeWhereBothConverge) {
  SolveOptions ipopt_options, nlopt_options;
  nlopt_options.nlp_solver = NlpSolver::nlopt;
  std::vector<Problem> problems = bundled_problems(8);  // the dense SLSQP back-end is for small problems
  std::mt19937_64 rng(814);
  RandomProblemOptions options;
  options.max_waypoints = 6;
  options.max_joints = 4;
  for (int i = 0; i < 20; ++i) problems.push_back(random_problem(rng, options));
  int agreed = 0, both_converged = 0;
  for (const Problem& problem : problems) {
    const SolveResult ipopt = solve(problem, "trapezoid-opt", ipopt_options);
    const SolveResult nlopt = solve(problem, "trapezoid-opt", nlopt_options);
    ASSERT_TRUE(ipopt.is_usable() && nlopt.is_usable()) << problem.name << ": " << ipopt.status << " / " << nlopt.status;
    if (ipopt.termination != Termination::success || nlopt.termination != Termination::success) continue;
    ++both_converged;
    if (std::abs(nlopt.trajectory.duration() - ipopt.trajectory.duration()) <= kBackEndAgreement * ipopt.trajectory.duration())
      ++agreed;
    else  // the NLP is not convex: two solvers may end in different local optima
      std::cout << problem.name << ": ipopt " << ipopt.trajectory.duration() << " s, nlopt " << nlopt.trajectory.duration() << " s\n";
  }
  EXPECT_GE(both_converged, 15);
  EXPECT_GE(agreed, both_converged * 9 / 10) << agreed << " of " << both_converged;
}

TEST(TrapezoidOpt, TheWarmStartOfTheBenchmarkWalksIsWithinTwoPercentOfTheAnswer) {
  // The raised start (laws/waypoint_speed_raise.hpp) is 0.2-1.3 % over the answer on the 10-waypoint benchmark walks,
  // seeds 1-7; the shortest of the stop timing and the spline candidates was 2.9-6.9 % over (docs/trapezoid-opt.md).
  for (int seed = 1; seed <= 7; ++seed) {
    const SolveResult result = solve_ok(bench::arm_walk(10, seed));
    EXPECT_EQ(result.termination, Termination::success) << "seed " << seed << ": " << result.status;
    EXPECT_LT(result.nlp.warm_start_duration, 1.02 * result.trajectory.duration()) << "seed " << seed;
  }
}

TEST(TrapezoidOpt, AnAnswerStuckAtTheRaisedStartIsRetriedFromTheNextCandidate) {
  // problems/random/random-0090 (5 joints, 13 waypoints): from the raised start Ipopt ends at a local optimum longer
  // than it (a fallback to the raised start, 4.1348 s); from the spline candidate's start (4.6001 s) it reaches
  // 3.7929 s, which is returned, and both runs are counted.
  const Problem problem =
      load_problem_file(std::filesystem::path(TOPTRAJ_SOURCE_DIR) / "problems" / "random" / "random-0090.json").problem.with_defaults();
  const SolveResult result = solve_ok(problem);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 3.7929418451, 1e-8);
  EXPECT_NEAR(result.nlp.warm_start_duration, 4.6000936909, 1e-9);
  EXPECT_GT(result.nlp.iterations, 43) << "both starts' iterations";
}

// Ipopt's backend with NlpRunOptions::steep_barrier_decrease and bound_multiplier_step_for_constraints off, as
// trapezoid-opt ran before session 13: the problems below took the retries' paths that way, and no longer do with
// them on (the first run answers them), so the retries are tested without them.
class WithoutSteepBarrierBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRunOptions before = options;
    before.steep_barrier_decrease = before.bound_multiplier_step_for_constraints = false;
    return detail::ipopt_backend().solve(nlp, start, before);
  }
};

TEST(TrapezoidOpt, AFallbackIsRetriedWithTheAdaptiveBarrierUpdate) {
  // problems/random/random-0053 (4 joints, 17 waypoints): from its warm start (the raised start, 2.4273 s; the spline
  // candidate's was 3.3256 s) the monotone barrier update converges to a local optimum of 4.1085 s, a fallback; the
  // second attempt with the adaptive update reaches 2.1743 s (docs/trapezoid-opt.md), and the statistics count both
  // attempts (with the options of session 13 off; with them the first run reaches 2.1743 s itself, 23 iterations).
  const Problem problem =
      load_problem_file(std::filesystem::path(TOPTRAJ_SOURCE_DIR) / "problems" / "random" / "random-0053.json").problem.with_defaults();
  EXPECT_NEAR(solve_ok(problem).trajectory.duration(), 2.1742533118, 1e-8);
  const WithoutSteepBarrierBackend before;
  SolveOptions options;
  options.nlp_backend = &before;
  const SolveResult result = solve_ok(problem, options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.nlp.warm_start_duration, 2.4272671364, 1e-9);
  EXPECT_NEAR(result.trajectory.duration(), 2.1742533118, 1e-8);
  EXPECT_GT(result.nlp.iterations, 30) << "both attempts' iterations";
  EXPECT_EQ(result.nlp.iterations, result.nlp.warm_iterations);
}

TEST(TrapezoidOpt, ARunThatWanderedIsRetriedWithTheAdaptiveBarrierUpdate) {
  // problems/stress/short-next-to-long (3 joints, 41 waypoints): with SuiteSparse's factorization the monotone
  // update converges after 133 iterations to a local optimum of 95.910 s, shorter than the warm start, so no
  // fallback; a run that long is retried with the adaptive update, which reaches 93.568 s, what MUMPS' runs reach
  // (docs/trapezoid-opt.md), with the options of session 13 off; with them 200 iterations in all reach it.
  const Problem problem =
      load_problem_file(std::filesystem::path(TOPTRAJ_SOURCE_DIR) / "problems" / "stress" / "short-next-to-long.json").problem.with_defaults();
  EXPECT_NEAR(solve_ok(problem).trajectory.duration(), 93.568047297, 1e-7);
  const WithoutSteepBarrierBackend before;
  SolveOptions options;
  options.nlp_backend = &before;
  const SolveResult result = solve_ok(problem, options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 93.568047297, 1e-7);
  EXPECT_GT(result.nlp.iterations, 200) << "both attempts' iterations";
}

// Ipopt's backend with every run's options recorded.
class OptionRecordingBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      runs_.push_back(options);
    }
    return detail::ipopt_backend().solve(nlp, start, options);
  }
  std::vector<NlpRunOptions> runs() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return runs_;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<NlpRunOptions> runs_;
};

// The NLP's variables at the stop timing's waypoint velocities and durations (a start off the answer's active set).
std::vector<double> stop_timing_start(const TrapezoidNlp& nlp, const Problem& problem) {
  const Eigen::MatrixXd stop = stop_waypoint_velocities(problem);
  return nlp.variables_from_timing(stop, time_waypoint_velocities(problem, stop));
}

// The options of every NLP run trapezoid-opt asks for on `problem`.
std::vector<NlpRunOptions> run_options_asked_for(const Problem& problem) {
  const OptionRecordingBackend recording;
  SolveOptions solve_options;
  solve_options.nlp_backend = &recording;
  solve_ok(problem, solve_options);
  return recording.runs();
}

// NlpRunOptions::fast_step_computation: Ipopt takes its search directions without the KKT system's residuals
// (whose max-norms go through idamax_, blas_idamax.hpp), in the same iterations and to the same point; trapezoid-opt
// asks for it on every run (docs/performance.md, "Session 11").
TEST(TrapezoidOpt, SearchDirectionsWithoutKktResiduals) {
  const Problem walk = bench::arm_walk(10, 1);
  const TrapezoidNlp nlp(walk);
  const std::vector<double> start = stop_timing_start(nlp, walk);
  NlpRunOptions options;
  options.warm_start = true;
  options.unpivoted_kkt_factorization = true;
  std::vector<NlpRun> runs;
  std::vector<long long> max_norms;
  for (bool fast : {false, true}) {
    options.fast_step_computation = fast;
    const long long before = detail::blas_idamax_calls();
    runs.push_back(detail::ipopt_backend().solve(nlp, start, options));
    max_norms.push_back(detail::blas_idamax_calls() - before);
    ASSERT_TRUE(runs.back().converged) << runs.back().status;
  }
  EXPECT_EQ(runs[1].iterations, runs[0].iterations);
  EXPECT_NEAR(nlp.objective(runs[1].solution), nlp.objective(runs[0].solution), 1e-12 * nlp.objective(runs[0].solution));
  EXPECT_LT(max_norms[1], max_norms[0]) << "the residuals' max-norms were still taken";

  const std::vector<NlpRunOptions> asked = run_options_asked_for(walk);
  ASSERT_FALSE(asked.empty());
  for (const NlpRunOptions& run : asked) EXPECT_TRUE(run.fast_step_computation);
}

// NlpRunOptions::steep_barrier_decrease and bound_multiplier_step_for_constraints: trapezoid-opt asks for both on
// every run, and Ipopt's answer from the same start stays the one without them to 1e-9 (docs/performance.md,
// "Session 13": fewer iterations on the walks and the bundled sets).
TEST(TrapezoidOpt, SteepBarrierDecreaseAndBoundMultiplierStepKeepTheAnswer) {
  const Problem walk = bench::arm_walk(10, 6);
  const TrapezoidNlp nlp(walk);
  const std::vector<double> start = stop_timing_start(nlp, walk);
  NlpRunOptions options;
  options.warm_start = true;
  options.unpivoted_kkt_factorization = true;
  options.fast_step_computation = true;
  std::vector<NlpRun> runs;
  for (bool steep : {false, true}) {
    options.steep_barrier_decrease = options.bound_multiplier_step_for_constraints = steep;
    runs.push_back(detail::ipopt_backend().solve(nlp, start, options));
    ASSERT_TRUE(runs.back().converged) << runs.back().status;
  }
  EXPECT_NEAR(nlp.objective(runs[1].solution), nlp.objective(runs[0].solution), 1e-9 * nlp.objective(runs[0].solution));
  EXPECT_NE(runs[1].solution, runs[0].solution) << "the options changed nothing";

  const std::vector<NlpRunOptions> asked = run_options_asked_for(walk);
  ASSERT_FALSE(asked.empty());
  for (const NlpRunOptions& run : asked) EXPECT_TRUE(run.steep_barrier_decrease && run.bound_multiplier_step_for_constraints);
}

TEST(TrapezoidOpt, IterationLimitFallsBackHonestlyToTheWarmStart) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 1}, {1, 1}, 0.0);
  SolveOptions options;
  options.max_iterations = 1;
  const SolveResult result = solve_ok(square, options);
  EXPECT_EQ(result.termination, Termination::fallback);
  // Under NlpSolver::automatic SLSQP gives a second opinion from the warm start, with the same iteration limit.
  EXPECT_EQ(result.status, "fallback: ipopt returned Maximum_Iterations_Exceeded; then nlopt returned MAXEVAL_REACHED");
  EXPECT_LE(result.trajectory.duration(), result.nlp.warm_start_duration * (1.0 + kMemberRounding));
  EXPECT_LE(result.check.max_deviation, kPassage);
  options.nlp_solver = NlpSolver::ipopt;
  const SolveResult ipopt = solve_ok(square, options);
  EXPECT_EQ(ipopt.termination, Termination::fallback);
  EXPECT_EQ(ipopt.status, "fallback: ipopt returned Maximum_Iterations_Exceeded");

  options.nlp_solver = NlpSolver::nlopt;
  const SolveResult nlopt = solve_ok(square, options);
  EXPECT_EQ(nlopt.termination, Termination::fallback);
  EXPECT_EQ(nlopt.status, "fallback: nlopt returned MAXEVAL_REACHED");
}

// `problem` with a copy of each interior waypoint in `after` inserted behind it, `distance` away [rad] in a random
// direction.
Problem with_near_repeated_waypoints(Problem problem, const std::vector<int>& after, double distance, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::vector<Eigen::VectorXd> points;
  for (int k = 0; k < problem.waypoint_count(); ++k) {
    points.push_back(problem.waypoint(k));
    if (std::find(after.begin(), after.end(), k) == after.end()) continue;
    Eigen::VectorXd direction(problem.joint_count());
    for (double& component : direction) component = normal(rng);
    points.push_back(problem.waypoint(k) + distance * direction.normalized());
  }
  problem.waypoints.resize(problem.joint_count(), static_cast<Eigen::Index>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k) problem.waypoints.col(static_cast<Eigen::Index>(k)) = points[k];
  return problem;
}

// The fuzz input of TrapezoidStop.ShortRampsOnAVeryLongSegmentAreKept: 1.5e-5-s ramps on segments of 1.7e10 s.
// The warm starts' segments dropped those ramps and stepped in velocity by 1.5e-5 rad/s, so every candidate failed
// the check and trapezoid-opt answered "no feasible warm start".
TEST(TrapezoidOpt, ShortRampsOnVeryLongSegmentsGiveAWarmStart) {
  const Problem problem = testing::fuzz_problem_with_short_ramps_on_very_long_segments();
  const SolveResult result = solve(problem, "trapezoid-opt");
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_LE(result.check.max_velocity_jump, 1e-12);
  EXPECT_LE(result.trajectory.duration(), solve(problem, "trapezoid-stop").trajectory.duration() * (1.0 + 1e-12));
}

TEST(TrapezoidOptNearRepeated, CoveredWaypointsAreTheNearRepeatedOnesWithinTheTolerance) {
  // 0 -- 1 -- 1 + 1e-8 -- 1 + 2e-8 (both covered by waypoint 1) -- 2 -- 2 + 1e-4 (not near-repeated) -- end + 1e-8
  // (the last waypoint: never dropped).
  Problem problem = make_problem({{0, 0}, {1, 0}, {1 + 1e-8, 0}, {1 + 2e-8, 0}, {2, 0}, {2 + 1e-4, 0}, {2 + 1e-4, 1e-8}},
                                 {1, 1}, {1, 1}, 1e-3);
  const detail::ThinnedWaypoints thinned = detail::drop_covered_waypoints(problem);
  EXPECT_EQ(thinned.kept, (std::vector<int>{0, 1, 1, 1, 2, 3, 4}));
  ASSERT_EQ(thinned.thinned.waypoint_count(), 5);
  EXPECT_EQ(thinned.thinned.waypoint(2), problem.waypoint(4));
  EXPECT_EQ(thinned.waypoint_times({0.0, 1.0, 2.0, 3.0, 4.0}), (std::vector<double>{0.0, 1.0, 1.0, 1.0, 2.0, 3.0, 4.0}));
  problem.tolerance = 1e-8;  // covers waypoint 2 (1e-8 from waypoint 1), not 3 (2e-8 from it)
  EXPECT_EQ(detail::drop_covered_waypoints(problem).kept, (std::vector<int>{0, 1, 1, 2, 3, 4, 5}));
  problem.tolerance = 0.0;  // half the check's 1e-9 slack covers nothing here
  EXPECT_FALSE(detail::drop_covered_waypoints(problem).any());
}

TEST(TrapezoidOptNearRepeated, CoveredWaypointsCostNothing) {
  // Near-repeated waypoints made the NLP degenerate: on these problems, with copies 1e-8 rad away, Ipopt needed
  // thousands of iterations and ended in the time limit (docs/trapezoid-opt.md, "Near-repeated waypoints").
  std::mt19937_64 rng(2020);
  RandomProblemOptions random;
  random.min_waypoints = 5;
  random.max_waypoints = 10;
  random.min_joints = 3;
  SolveOptions options;
  options.max_solve_time = 5.0;  // a degenerate run ends in a fallback long before the default 30 s
  for (int trial = 0; trial < 6; ++trial) {
    Problem problem = random_problem(rng, random);
    problem.tolerance = 1e-7;
    const SolveResult plain = solve_ok(problem, options);
    const Problem repeated = with_near_repeated_waypoints(problem, {1, problem.waypoint_count() / 2}, 1e-8, rng);
    const SolveResult result = solve_ok(repeated, options);
    EXPECT_EQ(result.termination, Termination::success) << "trial " << trial << ": " << result.status;
    EXPECT_EQ(result.check.first_failure(repeated), "") << "trial " << trial;
    EXPECT_EQ(result.trajectory.duration(), plain.trajectory.duration()) << "trial " << trial << ": the same NLP";
    // The copies, passed within their distance by their originals.
    EXPECT_LE(result.check.max_deviation, 1e-8 + 1e-14) << "trial " << trial;
    EXPECT_EQ(result.trajectory.waypoint_times().size(), static_cast<std::size_t>(repeated.waypoint_count()));
  }
}

TEST(TrapezoidOpt, ReportsWarmAndColdStatistics) {
  const Problem problem = make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 2}, {1, 3}, 0.0);
  SolveOptions options;
  options.measure_cold_start = true;
  const SolveResult result = solve_ok(problem, options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_GT(result.nlp.warm_iterations, 0);
  EXPECT_GT(result.nlp.cold_iterations, 0);
  EXPECT_EQ(result.nlp.iterations, result.nlp.warm_iterations);
  EXPECT_GT(result.nlp.warm_start_duration, result.trajectory.duration());
  options.warm_start = false;
  options.measure_cold_start = false;
  const SolveResult cold = solve_ok(problem, options);
  EXPECT_EQ(cold.nlp.warm_iterations, -1);
  EXPECT_NEAR(cold.trajectory.duration(), result.trajectory.duration(), kBackEndAgreement * result.trajectory.duration());
}

}  // namespace
}  // namespace toptraj
