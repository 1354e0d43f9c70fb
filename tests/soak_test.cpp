// The soak (tests/soak/, docs/reliability.md): its problem drawer, its independent sampled check, and a seeded
// subset of the full run in the default suite (`toptraj_soak` runs the full one).

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "soak/sampled_check.hpp"
#include "soak/soak_problems.hpp"
#include "soak/soak_run.hpp"
#include "test_support.hpp"
#include "toptraj/solve.hpp"

namespace toptraj::soak {
namespace {

bool long_run() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string(value) == "1";
}

void expect_mentions(const std::string& failure, const std::string& word) {
  EXPECT_NE(failure.find(word), std::string::npos) << "expected a failure mentioning '" << word << "', got '" << failure << "'";
}

Problem square_corner(double tolerance) {
  return testing::make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, tolerance);
}

TEST(SoakProblems, EveryKindValidReproducibleAndWithinTheRanges) {
  std::set<std::string> kinds;
  int jerk_limited = 0;
  for (std::int64_t index = 0; index < 2000; ++index) {
    const SoakProblem drawn = draw_soak_problem(7, index);
    kinds.insert(std::string(kind_name(drawn.kind)));
    jerk_limited += drawn.problem.limits.has_jerk();
    ASSERT_TRUE(drawn.problem.validate()) << index << ": " << drawn.problem.validate().message();
    EXPECT_GE(drawn.problem.joint_count(), 1);
    EXPECT_LE(drawn.problem.joint_count(), 7);
    EXPECT_LE(drawn.problem.waypoint_count(), 50);
    EXPECT_LE(drawn.problem.tolerance, 10.0);
    const SoakProblem again = draw_soak_problem(7, index);
    EXPECT_EQ(again.problem.waypoints, drawn.problem.waypoints);
    EXPECT_EQ(again.problem.start_velocity, drawn.problem.start_velocity);
    EXPECT_EQ(again.problem.tolerance, drawn.problem.tolerance);
  }
  EXPECT_EQ(kinds.size(), all_problem_kinds().size());
  EXPECT_GT(jerk_limited, 500);
  EXPECT_LT(jerk_limited, 700);
}

TEST(SoakProblems, CombinedKindsStayValid) {  // regression: an exactly repeated end waypoint gave NaN velocities
  for (std::int64_t index = 9; index < 20000; index += 10) {
    const SoakProblem drawn = draw_soak_problem(20261215, index);
    ASSERT_TRUE(drawn.problem.validate()) << index << ": " << drawn.problem.validate().message();
  }
}

TEST(SoakProblems, MovingEndsReachTheirLimitsExactly) {
  int at_limit = 0;
  for (std::int64_t index = 3; index < 3000; index += 10) {  // kind moving-ends
    const SoakProblem drawn = draw_soak_problem(3, index);
    ASSERT_EQ(drawn.kind, ProblemKind::moving_ends);
    const Eigen::VectorXd& limits = drawn.problem.limits.velocity;
    const double start = drawn.problem.start_velocity.cwiseAbs().cwiseQuotient(limits).maxCoeff();
    const double end = drawn.problem.end_velocity.cwiseAbs().cwiseQuotient(limits).maxCoeff();
    at_limit += (start == 1.0 || end == 1.0);
  }
  EXPECT_EQ(at_limit, 300);
}

TEST(SampledCheck, AcceptsEveryMethodsAnswerOnTheSquareCorner) {
  for (double tolerance : {0.0, 0.05}) {
    const Problem problem = square_corner(tolerance);
    for (const MethodInfo& info : available_methods()) {
      const SolveResult result = solve(problem, info.name);
      ASSERT_TRUE(result.is_usable()) << info.name << ": " << result.status;
      EXPECT_EQ(sampled_check_failure(result.trajectory, problem), "") << info.name;
    }
  }
}

TEST(SampledCheck, CatchesTooFastTooLateAndMissedWaypoints) {
  const Problem problem = square_corner(0.05);
  const SolveResult result = solve(problem, "blend");
  ASSERT_TRUE(result.is_usable());
  Problem stronger = problem;  // only the speed can be exceeded: 1 % faster than the limit
  stronger.limits.acceleration *= 100.0;
  expect_mentions(sampled_check_failure(result.trajectory.time_scaled(0.99 * result.check.max_velocity_ratio), stronger),
                  "velocity ratio");

  Problem slower = problem;
  slower.limits.acceleration *= 0.9;
  slower.limits.velocity *= 2.0;
  expect_mentions(sampled_check_failure(result.trajectory, slower), "acceleration ratio");

  Problem moved = problem;
  moved.waypoints(0, 1) += 0.06;  // outside the corner, 0.085 from it
  moved.waypoints(1, 1) -= 0.06;
  expect_mentions(sampled_check_failure(result.trajectory, moved), "waypoint 1");

  Problem tighter = problem;
  tighter.tolerance = 0.5 * result.check.max_deviation;
  expect_mentions(sampled_check_failure(result.trajectory, tighter), "waypoint 1");

  Problem elsewhere = problem;
  elsewhere.waypoints(0, 2) += 1e-6;
  expect_mentions(sampled_check_failure(result.trajectory, elsewhere), "end position");

  Problem moving = problem;
  moving.start_velocity(0) = 0.5;  // within the limit, but the trajectory starts at rest
  expect_mentions(sampled_check_failure(result.trajectory, moving), "start velocity");
}

TEST(SampledCheck, JudgesPassageOnLongTrajectoriesAtTheirTimeResolution) {
  // Soak problems with tiny accelerations (seed 6, combined kind): cubic-spline's answers, 1.1e6 s and 2.7e6 s long,
  // pass every waypoint to the exact check's 1e-9 rad. Sampled at absolute times, whose rounding moves a position
  // by the speed times an ulp of the duration (up to 2e-7 rad here), they were reported as missing a waypoint by
  // 1.3e-9 rad: false violations of the 2026-12-20 soak.
  for (std::int64_t index : {50779, 64819}) {
    const SoakProblem drawn = draw_soak_problem(6, index);
    const SolveResult result = solve(drawn.problem, "cubic-spline");
    ASSERT_TRUE(result.is_usable()) << index << ": " << result.status;
    EXPECT_GT(result.trajectory.duration(), 1e6) << index;
    EXPECT_EQ(sampled_check_failure(result.trajectory, drawn.problem), "") << index;
  }
}

TEST(SampledCheck, JudgesAWaypointMergedIntoTheEndWithTheEndsEvaluationRounding) {
  // Soak 9/793049: waypoints 43 and 44 are 1.6e-12 rad apart, so the end holds both. quintic-stop's last segment
  // reaches an end velocity of 642 rad/s at 0.016 rad/s^2 by swinging out to 2.2e7 rad, and its end position carries
  // 1.15e-7 rad of evaluation rounding, which both checks allow at the end; the passage of waypoint 43 was held to
  // 1.05e-7 rad and reported as missed, a false violation of the 2026-12-21 soak.
  const SoakProblem drawn = draw_soak_problem(9, 793049);
  const SolveResult result = solve(drawn.problem, "quintic-stop");
  ASSERT_TRUE(result.is_usable()) << result.status;
  EXPECT_GT(result.check.end_position_error, 1e-7);
  EXPECT_EQ(sampled_check_failure(result.trajectory, drawn.problem), "");
}

TEST(SampledCheck, CatchesAJumpAndWaypointsOutOfOrder) {
  const Problem problem = square_corner(0.0);
  const SolveResult result = solve(problem, "trapezoid-stop");
  ASSERT_TRUE(result.is_usable());
  Trajectory broken(2);
  for (int piece = 0; piece < result.trajectory.piece_count(); ++piece) {
    PieceCoefficients coefficients = result.trajectory.piece_coefficients(piece);
    if (piece == 1) coefficients(0, 0) += 1e-4;
    broken.append_piece(result.trajectory.piece_duration(piece), coefficients);
  }
  expect_mentions(sampled_check_failure(broken, problem), "position jump");

  // Back and forth along one line: every waypoint lies on the path, but the second one only before the first.
  const Problem line = testing::make_problem({{0.0}, {1.0}, {0.5}, {2.0}}, {1}, {1});
  const SolveResult there = solve(line, "trapezoid-stop");
  ASSERT_TRUE(there.is_usable());
  EXPECT_EQ(sampled_check_failure(there.trajectory, line), "");
  const Problem reordered = testing::make_problem({{0.0}, {0.5}, {1.0}, {2.0}}, {1}, {1});
  EXPECT_EQ(sampled_check_failure(there.trajectory, reordered), "");  // passes 0.5 on the way to 1
  const Problem impossible = testing::make_problem({{0.0}, {1.0}, {0.5}, {0.9}, {0.2}, {2.0}}, {1}, {1});
  expect_mentions(sampled_check_failure(there.trajectory, impossible), "waypoint");
}

// One quintic piece that passes its middle waypoint where the distance has several minima between two of the 16
// samples (found by a random search): the golden-section refinement missed the passage and reported "waypoint 1:
// nearest distance 0.32 > allowed 0.001", as it reported a passage of soak problem 9/424909 (blend-fixed). A miss is
// now searched again with finer samples; a waypoint that is really missed stays missed (the out-of-order case of
// CatchesAJumpAndWaypointsOutOfOrder, and the same piece with the waypoint moved off its range).
TEST(SampledCheck, FindsAPassageBetweenTwoSamplesWhereTheDistanceHasSeveralMinima) {
  PieceCoefficients coefficients = PieceCoefficients::Zero(1, kMaxPieceDegree + 1);
  coefficients.row(0) << 0.0, -24.406063367663666, 290.5333383011656, 1467.106068608653, -1219.7683074857746,
      -76710.963306104779;
  Trajectory trajectory(1);
  trajectory.append_piece(1.0, coefficients);
  Problem problem;
  problem.name = "quintic";
  problem.waypoints.resize(1, 3);
  problem.waypoints << trajectory.position_at(0.0)(0), 0.32469388522358927, trajectory.position_at(1.0)(0);
  problem.limits.velocity = Eigen::VectorXd::Constant(1, 1e6);
  problem.limits.acceleration = Eigen::VectorXd::Constant(1, 1e8);
  problem.start_velocity = trajectory.velocity_at(0.0);
  problem.end_velocity = trajectory.velocity_at(1.0);
  problem.tolerance = 1e-3;
  EXPECT_EQ(sampled_check_failure(trajectory, problem), "");
  Problem off = problem;
  off.waypoints(0, 1) = 1e4;  // beyond the piece's range
  expect_mentions(sampled_check_failure(trajectory, off), "waypoint 1");
}

TEST(SampledCheck, WithAJerkLimitCatchesAccelerationStepsAndJerk) {
  Problem problem = square_corner(0.0);
  const SolveResult stepped = solve(problem, "trapezoid-stop");  // bang-coast-bang: acceleration steps
  ASSERT_TRUE(stepped.is_usable());
  problem.limits.jerk = Eigen::Vector2d(1e6, 1e6);
  expect_mentions(sampled_check_failure(stepped.trajectory, problem), "acceleration");

  Problem smooth = square_corner(0.0);
  smooth.limits.jerk = Eigen::Vector2d(50.0, 50.0);
  const SolveResult quintic = solve(smooth, "quintic-stop");
  ASSERT_TRUE(quintic.is_usable()) << quintic.status;
  EXPECT_EQ(sampled_check_failure(quintic.trajectory, smooth), "");
  smooth.limits.jerk *= 0.9 * quintic.check.max_jerk_ratio;  // the largest jerk now 1 / 0.9 of its limit
  expect_mentions(sampled_check_failure(quintic.trajectory, smooth), "jerk ratio");
}

TEST(SoakStatus, NumbersAreGrouped) {
  EXPECT_EQ(status_group("fallback: Ipopt returned iteration limit (3000) after 1.5e-3 s, -2 dB"),
            "fallback: Ipopt returned iteration limit (#) after # s, # dB");
  EXPECT_EQ(status_group("law 3(b)"), "law #(b)");
}

// Soak problems of seed 1 (combined and near-collinear kinds, tolerances 2.6e-9 and 2.4e-10) on which blend-opt
// falls back (Restoration_Failed) with and without its rescaled corner variables (docs/blend-opt.md): the rescaled
// run alone ended at longer points (5.29 s, 11.55 s) than the unscaled one (below, measured on main at b2bee6e,
// before the rescaling), so a rescaled fallback is repeated unscaled and the shorter answer kept.
TEST(Soak, BlendOptRescaledFallbacksAreNoLongerThanUnscaledOnes) {
  const std::vector<std::pair<std::int64_t, double>> unscaled_fallbacks = {
      {259, 5.1425813659383746}, {441, 9.4011488296879442}};
  SolveOptions options;
  options.max_solve_time = 300.0;  // both runs, whatever the machine's load
  for (const auto& [index, unscaled] : unscaled_fallbacks) {
    const SolveResult result = solve(draw_soak_problem(1, index).problem, "blend-opt", options);
    ASSERT_TRUE(result.is_usable()) << index << ": " << result.status;
    EXPECT_LE(result.trajectory.duration(), unscaled * (1.0 + 1e-9)) << index << ": " << result.status;
  }
}

// The soak's budget (SoakOptions::max_solve_time, --max-time) reaches every solve and the log's key: at 1e-9 s
// blend-opt succeeds on none of the first block of seed 1 (with the option not passed on, 3 of its 12 in the
// test and 5, all without a jerk limit, from toptraj_soak). Each chunk's log line also holds its CPU seconds.
TEST(Soak, MaxSolveTimeReachesEverySolveAndTheLogKey) {
  const testing::TemporaryDirectory directory;
  SoakOptions options;
  options.count = static_cast<std::int64_t>(all_problem_kinds().size());
  options.chunk_size = static_cast<int>(options.count);
  options.methods = {"blend-opt"};
  options.max_solve_time = 1e-9;
  options.log = directory.path() / "soak.jsonl";
  const Tally tally = run_soak(options);
  EXPECT_EQ(tally.violations(), 0);
  std::int64_t successes = 0, fallbacks = 0;
  for (const auto& [kind, counts] : tally.counts.at("blend-opt")) {
    successes += counts.successes;
    for (const auto& [status, count] : counts.fallbacks) fallbacks += count;
  }
  EXPECT_EQ(successes, 0);
  EXPECT_GT(fallbacks, 0);
  const nlohmann::json line = nlohmann::json::parse(testing::read_text(options.log));
  EXPECT_EQ(line.at("key").at("max_solve_time").get<double>(), 1e-9);
  EXPECT_GE(line.at("cpu_seconds").get<double>(), 0.0);
  EXPECT_EQ(read_soak_logs({options.log}).violations(), 0);
}

// The seeded subset of the soak that the default suite runs (the full counts: docs/reliability.md): 10^4
// problems (10^5 in the long run) for the closed-form methods, one block in 20 for blend-fixed (ten times
// slower than the others) and one in 100 for each NLP method (Ipopt runs one at a time), so that it stays within
// a few minutes on 2 cores (the slowest test of the default suite: 160-370 s measured at loads of 4 to 9). Under a sanitizer (scripts/sanitize.sh, which .ci/run runs) every method runs
// on one block in ten of that (1,000 problems for the closed-form methods, 50 for blend-fixed, 10 for each NLP
// method; testing::kSanitizerStride): the instrumented build is several times slower and .ci/run must stay
// within 30 minutes.
using testing::kSanitizerStride;

TEST(Soak, SeededSubsetHasNoViolation) {
  SoakOptions options;
  options.seed = 20261215;
  options.count = long_run() ? 100000 : 10000;
  options.nlp_stride = 100 * kSanitizerStride;
  for (const MethodInfo& info : available_methods())
    if (const std::string name(info.name); !uses_nlp(name)) options.method_strides[name] = kSanitizerStride;
  options.method_strides["blend-fixed"] = 20 * kSanitizerStride;
  options.threads = 2;
  const Tally tally = run_soak(options);
  std::cout << tally_markdown(tally);
  EXPECT_EQ(tally.violations(), 0);
  for (const MethodInfo& info : available_methods()) {
    ASSERT_TRUE(tally.counts.contains(std::string(info.name))) << info.name;
    std::int64_t problems = 0;
    for (const auto& [kind, counts] : tally.counts.at(std::string(info.name))) problems += counts.problems;
    EXPECT_GE(problems, options.count / options.nlp_stride) << info.name;
    EXPECT_EQ(tally.counts.at(std::string(info.name)).size(), all_problem_kinds().size()) << info.name << ": every kind";
  }
}

}  // namespace
}  // namespace toptraj::soak
