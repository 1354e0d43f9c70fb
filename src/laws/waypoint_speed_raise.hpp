#pragma once
// Private: trapezoid-opt's closest warm start. From a timing of some waypoint velocities (time_waypoint_velocities()),
// the joints that set a segment's duration (or are capped by it) pass its waypoints faster, as far as the reachable-distance rows of the
// formulation allow at that timing's durations (docs/trapezoid-opt.md, "Reachable distances" and "The raised
// start"), and the result is timed again; a few rounds. Every row still holds at the old durations, so no segment
// of the new timing is longer than the old one's.

#include <Eigen/Core>

#include "laws/waypoint_velocity_timing.hpp"
#include "toptraj/problem.hpp"

namespace toptraj {

/// One round: `velocities` [rad/s] (one row per joint, one column per waypoint, timed by `timing`) with every joint
/// that is tight in a segment beside an interior waypoint (its profile there has no coast, or coasts at the limit:
/// it runs the farthest or the nearest profile, so it sets the segment's duration or is capped by it) moved
/// `fraction` (in (0, 1]) of the way to the largest speed at that waypoint, in the direction of that segment (the
/// longer one where it is tight in both), at which both segments' rows still hold at `timing`'s durations: the
/// nearest reach at most the distance and the velocity change at most a T (the farthest reach only grows with the
/// speed), a margin of 1e-9 of the limit short of either edge. Waypoints in path order, each with its neighbours'
/// latest velocities. O(waypoints x joints).
Eigen::MatrixXd raised_waypoint_velocities(const Problem& problem, const Eigen::MatrixXd& velocities,
                                           const WaypointVelocityTiming& timing, double fraction);

/// Waypoint velocities and their timing.
struct TimedWaypointVelocities {
  Eigen::MatrixXd velocities;     ///< [rad/s] one row per joint, one column per waypoint
  WaypointVelocityTiming timing;  ///< time_waypoint_velocities() of them
};

/// `rounds` rounds of raised_waypoint_velocities() from `start`, each timed again: every segment no longer than in
/// `start` (up to the timing's rounding).
TimedWaypointVelocities repeatedly_raised_waypoint_velocities(const Problem& problem, TimedWaypointVelocities start,
                                                              int rounds, double fraction);

}  // namespace toptraj
