#pragma once
// The notes' simple blended law (§2.4 "we will use a simpler version of this algorithm", law 3a, and §4):
// constant-velocity segments between waypoints joined by polynomial blends of a predefined time,
// re-timed until the exact check holds.
//
// Segments. Segment i runs on a straight line with direction u_i at one constant path speed
// s_i <= V_i = min_j vmax_j / |u_ij|, the speed of its slowest joint (§4).
//
// Blends. Every blend is the quintic of eq. 22 with zero acceleration at both ends, joining one constant
// velocity v_a to another v_b over a window T. With q(T) - q(0) = (v_a + v_b) T / 2 its fifth-order term
// vanishes and the velocity is a smoothstep from v_a to v_b: each joint's velocity is monotone (so it stays
// within its limit when both ends do) and its acceleration peaks at 1.5 |v_b - v_a| / T in the middle.
// - Corner (passed) waypoint k: window [t_k - h_k, t_k + h_k] from w_k - s_(k-1) u_(k-1) h_k to
//   w_k + s_k u_k h_k; h_k starts at the predefined half time (SolveOptions::blend_fixed_half_time).
// - Stop waypoint: an arrival blend (line speed -> rest at w_k) then a departure blend (rest -> line speed),
//   each of duration >= the half time. A waypoint is a stop when the tolerance is 0 and the path turns there.
// - Start and end: a departure blend from the start velocity, an arrival blend into the end velocity, ending
//   exactly at the last waypoint. A nonzero boundary velocity v over a window T moves the line's virtual end
//   by v T / 2 (the first line runs from w_0 + v_0 T / 2 towards w_1), so the blend ends on the line.
//
// Re-timing (in rounds, at most `kMaxRetimingRounds` per phase): each blend polynomial is fitted and checked
// exactly (velocity and acceleration extrema from polynomial roots, the jerk's from its quadratic, and the exact
// minimum distance from the blend to its waypoint, which bounds the deviation). At corner k, at the current
// speeds, acceleration needs h_k >= h_acc, a jerk limit h_k >= h_jerk, and the cut needs h_k <= h_cut
// (acceleration scales with 1/h, jerk with 1/h^2, the cut with h). If h_need = max(h_acc, h_jerk) <= h_cut the
// window is the predefined half time clamped into [h_need, h_cut] ("re-computed allowing more execution time",
// §2.4); otherwise both adjacent speeds are lowered by f, which scales h_cut by 1/f, h_acc by f and h_jerk by
// sqrt(f): f = sqrt(h_cut / h_acc) and h_k = sqrt(h_acc h_cut) when the acceleration binds, f = (h_cut /
// h_jerk)^(2/3) and h_k = h_cut / f when the jerk does. Arrival and departure windows are lengthened until their
// acceleration and jerk hold. The trajectory's acceleration is continuous and zero at both ends (lines coast,
// blends start and end at zero acceleration), so a jerk limit can be met. Each segment's speed is then lowered to its line's speed limit and to the largest speed
// at which its two blend windows fit on it (blends never overlap; a window set by the acceleration shrinks
// with the speed, so that speed is found by bisection). Speeds only decrease; a round re-checks only the
// waypoints next to something that changed, and the re-timing ends when a round changes nothing.
// Stops instead of passes: a corner whose pass leaves a segment below 90% of its speed limit is tried as a stop
// (at most 16 corners, most slowed first, each re-timed from the speed limits, or from the settled plan above
// 200 waypoints) and kept when the whole trajectory gets shorter; a stop at every waypoint is the answer where it
// is shorter still (tiny tolerances). A corner's windows for its acceleration, jerk and cut are computed from its
// blend at a half window of 1 s relative to its waypoint (they scale as 1/h, 1/h^2 and h), so that they do not move
// with the rounding of the current window and the rounds settle. If the rounds run out or the exact check fails,
// every waypoint becomes a stop; if even that fails, the status says why.
// The answer always passed check_trajectory().

#include "toptraj/problem.hpp"
#include "toptraj/status.hpp"
#include "toptraj/trajectory.hpp"

#include <string>
#include <vector>

namespace toptraj {

/// Round limit of each re-timing phase (the passing plan, each stop trial, the stop-everywhere plan). Neighbouring
/// corners share a segment's speed, so where several bind the speeds converge geometrically: soak seed 9's slowest
/// of its first 10,000 problems (5971, 7736, 9826) needed 200-438 rounds per phase. 200 made those three fall back.
inline constexpr int kMaxRetimingRounds = 1000;

/// What fixed_time_blend() produced.
struct FixedTimeBlendResult {
  Trajectory trajectory;                 ///< timed trajectory with waypoint times set; empty on failure
  Status status = Status::ok();          ///< ok, or why no trajectory passing the exact check was found
  std::vector<double> segment_speeds;    ///< [rad/s] path speed s_i of each segment's constant-velocity part
  std::vector<double> blend_half_times;  ///< [s] per waypoint: corner half window h_k, 0 at stops and ends
  std::vector<bool> stops;               ///< per waypoint: true where the trajectory comes to rest (or ends)
  int retiming_rounds = 0;               ///< rounds used, over all phases and stop trials
  bool stopped_everywhere = false;       ///< true when the passing plan failed and every waypoint became a stop
  std::string passing_failure;           ///< when stopped_everywhere: why no passing plan was kept
};

/// The notes' fixed-time blend law (§2.4, §4): constant-velocity segments, blends of a predefined half time
/// around each waypoint (cut <= problem.tolerance), re-timed until the exact check holds.
/// Throws std::invalid_argument for an invalid problem, two identical consecutive waypoints, or a
/// blend_half_time that is not finite and > 0 [s].
FixedTimeBlendResult fixed_time_blend(const Problem& problem, double blend_half_time);

}  // namespace toptraj
