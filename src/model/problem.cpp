#include "toptraj/problem.hpp"

#include <cmath>
#include <sstream>

#include "model/number_format.hpp"

namespace toptraj {
namespace {

// Magnitudes beyond these overflow the squared terms of the laws (v^2 / a, |dq| a) long before any real robot
// gets near them; they are rejected as input errors rather than producing inf or NaN inside a method.
constexpr double kLargestCoordinate = 1e9;  // [rad] or [m]
constexpr double kSmallestLimit = 1e-9;
constexpr double kLargestLimit = 1e9;

std::string indexed(const std::string& field, int index) { return field + "[" + std::to_string(index) + "]"; }

Status check_size(const std::string& field, Eigen::Index size, int expected, const char* per) {
  if (size == expected) return Status::ok();
  return Status::error(field + ": expected " + std::to_string(expected) + " values (one per " + per + "), got " +
                       std::to_string(size));
}

Status check_limit(const std::string& field, const Eigen::VectorXd& limits) {
  for (int j = 0; j < limits.size(); ++j)
    if (!std::isfinite(limits(j)) || !(limits(j) > 0.0))
      return Status::error(indexed(field, j) + ": must be finite and > 0, got " + detail::format_number(limits(j)));
    else if (limits(j) < kSmallestLimit || limits(j) > kLargestLimit)
      return Status::error(indexed(field, j) + ": must lie in [" + detail::format_number(kSmallestLimit) + ", " +
                           detail::format_number(kLargestLimit) + "], got " + detail::format_number(limits(j)));
  return Status::ok();
}

Status check_boundary_velocity(const std::string& field, const Eigen::VectorXd& velocity, const Eigen::VectorXd& limits) {
  if (velocity.size() == 0) return Status::ok();
  if (Status size = check_size(field, velocity.size(), static_cast<int>(limits.size()), "joint"); !size) return size;
  for (int j = 0; j < velocity.size(); ++j) {
    if (!std::isfinite(velocity(j)))
      return Status::error(indexed(field, j) + ": must be finite, got " + detail::format_number(velocity(j)));
    if (std::abs(velocity(j)) > limits(j))
      return Status::error(indexed(field, j) + ": speed " + detail::format_number(std::abs(velocity(j))) +
                           " exceeds its limit limits.velocity[" + std::to_string(j) + "] = " + detail::format_number(limits(j)));
  }
  return Status::ok();
}

}  // namespace

Status Problem::validate() const {
  const int joints = joint_count();
  if (waypoint_count() < 2)
    return Status::error("waypoints: need at least 2 waypoints, got " + std::to_string(waypoint_count()));
  if (joints < 1) return Status::error("waypoints: need at least 1 joint per waypoint, got 0");
  for (int i = 0; i < waypoint_count(); ++i)
    for (int j = 0; j < joints; ++j)
      if (!std::isfinite(waypoints(j, i)))
        return Status::error(indexed(indexed("waypoints", i), j) + ": must be finite, got " + detail::format_number(waypoints(j, i)));
      else if (std::abs(waypoints(j, i)) > kLargestCoordinate)
        return Status::error(indexed(indexed("waypoints", i), j) + ": magnitude must be <= " +
                             detail::format_number(kLargestCoordinate) + ", got " + detail::format_number(waypoints(j, i)));
  if (Status size = check_size("limits.velocity", limits.velocity.size(), joints, "joint"); !size) return size;
  if (Status size = check_size("limits.acceleration", limits.acceleration.size(), joints, "joint"); !size) return size;
  if (Status limit = check_limit("limits.velocity", limits.velocity); !limit) return limit;
  if (Status limit = check_limit("limits.acceleration", limits.acceleration); !limit) return limit;
  if (limits.has_jerk()) {
    if (Status size = check_size("limits.jerk", limits.jerk.size(), joints, "joint"); !size) return size;
    if (Status limit = check_limit("limits.jerk", limits.jerk); !limit) return limit;
  }
  if (Status start = check_boundary_velocity("start_velocity", start_velocity, limits.velocity); !start) return start;
  if (Status end = check_boundary_velocity("end_velocity", end_velocity, limits.velocity); !end) return end;
  if (!std::isfinite(tolerance) || tolerance < 0.0)
    return Status::error("tolerance: must be finite and >= 0, got " + detail::format_number(tolerance));
  if (!durations.empty()) {
    if (Status size = check_size("durations", static_cast<Eigen::Index>(durations.size()), segment_count(), "segment"); !size)
      return size;
    for (int i = 0; i < static_cast<int>(durations.size()); ++i)
      if (!std::isfinite(durations[i]) || !(durations[i] > 0.0))
        return Status::error(indexed("durations", i) + ": must be finite and > 0, got " + detail::format_number(durations[i]));
  }
  if (!joint_names.empty() && static_cast<int>(joint_names.size()) != joints)
    return Status::error("joint_names: expected " + std::to_string(joints) + " names (one per joint), got " +
                         std::to_string(joint_names.size()));
  return Status::ok();
}

Problem Problem::with_defaults() const {
  Problem filled = *this;
  if (filled.start_velocity.size() == 0) filled.start_velocity = Eigen::VectorXd::Zero(joint_count());
  if (filled.end_velocity.size() == 0) filled.end_velocity = Eigen::VectorXd::Zero(joint_count());
  return filled;
}

std::vector<int> merge_repeated_waypoints(Problem& problem) {
  std::vector<int> removed;
  const int count = problem.waypoint_count();
  if (count < 2) return removed;
  const bool has_durations = static_cast<int>(problem.durations.size()) == count - 1;
  std::vector<int> kept{0};
  std::vector<double> durations;
  double carried = 0.0;  // duration of removed segments not yet given to a kept one
  for (int i = 1; i < count; ++i) {
    const Eigen::VectorXd previous = problem.waypoints.col(kept.back());
    const double scale = std::max(1.0, previous.cwiseAbs().maxCoeff());
    const double segment = has_durations ? problem.durations[i - 1] : 0.0;
    if ((problem.waypoints.col(i) - previous).cwiseAbs().maxCoeff() <= 1e-12 * scale) {
      removed.push_back(i);
      if (!durations.empty()) durations.back() += segment; else carried += segment;
      continue;
    }
    kept.push_back(i);
    durations.push_back(segment + carried);
    carried = 0.0;
  }
  if (removed.empty()) return removed;
  Eigen::MatrixXd merged(problem.joint_count(), static_cast<Eigen::Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) merged.col(static_cast<Eigen::Index>(k)) = problem.waypoints.col(kept[k]);
  problem.waypoints = merged;
  if (has_durations) problem.durations = durations;
  return removed;
}

void zero_subnormal_boundary_velocities(Problem& problem) {
  for (Eigen::VectorXd* velocity : {&problem.start_velocity, &problem.end_velocity})
    for (double& component : *velocity)
      if (std::fpclassify(component) == FP_SUBNORMAL) component = 0.0;
}

}  // namespace toptraj
