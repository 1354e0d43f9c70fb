#include "methods/nlp_method.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <exception>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "model/number_format.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/nlopt/nlopt_backend.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj::detail {
namespace {

// A converged solution may come out this much longer than the warm start and still count as the method's own
// answer (the warm start is then returned, being shorter). When the solver goes back to the warm start, which is
// then that local optimum, the repairs lengthen its point by up to 1e-6 relative: blend-opt's repaired_plan()
// tries speeds shrunk by up to 1 - 1e-6 (blend_nlp.cpp), spline-opt stretches its solution by at most 1e-6
// (spline_opt_method.cpp). At 1e-9 such runs were fallbacks that said "converged to a local optimum (38.179304 s)
// longer than the warm start (38.179304 s)" (soak, blend-opt).
constexpr double kDurationRoundingSlack = 1e-6;
// SLSQP's answer spares the Ipopt run of NlpSolver::automatic only when it is no longer than the warm start but
// for the repair's smallest rounding: a longer one may be a point Ipopt would improve on.
constexpr double kSlsqpAnswerSlack = 1e-9;
// A run may exceed max_solve_time by this share plus this many seconds (the solvers look at the clock between
// iterations) before the driver calls it an overrun.
constexpr double kTimeLimitShare = 0.1;
constexpr double kTimeLimitSeconds = 0.25;
// A point claimed as converged may be off a bound by this much, relative to max(1, |bound|), in the NLP's
// scaled variables (Ipopt's constraint tolerance is 1e-10, NLopt's 1e-11; the repair absorbs the rest).
constexpr double kClaimedFeasibility = 1e-6;
// NlpSolver::automatic takes SLSQP from a near-optimal start up to this many variables (blend-opt: 12 waypoints).
constexpr int kSlsqpAutomaticVariableLimit = 60;
// Where Ipopt's run under NlpSolver::automatic ends without the method's own answer, SLSQP from the same warm start
// gives a second opinion on NLPs of up to this many variables (blend-opt: about 100 waypoints), where its dense
// subproblems take seconds at most. SLSQP answered 4 of the 5 local optima of blend-opt's seed-10 soak (tolerances
// of 1e-10 to 2e-8 rad, where Ipopt ended 0.03-1.2 % longer than the warm start after hundreds to thousands of
// iterations) and 2 of trapezoid-opt's 6 fallbacks of seed 8 (docs/reliability.md, session 10).
constexpr int kSecondOpinionVariableLimit = 500;

// How far x lies off the NLP's variable and constraint bounds: empty when within kClaimedFeasibility,
// else the worst variable or constraint and by how much.
std::string infeasibility(const SparseNlp& nlp, std::span<const double> x) {
  const auto excess = [](double value, double lower, double upper) {
    if (value < lower) return (lower - value) / std::max(1.0, std::abs(lower));
    if (value > upper) return (value - upper) / std::max(1.0, std::abs(upper));
    return 0.0;
  };
  std::string worst;
  double largest = kClaimedFeasibility;
  const auto consider = [&](const char* kind, std::size_t index, double value, double lower, double upper) {
    if (const double off = excess(value, lower, upper); off > largest || std::isnan(value)) {
      largest = off;
      worst = std::string(kind) + " " + std::to_string(index) + " = " + format_number(value) + " is off its bounds [" +
              format_number(lower) + ", " + format_number(upper) + "]";
    }
  };
  const std::size_t n = x.size(), m = static_cast<std::size_t>(nlp.constraint_count());
  std::vector<double> lower(std::max(n, m)), upper(std::max(n, m)), values(m);
  nlp.variable_bounds(std::span(lower).first(n), std::span(upper).first(n));
  for (std::size_t i = 0; i < n; ++i) consider("variable", i, x[i], lower[i], upper[i]);
  nlp.constraint_bounds(std::span(lower).first(m), std::span(upper).first(m));
  nlp.constraints(x, values);
  for (std::size_t r = 0; r < m; ++r) consider("constraint", r, values[r], lower[r], upper[r]);
  return worst;
}

// One solver run as the driver sees it: the back-end's answer, and why its claim is not believed (empty when
// it is). A run that is not believed counts as not converged; its point is dropped when it cannot be one.
struct GuardedRun {
  NlpRun run;
  std::string distrust;
  std::chrono::steady_clock::time_point started;  ///< when the run began
};

// `solve()`'s run under the driver's guards, for an NLP run that began at `started`.
GuardedRun guarded_run(const SparseNlp& nlp, const SolveOptions& options, std::chrono::steady_clock::time_point started,
                       const std::function<NlpRun()>& solve) {
  GuardedRun guarded;
  guarded.started = started;
  try {
    guarded.run = solve();
  } catch (const std::exception& error) {
    guarded.distrust = std::string("threw: ") + error.what();
    return guarded;
  } catch (...) {
    guarded.distrust = "threw a non-standard exception";
    return guarded;
  }
  NlpRun& run = guarded.run;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  const int variables = nlp.variable_count();
  if (!run.solution.empty() && static_cast<int>(run.solution.size()) != variables) {
    guarded.distrust = "returned " + std::to_string(run.solution.size()) + " values for " + std::to_string(variables) + " variables";
    run.solution.clear();
  }
  for (std::size_t i = 0; i < run.solution.size() && guarded.distrust.empty(); ++i)
    if (!std::isfinite(run.solution[i])) {
      guarded.distrust = "returned a non-finite value (x[" + std::to_string(i) + "] = " + format_number(run.solution[i]) + ")";
      run.solution.clear();
    }
  if (guarded.distrust.empty() && elapsed > options.max_solve_time * (1.0 + kTimeLimitShare) + kTimeLimitSeconds)
    guarded.distrust = "exceeded the time limit (" + format_number(elapsed) + " s > " + format_number(options.max_solve_time) + " s)";
  if (guarded.distrust.empty() && run.converged && !run.solution.empty())
    if (std::string off = infeasibility(nlp, run.solution); !off.empty())
      guarded.distrust = "claimed convergence at an infeasible point: " + off;
  if (!guarded.distrust.empty()) run.converged = false;
  return guarded;
}

GuardedRun run_solver(const NlpBackend& backend, const NlpMethodParts& parts, const std::vector<double>& start,
                      bool warm_start, bool near_optimal_start, const SolveOptions& options) {
  const SparseNlp& nlp = *parts.nlp;
  NlpRunOptions run_options;
  run_options.warm_start = warm_start;
  run_options.near_optimal_start = warm_start && near_optimal_start;
  run_options.adaptive_barrier = parts.adaptive_barrier;
  run_options.unpivoted_kkt_factorization = parts.unpivoted_kkt_factorization;
  run_options.accept_unpivoted_stall = parts.accept_unpivoted_stall;
  run_options.keep_acceptable_stall = parts.keep_acceptable_stall;
  run_options.rerun_with_mumps = parts.rerun_with_mumps;
  run_options.constant_jacobian_regularization = parts.constant_jacobian_regularization;
  run_options.fast_step_computation = parts.fast_step_computation;
  run_options.steep_barrier_decrease = parts.steep_barrier_decrease;
  run_options.bound_multiplier_step_for_constraints = parts.bound_multiplier_step_for_constraints;
  run_options.max_iterations = options.max_iterations;
  run_options.max_solve_time = options.max_solve_time;
  return guarded_run(nlp, options, std::chrono::steady_clock::now(), [&] { return backend.solve(nlp, start, run_options); });
}

MethodOutcome outcome_of(Termination termination, std::string status, CheckedTrajectory&& answer,
                         const NlpStatistics& statistics) {
  MethodOutcome outcome;
  outcome.termination = termination;
  outcome.status = std::move(status);
  outcome.trajectory = std::move(answer.trajectory);
  outcome.check = std::move(answer.check);
  outcome.nlp = statistics;
  return outcome;
}

}  // namespace

std::optional<CheckedTrajectory> checked_trajectory(const Problem& problem, const std::function<Trajectory()>& build,
                                                    std::string& why) {
  try {
    CheckedTrajectory checked{build(), 0.0, std::nullopt};
    checked.check = check_trajectory(checked.trajectory, problem);
    if (why = checked.check->first_failure(problem); !why.empty()) return std::nullopt;
    checked.duration = checked.trajectory.duration();
    return checked;
  } catch (const std::exception& error) {
    why = error.what();
    return std::nullopt;
  }
}

const NlpBackend& nlp_backend(NlpSolver solver, const SparseNlp& nlp, bool near_optimal_start) {
  switch (solver) {
    case NlpSolver::ipopt: return ipopt_backend();
    case NlpSolver::nlopt: return nlopt_backend();
    case NlpSolver::automatic: break;
  }
  return near_optimal_start && nlp.variable_count() <= kSlsqpAutomaticVariableLimit ? nlopt_backend() : ipopt_backend();
}

const NlpBackend& nlp_backend(const SolveOptions& options, const SparseNlp& nlp, bool near_optimal_start) {
  return options.nlp_backend != nullptr ? *options.nlp_backend : nlp_backend(options.nlp_solver, nlp, near_optimal_start);
}

MethodOutcome run_nlp_method(CheckedTrajectory warm, const std::function<NlpMethodParts()>& build_parts,
                             const SolveOptions& options) {
  NlpStatistics statistics;
  statistics.warm_start_duration = warm.duration;
  auto fallback = [&](const std::string& reason) {
    return outcome_of(Termination::fallback, "fallback: " + reason, std::move(warm), statistics);
  };

  NlpMethodParts parts;
  try {
    parts = build_parts();
  } catch (const std::exception& error) {
    return fallback(std::string("the NLP could not be built: ") + error.what());
  }

  const bool near_optimal = options.warm_start && parts.near_optimal_start;
  const std::vector<double>& start = options.warm_start ? parts.warm_variables : parts.cold_variables;
  const NlpBackend* backend = &nlp_backend(options, *parts.nlp, near_optimal);
  // Whatever the solver returned, its repaired point is used when it is feasible and shorter.
  std::string rejected;
  auto checked_point = [&](const NlpRun& run) -> std::optional<CheckedTrajectory> {
    rejected = "no solution";
    if (run.solution.empty()) return std::nullopt;
    try {
      return parts.checked_solution(run.solution, rejected);
    } catch (const std::exception& error) {
      rejected = std::string("its repair threw: ") + error.what();
      return std::nullopt;
    }
  };
  // Why a run's answer is not the method's own (empty when it is), as the fallback's status says it; `rejected`
  // must still be that run's.
  const auto shortfall = [&](const GuardedRun& candidate, const std::optional<CheckedTrajectory>& point,
                             const std::string& solver) -> std::string {
    if (!candidate.run.converged)
      return solver + (candidate.distrust.empty() ? " returned " + candidate.run.status : " " + candidate.distrust);
    if (!point) return solver + " converged, but its solution fails the checks: " + rejected;
    if (point->duration > warm.duration * (1.0 + kDurationRoundingSlack))
      return solver + " converged to a local optimum (" + std::to_string(point->duration) +
             " s) longer than the warm start (" + std::to_string(warm.duration) + " s)";
    return {};
  };
  const auto started = std::chrono::steady_clock::now();
  const auto time_left = [&] {
    SolveOptions remaining = options;
    remaining.max_solve_time -= std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return remaining;
  };
  const bool automatic = options.nlp_backend == nullptr && options.nlp_solver == NlpSolver::automatic;
  GuardedRun guarded = run_solver(*backend, parts, start, options.warm_start, near_optimal, options);
  std::optional<CheckedTrajectory> solved = checked_point(guarded.run);
  // A stall kept as the answer (NlpRunOptions::keep_acceptable_stall) that does not serve the method goes on as the
  // run would have gone without keeping it.
  if (guarded.run.resume_stall && !(solved && parts.stall_serves && parts.stall_serves(*solved))) {
    const std::function<NlpRun()> resume = std::move(guarded.run.resume_stall);
    guarded = guarded_run(*parts.nlp, options, guarded.started, resume);
    solved = checked_point(guarded.run);
  }
  double solve_time_ms = guarded.run.solve_time_ms;
  const bool slsqp_ran = backend == &nlopt_backend();
  // max_solve_time bounds all runs of NlpSolver::automatic together: each gets what the ones before left.
  if (automatic && slsqp_ran && time_left().max_solve_time > 0.0 &&
      !(guarded.run.converged && solved && solved->duration <= warm.duration * (1.0 + kSlsqpAnswerSlack))) {
    backend = &ipopt_backend();  // SLSQP did not deliver the method's own answer
    guarded = run_solver(*backend, parts, start, options.warm_start, near_optimal, time_left());
    solved = checked_point(guarded.run);
    solve_time_ms += guarded.run.solve_time_ms;
  }
  std::string why = shortfall(guarded, solved, backend->name());
  if (!why.empty() && automatic && !slsqp_ran && parts.slsqp_second_opinion &&
      parts.nlp->variable_count() <= kSecondOpinionVariableLimit &&
      time_left().max_solve_time > 0.0) {
    GuardedRun second = run_solver(nlopt_backend(), parts, start, options.warm_start, near_optimal, time_left());
    std::optional<CheckedTrajectory> second_point = checked_point(second.run);
    solve_time_ms += second.run.solve_time_ms;
    if (std::string second_why = shortfall(second, second_point, nlopt_backend().name()); second_why.empty()) {
      backend = &nlopt_backend();
      guarded = std::move(second);
      solved = std::move(second_point);
      why.clear();
    } else {
      why += "; then " + second_why;
      if (!second.run.converged && second_point && second_point->duration < warm.duration) warm = std::move(*second_point);
    }
  }
  const NlpRun& run = guarded.run;
  statistics.solver = backend->name();
  statistics.iterations = run.iterations;
  (options.warm_start ? statistics.warm_iterations : statistics.cold_iterations) = run.iterations;
  (options.warm_start ? statistics.warm_solve_time_ms : statistics.cold_solve_time_ms) = solve_time_ms;
  if (options.measure_cold_start && options.warm_start) {
    const NlpRun cold = run_solver(*backend, parts, parts.cold_variables, false, false, options).run;
    statistics.cold_iterations = cold.iterations;
    statistics.cold_solve_time_ms = cold.solve_time_ms;
  }

  MethodOutcome outcome;
  if (!why.empty()) {
    if (!run.converged && solved && solved->duration < warm.duration) warm = std::move(*solved);
    outcome = fallback(why);
  } else {
    if (warm.duration < solved->duration) solved = std::move(warm);
    outcome = outcome_of(Termination::success, "ok", std::move(*solved), statistics);
  }
  outcome.solver_at_acceptable_level = run.at_acceptable_level;
  return outcome;
}

MethodOutcome solve_from_first_passing_candidate(
    const Problem& problem, std::size_t candidate_count, const std::function<Trajectory(std::size_t candidate)>& trajectory_of,
    const std::function<MethodOutcome(std::size_t candidate, CheckedTrajectory warm, const SolveOptions& options)>& solve_from,
    const SolveOptions& options, std::string why) {
  if (candidate_count == 0) return method_failure("no feasible warm start: " + why);
  const auto started = std::chrono::steady_clock::now();
  std::optional<Trajectory> shortest;
  try {
    shortest = trajectory_of(0);
  } catch (const std::exception& error) {
    why += std::string(error.what()) + "; ";
  }
  if (shortest) {
    const double duration = shortest->duration();
    MethodOutcome outcome = solve_from(0, {std::move(*shortest), duration, std::nullopt}, options);
    if (outcome.check) return outcome;  // the NLP's answer, checked
    std::string rejected;
    if (std::optional<CheckedTrajectory> checked = checked_trajectory(problem, [&] { return outcome.trajectory; }, rejected)) {
      outcome.check = std::move(checked->check);
      return outcome;
    }
    why += rejected + "; ";
  }
  SolveOptions rest = options;
  rest.max_solve_time = std::max(0.0, rest.max_solve_time - std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  for (std::size_t c = 1; c < candidate_count; ++c) {
    std::string rejected;
    if (std::optional<CheckedTrajectory> checked = checked_trajectory(problem, [&] { return trajectory_of(c); }, rejected))
      return solve_from(c, std::move(*checked), rest);
    why += rejected + "; ";
  }
  return method_failure("no feasible warm start: " + why);
}

void add_attempt_cost(NlpStatistics& used, const NlpStatistics& other) {
  used.iterations += other.iterations;
  for (auto [total, part] : {std::pair{&used.warm_iterations, other.warm_iterations},
                             std::pair{&used.cold_iterations, other.cold_iterations}})
    if (part >= 0) *total = std::max(*total, 0) + part;
  for (auto [total, part] : {std::pair{&used.warm_solve_time_ms, other.warm_solve_time_ms},
                             std::pair{&used.cold_solve_time_ms, other.cold_solve_time_ms}})
    if (part >= 0.0) *total = std::max(*total, 0.0) + part;
}

}  // namespace toptraj::detail
