// Shared parts of the bang-coast-bang law: input checks, profile assembly, evaluation, conversion to pieces.
// The minimum-time candidates are in bang_coast_bang_minimum_time.cpp, the prescribed durations and the
// feasible set in bang_coast_bang_durations.cpp.

#include "toptraj/bang_coast_bang.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "laws/bang_coast_bang_detail.hpp"

namespace toptraj {
namespace {

[[noreturn]] void throw_bad_field(const char* field, const char* requirement, double value) {
  std::ostringstream message;
  message.precision(17);
  message << "BangCoastBangInput." << field << ": " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

// Profiles given to profiles_to_trajectory() may differ in duration by this fraction (the synchronization's rounding).
constexpr double kEqualDurationSlack = 1e-12;

}  // namespace

void validate_bang_coast_bang_input(const BangCoastBangInput& input) {
  if (!(input.max_velocity > 0.0) || !std::isfinite(input.max_velocity))
    throw_bad_field("max_velocity", "must be finite and > 0", input.max_velocity);
  if (!(input.max_acceleration > 0.0) || !std::isfinite(input.max_acceleration))
    throw_bad_field("max_acceleration", "must be finite and > 0", input.max_acceleration);
  if (!std::isfinite(input.displacement)) throw_bad_field("displacement", "must be finite", input.displacement);
  const double speed_bound = input.max_velocity * (1.0 + detail::kBangCoastBangRelativeSlack);
  if (!(std::abs(input.start_velocity) <= speed_bound))
    throw_bad_field("start_velocity", "must be finite with |start_velocity| <= max_velocity", input.start_velocity);
  if (!(std::abs(input.end_velocity) <= speed_bound))
    throw_bad_field("end_velocity", "must be finite with |end_velocity| <= max_velocity", input.end_velocity);
}

bool FeasibleDurations::has_blocked_interval() const { return blocked_begin < blocked_end; }

bool FeasibleDurations::contains(double duration) const {
  return duration >= minimum && !(duration > blocked_begin && duration < blocked_end);
}

double FeasibleDurations::earliest_feasible(double duration) const {
  if (duration < minimum) return minimum;
  if (duration > blocked_begin && duration < blocked_end) return blocked_end;
  return duration;
}

ProfileState profile_state_at(const BangCoastBangProfile& profile, double t) {
  if (t >= profile.duration()) return {profile.phase_start_positions[3], profile.phase_start_velocities[3], profile.phase_accelerations[2]};
  t = std::max(t, 0.0);
  const int phase = t < profile.phase_start_times[1] ? 0 : (t < profile.phase_start_times[2] ? 1 : 2);
  const double tau = t - profile.phase_start_times[phase];
  const double acceleration = profile.phase_accelerations[phase];
  return {profile.phase_start_positions[phase] + profile.phase_start_velocities[phase] * tau + 0.5 * acceleration * tau * tau,
          profile.phase_start_velocities[phase] + acceleration * tau, acceleration};
}

Trajectory profiles_to_trajectory(std::span<const BangCoastBangProfile> profiles, const Eigen::VectorXd& start_positions) {
  const int joint_count = static_cast<int>(profiles.size());
  if (joint_count < 1) throw std::invalid_argument("profiles_to_trajectory: profiles is empty");
  if (start_positions.size() != joint_count)
    throw std::invalid_argument("profiles_to_trajectory: start_positions has " + std::to_string(start_positions.size()) +
                                " entries, expected " + std::to_string(joint_count));
  const double duration = profiles[0].duration();
  for (int joint = 1; joint < joint_count; ++joint) {
    const double other = profiles[joint].duration();
    if (!(std::abs(other - duration) <= kEqualDurationSlack * std::max(1.0, duration)))
      throw std::invalid_argument("profiles_to_trajectory: profile " + std::to_string(joint) + " lasts " +
                                  std::to_string(other) + " s, profile 0 lasts " + std::to_string(duration) + " s");
  }

  // Breakpoints: every joint's phase switches, merged and sorted.
  std::vector<double> breakpoints{0.0, duration};
  for (const BangCoastBangProfile& profile : profiles)
    for (int phase = 1; phase < 3; ++phase) breakpoints.push_back(std::clamp(profile.phase_start_times[phase], 0.0, duration));
  std::sort(breakpoints.begin(), breakpoints.end());

  Trajectory trajectory(joint_count);
  Eigen::VectorXd position(joint_count), velocity(joint_count), acceleration(joint_count);
  const double negligible = detail::negligible_piece_duration(duration);
  double piece_start = 0.0;
  for (std::size_t k = 1; k < breakpoints.size(); ++k) {
    const double piece_end = k + 1 == breakpoints.size() ? duration : breakpoints[k];
    if (piece_end - piece_start <= negligible) continue;
    const double middle = 0.5 * (piece_start + piece_end);
    for (int joint = 0; joint < joint_count; ++joint) {
      const ProfileState start = profile_state_at(profiles[joint], piece_start);
      position(joint) = start_positions(joint) + start.position;
      velocity(joint) = start.velocity;
      acceleration(joint) = profile_state_at(profiles[joint], middle).acceleration;
    }
    trajectory.append_piece(piece_end - piece_start, constant_acceleration_piece(position, velocity, acceleration));
    piece_start = piece_end;
  }
  return trajectory;
}

Trajectory profile_to_trajectory(const BangCoastBangProfile& profile, double start_position) {
  return profiles_to_trajectory(std::span<const BangCoastBangProfile>(&profile, 1), Eigen::VectorXd::Constant(1, start_position));
}

namespace detail {

BangCoastBangInput checked_input(const BangCoastBangInput& input) {
  validate_bang_coast_bang_input(input);
  BangCoastBangInput checked = input;
  checked.start_velocity = std::clamp(input.start_velocity, -input.max_velocity, input.max_velocity);
  checked.end_velocity = std::clamp(input.end_velocity, -input.max_velocity, input.max_velocity);
  return checked;
}

BangCoastBangProfile assemble_profile(const BangCoastBangInput& input, double coast_velocity, double first_acceleration,
                                      double last_acceleration, double first_ramp, double coast, double last_ramp,
                                      ProfileCase profile_case) {
  BangCoastBangProfile profile;
  profile.profile_case = profile_case;
  profile.phase_durations = {first_ramp, coast, last_ramp};
  profile.phase_accelerations = {first_ramp > 0.0 ? first_acceleration : 0.0, 0.0, last_ramp > 0.0 ? last_acceleration : 0.0};
  profile.phase_start_times = {0.0, first_ramp, first_ramp + coast, first_ramp + coast + last_ramp};
  profile.phase_start_velocities = {input.start_velocity, coast_velocity, coast_velocity, input.end_velocity};
  profile.phase_start_positions = {0.0, 0.5 * (input.start_velocity + coast_velocity) * first_ramp,
                                   input.displacement - 0.5 * (coast_velocity + input.end_velocity) * last_ramp,
                                   input.displacement};
  return profile;
}

}  // namespace detail
}  // namespace toptraj
