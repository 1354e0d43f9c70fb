// Very small tolerances in blend-opt (docs/blend-opt.md): VariableScaledNlp's chain rule, the natural scales
// of BlendNlp's corner variables, and soak problems that fell back before the rescaling.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "nlp/blend_nlp.hpp"
#include "nlp/variable_scaled_nlp.hpp"
#include "soak/soak_problems.hpp"
#include "test_support.hpp"
#include "toptraj/blended_plan.hpp"
#include "toptraj/parabolic_blend.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

using testing::make_problem;

struct Derivatives {
  std::vector<double> lower, upper, gradient, constraints, jacobian, hessian;
  double objective = 0.0;
};

Derivatives evaluate(const SparseNlp& nlp, const std::vector<double>& x, const std::vector<double>& multipliers) {
  Derivatives d;
  d.lower.resize(nlp.variable_count());
  d.upper.resize(nlp.variable_count());
  nlp.variable_bounds(d.lower, d.upper);
  d.objective = nlp.objective(x);
  d.gradient.resize(nlp.variable_count());
  nlp.objective_gradient(x, d.gradient);
  d.constraints.resize(nlp.constraint_count());
  nlp.constraints(x, d.constraints);
  d.jacobian.resize(nlp.jacobian_nonzero_count());
  nlp.jacobian_values(x, d.jacobian);
  d.hessian.resize(nlp.hessian_nonzero_count());
  nlp.hessian_values(x, 0.7, multipliers, d.hessian);
  return d;
}

Problem tiny_tolerance_corners(double tolerance) {
  return make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1.5}}, {1, 2}, {3, 1}, tolerance);
}

TEST(VariableScaledNlp, ChainRuleOnEveryDerivative) {
  const Problem problem = tiny_tolerance_corners(1e-9);
  const BlendedPlan plan = stop_at_every_corner_plan(problem);
  auto inner = std::make_unique<BlendNlp>(problem, plan);
  const BlendNlp& blend = *inner;
  const std::vector<double> scales = blend.variable_scales();
  const VariableScaledNlp scaled(std::move(inner), scales);

  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.1, 1.0);
  std::vector<double> y(scaled.variable_count()), multipliers(scaled.constraint_count());
  for (double& value : y) value = unit(rng);
  for (double& value : multipliers) value = unit(rng);
  const std::vector<double> x = scaled.unscaled(y);
  const Derivatives outer = evaluate(scaled, y, multipliers), original = evaluate(blend, x, multipliers);

  std::vector<int> jacobian_rows(blend.jacobian_nonzero_count()), jacobian_columns(jacobian_rows.size());
  blend.jacobian_structure(jacobian_rows, jacobian_columns);
  std::vector<int> hessian_rows(blend.hessian_nonzero_count()), hessian_columns(hessian_rows.size());
  blend.hessian_structure(hessian_rows, hessian_columns);
  EXPECT_EQ(outer.objective, original.objective);
  EXPECT_EQ(outer.constraints, original.constraints);
  for (std::size_t i = 0; i < scales.size(); ++i) {
    EXPECT_DOUBLE_EQ(outer.gradient[i], original.gradient[i] * scales[i]);
    EXPECT_DOUBLE_EQ(outer.lower[i], original.lower[i] / scales[i]);
    EXPECT_DOUBLE_EQ(outer.upper[i], original.upper[i] / scales[i]);
  }
  for (std::size_t k = 0; k < outer.jacobian.size(); ++k)
    EXPECT_DOUBLE_EQ(outer.jacobian[k], original.jacobian[k] * scales[jacobian_columns[k]]);
  for (std::size_t k = 0; k < outer.hessian.size(); ++k)
    EXPECT_DOUBLE_EQ(outer.hessian[k], original.hessian[k] * scales[hessian_rows[k]] * scales[hessian_columns[k]]);
  const std::vector<double> back = scaled.scaled(x);
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(back[i], y[i], 1e-15 * std::abs(y[i]));
}

TEST(VariableScaledNlp, RejectsScalesThatAreNotPositive) {
  const Problem problem = tiny_tolerance_corners(1e-9);
  auto make = [&](double bad) {
    auto inner = std::make_unique<BlendNlp>(problem, stop_at_every_corner_plan(problem));
    std::vector<double> scales(inner->variable_count(), 1.0);
    scales[1] = bad;
    return VariableScaledNlp(std::move(inner), scales);
  };
  EXPECT_THROW(make(0.0), std::invalid_argument);
  EXPECT_THROW(make(std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(make(0.5));
}

// Scales follow the corners' natural sizes: 1 at usual tolerances, about sqrt(tol) at very small ones.
TEST(BlendNlp, VariableScalesShrinkOnlyWhereTheToleranceBinds) {
  for (double tolerance : {0.05, 0.5}) {
    const Problem problem = tiny_tolerance_corners(tolerance);
    const BlendNlp nlp(problem, stop_at_every_corner_plan(problem));
    for (double scale : nlp.variable_scales()) EXPECT_EQ(scale, 1.0) << tolerance;
  }
  std::vector<double> smallest;
  for (double tolerance : {1e-9, 1e-11, 1e-13}) {
    const Problem problem = tiny_tolerance_corners(tolerance);
    const BlendNlp nlp(problem, stop_at_every_corner_plan(problem));
    const std::vector<double> scales = nlp.variable_scales();
    smallest.push_back(*std::min_element(scales.begin(), scales.end()));
    EXPECT_LT(smallest.back(), 1e-3) << tolerance;
  }
  // A hundred times smaller tolerance, ten times smaller scale.
  EXPECT_NEAR(smallest[1] / smallest[0], 0.1, 1e-9);
  EXPECT_NEAR(smallest[2] / smallest[1], 0.1, 1e-9);
}

// Soak problem 31 of seed 1 (before the jerk draws; kind near-collinear, tolerance 5e-8): Ipopt ended in
// Restoration_Failed before the corner variables were rescaled, and blend-opt fell back to its warm start.
TEST(BlendOpt, ConvergesOnANearCollinearPathWithAVerySmallTolerance) {
  const Problem problem = make_problem(
     {{0.21415487375157305, 0.9524864454508304},
      {0.25453710634432636, 0.9289386782909741},
      {0.2737942982508635, 0.9177093882114089},
      {0.2968407188160369, 0.9042705270614735},
      {0.5063200528889292, 0.782118644460573},
      {0.6145625292989187, 0.7190001400228365},
      {0.7094015831057356, 0.6636974516738361},
      {1.446919273227823, 0.23363505258099387},
      {1.9745689227165677, -0.07404878662930703},
      {2.008561715378155, -0.09387123740826471},
      {2.0560003105105005, -0.12153443137980025},
      {2.078607481888777, -0.13471750563273038},
      {2.1623180781195943, -0.18353011938101493},
      {2.449149272552652, -0.3507846956866939},
      {2.478367611037144, -0.36782224784620354},
      {2.564416341458046, -0.41799826088602327},
      {3.018264591265556, -0.6826424408658663},
      {3.089897272321259, -0.7244123443496815},
      {3.139498575385926, -0.7533354989807886},
      {3.2438584160800437, -0.814189057646679},
      {3.2574209985365097, -0.8220975730546238},
      {4.022017742982313, -1.2679437202558286},
      {4.179811052125324, -1.3599550056091927},
      {4.24534829169872, -1.3981706038375},
      {4.39754676873577, -1.4871812043800348}},
      {1.102, 5.194}, {3.625, 5.496}, 5.003132069214153e-08);
  const SolveResult result = solve(problem, "blend-opt");
  EXPECT_EQ(result.status, "ok");
  EXPECT_EQ(result.termination, Termination::success);
  EXPECT_LE(result.trajectory.duration(), solve(problem, "trapezoid-stop").trajectory.duration());
}

// Soak problems of seed 7 (kinds near-collinear and combined: 5 to 6 joints, 28 to 50 waypoints, tolerances 5e-10
// and 1.2e-13, corner turns down to 1e-16) on which Ipopt ended in Restoration_Failed with the full corner rows
// and blend-opt fell back (durations below: main at 4e4f39c). With their near-collinear corners passed as short
// blends first, then refined, both converge (docs/blend-opt.md, "Short blends").
TEST(BlendOpt, ConvergesOnSoakProblemsWithManyNearCollinearCornersAtTinyTolerances) {
  const std::vector<std::pair<std::int64_t, double>> fallbacks_before = {{31, 7.59443690555254}, {269, 15.329608783609364}};
  SolveOptions options;
  options.max_solve_time = 300.0;  // whatever the machine's load
  for (const auto& [index, fallback_duration] : fallbacks_before) {
    const SolveResult result = solve(soak::draw_soak_problem(7, index).problem, "blend-opt", options);
    EXPECT_EQ(result.termination, Termination::success) << index << ": " << result.status;
    EXPECT_LT(result.trajectory.duration(), 0.6 * fallback_duration) << index;
  }
}

// Soak problems of seed 7 with near-repeated waypoints (1e-15 to 1e-6 rad apart; problem 7: one joint, tolerance 0)
// on which Ipopt ended in Search_Direction_Becomes_Too_Small with the full length rows of the tiny segments and
// blend-opt fell back. With those segments coasting in the first run, both converge (docs/blend-opt.md).
TEST(BlendOpt, ConvergesOnSoakProblemsWithNearRepeatedWaypoints) {
  const std::vector<std::pair<std::int64_t, double>> fallbacks_before = {{7, 10.039991300004814}, {587, 2.69708299}};
  for (const auto& [index, fallback_duration] : fallbacks_before) {
    const SolveResult result = solve(soak::draw_soak_problem(7, index).problem, "blend-opt");
    EXPECT_EQ(result.termination, Termination::success) << index << ": " << result.status;
    EXPECT_LE(result.trajectory.duration(), fallback_duration * (1.0 + 1e-8)) << index;
  }
}

// Soak problem 1629 of seed 8 (combined: 3 joints, 42 waypoints, near-collinear corners, tolerance 6e-13): the first
// run converged, but its repair slowed the short blends at their tolerance caps by up to 1.7e-6 (the velocity change
// taken from cos_angle, see BlendNlp.RepairKeepsAShortBlendAtItsToleranceCap), which no segment could absorb, and the
// full formulation ended in Restoration_Failed: a fallback of 20.7332 s (the warm start 21.1245 s).
TEST(BlendOpt, ConvergesWhereTheRepairSlowedShortBlendsAtTheirToleranceCaps) {
  SolveOptions options;
  options.max_solve_time = 300.0;  // whatever the machine's load
  const SolveResult result = solve(soak::draw_soak_problem(8, 1629).problem, "blend-opt", options);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_LT(result.trajectory.duration(), 0.6 * 20.733203886029866);
}

// Soak problems (one joint, turn-backs and near-repeated waypoints 1e-15 to 1e-9 of the length unit apart) on which
// the full formulation could not meet the length rows of the tiniest segments (their rounding is up to 4e-6 of the
// row). Seed 8, 2929 and 3059: the restricted first run ended longer than the warm start, and Ipopt stopped at an
// acceptable point 1.7e-4 and 3.8e-6 off such a row, a fallback to its repaired last point. Seed 9, 357: the full
// formulation made no progress from the warm start (Search_Direction_Becomes_Too_Small), a fallback to it. From
// there, with those segments coasting, the run converges (docs/blend-opt.md, "Unresolvable length rows").
TEST(BlendOpt, ConvergesWhereTheFullFormulationCannotResolveTinySegments) {
  struct Case {
    std::uint64_t seed;
    std::int64_t index;
    double fallback_duration;
  };
  const std::vector<Case> fallbacks_before = {{8, 2929, 28.178646608125216}, {8, 3059, 12.014083579150167},
                                              {9, 357, 1.4241128512448955}};
  SolveOptions options;
  options.max_solve_time = 300.0;
  for (const Case& c : fallbacks_before) {
    const SolveResult result = solve(soak::draw_soak_problem(c.seed, c.index).problem, "blend-opt", options);
    EXPECT_EQ(result.termination, Termination::success) << c.seed << "/" << c.index << ": " << result.status;
    EXPECT_LE(result.trajectory.duration(), c.fallback_duration * (1.0 + 1e-9)) << c.seed << "/" << c.index;
  }
}

// Seed 8, 3059 again: its first run converges and a refinement replaces that answer with a shorter one. The
// result's warm_start_duration must still be the method's warm start, one of its closed-form candidates (19.58 s),
// not the refinement's start (the first run's answer, 12.01418 s, which it reported before).
TEST(BlendOpt, AfterARefinementTheWarmStartIsStillTheClosedFormOne) {
  const Problem drawn = soak::draw_soak_problem(8, 3059).problem;
  SolveOptions options;
  options.max_solve_time = 300.0;
  const SolveResult result = solve(drawn, "blend-opt", options);
  Problem problem = drawn.with_defaults();  // as solve() hands it to the method
  merge_repeated_waypoints(problem);
  ASSERT_EQ(result.termination, Termination::success) << result.status;
  std::vector<double> candidates;
  for (const auto& make : std::vector<std::function<BlendedPlan()>>{
           [&] { return stop_at_every_corner_plan(problem); },
           [&] { return parabolic_blend_plan(problem, SegmentSpeeds::constant); },
           [&] { return parabolic_blend_plan(problem, SegmentSpeeds::ramped); },
           [&] { return parabolic_blend_plan(problem, SegmentSpeeds::forward_backward); }}) {
    try {
      candidates.push_back(build_trajectory(problem, make()).duration());
    } catch (const std::exception&) {
    }
  }
  const double warm = result.nlp.warm_start_duration;
  EXPECT_TRUE(std::any_of(candidates.begin(), candidates.end(), [&](double d) { return std::abs(d - warm) <= 1e-12 * d; }))
      << "warm_start_duration " << warm << ", candidates " << ::testing::PrintToString(candidates);
  EXPECT_LT(result.trajectory.duration(), warm);
}

}  // namespace
}  // namespace toptraj
