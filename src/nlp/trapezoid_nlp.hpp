#pragma once
// The trapezoid-opt NLP (docs/trapezoid-opt.md): the fastest trajectory through every waypoint in which each joint
// runs a bang-coast-bang profile (§3) per segment between free waypoint velocities, all joints sharing the
// segment's duration (time synchronization, §4). Polynomial constraints, exact first and second derivatives.
// Solver-independent: the Ipopt and NLopt adapters only forward calls to this class.
//
// A joint can run from v0 to v1 over a distance d in the time T under box limits exactly when d lies between the
// nearest and the farthest distance it can reach in that time: the feasible velocity profiles form a convex set,
// so the reachable distances form an interval (every one of them by a bang-coast-bang profile, §3). The farthest
// profile ramps at +a from v0 towards the peak p = (a T + v0 + v1) / 2 and at -a down to v1, coasting at vmax
// where p would exceed it:
//   reach(v0, v1, T) = a T^2 / 4 + (v0 + v1) T / 2 - (v1 - v0)^2 / (4a)          when p <= vmax (a triangle),
//                      vmax T - ((vmax - v0)^2 + (vmax - v1)^2) / (2a)           otherwise (a trapezoid);
// the nearest is the mirror image, -reach(-v0, -v1, T). Both are quadratic on each side of p = vmax and
// continuously differentiable across it (the peak is the maximizer of the trapezoid's distance over its coast
// velocity); their second derivatives jump there. They also imply a T >= |v1 - v0| (farthest minus nearest is
// a T^2 / 2 - (v1 - v0)^2 / (2a) on the triangle side and no more elsewhere), so no other row is needed.
//
// Variables (scaled: joint j's velocities in units of its limit vmax_j, times in time_unit()), in path order so
// that the Jacobian and the Hessian are banded:
//   T_0  v_(1,0..J-1)  T_1  v_(2,0..J-1)  ...  T_(n-1)
// T_i duration of segment i; v_(k,j) velocity of joint j at interior waypoint k (the ends are the problem's).
// Two rows per joint and segment: farthest reach with bounds [d, inf), nearest reach with bounds (-inf, d].
// Bounds |v| <= 1. Objective: sum of T_i.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "laws/waypoint_velocity_timing.hpp"
#include "nlp/sparse_nlp.hpp"
#include "toptraj/problem.hpp"

namespace toptraj {

/// The trapezoid-opt NLP (see the top of this file).
class TrapezoidNlp final : public SparseNlp {
 public:
  /// Formulation for `problem` (defaults filled in, no repeated waypoints). Throws std::invalid_argument for
  /// fewer than 2 waypoints.
  explicit TrapezoidNlp(const Problem& problem);

  int variable_count() const override { return variable_count_; }
  int constraint_count() const override { return constraint_count_; }
  /// Time [s] that one unit of a scaled duration stands for.
  double time_unit() const { return time_unit_; }

  void variable_bounds(std::span<double> lower, std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override;

  /// Objective: total duration in time_unit() (linear).
  double objective(std::span<const double> x) const override;
  void objective_gradient(std::span<const double> x, std::span<double> gradient) const override;
  void constraints(std::span<const double> x, std::span<double> values) const override;

  int jacobian_nonzero_count() const override { return static_cast<int>(jacobian_rows_.size()); }
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const override;
  void jacobian_values(std::span<const double> x, std::span<double> values) const override;

  int hessian_nonzero_count() const override { return static_cast<int>(hessian_rows_.size()); }
  void hessian_structure(std::span<int> rows, std::span<int> columns) const override;
  void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const override;

  /// Variables of a timing of `waypoint_velocities` (time_waypoint_velocities()): a feasible point.
  std::vector<double> variables_from_timing(const Eigen::MatrixXd& waypoint_velocities,
                                            const WaypointVelocityTiming& timing) const;
  /// A generic feasible start, not from the laws: rest at every interior waypoint, each segment long enough to
  /// brake every joint from its start velocity, move it rest to rest and accelerate it to its end velocity.
  std::vector<double> cold_start() const;
  /// Waypoint velocities [rad/s] of x (one column per waypoint; the ends are the problem's), clamped to the limits.
  Eigen::MatrixXd waypoint_velocities(std::span<const double> x) const;
  /// Segment durations [s] of x.
  std::vector<double> segment_durations(std::span<const double> x) const;

  /// Index of T_i and of v at an interior waypoint.
  int duration_index(int segment) const { return segment * (1 + joint_count_); }
  int waypoint_velocity_index(int waypoint, int joint) const { return duration_index(waypoint - 1) + 1 + joint; }
  /// First of the two rows of (segment, joint): farthest reach >= d, then nearest reach <= d.
  int first_row(int segment, int joint) const { return 2 * (segment * joint_count_ + joint); }

 private:
  // A waypoint velocity: a variable, or a boundary constant when index < 0.
  struct Velocity {
    int index = -1;
    double constant = 0.0;
  };
  double value(const Velocity& v, std::span<const double> x) const { return v.index >= 0 ? x[v.index] : v.constant; }
  Velocity velocity_at(int waypoint, int joint) const {
    if (waypoint == 0) return {-1, start_velocity_(joint)};
    if (waypoint == segment_count_) return {-1, end_velocity_(joint)};
    return {waypoint_velocity_index(waypoint, joint), 0.0};
  }
  template <class Emit>
  void visit_jacobian(std::span<const double> x, Emit&& emit) const;
  template <class Emit>
  void visit_hessian(std::span<const double> x, std::span<const double> multipliers, Emit&& emit) const;

  int joint_count_ = 0, segment_count_ = 0;
  double time_unit_ = 1.0;
  Eigen::VectorXd velocity_limits_;        // [rad/s], the velocity unit of each joint
  Eigen::VectorXd acceleration_limits_;    // scaled: amax_j time_unit / vmax_j
  Eigen::MatrixXd distances_;              // scaled: (q_(i+1,j) - q_(i,j)) / (vmax_j time_unit), joint x segment
  Eigen::VectorXd start_velocity_, end_velocity_;  // scaled
  Eigen::VectorXd problem_start_velocity_, problem_end_velocity_;  // [rad/s], as given
  int variable_count_ = 0, constraint_count_ = 0;
  std::vector<int> jacobian_rows_, jacobian_columns_;
  std::vector<int> hessian_rows_, hessian_columns_;
};

}  // namespace toptraj
