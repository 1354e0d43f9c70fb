#pragma once
// Private helpers shared by the bang-coast-bang files (src/laws/bang_coast_bang*.cpp).

#include <algorithm>
#include <limits>
#include <optional>

#include "toptraj/bang_coast_bang.hpp"

namespace toptraj::detail {

/// Rounding allowed in the law's own acceptance tests, relative to the size of the terms each test sums.
inline constexpr double kBangCoastBangRelativeSlack = 1e-12;

/// [s] A piece of a profile's trajectory this short is dropped: its ends coincide up to a few ulps of the duration.
/// Dropping it moves the next breakpoint's velocity by its acceleration times this, so it must stay at rounding
/// level: at 1e-12 of the duration, 1e5-s soak trajectories broke their velocity limits by 1e-9 to 1.5e-8 and
/// stepped in velocity by up to 9e-7 rad/s at the breakpoints of the merged pieces.
inline double negligible_piece_duration(double duration) { return 4.0 * std::numeric_limits<double>::epsilon() * duration; }

/// True when a piece of `piece_duration` s may be left out of a trajectory of `duration` s: it is negligible in time
/// and its speed change [rad/s] is a rounding of speeds up to `speed_scale` (at least 1 rad/s). A short piece is not
/// always a small change: on a 1.7e10-s segment a 1.5e-5-s ramp to a 1.5e-5 rad/s limit is below 4 ulps of the
/// duration, and leaving it out stepped the velocity by that limit (fuzz finding, session 15).
inline bool is_negligible_piece(double piece_duration, double duration, double speed_change, double speed_scale) {
  const double negligible_speed_change = 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, speed_scale);
  return piece_duration <= negligible_piece_duration(duration) && speed_change <= negligible_speed_change;
}

/// The input after validate_bang_coast_bang_input(), with v0 and vT clamped into [-vM, vM].
BangCoastBangInput checked_input(const BangCoastBangInput& input);

/// The profile that ramps from v0 to `coast_velocity` with `first_acceleration` for `first_ramp` s, coasts for
/// `coast` s, and ramps to vT with `last_acceleration` for `last_ramp` s. Durations must be >= 0. The last
/// ramp's start position is taken from the goal (dq minus its own distance), so the end position is dq.
BangCoastBangProfile assemble_profile(const BangCoastBangInput& input, double coast_velocity, double first_acceleration,
                                      double last_acceleration, double first_ramp, double coast, double last_ramp,
                                      ProfileCase profile_case);

/// feasible_durations() and profile_for_duration() of an input that already went through checked_input().
FeasibleDurations feasible_durations_of_checked(const BangCoastBangInput& input);
std::optional<BangCoastBangProfile> profile_for_checked_duration(const BangCoastBangInput& input, double duration);

}  // namespace toptraj::detail
