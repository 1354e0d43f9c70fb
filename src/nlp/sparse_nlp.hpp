#pragma once
// The two interfaces between a formulation and a solver. A formulation (blend_nlp.hpp, ...) implements
// SparseNlp: the NLP  min f(x)  s.t.  g_lower <= g(x) <= g_upper,  x_lower <= x <= x_upper  with exact sparse
// first and second derivatives. A solver adapter (nlp/ipopt/, nlp/nlopt/) implements NlpBackend: it solves
// any SparseNlp and is the only code that sees a solver's headers.

#include <functional>
#include <span>
#include <string>
#include <vector>

namespace toptraj {

/// A smooth NLP with sparse exact derivatives, in the formulation's own (scaled) variables.
class SparseNlp {
 public:
  virtual ~SparseNlp() = default;

  virtual int variable_count() const = 0;
  virtual int constraint_count() const = 0;

  /// Bounds of the variables and of the constraint values (infinite where unbounded; equal for equalities).
  virtual void variable_bounds(std::span<double> lower, std::span<double> upper) const = 0;
  virtual void constraint_bounds(std::span<double> lower, std::span<double> upper) const = 0;

  /// Objective f(x) and its dense gradient.
  virtual double objective(std::span<const double> x) const = 0;
  virtual void objective_gradient(std::span<const double> x, std::span<double> gradient) const = 0;
  /// Constraint values g(x).
  virtual void constraints(std::span<const double> x, std::span<double> values) const = 0;

  /// Sparse Jacobian of g in triplet form; the structure does not depend on x.
  virtual int jacobian_nonzero_count() const = 0;
  virtual void jacobian_structure(std::span<int> rows, std::span<int> columns) const = 0;
  virtual void jacobian_values(std::span<const double> x, std::span<double> values) const = 0;

  /// Lower triangle (row >= column) of the Hessian of objective_factor f + sum multipliers_r g_r, in triplet
  /// form; the structure does not depend on x.
  virtual int hessian_nonzero_count() const = 0;
  virtual void hessian_structure(std::span<int> rows, std::span<int> columns) const = 0;
  virtual void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                              std::span<double> values) const = 0;
};

/// Limits and requests for one solver run.
struct NlpRunOptions {
  int max_iterations = 3000;     ///< solver iterations (NLopt: evaluations)
  double max_solve_time = 30.0;  ///< [s] wall clock
  bool derivative_test = false;  ///< Ipopt: run its second-order derivative checker and capture its output
  bool warm_start = false;       ///< the start is a feasible point: keep the solver close to it
  /// Ipopt: update the barrier parameter adaptively (mu_strategy adaptive) instead of monotonically. It may end
  /// in another local optimum of a non-convex NLP (trapezoid-opt's second attempt).
  bool adaptive_barrier = false;
  /// With warm_start: the start is believed to be within a small fraction of the optimum with the right active
  /// set (e.g. blend-opt's forward-backward plan), so the solver may start with a much smaller barrier.
  bool near_optimal_start = false;
  /// Ipopt: factorize the KKT systems with SuiteSparse's LDL' (no pivoting; several times faster than MUMPS on
  /// these banded systems), and with MUMPS from the same start if that run does not converge. The rounding
  /// differs from MUMPS', so a non-convex NLP may follow another path to another local optimum: set only where
  /// measured to give the same answers (docs/performance.md, "SuiteSparse for Ipopt's KKT systems").
  bool unpivoted_kkt_factorization = false;
  /// With unpivoted_kkt_factorization: a SuiteSparse run that stalls within ten times Ipopt's tolerance (overall
  /// error, complementarity <= 1e-9, constraint violation <= 1e-10, for 3 iterations in a row) counts as converged
  /// and MUMPS does not run again. Such a stall is the unpivoted factor's lost last digits (a wrong inertia, so
  /// Ipopt regularizes, docs/performance.md); set only where measured to give the same answers to 1e-9.
  bool accept_unpivoted_stall = false;
  /// With accept_unpivoted_stall: a SuiteSparse run that Ipopt ends at its acceptable level (1e-6 for 15 iterations)
  /// is returned as it stands, and MUMPS' continuation from it (or rerun) waits in NlpRun::resume_stall
  /// (spline-opt's conservative run, whose point may only start the exact run; docs/spline-opt.md, "Two runs").
  bool keep_acceptable_stall = false;
  /// With unpivoted_kkt_factorization: a SuiteSparse run that ends without converging (and not at a stall that MUMPS
  /// continues) is run again with MUMPS from the start. Off where the caller has a better next step than that rerun
  /// (spline-opt's exact run from a kept stall: at 10,000 waypoints MUMPS' rerun took 260 s).
  bool rerun_with_mumps = true;
  /// With unpivoted_kkt_factorization: when a SuiteSparse run's KKT matrix is singular (a zero pivot of the
  /// unpivoted factorization), Ipopt's regularization of its constraint block (delta_c) stays at 1e-8 instead of
  /// shrinking with the barrier parameter (1e-8 mu^0.25, 1.8e-11 at the final mu): Ipopt's option
  /// jacobian_regularization_exponent 0 for those runs. Set only where measured to give the same answers to 1e-9
  /// (docs/performance.md: spline-opt's exact run; its stall at 1,000 waypoints is gone).
  bool constant_jacobian_regularization = false;
  /// Ipopt: take each search direction from the factorization as it comes, without computing the KKT system's
  /// residuals to decide on iterative refinement (Ipopt's fast_step_computation). Set only where measured to give
  /// the same answers to 1e-9 (docs/performance.md: trapezoid-opt, 13 % of a 1,000-waypoint solve).
  bool fast_step_computation = false;
  /// With warm_start, Ipopt: the monotone barrier update's superlinear decrease with the power 1.8 instead of Ipopt's
  /// 1.5 (from mu_init 1e-6: 1e-6, 1.6e-11, then the floor 9.1e-12 instead of 1e-6, 1e-9, 9.1e-12). Measured with
  /// bound_multiplier_step_for_constraints only (trapezoid-opt, docs/performance.md, "Session 13").
  bool steep_barrier_decrease = false;
  /// With warm_start, Ipopt: the constraint multipliers take the bound multipliers' step length instead of the primal
  /// one (alpha_for_y bound-mult). Measured with steep_barrier_decrease only (trapezoid-opt).
  bool bound_multiplier_step_for_constraints = false;
};

/// What one solver run returned.
struct NlpRun {
  bool converged = false;        ///< the solver reports a (locally) optimal point
  std::string status;            ///< the solver's own name for how it ended, e.g. "Maximum_Iterations_Exceeded"
  bool at_acceptable_level = false;  ///< it ended at the solver's acceptable level (Ipopt's acceptable_tol), not its tolerance
  /// A run kept at its stall (NlpRunOptions::keep_acceptable_stall): the rest of the run as it would have gone
  /// without keeping it, with every iteration and the time from the start; empty otherwise. Call it while the NLP
  /// lives, at most once.
  std::function<NlpRun()> resume_stall;
  int iterations = 0;            ///< solver iterations (NLopt: objective evaluations)
  int mumps_iterations = 0;      ///< of them, Ipopt's iterations on MUMPS' factorization (unpivoted_kkt_factorization)
  double solve_time_ms = 0.0;    ///< [ms] wall clock
  std::vector<double> solution;  ///< final point, in the NLP's scaled variables
  std::string log;               ///< captured solver output (only with derivative_test)
};

/// A solver adapter. solve() never throws for solver failures: they come back in NlpRun::status.
class NlpBackend {
 public:
  virtual ~NlpBackend() = default;
  /// Short name used in statuses and results, e.g. "ipopt".
  virtual const char* name() const = 0;
  /// Solves `nlp` from `start` (one value per variable).
  virtual NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const = 0;
};

}  // namespace toptraj
