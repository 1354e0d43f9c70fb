#include "nlp/blend_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

namespace toptraj {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Two unit directions closer than this are one line: the waypoint is passed at speed.
constexpr double kCollinearDirectionGap = 1e-12;
// variable_scales() rescales a corner whose speeds or blend duration are naturally below this (in the NLP's
// units; where they are of the others' size the solver needs no help), never below the smallest scale.
constexpr double kLargestSmallScale = 1e-4;
constexpr double kSmallestVariableScale = 1e-12;
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
constexpr double kVelocityChangeRoundingUlps = 8.0;
// Ipopt's constraint tolerance (constr_viol_tol, nlp/ipopt/ipopt_backend.cpp): a length row whose rounding at a
// point exceeds it cannot be met there (segments_unresolved_at()).
constexpr double kResolvableLengthRow = 1e-10;

double geometric_mean(const std::vector<double>& values) {
  double log_sum = 0.0;
  for (double value : values) log_sum += std::log(value);
  return std::exp(log_sum / static_cast<double>(values.size()));
}

std::vector<int> moving_joints_of(const Eigen::VectorXd& first, const Eigen::VectorXd& second) {
  std::vector<int> joints;
  for (int j = 0; j < first.size(); ++j)
    if (first(j) != 0.0 || (second.size() > 0 && second(j) != 0.0)) joints.push_back(j);
  return joints;
}

}  // namespace

BlendNlp::BlendNlp(const Problem& problem, const BlendedPlan& reference, double short_blend_duration,
                   const std::vector<char>& coasting)
    : problem_(problem), reference_(reference) {
  const int segment_count = problem.segment_count();
  if (segment_count < 1) throw std::invalid_argument("problem.waypoints: need at least 2 waypoints, got " +
                                                     std::to_string(problem.waypoint_count()));
  if (static_cast<int>(reference.segments.size()) != segment_count)
    throw std::invalid_argument("reference.segments: expected " + std::to_string(segment_count) + ", got " +
                                std::to_string(reference.segments.size()));
  if (static_cast<int>(reference.corners.size()) != segment_count - 1)
    throw std::invalid_argument("reference.corners: expected " + std::to_string(segment_count - 1) + ", got " +
                                std::to_string(reference.corners.size()));
  const std::vector<SegmentLine> lines = segment_lines(problem, reference);

  std::vector<double> speed_limits, acceleration_limits;
  for (const SegmentLine& line : lines) {
    speed_limits.push_back(line.speed_limit);
    acceleration_limits.push_back(line.acceleration_limit);
  }
  speed_unit_ = geometric_mean(speed_limits);
  acceleration_unit_ = geometric_mean(acceleration_limits);
  time_unit_ = speed_unit_ / acceleration_unit_;
  length_unit_ = speed_unit_ * time_unit_;
  acceleration_limits_ = problem.limits.acceleration / acceleration_unit_;
  velocity_limits_ = problem.limits.velocity / speed_unit_;

  // Variables in path order.
  int next = 0;
  start_.duration = reference.start.duration / time_unit_;
  start_.direction = lines.front().direction;
  start_.velocity = problem.start_velocity / speed_unit_;
  if (start_.duration > 0.0) start_.speed = next++;
  else start_.fixed_speed = reference.start.speed / speed_unit_;
  segments_.resize(segment_count);
  corners_.resize(segment_count - 1);
  for (int i = 0; i < segment_count; ++i) {
    segments_[i].peak = next++;
    segments_[i].coast = next++;
    if (i + 1 < segment_count) {
      Corner& corner = corners_[i];
      corner.entry = next++;
      corner.exit = next++;
      corner.duration = next++;
    }
  }
  end_.duration = reference.end.duration / time_unit_;
  end_.direction = lines.back().direction;
  end_.velocity = problem.end_velocity / speed_unit_;
  if (end_.duration > 0.0) end_.speed = next++;
  else end_.fixed_speed = reference.end.speed / speed_unit_;
  variable_count_ = next;

  const double tolerance = problem.tolerance / length_unit_;
  for (int k = 0; k + 1 < segment_count; ++k) {
    Corner& corner = corners_[k];
    corner.incoming = lines[k].direction;
    corner.outgoing = lines[k + 1].direction;
    corner.cos_angle = std::clamp(corner.incoming.dot(corner.outgoing), -1.0, 1.0);
    if ((corner.incoming - corner.outgoing).norm() <= kCollinearDirectionGap) corner.kind = CornerKind::pass;
    else corner.kind = tolerance > 0.0 ? CornerKind::blend : CornerKind::stop;
    if (corner.kind == CornerKind::blend) corner.deviation_scale = 1.0 / ((8.0 * tolerance) * (8.0 * tolerance));
    corner.moving_joints = moving_joints_of(corner.incoming, corner.outgoing);
    if (corner.kind == CornerKind::blend) {
      const Eigen::VectorXd turn = corner.outgoing - corner.incoming;
      corner.speed_per_duration = kInfinity;
      for (int j : corner.moving_joints)
        if (turn(j) != 0.0) corner.speed_per_duration = std::min(corner.speed_per_duration, acceleration_limits_(j) / std::abs(turn(j)));
      corner.speed_cap = std::sqrt(8.0 * tolerance * corner.speed_per_duration / turn.norm());
      const double fastest = std::min({corner.speed_cap, lines[k].speed_limit / speed_unit_, lines[k + 1].speed_limit / speed_unit_});
      if (fastest / corner.speed_per_duration < short_blend_duration) corner.kind = CornerKind::short_blend;
    }
    if (corner.kind == CornerKind::blend) {
      std::vector<BlendAccelerationForm> forms;
      for (int j : corner.moving_joints) {
        const double alpha = -corner.incoming(j) / acceleration_limits_(j), beta = corner.outgoing(j) / acceleration_limits_(j);
        forms.push_back({alpha, beta});
        forms.push_back({-alpha, -beta});
      }
      corner.acceleration_forms = needed_acceleration_forms(forms);
    }
  }
  start_.moving_joints = moving_joints_of(start_.direction, Eigen::VectorXd());
  end_.moving_joints = moving_joints_of(end_.direction, Eigen::VectorXd());

  for (int i = 0; i < segment_count; ++i) {
    Segment& segment = segments_[i];
    segment.speed_limit = lines[i].speed_limit / speed_unit_;
    segment.acceleration_limit = lines[i].acceleration_limit / acceleration_unit_;
    double base_length = lines[i].length;
    if (i == 0) {
      segment.entry_speed = start_.speed >= 0 ? Term{start_.speed, 0.0} : Term{-1, start_.fixed_speed};
      segment.entry_share = Term{-1, start_.duration};
      base_length += reference.start.speed * reference.start.duration / 2.0;
    } else {
      segment.entry_speed = Term{corners_[i - 1].exit, 0.0};
      segment.entry_share = Term{corners_[i - 1].duration, 0.0};
    }
    if (i + 1 == segment_count) {
      segment.exit_speed = end_.speed >= 0 ? Term{end_.speed, 0.0} : Term{-1, end_.fixed_speed};
      segment.exit_share = Term{-1, end_.duration};
      base_length += reference.end.speed * reference.end.duration / 2.0;
    } else {
      segment.exit_speed = Term{corners_[i].entry, 0.0};
      segment.exit_share = Term{corners_[i].duration, 0.0};
    }
    segment.length = base_length / length_unit_;
    const bool forced = static_cast<std::size_t>(i) < coasting.size() && coasting[i] != 0;
    segment.coasts_only = i > 0 && i + 1 < segment_count && corners_[i - 1].kind != CornerKind::stop &&
                          corners_[i].kind != CornerKind::stop &&
                          (forced || segment.length < segment.speed_limit * short_blend_duration);
  }

  // Constraint rows in path order.
  int row = 0;
  for (int i = 0; i < segment_count; ++i) {
    segments_[i].length_row = row;
    row += 3;  // length, peak >= entry, peak >= exit
    if (i + 1 < segment_count) {
      Corner& corner = corners_[i];
      corner.first_row = row;
      if (corner.kind == CornerKind::pass) row += 1;
      if (corner.kind == CornerKind::short_blend) row += 2;
      if (corner.kind == CornerKind::blend) row += static_cast<int>(corner.acceleration_forms.size()) + 1;
    }
  }
  constraint_count_ = row;

  // Sparsity structures, recorded from the same traversal that computes the values.
  const std::vector<double> probe = cold_start();
  visit_jacobian(probe, [&](int r, int c, double) {
    jacobian_rows_.push_back(r);
    jacobian_columns_.push_back(c);
  });
  std::map<std::pair<int, int>, int> slots;
  const std::vector<double> unit_multipliers(constraint_count_, 1.0);
  visit_hessian(probe, 1.0, unit_multipliers, [&](int r, int c, double) {
    const auto key = std::make_pair(std::max(r, c), std::min(r, c));
    auto [found, inserted] = slots.try_emplace(key, static_cast<int>(hessian_rows_.size()));
    if (inserted) {
      hessian_rows_.push_back(key.first);
      hessian_columns_.push_back(key.second);
    }
    hessian_slot_of_emission_.push_back(found->second);
  });
}

int BlendNlp::short_blend_count() const {
  return static_cast<int>(std::count_if(corners_.begin(), corners_.end(),
                                        [](const Corner& corner) { return corner.kind == CornerKind::short_blend; }));
}

int BlendNlp::coasting_segment_count() const {
  return static_cast<int>(std::count_if(segments_.begin(), segments_.end(), [](const Segment& s) { return s.coasts_only; }));
}

std::vector<char> BlendNlp::segments_unresolved_at(std::span<const double> x) const {
  const int segment_count = static_cast<int>(segments_.size());
  std::vector<char> unresolved(segments_.size(), 0);
  for (int i = 1; i + 1 < segment_count; ++i) {
    const Segment& s = segments_[i];
    if (corners_[i - 1].kind == CornerKind::stop || corners_[i].kind == CornerKind::stop) continue;
    const double peak = x[s.peak], entry = value(s.entry_speed, x), exit = value(s.exit_speed, x);
    const double terms = (2.0 * peak * peak + entry * entry + exit * exit) / (2.0 * s.acceleration_limit);
    unresolved[i] = kEpsilon * terms > kResolvableLengthRow * s.length;
  }
  return unresolved;
}

double BlendNlp::corner_speed_limit(int k) const {
  const double shared = std::min(segments_[k].speed_limit, segments_[k + 1].speed_limit);
  return corners_[k].kind == CornerKind::short_blend ? std::min(shared, corners_[k].speed_cap) : shared;
}

double BlendNlp::blend_minimum_duration(const Corner& corner, double entry, double exit) const {
  double duration = 0.0;
  for (int j : corner.moving_joints) {
    const double into = entry * corner.incoming(j), out_of = exit * corner.outgoing(j);
    // The velocity change plus its rounding, here and where the trajectory's pieces are built and checked: at a
    // near-collinear corner it is a difference of nearly equal numbers, and a few ulps of them are a large
    // part of it (an acceleration 5e-6 above its limit otherwise).
    const double change = std::abs(out_of - into) + kVelocityChangeRoundingUlps * kEpsilon * (std::abs(out_of) + std::abs(into));
    duration = std::max(duration, change / acceleration_limits_(j));
  }
  return duration;
}

// The boundary blend's speed s must satisfy |s u_j - v_j| <= amax_j t for every joint (and 0 <= s <= limit).
double BlendNlp::boundary_speed_lower(const Boundary& boundary, double speed_limit) const {
  double lower = 0.0;
  for (int j : boundary.moving_joints) {
    const double reach = acceleration_limits_(j) * boundary.duration;
    const double u = boundary.direction(j);
    lower = std::max(lower, u > 0.0 ? (boundary.velocity(j) - reach) / u : (boundary.velocity(j) + reach) / u);
  }
  return std::min(lower, speed_limit);
}

double BlendNlp::boundary_speed_upper(const Boundary& boundary, double speed_limit) const {
  double upper = speed_limit;
  for (int j : boundary.moving_joints) {
    const double reach = acceleration_limits_(j) * boundary.duration;
    const double u = boundary.direction(j);
    upper = std::min(upper, u > 0.0 ? (boundary.velocity(j) + reach) / u : (boundary.velocity(j) - reach) / u);
  }
  return upper;
}

void BlendNlp::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  for (const Segment& segment : segments_) {
    lower[segment.peak] = 0.0;
    upper[segment.peak] = segment.speed_limit;
    lower[segment.coast] = 0.0;
    upper[segment.coast] = kInfinity;
  }
  for (int k = 0; k < static_cast<int>(corners_.size()); ++k) {
    const Corner& corner = corners_[k];
    const double incoming_limit = segments_[k].speed_limit, outgoing_limit = segments_[k + 1].speed_limit;
    lower[corner.entry] = lower[corner.exit] = lower[corner.duration] = 0.0;
    switch (corner.kind) {
      case CornerKind::stop:
        upper[corner.entry] = upper[corner.exit] = upper[corner.duration] = 0.0;
        break;
      case CornerKind::pass:
        upper[corner.entry] = upper[corner.exit] = corner_speed_limit(k);
        upper[corner.duration] = 0.0;
        break;
      case CornerKind::short_blend:
        upper[corner.entry] = upper[corner.exit] = corner_speed_limit(k);
        upper[corner.duration] = kInfinity;
        break;
      case CornerKind::blend:
        upper[corner.entry] = incoming_limit;
        upper[corner.exit] = outgoing_limit;
        upper[corner.duration] = kInfinity;
        break;
    }
  }
  // With its duration fixed, a boundary blend's joint acceleration limits |s u_j - v_j| <= amax_j t are an
  // interval of its speed s: bounds, not rows. Rounding of a reference at an end of the interval may leave it
  // empty by a hair; the speed is then fixed at that end.
  auto boundary_bounds = [&](const Boundary& boundary, double speed_limit) {
    if (boundary.speed < 0) return;
    const double speed_upper = boundary_speed_upper(boundary, speed_limit);
    lower[boundary.speed] = std::max(0.0, std::min(boundary_speed_lower(boundary, speed_limit), speed_upper));
    upper[boundary.speed] = std::max(lower[boundary.speed], speed_upper);
  };
  boundary_bounds(start_, segments_.front().speed_limit);
  boundary_bounds(end_, segments_.back().speed_limit);
}

void BlendNlp::constraint_bounds(std::span<double> lower, std::span<double> upper) const {
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const int row = segments_[i].length_row;
    lower[row] = upper[row] = 1.0;
    lower[row + 1] = lower[row + 2] = 0.0;
    upper[row + 1] = upper[row + 2] = segments_[i].coasts_only ? 0.0 : kInfinity;
    if (i + 1 == static_cast<int>(segments_.size())) break;
    const Corner& corner = corners_[i];
    if (corner.kind == CornerKind::pass) lower[corner.first_row] = upper[corner.first_row] = 0.0;
    if (corner.kind == CornerKind::short_blend)
      lower[corner.first_row] = upper[corner.first_row] = lower[corner.first_row + 1] = upper[corner.first_row + 1] = 0.0;
    if (corner.kind == CornerKind::blend) {
      int r = corner.first_row;
      for (std::size_t n = 0; n < corner.acceleration_forms.size(); ++n) {
        lower[r] = -kInfinity;  // alpha e + beta x - b <= 0
        upper[r++] = 0.0;
      }
      lower[r] = -kInfinity;  // (deviation / tolerance)^2 <= 1
      upper[r] = 1.0;
    }
  }
}

double BlendNlp::objective(std::span<const double> x) const {
  double duration = start_.duration + end_.duration;
  for (const Segment& s : segments_)
    duration += (2.0 * x[s.peak] - value(s.entry_speed, x) - value(s.exit_speed, x)) / s.acceleration_limit + x[s.coast];
  for (const Corner& corner : corners_) duration += x[corner.duration];
  return duration;
}

void BlendNlp::objective_gradient(std::span<const double>, std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (const Segment& s : segments_) {
    gradient[s.peak] += 2.0 / s.acceleration_limit;
    gradient[s.coast] += 1.0;
    if (s.entry_speed.index >= 0) gradient[s.entry_speed.index] -= 1.0 / s.acceleration_limit;
    if (s.exit_speed.index >= 0) gradient[s.exit_speed.index] -= 1.0 / s.acceleration_limit;
  }
  for (const Corner& corner : corners_) gradient[corner.duration] += 1.0;
}

void BlendNlp::constraints(std::span<const double> x, std::span<double> values) const {
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const Segment& s = segments_[i];
    const double peak = x[s.peak], entry = value(s.entry_speed, x), exit = value(s.exit_speed, x);
    // §3 eq. 27 (ramps, none when the segment only coasts) + coast + the blends' shares of the line = its length.
    const double ramps = s.coasts_only ? 0.0 : (2.0 * peak * peak - entry * entry - exit * exit) / (2.0 * s.acceleration_limit);
    const double covered = ramps + peak * x[s.coast] + entry * value(s.entry_share, x) / 2.0 + exit * value(s.exit_share, x) / 2.0;
    values[s.length_row] = covered / s.length;
    values[s.length_row + 1] = peak - entry;
    values[s.length_row + 2] = peak - exit;
    if (i + 1 == static_cast<int>(segments_.size())) break;
    const Corner& corner = corners_[i];
    const double e = x[corner.entry], o = x[corner.exit], b = x[corner.duration];
    if (corner.kind == CornerKind::pass) values[corner.first_row] = o - e;
    if (corner.kind == CornerKind::short_blend) {
      values[corner.first_row] = o - e;                                  // one speed through the corner
      values[corner.first_row + 1] = corner.speed_per_duration * b - e;  // its shortest blend, b = e / R
    }
    if (corner.kind == CornerKind::blend) {
      int r = corner.first_row;
      for (const BlendAccelerationForm& form : corner.acceleration_forms) values[r++] = form.alpha * e + form.beta * o - b;
      const double change_squared = e * e + o * o - 2.0 * e * o * corner.cos_angle;
      values[r] = corner.deviation_scale * change_squared * b * b;
    }
  }
}

template <class Emit>
void BlendNlp::visit_jacobian(std::span<const double> x, Emit&& emit) const {
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const Segment& s = segments_[i];
    const double weight = 1.0 / s.length, a = s.acceleration_limit;
    const double peak = x[s.peak], entry = value(s.entry_speed, x), exit = value(s.exit_speed, x);
    const double ramps = s.coasts_only ? 0.0 : 1.0;  // the ramp term's factor
    const int row = s.length_row;
    emit(row, s.peak, weight * (ramps * 2.0 * peak / a + x[s.coast]));
    emit(row, s.coast, weight * peak);
    if (s.entry_speed.index >= 0) emit(row, s.entry_speed.index, weight * (-ramps * entry / a + value(s.entry_share, x) / 2.0));
    if (s.entry_share.index >= 0) emit(row, s.entry_share.index, weight * entry / 2.0);
    if (s.exit_speed.index >= 0) emit(row, s.exit_speed.index, weight * (-ramps * exit / a + value(s.exit_share, x) / 2.0));
    if (s.exit_share.index >= 0) emit(row, s.exit_share.index, weight * exit / 2.0);
    emit(row + 1, s.peak, 1.0);
    if (s.entry_speed.index >= 0) emit(row + 1, s.entry_speed.index, -1.0);
    emit(row + 2, s.peak, 1.0);
    if (s.exit_speed.index >= 0) emit(row + 2, s.exit_speed.index, -1.0);
    if (i + 1 == static_cast<int>(segments_.size())) break;
    const Corner& corner = corners_[i];
    if (corner.kind == CornerKind::pass || corner.kind == CornerKind::short_blend) {
      emit(corner.first_row, corner.entry, -1.0);
      emit(corner.first_row, corner.exit, 1.0);
    }
    if (corner.kind == CornerKind::short_blend) {
      emit(corner.first_row + 1, corner.entry, -1.0);
      emit(corner.first_row + 1, corner.duration, corner.speed_per_duration);
    }
    if (corner.kind == CornerKind::blend) {
      int r = corner.first_row;
      for (const BlendAccelerationForm& form : corner.acceleration_forms) {
        emit(r, corner.entry, form.alpha);
        emit(r, corner.exit, form.beta);
        emit(r, corner.duration, -1.0);
        ++r;
      }
      const double e = x[corner.entry], o = x[corner.exit], b = x[corner.duration], c = corner.cos_angle;
      const double scale = corner.deviation_scale;
      const double change_squared = e * e + o * o - 2.0 * e * o * c;
      emit(r, corner.entry, scale * 2.0 * (e - o * c) * b * b);
      emit(r, corner.exit, scale * 2.0 * (o - e * c) * b * b);
      emit(r, corner.duration, scale * 2.0 * change_squared * b);
    }
  }
}

template <class Emit>
void BlendNlp::visit_hessian(std::span<const double> x, double, std::span<const double> multipliers, Emit&& emit) const {
  // The objective is linear: only the constraints contribute.
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const Segment& s = segments_[i];
    const double factor = multipliers[s.length_row] / s.length, a = s.acceleration_limit;
    const double ramps = s.coasts_only ? 0.0 : 1.0;  // the ramp term's factor
    emit(s.peak, s.peak, ramps * factor * 2.0 / a);
    emit(s.coast, s.peak, factor);
    if (s.entry_speed.index >= 0) {
      emit(s.entry_speed.index, s.entry_speed.index, -ramps * factor / a);
      if (s.entry_share.index >= 0) emit(s.entry_share.index, s.entry_speed.index, factor / 2.0);
    }
    if (s.exit_speed.index >= 0) {
      emit(s.exit_speed.index, s.exit_speed.index, -ramps * factor / a);
      if (s.exit_share.index >= 0) emit(s.exit_share.index, s.exit_speed.index, factor / 2.0);
    }
    if (i + 1 == static_cast<int>(segments_.size())) break;
    const Corner& corner = corners_[i];
    if (corner.kind != CornerKind::blend) continue;
    const int row = corner.first_row + static_cast<int>(corner.acceleration_forms.size());
    const double factor_deviation = multipliers[row] * corner.deviation_scale;
    const double e = x[corner.entry], o = x[corner.exit], b = x[corner.duration], c = corner.cos_angle;
    const double change_squared = e * e + o * o - 2.0 * e * o * c;
    emit(corner.entry, corner.entry, factor_deviation * 2.0 * b * b);
    emit(corner.exit, corner.entry, factor_deviation * -2.0 * c * b * b);
    emit(corner.exit, corner.exit, factor_deviation * 2.0 * b * b);
    emit(corner.duration, corner.entry, factor_deviation * 4.0 * b * (e - o * c));
    emit(corner.duration, corner.exit, factor_deviation * 4.0 * b * (o - e * c));
    emit(corner.duration, corner.duration, factor_deviation * 2.0 * change_squared);
  }
}

void BlendNlp::jacobian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(jacobian_rows_.begin(), jacobian_rows_.end(), rows.begin());
  std::copy(jacobian_columns_.begin(), jacobian_columns_.end(), columns.begin());
}

void BlendNlp::jacobian_values(std::span<const double> x, std::span<double> values) const {
  std::size_t n = 0;
  visit_jacobian(x, [&](int, int, double v) { values[n++] = v; });
}

void BlendNlp::hessian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows.begin());
  std::copy(hessian_columns_.begin(), hessian_columns_.end(), columns.begin());
}

void BlendNlp::hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                              std::span<double> values) const {
  std::fill(values.begin(), values.end(), 0.0);
  std::size_t n = 0;
  visit_hessian(x, objective_factor, multipliers, [&](int, int, double v) { values[hessian_slot_of_emission_[n++]] += v; });
}

std::vector<double> BlendNlp::variables_from_plan(const BlendedPlan& plan) const {
  std::vector<double> x(variable_count_, 0.0);
  for (int k = 0; k < static_cast<int>(corners_.size()); ++k) {
    const Corner& corner = corners_[k];
    const CornerBlend& blend = plan.corners[k];
    if (corner.kind == CornerKind::stop) continue;
    x[corner.entry] = blend.entry_speed / speed_unit_;
    x[corner.exit] = blend.exit_speed / speed_unit_;
    if (corner.kind == CornerKind::pass) x[corner.entry] = x[corner.exit] = std::min(x[corner.entry], x[corner.exit]);
    else if (corner.kind == CornerKind::short_blend) {
      x[corner.entry] = x[corner.exit] = std::min({x[corner.entry], x[corner.exit], corner_speed_limit(k)});
      x[corner.duration] = x[corner.entry] / corner.speed_per_duration;
    } else x[corner.duration] = blend.duration / time_unit_;
  }
  if (start_.speed >= 0) x[start_.speed] = plan.start.speed / speed_unit_;
  if (end_.speed >= 0) x[end_.speed] = plan.end.speed / speed_unit_;
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const Segment& s = segments_[i];
    const double entry = value(s.entry_speed, x), exit = value(s.exit_speed, x);
    const double peak = s.coasts_only ? (entry + exit) / 2.0 : plan.segments[i].peak_speed / speed_unit_;
    const double ramps = s.coasts_only ? 0.0 : (2.0 * peak * peak - entry * entry - exit * exit) / (2.0 * s.acceleration_limit);
    const double remaining = s.length - entry * value(s.entry_share, x) / 2.0 - exit * value(s.exit_share, x) / 2.0;
    x[s.peak] = peak;
    x[s.coast] = peak > 0.0 ? std::max(0.0, (remaining - ramps) / peak) : 0.0;
  }
  return x;
}

std::vector<double> BlendNlp::cold_start() const {
  std::vector<double> x(variable_count_, 0.0);
  for (int k = 0; k < static_cast<int>(corners_.size()); ++k) {
    const Corner& corner = corners_[k];
    const double incoming_limit = segments_[k].speed_limit, outgoing_limit = segments_[k + 1].speed_limit;
    if (corner.kind == CornerKind::pass) x[corner.entry] = x[corner.exit] = std::min(incoming_limit, outgoing_limit) / 2.0;
    if (corner.kind == CornerKind::short_blend) {
      x[corner.entry] = x[corner.exit] = corner_speed_limit(k) / 2.0;
      x[corner.duration] = x[corner.entry] / corner.speed_per_duration;
    }
    if (corner.kind == CornerKind::blend) {
      x[corner.entry] = incoming_limit / 2.0;
      x[corner.exit] = outgoing_limit / 2.0;
      x[corner.duration] = blend_minimum_duration(corner, x[corner.entry], x[corner.exit]);
    }
  }
  auto boundary_speed = [&](const Boundary& boundary, double speed_limit) {
    if (boundary.speed < 0) return;
    const double lower = boundary_speed_lower(boundary, speed_limit), upper = boundary_speed_upper(boundary, speed_limit);
    x[boundary.speed] = std::max(0.0, std::clamp(speed_limit / 2.0, std::min(lower, upper), upper));
  };
  boundary_speed(start_, segments_.front().speed_limit);
  boundary_speed(end_, segments_.back().speed_limit);
  for (const Segment& s : segments_) x[s.peak] = s.speed_limit / 2.0;
  return x;
}

BlendedPlan BlendNlp::plan_from_variables(std::span<const double> x, double shrink) const {
  BlendedPlan plan;
  plan.corners.resize(corners_.size());
  plan.segments.resize(segments_.size());
  std::vector<double> repaired(x.begin(), x.end());

  auto boundary_speed = [&](const Boundary& boundary, double speed_limit) {
    if (boundary.speed < 0) return boundary.fixed_speed;
    const double lower = boundary_speed_lower(boundary, speed_limit), upper = boundary_speed_upper(boundary, speed_limit);
    repaired[boundary.speed] = std::max(0.0, std::clamp(shrink * x[boundary.speed], std::min(lower, upper), upper));
    return repaired[boundary.speed];
  };
  plan.start = BoundaryBlend{reference_.start.duration, boundary_speed(start_, segments_.front().speed_limit) * speed_unit_};
  plan.end = BoundaryBlend{reference_.end.duration, boundary_speed(end_, segments_.back().speed_limit) * speed_unit_};

  for (int k = 0; k < static_cast<int>(corners_.size()); ++k) {
    const Corner& corner = corners_[k];
    const double incoming_limit = segments_[k].speed_limit, outgoing_limit = segments_[k + 1].speed_limit;
    double entry = 0.0, exit = 0.0, duration = 0.0;
    if (corner.kind == CornerKind::pass) {
      entry = exit = std::clamp(shrink * (x[corner.entry] + x[corner.exit]) / 2.0, 0.0, std::min(incoming_limit, outgoing_limit));
    } else if (corner.kind == CornerKind::blend || corner.kind == CornerKind::short_blend) {
      if (corner.kind == CornerKind::short_blend) {
        entry = exit = std::clamp(shrink * (x[corner.entry] + x[corner.exit]) / 2.0, 0.0, corner_speed_limit(k));
      } else {
        entry = std::clamp(shrink * x[corner.entry], 0.0, incoming_limit);
        exit = std::clamp(shrink * x[corner.exit], 0.0, outgoing_limit);
      }
      duration = std::max(x[corner.duration], blend_minimum_duration(corner, entry, exit));
      if (entry == 0.0 && exit == 0.0) duration = 0.0;
      // The velocity change as the exact check takes it: from cos_angle, rounded to an ulp, its square at a
      // near-collinear corner is a difference of nearly equal terms (2e-6 relative at a turn of 1e-5).
      const double change = (exit * corner.outgoing - entry * corner.incoming).norm();
      const double deviation_ratio = corner.deviation_scale * change * change * duration * duration;
      if (deviation_ratio > 1.0) {
        // Scaling speeds and duration by f scales the deviation by f^2 and keeps the accelerations.
        const double factor = std::pow(deviation_ratio, -0.25) * (1.0 - 1e-12);
        entry *= factor;
        exit *= factor;
        duration *= factor;
      }
    }
    repaired[corner.entry] = entry;
    repaired[corner.exit] = exit;
    repaired[corner.duration] = duration;
    plan.corners[k] = CornerBlend{entry * speed_unit_, exit * speed_unit_, duration * time_unit_};
  }

  const std::vector<SegmentLine> lines = segment_lines(problem_, plan);
  for (int i = 0; i < static_cast<int>(segments_.size()); ++i) {
    const Segment& s = segments_[i];
    const double entry = value(s.entry_speed, repaired), exit = value(s.exit_speed, repaired);
    const double remaining = s.length - entry * value(s.entry_share, repaired) / 2.0 - exit * value(s.exit_share, repaired) / 2.0;
    // The fastest peak that covers the remaining length (§3 eqs. 28 and 32), at least the boundary speeds.
    const double reachable = std::sqrt(std::max(0.0, s.acceleration_limit * remaining + (entry * entry + exit * exit) / 2.0));
    const double peak = std::max({std::min(s.speed_limit, reachable), entry, exit});
    plan.segments[i] = SegmentProfile{peak * speed_unit_, lines[i].acceleration_limit};
  }
  return plan;
}

std::string BlendNlp::repaired_plan(std::span<const double> x, BlendedPlan& plan) const {
  std::string why;
  for (double shrink : {1.0, 1.0 - 1e-12, 1.0 - 1e-10, 1.0 - 1e-8, 1.0 - 1e-6}) {
    plan = plan_from_variables(x, shrink);
    why = plan_inconsistency(problem_, plan);
    if (why.empty()) return why;
  }
  return "no repair made the solution consistent: " + why;
}

std::vector<double> BlendNlp::variable_scales() const {
  std::vector<double> scales(variable_count_, 1.0);
  for (const Corner& corner : corners_) {
    if (corner.kind != CornerKind::blend && corner.kind != CornerKind::short_blend) continue;
    const double ratio = corner.speed_per_duration;  // R: acceleration per unit speed change of the slowest-turning joint
    if (!std::isfinite(ratio)) continue;
    // e = x = speed (at most about the speed unit), and the shortest blend for it, b = speed / R, which is
    // short at a near-collinear corner (R large) whatever the tolerance.
    const double speed = std::clamp(corner.speed_cap, kSmallestVariableScale, 1.0);
    const double duration = std::clamp(speed / ratio, kSmallestVariableScale, 1.0);
    if (!(speed < kLargestSmallScale) && !(duration < kLargestSmallScale)) continue;
    scales[corner.entry] = scales[corner.exit] = speed;
    scales[corner.duration] = duration;
  }
  // A coasting segment lasts about its length over its speed.
  for (const Segment& s : segments_)
    if (s.coasts_only) scales[s.coast] = std::clamp(s.length / s.speed_limit, kSmallestVariableScale, 1.0);
  return scales;
}

}  // namespace toptraj
