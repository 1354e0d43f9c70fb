// blend-opt: the fastest member of the blended family, by a sparse NLP (src/nlp/blend_nlp.hpp) solved with
// Ipopt or NLopt, warm-started by the closed-form laws. Whatever the solver does, the answer is a family
// member that passes the exact check and is never longer than the warm start (methods/nlp_method.hpp).

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "methods/method_registry.hpp"
#include "methods/nlp_method.hpp"
#include "nlp/blend_nlp.hpp"
#include "nlp/variable_scaled_nlp.hpp"
#include "toptraj/parabolic_blend.hpp"

namespace toptraj::detail {
namespace {

// The forward-backward plan is a warm start only when at least this share of its segments coast at their
// speed limit: then those corners sit at their own optimum and the plan is within about 1e-4 of the NLP's
// (7-joint walks). Where segments do not coast it can lie in a worse basin than law 3(b)'s plans
// (problems/random/random-0064.json: 5 of 40 coast, the NLP from it ends 5e-4 longer).
constexpr double kNearOptimalCoastingShare = 0.9;

// Corners whose shortest blend at their fastest speed lasts less than the first threshold (in the NLP's time
// unit) are passed at one speed by that blend in a first run (CornerKind::short_blend): there the full corner
// rows are differences of nearly equal terms, and Ipopt ended in Restoration_Failed or ran to its limits. The
// restriction costs up to a few percent, so a converged first run is refined with the next thresholds, each from
// the best answer so far and within kRefinementIterations (docs/blend-opt.md, "Short blends"; measured on soak
// problems: 1e-3 alone converges on all, 1e-5 and 0 alone on few, the stages find the shortest of them).
constexpr double kShortBlendStages[] = {1e-3, 1e-5, 0.0};
constexpr int kRefinementIterations = 300;

// A family member turned into a checked trajectory.
struct CheckedPlan {
  BlendedPlan plan;
  CheckedTrajectory checked;
  bool near_optimal = false;  // the forward-backward plan: the solver may start as from near the optimum
};

// Share of the plan's segments that reach their line's speed limit and coast there.
double coasting_share(const Problem& problem, const BlendedPlan& plan) {
  const std::vector<SegmentLine> lines = segment_lines(problem, plan);
  const int segment_count = static_cast<int>(lines.size());
  int coasting = 0;
  for (int i = 0; i < segment_count; ++i) {
    const double entry = segment_entry_speed(plan, i), exit = segment_exit_speed(plan, i);
    const SegmentProfile& profile = plan.segments[i];
    double room = lines[i].length;
    if (i > 0) room -= plan.corners[i - 1].exit_speed * plan.corners[i - 1].duration / 2.0;
    if (i + 1 < segment_count) room -= plan.corners[i].entry_speed * plan.corners[i].duration / 2.0;
    const double ramps = (2.0 * profile.peak_speed * profile.peak_speed - entry * entry - exit * exit) / (2.0 * profile.ramp_acceleration);
    if (profile.peak_speed >= lines[i].speed_limit * (1.0 - 1e-12) && room > ramps) ++coasting;
  }
  return static_cast<double>(coasting) / std::max(1, segment_count);
}

// The plan's trajectory when the plan is consistent and the trajectory passes the exact check, else why not.
std::optional<CheckedPlan> check_plan(const Problem& problem, const BlendedPlan& plan, std::string& why) {
  std::optional<CheckedTrajectory> checked = checked_trajectory(problem, [&] {
    if (std::string inconsistent = plan_inconsistency(problem, plan); !inconsistent.empty())
      throw std::invalid_argument(inconsistent);
    return build_trajectory(problem, plan);
  }, why);
  if (!checked) return std::nullopt;
  return CheckedPlan{plan, std::move(*checked), false};
}

// A closed-form plan of the family with its plan_duration; `near_optimal`: the forward-backward plan.
struct WarmStartCandidate {
  double duration;
  BlendedPlan plan;
  bool near_optimal;
};

// The closed-form plans of the family that are consistent, shortest first (by plan_duration): law 3(b) with
// constant segment speeds (the method `blend`), law 3(b) with ramped segments (usually much shorter), the
// forward-backward plan where most of its segments coast (kNearOptimalCoastingShare), and the
// stop-at-every-corner plan. `reasons` collects why the others were left out.
std::vector<WarmStartCandidate> warm_start_candidates(const Problem& problem, std::string& reasons) {
  std::vector<WarmStartCandidate> candidates;
  auto add = [&](const char* name, auto&& make, bool near_optimal = false) {
    try {
      BlendedPlan plan = make();
      if (std::string rejected = plan_inconsistency(problem, plan); !rejected.empty()) reasons += rejected + "; ";
      else if (!near_optimal || coasting_share(problem, plan) >= kNearOptimalCoastingShare)
        candidates.push_back({plan_duration(problem, plan), std::move(plan), near_optimal});
    } catch (const std::exception& error) {
      reasons += std::string(name) + ": " + error.what() + "; ";
    }
  };
  add("stop plan", [&] { return stop_at_every_corner_plan(problem); });
  add("blend law, constant speeds", [&] { return parabolic_blend_plan(problem, SegmentSpeeds::constant); });
  add("blend law, ramped segments", [&] { return parabolic_blend_plan(problem, SegmentSpeeds::ramped); });
  add("blend law, forward-backward", [&] { return parabolic_blend_plan(problem, SegmentSpeeds::forward_backward); }, true);
  std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.duration < b.duration; });
  return candidates;
}

// The last of the checked plans whose trajectory lasts `duration` (an outcome's answer is one of them), or null.
const CheckedPlan* plan_of(const std::vector<CheckedPlan>& plans, double duration) {
  for (auto plan = plans.rbegin(); plan != plans.rend(); ++plan)
    if (plan->checked.duration == duration) return &*plan;
  return nullptr;
}

// Of two attempts at the same problem, the one with the shorter answer (on a tie the converged one), carrying
// the other's cost too.
MethodOutcome shorter_outcome(MethodOutcome first, MethodOutcome second) {
  const bool second_better = second.trajectory.duration() < first.trajectory.duration() ||
                             (second.trajectory.duration() == first.trajectory.duration() &&
                              second.termination == Termination::success && first.termination != Termination::success);
  MethodOutcome& used = second_better ? second : first;
  add_attempt_cost(used.nlp, (second_better ? first : second).nlp);
  return std::move(used);
}

// blend-opt from the warm start `warm`, whose trajectory may still be unchecked (no check): then the answer is that
// trajectory exactly when the returned outcome has no check either.
MethodOutcome solve_from(const Problem& problem, const CheckedPlan& warm, const SolveOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  auto remaining_options = [&] {
    SolveOptions remaining = options;
    remaining.max_solve_time -= std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return remaining;
  };

  bool rescaled = false;    // whether the last attempt's solver saw rescaled variables
  int restricted_parts = 0;  // the last attempt's CornerKind::short_blend corners and coasting segments
  // One solver run from `start`, a checked family member; `answers` receives the plans of its checked points (a
  // run can check several: the points of a retry and of a second opinion too).
  auto attempt = [&](const CheckedPlan& start, bool rescale, double short_blend_duration, const SolveOptions& run_options,
                     std::vector<CheckedPlan>* answers = nullptr, const std::vector<char>& coasting = {}) {
    return run_nlp_method(start.checked, [&] {
      auto blend = std::make_unique<BlendNlp>(problem, start.plan, short_blend_duration, coasting);
      const BlendNlp& formulation = *blend;
      restricted_parts = formulation.short_blend_count() + formulation.coasting_segment_count();
      NlpMethodParts parts;
      parts.warm_variables = formulation.variables_from_plan(start.plan);
      parts.cold_variables = formulation.cold_start();
      parts.near_optimal_start = start.near_optimal;
      // Measured on the bundled sets: the same durations as with MUMPS (docs/performance.md).
      parts.unpivoted_kkt_factorization = true;
      // Corners at tolerances far below the segment lengths have variables orders of magnitude below the
      // others; the solver then sees them rescaled to about 1 (blend_nlp.hpp, variable_scales()). Elsewhere
      // every scale is 1 and the solver gets the formulation itself.
      std::vector<double> scales = formulation.variable_scales();
      const VariableScaledNlp* scaled_nlp = nullptr;
      rescaled = rescale && std::any_of(scales.begin(), scales.end(), [](double scale) { return scale != 1.0; });
      if (rescaled) {
        auto scaled = std::make_unique<VariableScaledNlp>(std::move(blend), std::move(scales));
        parts.warm_variables = scaled->scaled(parts.warm_variables);
        parts.cold_variables = scaled->scaled(parts.cold_variables);
        scaled_nlp = scaled.get();
        parts.nlp = std::move(scaled);
      } else {
        parts.nlp = std::move(blend);
      }
      parts.checked_solution = [&problem, &formulation, scaled_nlp, answers](std::span<const double> y, std::string& rejected) {
        const std::vector<double> x = scaled_nlp ? scaled_nlp->unscaled(y) : std::vector<double>(y.begin(), y.end());
        BlendedPlan plan;
        std::optional<CheckedTrajectory> checked;
        if (rejected = formulation.repaired_plan(x, plan); rejected.empty())
          if (std::optional<CheckedPlan> repaired = check_plan(problem, plan, rejected)) {
            checked = repaired->checked;
            if (answers) answers->push_back(std::move(*repaired));
          }
        return checked;
      };
      return parts;
    }, run_options);
  };
  // Short blend corners and coasting segments first (kShortBlendStages); when that run falls back, the full
  // formulation as well.
  std::vector<CheckedPlan> answers;
  MethodOutcome best = attempt(warm, true, kShortBlendStages[0], options, &answers);
  if (restricted_parts > 0 && best.termination == Termination::success) {
    // Refinements, each from the best answer so far, with fewer corners and segments restricted.
    for (std::size_t stage = 1; stage < std::size(kShortBlendStages); ++stage) {
      const CheckedPlan* current = plan_of(answers, best.trajectory.duration());
      if (!current) break;
      SolveOptions refine = remaining_options();
      if (refine.max_solve_time <= 0.0) break;
      refine.max_iterations = std::min(refine.max_iterations, kRefinementIterations);
      const CheckedPlan start = *current;
      std::vector<CheckedPlan> refined;
      MethodOutcome next = attempt(start, true, kShortBlendStages[stage], refine, &refined);
      // Only a converged refinement replaces the answer (a shorter last iterate of one that did not converge
      // would turn a converged answer into a fallback).
      if (next.termination != Termination::success || !(next.trajectory.duration() < best.trajectory.duration())) {
        add_attempt_cost(best.nlp, next.nlp);
        continue;
      }
      add_attempt_cost(next.nlp, best.nlp);
      next.nlp.warm_start_duration = best.nlp.warm_start_duration;  // the method's warm start, not this run's
      best = std::move(next);
      answers = std::move(refined);
    }
    return best;
  }
  // The checked plans of the full formulation's points (and `answers`, the first run's): the fallback's answer may be one.
  std::vector<CheckedPlan> full_answers, unscaled_answers;
  if (restricted_parts > 0) {
    const SolveOptions rest = remaining_options();
    if (rest.max_solve_time <= 0.0) return best;
    best = shorter_outcome(std::move(best), attempt(warm, true, 0.0, rest, &full_answers));
  }
  if (best.termination == Termination::fallback && rescaled) {
    // A rescaled run that falls back is repeated without the rescaling, whose iterates end elsewhere: its last
    // point was sometimes the shorter fallback (docs/blend-opt.md). The shorter answer is returned.
    const SolveOptions rest = remaining_options();
    if (rest.max_solve_time <= 0.0) return best;
    best = shorter_outcome(std::move(best), attempt(warm, false, 0.0, rest, &unscaled_answers));
  }
  if (best.termination != Termination::fallback) return best;
  // A segment far shorter than its speeds' scale has a length row whose rounding exceeds the constraint tolerance,
  // which no run can meet: when the fallback's answer is the repaired last point of a run or the warm start, the NLP
  // runs again from it with the segments whose rows it cannot resolve coasting (docs/blend-opt.md, "Unresolvable
  // length rows").
  const CheckedPlan* last = nullptr;
  for (const std::vector<CheckedPlan>* candidates : {&answers, &full_answers, &unscaled_answers})
    if (const CheckedPlan* plan = plan_of(*candidates, best.trajectory.duration())) last = plan;
  if (!last && warm.checked.duration == best.trajectory.duration()) last = &warm;
  if (!last) return best;
  const BlendNlp at_last(problem, last->plan);
  const std::vector<char> unresolved = at_last.segments_unresolved_at(at_last.variables_from_plan(last->plan));
  if (std::find(unresolved.begin(), unresolved.end(), 1) == unresolved.end()) return best;
  const SolveOptions rest = remaining_options();
  if (rest.max_solve_time <= 0.0) return best;
  MethodOutcome continued = attempt(*last, true, 0.0, rest, nullptr, unresolved);
  // From the checked answer it starts at, a converged run returns that answer or a shorter one (nlp_method.hpp).
  if (continued.termination != Termination::success) return shorter_outcome(std::move(best), std::move(continued));
  add_attempt_cost(continued.nlp, best.nlp);
  continued.nlp.warm_start_duration = best.nlp.warm_start_duration;
  return continued;
}

}  // namespace

// From the first warm-start candidate that passes the exact check, the shortest tried without it
// (solve_from_first_passing_candidate(): at 10 waypoints the check is 6 % of a solve). The candidates are
// consistent plans already (warm_start_candidates()).
MethodOutcome run_blend_opt(const Problem& problem, const SolveOptions& options) {
  std::string why;
  const std::vector<WarmStartCandidate> candidates = warm_start_candidates(problem, why);
  return solve_from_first_passing_candidate(
      problem, candidates.size(), [&](std::size_t c) { return build_trajectory(problem, candidates[c].plan); },
      [&](std::size_t c, CheckedTrajectory warm, const SolveOptions& run_options) {
        return solve_from(problem, {candidates[c].plan, std::move(warm), candidates[c].near_optimal}, run_options);
      },
      options, why);
}

}  // namespace toptraj::detail
