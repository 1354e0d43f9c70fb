#pragma once
// Private: near-repeated interior waypoints that the tolerance already covers. trapezoid-opt and spline-opt pass
// their waypoints exactly, and where two are a tiny distance apart their NLPs degenerate: every row of the segment
// between them is active as its duration and velocity change tend to 0 together, Ipopt's multipliers grow without
// bound, and it runs into its iteration or time limit (docs/trapezoid-opt.md, "Near-repeated waypoints"). A waypoint that
// close to the last kept one, and within the problem's tolerance of it, needs no segment of its own: a trajectory
// through the kept one passes it within the tolerance, which is all the problem asks.

#include <vector>

#include "methods/method_registry.hpp"
#include "toptraj/problem.hpp"

namespace toptraj::detail {

/// A waypoint is near-repeated when it is at most this far (Euclidean, relative to the position scale
/// max(1, |q|)) from the last kept one. Measured on 6 random problems with a waypoint repeated at a distance d in
/// a random direction: from d = 1e-4 down, Ipopt's iterations grow from tens to thousands.
constexpr double kNearRepeatedDistance = 1e-5;
/// Share of the exact check's deviation slack (CheckTolerances::deviation, 1e-9 rad) added to the tolerance: a
/// waypoint this close is covered even at tolerance 0; the rest of the slack is left to rounding.
constexpr double kCoveredSlackShare = 0.5;

/// The problem without its covered near-repeated waypoints.
struct ThinnedWaypoints {
  Problem thinned;         ///< the problem without the covered waypoints
  std::vector<int> kept;   ///< per waypoint of the problem: the waypoint of `thinned` that is it or covers it

  bool any() const { return thinned.waypoint_count() < static_cast<int>(kept.size()); }
  /// Waypoint times for the problem from those of `thinned`: a covered waypoint is passed when its cover is.
  std::vector<double> waypoint_times(const std::vector<double>& thinned_times) const;
};

/// Drops every interior waypoint of `problem` (defaults filled in) that is near-repeated and within the tolerance
/// (plus kCoveredSlackShare of the check's slack) of the last kept waypoint.
ThinnedWaypoints drop_covered_waypoints(const Problem& problem);

/// A method that passes every waypoint exactly.
using WaypointMethod = MethodOutcome (*)(const Problem&, const SolveOptions&);
/// `method` on the problem without its covered waypoints, its waypoint times given back for every waypoint of the
/// problem; `method` on the problem itself when none is covered. The answer is checked by solve(), against `problem`.
MethodOutcome without_covered_waypoints(const Problem& problem, const SolveOptions& options, WaypointMethod method);

}  // namespace toptraj::detail
