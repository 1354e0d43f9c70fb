#pragma once
// Private: check_trajectory() in its two parts, for a caller that only needs to know whether (or by how much) a
// trajectory fails: the criteria of TrajectoryCheck::first_failure(), and the path deviation, which is reported but
// no criterion and costs about half of the check (spline-opt's warm starts, which stretch a spline until it passes:
// docs/performance.md, "Session 14"). check_trajectory() is the first with the second filled in.

#include "toptraj/problem.hpp"
#include "toptraj/trajectory.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj {

/// check_trajectory() without TrajectoryCheck::max_path_deviation (left 0); the same values otherwise.
TrajectoryCheck check_trajectory_criteria(const Trajectory& trajectory, const Problem& problem);

/// TrajectoryCheck::max_path_deviation as check_trajectory() computes it; the trajectory must have pieces and the
/// problem's joint count.
double max_path_deviation(const Trajectory& trajectory, const Problem& problem);

}  // namespace toptraj
