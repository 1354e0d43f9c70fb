// The blend-opt formulation: derivatives against finite differences and against Ipopt's derivative checker,
// sparsity structure, and the link between plans and variables.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <regex>
#include <set>
#include <vector>

#include "nlp/blend_nlp.hpp"
#include "nlp/blend_nlp_acceleration_forms.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/variable_scaled_nlp.hpp"
#include "nlp_test_support.hpp"
#include "test_support.hpp"
#include "toptraj/blended_plan.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {
namespace {

using testing::constraint_vector;
using testing::expect_derivatives_match_finite_differences;
using testing::expect_ipopt_derivative_checker_passes;
using testing::make_problem;
using testing::random_point;
using testing::random_problem;
using testing::RandomProblemOptions;

// Constraint values of a consistent plan's variables lie within their bounds up to rounding.
constexpr double kFeasibilityRounding = 1e-10;

// A seeded random problem and the formulation around its stop-at-every-corner plan.
struct RandomCase {
  Problem problem;
  BlendedPlan reference;
};

RandomCase random_case(std::mt19937_64& rng, double boundary_velocity_share) {
  RandomProblemOptions options;
  options.max_waypoints = 8;
  options.boundary_velocity_share = boundary_velocity_share;
  RandomCase c;
  c.problem = random_problem(rng, options);
  c.reference = stop_at_every_corner_plan(c.problem);
  return c;
}

TEST(BlendNlp, DerivativesMatchFiniteDifferencesOnRandomProblems) {
  std::mt19937_64 rng(20240611);
  int checked_problems = 0, problems_with_boundary_speeds = 0, checked_variables = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const RandomCase c = random_case(rng, 0.5);
    const BlendNlp nlp(c.problem, c.reference);
    if (!c.problem.start_velocity.isZero(0.0)) ++problems_with_boundary_speeds;
    expect_derivatives_match_finite_differences(nlp, random_point(nlp, rng), rng, "trial " + std::to_string(trial));
    ++checked_problems;
    checked_variables += nlp.variable_count();
  }
  EXPECT_EQ(checked_problems, 60);
  EXPECT_GT(checked_variables, 60 * 6) << "the random problems should have several segments on average";
  EXPECT_GT(problems_with_boundary_speeds, 10) << "the boundary blend speeds must be exercised too";
}

TEST(BlendNlp, IpoptDerivativeCheckerFindsNoErrorOnRandomProblems) {
  std::mt19937_64 rng(77);
  for (int trial = 0; trial < 12; ++trial) {
    const RandomCase c = random_case(rng, 0.4);
    const BlendNlp nlp(c.problem, c.reference);
    expect_ipopt_derivative_checker_passes(nlp, random_point(nlp, rng), "trial " + std::to_string(trial));
  }
}

TEST(BlendNlp, SparsityIsUniqueLowerTriangularAndBanded) {
  std::mt19937_64 rng(5);
  RandomProblemOptions options;
  options.min_waypoints = options.max_waypoints = 40;
  const Problem problem = random_problem(rng, options);
  const BlendNlp nlp(problem, stop_at_every_corner_plan(problem));
  std::vector<int> rows(nlp.jacobian_nonzero_count()), columns(nlp.jacobian_nonzero_count());
  nlp.jacobian_structure(rows, columns);
  std::set<std::pair<int, int>> jacobian_entries;
  for (std::size_t e = 0; e < rows.size(); ++e) {
    EXPECT_TRUE(jacobian_entries.insert({rows[e], columns[e]}).second) << "duplicate Jacobian entry " << rows[e] << "," << columns[e];
    EXPECT_LT(columns[e], nlp.variable_count());
    EXPECT_LT(rows[e], nlp.constraint_count());
  }
  std::vector<int> hessian_rows(nlp.hessian_nonzero_count()), hessian_columns(nlp.hessian_nonzero_count());
  nlp.hessian_structure(hessian_rows, hessian_columns);
  std::set<std::pair<int, int>> hessian_entries;
  for (std::size_t e = 0; e < hessian_rows.size(); ++e) {
    EXPECT_GE(hessian_rows[e], hessian_columns[e]) << "Hessian entries must be in the lower triangle";
    EXPECT_LE(hessian_rows[e] - hessian_columns[e], 4) << "a Hessian entry couples variables of non-neighbours";
    EXPECT_TRUE(hessian_entries.insert({hessian_rows[e], hessian_columns[e]}).second);
  }
  // Linear in the number of segments: a handful of entries per segment, whatever the problem size.
  EXPECT_LE(nlp.hessian_nonzero_count(), 12 * problem.segment_count());
  EXPECT_LE(nlp.jacobian_nonzero_count(), (12 + 6 * problem.joint_count()) * problem.segment_count());
}

TEST(BlendNlp, StopPlanVariablesAreFeasibleAndKeepTheirDuration) {
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 40; ++trial) {
    const RandomCase c = random_case(rng, 0.5);
    ASSERT_EQ(plan_inconsistency(c.problem, c.reference), "") << "trial " << trial;
    const BlendNlp nlp(c.problem, c.reference);
    const std::vector<double> x = nlp.variables_from_plan(c.reference);
    std::vector<double> x_lower(x.size()), x_upper(x.size()), g_lower(nlp.constraint_count()), g_upper(nlp.constraint_count());
    nlp.variable_bounds(x_lower, x_upper);
    nlp.constraint_bounds(g_lower, g_upper);
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_GE(x[i], x_lower[i] - kFeasibilityRounding) << "trial " << trial << " variable " << i;
      EXPECT_LE(x[i], x_upper[i] + kFeasibilityRounding) << "trial " << trial << " variable " << i;
    }
    const Eigen::VectorXd g = constraint_vector(nlp, x);
    for (int r = 0; r < g.size(); ++r) {
      EXPECT_GE(g(r), g_lower[r] - kFeasibilityRounding) << "trial " << trial << " row " << r;
      EXPECT_LE(g(r), g_upper[r] + kFeasibilityRounding) << "trial " << trial << " row " << r;
    }
    const double duration = plan_duration(c.problem, c.reference);
    EXPECT_NEAR(nlp.objective(x) * nlp.time_unit(), duration, 1e-9 * duration) << "trial " << trial;
    BlendedPlan repaired;
    EXPECT_EQ(nlp.repaired_plan(x, repaired), "") << "trial " << trial;
    EXPECT_NEAR(plan_duration(c.problem, repaired), duration, 1e-9 * duration) << "trial " << trial;
  }
}

TEST(BlendNlp, IpoptRunsCarryNothingOverFromThePreviousRun) {
  // The Ipopt application is reused between runs: a run with other options in between must not change the
  // answer of a repeated run, to the last bit.
  std::mt19937_64 rng(314);
  RandomProblemOptions options;
  options.min_waypoints = 6;
  const Problem first = random_problem(rng, options), second = random_problem(rng, options);
  const BlendNlp first_nlp(first, stop_at_every_corner_plan(first)), second_nlp(second, stop_at_every_corner_plan(second));
  NlpRunOptions warm;
  warm.warm_start = true;
  const std::vector<double> first_start = first_nlp.variables_from_plan(stop_at_every_corner_plan(first));
  const NlpRun before = detail::ipopt_backend().solve(first_nlp, first_start, warm);
  NlpRunOptions cold;
  cold.max_iterations = 3;
  const NlpRun other = detail::ipopt_backend().solve(second_nlp, second_nlp.cold_start(), cold);
  EXPECT_EQ(other.status, "Maximum_Iterations_Exceeded");
  NlpRunOptions checker;
  checker.derivative_test = true;
  detail::ipopt_backend().solve(second_nlp, second_nlp.cold_start(), checker);
  const NlpRun after = detail::ipopt_backend().solve(first_nlp, first_start, warm);
  ASSERT_TRUE(before.converged) << before.status;
  EXPECT_EQ(after.status, before.status);
  EXPECT_EQ(after.iterations, before.iterations);
  EXPECT_EQ(after.solution, before.solution);
}

TEST(BlendNlp, CornerKindsFollowTheGeometryAndTheTolerance) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  EXPECT_EQ(BlendNlp(square, stop_at_every_corner_plan(square)).corner_kind(1), CornerKind::blend);
  const Problem square_exact = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.0);
  EXPECT_EQ(BlendNlp(square_exact, stop_at_every_corner_plan(square_exact)).corner_kind(1), CornerKind::stop);
  const Problem line = make_problem({{0, 0}, {1, 1}, {3, 3}}, {1, 1}, {1, 1}, 0.0);
  EXPECT_EQ(BlendNlp(line, stop_at_every_corner_plan(line)).corner_kind(1), CornerKind::pass);
  const Problem reversal = make_problem({{0}, {1}, {0}}, {1}, {1}, 0.1);
  EXPECT_EQ(BlendNlp(reversal, stop_at_every_corner_plan(reversal)).corner_kind(1), CornerKind::blend);
}

// A path along a random line whose interior waypoints are moved off it by 1e-9 to 1e-5 rad, with a tolerance
// of 1e-10 to 1e-7 rad: blend corners whose shortest blends last far less than the time unit. With
// `near_repeated`, one interior segment in three is 1e-9 to 1e-6 rad long: segments that only coast.
Problem near_collinear_problem(std::mt19937_64& rng, bool near_repeated = false) {
  std::uniform_int_distribution<int> joint_count(2, 7), waypoint_count(3, 10);
  std::uniform_real_distribution<double> unit(0.0, 1.0), coordinate(-1.0, 1.0), limit(0.5, 5.0);
  const int joints = joint_count(rng), waypoints = waypoint_count(rng);
  Eigen::VectorXd start(joints), direction(joints);
  for (int j = 0; j < joints; ++j) {
    start(j) = coordinate(rng);
    direction(j) = coordinate(rng);
  }
  // Steps along the line first; with near_repeated one interior segment in three is tiny, and the waypoints at its
  // ends stay on the line (a move off it larger than the segment would make its direction random).
  std::vector<double> steps(waypoints - 1);
  std::vector<bool> tiny(waypoints - 1, false);
  for (int i = 0; i + 1 < waypoints; ++i) {
    tiny[i] = near_repeated && i > 0 && i + 2 < waypoints && unit(rng) < 1.0 / 3.0;
    steps[i] = tiny[i] ? std::pow(10.0, -9.0 + 3.0 * unit(rng)) : 0.05 + unit(rng);
  }
  Problem problem;
  problem.waypoints.resize(joints, waypoints);
  double along = 0.0;
  for (int i = 0; i < waypoints; ++i) {
    problem.waypoints.col(i) = start + along * direction;
    if (i > 0 && i + 1 < waypoints && !tiny[i - 1] && !tiny[i])
      for (int j = 0; j < joints; ++j) problem.waypoints(j, i) += std::pow(10.0, -9.0 + 4.0 * unit(rng)) * coordinate(rng);
    if (i + 1 < waypoints) along += steps[i];
  }
  problem.limits.velocity.resize(joints);
  problem.limits.acceleration.resize(joints);
  for (int j = 0; j < joints; ++j) {
    problem.limits.velocity(j) = limit(rng);
    problem.limits.acceleration(j) = limit(rng);
  }
  problem.tolerance = std::pow(10.0, -10.0 + 3.0 * unit(rng));
  return problem.with_defaults();
}

int short_blend_corners(const BlendNlp& nlp, int waypoints) {
  int count = 0;
  for (int k = 1; k + 1 < waypoints; ++k) count += nlp.corner_kind(k) == CornerKind::short_blend;
  return count;
}

TEST(BlendNlp, ShortBlendCornersAreOnlyThoseWithVeryShortBlends) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  EXPECT_EQ(BlendNlp(square, stop_at_every_corner_plan(square), 1e-3).corner_kind(1), CornerKind::blend);
  // A turn of 1e-6 rad at full speed: the blend lasts about 1e-6 of the time unit.
  const Problem bent = make_problem({{0, 0}, {1, 1e-6}, {2, 0}}, {1, 1}, {1, 1}, 1e-9);
  EXPECT_EQ(BlendNlp(bent, stop_at_every_corner_plan(bent), 1e-3).corner_kind(1), CornerKind::short_blend);
  EXPECT_EQ(BlendNlp(bent, stop_at_every_corner_plan(bent)).corner_kind(1), CornerKind::blend) << "0: no short blends";
  EXPECT_EQ(BlendNlp(bent, stop_at_every_corner_plan(bent)).short_blend_count(), 0);
}

// A short blend at its tolerance cap (e = x = cap, b = e / R: the deviation is the tolerance) is kept there by the
// repair. The repair took the velocity change from cos_angle, whose rounding by an ulp is 2e-6 of 1 - cos at a turn
// of 1e-5: it saw such a blend up to 1e-5 over the tolerance and slowed it down, which left the next segment's
// ramps short of length (soak problem 1629 of seed 8 fell back on that).
TEST(BlendNlp, RepairKeepsAShortBlendAtItsToleranceCap) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double largest_slowdown = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double offset = std::pow(10.0, -6.0 + 2.0 * unit(rng));  // the turn is about twice this
    const Problem bent = make_problem({{0, 0}, {1, offset}, {2, 0}}, {1, 1}, {1, 1}, 0.01 * offset * offset);
    const BlendNlp nlp(bent, stop_at_every_corner_plan(bent), 1e-3);
    ASSERT_EQ(nlp.corner_kind(1), CornerKind::short_blend) << offset;
    // Variables p_0 c_0 e_1 x_1 b_1 p_1 c_1; rows: segment 0 (0-2), x - e (3), R b - e (4), segment 1 (5-7).
    std::vector<double> lower(nlp.variable_count()), upper(nlp.variable_count());
    nlp.variable_bounds(lower, upper);
    const double cap = upper[2];
    ASSERT_LT(cap, 0.5 / nlp.speed_unit()) << "the tolerance, not the speed limit, bounds the corner";
    std::vector<double> x = {cap, 1.0, cap, cap, 0.0, cap, 1.0}, rows(nlp.constraint_count());
    nlp.constraints(x, rows);
    const double at_zero = rows[4];
    x[4] = 1.0;
    nlp.constraints(x, rows);
    x[4] = cap / (rows[4] - at_zero);  // b = e / R
    const BlendedPlan plan = nlp.plan_from_variables(x);
    const double slowdown = 1.0 - plan.corners[0].entry_speed / (cap * nlp.speed_unit());
    largest_slowdown = std::max(largest_slowdown, std::abs(slowdown));
    EXPECT_LT(std::abs(slowdown), 1e-9) << "offset " << offset;
    EXPECT_EQ(plan_inconsistency(bent, plan), "") << "offset " << offset;
  }
  RecordProperty("largest_slowdown", std::to_string(largest_slowdown));
}

// Derivatives in the variables the solver sees (VariableScaledNlp: a short blend's speeds and duration are
// orders of magnitude below the others, and finite differences at unscaled random points drown in rounding).
TEST(BlendNlp, ShortBlendDerivativesMatchFiniteDifferencesAndItsStopPlanIsFeasible) {
  std::mt19937_64 rng(20261220);
  int short_blends = 0, coasting_segments = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Problem problem = near_collinear_problem(rng, trial % 2 == 1);
    const BlendedPlan reference = stop_at_every_corner_plan(problem);
    auto formulation = std::make_unique<BlendNlp>(problem, reference, 1e-3);
    const BlendNlp& nlp = *formulation;
    short_blends += short_blend_corners(nlp, problem.waypoint_count());
    EXPECT_EQ(nlp.short_blend_count(), short_blend_corners(nlp, problem.waypoint_count()));
    coasting_segments += nlp.coasting_segment_count();
    std::vector<double> scales = nlp.variable_scales();
    const VariableScaledNlp scaled(std::move(formulation), std::move(scales));
    // Near-repeated paths: near the stop plan (a random point's blend durations of order 1 beside segments of
    // 1e-9 rad make the length rows 1e9 times too large for finite differences).
    std::vector<double> point = random_point(scaled, rng);
    if (trial % 2 == 1) {
      std::vector<double> lower(point.size()), upper(point.size());
      scaled.variable_bounds(lower, upper);
      const std::vector<double> stop = scaled.scaled(nlp.variables_from_plan(reference));
      std::uniform_real_distribution<double> nudge(0.0, 1e-3);
      for (std::size_t v = 0; v < point.size(); ++v) point[v] = std::clamp(stop[v] + nudge(rng), lower[v], upper[v]);
    }
    expect_derivatives_match_finite_differences(scaled, point, rng, "trial " + std::to_string(trial));
    // The stop plan is a member, unless a segment coasts (it cannot coast at rest): its variables satisfy every
    // row, and its repaired plan keeps its duration.
    if (nlp.coasting_segment_count() > 0) continue;
    const std::vector<double> x = nlp.variables_from_plan(reference);
    std::vector<double> g_lower(nlp.constraint_count()), g_upper(nlp.constraint_count());
    nlp.constraint_bounds(g_lower, g_upper);
    const Eigen::VectorXd g = constraint_vector(nlp, x);
    for (int r = 0; r < g.size(); ++r) {
      EXPECT_GE(g(r), g_lower[r] - kFeasibilityRounding) << "trial " << trial << " row " << r;
      EXPECT_LE(g(r), g_upper[r] + kFeasibilityRounding) << "trial " << trial << " row " << r;
    }
    BlendedPlan repaired;
    EXPECT_EQ(nlp.repaired_plan(x, repaired), "") << "trial " << trial;
    EXPECT_NEAR(plan_duration(problem, repaired), plan_duration(problem, reference), 1e-9 * plan_duration(problem, reference));
  }
  EXPECT_GT(short_blends, 60) << "the near-collinear corners must be short blends";
  EXPECT_GT(coasting_segments, 10) << "the near-repeated segments must coast";
}

// The largest of the forms at (entry, exit), and 0 (the duration's own bound).
double largest_form_value(const std::vector<BlendAccelerationForm>& forms, double entry, double exit) {
  double largest = 0.0;
  for (const BlendAccelerationForm& form : forms) largest = std::max(largest, form.alpha * entry + form.beta * exit);
  return largest;
}

// The corner's acceleration forms, two per joint, as the formulation writes them (§2.4, §4).
std::vector<BlendAccelerationForm> corner_forms(const Eigen::VectorXd& incoming, const Eigen::VectorXd& outgoing,
                                                const Eigen::VectorXd& acceleration_limits) {
  std::vector<BlendAccelerationForm> forms;
  for (int j = 0; j < incoming.size(); ++j) {
    const double alpha = -incoming(j) / acceleration_limits(j), beta = outgoing(j) / acceleration_limits(j);
    forms.push_back({alpha, beta});
    forms.push_back({-alpha, -beta});
  }
  return forms;
}

TEST(BlendAccelerationForms, SquareCornerKeepsOneRowPerJoint) {
  // Incoming (1, 0), outgoing (0, 1), unit limits: |e| <= b and |x| <= b, i.e. the rows e <= b and x <= b.
  const Eigen::Vector2d incoming(1.0, 0.0), outgoing(0.0, 1.0), limits(1.0, 1.0);
  const std::vector<BlendAccelerationForm> needed = needed_acceleration_forms(corner_forms(incoming, outgoing, limits));
  ASSERT_EQ(needed.size(), 2u);
  EXPECT_EQ(needed[0].alpha, 1.0);
  EXPECT_EQ(needed[0].beta, 0.0);
  EXPECT_EQ(needed[1].alpha, 0.0);
  EXPECT_EQ(needed[1].beta, 1.0);
}

TEST(BlendAccelerationForms, DuplicatesAndNonPositiveFormsLeaveOneRow) {
  const std::vector<BlendAccelerationForm> forms{{0.5, 0.25}, {-1.0, -2.0}, {0.5, 0.25}, {0.0, 0.0}, {0.5, 0.25}};
  const std::vector<BlendAccelerationForm> needed = needed_acceleration_forms(forms);
  ASSERT_EQ(needed.size(), 1u);
  EXPECT_EQ(needed[0].alpha, 0.5);
  EXPECT_EQ(needed[0].beta, 0.25);
  EXPECT_TRUE(needed_acceleration_forms({{-1.0, 0.0}, {0.0, -3.0}}).empty());
}

TEST(BlendAccelerationForms, PrunedRowsHaveTheSameFeasibleSetOnRandomCorners) {
  // A point (e, x, b) with e, x, b >= 0 satisfies the pruned rows iff it satisfies all rows: the largest
  // form (and 0) agree at every e, x >= 0. Points are drawn on rays and at the corners' kinks as well.
  constexpr double kRounding = 1e-12;
  std::mt19937_64 rng(9071);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int> joint_count(1, 9);
  int total_forms = 0, total_needed = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int joints = joint_count(rng);
    Eigen::VectorXd incoming(joints), outgoing(joints), limits(joints);
    for (int j = 0; j < joints; ++j) {
      incoming(j) = unit(rng) < 0.15 ? 0.0 : normal(rng);  // some joints still on one line
      outgoing(j) = unit(rng) < 0.15 ? 0.0 : normal(rng);
      limits(j) = std::pow(10.0, 2.0 * unit(rng) - 1.0);
    }
    if (trial % 7 == 0) outgoing = -incoming;  // turn-backs: every form on one line through the origin
    if (trial % 11 == 0) outgoing(0) = incoming(0);  // a form with exactly one zero coefficient
    if (incoming.norm() == 0.0 || outgoing.norm() == 0.0) continue;
    incoming.normalize();
    outgoing.normalize();
    const std::vector<BlendAccelerationForm> forms = corner_forms(incoming, outgoing, limits);
    const std::vector<BlendAccelerationForm> needed = needed_acceleration_forms(forms);
    total_forms += static_cast<int>(forms.size());
    total_needed += static_cast<int>(needed.size());
    std::vector<std::pair<double, double>> points{{1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}};
    for (int n = 0; n < 200; ++n) points.push_back({unit(rng), unit(rng)});
    for (const BlendAccelerationForm& form : forms)  // the rays where two forms tie are the hull's kinks
      for (const BlendAccelerationForm& other : forms)
        if (const double along = form.alpha - other.alpha, across = other.beta - form.beta; along * across > 0.0)
          points.push_back({std::abs(across), std::abs(along)});
    for (const auto& [entry, exit] : points) {
      const double all = largest_form_value(forms, entry, exit), pruned = largest_form_value(needed, entry, exit);
      EXPECT_LE(pruned, all) << "trial " << trial << ": pruned rows must be a subset";
      EXPECT_GE(pruned, all - kRounding * (1.0 + all)) << "trial " << trial << " at (" << entry << ", " << exit
                                                        << "): a needed row was dropped";
    }
  }
  // The point of pruning: the 2J rows shrink to a few.
  EXPECT_LT(total_needed * 3, total_forms) << total_needed << " of " << total_forms << " rows kept";
}

TEST(BlendNlp, RejectsAReferencePlanOfTheWrongSize) {
  const Problem square = make_problem({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, {1, 1}, 0.05);
  BlendedPlan wrong = stop_at_every_corner_plan(square);
  wrong.segments.pop_back();
  try {
    BlendNlp nlp(square, wrong);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("reference.segments"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace toptraj
