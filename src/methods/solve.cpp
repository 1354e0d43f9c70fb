#include "toptraj/solve.hpp"

#include <chrono>
#include <exception>

#include "methods/memory_estimate.hpp"
#include "methods/method_registry.hpp"

namespace toptraj {

std::span<const MethodInfo> available_methods() {
  static const std::vector<MethodInfo> infos = detail::method_infos();
  return infos;
}

namespace {

// "; methods that can: a, b" from the registry.
std::string jerk_capable_methods() {
  std::string names;
  for (const MethodInfo& info : available_methods())
    if (info.meets_jerk_limits) names += (names.empty() ? "" : ", ") + std::string(info.name);
  return names.empty() ? std::string() : "; methods that can: " + names;
}

}  // namespace

bool is_known_method(std::string_view name) { return detail::find_method(name) != nullptr; }

std::string_view nlp_solver_name(NlpSolver solver) {
  switch (solver) {
    case NlpSolver::automatic: return "auto";
    case NlpSolver::ipopt: return "ipopt";
    case NlpSolver::nlopt: return "nlopt";
  }
  return "unknown";
}

std::optional<NlpSolver> nlp_solver_named(std::string_view name) {
  for (NlpSolver solver : {NlpSolver::automatic, NlpSolver::ipopt, NlpSolver::nlopt})
    if (nlp_solver_name(solver) == name) return solver;
  return std::nullopt;
}

SolveResult solve(const Problem& problem, std::string_view method, const SolveOptions& options) {
  SolveResult result;
  result.method = std::string(method);
  const detail::MethodEntry* entry = detail::find_method(method);
  if (entry == nullptr) {
    result.status = "unknown method '" + std::string(method) + "'";
    return result;
  }
  if (const Status valid = problem.validate(); !valid) {
    result.status = "invalid problem: " + valid.message();
    return result;
  }
  if (problem.limits.has_jerk() && !entry->info.meets_jerk_limits) {
    result.status = result.method + ": cannot meet a jerk limit (limits.jerk): its trajectories step in acceleration" +
                    jerk_capable_methods();
    return result;
  }
  // Refused before anything is allocated for it, rather than killed by the system half-way.
  if (std::string refusal = detail::memory_refusal(method, problem.joint_count(), problem.waypoint_count(),
                                                   options.memory_limit_bytes);
      !refusal.empty()) {
    result.status = std::move(refusal);
    return result;
  }
  Problem prepared = problem.with_defaults();
  merge_repeated_waypoints(prepared);
  zero_subnormal_boundary_velocities(prepared);
  if (prepared.waypoint_count() < 2) {
    result.status = "invalid problem: waypoints: all waypoints are identical, there is nothing to time";
    return result;
  }

  detail::MethodOutcome outcome;
  const auto started = std::chrono::steady_clock::now();
  try {
    outcome = entry->run(prepared, options);
  } catch (const std::exception& error) {
    outcome = detail::method_failure(std::string("internal error: ") + error.what());
  }
  result.solve_time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  result.termination = outcome.termination;
  result.status = outcome.status;
  result.nlp = outcome.nlp;
  result.trajectory = std::move(outcome.trajectory);
  if (result.termination == Termination::failure) return result;

  // The last line of defence: nothing leaves solve() without passing the exact check (the method's own check of
  // this trajectory for `prepared` when it ran one).
  result.check = outcome.check ? std::move(*outcome.check) : check_trajectory(result.trajectory, prepared);
  if (const std::string failure = result.check.first_failure(prepared); !failure.empty()) {
    result.termination = Termination::failure;
    result.status = "rejected by the exact check: " + failure;
  }
  return result;
}

}  // namespace toptraj
