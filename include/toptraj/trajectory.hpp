#pragma once
// A multi-joint piecewise-polynomial trajectory whose joints share breakpoints.

#include <Eigen/Core>
#include <vector>

namespace toptraj {

/// Highest polynomial degree of a piece (quintic segments, §2.2).
inline constexpr int kMaxPieceDegree = 5;

/// Coefficients of one piece: one row per joint, column k multiplies tau^k, tau = local time [s] from the piece start.
using PieceCoefficients = Eigen::Matrix<double, Eigen::Dynamic, kMaxPieceDegree + 1>;

/// A piece with constant acceleration: q(tau) = position + velocity tau + acceleration tau^2 / 2.
PieceCoefficients constant_acceleration_piece(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                              const Eigen::VectorXd& acceleration);

/// State of every joint at one instant.
struct JointState {
  Eigen::VectorXd position;      ///< [rad]
  Eigen::VectorXd velocity;      ///< [rad/s]
  Eigen::VectorXd acceleration;  ///< [rad/s^2]
  Eigen::VectorXd jerk;          ///< [rad/s^3]
};

/// Uniform samples of a trajectory: one row per sample, one column per joint.
struct TrajectorySamples {
  Eigen::VectorXd times;          ///< [s]
  Eigen::MatrixXd positions;      ///< [rad]
  Eigen::MatrixXd velocities;     ///< [rad/s]
  Eigen::MatrixXd accelerations;  ///< [rad/s^2]
};

/// Timed, synchronized trajectory: pieces of polynomials in local time, all joints sharing breakpoints.
class Trajectory {
 public:
  Trajectory() = default;
  /// An empty trajectory (duration 0, no pieces) for `joint_count` joints.
  explicit Trajectory(int joint_count);

  /// Appends a piece lasting `duration` [s] (> 0) after the current end.
  void append_piece(double duration, const PieceCoefficients& coefficients);
  /// Appends every piece of `other` (same joint count) after the current end.
  void append(const Trajectory& other);
  /// The nominal time [s] at which each waypoint is passed or cornered; the deviation check searches
  /// for waypoint i between the times of waypoints i-1 and i+1 (and not before waypoint i-1 was passed: in
  /// order). Leave empty to search the whole trajectory, in order.
  void set_waypoint_times(std::vector<double> waypoint_times);

  int joint_count() const { return joint_count_; }
  int piece_count() const { return static_cast<int>(pieces_.size()); }
  /// Total duration [s].
  double duration() const { return breakpoints_.back(); }
  /// Piece boundaries [s]: piece_count() + 1 values starting at 0.
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  double piece_start_time(int piece) const { return breakpoints_[piece]; }
  /// Duration [s] of a piece as appended (exact even where the breakpoint sum absorbs it by rounding).
  double piece_duration(int piece) const { return piece_durations_[piece]; }
  const PieceCoefficients& piece_coefficients(int piece) const { return pieces_[piece]; }
  const std::vector<double>& waypoint_times() const { return waypoint_times_; }

  /// Index of the piece that holds time t (t clamped to [0, duration]).
  int piece_index_at(double t) const;
  /// Position, velocity, acceleration and jerk at t (clamped to [0, duration]); at the duration itself, the
  /// last piece at its own duration (the exact end state, however long the trajectory).
  JointState state_at(double t) const;
  Eigen::VectorXd position_at(double t) const;
  Eigen::VectorXd velocity_at(double t) const;
  Eigen::VectorXd acceleration_at(double t) const;
  Eigen::VectorXd jerk_at(double t) const;
  /// Samples at t = 0, time_step, 2 time_step, ... and always at the duration itself.
  TrajectorySamples sample(double time_step) const;
  /// The same path run `factor` times slower (factor > 1) or faster: q_new(t) = q(t / factor).
  Trajectory time_scaled(double factor) const;

 private:
  Eigen::VectorXd derivative_at(double t, int order) const;

  int joint_count_ = 0;
  std::vector<double> breakpoints_{0.0};
  std::vector<PieceCoefficients> pieces_;
  std::vector<double> piece_durations_;
  std::vector<double> waypoint_times_;
};

}  // namespace toptraj
