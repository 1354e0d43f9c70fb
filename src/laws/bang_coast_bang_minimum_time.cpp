// Minimum-time bang-coast-bang profile (§3, eqs. 23-33) for any boundary state.
//
// By Pontryagin's principle the time-optimal control of a double integrator with |v| <= vM and |a| <= aM is
// one ramp at a = +-aM, possibly a coast on the velocity limit, and one ramp at -a. For each direction of the
// first ramp there are two candidates, named by what they reach:
//   velocity_limit: ramp to vc = sign(a) vM, coast, ramp to vT (case 1, eqs. 28-30);
//   peak:           ramp to a peak vp and straight on to vT, with vp^2 = a dq + (v0^2 + vT^2)/2 from eq. 32
//                   (a = +-aM); both roots +-|vp| are tried, which covers overshoot and away-pointing v0.
// Every candidate goes through one check; the fastest accepted one is the answer.

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "laws/bang_coast_bang_detail.hpp"
#include "toptraj/bang_coast_bang.hpp"

namespace toptraj {
namespace {

// Signed phase durations of a candidate before it is accepted.
struct Candidate {
  double coast_velocity = 0.0;      // [rad/s]
  double first_acceleration = 0.0;  // [rad/s^2] +-aM; the last ramp has the opposite sign
  double first_ramp = 0.0;          // [s]
  double coast = 0.0;               // [s]
  double last_ramp = 0.0;           // [s]
  ProfileCase profile_case = ProfileCase::peak;
};

// The rounding each test allows is relative to the terms that candidate sums, not to the input's scales: a
// displacement far below vM^2 / aM (4.5e-8 rad against 2.6e6 rad in a soak problem) must not be met by the
// zero-duration candidate within a slack of 1e-12 vM^2 / aM.
class CandidateSelector {
 public:
  explicit CandidateSelector(const BangCoastBangInput& input) : input_(input) {}

  // The one acceptance check: no negative phase, |vc| <= vM, end velocity and end position met.
  void consider(const Candidate& candidate) {
    const double v0 = input_.start_velocity, vT = input_.end_velocity, vc = candidate.coast_velocity;
    const double aM = input_.max_acceleration, slack = detail::kBangCoastBangRelativeSlack;
    // The terms of eqs. 29 and 32 (ramps' distance, peak^2 / aM), each ramp's velocity change over aM, and the
    // coast: a distance of the size of dq and those terms, over vc.
    const double ramp_terms = (2.0 * vc * vc + v0 * v0 + vT * vT) / (2.0 * aM);
    const double ramps_time = (std::abs(vc - v0) + std::abs(vc - vT)) / aM;
    const double time_slack = slack * (ramps_time + std::abs(candidate.coast) +
                                       (vc != 0.0 ? (std::abs(input_.displacement) + ramp_terms) / std::abs(vc) : 0.0));
    const double velocity_slack = slack * std::max({std::abs(v0), std::abs(vc), std::abs(vT)});
    if (candidate.first_ramp < -time_slack || candidate.coast < -time_slack || candidate.last_ramp < -time_slack) return;
    if (std::abs(vc) > input_.max_velocity + velocity_slack) return;
    const double first_ramp = std::max(candidate.first_ramp, 0.0);
    const double coast = std::max(candidate.coast, 0.0);
    const double last_ramp = std::max(candidate.last_ramp, 0.0);
    const double last_acceleration = -candidate.first_acceleration;
    const double end_velocity = vc + last_acceleration * last_ramp;
    if (std::abs(end_velocity - vT) > velocity_slack + std::abs(last_acceleration) * time_slack) return;
    const double first_distance = 0.5 * (v0 + vc) * first_ramp, coast_distance = vc * coast,
                 last_distance = 0.5 * (vc + vT) * last_ramp;
    // The distances' own rounding, and what clamping a phase of -time_slack to 0 moves the end by.
    const double distance_slack =
        slack * (std::abs(input_.displacement) + ramp_terms + std::abs(first_distance) + std::abs(coast_distance) +
                 std::abs(last_distance)) +
        std::max({std::abs(v0), std::abs(vc), std::abs(vT)}) * time_slack;
    if (std::abs(first_distance + coast_distance + last_distance - input_.displacement) > distance_slack) return;
    const double duration = first_ramp + coast + last_ramp;
    if (duration >= best_duration_) return;
    best_duration_ = duration;
    best_ = detail::assemble_profile(input_, std::clamp(vc, -input_.max_velocity, input_.max_velocity),
                                     candidate.first_acceleration, last_acceleration, first_ramp, coast, last_ramp,
                                     candidate.profile_case);
  }

  bool found() const { return best_duration_ < std::numeric_limits<double>::infinity(); }
  const BangCoastBangProfile& best() const { return best_; }

 private:
  BangCoastBangInput input_;
  double best_duration_ = std::numeric_limits<double>::infinity();
  BangCoastBangProfile best_;
};

// Case 1 (eqs. 28-30): ramp to vc = sign(a) vM, coast for the remaining distance, ramp to vT.
Candidate velocity_limit_candidate(const BangCoastBangInput& input, double first_acceleration) {
  const double v0 = input.start_velocity, vT = input.end_velocity;
  const double coast_velocity = std::copysign(input.max_velocity, first_acceleration);
  const double ramp_distance = (2.0 * coast_velocity * coast_velocity - v0 * v0 - vT * vT) / (2.0 * first_acceleration);
  return {coast_velocity, first_acceleration, (coast_velocity - v0) / first_acceleration,
          (input.displacement - ramp_distance) / coast_velocity, (coast_velocity - vT) / first_acceleration,
          ProfileCase::velocity_limit};
}

// Case 2 (eqs. 31-33): no coast; the peak velocity vp solves dq = (2 vp^2 - v0^2 - vT^2) / (2a).
Candidate peak_candidate(const BangCoastBangInput& input, double first_acceleration, double peak_velocity) {
  return {peak_velocity, first_acceleration, (peak_velocity - input.start_velocity) / first_acceleration, 0.0,
          (peak_velocity - input.end_velocity) / first_acceleration, ProfileCase::peak};
}

}  // namespace

BangCoastBangProfile minimum_time_profile(const BangCoastBangInput& raw_input) {
  const BangCoastBangInput input = detail::checked_input(raw_input);
  const double v0 = input.start_velocity, vT = input.end_velocity;
  CandidateSelector selector(input);
  for (const double direction : {1.0, -1.0}) {
    const double first_acceleration = direction * input.max_acceleration;
    selector.consider(velocity_limit_candidate(input, first_acceleration));
    const double peak_squared = first_acceleration * input.displacement + 0.5 * (v0 * v0 + vT * vT);
    const double peak_squared_slack =
        detail::kBangCoastBangRelativeSlack * (std::abs(first_acceleration * input.displacement) + 0.5 * (v0 * v0 + vT * vT));
    if (peak_squared < -peak_squared_slack) continue;
    const double peak = std::sqrt(std::max(peak_squared, 0.0));
    selector.consider(peak_candidate(input, first_acceleration, peak));
    selector.consider(peak_candidate(input, first_acceleration, -peak));
  }
  // The velocity-limit and peak candidates of both directions cover every displacement (§3): a miss is a bug.
  if (!selector.found())
    throw std::logic_error("minimum_time_profile: no candidate accepted (internal error) for displacement " +
                           std::to_string(input.displacement) + ", start_velocity " + std::to_string(v0) +
                           ", end_velocity " + std::to_string(vT));
  return selector.best();
}

}  // namespace toptraj
