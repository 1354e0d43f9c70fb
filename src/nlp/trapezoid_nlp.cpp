#include "nlp/trapezoid_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "laws/reachable_distance.hpp"

namespace toptraj {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Segment durations are bounded below by this share of the time the fastest coast would need: never active, it
// only keeps the solver away from T = 0.
constexpr double kDurationLowerBoundShare = 0.5;

}  // namespace

TrapezoidNlp::TrapezoidNlp(const Problem& problem)
    : joint_count_(problem.joint_count()), segment_count_(problem.segment_count()) {
  if (segment_count_ < 1)
    throw std::invalid_argument("problem.waypoints: need at least 2 waypoints, got " + std::to_string(problem.waypoint_count()));
  velocity_limits_ = problem.limits.velocity;
  // Time unit: geometric mean of the joints' vmax / amax, the time a ramp to full speed takes.
  double log_sum = 0.0;
  for (int j = 0; j < joint_count_; ++j) log_sum += std::log(problem.limits.velocity(j) / problem.limits.acceleration(j));
  time_unit_ = std::exp(log_sum / joint_count_);
  acceleration_limits_ = problem.limits.acceleration.cwiseQuotient(velocity_limits_) * time_unit_;
  distances_.resize(joint_count_, segment_count_);
  for (int i = 0; i < segment_count_; ++i)
    distances_.col(i) = (problem.waypoint(i + 1) - problem.waypoint(i)).cwiseQuotient(velocity_limits_) / time_unit_;
  problem_start_velocity_ = problem.start_velocity;
  problem_end_velocity_ = problem.end_velocity;
  start_velocity_ = problem.start_velocity.cwiseQuotient(velocity_limits_).cwiseMax(-1.0).cwiseMin(1.0);
  end_velocity_ = problem.end_velocity.cwiseQuotient(velocity_limits_).cwiseMax(-1.0).cwiseMin(1.0);
  variable_count_ = duration_index(segment_count_ - 1) + 1;
  constraint_count_ = 2 * segment_count_ * joint_count_;

  const std::vector<double> probe = cold_start();
  visit_jacobian(probe, [&](int r, int c, double) {
    jacobian_rows_.push_back(r);
    jacobian_columns_.push_back(c);
  });
  const std::vector<double> unit_multipliers(constraint_count_, 1.0);
  visit_hessian(probe, unit_multipliers, [&](int r, int c, double) {
    hessian_rows_.push_back(r);
    hessian_columns_.push_back(c);
  });
}

void TrapezoidNlp::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  for (int i = 0; i < segment_count_; ++i) {
    lower[duration_index(i)] = kDurationLowerBoundShare * distances_.col(i).cwiseAbs().maxCoeff();
    upper[duration_index(i)] = kInfinity;
    if (i > 0)
      for (int j = 0; j < joint_count_; ++j) {
        lower[waypoint_velocity_index(i, j)] = -1.0;
        upper[waypoint_velocity_index(i, j)] = 1.0;
      }
  }
}

void TrapezoidNlp::constraint_bounds(std::span<double> lower, std::span<double> upper) const {
  for (int i = 0; i < segment_count_; ++i)
    for (int j = 0; j < joint_count_; ++j) {
      const int row = first_row(i, j);
      lower[row] = upper[row + 1] = distances_(j, i);
      upper[row] = kInfinity;
      lower[row + 1] = -kInfinity;
    }
}

double TrapezoidNlp::objective(std::span<const double> x) const {
  double duration = 0.0;
  for (int i = 0; i < segment_count_; ++i) duration += x[duration_index(i)];
  return duration;
}

void TrapezoidNlp::objective_gradient(std::span<const double>, std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int i = 0; i < segment_count_; ++i) gradient[duration_index(i)] = 1.0;
}

void TrapezoidNlp::constraints(std::span<const double> x, std::span<double> values) const {
  for (int i = 0; i < segment_count_; ++i) {
    const double t = x[duration_index(i)];
    for (int j = 0; j < joint_count_; ++j) {
      const double v0 = value(velocity_at(i, j), x), v1 = value(velocity_at(i + 1, j), x), a = acceleration_limits_(j);
      values[first_row(i, j)] = farthest_reach(v0, v1, t, a, 1.0).value;
      values[first_row(i, j) + 1] = nearest_reach(v0, v1, t, a, 1.0).value;
    }
  }
}

template <class Emit>
void TrapezoidNlp::visit_jacobian(std::span<const double> x, Emit&& emit) const {
  for (int i = 0; i < segment_count_; ++i) {
    const int t = duration_index(i);
    for (int j = 0; j < joint_count_; ++j) {
      const Velocity start = velocity_at(i, j), end = velocity_at(i + 1, j);
      const double v0 = value(start, x), v1 = value(end, x), a = acceleration_limits_(j);
      const int row = first_row(i, j);
      const Reach farthest = farthest_reach(v0, v1, x[t], a, 1.0), nearest = nearest_reach(v0, v1, x[t], a, 1.0);
      int r = row;
      for (const Reach* reach : {&farthest, &nearest}) {
        if (start.index >= 0) emit(r, start.index, reach->d_v0);
        emit(r, t, reach->d_t);
        if (end.index >= 0) emit(r, end.index, reach->d_v1);
        ++r;
      }
    }
  }
}

template <class Emit>
void TrapezoidNlp::visit_hessian(std::span<const double> x, std::span<const double> multipliers, Emit&& emit) const {
  // The objective is linear. Each row couples (T_i, v_i, v_(i+1)) of one joint; entries shared by rows are
  // summed: (T_i, T_i) over the joints of segment i, a waypoint velocity's diagonal over its two segments.
  auto lower = [&](int a, int b, double value) { emit(std::max(a, b), std::min(a, b), value); };
  // Multiplier-weighted second derivatives of both rows of (segment, joint).
  auto weighted = [&](int segment, int joint) {
    const double t = x[duration_index(segment)], a = acceleration_limits_(joint);
    const double v0 = value(velocity_at(segment, joint), x), v1 = value(velocity_at(segment + 1, joint), x);
    const Reach f = farthest_reach(v0, v1, t, a, 1.0), n = nearest_reach(v0, v1, t, a, 1.0);
    const double lf = multipliers[first_row(segment, joint)], ln = multipliers[first_row(segment, joint) + 1];
    Reach w;
    w.h_tt = lf * f.h_tt + ln * n.h_tt;
    w.h_tv0 = lf * f.h_tv0 + ln * n.h_tv0;
    w.h_tv1 = lf * f.h_tv1 + ln * n.h_tv1;
    w.h_v0v0 = lf * f.h_v0v0 + ln * n.h_v0v0;
    w.h_v1v1 = lf * f.h_v1v1 + ln * n.h_v1v1;
    w.h_v0v1 = lf * f.h_v0v1 + ln * n.h_v0v1;
    return w;
  };
  // Each (segment, joint)'s weights once: this segment's and, for the waypoint between them, the next one's.
  std::vector<Reach> current(static_cast<std::size_t>(joint_count_)), next(static_cast<std::size_t>(joint_count_));
  for (int j = 0; j < joint_count_; ++j) next[j] = weighted(0, j);
  for (int i = 0; i < segment_count_; ++i) {
    std::swap(current, next);
    const int t = duration_index(i);
    double tt = 0.0;
    for (int j = 0; j < joint_count_; ++j) {
      const Reach& w = current[j];
      tt += w.h_tt;
      const Velocity start = velocity_at(i, j), end = velocity_at(i + 1, j);
      if (start.index >= 0) lower(t, start.index, w.h_tv0);
      if (end.index >= 0) lower(end.index, t, w.h_tv1);
      if (start.index >= 0 && end.index >= 0) lower(end.index, start.index, w.h_v0v1);
    }
    lower(t, t, tt);
    if (i + 1 == segment_count_) continue;
    for (int j = 0; j < joint_count_; ++j) next[j] = weighted(i + 1, j);
    for (int j = 0; j < joint_count_; ++j) {  // waypoint i + 1: the end of segment i and the start of segment i + 1
      const int v = waypoint_velocity_index(i + 1, j);
      lower(v, v, current[j].h_v1v1 + next[j].h_v0v0);
    }
  }
}

void TrapezoidNlp::jacobian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(jacobian_rows_.begin(), jacobian_rows_.end(), rows.begin());
  std::copy(jacobian_columns_.begin(), jacobian_columns_.end(), columns.begin());
}

void TrapezoidNlp::jacobian_values(std::span<const double> x, std::span<double> values) const {
  std::size_t n = 0;
  visit_jacobian(x, [&](int, int, double v) { values[n++] = v; });
}

void TrapezoidNlp::hessian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows.begin());
  std::copy(hessian_columns_.begin(), hessian_columns_.end(), columns.begin());
}

void TrapezoidNlp::hessian_values(std::span<const double> x, double, std::span<const double> multipliers,
                                  std::span<double> values) const {
  std::size_t n = 0;
  visit_hessian(x, multipliers, [&](int, int, double v) { values[n++] = v; });
}

std::vector<double> TrapezoidNlp::variables_from_timing(const Eigen::MatrixXd& waypoint_velocities,
                                                        const WaypointVelocityTiming& timing) const {
  std::vector<double> x(variable_count_, 0.0);
  for (int i = 0; i < segment_count_; ++i) x[duration_index(i)] = timing.segment_durations[i] / time_unit_;
  for (int k = 1; k < segment_count_; ++k)
    for (int j = 0; j < joint_count_; ++j)
      x[waypoint_velocity_index(k, j)] = std::clamp(waypoint_velocities(j, k) / velocity_limits_(j), -1.0, 1.0);
  return x;
}

std::vector<double> TrapezoidNlp::cold_start() const {
  // Per joint: brake from v0 to rest (|v0| / a, covering v0 |v0| / (2a)), move the rest D rest to rest (the
  // minimum time |D| + 1/a past full speed, else 2 sqrt(|D| / a); any longer time is feasible too), accelerate
  // to v1 (|v1| / a, covering v1 |v1| / (2a)). The segment takes the longest of these.
  std::vector<double> x(variable_count_, 0.0);
  for (int i = 0; i < segment_count_; ++i) {
    double duration = kDurationLowerBoundShare * distances_.col(i).cwiseAbs().maxCoeff();
    for (int j = 0; j < joint_count_; ++j) {
      const double a = acceleration_limits_(j);
      const double v0 = value(velocity_at(i, j), x), v1 = value(velocity_at(i + 1, j), x);
      const double rest = std::abs(distances_(j, i) - v0 * std::abs(v0) / (2.0 * a) - v1 * std::abs(v1) / (2.0 * a));
      const double move = rest >= 1.0 / a ? rest + 1.0 / a : 2.0 * std::sqrt(rest / a);
      duration = std::max(duration, (std::abs(v0) + std::abs(v1)) / a + move);
    }
    x[duration_index(i)] = duration;
  }
  return x;
}

Eigen::MatrixXd TrapezoidNlp::waypoint_velocities(std::span<const double> x) const {
  Eigen::MatrixXd velocities(joint_count_, segment_count_ + 1);
  velocities.col(0) = problem_start_velocity_;
  velocities.col(segment_count_) = problem_end_velocity_;
  for (int k = 1; k < segment_count_; ++k)
    for (int j = 0; j < joint_count_; ++j)
      velocities(j, k) = std::clamp(x[waypoint_velocity_index(k, j)], -1.0, 1.0) * velocity_limits_(j);
  return velocities;
}

std::vector<double> TrapezoidNlp::segment_durations(std::span<const double> x) const {
  std::vector<double> durations(static_cast<std::size_t>(segment_count_));
  for (int i = 0; i < segment_count_; ++i) durations[i] = x[duration_index(i)] * time_unit_;
  return durations;
}

}  // namespace toptraj
