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

namespace {

// A breakpoint of a merged trajectory: its time and its time to go before the end. A joint's first switch is
// exact as a time (its first ramp's duration), its second as a time to go (its last ramp's); the other of the two
// is rounded to an ulp of the duration (1.5e-11 s at 1e5 s).
struct Breakpoint {
  double time;
  double to_go;
  bool to_go_is_exact;
};

// How long the piece between two breakpoints lasts, from the exact sides of both where they have one.
double piece_duration(const Breakpoint& start, const Breakpoint& end) {
  return start.to_go_is_exact && end.to_go_is_exact ? start.to_go - end.to_go : end.time - start.time;
}

// The phase of `profile` that holds the piece from `start` to `end`. A piece between two last switches is placed by
// its times to go, which are exact: by its time, rounded, a 1.7e-49-s last ramp at 1.7e10 s held a 5.8e-11-s piece
// after it, whose start was then evaluated 5.8e-11 s back along that ramp (fuzz finding, session 16).
int phase_of_piece(const BangCoastBangProfile& profile, const Breakpoint& start, const Breakpoint& end, double duration) {
  const double first_switch = std::clamp(profile.phase_start_times[1], 0.0, duration);
  const double last_ramp = std::clamp(profile.phase_durations[2], 0.0, duration);
  const double middle = 0.5 * (start.time + end.time);
  if (start.to_go_is_exact && end.to_go_is_exact) {
    if (0.5 * (start.to_go + end.to_go) < last_ramp) return 2;
    return middle < first_switch ? 0 : 1;
  }
  return middle < first_switch ? 0 : (middle < duration - last_ramp ? 1 : 2);
}

// A joint's state at the start of a piece in `phase` (phase_of_piece()).
// A piece late in the trajectory starts at a time to go: its last ramp and the coast before it are evaluated back
// from the profile's end, so that a short last ramp after a long segment ends in the profile's own end state.
// Evaluated forward, it missed that state by its acceleration times the rounding of the breakpoints' times, and
// stepped over a velocity limit that it ends at by 1 + 5.6e-7 of it (soak, seed 9, problem 107899, a 2.6e-8-s
// ramp at 2.8e5 s).
ProfileState state_at_piece_start(const BangCoastBangProfile& profile, const Breakpoint& start, int phase) {
  const double acceleration = profile.phase_accelerations[phase];
  if (!start.to_go_is_exact || phase == 0) {
    // The phase's own motion at the piece's start, even where the piece starts a negligible time before that phase
    // (a ramp shorter than that is dropped): taken from the dropped ramp instead, a coast after it started at the
    // ramp's start velocity and missed its distance by the coast velocity times the piece's duration (soak, seed 9,
    // problem 353279: 4.4e-5 rad after 3.9e4 s at 1.1e-9 rad/s).
    const double tau = start.time - profile.phase_start_times[phase];
    const double velocity = profile.phase_start_velocities[phase];
    return {profile.phase_start_positions[phase] + velocity * tau + 0.5 * acceleration * tau * tau,
            velocity + acceleration * tau, acceleration};
  }
  const double last_ramp = profile.phase_durations[2];
  if (phase == 1) {
    const double coast_velocity = profile.phase_start_velocities[2];
    return {profile.phase_start_positions[2] - coast_velocity * (start.to_go - last_ramp), coast_velocity, 0.0};
  }
  const double end_velocity = profile.phase_start_velocities[3], to_go = start.to_go;
  return {profile.phase_start_positions[3] - end_velocity * to_go + 0.5 * acceleration * to_go * to_go,
          end_velocity - acceleration * to_go, acceleration};
}

}  // namespace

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
  std::vector<Breakpoint> breakpoints{{0.0, duration, false}, {duration, 0.0, true}};
  for (const BangCoastBangProfile& profile : profiles) {
    const double first_switch = std::clamp(profile.phase_start_times[1], 0.0, duration);
    const double last_ramp = std::clamp(profile.phase_durations[2], 0.0, duration);
    breakpoints.push_back({first_switch, duration - first_switch, false});
    breakpoints.push_back({duration - last_ramp, last_ramp, true});
  }
  // Late switches can round to the same time (a 5.8e-11-s last ramp at 1.7e10 s); their times to go keep them in order.
  std::sort(breakpoints.begin(), breakpoints.end(), [](const Breakpoint& a, const Breakpoint& b) {
    return a.time < b.time || (a.time == b.time && a.to_go > b.to_go);
  });

  Trajectory trajectory(joint_count);
  Eigen::VectorXd position(joint_count), velocity(joint_count), acceleration(joint_count);
  // Speeds up to this are the profiles' own: their rounding is what a left-out piece may change.
  double speed_scale = 0.0;
  for (const BangCoastBangProfile& profile : profiles)
    for (const double speed : profile.phase_start_velocities) speed_scale = std::max(speed_scale, std::abs(speed));
  Breakpoint piece_start = breakpoints.front();
  for (std::size_t k = 1; k < breakpoints.size(); ++k) {
    const Breakpoint& piece_end = k + 1 == breakpoints.size() ? Breakpoint{duration, 0.0, true} : breakpoints[k];
    const double piece_length = piece_duration(piece_start, piece_end);
    if (!(piece_length > 0.0)) continue;
    for (int joint = 0; joint < joint_count; ++joint) {
      const int phase = phase_of_piece(profiles[joint], piece_start, piece_end, duration);
      const ProfileState start = state_at_piece_start(profiles[joint], piece_start, phase);
      position(joint) = start_positions(joint) + start.position;
      velocity(joint) = start.velocity;
      acceleration(joint) = start.acceleration;
    }
    const double speed_change = acceleration.cwiseAbs().maxCoeff() * piece_length;
    if (detail::is_negligible_piece(piece_length, duration, speed_change, speed_scale)) continue;
    trajectory.append_piece(piece_length, constant_acceleration_piece(position, velocity, acceleration));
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
