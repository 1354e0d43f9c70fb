#pragma once
// Private: the part every NLP method shares (blend-opt, trapezoid-opt, ...): from a checked warm start, one
// solver run (warm or cold, optionally the cold run measured as well), the solver's point repaired and checked,
// and the fallback rules with their status texts. A method supplies its warm start and its NLP parts.
//
// Rules: the answer is never longer than the warm start and always passed the exact check.
//   - the solver converged and its repaired point passes: "ok" (the shorter of it and the warm start);
//   - it converged but the point fails the checks, or is a local optimum longer than the warm start, or the
//     NLP could not be built: the warm start, "fallback: <why>";
//   - NlpSolver::automatic: when SLSQP was taken and did not converge to a passing point no longer than the
//     warm start, Ipopt runs from the same start and its run counts (NlpStatistics::solver names the back-end);
//     an injected SolveOptions::nlp_backend runs alone, without that retry;
//   - NlpSolver::automatic: when Ipopt's run does not deliver the method's own answer on an NLP small enough for
//     SLSQP's dense subproblems (and the method allows it: NlpMethodParts::slsqp_second_opinion), SLSQP gives a
//     second opinion from the same warm start; its converged, passing
//     answer no longer than the warm start is the method's ("ok", NlpStatistics::solver "nlopt"), else the
//     fallback's status says how both ended ("fallback: ipopt returned ...; then nlopt ...");
//   - it did not converge: the warm start, or the repaired point when that passes and is shorter,
//     "fallback: <solver> returned <solver status>".
// The solver's word is not taken on trust: a run that throws, overruns the time limit, returns a point of the
// wrong size or with a non-finite value, or claims convergence at a point off its bounds is a fallback that
// says so ("fallback: <solver> threw: ...", "... exceeded the time limit ...", "... returned N values for M
// variables", "... returned a non-finite value ...", "... claimed convergence at an infeasible point ...").

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "methods/method_registry.hpp"
#include "nlp/sparse_nlp.hpp"
#include "toptraj/problem.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj::detail {

/// A trajectory that passed the exact check, with its duration [s] and that check (for `problem` as the method
/// received it, so solve() need not run it again).
struct CheckedTrajectory {
  Trajectory trajectory;
  double duration = 0.0;
  std::optional<TrajectoryCheck> check;
};

/// `build()`'s trajectory when it passes the exact check for `problem`, else nothing and `why` says why
/// (a std::exception thrown by build() included).
std::optional<CheckedTrajectory> checked_trajectory(const Problem& problem, const std::function<Trajectory()>& build,
                                                    std::string& why);

/// What an NLP method builds around its warm start.
struct NlpMethodParts {
  std::unique_ptr<SparseNlp> nlp;
  std::vector<double> warm_variables;  ///< the warm start in the NLP's variables
  std::vector<double> cold_variables;  ///< the method's generic start
  bool adaptive_barrier = false;       ///< NlpRunOptions::adaptive_barrier for every run
  bool unpivoted_kkt_factorization = false;  ///< NlpRunOptions::unpivoted_kkt_factorization for every run
  bool accept_unpivoted_stall = false;       ///< NlpRunOptions::accept_unpivoted_stall for every run
  bool keep_acceptable_stall = false;        ///< NlpRunOptions::keep_acceptable_stall for every run
  bool rerun_with_mumps = true;              ///< NlpRunOptions::rerun_with_mumps for every run
  /// With keep_acceptable_stall: whether a stall's point (checked) serves the method as it is. When it does not, or
  /// fails the checks, the run goes on as it would have without keeping the stall (NlpRun::resume_stall).
  std::function<bool(const CheckedTrajectory& point)> stall_serves;
  bool constant_jacobian_regularization = false;  ///< NlpRunOptions::constant_jacobian_regularization for every run
  bool fast_step_computation = false;  ///< NlpRunOptions::fast_step_computation for every run
  bool steep_barrier_decrease = false;  ///< NlpRunOptions::steep_barrier_decrease for every run
  /// NlpRunOptions::bound_multiplier_step_for_constraints for every run
  bool bound_multiplier_step_for_constraints = false;
  /// The warm start is believed to be within a small fraction of the optimum with the right active set: the
  /// solver may start as from there (NlpRunOptions::near_optimal_start), and NlpSolver::automatic may take SLSQP.
  bool near_optimal_start = false;
  /// Whether NlpSolver::automatic may ask SLSQP for a second opinion where Ipopt's run falls back (see above).
  bool slsqp_second_opinion = true;
  /// The solver's point as a trajectory that passed the exact check, or nothing and why not.
  std::function<std::optional<CheckedTrajectory>(std::span<const double> solution, std::string& why)> checked_solution;
};

/// The back-end that `solver` names; for NlpSolver::automatic, the one it takes for `nlp` from a start that is
/// (or is not) near-optimal: NLopt's SLSQP for a small NLP from a near-optimal start (a few dense active-set
/// steps, where Ipopt pays MUMPS' fixed cost per iteration; docs/blend-opt.md), else Ipopt.
const NlpBackend& nlp_backend(NlpSolver solver, const SparseNlp& nlp, bool near_optimal_start);
/// The back-end a method uses: options.nlp_backend when set, else the one options.nlp_solver takes for `nlp`.
const NlpBackend& nlp_backend(const SolveOptions& options, const SparseNlp& nlp, bool near_optimal_start);

/// Runs the NLP of `build_parts()` (which may throw: "fallback: the NLP could not be built: ...") from the
/// checked `warm` start under the rules above; NlpStatistics filled as SolveOptions ask.
MethodOutcome run_nlp_method(CheckedTrajectory warm, const std::function<NlpMethodParts()>& build_parts,
                             const SolveOptions& options);

/// An NLP method from the first of its warm-start candidates, shortest first, that passes the exact check. The
/// shortest is tried without its check, which waits until its trajectory would be returned (a fallback, or a start
/// shorter than the answer): most often the NLP's own, checked answer is. Should the shortest be returned and fail,
/// the method starts over from the first candidate that passes, within the time that is left of
/// options.max_solve_time; the result is the same whenever the shortest candidate passes.
/// `trajectory_of(c)` is candidate c's trajectory (it may throw); `solve_from(c, warm, options)` runs the method from
/// candidate c, `warm` its trajectory (unchecked, without a check, for c = 0). `why` collects why candidates were
/// left out, for the failure "no feasible warm start: ..." when none passes (or there are none).
MethodOutcome solve_from_first_passing_candidate(
    const Problem& problem, std::size_t candidate_count, const std::function<Trajectory(std::size_t candidate)>& trajectory_of,
    const std::function<MethodOutcome(std::size_t candidate, CheckedTrajectory warm, const SolveOptions& options)>& solve_from,
    const SolveOptions& options, std::string why);

/// Adds the iterations and solve times of `other`, another attempt at the same problem, to `used`, the statistics
/// of the attempt whose answer is returned, so that both attempts' cost is reported.
void add_attempt_cost(NlpStatistics& used, const NlpStatistics& other);

}  // namespace toptraj::detail
