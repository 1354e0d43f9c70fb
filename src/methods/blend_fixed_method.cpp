#include "methods/method_registry.hpp"
#include "toptraj/fixed_time_blend.hpp"

namespace toptraj::detail {

/// blend-fixed: the notes' fixed-time blend law (§2.4, law 3a); see fixed_time_blend.hpp.
MethodOutcome run_blend_fixed(const Problem& problem, const SolveOptions& options) {
  FixedTimeBlendResult law = fixed_time_blend(problem, options.blend_fixed_half_time);
  if (!law.status) return method_failure(law.status.message());
  MethodOutcome outcome;
  outcome.trajectory = std::move(law.trajectory);
  if (law.stopped_everywhere) {
    outcome.termination = Termination::fallback;
    outcome.status = "fallback: the corners could not all be passed (" + law.passing_failure +
                     "), so the trajectory stops at every waypoint";
  }
  return outcome;
}

}  // namespace toptraj::detail
