#include "toptraj/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace toptraj {

PieceCoefficients constant_acceleration_piece(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                              const Eigen::VectorXd& acceleration) {
  PieceCoefficients coefficients = PieceCoefficients::Zero(position.size(), kMaxPieceDegree + 1);
  coefficients.col(0) = position;
  coefficients.col(1) = velocity;
  coefficients.col(2) = 0.5 * acceleration;
  return coefficients;
}

Trajectory::Trajectory(int joint_count) : joint_count_(joint_count) {
  if (joint_count < 1) throw std::invalid_argument("Trajectory: joint_count must be >= 1, got " + std::to_string(joint_count));
}

void Trajectory::append_piece(double duration, const PieceCoefficients& coefficients) {
  if (!(duration > 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("Trajectory::append_piece: duration must be finite and > 0, got " + std::to_string(duration));
  if (coefficients.rows() != joint_count_)
    throw std::invalid_argument("Trajectory::append_piece: coefficients have " + std::to_string(coefficients.rows()) +
                                " rows, expected " + std::to_string(joint_count_) + " joints");
  pieces_.push_back(coefficients);
  piece_durations_.push_back(duration);
  breakpoints_.push_back(breakpoints_.back() + duration);
}

void Trajectory::append(const Trajectory& other) {
  if (other.joint_count_ != joint_count_)
    throw std::invalid_argument("Trajectory::append: joint counts differ (" + std::to_string(joint_count_) + " and " +
                                std::to_string(other.joint_count_) + ")");
  for (int piece = 0; piece < other.piece_count(); ++piece)
    append_piece(other.piece_duration(piece), other.pieces_[piece]);
}

void Trajectory::set_waypoint_times(std::vector<double> waypoint_times) { waypoint_times_ = std::move(waypoint_times); }

int Trajectory::piece_index_at(double t) const {
  if (pieces_.empty()) return -1;
  const auto after = std::upper_bound(breakpoints_.begin() + 1, breakpoints_.end() - 1, t);
  return static_cast<int>(after - breakpoints_.begin()) - 1;
}

Eigen::VectorXd Trajectory::derivative_at(double t, int order) const {
  Eigen::VectorXd value = Eigen::VectorXd::Zero(joint_count_);
  if (pieces_.empty()) return value;
  t = std::clamp(t, 0.0, duration());
  const int piece = piece_index_at(t);
  // The end is the last piece at its own duration: duration() - its start time can differ from that by an
  // ulp of the duration, which moves the end state on long trajectories (1e8 s: 3e-8 s).
  const double tau = t == duration() ? piece_durations_.back() : t - breakpoints_[piece];
  const PieceCoefficients& coefficients = pieces_[piece];
  // d^order/dtau^order of sum_k c_k tau^k, by Horner on the differentiated coefficients.
  for (int k = kMaxPieceDegree; k >= order; --k) {
    double factor = 1.0;
    for (int m = 0; m < order; ++m) factor *= static_cast<double>(k - m);
    value = value * tau + factor * coefficients.col(k);
  }
  return value;
}

Eigen::VectorXd Trajectory::position_at(double t) const { return derivative_at(t, 0); }
Eigen::VectorXd Trajectory::velocity_at(double t) const { return derivative_at(t, 1); }
Eigen::VectorXd Trajectory::acceleration_at(double t) const { return derivative_at(t, 2); }
Eigen::VectorXd Trajectory::jerk_at(double t) const { return derivative_at(t, 3); }

JointState Trajectory::state_at(double t) const {
  return {position_at(t), velocity_at(t), acceleration_at(t), jerk_at(t)};
}

TrajectorySamples Trajectory::sample(double time_step) const {
  if (!(time_step > 0.0) || !std::isfinite(time_step))
    throw std::invalid_argument("Trajectory::sample: time_step must be finite and > 0, got " + std::to_string(time_step));
  const double total = duration();
  const auto steps = static_cast<Eigen::Index>(std::floor(total / time_step + 1e-9));
  const bool ends_on_step = std::abs(static_cast<double>(steps) * time_step - total) <= 1e-9 * std::max(1.0, total);
  const Eigen::Index count = steps + (ends_on_step ? 1 : 2);
  TrajectorySamples samples;
  samples.times.resize(count);
  samples.positions.resize(count, joint_count_);
  samples.velocities.resize(count, joint_count_);
  samples.accelerations.resize(count, joint_count_);
  for (Eigen::Index i = 0; i < count; ++i) {
    const double t = (i == count - 1) ? total : static_cast<double>(i) * time_step;
    samples.times(i) = t;
    samples.positions.row(i) = position_at(t).transpose();
    samples.velocities.row(i) = velocity_at(t).transpose();
    samples.accelerations.row(i) = acceleration_at(t).transpose();
  }
  return samples;
}

Trajectory Trajectory::time_scaled(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("Trajectory::time_scaled: factor must be finite and > 0, got " + std::to_string(factor));
  Trajectory scaled(joint_count_);
  for (int piece = 0; piece < piece_count(); ++piece) {
    PieceCoefficients coefficients = pieces_[piece];
    double power = 1.0;
    for (int k = 0; k <= kMaxPieceDegree; ++k, power /= factor) coefficients.col(k) *= power;
    scaled.append_piece(piece_duration(piece) * factor, coefficients);
  }
  std::vector<double> times = waypoint_times_;
  for (double& time : times) time *= factor;
  scaled.set_waypoint_times(std::move(times));
  return scaled;
}

}  // namespace toptraj
