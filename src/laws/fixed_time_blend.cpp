#include "toptraj/fixed_time_blend.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "toptraj/polynomial.hpp"
#include "toptraj/trajectory_check.hpp"
#include "model/number_format.hpp"

namespace toptraj {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Relative change of a speed or window below which a re-timing round counts as having changed nothing.
constexpr double kSettledChange = 1e-12;
/// The same for a blend window (see set_window).
constexpr double kWindowSettledChange = 1e-9;
/// Relative margin added when a blend from a moving start (or into a moving end) must be lengthened.
constexpr double kMovingWindowMargin = 1e-3;
/// [rad] a corner whose blend cuts it by less than this at the window it would have without the cut passes its
/// waypoint (the rounding of a straight pass). Judged at that window, which the speeds alone fix, and not at the
/// current one: with the current window, a tolerance below this made a corner's window swing between the cut's
/// window (whose cut is then below this) and the predefined one, and the re-timing never settled.
constexpr double kRoundingCut = 1e-12;
/// Relative length under which a line counts as degenerate (its direction is then taken from the waypoints).
constexpr double kDegenerateLength = 1e-14;
/// A passed corner is tried as a stop when its slower segment runs below this share of its speed limit.
constexpr double kSlowPassShare = 0.9;
/// At most this many corners are tried as stops (each try re-times the whole path).
constexpr int kMaxStopTrials = 16;
/// Up to this many waypoints a stop trial re-times from the speed limits (shorter results: 1.05 against 1.23
/// times trapezoid-stop on random problems); above it, from the settled plan (6x faster at 10,000 waypoints).
constexpr int kFreshTrialWaypoints = 200;

/// What happens at one waypoint.
struct Junction {
  bool stop = false;         ///< at rest here (or a boundary): arrival and departure blends instead of a corner
  Eigen::VectorXd velocity;  ///< [rad/s] velocity at the waypoint when `stop` (start, end or zero)
  double half_time = 0.0;    ///< [s] corner: half window h_k
  double arrival_time = 0.0;    ///< [s] stop: duration of the arrival blend (not at the first waypoint)
  double departure_time = 0.0;  ///< [s] stop: duration of the departure blend (not at the last waypoint)
};

/// The straight line segment i runs on, between its virtual ends A_i and B_i.
struct Line {
  Eigen::VectorXd start_point;  ///< [rad] A_i = w_i (+ v_i T_dep / 2 at a moving start)
  Eigen::VectorXd end_point;    ///< [rad] B_i = w_(i+1) (- v_(i+1) T_arr / 2 at a moving end)
  Eigen::VectorXd direction;    ///< unit vector from A_i to B_i
  double length = 0.0;          ///< [rad] |B_i - A_i|
  double speed_limit = 0.0;     ///< [rad/s] min_j vmax_j / |direction_j| (§4)
};

struct Plan {
  std::vector<Junction> junctions;  ///< one per waypoint
  std::vector<double> speeds;       ///< [rad/s] one per segment
  std::vector<Line> lines;          ///< one per segment, kept in step with the boundary windows
  std::vector<char> dirty;          ///< per waypoint: something around it changed, re-check it next round
};

/// A blend from one constant velocity to another over `duration`: the quintic of eq. 22 with zero accelerations at
/// both ends over the distance such a blend covers, (v0 + v1) T / 2. Its velocity is the smoothstep
/// v0 + (v1 - v0) (3 s^2 - 2 s^3), s = tau / T, so its coefficients follow from v1 - v0 alone. The distance is not
/// taken as a difference of positions: far from the origin, over a short blend, that difference's rounding bent
/// the velocity past a limit that both ends sit at (soak seed 9, problem 192109: positions of ~1e2 rad, blends
/// of 3e-5 rad, 1 + 2.9e-9 of joint 1's limit).
PieceCoefficients velocity_blend_piece(const Eigen::VectorXd& start_position, const Eigen::VectorXd& start_velocity,
                                       const Eigen::VectorXd& end_velocity, double duration) {
  PieceCoefficients piece = PieceCoefficients::Zero(start_position.size(), kMaxPieceDegree + 1);
  const Eigen::VectorXd change = end_velocity - start_velocity;
  piece.col(0) = start_position;
  piece.col(1) = start_velocity;
  piece.col(3) = change / (duration * duration);
  piece.col(4) = -change / (2.0 * duration * duration * duration);
  return piece;
}

std::array<double, kMaxPieceDegree + 1> joint_coefficients(const PieceCoefficients& piece, Eigen::Index joint) {
  std::array<double, kMaxPieceDegree + 1> row{};
  for (int k = 0; k <= kMaxPieceDegree; ++k) row[k] = piece(joint, k);
  return row;
}

/// Largest limit ratios of one blend (jerk 0 without a jerk limit).
struct LimitRatios {
  double velocity = 0.0;
  double acceleration = 0.0;
  double jerk = 0.0;
};

/// [s] the window a blend needs for its acceleration and jerk, from its ratios at `window`: with the end velocities
/// fixed, a blend's acceleration scales as 1 / window and its jerk as 1 / window^2.
double window_for_limits(double window, const LimitRatios& ratios) {
  return window * std::max(ratios.acceleration, std::sqrt(ratios.jerk));
}

/// [rad/s] the blend's velocities at both ends: its velocity is a smoothstep between them (header), so each
/// joint's largest |velocity| is at an end and no root search is needed for it.
struct BlendEnds {
  Eigen::VectorXd start_velocity;
  Eigen::VectorXd end_velocity;
};

/// Velocity ratio from the blend's end velocities (monotone in between); acceleration ratio exact, from the
/// roots of the jerk, and jerk ratio exact (a quadratic), on fixed-size coefficient arrays (this runs for every
/// re-checked blend of every round).
LimitRatios blend_limit_ratios(const PieceCoefficients& piece, double duration, const BlendEnds& ends,
                               const JointLimits& limits) {
  LimitRatios ratios;
  for (Eigen::Index j = 0; j < piece.rows(); ++j) {
    const double fastest_end = std::max(std::abs(ends.start_velocity(j)), std::abs(ends.end_velocity(j)));
    ratios.velocity = std::max(ratios.velocity, fastest_end / limits.velocity(j));
    std::array<double, kMaxPieceDegree - 1> acceleration{};
    for (int k = 2; k <= kMaxPieceDegree; ++k)
      acceleration[k - 2] = static_cast<double>(k - 1) * (static_cast<double>(k) * piece(j, k));
    ratios.acceleration =
        std::max(ratios.acceleration, max_abs_on_interval(acceleration, 0.0, duration) / limits.acceleration(j));
    if (limits.has_jerk()) {
      std::array<double, kMaxPieceDegree - 2> jerk{};
      for (int k = 3; k <= kMaxPieceDegree; ++k)
        jerk[k - 3] = static_cast<double>(k - 2) * (static_cast<double>(k - 1) * (static_cast<double>(k) * piece(j, k)));
      ratios.jerk = std::max(ratios.jerk, max_abs_on_interval(jerk, 0.0, duration) / limits.jerk(j));
    }
  }
  return ratios;
}

/// Exact smallest Euclidean distance between `point` and the piece over [0, duration]. It is attained at an end or
/// at an extremum of the squared distance (a polynomial of degree 10), and evaluated there from the differences
/// q_j(tau) - point_j themselves, as check_trajectory() does. The expanded square's own value is not used: its
/// terms are of the size of the blend's extent squared, so a cut of 1e-8 rad on a blend that moves 0.2 rad is lost
/// in their rounding (soak seed 9, problem 619807: 8.3e-9 rad computed, 1.1e-8 rad true, against a tolerance of
/// 8.7e-9 rad; the exact check then rejected the plan).
double piece_distance_to_point(const PieceCoefficients& piece, double duration, const Eigen::VectorXd& point) {
  std::array<double, 2 * kMaxPieceDegree + 1> squared{};
  for (Eigen::Index j = 0; j < piece.rows(); ++j) {
    auto row = joint_coefficients(piece, j);
    row[0] -= point(j);
    for (int a = 0; a <= kMaxPieceDegree; ++a)
      for (int b = 0; b <= kMaxPieceDegree; ++b) squared[a + b] += row[a] * row[b];
  }
  std::array<double, 2 * kMaxPieceDegree + 2> candidates{};
  const int count = extremum_candidates(squared, 0.0, duration, candidates);
  double nearest = kInfinity;
  for (const double tau : std::span(candidates).first(static_cast<std::size_t>(count))) {
    double squared_distance = 0.0;
    for (Eigen::Index j = 0; j < piece.rows(); ++j) {
      auto row = joint_coefficients(piece, j);
      row[0] -= point(j);
      const double difference = evaluate_polynomial(row, tau);
      squared_distance += difference * difference;
    }
    nearest = std::min(nearest, std::sqrt(squared_distance));
  }
  return nearest;
}

double path_speed_limit(const Eigen::VectorXd& direction, const JointLimits& limits) {
  double limit = kInfinity;
  for (Eigen::Index j = 0; j < direction.size(); ++j)
    if (direction(j) != 0.0) limit = std::min(limit, limits.velocity(j) / std::abs(direction(j)));
  return limit;
}

/// The line of segment i under the current boundary windows.
Line segment_line(const Problem& problem, const Plan& plan, int segment) {
  const Junction& from = plan.junctions[segment];
  const Junction& to = plan.junctions[segment + 1];
  Line line;
  line.start_point = problem.waypoint(segment);
  if (from.stop) line.start_point += from.velocity * (from.departure_time / 2.0);
  line.end_point = problem.waypoint(segment + 1);
  if (to.stop) line.end_point -= to.velocity * (to.arrival_time / 2.0);
  const Eigen::VectorXd offset = line.end_point - line.start_point;
  line.length = offset.norm();
  const Eigen::VectorXd chord = problem.waypoint(segment + 1) - problem.waypoint(segment);
  line.direction = line.length > kDegenerateLength * chord.norm() ? Eigen::VectorXd(offset / line.length)
                                                                 : Eigen::VectorXd(chord.normalized());
  line.speed_limit = path_speed_limit(line.direction, problem.limits);
  return line;
}

/// [s] how long segment i's speed is spent inside the blends at its start and end.
double time_in_blends(const Plan& plan, int segment) {
  const Junction& from = plan.junctions[segment];
  const Junction& to = plan.junctions[segment + 1];
  const double at_start = from.stop ? from.departure_time / 2.0 : from.half_time;
  const double at_end = to.stop ? to.arrival_time / 2.0 : to.half_time;
  return at_start + at_end;
}

struct TimedPiece {
  PieceCoefficients coefficients;
  double duration = 0.0;
  BlendEnds ends;  ///< blends only: velocities at both ends
};

TimedPiece corner_piece(const Problem& problem, const Plan& plan, const std::vector<Line>& lines, int waypoint) {
  const double half_time = plan.junctions[waypoint].half_time;
  const Eigen::VectorXd incoming = plan.speeds[waypoint - 1] * lines[waypoint - 1].direction;
  const Eigen::VectorXd outgoing = plan.speeds[waypoint] * lines[waypoint].direction;
  const Eigen::VectorXd corner = problem.waypoint(waypoint);
  return {velocity_blend_piece(corner - incoming * half_time, incoming, outgoing, 2.0 * half_time),
          2.0 * half_time, {incoming, outgoing}};
}

TimedPiece arrival_piece(const Problem& problem, const Plan& plan, const std::vector<Line>& lines, int waypoint) {
  const Junction& junction = plan.junctions[waypoint];
  const Line& line = lines[waypoint - 1];
  const Eigen::VectorXd line_velocity = plan.speeds[waypoint - 1] * line.direction;
  const double duration = junction.arrival_time;
  // Started back from the waypoint, so that it ends there (the line ends where the blend's second half begins).
  return {velocity_blend_piece(problem.waypoint(waypoint) - (line_velocity + junction.velocity) * (duration / 2.0),
                               line_velocity, junction.velocity, duration),
          duration, {line_velocity, junction.velocity}};
}

TimedPiece departure_piece(const Problem& problem, const Plan& plan, const std::vector<Line>& lines, int waypoint) {
  const Junction& junction = plan.junctions[waypoint];
  const Line& line = lines[waypoint];
  const Eigen::VectorXd line_velocity = plan.speeds[waypoint] * line.direction;
  const double duration = junction.departure_time;
  return {velocity_blend_piece(problem.waypoint(waypoint), junction.velocity, line_velocity, duration),
          duration, {junction.velocity, line_velocity}};
}

/// A corner's blend checked exactly under one set of inputs (the speeds and directions of its two lines; the
/// waypoint and limits are fixed), at a half window of 1 s and relative to its waypoint. With the end velocities
/// fixed, the blend over a half window h is h times that unit blend at tau / h (velocity_blend_piece), so its cut
/// scales as h, its acceleration as 1 / h and its jerk as 1 / h^2, and the windows they ask for follow from the unit
/// blend alone. They are then the same numbers whatever the current window is: computed from the current blend,
/// they moved with its rounding from round to round (most where the tolerance is tiny, the cut coming from
/// positions of the waypoints' size), and the re-timing did not settle. The rounds re-check a corner whenever a
/// neighbour changed, often with inputs that did not change, and each fresh stop trial replays the passing plan's
/// rounds away from the tried stop; a remembered check gives bit for bit the same answer as a new one.
struct CornerCheck {
  double incoming_speed = 0.0;
  double outgoing_speed = 0.0;
  Eigen::VectorXd incoming_direction;
  Eigen::VectorXd outgoing_direction;
  LimitRatios unit_ratios;  ///< at a half window of 1 s (the velocity ratio does not depend on the window)
  double unit_cut = 0.0;    ///< [rad] exact smallest distance from the unit blend to its waypoint
};

/// Remembered corner checks, the last kRememberedChecks per corner, shared by every phase of one call.
class CornerCheckMemo {
 public:
  explicit CornerCheckMemo(int waypoints) : checks_(static_cast<std::size_t>(waypoints)),
                                            next_slot_(static_cast<std::size_t>(waypoints), 0) {}

  const CornerCheck& check(const Problem& problem, const Plan& plan, int corner) {
    const double incoming_speed = plan.speeds[corner - 1], outgoing_speed = plan.speeds[corner];
    const Eigen::VectorXd& incoming_direction = plan.lines[corner - 1].direction;
    const Eigen::VectorXd& outgoing_direction = plan.lines[corner].direction;
    std::vector<CornerCheck>& remembered = checks_[corner];
    for (const CornerCheck& check : remembered)
      if (check.incoming_speed == incoming_speed && check.outgoing_speed == outgoing_speed &&
          check.incoming_direction == incoming_direction && check.outgoing_direction == outgoing_direction)
        return check;
    CornerCheck fresh;
    fresh.incoming_speed = incoming_speed;
    fresh.outgoing_speed = outgoing_speed;
    fresh.incoming_direction = incoming_direction;
    fresh.outgoing_direction = outgoing_direction;
    const Eigen::VectorXd incoming = incoming_speed * incoming_direction;
    const Eigen::VectorXd outgoing = outgoing_speed * outgoing_direction;
    constexpr double kUnitWindow = 2.0;  // [s] a half window of 1 s
    const PieceCoefficients unit = velocity_blend_piece(-incoming, incoming, outgoing, kUnitWindow);
    fresh.unit_ratios = blend_limit_ratios(unit, kUnitWindow, {incoming, outgoing}, problem.limits);
    fresh.unit_cut = piece_distance_to_point(unit, kUnitWindow, Eigen::VectorXd::Zero(problem.joint_count()));
    if (remembered.size() < kRememberedChecks) {
      remembered.push_back(std::move(fresh));
      return remembered.back();
    }
    std::size_t& slot = next_slot_[corner];
    CornerCheck& replaced = remembered[slot];
    slot = (slot + 1) % kRememberedChecks;
    replaced = std::move(fresh);
    return replaced;
  }

 private:
  static constexpr std::size_t kRememberedChecks = 32;
  std::vector<std::vector<CornerCheck>> checks_;  ///< per waypoint (corners only)
  std::vector<std::size_t> next_slot_;            ///< per waypoint: the entry replaced next once full
};

/// Lowers `speed` to `limit`; true when that is a real change.
bool lower_speed(double& speed, double limit) {
  if (!(limit < speed)) return false;
  const bool real_change = speed - limit > kSettledChange * speed;
  speed = std::max(0.0, limit);
  return real_change;
}

/// Sets a window; true when that is a real change. The threshold is looser than for speeds: a window comes from
/// an exact cut whose rounding jitters at ~1e-10 relative when the tolerance is tiny, and the neighbours need
/// no re-check for such a change (it moves a blend end by far less than the exact check's allowances).
bool set_window(double& window, double value) {
  const bool real_change = std::abs(value - window) > kWindowSettledChange * std::max(window, value);
  window = value;
  return real_change;
}

/// How the time segment i spends in one of its blends would change with its speed s': a window set by the
/// acceleration scales with the speed (it never goes below the predefined time), any other stays.
struct BlendShare {
  double floor = 0.0;         ///< [s] share that stays
  double per_speed = 0.0;     ///< [s^2/rad] share proportional to the speed
  double at(double speed) const { return std::max(floor, per_speed * speed); }
};

BlendShare blend_share(const Junction& junction, bool at_segment_start, double speed, double predefined_half_time) {
  if (junction.stop) {
    const double share = (at_segment_start ? junction.departure_time : junction.arrival_time) / 2.0;
    if (junction.velocity.cwiseAbs().maxCoeff() > 0.0 || !(speed > 0.0)) return {share, 0.0};
    return {predefined_half_time / 2.0, share / speed};
  }
  if (junction.half_time < predefined_half_time || !(speed > 0.0)) return {junction.half_time, 0.0};
  return {predefined_half_time, junction.half_time / speed};
}

/// [rad/s] the largest speed s' <= the current one at which both blend windows fit on the line:
/// s' (share_start(s') + share_end(s')) <= length. Stepping straight to length / (shares at the current speed)
/// would slow down too much when the windows shrink with the speed, so s' is found by bisection.
double room_speed_limit(const Plan& plan, int segment, double length, double predefined_half_time) {
  const double speed = plan.speeds[segment];
  const BlendShare start = blend_share(plan.junctions[segment], true, speed, predefined_half_time);
  const BlendShare end = blend_share(plan.junctions[segment + 1], false, speed, predefined_half_time);
  const auto covered = [&](double s) { return s * (start.at(s) + end.at(s)); };
  if (covered(speed) <= length) return speed;
  double feasible = length / (start.at(speed) + end.at(speed)), infeasible = speed;
  for (int step = 0; step < 100 && infeasible - feasible > kSettledChange * infeasible; ++step) {
    const double middle = 0.5 * (feasible + infeasible);
    (covered(middle) <= length ? feasible : infeasible) = middle;
  }
  return feasible;
}

/// Arrival or departure window: lengthened until the blend's acceleration and jerk hold. At rest the needed window
/// does not depend on the window (acceleration and jerk scale with 1/T and 1/T^2), so it is recomputed from the
/// speeds; with a
/// moving boundary the line's direction moves with T, so the window only grows, with a margin when it must
/// grow (kMovingWindowMargin) so that the window, the line and the speed do not creep towards each other forever.
double needed_rest_window(double window, double predefined, const LimitRatios& ratios, bool moving_boundary) {
  const double needed = window_for_limits(window, ratios);
  if (!moving_boundary) return std::max(predefined, needed);
  return needed > window ? needed * (1.0 + kMovingWindowMargin) : window;
}

/// One round of re-timing over the waypoints marked dirty; true when something changed (another round is
/// needed). A changed speed marks both ends of its segment, a changed window its waypoint and both neighbours.
bool retime_round(const Problem& problem, Plan& plan, double predefined_half_time, CornerCheckMemo& memo) {
  const int segments = problem.segment_count();
  std::vector<char> next(plan.dirty.size(), 0);
  bool changed = false;
  const auto speed_changed = [&](int segment) { next[segment] = next[segment + 1] = 1; changed = true; };
  const auto window_changed = [&](int waypoint) {
    for (int k = std::max(0, waypoint - 1); k <= std::min(segments, waypoint + 1); ++k) next[k] = 1;
    changed = true;
  };
  const auto lower = [&](int segment, double limit) {
    if (lower_speed(plan.speeds[segment], limit)) speed_changed(segment);
  };
  const auto touches_dirty = [&](int segment) { return plan.dirty[segment] || plan.dirty[segment + 1]; };

  // Constant-velocity parts: the slowest joint's speed (§4), and room on the line for both blend windows.
  for (int i = 0; i < segments; ++i) {
    if (!touches_dirty(i)) continue;
    plan.lines[i] = segment_line(problem, plan, i);
    lower(i, plan.lines[i].speed_limit);
    lower(i, room_speed_limit(plan, i, plan.lines[i].length, predefined_half_time));
  }

  // Corners: fitted, checked exactly, window and speeds adjusted.
  for (int k = 1; k < segments; ++k) {
    Junction& junction = plan.junctions[k];
    if (junction.stop || !plan.dirty[k]) continue;
    const CornerCheck& check = memo.check(problem, plan, k);
    const LimitRatios ratios = check.unit_ratios;
    if (ratios.velocity > 1.0 + kSettledChange) {  // cannot happen when both lines respect their limits: a guard
      lower(k - 1, plan.speeds[k - 1] / ratios.velocity);
      lower(k, plan.speeds[k] / ratios.velocity);
      continue;
    }
    // The windows at which the acceleration, the jerk and the cut reach their limits, from the unit blend.
    const double window_for_acceleration = ratios.acceleration;
    const double window_for_jerk = std::sqrt(ratios.jerk);
    const double window_needed = std::max(window_for_acceleration, window_for_jerk);
    const double uncut_window = std::max(predefined_half_time, window_needed);
    double window_for_cut = kInfinity;
    if (uncut_window * check.unit_cut > kRoundingCut) {
      if (problem.tolerance == 0.0) {  // a real corner with no tolerance: come to rest at the waypoint
        junction.stop = true;
        junction.velocity = Eigen::VectorXd::Zero(problem.joint_count());
        junction.arrival_time = junction.departure_time = predefined_half_time;
        junction.half_time = 0.0;
        window_changed(k);
        continue;
      }
      window_for_cut = problem.tolerance / check.unit_cut;
    }
    if (window_needed <= window_for_cut * (1.0 + kSettledChange)) {
      const double window = std::clamp(predefined_half_time, std::min(window_needed, window_for_cut), window_for_cut);
      if (set_window(junction.half_time, window)) window_changed(k);
    } else {
      // Both bind. Lowering both speeds by f scales the cut's window by 1 / f (cut ~ speed h), the acceleration's
      // by f (acceleration ~ speed / h) and the jerk's by sqrt(f) (jerk ~ speed / h^2); f makes them meet.
      const bool jerk_binds = window_for_jerk > window_for_acceleration;
      const double speed_factor = jerk_binds ? std::cbrt(std::pow(window_for_cut / window_for_jerk, 2.0))
                                             : std::sqrt(window_for_cut / window_for_acceleration);
      lower(k - 1, plan.speeds[k - 1] * speed_factor);
      lower(k, plan.speeds[k] * speed_factor);
      const double window = jerk_binds ? window_for_cut / speed_factor : std::sqrt(window_for_acceleration * window_for_cut);
      if (set_window(junction.half_time, window)) window_changed(k);
    }
  }

  // Stops and boundaries: arrival and departure windows lengthened until their acceleration holds.
  for (int k = 0; k <= segments; ++k) {
    Junction& junction = plan.junctions[k];
    if (!junction.stop || !plan.dirty[k]) continue;
    const bool moving = junction.velocity.cwiseAbs().maxCoeff() > 0.0;
    if (k > 0) {
      const TimedPiece piece = arrival_piece(problem, plan, plan.lines, k);
      const LimitRatios ratios = blend_limit_ratios(piece.coefficients, piece.duration, piece.ends, problem.limits);
      if (ratios.velocity > 1.0 + kSettledChange && !moving) lower(k - 1, plan.speeds[k - 1] / ratios.velocity);
      if (set_window(junction.arrival_time,
                     needed_rest_window(junction.arrival_time, predefined_half_time, ratios, moving)))
        window_changed(k);
    }
    if (k < segments) {
      const TimedPiece piece = departure_piece(problem, plan, plan.lines, k);
      const LimitRatios ratios = blend_limit_ratios(piece.coefficients, piece.duration, piece.ends, problem.limits);
      if (ratios.velocity > 1.0 + kSettledChange && !moving) lower(k, plan.speeds[k] / ratios.velocity);
      if (set_window(junction.departure_time,
                     needed_rest_window(junction.departure_time, predefined_half_time, ratios, moving)))
        window_changed(k);
    }
  }
  plan.dirty = std::move(next);
  return changed;
}

/// The initial plan: corners passed with the predefined half time, stops at the boundaries, where the tolerance
/// is 0 and the path turns, and where `forced_stops` says; speeds at the lines' speed limits.
Plan initial_plan(const Problem& problem, double predefined_half_time, const std::vector<bool>& forced_stops) {
  Plan plan;
  const int waypoints = problem.waypoint_count();
  plan.junctions.resize(static_cast<std::size_t>(waypoints));
  for (int k = 0; k < waypoints; ++k) {
    Junction& junction = plan.junctions[k];
    const bool boundary = k == 0 || k == waypoints - 1;
    bool turns = false;
    if (!boundary) {
      const Eigen::VectorXd incoming = (problem.waypoint(k) - problem.waypoint(k - 1)).normalized();
      const Eigen::VectorXd outgoing = (problem.waypoint(k + 1) - problem.waypoint(k)).normalized();
      turns = (outgoing - incoming).norm() > 1e-9;
    }
    junction.stop = boundary || forced_stops[k] || (problem.tolerance == 0.0 && turns);
    junction.velocity = k == 0                 ? problem.start_velocity
                        : k == waypoints - 1   ? problem.end_velocity
                                               : Eigen::VectorXd::Zero(problem.joint_count());
    if (junction.stop) {
      junction.arrival_time = k > 0 ? predefined_half_time : 0.0;
      junction.departure_time = k < waypoints - 1 ? predefined_half_time : 0.0;
    } else {
      junction.half_time = predefined_half_time;
    }
  }
  for (int i = 0; i < problem.segment_count(); ++i) {
    plan.lines.push_back(segment_line(problem, plan, i));
    plan.speeds.push_back(plan.lines.back().speed_limit);
  }
  plan.dirty.assign(static_cast<std::size_t>(waypoints), 1);
  return plan;
}

/// The trajectory of a settled plan; pieces start from the geometry, not from the previous piece's end.
Trajectory build_trajectory(const Problem& problem, const Plan& plan) {
  const std::vector<Line>& lines = plan.lines;
  const int segments = problem.segment_count();
  Trajectory trajectory(problem.joint_count());
  std::vector<double> waypoint_times(static_cast<std::size_t>(problem.waypoint_count()), 0.0);
  const auto append = [&](const TimedPiece& piece) {
    if (piece.duration > 0.0) trajectory.append_piece(piece.duration, piece.coefficients);
  };
  for (int k = 0; k <= segments; ++k) {
    const Junction& junction = plan.junctions[k];
    if (junction.stop) {
      if (k > 0) append(arrival_piece(problem, plan, lines, k));
      waypoint_times[k] = trajectory.piece_count() > 0 ? trajectory.duration() : 0.0;
      if (k < segments) append(departure_piece(problem, plan, lines, k));
    } else {
      const TimedPiece piece = corner_piece(problem, plan, lines, k);
      waypoint_times[k] = trajectory.duration() + piece.duration / 2.0;
      append(piece);
    }
    if (k == segments) break;
    const double speed = plan.speeds[k];
    const double begin_share = junction.stop ? junction.departure_time / 2.0 : junction.half_time;
    const double coast_length = lines[k].length - speed * time_in_blends(plan, k);
    if (speed > 0.0 && coast_length > 0.0) {
      const Eigen::VectorXd velocity = speed * lines[k].direction;
      append({constant_acceleration_piece(lines[k].start_point + velocity * begin_share, velocity,
                                          Eigen::VectorXd::Zero(problem.joint_count())),
              coast_length / speed, {}});
    }
  }
  trajectory.set_waypoint_times(std::move(waypoint_times));
  return trajectory;
}

/// [s] the duration build_trajectory() would give the plan, without fitting its pieces: the same piece
/// durations summed in the same order (so bit for bit the same value). The stop trials compare only this.
double plan_duration(const Plan& plan) {
  const int segments = static_cast<int>(plan.speeds.size());
  double duration = 0.0;
  const auto add = [&](double piece_duration) {
    if (piece_duration > 0.0) duration += piece_duration;
  };
  for (int k = 0; k <= segments; ++k) {
    const Junction& junction = plan.junctions[k];
    if (junction.stop) {
      if (k > 0) add(junction.arrival_time);
      if (k < segments) add(junction.departure_time);
    } else {
      add(2.0 * junction.half_time);
    }
    if (k == segments) break;
    const double speed = plan.speeds[k];
    const double coast_length = plan.lines[k].length - speed * time_in_blends(plan, k);
    if (speed > 0.0 && coast_length > 0.0) add(coast_length / speed);
  }
  return duration;
}

void validate_arguments(const Problem& problem, double blend_half_time) {
  if (!std::isfinite(blend_half_time) || !(blend_half_time > 0.0))
    throw std::invalid_argument("blend_half_time: must be finite and > 0, got " + detail::format_number(blend_half_time));
  if (const Status valid = problem.validate(); !valid) throw std::invalid_argument("problem: " + valid.message());
  for (int i = 0; i + 1 < problem.waypoint_count(); ++i)
    if (problem.waypoint(i + 1) == problem.waypoint(i))
      throw std::invalid_argument("problem.waypoints: columns " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                  " are identical (merge repeated waypoints first)");
}

/// Re-times `plan` until a round changes nothing; false when the rounds run out.
bool settle(const Problem& problem, Plan& plan, double blend_half_time, CornerCheckMemo& memo, int& rounds) {
  for (int round = 0; round < kMaxRetimingRounds; ++round) {
    ++rounds;
    if (!retime_round(problem, plan, blend_half_time, memo)) return true;
  }
  return false;
}

/// Passed corners whose slower segment runs below kSlowPassShare of its speed limit, most slowed first.
std::vector<int> slow_corners(const Problem& problem, const Plan& plan) {
  std::vector<std::pair<double, int>> slowed;
  for (int k = 1; k < problem.segment_count(); ++k) {
    if (plan.junctions[k].stop) continue;
    const double share = std::min(plan.speeds[k - 1] / plan.lines[k - 1].speed_limit,
                                  plan.speeds[k] / plan.lines[k].speed_limit);
    if (share < kSlowPassShare) slowed.emplace_back(share, k);
  }
  std::sort(slowed.begin(), slowed.end());
  std::vector<int> corners;
  for (const auto& [share, corner] : slowed) corners.push_back(corner);
  return corners;
}

/// The settled plan with a stop at `corner` instead of a pass: its two segments start again from their speed
/// limits and the re-timing continues from there (the other speeds stay as lowered, so this is quicker than
/// re-timing from scratch but may keep segments slower than they need be).
Plan with_stop(const Problem& problem, Plan plan, int corner, double blend_half_time) {
  Junction& junction = plan.junctions[corner];
  junction.stop = true;
  junction.velocity = Eigen::VectorXd::Zero(problem.joint_count());
  junction.arrival_time = junction.departure_time = blend_half_time;
  junction.half_time = 0.0;
  for (int segment : {corner - 1, corner}) {
    plan.lines[segment] = segment_line(problem, plan, segment);
    plan.speeds[segment] = plan.lines[segment].speed_limit;
  }
  for (int k = corner - 1; k <= corner + 1; ++k) plan.dirty[k] = 1;
  return plan;
}

void fill_result(FixedTimeBlendResult& result, const Plan& plan, Trajectory trajectory) {
  result.trajectory = std::move(trajectory);
  result.segment_speeds = plan.speeds;
  result.blend_half_times.clear();
  result.stops.clear();
  for (const Junction& junction : plan.junctions) {
    result.blend_half_times.push_back(junction.stop ? 0.0 : junction.half_time);
    result.stops.push_back(junction.stop);
  }
}

}  // namespace

FixedTimeBlendResult fixed_time_blend(const Problem& input, double blend_half_time) {
  validate_arguments(input, blend_half_time);
  const Problem problem = input.with_defaults();
  FixedTimeBlendResult result;
  CornerCheckMemo memo(problem.waypoint_count());
  std::string failure;  // why the last plan built failed the exact check
  const auto checked = [&](const Plan& plan) -> std::optional<Trajectory> {
    Trajectory trajectory = build_trajectory(problem, plan);
    failure = check_trajectory(trajectory, problem).first_failure(problem);
    if (!failure.empty()) return std::nullopt;
    return trajectory;
  };
  // Stopping at every waypoint: the answer when no passing plan holds, and the plan to beat. Where the tolerance is
  // tiny, a corner passed within it needs its segments slowed to about sqrt(8 tol amax), and every plan that passes
  // the corners takes far longer than stopping at each (soak seed 9, problem 0: 3.3e5 s against 14 s).
  const std::vector<bool> every_stop(static_cast<std::size_t>(problem.waypoint_count()), true);
  Plan stopping = initial_plan(problem, blend_half_time, every_stop);
  const bool stopping_settled = settle(problem, stopping, blend_half_time, memo, result.retiming_rounds);
  std::optional<std::string> stopping_failure;  // set once the stopping plan failed the exact check

  const std::vector<bool> no_forced_stops(static_cast<std::size_t>(problem.waypoint_count()), false);
  Plan passing = initial_plan(problem, blend_half_time, no_forced_stops);
  std::string why = "re-timing did not settle within " + std::to_string(kMaxRetimingRounds) + " rounds";
  if (settle(problem, passing, blend_half_time, memo, result.retiming_rounds)) {
    // A corner whose cut or acceleration slows its segments down may be quicker to stop at: try it, one corner
    // at a time, most slowed first, and keep each stop that shortens the whole trajectory.
    Plan best = passing;
    double best_duration = plan_duration(best);
    const std::vector<int> candidates = slow_corners(problem, passing);
    std::vector<bool> best_stops = no_forced_stops;
    for (std::size_t c = 0; c < candidates.size() && c < static_cast<std::size_t>(kMaxStopTrials); ++c) {
      std::vector<bool> trial_stops = best_stops;
      trial_stops[candidates[c]] = true;
      Plan trial = problem.waypoint_count() <= kFreshTrialWaypoints
                       ? initial_plan(problem, blend_half_time, trial_stops)
                       : with_stop(problem, best, candidates[c], blend_half_time);
      if (!settle(problem, trial, blend_half_time, memo, result.retiming_rounds)) continue;
      const double duration = plan_duration(trial);
      if (duration < best_duration) {
        best = std::move(trial);
        best_stops = std::move(trial_stops);
        best_duration = duration;
      }
    }
    if (stopping_settled && plan_duration(stopping) < best_duration) {
      if (std::optional<Trajectory> trajectory = checked(stopping)) {
        fill_result(result, stopping, std::move(*trajectory));
        return result;
      }
      stopping_failure = failure;
    }
    for (const Plan* plan : {&best, &passing}) {
      if (std::optional<Trajectory> trajectory = checked(*plan)) {
        fill_result(result, *plan, std::move(*trajectory));
        return result;
      }
      why = "exact check failed: " + failure;
    }
  }
  if (stopping_settled) {
    if (!stopping_failure) {
      if (std::optional<Trajectory> trajectory = checked(stopping)) {
        fill_result(result, stopping, std::move(*trajectory));
        result.stopped_everywhere = true;
        result.passing_failure = why;
        return result;
      }
      stopping_failure = failure;
    }
    why += "; with a stop at every waypoint: exact check failed: " + *stopping_failure;
  } else {
    why += "; also with a stop at every waypoint";
  }
  result.status = Status::error("blend-fixed: " + why);
  return result;
}

}  // namespace toptraj
