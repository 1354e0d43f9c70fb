// Time and phase synchronization of bang-coast-bang profiles (§4).

#include "toptraj/synchronization.hpp"

#include "laws/bang_coast_bang_detail.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace toptraj {
namespace {

// A velocity counts as parallel to the displacement when its component across it is below this fraction of it.
constexpr double kParallelTolerance = 1e-12;
// Joints handled without allocation by time_synchronize().
constexpr std::size_t kStackJoints = 16;

std::string indexed(const char* field, Eigen::Index joint) { return std::string(field) + "[" + std::to_string(joint) + "]"; }

[[noreturn]] void throw_bad_value(const std::string& field, const std::string& requirement, double value) {
  std::ostringstream message;
  message.precision(17);
  message << field << ": " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

void check_size(const char* field, Eigen::Index size, Eigen::Index joint_count) {
  if (size != joint_count)
    throw std::invalid_argument(std::string(field) + ": has " + std::to_string(size) + " entries, expected " +
                                std::to_string(joint_count) + " (one per joint)");
}

// Sizes, finiteness, positive limits and boundary speeds within the limits (rounding of 1e-12 allowed).
void validate_ends(const SegmentEnds& ends, const JointLimits& limits) {
  const Eigen::Index joint_count = limits.velocity.size();
  if (joint_count < 1) throw std::invalid_argument("limits.velocity: is empty, expected one entry per joint");
  check_size("limits.acceleration", limits.acceleration.size(), joint_count);
  check_size("ends.start_position", ends.start_position.size(), joint_count);
  check_size("ends.end_position", ends.end_position.size(), joint_count);
  check_size("ends.start_velocity", ends.start_velocity.size(), joint_count);
  check_size("ends.end_velocity", ends.end_velocity.size(), joint_count);
  for (Eigen::Index j = 0; j < joint_count; ++j) {
    if (!(limits.velocity(j) > 0.0) || !std::isfinite(limits.velocity(j)))
      throw_bad_value(indexed("limits.velocity", j), "must be finite and > 0", limits.velocity(j));
    if (!(limits.acceleration(j) > 0.0) || !std::isfinite(limits.acceleration(j)))
      throw_bad_value(indexed("limits.acceleration", j), "must be finite and > 0", limits.acceleration(j));
    if (!std::isfinite(ends.start_position(j))) throw_bad_value(indexed("ends.start_position", j), "must be finite", ends.start_position(j));
    if (!std::isfinite(ends.end_position(j))) throw_bad_value(indexed("ends.end_position", j), "must be finite", ends.end_position(j));
    const double speed_bound = limits.velocity(j) * (1.0 + 1e-12);
    if (!(std::abs(ends.start_velocity(j)) <= speed_bound))
      throw_bad_value(indexed("ends.start_velocity", j), "must be within +-limits.velocity " + std::to_string(limits.velocity(j)),
                      ends.start_velocity(j));
    if (!(std::abs(ends.end_velocity(j)) <= speed_bound))
      throw_bad_value(indexed("ends.end_velocity", j), "must be within +-limits.velocity " + std::to_string(limits.velocity(j)),
                      ends.end_velocity(j));
  }
}

BangCoastBangInput joint_input(const SegmentEnds& ends, const JointLimits& limits, Eigen::Index joint) {
  return {ends.end_position(joint) - ends.start_position(joint), ends.start_velocity(joint), ends.end_velocity(joint),
          limits.velocity(joint), limits.acceleration(joint)};
}

// Path speed of `velocity` along the unit `direction`, or an error when it is not parallel to it and pointing along it.
Status path_speed(const char* field, const Eigen::VectorXd& velocity, const Eigen::VectorXd& direction, double& speed) {
  speed = velocity.dot(direction);
  const double magnitude = velocity.norm();
  const double across = (velocity - speed * direction).norm();
  if (!(across <= kParallelTolerance * magnitude))
    return Status::error(std::string(field) + " is not parallel to the displacement (component across it " +
                         std::to_string(across) + " rad/s)");
  if (speed < -kParallelTolerance * magnitude)
    return Status::error(std::string(field) + " points away from the end position (path speed " + std::to_string(speed) + " rad/s)");
  speed = std::max(speed, 0.0);
  return Status::ok();
}

}  // namespace

double synchronized_duration(std::span<const FeasibleDurations> joints) {
  double duration = 0.0;
  for (const FeasibleDurations& joint : joints) duration = std::max(duration, joint.minimum);
  // The duration only grows and passes each blocked interval at most once, so joints.size() + 1 passes suffice.
  for (std::size_t pass = 0; pass <= joints.size(); ++pass) {
    bool moved = false;
    for (const FeasibleDurations& joint : joints) {
      const double earliest = joint.earliest_feasible(duration);
      if (earliest > duration) {
        duration = earliest;
        moved = true;
      }
    }
    if (!moved) break;
  }
  return duration;
}

double time_synchronize(std::span<const BangCoastBangInput> joints, std::span<BangCoastBangProfile> profiles) {
  if (profiles.size() != joints.size())
    throw std::invalid_argument("time_synchronize: profiles has " + std::to_string(profiles.size()) + " entries, expected " +
                                std::to_string(joints.size()));
  // Each joint validated once; its clamped input and feasible set kept on the stack for up to kStackJoints joints.
  std::array<BangCoastBangInput, kStackJoints> inputs_on_stack;
  std::array<FeasibleDurations, kStackJoints> durations_on_stack;
  std::vector<BangCoastBangInput> inputs_on_heap;
  std::vector<FeasibleDurations> durations_on_heap;
  std::span<BangCoastBangInput> checked(inputs_on_stack.data(), std::min(joints.size(), kStackJoints));
  std::span<FeasibleDurations> durations(durations_on_stack.data(), std::min(joints.size(), kStackJoints));
  if (joints.size() > kStackJoints) {
    inputs_on_heap.resize(joints.size());
    durations_on_heap.resize(joints.size());
    checked = inputs_on_heap;
    durations = durations_on_heap;
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    checked[j] = detail::checked_input(joints[j]);
    durations[j] = detail::feasible_durations_of_checked(checked[j]);
  }
  const double duration = synchronized_duration(durations);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    std::optional<BangCoastBangProfile> profile = detail::profile_for_checked_duration(checked[j], duration);
    // The duration is feasible for every joint by construction; a miss is a bug in the law.
    if (!profile)
      throw std::logic_error("time_synchronize: joint " + std::to_string(j) + " has no profile of the common duration " +
                             std::to_string(duration) + " s (internal error)");
    profiles[j] = *profile;
  }
  return duration;
}

TimeSynchronization synchronize_in_time(const SegmentEnds& ends, const JointLimits& limits) {
  validate_ends(ends, limits);
  const Eigen::Index joint_count = limits.velocity.size();
  std::vector<BangCoastBangInput> inputs;
  inputs.reserve(static_cast<std::size_t>(joint_count));
  for (Eigen::Index j = 0; j < joint_count; ++j) inputs.push_back(joint_input(ends, limits, j));
  TimeSynchronization result;
  result.profiles.resize(inputs.size());
  result.duration = time_synchronize(inputs, result.profiles);
  result.trajectory = profiles_to_trajectory(result.profiles, ends.start_position);
  return result;
}

PhaseSynchronization synchronize_in_phase(const SegmentEnds& ends, const JointLimits& limits) {
  validate_ends(ends, limits);
  PhaseSynchronization result;
  const Eigen::VectorXd displacement = ends.end_position - ends.start_position;
  result.length = displacement.norm();
  if (!(result.length > 0.0)) {
    result.status = Status::error("the displacement is zero: there is no line to move along");
    return result;
  }
  result.direction = displacement / result.length;
  double start_speed = 0.0, end_speed = 0.0;
  if (Status status = path_speed("start velocity", ends.start_velocity, result.direction, start_speed); !status) {
    result.status = status;
    return result;
  }
  if (Status status = path_speed("end velocity", ends.end_velocity, result.direction, end_speed); !status) {
    result.status = status;
    return result;
  }

  // Path limits of the line: joint j moves u_j times the path coordinate (§4).
  double velocity_limit = std::numeric_limits<double>::infinity(), acceleration_limit = velocity_limit;
  for (Eigen::Index j = 0; j < result.direction.size(); ++j) {
    const double share = std::abs(result.direction(j));
    if (share == 0.0) continue;
    velocity_limit = std::min(velocity_limit, limits.velocity(j) / share);
    acceleration_limit = std::min(acceleration_limit, limits.acceleration(j) / share);
  }
  result.path_velocity_limit = velocity_limit;
  result.path_acceleration_limit = acceleration_limit;
  // A boundary velocity at its joint's limit and parallel to the line within kParallelTolerance can have a path
  // speed above the line's limit by about that tolerance (soak 9/852189: 1.007e-12 relative, above the law's
  // 1e-12 slack). Each joint then moves at most that rounding away from the given velocity.
  start_speed = std::min(start_speed, velocity_limit);
  end_speed = std::min(end_speed, velocity_limit);
  result.path_profile = minimum_time_profile({result.length, start_speed, end_speed, velocity_limit, acceleration_limit});

  const double duration = result.path_profile.duration();
  result.trajectory = Trajectory(static_cast<int>(result.direction.size()));
  for (int phase = 0; phase < 3; ++phase) {
    const double phase_duration = result.path_profile.phase_durations[phase];
    const double speed_change = std::abs(result.path_profile.phase_accelerations[phase]) * phase_duration;
    if (detail::is_negligible_piece(phase_duration, duration, speed_change, velocity_limit)) continue;
    if (!(phase_duration > 0.0)) continue;
    const Eigen::VectorXd position = ends.start_position + result.path_profile.phase_start_positions[phase] * result.direction;
    const Eigen::VectorXd velocity = result.path_profile.phase_start_velocities[phase] * result.direction;
    const Eigen::VectorXd acceleration = result.path_profile.phase_accelerations[phase] * result.direction;
    result.trajectory.append_piece(phase_duration, constant_acceleration_piece(position, velocity, acceleration));
  }
  return result;
}

}  // namespace toptraj
