#pragma once
// Exact checks of a trajectory against a problem, computed from the polynomial pieces (roots of
// derivatives, never sampling). Every method's output passes through check_trajectory().

#include <limits>
#include <string>
#include <vector>

#include "toptraj/problem.hpp"
#include "toptraj/trajectory.hpp"

namespace toptraj {

/// Allowances for rounding when a check is judged.
struct CheckTolerances {
  double limit_ratio = 1e-9;  ///< a limit ratio may reach 1 + this
  double continuity = 1e-9;   ///< relative position/velocity jump allowed at a breakpoint (plus the terms' rounding)
  double boundary = 1e-9;     ///< relative start/end state error allowed (plus the terms' rounding)
  double deviation = 1e-9;    ///< [rad] added to the problem's tolerance, with 4 ulps of the largest coordinate
};

/// What the exact check measured.
struct TrajectoryCheck {
  double max_velocity_ratio = 0.0;      ///< max over joints and time of |qd_j| / vmax_j
  double max_acceleration_ratio = 0.0;  ///< max over joints and time of |qdd_j| / amax_j
  /// max over joints and pieces of |qddd_j| / jmax_j, from each piece's third derivative; NaN without a jerk limit
  double max_jerk_ratio = std::numeric_limits<double>::quiet_NaN();
  int worst_velocity_joint = -1;
  int worst_acceleration_joint = -1;
  int worst_jerk_joint = -1;
  double max_position_jump = 0.0;       ///< [rad] largest jump at a breakpoint
  double max_velocity_jump = 0.0;       ///< [rad/s]
  /// [rad/s^2] largest step at a breakpoint or at an end (from zero acceleration at the start, to zero at the
  /// end); a violation when the problem has a jerk limit, reported otherwise (bang-coast-bang profiles step by design)
  double max_acceleration_jump = 0.0;
  /// [rad] Largest sum of the terms' magnitudes, sum_k |c_k| tau^k, of a position at the end of a piece (over
  /// pieces and joints): the size of the numbers a breakpoint or end position is computed from. first_failure()
  /// allows their rounding on top of the continuity and boundary allowances.
  double max_position_terms = 0.0;
  double max_velocity_terms = 0.0;      ///< [rad/s] the same for velocities, sum_k k |c_k| tau^(k-1)
  double start_position_error = 0.0;    ///< [rad] Euclidean
  double start_velocity_error = 0.0;    ///< [rad/s] Euclidean
  double end_position_error = 0.0;
  double end_velocity_error = 0.0;
  /// [rad] one per waypoint; 0 for the first and last. Waypoint i's is its smallest distance from the trajectory
  /// after waypoint i-1 first came within its own deviation or the default allowed one (the waypoints are passed
  /// in order), and
  /// between the nominal times of waypoints i-1 and i+1 where the trajectory has them.
  std::vector<double> waypoint_deviations;
  double max_deviation = 0.0;               ///< [rad] largest interior waypoint deviation
  /// [rad] largest Euclidean distance of the trajectory from the polyline of the waypoints, as an upper bound:
  /// max over pieces of the smallest, over the polyline segments timed near the piece, of the piece's exact
  /// largest distance from that segment (docs/methods.md, "Path deviation"). Reported, not a failure criterion.
  double max_path_deviation = 0.0;

  /// Empty when the trajectory is valid for the problem, else the first failed criterion with its value.
  std::string first_failure(const Problem& problem, const CheckTolerances& tolerances = {}) const;
  bool passes(const Problem& problem, const CheckTolerances& tolerances = {}) const {
    return first_failure(problem, tolerances).empty();
  }
};

/// Runs every exact check. The problem must be valid and have its defaults filled in.
TrajectoryCheck check_trajectory(const Trajectory& trajectory, const Problem& problem);

/// Minimum Euclidean distance [rad] between `point` and the trajectory over [begin_time, end_time].
double distance_to_trajectory(const Trajectory& trajectory, const Eigen::VectorXd& point, double begin_time,
                              double end_time);

}  // namespace toptraj
