#pragma once
// Private: the table of methods behind toptraj::solve(). Each method lives in src/methods/<name>_method.cpp.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj::detail {

/// What a method hands back to solve(), which then times it and runs the exact check (unless `check` holds it).
struct MethodOutcome {
  Termination termination = Termination::success;
  std::string status = "ok";
  Trajectory trajectory;
  NlpStatistics nlp;
  /// The NLP run behind the result ended at its solver's acceptable level only (NlpRun::at_acceptable_level).
  bool solver_at_acceptable_level = false;
  /// The exact check of `trajectory` for the problem the method received, when the method ran it: solve() then
  /// gates on it instead of checking again.
  std::optional<TrajectoryCheck> check;
};

/// A method receives a valid problem with defaults filled in and repeated waypoints merged.
using MethodFunction = MethodOutcome (*)(const Problem& problem, const SolveOptions& options);

MethodOutcome run_trapezoid_stop(const Problem& problem, const SolveOptions& options);
MethodOutcome run_cubic_stop(const Problem& problem, const SolveOptions& options);
MethodOutcome run_quintic_stop(const Problem& problem, const SolveOptions& options);
MethodOutcome run_cubic_spline(const Problem& problem, const SolveOptions& options);
MethodOutcome run_blend_fixed(const Problem& problem, const SolveOptions& options);
MethodOutcome run_blend(const Problem& problem, const SolveOptions& options);
MethodOutcome run_blend_opt(const Problem& problem, const SolveOptions& options);
MethodOutcome run_trapezoid_opt(const Problem& problem, const SolveOptions& options);
MethodOutcome run_spline_opt(const Problem& problem, const SolveOptions& options);

/// A method's line in the table.
struct MethodEntry {
  MethodInfo info;
  MethodFunction run;
};

/// The method called `name`, or nullptr.
const MethodEntry* find_method(std::string_view name);
/// Names and summaries of every method, in table order.
std::vector<MethodInfo> method_infos();

/// A failed outcome with a reason.
inline MethodOutcome method_failure(std::string why) {
  MethodOutcome outcome;
  outcome.termination = Termination::failure;
  outcome.status = std::move(why);
  return outcome;
}

}  // namespace toptraj::detail
