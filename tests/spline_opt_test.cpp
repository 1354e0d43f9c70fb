// spline-opt (docs/spline-opt.md): the knot-spline law, the NLP's derivatives, known answers (the closed-form
// cubic, the lecture's spline example, a two-segment symmetric case worked by hand) and random properties.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "../bench/arm_walk.hpp"
#include "laws/knot_spline.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/spline_nlp.hpp"
#include "nlp_test_support.hpp"
#include "test_support.hpp"
#include "toptraj/polynomial_segments.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

using detail::KnotLayout;
using detail::KnotSpline;
using detail::KnotSplineEnds;
using testing::kExact;
using testing::kLimitRatioSlack;

// The NLP shrinks the limits by this share, so its optimum is that much longer than the true one.
constexpr double kMarginSlack = 1e-6;
constexpr double kPassage = 1e-9;  // [rad] relative to the coordinates' scale

bool long_tests() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string(value) == "1";
}

Problem with_jerk(Problem problem, double jerk) {
  problem.limits.jerk = Eigen::VectorXd::Constant(problem.joint_count(), jerk);
  return problem;
}

TEST(KnotLayout, ClassicHasOneExtraKnotInTheFirstAndTheLastSegment) {
  const KnotLayout three = KnotLayout::classic(3);
  EXPECT_EQ(three.waypoint_knots, (std::vector<int>{0, 2, 3, 5}));
  EXPECT_EQ(three.piece_count(), 5);
  EXPECT_FALSE(three.is_waypoint(1));
  EXPECT_TRUE(three.is_waypoint(3));
  const KnotLayout one = KnotLayout::classic(1);  // both extra knots inside the single segment
  EXPECT_EQ(one.waypoint_knots, (std::vector<int>{0, 3}));
  const KnotLayout denser = KnotLayout::classic(2, 2);
  EXPECT_EQ(denser.pieces_per_segment, (std::vector<int>{4, 4}));
  EXPECT_EQ(denser.piece_durations(std::vector<double>{2.0, 4.0}), (std::vector<double>{0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1}));
}

// The lecture's §2.3 example (q = 0, 3, 2 rad, 1 s per segment, rest to rest): with free end accelerations and no
// given extra knots the law is the clamped spline, so its pieces are the lecture's cubics, split at the extra knots:
// segment 1 q(t) = -4.5 t^3 + 7.5 t^2, segment 2 q(t) = 3.5 t^3 - 6 t^2 + 1.5 t + 3.
TEST(KnotSpline, FreeEndsGiveTheLecturesClampedSpline) {
  const Problem problem = testing::make_problem({{0.0}, {3.0}, {2.0}}, {5.0}, {16.0});
  const KnotLayout layout = KnotLayout::classic(2);
  const std::vector<double> durations = layout.piece_durations(std::vector<double>{1.0, 1.0});
  const std::optional<KnotSpline> spline = detail::solve_knot_spline(problem, layout, durations, KnotSplineEnds::free_acceleration);
  ASSERT_TRUE(spline);
  const Trajectory trajectory = detail::knot_spline_trajectory(*spline, layout);
  EXPECT_EQ(trajectory.piece_count(), 4);
  for (double t = 0.0; t <= 2.0; t += 0.125) {
    const double expected = t <= 1.0 ? -4.5 * t * t * t + 7.5 * t * t
                                     : 3.5 * std::pow(t - 1, 3) - 6 * std::pow(t - 1, 2) + 1.5 * (t - 1) + 3;
    EXPECT_NEAR(trajectory.position_at(t)(0), expected, kExact) << "t = " << t;
  }
  EXPECT_NEAR(spline->velocities(0, 2), 1.5, kExact);  // the lecture's waypoint velocity at q1
}

TEST(KnotSpline, ZeroEndAccelerationsAndExactPassage) {
  std::mt19937_64 rng(91);
  for (int trial = 0; trial < 200; ++trial) {
    testing::RandomProblemOptions options;
    options.boundary_velocity_share = 0.5;
    const Problem problem = testing::random_problem(rng, options);
    const KnotLayout layout = KnotLayout::classic(problem.segment_count(), trial % 3);
    std::vector<double> segment_durations;
    std::uniform_real_distribution<double> duration(0.2, 2.0);
    for (int s = 0; s < problem.segment_count(); ++s) segment_durations.push_back(duration(rng));
    const std::optional<KnotSpline> spline = detail::solve_knot_spline(
        problem, layout, layout.piece_durations(segment_durations), KnotSplineEnds::zero_acceleration);
    ASSERT_TRUE(spline) << "trial " << trial;
    const Trajectory trajectory = detail::knot_spline_trajectory(*spline, layout);
    EXPECT_LE(trajectory.acceleration_at(0.0).cwiseAbs().maxCoeff(), kExact) << "trial " << trial;
    EXPECT_LE(trajectory.acceleration_at(trajectory.duration()).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LE(testing::largest_breakpoint_acceleration_step(trajectory), 1e-8) << "trial " << trial;
    for (int w = 0; w < problem.waypoint_count(); ++w)
      EXPECT_LE((trajectory.position_at(trajectory.waypoint_times()[w]) - problem.waypoint(w)).cwiseAbs().maxCoeff(), 1e-9)
          << "trial " << trial << " waypoint " << w;
    EXPECT_LE((trajectory.velocity_at(trajectory.duration()) - problem.end_velocity).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// A random problem of up to 3 joints and 5 waypoints, half of them with boundary velocities or jerk limits.
Problem small_random_problem(std::mt19937_64& rng) {
  testing::RandomProblemOptions options;
  options.max_waypoints = 5;
  options.max_joints = 3;
  options.boundary_velocity_share = 0.5;
  options.jerk_share = 0.5;
  return testing::random_problem(rng, options);
}

TEST(SplineNlp, DerivativesMatchFiniteDifferencesAndIpoptsChecker) {
  std::mt19937_64 rng(92);
  for (int trial = 0; trial < 12; ++trial) {
    const Problem problem = small_random_problem(rng);
    // Exact speed rows on every piece, on none, or on a random half of the (joint, piece) pairs.
    const KnotLayout layout = KnotLayout::classic(problem.segment_count(), trial % 2);
    std::vector<char> exact(static_cast<std::size_t>(problem.joint_count() * layout.piece_count()), trial % 3 == 0 ? 1 : 0);
    if (trial % 3 == 2)
      for (char& piece : exact) piece = static_cast<char>(rng() % 2);
    const SplineNlp nlp(problem, layout, 0.7, 1e-3, exact);
    const std::vector<double> x = testing::random_point(nlp, rng);
    const std::string label = "trial " + std::to_string(trial);
    testing::expect_derivatives_match_finite_differences(nlp, x, rng, label);
    if (trial < 4) testing::expect_ipopt_derivative_checker_passes(nlp, x, label);
  }
}

TEST(SplineNlp, AKnotSplinesVariablesMeetTheEqualities) {
  const Problem problem = with_jerk(testing::make_problem({{0, 0}, {1, -1}, {2, 0.5}, {0, 0}}, {1, 2}, {3, 4}), 5.0);
  const KnotLayout layout = KnotLayout::classic(problem.segment_count());
  const std::optional<KnotSpline> spline = detail::solve_knot_spline(
      problem, layout, layout.piece_durations(std::vector<double>{3.0, 3.0, 3.0}), KnotSplineEnds::zero_acceleration);
  ASSERT_TRUE(spline);
  const SplineNlp nlp(problem, layout, 1.3, 1e-3);
  const std::vector<double> x = nlp.variables_from_spline(*spline);
  std::vector<double> values(nlp.constraint_count()), lower(nlp.constraint_count()), upper(nlp.constraint_count());
  nlp.constraints(x, values);
  nlp.constraint_bounds(lower, upper);
  for (int r = 0; r < nlp.constraint_count(); ++r)
    if (lower[r] == upper[r]) {
      EXPECT_NEAR(values[r], lower[r], 1e-12) << "row " << r;
    }
  EXPECT_NEAR(nlp.objective(x) * nlp.time_unit(), 9.0, kExact);
  const std::vector<double> durations = nlp.durations(x);
  for (std::size_t i = 0; i < durations.size(); ++i) EXPECT_NEAR(durations[i], spline->durations[i], kExact);
}

// The family member on `layout` with random piece durations (0.2-2 s each) and the ends a jerk limit asks for (zero
// end accelerations with one, free without).
std::optional<KnotSpline> random_knot_spline(const Problem& problem, const KnotLayout& layout, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> seconds(0.2, 2.0);
  std::vector<double> durations;
  for (int i = 0; i < layout.piece_count(); ++i) durations.push_back(seconds(rng));
  return detail::solve_knot_spline(
      problem, layout, durations,
      problem.limits.has_jerk() ? KnotSplineEnds::zero_acceleration : KnotSplineEnds::free_acceleration);
}

// The extra knots' positions of a spline's variables are the spline's, on layouts with one and with several extra
// knots in a row, with free and with zero end accelerations.
TEST(SplineNlp, ExtraKnotPositionsAreTheSplines) {
  std::mt19937_64 rng(96);
  for (int trial = 0; trial < 12; ++trial) {
    const Problem problem = small_random_problem(rng);
    const KnotLayout layout = KnotLayout::classic(problem.segment_count(), trial % 3);
    const std::optional<KnotSpline> spline = random_knot_spline(problem, layout, rng);
    ASSERT_TRUE(spline);
    const SplineNlp nlp(problem, layout, 0.8, 1e-3);
    const Eigen::MatrixXd positions = nlp.extra_knot_positions(nlp.variables_from_spline(*spline));
    const double scale = 1.0 + problem.waypoints.cwiseAbs().maxCoeff();
    int extra_knots = 0;
    for (int k = 0; k < layout.knot_count(); ++k) {
      if (layout.is_waypoint(k)) continue;
      ++extra_knots;
      for (int j = 0; j < problem.joint_count(); ++j)
        EXPECT_NEAR(positions(j, k), spline->positions(j, k), 1e-12 * scale) << "trial " << trial << ", joint " << j << ", knot " << k;
    }
    EXPECT_GE(extra_knots, 2);
    // One position and one velocity row per joint and piece.
    std::vector<double> lower(nlp.constraint_count()), upper(nlp.constraint_count());
    nlp.constraint_bounds(lower, upper);
    int equalities = 0;
    for (int r = 0; r < nlp.constraint_count(); ++r) equalities += lower[r] == upper[r];
    EXPECT_EQ(equalities, problem.joint_count() * 2 * layout.piece_count()) << "trial " << trial;
  }
}

// Whether the spline's variables are within every bound and inequality row of `nlp`.
bool within_the_inequalities(const SplineNlp& nlp, const std::vector<double>& x) {
  std::vector<double> lower(nlp.variable_count()), upper(nlp.variable_count());
  nlp.variable_bounds(lower, upper);
  for (int i = 0; i < nlp.variable_count(); ++i)
    if (lower[i] < upper[i] && (x[i] < lower[i] - 1e-13 || x[i] > upper[i] + 1e-13)) return false;
  std::vector<double> values(nlp.constraint_count()), row_lower(nlp.constraint_count()), row_upper(nlp.constraint_count());
  nlp.constraints(x, values);
  nlp.constraint_bounds(row_lower, row_upper);
  for (int r = 0; r < nlp.constraint_count(); ++r)
    if (row_lower[r] < row_upper[r] && (values[r] < row_lower[r] - 1e-13 || values[r] > row_upper[r] + 1e-13)) return false;
  return true;
}

// A random problem of up to `max_joints` joints and 4 waypoints whose acceleration (and, with `jerk`, jerk) limits
// are far above anything its splines reach, so that only the speed rows decide.
Problem problem_for_the_speed_rows(std::mt19937_64& rng, int max_joints, bool jerk) {
  testing::RandomProblemOptions options;
  options.max_joints = max_joints;
  options.max_waypoints = 4;
  Problem problem = testing::random_problem(rng, options);
  problem.limits.acceleration.setConstant(1e7);
  if (jerk) problem.limits.jerk = Eigen::VectorXd::Constant(problem.joint_count(), 1e9);
  return problem;
}

// The exact speed rows are the velocity limit exactly (docs/spline-opt.md): a spline of the family, in the NLP's
// variables, is feasible for the NLP if and only if its true peak speed (the exact check's, from the pieces) is
// within the limit. The limit is put within 1e-4 of the peak, and acceleration and jerk limits far away, so only
// the speed rows decide. The conservative rows (the control points after one subdivision, which overestimate an
// inner peak by up to |da| h / 32) never accept a spline above the limit but reject some below it.
TEST(SplineNlp, SpeedRowsAreExactlyTheVelocityLimit) {
  std::mt19937_64 rng(95);
  std::uniform_real_distribution<double> nearness(-1e-4, 1e-4);
  const double bound = 1.0 - SplineNlp::kLimitMargin;
  int inner_peaks_accepted = 0, trials = 0, rejected_by_the_conservative_rows = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Problem problem = problem_for_the_speed_rows(rng, 1, trial % 2 == 1);
    const KnotLayout layout = KnotLayout::classic(problem.segment_count(), trial % 3);
    const std::optional<KnotSpline> spline = random_knot_spline(problem, layout, rng);
    ASSERT_TRUE(spline);
    const Trajectory trajectory = detail::knot_spline_trajectory(*spline, layout);
    problem.limits.velocity.setConstant(1.0);
    const double peak = check_trajectory(trajectory, problem).max_velocity_ratio;  // [rad/s] at V = 1
    const double ratio = bound + nearness(rng);
    if (std::abs(ratio - bound) < 1e-9) continue;
    problem.limits.velocity.setConstant(peak / ratio);
    ASSERT_NEAR(check_trajectory(trajectory, problem).max_velocity_ratio, ratio, 1e-12);

    const SplineNlp nlp(problem, layout, 0.9, 1e-6);
    const bool feasible = within_the_inequalities(nlp, nlp.variables_from_spline(*spline));
    EXPECT_EQ(feasible, ratio <= bound) << "trial " << trial << ": peak/limit " << ratio;
    const SplineNlp conservative(problem, layout, 0.9, 1e-6, SpeedBound::conservative);
    const bool conservative_feasible = within_the_inequalities(conservative, conservative.variables_from_spline(*spline));
    if (ratio > bound) {
      EXPECT_FALSE(conservative_feasible) << "trial " << trial;
    }
    if (feasible && !conservative_feasible) ++rejected_by_the_conservative_rows;
    const double knot_peak = spline->velocities.cwiseAbs().maxCoeff();
    if (feasible && peak > knot_peak * (1.0 + 1e-6)) ++inner_peaks_accepted;
    ++trials;
  }
  EXPECT_GE(inner_peaks_accepted, trials / 10) << "too few feasible cases with the peak inside a piece to tell";
  EXPECT_GE(rejected_by_the_conservative_rows, trials / 10);
}

// The conservative speed rows (docs/spline-opt.md) admit a spline exactly when the five control points of each
// piece's velocity after one subdivision, b0, (b0 + b1) / 2, v(h / 2), (b1 + b2) / 2 and b2, are within the limit,
// computed here from the spline's knot values, with the midpoint rows kept and with them omitted (MidpointRows): the
// midpoint v(h / 2) is the mean of its two neighbours wherever the velocity row holds. Omitted, a joint's piece has
// four rows instead of five (two jerk rows more each with a jerk limit). The limit is put within 1e-4 of the hull's
// peak.
TEST(SplineNlp, ConservativeRowsAreTheSubdivisionsHullWithOrWithoutTheImpliedMidpoint) {
  std::mt19937_64 rng(97);
  std::uniform_real_distribution<double> nearness(-1e-4, 1e-4);
  const double bound = 1.0 - SplineNlp::kLimitMargin;
  for (int trial = 0; trial < 200; ++trial) {
    const bool jerk = trial % 2 == 1;
    Problem problem = problem_for_the_speed_rows(rng, 2, jerk);
    const KnotLayout layout = KnotLayout::classic(problem.segment_count(), trial % 3);
    const std::optional<KnotSpline> spline = random_knot_spline(problem, layout, rng);
    ASSERT_TRUE(spline);
    double hull = 0.0, midpoints = 0.0;  // [rad/s]
    for (int j = 0; j < problem.joint_count(); ++j)
      for (int i = 0; i < layout.piece_count(); ++i) {
        const double v0 = spline->velocities(j, i), v1 = spline->velocities(j, i + 1);
        const double b1 = v0 + spline->accelerations(j, i) * spline->durations[i] / 2.0;
        for (const double point : {v0, (v0 + b1) / 2.0, (b1 + v1) / 2.0, v1}) hull = std::max(hull, std::abs(point));
        midpoints = std::max(midpoints, std::abs((v0 + 2.0 * b1 + v1) / 4.0));
      }
    EXPECT_LE(midpoints, hull * (1.0 + 1e-12)) << "trial " << trial << ": a midpoint above its neighbours";
    const double ratio = bound + nearness(rng);
    if (std::abs(ratio - bound) < 1e-9) continue;
    problem.limits.velocity.setConstant(std::max(hull, midpoints) / ratio);
    const std::vector<char> conservative(static_cast<std::size_t>(problem.joint_count() * layout.piece_count()), 0);
    for (const MidpointRows rows : {MidpointRows::kept, MidpointRows::omitted}) {
      const SplineNlp nlp(problem, layout, 0.9, 1e-6, conservative, rows);
      const bool kept = rows == MidpointRows::kept;
      EXPECT_EQ(within_the_inequalities(nlp, nlp.variables_from_spline(*spline)), ratio <= bound)
          << "trial " << trial << (kept ? ", midpoints kept" : ", midpoints omitted") << ": hull/limit " << ratio;
      EXPECT_EQ(nlp.constraint_count(), problem.joint_count() * layout.piece_count() * ((kept ? 5 : 4) + (jerk ? 2 : 0)))
          << "trial " << trial;
    }
  }
}

// One rest-to-rest segment without a jerk limit: never longer than the closed-form cubic (§2.1, eq. 12: the
// clamped spline of two waypoints), never shorter than the time-optimal bang-coast-bang (§3), which bounds every
// trajectory within the limits.
TEST(SplineOpt, OneRestToRestSegmentAgainstTheClosedFormCubic) {
  for (const auto& [velocity, acceleration] : {std::pair{1.0, 1.0}, std::pair{10.0, 1.0}, std::pair{0.5, 5.0}}) {
    const Problem problem = testing::make_problem({{1.0}, {3.0}}, {velocity}, {acceleration});
    const SolveResult result = solve(problem, "spline-opt");
    ASSERT_EQ(result.termination, Termination::success) << result.status;
    const double cubic = rest_to_rest_cubic_duration(2.0, velocity, acceleration);
    const double bang = 2.0 * std::sqrt(2.0 / acceleration);
    const double coast = 2.0 / velocity + velocity / acceleration;  // trapezoid when the speed limit is reached
    const double time_optimal = std::sqrt(2.0 * acceleration) > velocity ? coast : bang;
    EXPECT_LE(result.trajectory.duration(), cubic * (1.0 + 1e-12));
    EXPECT_GE(result.trajectory.duration(), time_optimal * (1.0 - 1e-12));
    EXPECT_LT(result.trajectory.duration(), cubic * 0.99) << "two free knots should buy something";
  }
}

// The lecture's spline example (§2.3): its 1 s durations give a valid spline (within 5 rad/s and 16 rad/s^2),
// which is a member of the family, so spline-opt is never longer; it ignores the given durations.
TEST(SplineOpt, TheLecturesSplineExample) {
  Problem problem = testing::make_problem({{0.0}, {3.0}, {2.0}}, {5.0}, {16.0});
  problem.durations = {1.0, 1.0};
  const SolveResult lecture = solve(problem, "cubic-spline");
  ASSERT_TRUE(lecture.is_usable()) << lecture.status;
  EXPECT_NEAR(lecture.trajectory.duration(), 2.0, kExact);
  const SolveResult result = solve(problem, "spline-opt");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_LT(result.trajectory.duration(), 2.0);
  EXPECT_EQ(result.check.first_failure(problem), "");
}

// Worked by hand (docs/spline-opt.md): one joint 0 -> 1 -> 2 rad at rest, jerk limit 1 rad/s^3, velocity and
// acceleration limits 10 (never reached). The fastest jerk-limited motion of all over 2 rad is jerk +1, -1, -1, +1
// for tau = cbrt(D / (2 J)) = 1 s each: acceleration 0 -> 1 -> 0 -> -1 -> 0, peak speed J tau^2 = 1 rad/s, and at
// t = 2 s it has covered J tau^3 = 1 rad, the middle waypoint. Its acceleration is linear between t = 0, 1, 2, 3,
// 4 s with zero end accelerations, so it is the classic family's spline with knots at those times: the optimum is
// T = 4 tau = 4 s with the extra knots at 1 s and 3 s.
TEST(SplineOpt, TwoSegmentSymmetricCaseWorkedByHand) {
  const Problem problem = with_jerk(testing::make_problem({{0.0}, {1.0}, {2.0}}, {10.0}, {10.0}), 1.0);
  const SolveResult result = solve(problem, "spline-opt");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_NEAR(result.trajectory.duration(), 4.0, 4.0 * kMarginSlack);
  ASSERT_EQ(result.trajectory.piece_count(), 4);
  for (int knot = 1; knot <= 3; ++knot)
    EXPECT_NEAR(result.trajectory.breakpoints()[knot], knot, 1e-4) << "knot " << knot;
  EXPECT_NEAR(result.trajectory.velocity_at(2.0)(0), 1.0, 1e-4);
  EXPECT_NEAR(result.check.max_jerk_ratio, 1.0, 1e-6);
}

// Random problems: every answer passes exactly through the waypoints, keeps every limit (the exact check, jerk
// included), starts and ends at zero acceleration when jerk-limited, and without a jerk limit is never longer
// than cubic-spline.
TEST(SplineOpt, RandomProblemProperties) {
  const int problems = long_tests() ? 400 : 60;
  int jerk_limited = 0, compared = 0, successes = 0;
  for (int seed = 0; seed < problems; ++seed) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(1000 + seed));
    testing::RandomProblemOptions options;
    options.max_waypoints = 8;
    options.boundary_velocity_share = 0.3;
    options.jerk_share = 0.5;
    const Problem problem = testing::random_problem(rng, options);
    const SolveResult result = solve(problem, "spline-opt");
    const std::string label = "seed " + std::to_string(1000 + seed);
    ASSERT_TRUE(result.is_usable()) << label << ": " << result.status;
    successes += result.termination == Termination::success ? 1 : 0;
    const Trajectory& trajectory = result.trajectory;
    EXPECT_EQ(result.check.first_failure(problem), "") << label;
    const double scale = std::max(1.0, problem.waypoints.cwiseAbs().maxCoeff());
    for (int w = 0; w < problem.waypoint_count(); ++w)
      EXPECT_LE((trajectory.position_at(trajectory.waypoint_times()[w]) - problem.waypoint(w)).cwiseAbs().maxCoeff(),
                kPassage * scale)
          << label << " waypoint " << w;
    EXPECT_LE(result.check.max_velocity_ratio, 1.0 + kLimitRatioSlack) << label;
    EXPECT_LE(result.check.max_acceleration_ratio, 1.0 + kLimitRatioSlack) << label;
    if (problem.limits.has_jerk()) {
      ++jerk_limited;
      EXPECT_LE(result.check.max_jerk_ratio, 1.0 + kLimitRatioSlack) << label;
      EXPECT_LE(result.check.max_acceleration_jump, 1e-9 * problem.limits.acceleration.maxCoeff()) << label;
    } else if (const SolveResult spline = solve(problem, "cubic-spline"); spline.is_usable()) {
      ++compared;
      EXPECT_LE(trajectory.duration(), spline.trajectory.duration() * (1.0 + 1e-9)) << label;
    }
  }
  EXPECT_GT(jerk_limited, problems / 4);
  EXPECT_GT(compared, problems / 4);
  EXPECT_GT(successes, problems * 3 / 4);
}

// Every bundled problem of up to 60 waypoints, jerk-limited ones included: a valid answer, never longer than the
// warm start; with a jerk limit zero end accelerations.
TEST(SplineOpt, EveryBundledProblem) {
  int jerk_limited = 0;
  for (const Problem& problem : testing::bundled_problems(60, testing::JerkLimited::included)) {
    const SolveResult result = solve(problem, "spline-opt");
    ASSERT_TRUE(result.is_usable()) << problem.name << ": " << result.status;
    EXPECT_EQ(result.check.first_failure(problem.with_defaults()), "") << problem.name;
    EXPECT_LE(result.trajectory.duration(), result.nlp.warm_start_duration * (1.0 + 1e-9)) << problem.name;
    if (problem.limits.has_jerk()) {
      ++jerk_limited;
      EXPECT_LE(result.check.max_acceleration_jump, 1e-9 * problem.limits.acceleration.maxCoeff()) << problem.name;
    }
  }
  EXPECT_GE(jerk_limited, 10);
}

// Ipopt with MUMPS alone (no unpivoted factorization), recording how the runs it forwards end.
class MumpsOnlyBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRunOptions mumps = options;
    mumps.unpivoted_kkt_factorization = false;
    return detail::ipopt_backend().solve(nlp, start, mumps);
  }
};

// The default adapter with one of the run options set to `value` on every run it forwards.
class OptionSettingBackend final : public NlpBackend {
 public:
  OptionSettingBackend(bool NlpRunOptions::*option, bool value) : option_(option), value_(value) {}
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRunOptions set = options;
    set.*option_ = value_;
    return detail::ipopt_backend().solve(nlp, start, set);
  }

 private:
  bool NlpRunOptions::*option_;
  bool value_;
};

// The default adapter, recording the options and the statuses of its runs.
class RecordingBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRun run = detail::ipopt_backend().solve(nlp, start, options);
    const std::lock_guard<std::mutex> lock(mutex_);
    options_.push_back(options);
    statuses_.push_back(run.status);
    mumps_iterations_.push_back(run.mumps_iterations);
    return run;
  }
  std::vector<NlpRunOptions> options() const { return options_; }
  std::vector<std::string> statuses() const { return statuses_; }
  std::vector<int> mumps_iterations() const { return mumps_iterations_; }

 private:
  mutable std::mutex mutex_;
  mutable std::vector<NlpRunOptions> options_;
  mutable std::vector<std::string> statuses_;
  mutable std::vector<int> mumps_iterations_;
};

// NlpRunOptions::fast_step_computation: every run of spline-opt takes Ipopt's search directions without the KKT
// system's residuals (docs/performance.md, "Session 12"); on the 10-waypoint walks, with and without a jerk limit,
// the answer is the one with the residuals to 1e-9 relative.
TEST(SplineOpt, EveryRunTakesItsSearchDirectionsWithoutKktResiduals) {
  for (const double jerk : {0.0, 7500.0}) {
    const Problem walk = jerk > 0.0 ? with_jerk(bench::arm_walk(10), jerk) : bench::arm_walk(10);
    const RecordingBackend recording;
    SolveOptions options;
    options.nlp_backend = &recording;
    const SolveResult fast = solve(walk, "spline-opt", options);
    ASSERT_EQ(fast.termination, Termination::success) << fast.status;
    const std::vector<NlpRunOptions> runs = recording.options();
    ASSERT_GE(runs.size(), 2u) << "the conservative and the exact run";
    for (const NlpRunOptions& run : runs) EXPECT_TRUE(run.fast_step_computation);
    const OptionSettingBackend with_residuals(&NlpRunOptions::fast_step_computation, false);
    options.nlp_backend = &with_residuals;
    const SolveResult residuals = solve(walk, "spline-opt", options);
    ASSERT_EQ(residuals.termination, Termination::success) << residuals.status;
    EXPECT_NEAR(fast.trajectory.duration(), residuals.trajectory.duration(), 1e-9 * residuals.trajectory.duration());
  }
}

// NlpRunOptions::accept_unpivoted_stall: the 100-waypoint walk without jerk stalls just above Ipopt's tolerance with
// the unpivoted factorization (docs/spline-opt.md); the stall is accepted without MUMPS' rerun, and the answer is
// MUMPS' own to 1e-9 relative.
TEST(SplineOpt, AcceptedUnpivotedStallsGiveMumpsAnswers) {
  const Problem problem = bench::arm_walk(100);
  const RecordingBackend recording;
  SolveOptions options;
  options.nlp_backend = &recording;
  const SolveResult accepted = solve(problem, "spline-opt", options);
  ASSERT_EQ(accepted.termination, Termination::success) << accepted.status;
  const MumpsOnlyBackend mumps_only;
  options.nlp_backend = &mumps_only;
  const SolveResult mumps = solve(problem, "spline-opt", options);
  ASSERT_EQ(mumps.termination, Termination::success) << mumps.status;
  EXPECT_NEAR(accepted.trajectory.duration(), mumps.trajectory.duration(), 1e-9 * mumps.trajectory.duration());
  const std::vector<std::string> statuses = recording.statuses();
  EXPECT_NE(std::find(statuses.begin(), statuses.end(), "Stopped_Near_Tolerance"), statuses.end())
      << "no run stalled: the test no longer exercises an accepted stall";
}

// The default adapter with NlpRunOptions::accept_unpivoted_stall off: a stalled unpivoted run is rerun by MUMPS from
// the start, as every method's runs are.
class NoStallAcceptanceBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRunOptions rerun = options;
    rerun.accept_unpivoted_stall = false;
    return detail::ipopt_backend().solve(nlp, start, rerun);
  }
};

// The default adapter with NlpRunOptions::keep_acceptable_stall off: spline-opt's conservative run as it was before
// it kept a stall, continued by MUMPS like every other stalled run.
const OptionSettingBackend& stall_not_kept_backend() {
  static const OptionSettingBackend backend(&NlpRunOptions::keep_acceptable_stall, false);
  return backend;
}

// spline-opt on `problem` through `backend`; an answer that is not the method's own fails the test.
SolveResult spline_opt_through(const Problem& problem, const NlpBackend& backend) {
  SolveOptions options;
  options.nlp_backend = &backend;
  SolveResult result = solve(problem, "spline-opt", options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  return result;
}

// With accept_unpivoted_stall, an unpivoted run stalled at Ipopt's acceptable level is continued by MUMPS from its
// point and multipliers instead of rerun from the start: on the 100-waypoint walk of seed 1 both of spline-opt's runs
// stall there when the conservative run keeps no stall (docs/spline-opt.md); fewer iterations, and MUMPS' own answer
// to 1e-9 relative.
TEST(SplineOpt, StalledUnpivotedRunsContinuedByMumpsGiveMumpsAnswers) {
  const Problem problem = bench::arm_walk(100, 1);
  const SolveResult continued = spline_opt_through(problem, stall_not_kept_backend());
  const SolveResult rerun = spline_opt_through(problem, NoStallAcceptanceBackend{});
  const SolveResult mumps = spline_opt_through(problem, MumpsOnlyBackend{});
  EXPECT_LT(continued.nlp.iterations, rerun.nlp.iterations) << "no run was continued: the test no longer exercises it";
  EXPECT_NEAR(continued.trajectory.duration(), rerun.trajectory.duration(), 1e-9 * rerun.trajectory.duration());
  EXPECT_NEAR(continued.trajectory.duration(), mumps.trajectory.duration(), 1e-9 * mumps.trajectory.duration());
}

// A run stalled at Ipopt's acceptable level on a KKT system of 4,000 rows or more is continued by the unpivoted
// factorization before MUMPS (ipopt_backend.cpp): on the 100-waypoint walk of seed 0 with the Panda's jerk limit
// (about 6,000 rows) the exact run stalls, and its unpivoted continuation reaches Ipopt's tolerance, where MUMPS'
// continuation took 6 iterations of 18 ms each. No iteration on MUMPS, and MUMPS' own answer to 1e-9 relative.
TEST(SplineOpt, AStallOnALargeKktSystemIsContinuedUnpivoted) {
  const Problem problem = with_jerk(bench::arm_walk(100, 0), 7500.0);
  const RecordingBackend recording;
  const SolveResult continued = spline_opt_through(problem, recording);
  const SolveResult mumps = spline_opt_through(problem, MumpsOnlyBackend{});
  const std::vector<int> mumps_iterations = recording.mumps_iterations();
  ASSERT_EQ(mumps_iterations.size(), 2u);  // the conservative and the exact run
  EXPECT_EQ(mumps_iterations[0] + mumps_iterations[1], 0);
  EXPECT_NEAR(continued.trajectory.duration(), mumps.trajectory.duration(), 1e-9 * mumps.trajectory.duration());
}

// On a smaller KKT system MUMPS continues a stall at once: on the 10-waypoint walk of seed 5 (about 500 rows) the
// exact run stalls at Ipopt's acceptable level and MUMPS finishes it in a few iterations (2 when this was written).
TEST(SplineOpt, AStallOnASmallKktSystemIsContinuedByMumps) {
  const Problem problem = bench::arm_walk(10, 5);
  const RecordingBackend recording;
  spline_opt_through(problem, recording);
  const std::vector<int> mumps_iterations = recording.mumps_iterations();
  ASSERT_EQ(mumps_iterations.size(), 2u);  // the conservative and the exact run
  EXPECT_EQ(mumps_iterations[0], 0);
  EXPECT_GT(mumps_iterations[1], 0) << "the exact run did not stall: the test no longer exercises a continuation";
  EXPECT_LT(mumps_iterations[1], 10) << "MUMPS reran the exact run instead of continuing it";
}

// The default adapter with NlpRunOptions::constant_jacobian_regularization off: the regularization of spline-opt's
// exact run before that option (and, as then, no stall kept by the conservative run).
class ShrinkingJacobianRegularizationBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    NlpRunOptions shrinking = options;
    shrinking.constant_jacobian_regularization = false;
    shrinking.keep_acceptable_stall = false;
    return detail::ipopt_backend().solve(nlp, start, shrinking);
  }
};

// NlpRunOptions::constant_jacobian_regularization (spline-opt's exact run): a zero pivot of the unpivoted
// factorization gets Ipopt's constraint regularization at 1e-8 instead of 1e-8 mu^0.25. On the 100-waypoint walk of
// seed 1 the exact run then converges unpivoted, where with the shrinking regularization it stalls at Ipopt's
// acceptable level and MUMPS continues it: fewer iterations (84 against 97 when this was written), and MUMPS' own
// answer to 1e-9 relative.
TEST(SplineOpt, ConstantJacobianRegularizationConvergesWhereTheShrinkingOneStalls) {
  const Problem problem = bench::arm_walk(100, 1);
  const SolveResult constant = spline_opt_through(problem, stall_not_kept_backend());
  const SolveResult shrinking = spline_opt_through(problem, ShrinkingJacobianRegularizationBackend{});
  const SolveResult mumps = spline_opt_through(problem, MumpsOnlyBackend{});
  EXPECT_LT(constant.nlp.iterations, shrinking.nlp.iterations);
  EXPECT_NEAR(constant.trajectory.duration(), mumps.trajectory.duration(), 1e-9 * mumps.trajectory.duration());
}

// NlpRunOptions::keep_acceptable_stall (spline-opt's conservative run): on the 100-waypoint walk of seed 1 the
// conservative run stalls at Ipopt's acceptable level, and the exact run starts from that point instead of MUMPS'
// continuation of it. More of its pieces are loose there, and the answer came out 0.14 % shorter (52.877 s against
// 52.950 s when this was written; docs/performance.md, "Session 16").
TEST(SplineOpt, AKeptStallStartsTheExactRunAndShortensTheAnswer) {
  const Problem problem = bench::arm_walk(100, 1);
  const RecordingBackend recording;
  const SolveResult kept = spline_opt_through(problem, recording);
  const SolveResult continued = spline_opt_through(problem, stall_not_kept_backend());
  const std::vector<NlpRunOptions> runs = recording.options();
  const std::vector<std::string> statuses = recording.statuses();
  ASSERT_EQ(runs.size(), 2u);  // the conservative run, its stall kept, and the exact run
  EXPECT_TRUE(runs[0].keep_acceptable_stall);
  EXPECT_EQ(statuses[0], "Solved_To_Acceptable_Level") << "no stall: the test no longer exercises a kept one";
  EXPECT_FALSE(runs[1].keep_acceptable_stall);
  EXPECT_LT(kept.trajectory.duration(), continued.trajectory.duration() * (1.0 - 1e-4));
}

// Where a kept stall's point has no loose piece (nothing for the exact run to do), MUMPS continues the stalled run as
// it did before the stall was kept (NlpRun::resume_stall): bundled problem iiwa14-seam-follow, the answer and the
// iterations of the runs that keep no stall, bit for bit, and no exact run.
TEST(SplineOpt, AKeptStallWithoutAnExactRunToStartIsContinuedAsBefore) {
  const Problem problem = load_problem_file(std::filesystem::path(TOPTRAJ_SOURCE_DIR) / "problems" / "robots" /
                                            "iiwa14-seam-follow.json").problem;
  const RecordingBackend recording;
  const SolveResult kept = spline_opt_through(problem, recording);
  const SolveResult continued = spline_opt_through(problem, stall_not_kept_backend());
  EXPECT_EQ(kept.trajectory.duration(), continued.trajectory.duration());
  EXPECT_EQ(kept.nlp.iterations, continued.nlp.iterations);
  const std::vector<NlpRunOptions> runs = recording.options();
  const std::vector<std::string> statuses = recording.statuses();
  ASSERT_EQ(runs.size(), 1u);  // the conservative run only: resumed inside the back-end, no exact run
  EXPECT_TRUE(runs[0].keep_acceptable_stall);
  EXPECT_EQ(statuses[0], "Solved_To_Acceptable_Level") << "no stall: the test no longer exercises a kept one";
}

TEST(SplineOpt, NloptAgreesAndColdStartsAreReported) {
  const Problem problem = with_jerk(testing::make_problem({{0, 0}, {1, 0.5}, {2, 0}, {1.5, -1}}, {1, 1}, {2, 2}), 5.0);
  SolveOptions options;
  options.measure_cold_start = true;
  const SolveResult ipopt = solve(problem, "spline-opt", options);
  ASSERT_EQ(ipopt.termination, Termination::success) << ipopt.status;
  EXPECT_GT(ipopt.nlp.warm_iterations, 0);
  EXPECT_GT(ipopt.nlp.cold_iterations, 0);
  EXPECT_LE(ipopt.trajectory.duration(), ipopt.nlp.warm_start_duration);
  options.nlp_solver = NlpSolver::nlopt;
  const SolveResult nlopt = solve(problem, "spline-opt", options);
  ASSERT_TRUE(nlopt.is_usable()) << nlopt.status;
  EXPECT_EQ(nlopt.check.first_failure(problem), "");
  EXPECT_NEAR(nlopt.trajectory.duration(), ipopt.trajectory.duration(), 1e-3 * ipopt.trajectory.duration()) << nlopt.status;
}

TEST(SplineOpt, ExtraKnotsNeverLengthen) {
  const Problem problem = testing::make_problem({{0, 0}, {2, 0.5}, {2.5, 2}, {0, 0}}, {1, 1.5}, {2, 1});
  const SolveResult classic = solve(problem, "spline-opt");
  SolveOptions options;
  options.spline_opt_extra_knots = 2;
  const SolveResult denser = solve(problem, "spline-opt", options);
  ASSERT_EQ(classic.termination, Termination::success) << classic.status;
  ASSERT_TRUE(denser.is_usable()) << denser.status;
  EXPECT_EQ(denser.trajectory.piece_count(), classic.trajectory.piece_count() + 2 * problem.segment_count());
  EXPECT_LE(denser.trajectory.duration(), classic.trajectory.duration() * (1.0 + 1e-6));
}

// Soak problem 223 of seed 7 (moving ends): Ipopt converges (1.42 s against the warm start's 4.34 s), but the spline
// re-solved from its durations breaks the acceleration limit by 1.2e-6 (its short pieces amplify the solver's
// residuals, and with the end at full speed a stretch does not scale it back). The solver's own spline is used then.
TEST(SplineOpt, ConvergedPointWhoseReSolveBreaksALimitIsUsedAsSolved) {
  Problem problem = testing::make_problem({{0.759537}, {0.729536}, {0.698688}, {0.538774}, {0.454635}, {0.129599},
                                           {0.080882}, {0.049908}, {-1.101607}, {-1.431352}},
                                          {3.307}, {11.839});
  problem.end_velocity = Eigen::VectorXd::Constant(1, -3.307);
  const SolveResult result = solve(problem, "spline-opt");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_EQ(result.check.first_failure(problem), "");
  EXPECT_LT(result.trajectory.duration(), 0.5 * result.nlp.warm_start_duration);
}

// stress/mixed-limits: a zigzag whose joints' limits span six decades (velocity 0.001 / 1 / 1000, acceleration
// 1000 / 1 / 0.001). Scaled by its limit, joint 0's accelerations were about 1e-8 of a unit, and Ipopt ran into
// its 6,000-iteration limit from the 1,503 s warm start; scaled by the trajectory (SplineNlp::acceleration_unit)
// it converges.
TEST(SplineOpt, LimitsSpanningSixDecadesAcrossJointsConverge) {
  Problem problem = testing::make_problem({{0.0, 0.0, 0.0}, {0.1, 0.3, -0.05}, {0.2, 0.0, -0.1}, {0.3, 0.3, -0.15},
                                           {0.4, 0.0, -0.2}, {0.5, 0.3, -0.25}, {0.6, 0.0, -0.3}},
                                          {0.001, 1.0, 1000.0}, {1000.0, 1.0, 0.001});
  const SolveResult result = solve(problem, "spline-opt");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_EQ(result.check.first_failure(problem), "");
  EXPECT_LT(result.trajectory.duration(), result.nlp.warm_start_duration);
}

// Soak 8/2883 (docs/reliability.md): joint 0 starts and ends at its velocity limit with zero acceleration (a jerk
// limit) and moves 0.022 rad. Both closed-form starts, their end segments split evenly among the pieces, overshoot
// that limit 1.25 times however far they are stretched, and spline-opt failed with "no feasible warm start"; with
// short end pieces (kShortEndPieceShare) the start bends the velocity down at once, and the NLP answers.
TEST(SplineOpt, BoundaryVelocitiesAtTheLimitUnderAJerkLimitGetAStartWithShortEndPieces) {
  Problem problem = testing::make_problem({{-1.360331, 0.231063, -1.373569}, {-1.338386, 0.242104, -1.354433}},
                                          {1.059, 1.814, 2.365}, {5.286, 12.791, 2.033}, 3.511324874230775e-07);
  problem.limits.jerk = Eigen::Vector3d(527.6805450130768, 1338.4089674801833, 70.05512384101394);
  problem.start_velocity = Eigen::Vector3d(1.059, 0.5328056049213983, 0.923446069719761);
  problem.end_velocity = Eigen::Vector3d(1.059, -1.814, 2.365);
  const SolveResult result = solve(problem, "spline-opt");
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_EQ(result.check.first_failure(problem), "");
  EXPECT_LT(result.trajectory.duration(), result.nlp.warm_start_duration);
}

// With a jerk limit the warm start is also stretched piece by piece (locally_scaled_durations in
// src/methods/spline_opt_method.cpp): the uniform stretch of the closed-form starts is set by their tightest piece
// and started 34-35 % above the answer on the 10-waypoint jerk walks of seeds 0 and 1 (docs/performance.md,
// "Session 13"), the piece-by-piece one 9-10 % above it.
TEST(SplineOpt, JerkLimitedStartsAreStretchedPieceByPiece) {
  for (const int seed : {0, 1}) {
    const Problem walk = with_jerk(bench::arm_walk(10, seed), 7500.0);
    const SolveResult result = solve(walk, "spline-opt");
    ASSERT_EQ(result.termination, Termination::success) << result.status;
    EXPECT_EQ(result.check.first_failure(walk), "");
    EXPECT_LT(result.nlp.warm_start_duration, 1.2 * result.trajectory.duration()) << "seed " << seed;
  }
}

// Copies of waypoints 1e-8 rad away, within the tolerance of 1e-7: the NLP runs on the waypoints without them, so
// the answer is the one of the problem without the copies (before the rule, such copies sent Ipopt into thousands
// of iterations), and it passes each copy within its distance.
TEST(SplineOptNearRepeated, CoveredWaypointsCostNothing) {
  const Problem plain = testing::make_problem({{0, 0, 0}, {1, 0.5, -0.2}, {1.5, 1.5, 0.3}, {0.5, 2, 1}, {0, 1, 0.5}},
                                              {1, 1.5, 2}, {2, 1, 3}, 1e-7);
  Problem repeated = plain;
  const Eigen::Vector3d offset = 1e-8 * Eigen::Vector3d(0.6, -0.8, 0.0);
  repeated.waypoints.resize(3, 7);
  repeated.waypoints << plain.waypoints.leftCols(2), plain.waypoint(1) + offset, plain.waypoints.middleCols(2, 2),
      plain.waypoint(3) - offset, plain.waypoint(4);
  SolveOptions options;
  options.max_solve_time = 5.0;  // a degenerate run would end in a fallback long before the default 30 s
  for (const bool jerk : {false, true}) {
    const Problem with = jerk ? with_jerk(plain, 5.0) : plain, repeated_with = jerk ? with_jerk(repeated, 5.0) : repeated;
    const SolveResult expected = solve(with, "spline-opt", options);
    const SolveResult result = solve(repeated_with, "spline-opt", options);
    ASSERT_EQ(expected.termination, Termination::success) << expected.status;
    EXPECT_EQ(result.termination, Termination::success) << "jerk " << jerk << ": " << result.status;
    EXPECT_EQ(result.check.first_failure(repeated_with), "") << "jerk " << jerk;
    EXPECT_EQ(result.trajectory.duration(), expected.trajectory.duration()) << "jerk " << jerk << ": the same NLP";
    EXPECT_LE(result.check.max_deviation, 1e-8 + 1e-14) << "jerk " << jerk;
    EXPECT_EQ(result.trajectory.waypoint_times().size(), static_cast<std::size_t>(repeated.waypoint_count()));
    if (const SolveResult spline = solve(repeated_with, "cubic-spline"); !jerk && spline.is_usable()) {
      EXPECT_LE(result.trajectory.duration(), spline.trajectory.duration() * (1.0 + 1e-9));
    }
  }
}

TEST(SplineOpt, ItsChecksAreTheExactChecksOfItsTrajectories) {
  // The warm starts and the re-solved answers are checked without the path deviation until they pass, then with it
  // (model/trajectory_check_criteria.hpp): the check solve() returns must be check_trajectory()'s, field by field,
  // for an answer (ok) and for a warm start (fallback: no iteration allowed), with and without a jerk limit.
  for (const bool jerk : {false, true}) {
    const Problem problem = jerk ? with_jerk(bench::arm_walk(10, 1), 7500.0) : bench::arm_walk(10, 1);
    for (const int max_iterations : {3000, 0}) {
      SolveOptions options;
      options.max_iterations = max_iterations;
      const SolveResult result = solve(problem, "spline-opt", options);
      ASSERT_TRUE(result.is_usable()) << result.status;
      EXPECT_EQ(result.termination, max_iterations == 0 ? Termination::fallback : Termination::success) << result.status;
      const TrajectoryCheck check = check_trajectory(result.trajectory, problem);
      EXPECT_GT(check.max_path_deviation, 0.0);
      EXPECT_EQ(result.check.max_path_deviation, check.max_path_deviation) << "jerk " << jerk;
      EXPECT_EQ(result.check.max_velocity_ratio, check.max_velocity_ratio);
      EXPECT_EQ(result.check.max_acceleration_ratio, check.max_acceleration_ratio);
      EXPECT_EQ(result.check.max_deviation, check.max_deviation);
      EXPECT_EQ(result.check.waypoint_deviations, check.waypoint_deviations);
      EXPECT_EQ(result.check.max_acceleration_jump, check.max_acceleration_jump);
      EXPECT_EQ(result.check.end_position_error, check.end_position_error);
      if (jerk) {
        EXPECT_EQ(result.check.max_jerk_ratio, check.max_jerk_ratio);
      }
    }
  }
}

}  // namespace
}  // namespace toptraj
