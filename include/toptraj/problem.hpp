#pragma once
// A trajectory-timing problem: waypoints, limits, boundary velocities and the corner tolerance.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "toptraj/status.hpp"

namespace toptraj {

/// Per-joint limits, each symmetric: |qd_j| <= velocity_j, |qdd_j| <= acceleration_j and, when given,
/// |qddd_j| <= jerk_j with the acceleration continuous everywhere and zero at both ends (no step anywhere).
struct JointLimits {
  Eigen::VectorXd velocity;      ///< [rad/s], > 0
  Eigen::VectorXd acceleration;  ///< [rad/s^2], > 0
  Eigen::VectorXd jerk{};        ///< [rad/s^3], > 0; empty means no jerk limit

  /// Whether a jerk limit is given.
  bool has_jerk() const { return jerk.size() > 0; }
};

/// Everything a method needs to time a path. Units: rad (or m) and s.
struct Problem {
  std::string name;                      ///< shown in reports
  Eigen::MatrixXd waypoints;             ///< [rad] one row per joint, one column per waypoint (>= 2)
  JointLimits limits;
  Eigen::VectorXd start_velocity;        ///< [rad/s] at the first waypoint; empty means rest
  Eigen::VectorXd end_velocity;          ///< [rad/s] at the last waypoint; empty means rest
  double tolerance = 0.0;                ///< [rad] largest Euclidean distance from an interior waypoint to the trajectory
  std::vector<double> durations;         ///< [s] optional segment durations (cubic-spline), one per segment
  std::vector<std::string> joint_names;  ///< optional, one per joint

  int joint_count() const { return static_cast<int>(waypoints.rows()); }
  int waypoint_count() const { return static_cast<int>(waypoints.cols()); }
  int segment_count() const { return waypoint_count() - 1; }
  Eigen::VectorXd waypoint(int index) const { return waypoints.col(index); }

  /// Checks every field; the error names the field, the joint and the value,
  /// e.g. "limits.velocity[1]: must be > 0, got -1".
  Status validate() const;
  /// A copy with the defaults filled in: zero start and end velocities where empty.
  Problem with_defaults() const;
};

/// Merges consecutive identical waypoints (a removed segment's duration is added to its neighbour);
/// returns the original indices of the removed waypoints.
std::vector<int> merge_repeated_waypoints(Problem& problem);

/// Sets boundary velocities of subnormal magnitude (nonzero, below 2.2e-308 rad/s) to zero. They carry fewer
/// significant bits than the laws' arithmetic needs: a stop blend from 2.2e-312 rad/s lasts a subnormal time, and
/// their quotient came out 1.1e-9 above the acceleration limit (a fuzz finding). The end state then differs from
/// the problem's by less than 2.2e-308 rad/s, far inside the exact check's allowance. solve() calls it.
void zero_subnormal_boundary_velocities(Problem& problem);

}  // namespace toptraj
