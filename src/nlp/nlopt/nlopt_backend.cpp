#include "nlp/nlopt/nlopt_backend.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace toptraj::detail {
namespace {

// SLSQP stops after a step that changes the objective by less than kObjectiveTolerance relative, or the point by less
// than kPointTolerance. At 1e-15 (about 5 ulps of a sum of durations) it waited for the rounding noise to fall below
// that; 1e-14 takes 23 % fewer evaluations on 226 runs from blend-opt's near-optimal starts (seeded 8- to
// 12-waypoint walks), the durations the same but 1-2 ulps either way; 1e-12 stopped one of them 9.3e-6 longer
// (docs/performance.md, "Session 10").
constexpr double kObjectiveTolerance = 1e-14;
constexpr double kPointTolerance = 1e-12;

std::string result_name(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS: return "SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "MAXTIME_REACHED";
    case NLOPT_FAILURE: return "FAILURE";
    case NLOPT_INVALID_ARGS: return "INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "FORCED_STOP";
    default: return "UNKNOWN";
  }
}

// One side of a constraint row, written as sign * (g_row - bound) <= 0 (or == 0 for equalities).
struct ConstraintSide {
  int row;
  double sign;
  double bound;
};

// The formulation seen through NLopt's dense callbacks.
struct NloptProblem {
  const SparseNlp& nlp;
  std::vector<ConstraintSide> inequalities, equalities;
  std::vector<int> jacobian_rows, jacobian_columns;
  std::vector<double> constraint_values, jacobian_values;
  int evaluations = 0;

  void evaluate_rows(const double* x) {
    const std::span<const double> point(x, static_cast<std::size_t>(nlp.variable_count()));
    nlp.constraints(point, constraint_values);
    nlp.jacobian_values(point, jacobian_values);
  }
  // Writes the sides' values and dense gradients (row-major, one row per side).
  void fill(const std::vector<ConstraintSide>& sides, double* result, double* gradient) const {
    const std::size_t n = static_cast<std::size_t>(nlp.variable_count());
    for (std::size_t s = 0; s < sides.size(); ++s) result[s] = sides[s].sign * (constraint_values[sides[s].row] - sides[s].bound);
    if (gradient == nullptr) return;
    std::fill(gradient, gradient + sides.size() * n, 0.0);
    // Sides sorted by row: for each Jacobian entry, the sides of its row.
    auto first_side = [&](int row) {
      return std::lower_bound(sides.begin(), sides.end(), row, [](const ConstraintSide& side, int r) { return side.row < r; });
    };
    for (std::size_t e = 0; e < jacobian_values.size(); ++e)
      for (auto side = first_side(jacobian_rows[e]); side != sides.end() && side->row == jacobian_rows[e]; ++side)
        gradient[static_cast<std::size_t>(side - sides.begin()) * n + jacobian_columns[e]] += side->sign * jacobian_values[e];
  }
};

double objective_callback(unsigned n, const double* x, double* gradient, void* data) {
  auto& problem = *static_cast<NloptProblem*>(data);
  ++problem.evaluations;
  const std::span<const double> point(x, n);
  if (gradient != nullptr) problem.nlp.objective_gradient(point, {gradient, n});
  return problem.nlp.objective(point);
}

void inequality_callback(unsigned, double* result, unsigned, const double* x, double* gradient, void* data) {
  auto& problem = *static_cast<NloptProblem*>(data);
  problem.evaluate_rows(x);
  problem.fill(problem.inequalities, result, gradient);
}

void equality_callback(unsigned, double* result, unsigned, const double* x, double* gradient, void* data) {
  auto& problem = *static_cast<NloptProblem*>(data);
  problem.evaluate_rows(x);
  problem.fill(problem.equalities, result, gradient);
}

NlpRun solve_with_nlopt(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) {
  NlpRun run;
  const auto started = std::chrono::steady_clock::now();
  const int n = nlp.variable_count(), m = nlp.constraint_count();
  if (static_cast<double>(n) * std::max(1, m) > kNloptDenseSizeLimit) {
    run.status = "not attempted: " + std::to_string(n) + " variables x " + std::to_string(m) +
                 " constraints exceeds the dense SLSQP size limit";
    return run;
  }
  NloptProblem problem{nlp, {}, {}, {}, {}, std::vector<double>(m), std::vector<double>(nlp.jacobian_nonzero_count())};
  problem.jacobian_rows.resize(problem.jacobian_values.size());
  problem.jacobian_columns.resize(problem.jacobian_values.size());
  nlp.jacobian_structure(problem.jacobian_rows, problem.jacobian_columns);
  std::vector<double> lower(m), upper(m);
  nlp.constraint_bounds(lower, upper);
  for (int r = 0; r < m; ++r) {
    if (lower[r] == upper[r]) {
      problem.equalities.push_back({r, 1.0, upper[r]});
      continue;
    }
    if (std::isfinite(upper[r])) problem.inequalities.push_back({r, 1.0, upper[r]});
    if (std::isfinite(lower[r])) problem.inequalities.push_back({r, -1.0, lower[r]});
  }

  std::vector<double> x_lower(n), x_upper(n);
  nlp.variable_bounds(x_lower, x_upper);
  nlopt_opt optimizer = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
  nlopt_set_lower_bounds(optimizer, x_lower.data());
  nlopt_set_upper_bounds(optimizer, x_upper.data());
  nlopt_set_min_objective(optimizer, objective_callback, &problem);
  const std::vector<double> inequality_tolerances(problem.inequalities.size(), 1e-11);
  const std::vector<double> equality_tolerances(problem.equalities.size(), 1e-11);
  if (!problem.inequalities.empty())
    nlopt_add_inequality_mconstraint(optimizer, static_cast<unsigned>(problem.inequalities.size()), inequality_callback,
                                     &problem, inequality_tolerances.data());
  if (!problem.equalities.empty())
    nlopt_add_equality_mconstraint(optimizer, static_cast<unsigned>(problem.equalities.size()), equality_callback,
                                   &problem, equality_tolerances.data());
  nlopt_set_ftol_rel(optimizer, kObjectiveTolerance);
  nlopt_set_xtol_rel(optimizer, kPointTolerance);
  nlopt_set_maxeval(optimizer, std::max(1, options.max_iterations));
  nlopt_set_maxtime(optimizer, std::max(1e-3, options.max_solve_time));

  std::vector<double> x(start.begin(), start.end());
  for (int i = 0; i < n; ++i) x[i] = std::clamp(x[i], x_lower[i], x_upper[i]);
  double value = 0.0;
  const nlopt_result result = nlopt_optimize(optimizer, x.data(), &value);
  nlopt_destroy(optimizer);
  run.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  run.iterations = problem.evaluations;
  run.status = result_name(result);
  run.converged = result == NLOPT_SUCCESS || result == NLOPT_FTOL_REACHED || result == NLOPT_XTOL_REACHED;
  if (result > 0 || result == NLOPT_ROUNDOFF_LIMITED) run.solution = std::move(x);
  return run;
}

class NloptBackend final : public NlpBackend {
 public:
  const char* name() const override { return "nlopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    return solve_with_nlopt(nlp, start, options);
  }
};

}  // namespace

const NlpBackend& nlopt_backend() {
  static const NloptBackend backend;
  return backend;
}

}  // namespace toptraj::detail
