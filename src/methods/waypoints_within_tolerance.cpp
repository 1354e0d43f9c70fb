#include "methods/waypoints_within_tolerance.hpp"

#include <algorithm>

#include "toptraj/trajectory_check.hpp"

namespace toptraj::detail {

ThinnedWaypoints drop_covered_waypoints(const Problem& problem) {
  const int count = problem.waypoint_count();
  const double slack = kCoveredSlackShare * CheckTolerances{}.deviation;
  ThinnedWaypoints result{problem, {}};
  std::vector<int> kept_columns{0};
  result.kept.push_back(0);
  for (int k = 1; k < count; ++k) {
    const Eigen::VectorXd cover = problem.waypoint(kept_columns.back());
    const double near_repeated = kNearRepeatedDistance * std::max(1.0, cover.cwiseAbs().maxCoeff());
    const bool covered = k + 1 < count && (problem.waypoint(k) - cover).norm() <= std::min(near_repeated, problem.tolerance) + slack;
    if (!covered) kept_columns.push_back(k);
    result.kept.push_back(static_cast<int>(kept_columns.size()) - 1);
  }
  if (static_cast<int>(kept_columns.size()) == count) return result;
  result.thinned.waypoints.resize(problem.joint_count(), static_cast<Eigen::Index>(kept_columns.size()));
  for (std::size_t k = 0; k < kept_columns.size(); ++k)
    result.thinned.waypoints.col(static_cast<Eigen::Index>(k)) = problem.waypoint(kept_columns[k]);
  result.thinned.durations.clear();
  return result;
}

MethodOutcome without_covered_waypoints(const Problem& problem, const SolveOptions& options, WaypointMethod method) {
  const ThinnedWaypoints thinned = drop_covered_waypoints(problem);
  if (!thinned.any()) return method(problem, options);
  MethodOutcome outcome = method(thinned.thinned, options);
  const std::vector<double>& times = outcome.trajectory.waypoint_times();
  if (static_cast<int>(times.size()) == thinned.thinned.waypoint_count())
    outcome.trajectory.set_waypoint_times(thinned.waypoint_times(times));
  outcome.check.reset();  // it was for the thinned problem
  return outcome;
}

std::vector<double> ThinnedWaypoints::waypoint_times(const std::vector<double>& thinned_times) const {
  std::vector<double> times;
  times.reserve(kept.size());
  for (int cover : kept) times.push_back(thinned_times[static_cast<std::size_t>(cover)]);
  return times;
}

}  // namespace toptraj::detail
