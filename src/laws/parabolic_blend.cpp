#include "toptraj/parabolic_blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "laws/corner_speed_pass.hpp"
#include "model/number_format.hpp"

namespace toptraj {
namespace {

// Two unit directions closer than this are one line: the corner is passed at speed with no blend.
constexpr double kCollinearDirectionGap = 1e-12;
// A segment fits when what it must hold exceeds its length by no more than this share of it: rounding only, since
// the excess is where the built trajectory's ramps overlap (at 1e-12, 1.4e-7 rad jumps on 1.4e5-rad lines).
constexpr double kSegmentFitAllowance = 8.0 * std::numeric_limits<double>::epsilon();
// A corner's cut fits when it exceeds the tolerance by no more than this share of it.
constexpr double kFitAllowance = 1e-12;
// Bound on the sweeps that lower corner speeds; a plan still not fitting then stops at the offending corners.
constexpr int kMaxSweeps = 200;
// Halvings when a speed is lowered until a segment or a cut fits (the speed is then known to 2^-60 of itself).
constexpr int kBisectionSteps = 60;
// Candidate boundary-blend durations per search grid (a coarse grid, then a finer one around its best).
constexpr int kBoundaryGridPoints = 32;
// Relative rounding allowed on a boundary blend's accelerations when its feasible speeds are computed.
constexpr double kBoundaryRounding = 1e-12;
// Boundary candidates of a longer path are compared on this many segments at its end (the rest is the same
// for every candidate but for rare long-reaching sweeps), ending (or starting) there at rest.
constexpr int kBoundaryWindowSegments = 16;
// The constant-speed law stops at a corner whose tolerance makes both of its segments this many times slower
// than stopping would (and when that shortens the plan). Without it a tolerance of 1e-300 gave segments at 1e-150
// rad/s lasting 1e150 s, in which the last pieces' times vanish by rounding. The textbook law is kept otherwise,
// though it is often slower than stopping: docs/methods.md.
constexpr double kSlowPassFactor = 1000.0;

/// Path speed and acceleration at which the first joint reaches its limit along `direction`.
struct PathLimits {
  double speed = std::numeric_limits<double>::infinity();         // [rad/s]
  double acceleration = std::numeric_limits<double>::infinity();  // [rad/s^2]
};

PathLimits path_limits(const Eigen::VectorXd& direction, const JointLimits& limits) {
  PathLimits path;
  for (int j = 0; j < direction.size(); ++j) {
    const double share = std::abs(direction(j));
    if (share == 0.0) continue;
    path.speed = std::min(path.speed, limits.velocity(j) / share);
    path.acceleration = std::min(path.acceleration, limits.acceleration(j) / share);
  }
  return path;
}

/// True when two lines run in one direction: the corner between them needs no blend.
bool are_collinear(const SegmentLine& incoming, const SegmentLine& outgoing) {
  return (outgoing.direction - incoming.direction).norm() <= kCollinearDirectionGap;
}

/// Duration and cut of the parabolic blend from entry_speed along `incoming` to exit_speed along `outgoing`
/// (§2.4, §4): t_b = max_j |dv_j| / amax_j (the joint that needs longest works at its limit), cut |dv| t_b / 8.
/// Both are homogeneous in the two speeds, of degree 1 and 2.
struct BlendShape {
  double duration = 0.0;   // [s]
  double deviation = 0.0;  // [rad]
};

BlendShape blend_shape(const SegmentLine& incoming, double entry_speed, const SegmentLine& outgoing, double exit_speed,
                       const JointLimits& limits) {
  BlendShape shape;
  double squared_change = 0.0;
  for (int j = 0; j < incoming.direction.size(); ++j) {
    const double change = exit_speed * outgoing.direction(j) - entry_speed * incoming.direction(j);
    shape.duration = std::max(shape.duration, std::abs(change) / limits.acceleration(j));
    squared_change += change * change;
  }
  shape.deviation = std::sqrt(squared_change) * shape.duration / 8.0;
  return shape;
}

/// Line length of segment i left between its two corner blends' shares.
double length_between_blends(const BlendedPlan& plan, const SegmentLine& line, int segment) {
  double remaining = line.length;
  if (segment > 0) remaining -= plan.corners[segment - 1].exit_speed * plan.corners[segment - 1].duration / 2.0;
  if (segment + 1 < static_cast<int>(plan.segments.size()))
    remaining -= plan.corners[segment].entry_speed * plan.corners[segment].duration / 2.0;
  return remaining;
}

/// Gives every segment its line's acceleration limit for its ramps and the peak max(entry, exit, cruise(i)),
/// where cruise(i, remaining length) is the speed the variant wants it to run at.
template <typename Cruise>
void set_segment_profiles(const std::vector<SegmentLine>& lines, BlendedPlan& plan, Cruise cruise) {
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const double entry = segment_entry_speed(plan, i), exit = segment_exit_speed(plan, i);
    plan.segments[i].ramp_acceleration = lines[i].acceleration_limit;
    plan.segments[i].peak_speed = std::max({cruise(i, length_between_blends(plan, lines[i], i)), entry, exit});
  }
}

/// A corner blend at full line speeds (ramped variant): its duration and the largest squared scale lambda^2
/// that respects the tolerance. Scaling both speeds by lambda scales the duration by lambda, the cut by lambda^2.
struct CornerSizing {
  double full_duration = 0.0;      // [s] t_b = max_j |dv_j| / amax_j at full speeds
  double max_squared_scale = 1.0;  // largest lambda^2 that respects the tolerance
};

CornerSizing size_corner(const SegmentLine& incoming, const SegmentLine& outgoing, const Problem& problem) {
  CornerSizing sizing;
  if (are_collinear(incoming, outgoing)) return sizing;  // passed at speed
  const BlendShape full = blend_shape(incoming, incoming.speed_limit, outgoing, outgoing.speed_limit, problem.limits);
  sizing.full_duration = full.duration;
  if (full.deviation > problem.tolerance) sizing.max_squared_scale = problem.tolerance / full.deviation;
  return sizing;
}

/// What segment i must hold, as a function of the squared corner scales mu = lambda^2 at its two ends:
/// need = start_share mu_in + end_share mu_out + ramp |mu_out - mu_in| <= length
/// (corner shares lambda c t_b / 2 each, and the ramp between the two speeds, §3 eq. 27, in units of c_i^2).
/// A boundary side has a fixed mu (its blend speed squared over c_i^2) and no share.
struct SegmentRoom {
  double length = 0.0;       // [rad]
  double start_share = 0.0;  // [rad] share of the start corner at mu = 1 (0 at a boundary)
  double end_share = 0.0;    // [rad] share of the end corner at mu = 1 (0 at a boundary)
  double ramp = 0.0;         // [rad] c_i^2 / (2 a_i)
  double fixed_start = -1.0;  // mu of a boundary start, or -1 when the start is a corner
  double fixed_end = -1.0;    // mu of a boundary end, or -1 when the end is a corner
};

/// The squared corner scales and the sweep that lowers them until every segment fits.
class CornerSpeedSweep {
 public:
  CornerSpeedSweep(std::vector<SegmentRoom> rooms, std::vector<double> squared_scales)
      : rooms_(std::move(rooms)), squared_scales_(std::move(squared_scales)) {}

  /// Lowers corner scales until every segment fits; bounded by kMaxSweeps, then stops offending corners.
  void run() {
    const int segment_count = static_cast<int>(rooms_.size());
    for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
      bool lowered = false;
      for (int step = 0; step < segment_count; ++step) {
        // Backward sweeps first: deceleration into slow corners propagates upstream (cf. the junction-speed
        // planning of CNC controllers), then forward sweeps for acceleration out of them.
        const int i = sweep % 2 == 0 ? segment_count - 1 - step : step;
        if (fits(i)) continue;
        lower(i);
        lowered = true;
      }
      if (!lowered) return;
    }
    for (int round = 0; round <= segment_count; ++round) {
      bool stopped = false;
      for (int i = 0; i < segment_count; ++i) {
        if (fits(i)) continue;
        if (rooms_[i].fixed_start < 0.0) squared_scales_[i - 1] = 0.0;
        if (rooms_[i].fixed_end < 0.0) squared_scales_[i] = 0.0;
        stopped = true;
      }
      if (!stopped) return;
    }
  }

  const std::vector<double>& squared_scales() const { return squared_scales_; }

 private:
  double start_value(int i) const { return rooms_[i].fixed_start >= 0.0 ? rooms_[i].fixed_start : squared_scales_[i - 1]; }
  double end_value(int i) const { return rooms_[i].fixed_end >= 0.0 ? rooms_[i].fixed_end : squared_scales_[i]; }

  double need(int i) const {
    const SegmentRoom& room = rooms_[i];
    const double in = start_value(i), out = end_value(i);
    return room.start_share * in + room.end_share * out + room.ramp * std::abs(out - in);
  }

  bool fits(int i) const { return need(i) <= rooms_[i].length * (1.0 + kSegmentFitAllowance); }

  /// Lowers the faster side first (down to the slower one), then both together: need is piecewise linear.
  void lower(int i) {
    const SegmentRoom& room = rooms_[i];
    const bool start_free = room.fixed_start < 0.0, end_free = room.fixed_end < 0.0;
    if (start_free && end_free) {
      double& in = squared_scales_[i - 1];
      double& out = squared_scales_[i];
      const bool start_faster = in >= out;
      double& high = start_faster ? in : out;
      double& low = start_faster ? out : in;
      const double high_share = start_faster ? room.start_share : room.end_share;
      const double low_share = start_faster ? room.end_share : room.start_share;
      const double lowered_high = (room.length - low_share * low + room.ramp * low) / (high_share + room.ramp);
      if (lowered_high >= low) {
        high = std::max(0.0, std::min(high, lowered_high));
      } else {
        const double equal = std::max(0.0, room.length / (room.start_share + room.end_share));
        high = std::min(high, equal);
        low = std::min(low, equal);
      }
      return;
    }
    if (!start_free && !end_free) return;  // both boundaries: fixed by the boundary choice
    double& free_value = start_free ? squared_scales_[i - 1] : squared_scales_[i];
    const double share = start_free ? room.start_share : room.end_share;
    const double fixed = start_free ? room.fixed_end : room.fixed_start;
    // need(v) = share v + ramp |v - fixed| is convex and need(0) = ramp fixed <= length (boundary choice):
    // the values that fit form [0, v*].
    const double above_fixed = (room.length + room.ramp * fixed) / (share + room.ramp);
    if (above_fixed >= fixed) {
      free_value = std::max(0.0, std::min(free_value, above_fixed));
    } else if (share > room.ramp) {
      free_value = std::min(free_value, std::clamp((room.length - room.ramp * fixed) / (share - room.ramp), 0.0, fixed));
    } else {
      free_value = 0.0;
    }
  }

  std::vector<SegmentRoom> rooms_;
  std::vector<double> squared_scales_;
};

/// Ramped variant: corner scales from the tolerance, lowered by the sweep where the ramps do not fit, and each
/// segment ramping as high as its remaining length allows (§3, eq. 32), capped at its speed limit (case 1).
void set_ramped_speeds(const Problem& problem, const std::vector<SegmentLine>& lines, BlendedPlan& plan) {
  const int segment_count = problem.segment_count();
  std::vector<CornerSizing> sizings(segment_count - 1);
  std::vector<double> squared_scales(segment_count - 1);
  for (int k = 0; k + 1 < segment_count; ++k) {
    sizings[k] = size_corner(lines[k], lines[k + 1], problem);
    squared_scales[k] = sizings[k].max_squared_scale;
  }
  std::vector<SegmentRoom> rooms(segment_count);
  for (int i = 0; i < segment_count; ++i) {
    const SegmentLine& line = lines[i];
    SegmentRoom& room = rooms[i];
    room.length = std::max(0.0, line.length);
    room.ramp = line.speed_limit * line.speed_limit / (2.0 * line.acceleration_limit);
    const double speed_squared = line.speed_limit * line.speed_limit;
    if (i == 0) room.fixed_start = plan.start.speed * plan.start.speed / speed_squared;
    else room.start_share = line.speed_limit * sizings[i - 1].full_duration / 2.0;
    if (i + 1 == segment_count) room.fixed_end = plan.end.speed * plan.end.speed / speed_squared;
    else room.end_share = line.speed_limit * sizings[i].full_duration / 2.0;
  }
  CornerSpeedSweep sweep(std::move(rooms), std::move(squared_scales));
  sweep.run();

  for (int k = 0; k + 1 < segment_count; ++k) {
    const double scale = std::sqrt(sweep.squared_scales()[k]);
    CornerBlend& corner = plan.corners[k];
    corner.entry_speed = scale * lines[k].speed_limit;
    corner.exit_speed = scale * lines[k + 1].speed_limit;
    corner.duration = scale * sizings[k].full_duration;
  }
  set_segment_profiles(lines, plan, [&](int i, double remaining) {
    const double entry = segment_entry_speed(plan, i), exit = segment_exit_speed(plan, i);
    const double acceleration = lines[i].acceleration_limit;
    const double reachable = std::sqrt(std::max(0.0, (2.0 * acceleration * remaining + entry * entry + exit * exit) / 2.0));
    return std::min(lines[i].speed_limit, reachable);
  });
}

/// Constant variant (textbook LSPB): one path speed per segment; segments joined by collinear corners form a run
/// that shares one speed. Speeds start at the speed limits and only go down, so the sweeps converge:
/// - a blended corner that cuts deeper than the tolerance lowers its two speeds until the cut fits (fit_cut: jointly
///   by sqrt(tolerance / cut) once they are equal, the cut being homogeneous of degree 2 in the pair); its duration
///   is always re-derived from the current speeds;
/// - a segment whose needs (a blend's share s t_b / 2 at a blended end, the ramp |s^2 - f^2| / (2 a) from or to the
///   fixed speed f of a stop, rest or boundary blend, §3 eqs. 24 and 26) exceed its length lowers its own speed
///   (bisection: needs vanish with the speed but for the boundary ramps, which the boundary choice makes fit).
/// After kMaxSweeps the blended corners still in conflict stop and the sweeps resume; every round stops at least
/// one corner, and with no blended corner left one sweep settles, so the procedure ends.
class ConstantSpeedSweep {
 public:
  enum class CornerKind { collinear, blended, stopped };

  ConstantSpeedSweep(const Problem& problem, const std::vector<SegmentLine>& lines, double start_speed, double end_speed)
      : lines_(lines), limits_(problem.limits), tolerance_(problem.tolerance), start_speed_(start_speed), end_speed_(end_speed) {
    const int segment_count = static_cast<int>(lines.size());
    run_of_segment_.assign(segment_count, 0);
    run_speeds_.push_back(lines[0].speed_limit);
    kinds_.resize(segment_count - 1);
    for (int k = 0; k + 1 < segment_count; ++k) {
      if (are_collinear(lines[k], lines[k + 1])) {
        kinds_[k] = CornerKind::collinear;
        run_speeds_.back() = std::min(run_speeds_.back(), lines[k + 1].speed_limit);
      } else {
        kinds_[k] = tolerance_ > 0.0 ? CornerKind::blended : CornerKind::stopped;
        run_speeds_.push_back(lines[k + 1].speed_limit);
      }
      run_of_segment_[k + 1] = static_cast<int>(run_speeds_.size()) - 1;
    }
  }

  /// Lowers speeds and stops corners until every corner's cut and every segment's needs fit.
  void run() {
    while (!settle()) {
      if (!stop_conflicting_corners()) return;
    }
  }

  /// Makes corner k a stop before run() (a blended corner only).
  void stop(int corner) {
    if (kinds_[corner] == CornerKind::blended) kinds_[corner] = CornerKind::stopped;
  }

  /// The blended corners, after run(), whose speed makes both of their segments more than kSlowPassFactor times
  /// slower than that segment run alone from rest to rest (length / speed against its bang-coast-bang time, §3
  /// eqs. 28 and 32): a tolerance far below the segment lengths, at which passing costs far more than stopping.
  std::vector<int> corners_slower_than_stopping() const {
    std::vector<int> corners;
    const auto slower_than_stopping = [&](int segment) {
      const SegmentLine& line = lines_[segment];
      const double length = std::max(0.0, line.length), top = line.speed_limit, acceleration = line.acceleration_limit;
      const double rest_to_rest = length >= top * top / acceleration ? length / top + top / acceleration
                                                                     : 2.0 * std::sqrt(length / acceleration);
      return kSlowPassFactor * speed(segment) * rest_to_rest < length;
    };
    for (int k = 0; k + 1 < segment_count(); ++k)
      if (kinds_[k] == CornerKind::blended && slower_than_stopping(k) && slower_than_stopping(k + 1)) corners.push_back(k);
    return corners;
  }

  /// [rad/s] the path speed of segment i (of its run).
  double speed(int segment) const { return run_speeds_[run_of_segment_[segment]]; }
  CornerKind kind(int corner) const { return kinds_[corner]; }
  /// The blend at corner k between the current speeds of its two segments.
  BlendShape shape(int corner) const { return shape(corner, speed(corner), speed(corner + 1)); }

 private:
  int segment_count() const { return static_cast<int>(lines_.size()); }

  BlendShape shape(int corner, double entry_speed, double exit_speed) const {
    return blend_shape(lines_[corner], entry_speed, lines_[corner + 1], exit_speed, limits_);
  }

  /// Line length of a ramp between `candidate` and the fixed speed at one end of segment i (§3, eqs. 24, 26).
  double ramp_length(int segment, double candidate, double fixed_speed) const {
    return std::abs(candidate * candidate - fixed_speed * fixed_speed) / (2.0 * lines_[segment].acceleration_limit);
  }

  /// What segment i needs of its line at both of its ends when its run goes at `candidate`.
  double need(int segment, double candidate) const {
    double needed = 0.0;
    if (segment == 0) needed += ramp_length(segment, candidate, start_speed_);
    else needed += corner_need(segment - 1, segment, candidate, speed(segment - 1), candidate);
    if (segment + 1 == segment_count()) needed += ramp_length(segment, candidate, end_speed_);
    else needed += corner_need(segment, segment, candidate, candidate, speed(segment + 1));
    return needed;
  }

  /// The need at corner k of `segment` going at `candidate`, the corner being entered at entry_speed and left at
  /// exit_speed (one of them is `candidate`).
  double corner_need(int corner, int segment, double candidate, double entry_speed, double exit_speed) const {
    switch (kinds_[corner]) {
      case CornerKind::collinear: return 0.0;
      case CornerKind::stopped: return ramp_length(segment, candidate, 0.0);
      case CornerKind::blended: return candidate * shape(corner, entry_speed, exit_speed).duration / 2.0;
    }
    return 0.0;
  }

  bool fits(int segment, double candidate) const {
    const double length = std::max(0.0, lines_[segment].length);
    return need(segment, candidate) <= length + kSegmentFitAllowance * std::max(1.0, length);
  }
  bool fits(int segment) const { return fits(segment, speed(segment)); }
  bool cut_fits(int corner) const {
    return kinds_[corner] != CornerKind::blended || shape(corner).deviation <= tolerance_ * (1.0 + kFitAllowance);
  }

  /// Sweeps until nothing changes (true) or kMaxSweeps pass (false).
  bool settle() {
    for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
      bool lowered = false;
      for (int k = 0; k + 1 < segment_count(); ++k) {
        if (cut_fits(k)) continue;
        fit_cut(k);
        lowered = true;
      }
      for (int i = 0; i < segment_count(); ++i)
        if (!fits(i)) lowered = lower_to_fit(i) || lowered;
      if (!lowered) return true;
    }
    return false;
  }

  /// Lowers corner k's speeds until its cut fits. Equal speeds scale jointly by sqrt(tolerance / cut), the cut being
  /// homogeneous of degree 2 in the pair. Unequal ones first lower the faster side towards the slower (bisection, the
  /// slower side fitting already at equal speeds): scaling a mismatched pair jointly would also lower the slower side
  /// for a mismatch it did not cause, and the mismatch would come back at the next corner, all around the path.
  void fit_cut(int corner) {
    double& entry = run_speeds_[run_of_segment_[corner]];
    double& exit = run_speeds_[run_of_segment_[corner + 1]];
    const bool entry_faster = entry >= exit;
    const double slower = std::min(entry, exit);
    const auto cut_with_faster_at = [&](double faster_speed) {
      return entry_faster ? shape(corner, faster_speed, slower).deviation : shape(corner, slower, faster_speed).deviation;
    };
    const double allowed = tolerance_ * (1.0 + kFitAllowance);
    if (const double equal_cut = cut_with_faster_at(slower); equal_cut > allowed) {
      entry = exit = slower * scale_to_tolerance(equal_cut);
      return;
    }
    double fitting = slower, failing = std::max(entry, exit);
    for (int step = 0; step < kBisectionSteps; ++step) {
      const double middle = (fitting + failing) / 2.0;
      (cut_with_faster_at(middle) <= allowed ? fitting : failing) = middle;
    }
    (entry_faster ? entry : exit) = fitting;
  }

  /// sqrt(tolerance / cut), the factor that brings a cut homogeneous of degree 2 in the speeds down to the tolerance.
  /// Where the quotient would underflow (a tolerance near the smallest doubles), the two roots are taken apart: the
  /// quotient rounded to 0 made the speeds 0, a plan that never arrives (finding of the solve fuzzer, session 17).
  double scale_to_tolerance(double cut) const {
    const double ratio = tolerance_ / cut;
    return ratio >= std::numeric_limits<double>::min() ? std::sqrt(ratio) : std::sqrt(tolerance_) / std::sqrt(cut);
  }

  /// Lowers the speed of segment i's run by bisection to a speed at which segment i fits; false if it cannot.
  bool lower_to_fit(int segment) {
    double& run_speed = run_speeds_[run_of_segment_[segment]];
    if (run_speed == 0.0 || !fits(segment, 0.0)) return false;
    double fitting = 0.0, failing = run_speed;
    for (int step = 0; step < kBisectionSteps; ++step) {
      const double middle = (fitting + failing) / 2.0;
      (fits(segment, middle) ? fitting : failing) = middle;
    }
    run_speed = fitting;
    return true;
  }

  /// Stops every blended corner that cuts too deep or touches a segment that does not fit; false if none.
  bool stop_conflicting_corners() {
    std::vector<int> conflicting;
    for (int k = 0; k + 1 < segment_count(); ++k)
      if (kinds_[k] == CornerKind::blended && (!cut_fits(k) || !fits(k) || !fits(k + 1))) conflicting.push_back(k);
    for (int k : conflicting) kinds_[k] = CornerKind::stopped;
    return !conflicting.empty();
  }

  const std::vector<SegmentLine>& lines_;
  const JointLimits& limits_;
  double tolerance_;
  double start_speed_, end_speed_;     // [rad/s] fixed speeds at the path's ends (boundary blends; 0 at rest)
  std::vector<int> run_of_segment_;    // index into run_speeds_
  std::vector<double> run_speeds_;     // [rad/s] one per run of collinear segments
  std::vector<CornerKind> kinds_;      // one per interior waypoint
};

/// Corners and segment profiles from a sweep's speeds.
void set_sweep_speeds(const Problem& problem, const std::vector<SegmentLine>& lines, const ConstantSpeedSweep& sweep,
                      BlendedPlan& plan) {
  for (int k = 0; k + 1 < problem.segment_count(); ++k) {
    CornerBlend& corner = plan.corners[k];
    switch (sweep.kind(k)) {
      case ConstantSpeedSweep::CornerKind::stopped: corner = CornerBlend{}; break;
      case ConstantSpeedSweep::CornerKind::collinear: corner = CornerBlend{sweep.speed(k), sweep.speed(k), 0.0}; break;
      case ConstantSpeedSweep::CornerKind::blended:
        corner = CornerBlend{sweep.speed(k), sweep.speed(k + 1), sweep.shape(k).duration};
        break;
    }
  }
  set_segment_profiles(lines, plan, [&](int i, double /*remaining*/) { return sweep.speed(i); });
}

/// Constant variant: the sweep's plan, or, when some corners are slower to pass than to stop at (a tolerance far
/// below the segment lengths), the sweep's plan with those corners stopped if that is shorter.
void set_constant_speeds(const Problem& problem, const std::vector<SegmentLine>& lines, BlendedPlan& plan) {
  ConstantSpeedSweep sweep(problem, lines, plan.start.speed, plan.end.speed);
  sweep.run();
  set_sweep_speeds(problem, lines, sweep, plan);
  const std::vector<int> slow = sweep.corners_slower_than_stopping();
  if (slow.empty()) return;
  ConstantSpeedSweep stopping(problem, lines, plan.start.speed, plan.end.speed);
  for (int k : slow) stopping.stop(k);
  stopping.run();
  BlendedPlan stopped = plan;
  set_sweep_speeds(problem, lines, stopping, stopped);
  if (plan_duration(problem, stopped) < plan_duration(problem, plan)) plan = std::move(stopped);
}

/// Corners, their speeds and the segment profiles for given boundary blends.
BlendedPlan complete_plan(const Problem& problem, const BoundaryBlend& start, const BoundaryBlend& end, SegmentSpeeds speeds) {
  const int segment_count = problem.segment_count();
  BlendedPlan plan;
  plan.start = start;
  plan.end = end;
  plan.corners.resize(segment_count - 1);
  plan.segments.resize(segment_count);
  const std::vector<SegmentLine> lines = segment_lines(problem, plan);
  switch (speeds) {
    case SegmentSpeeds::constant: set_constant_speeds(problem, lines, plan); break;
    case SegmentSpeeds::ramped: set_ramped_speeds(problem, lines, plan); break;
    case SegmentSpeeds::forward_backward: detail::set_forward_backward_speeds(problem, lines, plan); break;
  }
  return plan;
}

/// Largest s in [lower, upper] with s t / 2 + |s^2 - f^2| / (2 a) <= room, if any: a boundary blend of
/// duration t that ends at speed s leaves its line s t / 2 shorter, and the segment must still ramp from s to
/// the speed f at its far side (f = 0 when the far side is a corner, which can always stop).
std::optional<double> largest_fitting_speed(double lower, double upper, double blend_duration, double far_speed,
                                            double room, double acceleration) {
  if (lower > upper) return std::nullopt;
  const double t = blend_duration, f = far_speed, a = acceleration;
  auto need = [&](double s) { return s * t / 2.0 + std::abs(s * s - f * f) / (2.0 * a); };
  // s >= f: need increases; s^2 / (2a) + s t / 2 = room + f^2 / (2a), in the form that cannot cancel.
  const double widened = room + f * f / (2.0 * a);
  if (widened >= 0.0) {
    const double largest = widened == 0.0 ? 0.0 : 2.0 * widened / (t / 2.0 + std::sqrt(t * t / 4.0 + 2.0 * widened / a));
    if (const double speed = std::min(upper, largest); speed >= std::max(lower, f)) return speed;
  }
  // s < f: need is concave, so with need(lower) <= room < need(top) the fitting speeds end at its smaller root.
  const double top = std::min(upper, f);
  if (top < lower || need(lower) > room) return std::nullopt;
  if (need(top) <= room) return top;
  const double discriminant = a * a * t * t + 4.0 * (f * f - 2.0 * a * room);
  return std::clamp((a * t - std::sqrt(std::max(0.0, discriminant))) / 2.0, lower, top);
}

/// One boundary of the path seen from its own end: the path leaves `origin` with `velocity` (at the end,
/// the path run backwards: origin w_N, velocity -v_T) towards `far_point`.
struct BoundarySide {
  Eigen::VectorXd origin;     // [rad]
  Eigen::VectorXd velocity;   // [rad/s]
  Eigen::VectorXd far_point;  // [rad] the next waypoint, or (one segment) the other blend's drifted waypoint
  double far_speed = 0.0;     // [rad/s] fixed speed at the line's far side (0 at a corner)
  double far_share = 0.0;     // [rad] line length the other boundary blend takes (one segment)
};

/// The boundary blend of duration t with the highest speed that meets the limits and fits its segment.
std::optional<BoundaryBlend> boundary_blend_of_duration(const BoundarySide& side, double t, const JointLimits& limits) {
  const Eigen::VectorXd along = side.far_point - side.origin - side.velocity * t / 2.0;
  const double along_length = along.norm();
  if (t == 0.0) {
    // No blend: only when the boundary velocity already runs along the line within its speed limit.
    if (!(along_length > 0.0)) return std::nullopt;
    const Eigen::VectorXd direction = along / along_length;
    const double speed = side.velocity.dot(direction);
    const double scale = std::max(1.0, side.velocity.norm());
    if (speed <= 0.0 || (side.velocity - speed * direction).norm() > kBoundaryRounding * scale) return std::nullopt;
    const PathLimits path = path_limits(direction, limits);
    const auto fitting = largest_fitting_speed(speed, std::min(speed, path.speed), 0.0, side.far_speed,
                                               along_length - side.far_share, path.acceleration);
    if (!fitting) return std::nullopt;
    return BoundaryBlend{0.0, *fitting};
  }
  if (!(along_length > 0.0)) {
    // The blend alone reaches the far point: only a stop fits (any direction serves).
    const bool stops = ((side.velocity.cwiseAbs().array() / limits.acceleration.array()).maxCoeff() <= t) &&
                       side.far_speed == 0.0;
    return stops ? std::optional<BoundaryBlend>(BoundaryBlend{t, 0.0}) : std::nullopt;
  }
  const Eigen::VectorXd direction = along / along_length;
  const PathLimits path = path_limits(direction, limits);
  // Speeds s for which |s u_j - v_j| <= amax_j t for every joint (the blend's accelerations).
  double lower = 0.0, upper = path.speed;
  for (int j = 0; j < direction.size(); ++j) {
    const double reach = limits.acceleration(j) * t * (1.0 + kBoundaryRounding);
    if (direction(j) == 0.0) {
      if (std::abs(side.velocity(j)) > reach) return std::nullopt;
      continue;
    }
    const double first = (side.velocity(j) - reach) / direction(j), second = (side.velocity(j) + reach) / direction(j);
    lower = std::max(lower, std::min(first, second));
    upper = std::min(upper, std::max(first, second));
  }
  const auto fitting = largest_fitting_speed(lower, upper, t, side.far_speed, along_length - side.far_share, path.acceleration);
  if (!fitting) return std::nullopt;
  return BoundaryBlend{t, *fitting};
}

/// Time for joint velocities to go from `velocity` to rest at the acceleration limits.
double stopping_duration(const Eigen::VectorXd& velocity, const JointLimits& limits) {
  return (velocity.cwiseAbs().array() / limits.acceleration.array()).maxCoeff();
}

/// The boundary blend that gives the shortest plan, among durations on a grid over [0, longest useful
/// duration] refined around its best, plus the stop blend (speed 0), which always fits.
/// `plan_with` builds the complete plan for a candidate blend.
template <typename PlanWith>
BoundaryBlend choose_boundary_blend(const BoundarySide& side, const JointLimits& limits, PlanWith plan_with) {
  const double stop_duration = stopping_duration(side.velocity, limits);
  BoundaryBlend best{stop_duration, 0.0};
  double best_duration = plan_with(best);
  double best_grid_time = stop_duration;
  auto consider = [&](double t) {
    const auto candidate = boundary_blend_of_duration(side, t, limits);
    if (!candidate) return;
    const double duration = plan_with(*candidate);
    if (duration < best_duration) {
      best_duration = duration;
      best = *candidate;
      best_grid_time = t;
    }
  };
  // Beyond this every joint can reach any allowed velocity from the boundary velocity.
  const double longest = ((side.velocity.cwiseAbs() + limits.velocity).array() / limits.acceleration.array()).maxCoeff();
  const double step = longest / kBoundaryGridPoints;
  consider(0.0);
  for (int n = 1; n <= kBoundaryGridPoints; ++n) consider(step * n);
  const double refine_from = std::max(0.0, best_grid_time - step), refine_step = 2.0 * step / kBoundaryGridPoints;
  for (int n = 1; n < kBoundaryGridPoints; ++n) consider(refine_from + refine_step * n);
  return best;
}

/// The waypoints first..first+segments of `problem`, at rest where the window cuts the path.
Problem path_window(const Problem& problem, int first, int segments) {
  Problem window = problem;
  window.waypoints = problem.waypoints.middleCols(first, segments + 1);
  window.durations.clear();
  if (first > 0) window.start_velocity.setZero();
  if (first + segments < problem.segment_count()) window.end_velocity.setZero();
  return window;
}

void require_valid(const Problem& problem) {
  if (const Status valid = problem.validate(); !valid) throw std::invalid_argument("problem." + valid.message());
  for (int i = 0; i + 1 < problem.waypoint_count(); ++i)
    if (problem.waypoint(i) == problem.waypoint(i + 1))
      throw std::invalid_argument("problem.waypoints: waypoints " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                  " are identical (" + detail::format_number(problem.waypoint(i).norm()) +
                                  " from the origin); merge them first (merge_repeated_waypoints)");
}

void require_known(SegmentSpeeds speeds) {
  if (speeds != SegmentSpeeds::constant && speeds != SegmentSpeeds::ramped && speeds != SegmentSpeeds::forward_backward)
    throw std::invalid_argument("speeds: not a SegmentSpeeds value, got " + std::to_string(static_cast<int>(speeds)));
}

}  // namespace

BlendedPlan parabolic_blend_plan(const Problem& input, SegmentSpeeds speeds) {
  require_valid(input);
  require_known(speeds);
  const Problem problem = input.with_defaults();
  const int segment_count = problem.segment_count();
  const JointLimits& limits = problem.limits;
  const Eigen::VectorXd first = problem.waypoint(0), last = problem.waypoint(segment_count);
  const bool start_at_rest = problem.start_velocity.isZero(0.0), end_at_rest = problem.end_velocity.isZero(0.0);

  // Rest boundaries have no blend; a moving one starts as a stop blend, which always fits.
  BoundaryBlend start, end;
  if (!start_at_rest) start.duration = stopping_duration(problem.start_velocity, limits);
  if (!end_at_rest) end.duration = stopping_duration(problem.end_velocity, limits);
  const bool single_segment = segment_count == 1;

  if (!start_at_rest) {
    BoundarySide side{first, problem.start_velocity, problem.waypoint(1), 0.0, 0.0};
    if (single_segment) side.far_point = last - problem.end_velocity * end.duration / 2.0;
    const bool windowed = segment_count > kBoundaryWindowSegments;
    const Problem head = windowed ? path_window(problem, 0, kBoundaryWindowSegments) : problem;
    const BoundaryBlend head_end = windowed ? BoundaryBlend{} : end;
    start = choose_boundary_blend(side, limits, [&](const BoundaryBlend& candidate) {
      return plan_duration(head, complete_plan(head, candidate, head_end, speeds));
    });
  }
  if (!end_at_rest) {
    BoundarySide side{last, -problem.end_velocity, problem.waypoint(segment_count - 1), 0.0, 0.0};
    if (single_segment) {
      side.far_point = first + problem.start_velocity * start.duration / 2.0;
      side.far_speed = start.speed;
      side.far_share = start.speed * start.duration / 2.0;
    }
    const bool windowed = segment_count > kBoundaryWindowSegments;
    const Problem tail = windowed ? path_window(problem, segment_count - kBoundaryWindowSegments, kBoundaryWindowSegments) : problem;
    const BoundaryBlend tail_start = windowed ? BoundaryBlend{} : start;
    end = choose_boundary_blend(side, limits, [&](const BoundaryBlend& candidate) {
      return plan_duration(tail, complete_plan(tail, tail_start, candidate, speeds));
    });
  }

  BlendedPlan plan = complete_plan(problem, start, end, speeds);
  if (const std::string why = plan_inconsistency(problem, plan); !why.empty()) {
    // The stop blends always fit; only rounding in a chosen blend can bring us here.
    BoundaryBlend start_stop, end_stop;
    if (!start_at_rest) start_stop.duration = stopping_duration(problem.start_velocity, limits);
    if (!end_at_rest) end_stop.duration = stopping_duration(problem.end_velocity, limits);
    plan = complete_plan(problem, start_stop, end_stop, speeds);
    if (const std::string still = plan_inconsistency(problem, plan); !still.empty())
      throw std::logic_error("parabolic_blend_plan: the plan is not a consistent member of the family: " + why +
                             "; with stop blends: " + still);
  }
  return plan;
}

ParabolicBlendSolution parabolic_blend(const Problem& input, SegmentSpeeds speeds) {
  ParabolicBlendSolution solution;
  solution.plan = parabolic_blend_plan(input, speeds);
  const Problem problem = input.with_defaults();
  solution.trajectory = build_trajectory(problem, solution.plan);
  solution.duration = plan_duration(problem, solution.plan);
  return solution;
}

}  // namespace toptraj
