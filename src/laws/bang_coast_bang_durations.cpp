// Bang-coast-bang profiles of a prescribed duration and the set of feasible durations (§3, eqs. 23-33).
//
// In exactly T the joint can cover any distance between
//   longest(T)  = d(vp(T)),  vp(T) = min(vM, (aM T + v0 + vT)/2)   (ramp up, coast, ramp down), and
//   shortest(T) = d(vl(T)),  vl(T) = max(-vM, (-aM T + v0 + vT)/2)  (the mirror image),
// with d(vc) the distance of the profile coasting at vc (see the header). Both are defined for
// T >= Tv = |vT - v0| / aM, where they agree. d/dT longest(T) = vp(T) is nondecreasing, so longest is
// convex and {T : longest(T) < dq} is one interval; likewise {T : shortest(T) > dq}. The first can be a gap
// above Tv only when v0, vT < 0, the second only when v0, vT > 0, so at most one is a blocked interval and
// the other, if any, starts at Tv and raises the minimum. Their ends are roots of quadratics in closed form.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "laws/bang_coast_bang_detail.hpp"
#include "toptraj/bang_coast_bang.hpp"

namespace toptraj {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Distance covered in duration T when coasting at vc between full-acceleration ramps (header, eqs. 24, 26, 29).
double distance_with_coast_velocity(const BangCoastBangInput& input, double coast_velocity, double duration) {
  const double from_start = coast_velocity - input.start_velocity, to_end = coast_velocity - input.end_velocity;
  return coast_velocity * duration -
         (from_start * std::abs(from_start) + to_end * std::abs(to_end)) / (2.0 * input.max_acceleration);
}

// The durations T >= Tv for which even the longest distance falls short of dq: (begin, end), or [Tv, end)
// when starts_at_velocity_change_time. Every quantity below is longest(T) = dq solved on one branch.
struct ShortfallInterval {
  bool exists = false;
  bool starts_at_velocity_change_time = false;
  double begin = kInfinity;  // [s]
  double end = kInfinity;    // [s]
};

ShortfallInterval longest_distance_shortfall(double v0, double vT, double dq, double vM, double aM) {
  ShortfallInterval interval;
  const double velocity_change_time = std::abs(vT - v0) / aM;
  const double highest_boundary = std::max(v0, vT), lowest_boundary = std::min(v0, vT);
  // longest(T) is smallest where vp(T) = 0, or at Tv when vp(Tv) = max(v0, vT) >= 0.
  const double lowest_peak = std::max(highest_boundary, 0.0);
  const double least_longest = (2.0 * lowest_peak * lowest_peak - v0 * v0 - vT * vT) / (2.0 * aM);
  if (dq <= least_longest) return interval;
  interval.exists = true;
  // Rising branch: peak +sqrt(aM dq + (v0^2 + vT^2)/2) (eq. 32) below vM, else the coast at vM (eq. 29) reaches dq.
  const double peak = std::sqrt(aM * dq + 0.5 * (v0 * v0 + vT * vT));
  const double ramps_at_limit = (2.0 * vM * vM - v0 * v0 - vT * vT) / (2.0 * aM);
  interval.end = dq <= ramps_at_limit ? (2.0 * peak - v0 - vT) / aM : (2.0 * vM - v0 - vT) / aM + (dq - ramps_at_limit) / vM;
  // Falling branch (only when v0, vT < 0): longest(T) first decreases from its value at Tv.
  const double longest_at_velocity_change_time =
      (highest_boundary * highest_boundary - lowest_boundary * lowest_boundary) / (2.0 * aM);
  if (longest_at_velocity_change_time < dq) {
    interval.starts_at_velocity_change_time = true;
    interval.begin = velocity_change_time;
  } else {
    interval.begin = std::max((-2.0 * peak - v0 - vT) / aM, velocity_change_time);
  }
  return interval;
}

// Smaller root of 2 vc^2 - 2 B vc + C = 0, B = v0 + vT + aM T, C = v0^2 + vT^2 + 2 aM dq: d(vc) = dq for
// vc >= max(v0, vT), on the rising side (vc <= B/2). Written to avoid cancellation.
double coast_velocity_above_boundaries(double v0, double vT, double dq, double duration, double aM) {
  const double b = v0 + vT + aM * duration;
  const double c = v0 * v0 + vT * vT + 2.0 * aM * dq;
  const double root_of_discriminant = std::sqrt(std::max(b * b - 2.0 * c, 0.0));
  if (b > 0.0) return c / (b + root_of_discriminant);
  return 0.5 * (b - root_of_discriminant);
}

}  // namespace

FeasibleDurations feasible_durations(const BangCoastBangInput& input) {
  return detail::feasible_durations_of_checked(detail::checked_input(input));
}

std::optional<BangCoastBangProfile> profile_for_duration(const BangCoastBangInput& input, double duration) {
  if (!(duration >= 0.0) || !std::isfinite(duration))
    throw std::invalid_argument("profile_for_duration: duration must be finite and >= 0, got " + std::to_string(duration));
  return detail::profile_for_checked_duration(detail::checked_input(input), duration);
}

namespace detail {

FeasibleDurations feasible_durations_of_checked(const BangCoastBangInput& input) {
  const double v0 = input.start_velocity, vT = input.end_velocity, dq = input.displacement;
  const double vM = input.max_velocity, aM = input.max_acceleration;
  FeasibleDurations durations{std::abs(vT - v0) / aM, kInfinity, kInfinity};
  // {longest(T) < dq} and, by mirroring, {shortest(T) > dq}.
  for (const ShortfallInterval& interval :
       {longest_distance_shortfall(v0, vT, dq, vM, aM), longest_distance_shortfall(-v0, -vT, -dq, vM, aM)}) {
    if (!interval.exists) continue;
    if (interval.starts_at_velocity_change_time) {
      durations.minimum = std::max(durations.minimum, interval.end);
    } else if (interval.begin < interval.end) {
      durations.blocked_begin = interval.begin;
      durations.blocked_end = interval.end;
    }
  }
  if (durations.blocked_end < kInfinity) {
    // The two intervals are disjoint; rounding can only make them touch.
    durations.blocked_begin = std::max(durations.blocked_begin, durations.minimum);
    if (!(durations.blocked_begin < durations.blocked_end)) durations.blocked_begin = durations.blocked_end = kInfinity;
  }
  return durations;
}

std::optional<BangCoastBangProfile> profile_for_checked_duration(const BangCoastBangInput& input, double duration) {
  const double v0 = input.start_velocity, vT = input.end_velocity, dq = input.displacement;
  const double vM = input.max_velocity, aM = input.max_acceleration;
  // Rounding allowed relative to the terms summed here (not to vM / aM and vM^2 / aM, which can dwarf a tiny motion).
  const double velocity_change_time = std::abs(vT - v0) / aM;
  if (duration < velocity_change_time - kBangCoastBangRelativeSlack * (duration + velocity_change_time)) return std::nullopt;

  const double highest_boundary = std::max(v0, vT), lowest_boundary = std::min(v0, vT);
  const double highest_coast = std::clamp(0.5 * (aM * duration + v0 + vT), highest_boundary, vM);
  const double lowest_coast = std::clamp(0.5 * (-aM * duration + v0 + vT), -vM, lowest_boundary);
  const double longest = distance_with_coast_velocity(input, highest_coast, duration);
  const double shortest = distance_with_coast_velocity(input, lowest_coast, duration);
  const auto terms = [&](double coast_velocity) {
    const double from_start = coast_velocity - v0, to_end = coast_velocity - vT;
    return std::abs(coast_velocity) * duration + (from_start * from_start + to_end * to_end) / (2.0 * aM);
  };
  // The duration itself comes rounded from the feasible set's roots, whose terms are velocities over aM: times
  // the speed, that moves the distance too.
  const double speed = std::max({std::abs(v0), std::abs(vT), std::abs(highest_coast), std::abs(lowest_coast)});
  const double duration_terms = duration + (std::abs(v0) + std::abs(vT) + 2.0 * speed) / aM;
  const double distance_slack = kBangCoastBangRelativeSlack * (std::abs(dq) + std::max(terms(highest_coast), terms(lowest_coast)) +
                                                               speed * duration_terms);
  if (dq > longest + distance_slack || dq < shortest - distance_slack) return std::nullopt;

  // d(vc) = dq on the branch that holds dq: above both boundary velocities (quadratic), below both
  // (the mirror image), or between them (linear, slope T - Tv).
  double coast_velocity;
  if (dq >= longest) {
    coast_velocity = highest_coast;
  } else if (dq <= shortest) {
    coast_velocity = lowest_coast;
  } else if (dq >= distance_with_coast_velocity(input, highest_boundary, duration)) {
    coast_velocity = std::clamp(coast_velocity_above_boundaries(v0, vT, dq, duration, aM), highest_boundary, highest_coast);
  } else if (dq <= distance_with_coast_velocity(input, lowest_boundary, duration)) {
    coast_velocity = std::clamp(-coast_velocity_above_boundaries(-v0, -vT, -dq, duration, aM), lowest_coast, lowest_boundary);
  } else {
    const double coast_time = duration - velocity_change_time;
    const double ramps_distance = std::abs(vT - v0) * (v0 + vT) / (2.0 * aM);
    coast_velocity = coast_time > 0.0 ? std::clamp((dq - ramps_distance) / coast_time, lowest_boundary, highest_boundary)
                                      : lowest_boundary;
  }

  // The phases add up to exactly `duration`: rounding that makes the ramps overrun it is taken off the last ramp.
  const double first_ramp = std::min(std::abs(coast_velocity - v0) / aM, duration);
  double last_ramp = std::abs(vT - coast_velocity) / aM;
  const double coast = std::max(duration - first_ramp - last_ramp, 0.0);
  if (coast == 0.0) last_ramp = duration - first_ramp;
  const ProfileCase profile_case =
      coast <= 0.0 ? ProfileCase::peak : (std::abs(coast_velocity) >= vM ? ProfileCase::velocity_limit : ProfileCase::coast);
  return assemble_profile(input, coast_velocity, std::copysign(aM, coast_velocity - v0), std::copysign(aM, vT - coast_velocity),
                          first_ramp, coast, last_ramp, profile_case);
}

}  // namespace detail
}  // namespace toptraj
