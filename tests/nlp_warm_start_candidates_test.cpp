// solve_from_first_passing_candidate() (methods/nlp_method.hpp): an NLP method starts from its shortest warm-start
// candidate without checking it first, and starts over from the first candidate that passes the exact check when
// the shortest one would be returned and fails. Candidates and the method's run are stand-ins here, so that each
// path is taken on purpose.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include "methods/method_registry.hpp"
#include "methods/nlp_method.hpp"
#include "test_support.hpp"
#include "toptraj/trajectory.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::make_problem;

// One joint from rest at 0 to rest at 1: accelerating at `acceleration` for half the time, then braking.
Trajectory rest_to_rest(double acceleration) {
  const double half = 1.0 / std::sqrt(acceleration);  // acceleration half^2 = 1
  Trajectory trajectory(1);
  const auto vector = [](double value) { return Eigen::VectorXd::Constant(1, value); };
  trajectory.append_piece(half, constant_acceleration_piece(vector(0.0), vector(0.0), vector(acceleration)));
  trajectory.append_piece(half, constant_acceleration_piece(vector(0.5), vector(acceleration * half), vector(-acceleration)));
  return trajectory;
}

// Velocity limit 2, acceleration limit 1: rest_to_rest(4) is twice as fast and breaks the acceleration limit.
const Problem kProblem = make_problem({{0.0}, {1.0}}, {2.0}, {1.0});
const std::vector<double> kCandidateAccelerations = {4.0, 4.0, 1.0, 0.5};  // shortest first

struct NlpRun {
  std::size_t candidate;
  bool warm_was_checked;
  double max_solve_time;
};

// The method's run as run_nlp_method() ends when its solver does not converge: the warm start, unchecked when it
// came so.
detail::MethodOutcome fallback_to(const detail::CheckedTrajectory& warm) {
  detail::MethodOutcome outcome;
  outcome.termination = Termination::fallback;
  outcome.status = "fallback: stand-in";
  outcome.trajectory = warm.trajectory;
  outcome.check = warm.check;
  return outcome;
}

TEST(NlpWarmStartCandidates, AFailingShortestCandidateIsReplacedByTheFirstThatPassesWithinTheTimeLeft) {
  std::vector<NlpRun> runs;
  SolveOptions options;
  options.max_solve_time = 30.0;
  const auto first_run_takes = std::chrono::milliseconds(20);
  const detail::MethodOutcome outcome = detail::solve_from_first_passing_candidate(
      kProblem, kCandidateAccelerations.size(), [](std::size_t c) { return rest_to_rest(kCandidateAccelerations[c]); },
      [&](std::size_t c, detail::CheckedTrajectory warm, const SolveOptions& run_options) {
        runs.push_back({c, warm.check.has_value(), run_options.max_solve_time});
        if (c == 0) std::this_thread::sleep_for(first_run_takes);
        return fallback_to(warm);
      },
      options, "");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].candidate, 0u);
  EXPECT_FALSE(runs[0].warm_was_checked);
  EXPECT_EQ(runs[0].max_solve_time, 30.0);
  EXPECT_EQ(runs[1].candidate, 2u);  // candidate 1 fails its check up front
  EXPECT_TRUE(runs[1].warm_was_checked);
  EXPECT_LE(runs[1].max_solve_time, 30.0 - std::chrono::duration<double>(first_run_takes).count());
  EXPECT_EQ(outcome.termination, Termination::fallback);
  ASSERT_TRUE(outcome.check.has_value());
  EXPECT_EQ(outcome.check->first_failure(kProblem), "");
  EXPECT_DOUBLE_EQ(outcome.trajectory.duration(), 2.0);
}

TEST(NlpWarmStartCandidates, AnAnswerOfTheNlpIsReturnedWithoutAnotherRun) {
  int run_count = 0;
  const detail::MethodOutcome outcome = detail::solve_from_first_passing_candidate(
      kProblem, kCandidateAccelerations.size(), [](std::size_t c) { return rest_to_rest(kCandidateAccelerations[c]); },
      [&](std::size_t, detail::CheckedTrajectory, const SolveOptions&) {
        ++run_count;
        detail::MethodOutcome answer;  // the NLP's own answer, checked
        answer.trajectory = rest_to_rest(1.0);
        answer.check = check_trajectory(answer.trajectory, kProblem);
        return answer;
      },
      SolveOptions{}, "");
  EXPECT_EQ(run_count, 1);
  EXPECT_EQ(outcome.termination, Termination::success);
}

TEST(NlpWarmStartCandidates, AReturnedShortestCandidateThatPassesCarriesItsCheck) {
  int run_count = 0;
  const detail::MethodOutcome outcome = detail::solve_from_first_passing_candidate(
      kProblem, 1, [](std::size_t) { return rest_to_rest(1.0); },
      [&](std::size_t, detail::CheckedTrajectory warm, const SolveOptions&) {
        ++run_count;
        return fallback_to(warm);
      },
      SolveOptions{}, "");
  EXPECT_EQ(run_count, 1);
  ASSERT_TRUE(outcome.check.has_value());
  EXPECT_EQ(outcome.check->max_acceleration_ratio, check_trajectory(rest_to_rest(1.0), kProblem).max_acceleration_ratio);
}

TEST(NlpWarmStartCandidates, NoPassingCandidateIsAFailureThatSaysWhy) {
  const detail::MethodOutcome outcome = detail::solve_from_first_passing_candidate(
      kProblem, 2, [](std::size_t) { return rest_to_rest(4.0); },
      [](std::size_t, detail::CheckedTrajectory warm, const SolveOptions&) { return fallback_to(warm); }, SolveOptions{},
      "stop timing: stand-in reason; ");
  EXPECT_EQ(outcome.termination, Termination::failure);
  EXPECT_NE(outcome.status.find("no feasible warm start: stop timing: stand-in reason; "), std::string::npos) << outcome.status;
  EXPECT_NE(outcome.status.find("acceleration"), std::string::npos) << outcome.status;
  const detail::MethodOutcome none = detail::solve_from_first_passing_candidate(
      kProblem, 0, [](std::size_t) { return rest_to_rest(1.0); },
      [](std::size_t, detail::CheckedTrajectory warm, const SolveOptions&) { return fallback_to(warm); }, SolveOptions{},
      "no candidate");
  EXPECT_EQ(none.termination, Termination::failure);
  EXPECT_EQ(none.status, "no feasible warm start: no candidate");
}

// Both methods through the shared mechanism (blend_opt_method.cpp, trapezoid_opt_method.cpp): a returned warm start
// carries its check, passed, for solve() to gate on; an answer of the NLP carries its own. With no iteration allowed
// the solver returns its start, and the warm start is the answer.
TEST(NlpWarmStartCandidates, EachNlpMethodsReturnedWarmStartCarriesItsPassedCheck) {
  struct Case {
    const char* name;
    detail::MethodFunction run;
    double tolerance;
  };
  for (const Case& c : {Case{"blend-opt", &detail::run_blend_opt, 0.05}, Case{"trapezoid-opt", &detail::run_trapezoid_opt, 0.0}}) {
    const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 1}, {1, 1}, c.tolerance);
    for (int max_iterations : {0, 3000}) {
      const std::string context = std::string(c.name) + ", max_iterations " + std::to_string(max_iterations);
      SolveOptions options;
      options.max_iterations = max_iterations;
      const detail::MethodOutcome outcome = c.run(square, options);
      EXPECT_EQ(outcome.termination, max_iterations == 0 ? Termination::fallback : Termination::success)
          << context << ": " << outcome.status;
      ASSERT_TRUE(outcome.check.has_value()) << context;
      EXPECT_EQ(outcome.check->first_failure(square), "") << context;
      const TrajectoryCheck fresh = check_trajectory(outcome.trajectory, square);  // the check is of this trajectory
      EXPECT_EQ(outcome.check->max_velocity_ratio, fresh.max_velocity_ratio) << context;
      EXPECT_EQ(outcome.check->max_path_deviation, fresh.max_path_deviation) << context;
    }
  }
}

}  // namespace
}  // namespace toptraj
