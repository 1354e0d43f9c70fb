#pragma once
// The methods by name: one entry point for the API, the `toptraj` command and the reports.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "toptraj/problem.hpp"
#include "toptraj/trajectory.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {

class NlpBackend;  // a solver adapter (src/nlp/sparse_nlp.hpp)

/// NLP back-end of the NLP methods (blend-opt, trapezoid-opt, spline-opt).
enum class NlpSolver {
  automatic,  ///< NLopt's SLSQP on small NLPs from a near-optimal start (Ipopt if SLSQP fails), else Ipopt
  ipopt,      ///< Ipopt (interior point, sparse, MUMPS)
  nlopt,      ///< NLopt's SLSQP (active set, dense)
};

/// "auto", "ipopt" or "nlopt".
std::string_view nlp_solver_name(NlpSolver solver);
/// The solver of that name, or nullopt.
std::optional<NlpSolver> nlp_solver_named(std::string_view name);

/// Options of every method; defaults written here.
struct SolveOptions {
  NlpSolver nlp_solver = NlpSolver::automatic;  ///< back-end of the NLP methods
  int max_iterations = 3000;                ///< blend-opt: NLP iteration limit
  double max_solve_time = 30.0;             ///< [s] NLP methods: wall-clock limit of one NLP solve (all runs of NlpSolver::automatic)
  bool warm_start = true;                   ///< blend-opt: start from the closed-form blend law
  bool measure_cold_start = false;          ///< blend-opt: also solve cold and report its iterations
  double blend_fixed_half_time = 0.1;       ///< [s] blend-fixed: predefined blend time on each side of a waypoint (§2.4)
  /// NLP methods: this adapter instead of nlp_solver's (not owned; tests inject misbehaving solvers through it).
  const NlpBackend* nlp_backend = nullptr;
  int spline_opt_extra_knots = 0;           ///< spline-opt: free knots added inside every segment (0: the classic formulation)
  /// [bytes] a problem whose estimated memory for the method exceeds this is refused with a message naming its
  /// size (docs/problem-format.md, "Size and memory"); 0: the memory available to the process.
  std::size_t memory_limit_bytes = 0;
};

/// How a method ended.
enum class Termination {
  success,   ///< the method's own answer, valid by the exact check
  fallback,  ///< a valid trajectory, but not the method's own answer (e.g. the NLP failed: warm start returned)
  failure,   ///< no valid trajectory; `status` says why
};

/// What an NLP run reported (zero for closed-form methods).
struct NlpStatistics {
  /// Solver iterations behind the result: of its run, plus those of a method's earlier run on the same problem
  /// (trapezoid-opt's retry after a fallback, spline-opt's first run before its exact one); under
  /// NlpSolver::automatic only the back-end named in `solver` counts (an SLSQP attempt before an Ipopt retry
  /// does not; its time does).
  int iterations = 0;
  int warm_iterations = -1;       ///< warm-started run; -1 when not run
  int cold_iterations = -1;       ///< cold-started run; -1 when not run
  double warm_solve_time_ms = -1;
  double cold_solve_time_ms = -1;
  double warm_start_duration = -1;  ///< [s] duration of the warm start
  std::string solver;               ///< back-end whose run was used: "ipopt", "nlopt" (empty: no NLP run)
};

/// The answer of one method on one problem.
struct SolveResult {
  std::string method;
  Termination termination = Termination::failure;
  std::string status;          ///< "ok", "fallback: <why>", or why it failed
  Trajectory trajectory;       ///< valid by the exact check unless termination == failure
  TrajectoryCheck check;       ///< the exact check of `trajectory`
  double solve_time_ms = 0.0;  ///< wall-clock, check excluded
  NlpStatistics nlp;

  bool is_usable() const { return termination != Termination::failure; }
};

/// A method's name and one line on what it does.
struct MethodInfo {
  std::string_view name;
  std::string_view summary;
  /// Whether the method can honour limits.jerk (continuous acceleration, zero at both ends). A method that leaves
  /// it false answers every jerk-limited problem with a failure saying it cannot meet a jerk limit.
  bool meets_jerk_limits = false;
};

/// Every method, in a fixed order.
std::span<const MethodInfo> available_methods();
bool is_known_method(std::string_view name);

/// Runs `method` on `problem`. Never throws: an invalid problem, an unknown method or a limit
/// violation is a failure whose status says so. Every returned trajectory passed the exact check.
SolveResult solve(const Problem& problem, std::string_view method, const SolveOptions& options = {});

}  // namespace toptraj
