#include "toptraj/blended_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "model/number_format.hpp"

namespace toptraj {
namespace {

std::string indexed(const std::string& field, int index) { return field + "[" + std::to_string(index) + "]"; }

Eigen::VectorXd velocity_or_zero(const Eigen::VectorXd& velocity, int joints) {
  return velocity.size() == 0 ? Eigen::VectorXd::Zero(joints) : velocity;
}

/// Unit vector along `vector`; along `fallback` when `vector` is zero, and along joint 0 when both are.
Eigen::VectorXd unit_direction(const Eigen::VectorXd& vector, const Eigen::VectorXd& fallback) {
  if (const double norm = vector.norm(); norm > 0.0 && std::isfinite(norm)) return vector / norm;
  if (const double norm = fallback.norm(); norm > 0.0 && std::isfinite(norm)) return fallback / norm;
  Eigen::VectorXd first_joint = Eigen::VectorXd::Zero(vector.size());
  first_joint(0) = 1.0;
  return first_joint;
}

/// Fills direction-dependent limits: the path speed and acceleration at which the first joint reaches its limit.
void set_line_limits(SegmentLine& line, const JointLimits& limits) {
  line.speed_limit = std::numeric_limits<double>::infinity();
  line.acceleration_limit = std::numeric_limits<double>::infinity();
  for (int j = 0; j < line.direction.size(); ++j) {
    const double share = std::abs(line.direction(j));
    if (share == 0.0) continue;
    line.speed_limit = std::min(line.speed_limit, limits.velocity(j) / share);
    line.acceleration_limit = std::min(line.acceleration_limit, limits.acceleration(j) / share);
  }
}

/// The timing of one segment's bang-coast-bang profile (§3, eqs. 23-30) along its line.
struct SegmentTiming {
  double entry_speed = 0.0;         // [rad/s]
  double exit_speed = 0.0;          // [rad/s]
  double start_share = 0.0;         // [rad] line length inside the corner blend at the segment's start
  double end_share = 0.0;           // [rad] line length inside the corner blend at its end
  double remaining_length = 0.0;    // [rad] line length minus both shares
  double ramp_up_duration = 0.0;    // [s]
  double ramp_down_duration = 0.0;  // [s]
  double ramp_up_length = 0.0;      // [rad] eq. 24
  double ramp_down_length = 0.0;    // [rad] eq. 26
  double coast_duration = 0.0;      // [s] eq. 29, clamped at 0
  double ramp_length_excess = 0.0;  // [rad] ramps minus remaining length; > 0 means the ramps do not fit

  double duration() const { return ramp_up_duration + coast_duration + ramp_down_duration; }
};

SegmentTiming segment_timing(const BlendedPlan& plan, const SegmentLine& line, int segment) {
  const int segment_count = static_cast<int>(plan.segments.size());
  const SegmentProfile& profile = plan.segments[segment];
  SegmentTiming timing;
  timing.entry_speed = segment_entry_speed(plan, segment);
  timing.exit_speed = segment_exit_speed(plan, segment);
  if (segment > 0) timing.start_share = plan.corners[segment - 1].exit_speed * plan.corners[segment - 1].duration / 2.0;
  if (segment + 1 < segment_count) timing.end_share = plan.corners[segment].entry_speed * plan.corners[segment].duration / 2.0;
  timing.remaining_length = line.length - timing.start_share - timing.end_share;

  const double peak = profile.peak_speed;
  const double acceleration = profile.ramp_acceleration;
  if (peak > timing.entry_speed) {
    timing.ramp_up_duration = (peak - timing.entry_speed) / acceleration;
    timing.ramp_up_length = timing.ramp_up_duration * (peak + timing.entry_speed) / 2.0;
  }
  if (peak > timing.exit_speed) {
    timing.ramp_down_duration = (peak - timing.exit_speed) / acceleration;
    timing.ramp_down_length = timing.ramp_down_duration * (peak + timing.exit_speed) / 2.0;
  }
  const double coast_length = timing.remaining_length - timing.ramp_up_length - timing.ramp_down_length;
  timing.ramp_length_excess = -coast_length;
  if (peak > 0.0 && coast_length > 0.0) timing.coast_duration = coast_length / peak;
  return timing;
}

/// Problems that make a plan impossible to evaluate at all (sizes, signs, non-finite values), or empty.
std::string structural_inconsistency(const Problem& problem, const BlendedPlan& plan) {
  const int waypoints = problem.waypoint_count();
  if (waypoints < 2) return "problem.waypoints: need at least 2 waypoints, got " + std::to_string(waypoints);
  if (static_cast<int>(plan.segments.size()) != waypoints - 1)
    return "plan.segments: expected " + std::to_string(waypoints - 1) + " (one per segment), got " +
           std::to_string(plan.segments.size());
  if (static_cast<int>(plan.corners.size()) != waypoints - 2)
    return "plan.corners: expected " + std::to_string(waypoints - 2) + " (one per interior waypoint), got " +
           std::to_string(plan.corners.size());
  // Field names are built only for a failure: a plan is checked often (blend-opt: every candidate and answer).
  auto non_negative = [](const auto& field, const char* member, double value) -> std::string {
    if (std::isfinite(value) && value >= 0.0) return "";
    return field() + member + ": must be finite and >= 0, got " + detail::format_number(value);
  };
  for (const auto& [name, blend] : {std::pair<const char*, const BoundaryBlend*>{"plan.start", &plan.start},
                                    std::pair<const char*, const BoundaryBlend*>{"plan.end", &plan.end}}) {
    const auto field = [name = name] { return std::string(name); };
    if (auto why = non_negative(field, ".duration", blend->duration); !why.empty()) return why;
    if (auto why = non_negative(field, ".speed", blend->speed); !why.empty()) return why;
  }
  for (int k = 0; k < static_cast<int>(plan.corners.size()); ++k) {
    const auto field = [k] { return indexed("plan.corners", k); };
    if (auto why = non_negative(field, ".entry_speed", plan.corners[k].entry_speed); !why.empty()) return why;
    if (auto why = non_negative(field, ".exit_speed", plan.corners[k].exit_speed); !why.empty()) return why;
    if (auto why = non_negative(field, ".duration", plan.corners[k].duration); !why.empty()) return why;
  }
  for (int i = 0; i < static_cast<int>(plan.segments.size()); ++i) {
    const auto field = [i] { return indexed("plan.segments", i); };
    const SegmentProfile& profile = plan.segments[i];
    if (auto why = non_negative(field, ".peak_speed", profile.peak_speed); !why.empty()) return why;
    if (auto why = non_negative(field, ".ramp_acceleration", profile.ramp_acceleration); !why.empty()) return why;
    const bool ramps = profile.peak_speed > segment_entry_speed(plan, i) || profile.peak_speed > segment_exit_speed(plan, i);
    if (ramps && !(profile.ramp_acceleration > 0.0))
      return field() + ".ramp_acceleration: must be > 0 when the segment changes speed, got " +
             detail::format_number(profile.ramp_acceleration);
  }
  return "";
}

/// True when value exceeds bound by more than the relative slack.
bool exceeds(double value, double bound, double slack) { return value > bound * (1.0 + slack); }

/// Checks a velocity change from `from` to `to` over `duration` against the limits (a constant-acceleration
/// blend: the accelerations are |dv_j| / duration and the speeds peak at the ends). `field()` names the blend.
template <class FieldName>
std::string velocity_change_inconsistency(const FieldName& field, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                          double duration, const JointLimits& limits, double slack) {
  const Eigen::VectorXd change = to - from;
  const double scale = std::max({1.0, from.norm(), to.norm()});
  if (duration == 0.0) {
    if (change.norm() > slack * scale)
      return field() + ".duration: 0, but the velocity changes by " + detail::format_number(change.norm()) + " rad/s";
    return "";
  }
  for (int j = 0; j < change.size(); ++j) {
    const double acceleration = std::abs(change(j)) / duration;
    if (exceeds(acceleration, limits.acceleration(j), slack))
      return field() + ": joint " + std::to_string(j) + " accelerates at " + detail::format_number(acceleration) +
             " rad/s^2, above its limit " + detail::format_number(limits.acceleration(j));
    for (double speed : {std::abs(from(j)), std::abs(to(j))})
      if (exceeds(speed, limits.velocity(j), slack))
        return field() + ": joint " + std::to_string(j) + " moves at " + detail::format_number(speed) +
               " rad/s, above its limit " + detail::format_number(limits.velocity(j));
  }
  return "";
}

}  // namespace

std::vector<SegmentLine> segment_lines(const Problem& problem, const BlendedPlan& plan) {
  const int segment_count = problem.segment_count();
  const int joints = problem.joint_count();
  if (segment_count < 1)
    throw std::invalid_argument("problem.waypoints: need at least 2 waypoints, got " +
                                std::to_string(problem.waypoint_count()));
  const Eigen::VectorXd start_velocity = velocity_or_zero(problem.start_velocity, joints);
  const Eigen::VectorXd end_velocity = velocity_or_zero(problem.end_velocity, joints);
  const double start_duration = plan.start.duration, end_duration = plan.end.duration;

  std::vector<SegmentLine> lines(segment_count);
  for (int i = 0; i < segment_count; ++i) {
    SegmentLine& line = lines[i];
    line.start_point = problem.waypoint(i);
    line.end_point = problem.waypoint(i + 1);
    const Eigen::VectorXd chord = line.end_point - line.start_point;
    line.direction = unit_direction(chord, chord);
    line.length = chord.norm();
  }
  // A boundary blend moves the first (last) line's start (end) to the blend's end (beginning); the line stays
  // parallel to the waypoint-to-waypoint vector minus the boundary velocity's drift v * duration / 2, so the
  // path still meets the waypoint. Length = |that vector| - speed * duration / 2 (negative: inconsistent).
  const Eigen::VectorXd first = problem.waypoint(0), last = problem.waypoint(segment_count);
  if (segment_count == 1) {
    const Eigen::VectorXd along = last - first - start_velocity * start_duration / 2.0 - end_velocity * end_duration / 2.0;
    SegmentLine& line = lines[0];
    line.direction = unit_direction(along, last - first);
    line.start_point = first + (start_velocity + plan.start.speed * line.direction) * start_duration / 2.0;
    line.end_point = last - (end_velocity + plan.end.speed * line.direction) * end_duration / 2.0;
    line.length = along.norm() - plan.start.speed * start_duration / 2.0 - plan.end.speed * end_duration / 2.0;
  } else {
    SegmentLine& head = lines.front();
    const Eigen::VectorXd head_along = head.end_point - first - start_velocity * start_duration / 2.0;
    head.direction = unit_direction(head_along, head.end_point - first);
    head.start_point = first + (start_velocity + plan.start.speed * head.direction) * start_duration / 2.0;
    head.length = head_along.norm() - plan.start.speed * start_duration / 2.0;

    SegmentLine& tail = lines.back();
    const Eigen::VectorXd tail_along = last - tail.start_point - end_velocity * end_duration / 2.0;
    tail.direction = unit_direction(tail_along, last - tail.start_point);
    tail.end_point = last - (end_velocity + plan.end.speed * tail.direction) * end_duration / 2.0;
    tail.length = tail_along.norm() - plan.end.speed * end_duration / 2.0;
  }
  for (SegmentLine& line : lines) set_line_limits(line, problem.limits);
  return lines;
}

double segment_entry_speed(const BlendedPlan& plan, int segment) {
  const int segment_count = static_cast<int>(plan.segments.size());
  if (segment < 0 || segment >= segment_count)
    throw std::invalid_argument("segment: must be in [0, " + std::to_string(segment_count) + "), got " +
                                std::to_string(segment));
  return segment == 0 ? plan.start.speed : plan.corners.at(segment - 1).exit_speed;
}

double segment_exit_speed(const BlendedPlan& plan, int segment) {
  const int segment_count = static_cast<int>(plan.segments.size());
  if (segment < 0 || segment >= segment_count)
    throw std::invalid_argument("segment: must be in [0, " + std::to_string(segment_count) + "), got " +
                                std::to_string(segment));
  return segment + 1 == segment_count ? plan.end.speed : plan.corners.at(segment).entry_speed;
}

double plan_duration(const Problem& problem, const BlendedPlan& plan) {
  if (const std::string why = structural_inconsistency(problem, plan); !why.empty()) throw std::invalid_argument(why);
  const std::vector<SegmentLine> lines = segment_lines(problem, plan);
  double duration = plan.start.duration + plan.end.duration;
  for (const CornerBlend& corner : plan.corners) duration += corner.duration;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) duration += segment_timing(plan, lines[i], i).duration();
  return duration;
}

std::string plan_inconsistency(const Problem& problem, const BlendedPlan& plan, double slack) {
  if (std::string why = structural_inconsistency(problem, plan); !why.empty()) return why;
  const int joints = problem.joint_count();
  const std::vector<SegmentLine> lines = segment_lines(problem, plan);
  const int segment_count = static_cast<int>(lines.size());
  const JointLimits& limits = problem.limits;
  const double length_scale = std::max(1.0, (problem.waypoints.col(0) - problem.waypoints.col(segment_count)).norm());

  // The boundary blends first: they place the first and last lines.
  const struct {
    const char* field;
    const BoundaryBlend& blend;
    Eigen::VectorXd boundary_velocity, line_velocity;
  } boundaries[] = {
      {"plan.start", plan.start, velocity_or_zero(problem.start_velocity, joints), plan.start.speed * lines.front().direction},
      {"plan.end", plan.end, velocity_or_zero(problem.end_velocity, joints), plan.end.speed * lines.back().direction},
  };
  for (const auto& boundary : boundaries) {
    const auto field = [&boundary] { return std::string(boundary.field); };
    if (boundary.boundary_velocity.isZero(0.0)) {
      if (boundary.blend.duration != 0.0 || boundary.blend.speed != 0.0)
        return field() + ": a rest boundary has no blend, got duration " + detail::format_number(boundary.blend.duration) +
               " s and speed " + detail::format_number(boundary.blend.speed) + " rad/s";
      continue;
    }
    if (auto why = velocity_change_inconsistency(field, boundary.boundary_velocity, boundary.line_velocity,
                                                 boundary.blend.duration, limits, slack);
        !why.empty())
      return why;
  }
  for (int i = 0; i < segment_count; ++i) {
    const auto field = [i] { return indexed("plan.segments", i); };
    const SegmentLine& line = lines[i];
    const SegmentProfile& profile = plan.segments[i];
    const SegmentTiming timing = segment_timing(plan, line, i);
    const double length_slack = slack * std::max(length_scale, line.length);
    if (line.length < -length_slack)
      return field() + ": the boundary blend overruns the segment, its line length is " + detail::format_number(line.length) + " rad";
    if (exceeds(timing.entry_speed, profile.peak_speed, slack) || exceeds(timing.exit_speed, profile.peak_speed, slack))
      return field() + ".peak_speed: " + detail::format_number(profile.peak_speed) + " is below the entry speed " +
             detail::format_number(timing.entry_speed) + " or the exit speed " + detail::format_number(timing.exit_speed);
    if (exceeds(profile.peak_speed, line.speed_limit, slack))
      return field() + ".peak_speed: " + detail::format_number(profile.peak_speed) + " exceeds the line's speed limit " +
             detail::format_number(line.speed_limit);
    if (exceeds(profile.ramp_acceleration, line.acceleration_limit, slack))
      return field() + ".ramp_acceleration: " + detail::format_number(profile.ramp_acceleration) +
             " exceeds the line's acceleration limit " + detail::format_number(line.acceleration_limit);
    if (timing.remaining_length < -length_slack)
      return field() + ": the corner blends' shares exceed the line length by " + detail::format_number(-timing.remaining_length) + " rad";
    if (timing.ramp_length_excess > length_slack)
      return field() + ": the ramps need " + detail::format_number(timing.ramp_length_excess) + " rad more than the " +
             detail::format_number(timing.remaining_length) + " rad left between the blends";
    if (profile.peak_speed == 0.0 && timing.remaining_length > length_slack)
      return field() + ".peak_speed: 0, but " + detail::format_number(timing.remaining_length) + " rad are left to cover";
  }

  for (int k = 0; k < static_cast<int>(plan.corners.size()); ++k) {
    const auto field = [k] { return indexed("plan.corners", k); };
    const CornerBlend& corner = plan.corners[k];
    const Eigen::VectorXd incoming = corner.entry_speed * lines[k].direction;
    const Eigen::VectorXd outgoing = corner.exit_speed * lines[k + 1].direction;
    if (auto why = velocity_change_inconsistency(field, incoming, outgoing, corner.duration, limits, slack); !why.empty())
      return why;
    const double deviation = (outgoing - incoming).norm() * corner.duration / 8.0;  // at the blend's middle
    if (deviation > problem.tolerance + slack * length_scale)
      return field() + ": cuts waypoint " + std::to_string(k + 1) + " by " + detail::format_number(deviation) +
             " rad, more than the tolerance " + detail::format_number(problem.tolerance);
  }

  return "";
}

Trajectory build_trajectory(const Problem& problem, const BlendedPlan& plan) {
  if (const std::string why = structural_inconsistency(problem, plan); !why.empty()) throw std::invalid_argument(why);
  const int joints = problem.joint_count();
  const int segment_count = problem.segment_count();
  const std::vector<SegmentLine> lines = segment_lines(problem, plan);
  const Eigen::VectorXd start_velocity = velocity_or_zero(problem.start_velocity, joints);
  const Eigen::VectorXd end_velocity = velocity_or_zero(problem.end_velocity, joints);

  Trajectory trajectory(joints);
  // Every piece starts at a point computed from the waypoints and lines, never from the previous piece's end.
  auto append = [&](double duration, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                    const Eigen::VectorXd& acceleration) {
    if (!(duration > 0.0)) return;  // zero-length pieces are skipped
    trajectory.append_piece(duration, constant_acceleration_piece(position, velocity, acceleration));
  };
  std::vector<double> waypoint_times(segment_count + 1, 0.0);

  if (plan.start.duration > 0.0) {
    const Eigen::VectorXd line_velocity = plan.start.speed * lines.front().direction;
    append(plan.start.duration, problem.waypoint(0), start_velocity, (line_velocity - start_velocity) / plan.start.duration);
  }
  for (int i = 0; i < segment_count; ++i) {
    const SegmentLine& line = lines[i];
    const SegmentTiming timing = segment_timing(plan, line, i);
    const double peak = plan.segments[i].peak_speed;
    const Eigen::VectorXd ramp = plan.segments[i].ramp_acceleration * line.direction;
    append(timing.ramp_up_duration, line.start_point + timing.start_share * line.direction,
           timing.entry_speed * line.direction, ramp);
    append(timing.coast_duration, line.start_point + (timing.start_share + timing.ramp_up_length) * line.direction,
           peak * line.direction, Eigen::VectorXd::Zero(joints));
    append(timing.ramp_down_duration, line.end_point - (timing.end_share + timing.ramp_down_length) * line.direction,
           peak * line.direction, -ramp);
    if (i + 1 == segment_count) break;

    const CornerBlend& corner = plan.corners[i];
    const Eigen::VectorXd incoming = corner.entry_speed * line.direction;
    const Eigen::VectorXd outgoing = corner.exit_speed * lines[i + 1].direction;
    waypoint_times[i + 1] = trajectory.duration() + corner.duration / 2.0;
    if (corner.duration > 0.0)
      append(corner.duration, problem.waypoint(i + 1) - incoming * corner.duration / 2.0, incoming,
             (outgoing - incoming) / corner.duration);
  }
  if (plan.end.duration > 0.0) {
    const Eigen::VectorXd line_velocity = plan.end.speed * lines.back().direction;
    append(plan.end.duration, lines.back().end_point, line_velocity, (end_velocity - line_velocity) / plan.end.duration);
  }
  waypoint_times[segment_count] = trajectory.duration();
  trajectory.set_waypoint_times(std::move(waypoint_times));
  return trajectory;
}

}  // namespace toptraj
