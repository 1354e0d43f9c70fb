// trapezoid-opt: the fastest trajectory through every waypoint exactly, without stopping. Each joint runs a
// bang-coast-bang profile (§3) per segment between free waypoint velocities, all joints sharing the segment's
// duration (§4); the waypoint velocities and durations come from a sparse NLP (src/nlp/trapezoid_nlp.hpp, Ipopt or
// NLopt) warm-started by the closed-form laws. The answer is always re-timed by the closed form from the NLP's
// waypoint velocities (laws/waypoint_velocity_timing.hpp), so it is exact, passes every waypoint and is never
// longer than the warm start (methods/nlp_method.hpp), itself never longer than trapezoid-stop.

#include <algorithm>
#include <chrono>
#include <exception>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "laws/waypoint_speed_raise.hpp"
#include "laws/waypoint_velocity_timing.hpp"
#include "methods/method_registry.hpp"
#include "methods/nlp_method.hpp"
#include "methods/waypoints_within_tolerance.hpp"
#include "nlp/trapezoid_nlp.hpp"
#include "toptraj/cubic_spline.hpp"

namespace toptraj::detail {
namespace {

// The clamped spline's knot velocities are tried at these fractions, each waypoint's vector then scaled into
// the limits; the stop timing is tried as well.
constexpr double kSplineVelocityFractions[] = {1.0, 0.7, 0.45, 0.25};

// The raised start (laws/waypoint_speed_raise.hpp): rounds from the shortest other candidate, each moving the joints
// that are tight in a segment half-way to their largest speed. Measured on the benchmark walks (docs/trapezoid-opt.md,
// "The raised start"): all the way to it, the rows end on their edges and Ipopt needs more iterations, not fewer.
constexpr int kRaiseRounds = 4;
constexpr double kRaiseFraction = 0.5;

// An NLP answer within this fraction of the raised start has not left it (the rounds ended at, or next to, a local
// optimum of the NLP, or the run fell back to it): the shortest other candidate's start may reach a shorter one
// (problems/random/random-0090: 4.1348 s from the raised start, 3.7929 s from the spline candidate's).
constexpr double kStuckAtStart = 1e-6;

// A monotone run that converges only after more iterations than this has left its warm start's neighbourhood
// (the bundled problems' median is 28, their 99th percentile 55): its optimum is one of several it could reach,
// so the adaptive update is tried as well and the shorter answer kept (docs/trapezoid-opt.md).
constexpr int kWanderingIterations = 100;

struct TimedVelocities {
  Eigen::MatrixXd velocities;
  WaypointVelocityTiming timing;
  bool raised = false;  // the raised start, not one of the other closed forms
};

// `velocities` times `fraction`, each interior waypoint's vector scaled down until every joint is within its limit.
Eigen::MatrixXd scaled_into_limits(const Problem& problem, const Eigen::MatrixXd& velocities, double fraction) {
  Eigen::MatrixXd scaled = velocities;
  for (int k = 1; k + 1 < problem.waypoint_count(); ++k) {
    const double ratio = velocities.col(k).cwiseAbs().cwiseQuotient(problem.limits.velocity).maxCoeff();
    scaled.col(k) *= ratio > 1.0 ? fraction / ratio : fraction;
  }
  return scaled;
}

// The closed-form candidates, shortest first: the stop timing (every waypoint velocity 0: trapezoid-stop's
// velocities, each segment time- instead of phase-synchronized, so never longer), the clamped cubic spline's
// knot velocities (the spline timed by the stop durations), scaled into the limits at several fractions, and the
// raised start from the shortest of those (never longer than it). The first that builds and passes the exact check
// is the warm start. `reasons` collects why candidates could not be timed.
std::vector<TimedVelocities> warm_start_candidates(const Problem& problem, std::string& reasons) {
  std::vector<TimedVelocities> candidates;
  auto add = [&](const char* name, Eigen::MatrixXd velocities) {
    try {
      WaypointVelocityTiming timing = time_waypoint_velocities(problem, velocities);
      candidates.push_back({std::move(velocities), std::move(timing)});
    } catch (const std::exception& error) {
      reasons += std::string(name) + ": " + error.what() + "; ";
    }
  };
  add("stop timing", stop_waypoint_velocities(problem));
  if (problem.waypoint_count() > 2 && !candidates.empty()) {
    try {
      const Eigen::MatrixXd spline = cubic_spline_waypoint_velocities(
          problem.waypoints, candidates.front().timing.segment_durations, problem.start_velocity, problem.end_velocity);
      for (double fraction : kSplineVelocityFractions) add("spline velocities", scaled_into_limits(problem, spline, fraction));
    } catch (const std::exception& error) {
      reasons += std::string("spline velocities: ") + error.what() + "; ";
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.timing.duration < b.timing.duration; });
  if (problem.waypoint_count() > 2 && !candidates.empty()) {
    try {
      TimedWaypointVelocities raised = repeatedly_raised_waypoint_velocities(
          problem, {candidates.front().velocities, candidates.front().timing}, kRaiseRounds, kRaiseFraction);
      if (raised.timing.duration < candidates.front().timing.duration)
        candidates.insert(candidates.begin(), {std::move(raised.velocities), std::move(raised.timing), true});
    } catch (const std::exception& error) {
      reasons += std::string("raised start: ") + error.what() + "; ";
    }
  }
  return candidates;
}

// trapezoid-opt from the warm start `start` (its trajectory `warm`): the monotone run, and the adaptive one where
// that ended in a fallback or wandered. `warm` may still be unchecked (no check): then the answer is `warm`'s
// trajectory exactly when the returned outcome has no check either.
MethodOutcome solve_from(const Problem& problem, const TimedVelocities& start, const CheckedTrajectory& warm,
                         const SolveOptions& options) {
  auto attempt = [&](bool adaptive_barrier, const SolveOptions& run_options) {
    return run_nlp_method(warm, [&] {
      auto nlp = std::make_unique<TrapezoidNlp>(problem);
      NlpMethodParts parts;
      parts.warm_variables = nlp->variables_from_timing(start.velocities, start.timing);
      parts.cold_variables = nlp->cold_start();
      parts.adaptive_barrier = adaptive_barrier;
      // SuiteSparse's factorization: 3.6x to 5.7x faster than MUMPS on the benchmark walks. Its rounding led the
      // monotone run on both short-next-to-long problems to another optimum, 2.5 % longer, after 133 iterations;
      // the retry of a run that wandered (kWanderingIterations) finds MUMPS' one (docs/trapezoid-opt.md).
      parts.unpivoted_kkt_factorization = true;
      // Ipopt takes its search directions without the KKT residuals: 13 % of the instructions of a 1,000-waypoint
      // walk, the same iterations on every walk and answers within 1e-9 on the bundled sets and 324 generated
      // problems (docs/performance.md, "Session 11").
      parts.fast_step_computation = true;
      // From the raised start the barrier goes from 1e-6 to its floor by way of 1.6e-11 instead of 1e-9, and the
      // constraint multipliers take the bound multipliers' step: walks' iterations 125 -> 120, 167 -> 149, 212 -> 173
      // at 10 / 100 / 1,000 waypoints (seeds 1-7), bundled sets 8,880 -> 7,608, no answer longer than 1e-9; either
      // alone sent bundled problems to longer answers (docs/performance.md, "Session 13").
      parts.steep_barrier_decrease = true;
      parts.bound_multiplier_step_for_constraints = true;
      parts.checked_solution = [&problem, &formulation = *nlp](std::span<const double> x, std::string& rejected) {
        // The closed form re-times the solver's waypoint velocities: each segment as short as they allow.
        return checked_trajectory(problem, [&] {
          return waypoint_velocity_trajectory(problem, time_waypoint_velocities(problem, formulation.waypoint_velocities(x)));
        }, rejected);
      };
      parts.nlp = std::move(nlp);
      return parts;
    }, run_options);
  };
  const auto started = std::chrono::steady_clock::now();
  MethodOutcome first = attempt(false, options);
  const bool wandered = first.nlp.iterations > kWanderingIterations;
  if (first.termination != Termination::fallback && !wandered) return first;
  // The NLP is not convex: when the monotone barrier update ends in a fallback (most often a local optimum
  // longer than the warm start) or needed many iterations to converge, the adaptive update may find another,
  // shorter optimum (docs/trapezoid-opt.md).
  SolveOptions second_options = options;
  second_options.max_solve_time -= std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (second_options.max_solve_time <= 0.0) return first;
  MethodOutcome second = attempt(true, second_options);
  MethodOutcome& used = second.termination == Termination::success &&
                                second.trajectory.duration() <= first.trajectory.duration()
                            ? second
                            : first;
  add_attempt_cost(used.nlp, (&used == &second ? first : second).nlp);
  return std::move(used);
}

// trapezoid-opt from candidate `c` (its trajectory `warm`). Where that is the raised start and the answer has not left
// it (kStuckAtStart), also from the next candidate that passes the exact check, the shortest of the others, within
// the time left; the shorter answer is returned and both runs are counted.
MethodOutcome solve_from_raised_with_guard(const Problem& problem, const std::vector<TimedVelocities>& candidates,
                                           std::size_t c, CheckedTrajectory warm, const SolveOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const double start_duration = warm.duration;
  MethodOutcome first = solve_from(problem, candidates[c], warm, options);
  if (!candidates[c].raised || first.termination == Termination::failure ||
      first.trajectory.duration() < start_duration * (1.0 - kStuckAtStart))
    return first;
  SolveOptions guard_options = options;
  guard_options.max_solve_time -= std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (guard_options.max_solve_time <= 0.0) return first;
  for (std::size_t other = c + 1; other < candidates.size(); ++other) {
    std::string rejected;
    std::optional<CheckedTrajectory> other_warm = checked_trajectory(
        problem, [&] { return waypoint_velocity_trajectory(problem, candidates[other].timing); }, rejected);
    if (!other_warm) continue;
    MethodOutcome second = solve_from(problem, candidates[other], *other_warm, guard_options);
    MethodOutcome& used = second.termination == Termination::success &&
                                  second.trajectory.duration() < first.trajectory.duration()
                              ? second
                              : first;
    add_attempt_cost(used.nlp, (&used == &second ? first : second).nlp);
    return std::move(used);
  }
  return first;
}

// trapezoid-opt on a problem whose every waypoint is passed exactly, from the first warm-start candidate that passes
// the exact check, the shortest tried without it (solve_from_first_passing_candidate(): at 1,000 waypoints the
// check costs 9 % of the solve).
MethodOutcome time_through_every_waypoint(const Problem& problem, const SolveOptions& options) {
  std::string why;
  const std::vector<TimedVelocities> candidates = warm_start_candidates(problem, why);
  return solve_from_first_passing_candidate(
      problem, candidates.size(), [&](std::size_t c) { return waypoint_velocity_trajectory(problem, candidates[c].timing); },
      [&](std::size_t c, CheckedTrajectory warm, const SolveOptions& run_options) {
        return solve_from_raised_with_guard(problem, candidates, c, std::move(warm), run_options);
      },
      options, why);
}

}  // namespace

MethodOutcome run_trapezoid_opt(const Problem& problem, const SolveOptions& options) {
  // Waypoints that the tolerance already covers get no segment of their own (methods/waypoints_within_tolerance.hpp).
  return without_covered_waypoints(problem, options, time_through_every_waypoint);
}

}  // namespace toptraj::detail
