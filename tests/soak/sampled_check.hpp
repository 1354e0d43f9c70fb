#pragma once
// A second opinion on a trajectory, written apart from the exact check (src/model/trajectory_check.cpp) and
// sharing none of its code: the pieces are evaluated here by Horner's scheme at sample instants, and waypoint
// passage is searched in path order with golden-section refinement. Sampling can miss a short excursion, so
// this check is weaker than the exact one; its use is to catch what the exact check itself might get wrong.

#include <string>

#include "toptraj/problem.hpp"
#include "toptraj/trajectory.hpp"

namespace toptraj::soak {

/// Allowances of the sampled check.
struct SampledCheckOptions {
  int samples_per_piece = 16;     ///< evenly spaced instants per piece, both ends included
  double limit_slack = 1e-9;      ///< a sampled |qd_j| / vmax_j, |qdd_j| / amax_j or |qddd_j| / jmax_j may reach 1 + this
  double state_slack = 1e-8;      ///< error allowed on boundary states and at breakpoints, relative to the largest
                                  ///< of 1 and the largest coordinate or velocity limit (as the exact check's)
  /// also allowed there: this many ulps of the largest sum of |terms| a piece's state adds up to at its end (a
  /// trajectory that reaches 1e7 rad cannot hold a breakpoint to 1e-8 rad; the exact check allows 10 ulps)
  double rounding_ulps = 64.0;
  double deviation_slack = 1e-9;  ///< [rad] added to the tolerance (the exact check's allowance)
};

/// Empty when the trajectory passes, else the first failure found, naming the joint, the time and the values.
/// Checks: finite pieces with positive durations; position and velocity continuous at the breakpoints; the
/// start and end states of `problem`; every sampled speed and acceleration within its limit; with a jerk
/// limit, every sampled jerk within it, the acceleration continuous and zero at both ends; every waypoint of
/// `problem` (as given, before merging) passed in order within the tolerance. `problem` has its defaults filled in.
std::string sampled_check_failure(const Trajectory& trajectory, const Problem& problem, const SampledCheckOptions& options = {});

}  // namespace toptraj::soak
