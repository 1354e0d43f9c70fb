#include "laws/waypoint_speed_raise.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "laws/reachable_distance.hpp"

namespace toptraj {
namespace {

// One joint in one segment of fixed duration, seen in the direction of the speed being raised at one of its ends:
// `distance` is the segment's displacement in that direction (either sign), `known` the velocity at its other end.
struct SegmentEnd {
  double max_velocity = 1.0;      // [rad/s]
  double max_acceleration = 1.0;  // [rad/s^2]
  double distance = 0.0;          // [rad]
  double duration = 0.0;          // [s]
  double known = 0.0;             // [rad/s]
};

// The nearest distance the joint can cover in the duration between `known` and `speed` (it brakes from both ends
// towards a dip of (known + speed - a T) / 2, coasting at -vmax where the dip would pass it). Nondecreasing in
// `speed` where |speed - known| <= a T.
double nearest_reach_at(const SegmentEnd& s, double speed) {
  return nearest_reach(s.known, speed, s.duration, s.max_acceleration, s.max_velocity).value;
}

// A raise stops this fraction of the velocity limit short of a row's edge (the nearest reach equal to the distance,
// or a velocity change of a T): there the duration is the end of a blocked interval (§3), and rounding in the timing
// could put it inside and skip to the interval's far end.
constexpr double kRowMargin = 1e-9;

// A coast shorter than this fraction of the segment is none: the closed form of a profile of prescribed duration
// leaves a coast of about 1e-8 of it where there is none (a square root of a difference that rounding keeps from 0).
constexpr double kNoCoast = 1e-6;

// A profile with no coast to speak of, or coasting at the limit: the joint runs the farthest or the nearest profile
// of its segment (one of its rows is active), so a faster waypoint can shorten the segment or is capped by it.
bool is_tight(const BangCoastBangProfile& profile, double max_velocity) {
  return profile.phase_durations[1] <= kNoCoast * profile.duration() ||
         std::abs(profile.coast_velocity()) >= max_velocity * (1.0 - kRowMargin);
}

// The largest speed >= `speed` (whose rows hold) at which the rows still hold: at most vmax and, kRowMargin short of
// the edges, known + a T and the nearest reach at the distance (in closed form on whichever piece of nearest_reach_at()
// it crosses on).
double largest_speed_from(const SegmentEnd& s, double speed) {
  const double a = s.max_acceleration, T = s.duration, vmax = s.max_velocity, known = s.known, d = s.distance;
  const double margin = kRowMargin * vmax;
  const double highest = std::min(vmax, known + a * T - margin);
  if (!(highest > speed)) return speed;
  if (nearest_reach_at(s, highest + margin) <= d) return highest;
  if (!(nearest_reach_at(s, speed + margin) <= d)) return speed;  // at the edge already: no room
  const double dip_at_limit = a * T - known - 2.0 * vmax;  // below this speed the dip coasts at -vmax
  double crossing = 0.0;
  if (dip_at_limit > speed && (dip_at_limit >= highest || nearest_reach_at(s, dip_at_limit) >= d))
    crossing = -vmax + std::sqrt(std::max(0.0, 2.0 * a * (d + vmax * T) - (vmax + known) * (vmax + known)));
  else  // (x - known)^2 / (4a) + (x - known) T / 2 + known T - a T^2 / 4 = d, the root with x - known >= -a T
    crossing = known - a * T + std::sqrt(std::max(0.0, 2.0 * a * a * T * T - 4.0 * a * known * T + 4.0 * a * d));
  return std::clamp(crossing - margin, speed, highest);
}

double sign_of(double value) { return value > 0.0 ? 1.0 : (value < 0.0 ? -1.0 : 0.0); }

}  // namespace

Eigen::MatrixXd raised_waypoint_velocities(const Problem& problem, const Eigen::MatrixXd& velocities,
                                           const WaypointVelocityTiming& timing, double fraction) {
  const int joints = problem.joint_count(), segments = problem.segment_count();
  Eigen::MatrixXd raised = velocities;
  for (int j = 0; j < joints; ++j) {
    const double vmax = problem.limits.velocity(j), amax = problem.limits.acceleration(j);
    for (int k = 1; k < segments; ++k) {
      const bool sets_before = is_tight(timing.profile(k - 1, j, joints), vmax);
      const bool sets_after = is_tight(timing.profile(k, j, joints), vmax);
      if (!sets_before && !sets_after) continue;
      const double before = problem.waypoints(j, k) - problem.waypoints(j, k - 1);
      const double after = problem.waypoints(j, k + 1) - problem.waypoints(j, k);
      const bool along_before = sets_before && (!sets_after || std::abs(before) >= std::abs(after));
      const double direction = sign_of(along_before ? before : after);
      if (direction == 0.0) continue;
      const double speed = std::clamp(direction * raised(j, k), -vmax, vmax);
      const double largest =
          std::min(largest_speed_from({vmax, amax, direction * before, timing.segment_durations[k - 1], direction * raised(j, k - 1)}, speed),
                   largest_speed_from({vmax, amax, direction * after, timing.segment_durations[k], direction * raised(j, k + 1)}, speed));
      raised(j, k) = direction * (speed + fraction * (largest - speed));
    }
  }
  return raised;
}

TimedWaypointVelocities repeatedly_raised_waypoint_velocities(const Problem& problem, TimedWaypointVelocities start,
                                                              int rounds, double fraction) {
  for (int round = 0; round < rounds; ++round) {
    start.velocities = raised_waypoint_velocities(problem, start.velocities, start.timing, fraction);
    start.timing = time_waypoint_velocities(problem, start.velocities);
  }
  return start;
}

}  // namespace toptraj
