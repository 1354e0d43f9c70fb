#pragma once
// Private: C2 cubic splines on a chain of knots, some of them free (spline-opt, docs/spline-opt.md). The knots
// are the waypoints plus extra knots inside segments (Lin, Chang & Luh 1983: one inside the first and one inside
// the last segment). Each piece i between knots i and i+1 lasts h_i and is written by its end positions p,
// velocities v and accelerations a (a is linear on a cubic piece, so C2 holds by sharing knot values):
//   p_(i+1) - p_i = v_i h_i + (a_i / 3 + a_(i+1) / 6) h_i^2      (position)
//   v_(i+1) - v_i = (a_i + a_(i+1)) h_i / 2                      (velocity)
// and the piece is q(tau) = p_i + v_i tau + a_i tau^2 / 2 + (a_(i+1) - a_i) tau^3 / (6 h_i).

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "toptraj/problem.hpp"
#include "toptraj/trajectory.hpp"

namespace toptraj::detail {

/// Which knot is a waypoint: waypoint segment s is split into pieces_per_segment[s] pieces of a spline.
struct KnotLayout {
  std::vector<int> pieces_per_segment;  ///< >= 1 each
  std::vector<int> waypoint_knots;      ///< knot index of each waypoint (first 0, last piece_count())

  /// The classic layout (one extra knot inside the first and one inside the last segment; a single segment gets
  /// both) with `extra_knots_per_segment` more extra knots inside every segment.
  static KnotLayout classic(int segment_count, int extra_knots_per_segment = 0);
  int piece_count() const { return waypoint_knots.empty() ? 0 : waypoint_knots.back(); }
  int knot_count() const { return piece_count() + 1; }
  bool is_waypoint(int knot) const;
  /// Splits each segment's duration [s] evenly among its pieces.
  std::vector<double> piece_durations(std::span<const double> segment_durations) const;
};

/// A spline on a layout: knot values, one row per joint, one column per knot.
struct KnotSpline {
  std::vector<double> durations;  ///< [s] one per piece, > 0
  Eigen::MatrixXd positions;      ///< [rad]
  Eigen::MatrixXd velocities;     ///< [rad/s]
  Eigen::MatrixXd accelerations;  ///< [rad/s^2]
};

/// Which members of the family a linear solve picks (the equations above fix all but these degrees of freedom).
enum class KnotSplineEnds {
  /// Zero acceleration at both ends, as a jerk limit requires: the extra knots nearest the ends are free, every
  /// other extra knot keeps the jerk continuous (lies on the piece's cubic) or its given position.
  zero_acceleration,
  /// Free end accelerations: every extra knot keeps the jerk continuous or its given position, so with no given
  /// positions this is the clamped spline through the waypoints (§2.3) with the extra knots on it.
  free_acceleration,
};

/// The spline with `durations` through the waypoints with the problem's boundary velocities, `ends` as above.
/// `given_extra_positions` (one row per joint, one column per knot; only extra knots are read), when given,
/// fixes the extra knots that `ends` leaves otherwise to jerk continuity. One banded LU factorization for all
/// joints. nullopt when the system is singular.
std::optional<KnotSpline> solve_knot_spline(const Problem& problem, const KnotLayout& layout,
                                            std::span<const double> durations, KnotSplineEnds ends,
                                            const Eigen::MatrixXd* given_extra_positions = nullptr);

/// The spline as a trajectory, one cubic piece per spline piece, waypoint times at the waypoint knots.
Trajectory knot_spline_trajectory(const KnotSpline& spline, const KnotLayout& layout);

}  // namespace toptraj::detail
