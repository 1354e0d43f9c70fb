#include "nlp/spline_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "toptraj/polynomial_segments.hpp"

namespace toptraj {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double power_of(double value, int power) { return power == 0 ? 1.0 : (power == 1 ? value : value * value); }

// Index of the waypoint at a waypoint knot.
int waypoint_of(const detail::KnotLayout& layout, int knot) {
  return static_cast<int>(std::lower_bound(layout.waypoint_knots.begin(), layout.waypoint_knots.end(), knot) -
                          layout.waypoint_knots.begin());
}

}  // namespace

SplineNlp::SplineNlp(const Problem& problem, detail::KnotLayout layout, double time_unit, double minimum_piece_duration,
                     SpeedBound speed_bound)
    : SplineNlp(problem, layout, time_unit, minimum_piece_duration,
                std::vector<char>(static_cast<std::size_t>(problem.joint_count() * layout.piece_count()),
                                  speed_bound == SpeedBound::exact ? 1 : 0)) {}

SplineNlp::SplineNlp(const Problem& problem, detail::KnotLayout layout, double time_unit, double minimum_piece_duration,
                     std::vector<char> exact_pieces, MidpointRows midpoint_rows)
    : problem_(problem),
      layout_(std::move(layout)),
      time_unit_(time_unit),
      minimum_piece_duration_(minimum_piece_duration),
      exact_pieces_(std::move(exact_pieces)),
      midpoint_rows_(midpoint_rows) {
  if (static_cast<int>(exact_pieces_.size()) != problem_.joint_count() * layout_.piece_count())
    throw std::invalid_argument("SplineNlp: " + std::to_string(exact_pieces_.size()) + " speed bound choices for " +
                                std::to_string(problem_.joint_count() * layout_.piece_count()) + " joint pieces");
  margin_slot_.assign(exact_pieces_.size(), -1);
  for (std::size_t p = 0; p < exact_pieces_.size(); ++p)
    if (exact_pieces_[p]) margin_slot_[p] = exact_count_++;
  if (static_cast<int>(layout_.waypoint_knots.size()) != problem_.waypoint_count())
    throw std::invalid_argument("SplineNlp: the layout has " + std::to_string(layout_.waypoint_knots.size()) +
                                " waypoints, the problem " + std::to_string(problem_.waypoint_count()));
  if (!(time_unit_ > 0.0) || !(minimum_piece_duration_ > 0.0))
    throw std::invalid_argument("SplineNlp: time unit and minimum piece duration must be > 0");
  extra_slot_.assign(static_cast<std::size_t>(layout_.knot_count()), -1);
  for (int k = 0; k < layout_.knot_count(); ++k)
    if (!layout_.is_waypoint(k)) extra_slot_[k] = extra_count_++;
  per_joint_ = 2 * layout_.knot_count() + extra_count_;
  variable_count_ = layout_.piece_count() + problem_.joint_count() * per_joint_ + 2 * exact_count_;
  add_rows();
  index_derivatives();
}

int SplineNlp::velocity_index(int joint, int knot) const { return layout_.piece_count() + joint * per_joint_ + knot; }
double SplineNlp::acceleration_unit(int joint) const {
  return std::min(problem_.limits.acceleration(joint), kMaxAccelerationRatio * problem_.limits.velocity(joint) / time_unit_);
}
int SplineNlp::acceleration_index(int joint, int knot) const {
  return layout_.piece_count() + joint * per_joint_ + layout_.knot_count() + knot;
}
int SplineNlp::position_index(int joint, int knot) const {
  const int slot = extra_slot_[knot];
  return slot < 0 ? -1 : layout_.piece_count() + joint * per_joint_ + 2 * layout_.knot_count() + slot;
}
int SplineNlp::margin_index(int joint, int piece, int side) const {
  const int slot = margin_slot_[static_cast<std::size_t>(joint * layout_.piece_count() + piece)];
  return slot < 0 ? -1 : layout_.piece_count() + problem_.joint_count() * per_joint_ + 2 * slot + side;
}

void SplineNlp::add_rows() {
  const double bound = 1.0 - kLimitMargin;
  const bool jerk_limited = problem_.limits.has_jerk();
  for (int j = 0; j < problem_.joint_count(); ++j) {
    const double velocity_limit = problem_.limits.velocity(j);
    const double ratio = acceleration_unit(j) * time_unit_ / velocity_limit;  // r_j
    const double position_unit = velocity_limit * time_unit_;
    for (int i = 0; i < layout_.piece_count(); ++i) {
      const int x = duration_index(i);
      const int v0 = velocity_index(j, i), v1 = velocity_index(j, i + 1);
      const int a0 = acceleration_index(j, i), a1 = acceleration_index(j, i + 1);
      auto row = [&](double lower, double upper, std::initializer_list<Monomial> terms, double constant = 0.0) {
        Row r;
        r.constant = constant;
        r.lower = lower;
        r.upper = upper;
        r.first = static_cast<int>(monomials_.size());
        monomials_.insert(monomials_.end(), terms);
        r.end = static_cast<int>(monomials_.size());
        rows_.push_back(r);
      };
      // Position: the waypoint knots' scaled positions are constants, the extra knots' are variables.
      double constant = 0.0;
      std::vector<Monomial> position_terms;
      for (const auto& [knot, sign] : {std::pair{i + 1, 1.0}, std::pair{i, -1.0}}) {
        if (const int p = position_index(j, knot); p >= 0)
          position_terms.push_back({sign, p, -1, 0});
        else
          constant += sign * problem_.waypoints(j, waypoint_of(layout_, knot)) / position_unit;
      }
      position_terms.push_back({-1.0, v0, x, 1});
      position_terms.push_back({-ratio / 3.0, a0, x, 2});
      position_terms.push_back({-ratio / 6.0, a1, x, 2});
      Row position_row;
      position_row.constant = constant;
      position_row.first = static_cast<int>(monomials_.size());
      monomials_.insert(monomials_.end(), position_terms.begin(), position_terms.end());
      position_row.end = static_cast<int>(monomials_.size());
      rows_.push_back(position_row);
      row(0.0, 0.0, {{1.0, v1, -1, 0}, {-1.0, v0, -1, 0}, {-ratio / 2.0, a0, x, 1}, {-ratio / 2.0, a1, x, 1}});
      if (margin_index(j, i, 0) < 0) {  // conservative: the control points after one subdivision
        row(-bound, bound, {{1.0, v0, -1, 0}, {ratio / 4.0, a0, x, 1}});
        if (midpoint_rows_ == MidpointRows::kept)
          row(-bound, bound, {{1.0, v0, -1, 0}, {3.0 * ratio / 8.0, a0, x, 1}, {ratio / 8.0, a1, x, 1}});
        row(-bound, bound, {{1.0, v1, -1, 0}, {-ratio / 4.0, a1, x, 1}});
      } else {
        // Exactly (top of the header): for the upper side (s = 1) the margins are c_k = u - b_k, for the lower
        // side (s = -1) c_k = u + b_k, with b_0 = v^_i, b_1 = v^_i + r a^_i x_i / 2, b_2 = v^_(i+1); then
        // c_1 + w >= 0 and w^2 - c_0 c_2 = w^2 - u^2 + s u (v^_i + v^_(i+1)) - v^_i v^_(i+1) <= 0.
        for (const int side : {0, 1}) {
          const double s = side == 0 ? 1.0 : -1.0;
          const int w = margin_index(j, i, side);
          row(0.0, kInfinity, {{-s, v0, -1, 0}, {-s * ratio / 2.0, a0, x, 1}, {1.0, w, -1, 0}}, bound);
          row(-kInfinity, 0.0, {{1.0, w, w, 1}, {s * bound, v0, -1, 0}, {s * bound, v1, -1, 0}, {-1.0, v0, v1, 1}},
              -bound * bound);
        }
      }
      if (jerk_limited) {
        const double jerk_ratio = acceleration_unit(j) / (problem_.limits.jerk(j) * time_unit_);
        // |a_(i+1) - a_i| <= u J h_i, the acceleration's change over the piece at the (shrunk) jerk limit.
        row(-kInfinity, 0.0, {{jerk_ratio, a1, -1, 0}, {-jerk_ratio, a0, -1, 0}, {-bound, x, -1, 0}});
        row(0.0, kInfinity, {{jerk_ratio, a1, -1, 0}, {-jerk_ratio, a0, -1, 0}, {bound, x, -1, 0}});
      }
    }
  }
}

void SplineNlp::index_derivatives() {
  // Entries numbered in the order in which they first occur, as a hash map of (row, column) gave them (so Ipopt sees
  // the same structure, and sums the same terms in the same order). A row's Jacobian entries are searched among that
  // row's, which its monomials add together; a Hessian entry among those of its row (the larger index), found through
  // a list per row (its last entry, then each entry's previous one in that row): a few entries each, so a search
  // costs less than hashing (the hash map was 2-4 % of a 10-waypoint solve's instructions, docs/performance.md).
  std::vector<int> last_in_row(static_cast<std::size_t>(variable_count_), -1), previous_in_row;
  auto hessian_entry = [&](int first, int second) {
    const int row = std::max(first, second), column = std::min(first, second);
    for (int e = last_in_row[row]; e >= 0; e = previous_in_row[e])
      if (hessian_columns_[e] == column) return e;
    const int added = static_cast<int>(hessian_rows_.size());
    hessian_rows_.push_back(row);
    hessian_columns_.push_back(column);
    previous_in_row.push_back(last_in_row[row]);
    last_in_row[row] = added;
    return added;
  };
  for (int r = 0; r < static_cast<int>(rows_.size()); ++r) {
    const int row_begin = static_cast<int>(jacobian_rows_.size());
    auto jacobian_entry = [&](int column) {
      for (int e = row_begin; e < static_cast<int>(jacobian_columns_.size()); ++e)
        if (jacobian_columns_[e] == column) return e;
      jacobian_rows_.push_back(r);
      jacobian_columns_.push_back(column);
      return static_cast<int>(jacobian_columns_.size()) - 1;
    };
    for (int m = rows_[r].first; m < rows_[r].end; ++m) {
      Monomial& term = monomials_[m];
      if (term.a == term.b && term.power != 1) throw std::logic_error("SplineNlp: a cube is not a supported term");
      term.jacobian_a = jacobian_entry(term.a);
      if (term.power >= 1) {
        term.jacobian_b = jacobian_entry(term.b);
        term.hessian_ab = hessian_entry(term.a, term.b);
      }
      if (term.power == 2) term.hessian_bb = hessian_entry(term.b, term.b);
    }
  }
}

void SplineNlp::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  const double bound = 1.0 - kLimitMargin;
  for (int i = 0; i < layout_.piece_count(); ++i) {
    lower[duration_index(i)] = minimum_piece_duration_ / time_unit_;
    upper[duration_index(i)] = kInfinity;
  }
  const int last = layout_.knot_count() - 1;
  for (int j = 0; j < problem_.joint_count(); ++j) {
    for (int k = 0; k <= last; ++k) {
      lower[velocity_index(j, k)] = -bound;
      upper[velocity_index(j, k)] = bound;
      lower[acceleration_index(j, k)] = -bound * problem_.limits.acceleration(j) / acceleration_unit(j);
      upper[acceleration_index(j, k)] = bound * problem_.limits.acceleration(j) / acceleration_unit(j);
      if (const int p = position_index(j, k); p >= 0) {
        lower[p] = -kInfinity;
        upper[p] = kInfinity;
      }
    }
    for (int i = 0; i < layout_.piece_count(); ++i)
      for (const int side : {0, 1}) {
        if (margin_index(j, i, side) < 0) continue;
        lower[margin_index(j, i, side)] = 0.0;
        upper[margin_index(j, i, side)] = 2.0;  // w^2 <= c_0 c_2 <= (2u)^2
      }
    const double start = problem_.start_velocity(j) / problem_.limits.velocity(j);
    const double end = problem_.end_velocity(j) / problem_.limits.velocity(j);
    lower[velocity_index(j, 0)] = upper[velocity_index(j, 0)] = start;
    lower[velocity_index(j, last)] = upper[velocity_index(j, last)] = end;
    if (problem_.limits.has_jerk()) {
      lower[acceleration_index(j, 0)] = upper[acceleration_index(j, 0)] = 0.0;
      lower[acceleration_index(j, last)] = upper[acceleration_index(j, last)] = 0.0;
    }
  }
}

void SplineNlp::constraint_bounds(std::span<double> lower, std::span<double> upper) const {
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    lower[r] = rows_[r].lower;
    upper[r] = rows_[r].upper;
  }
}

double SplineNlp::objective(std::span<const double> x) const {
  double total = 0.0;
  for (int i = 0; i < layout_.piece_count(); ++i) total += x[duration_index(i)];
  return total;
}

void SplineNlp::objective_gradient(std::span<const double> /*x*/, std::span<double> gradient) const {
  std::fill(gradient.begin(), gradient.end(), 0.0);
  for (int i = 0; i < layout_.piece_count(); ++i) gradient[duration_index(i)] = 1.0;
}

void SplineNlp::constraints(std::span<const double> x, std::span<double> values) const {
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    double value = rows_[r].constant;
    for (int m = rows_[r].first; m < rows_[r].end; ++m) {
      const Monomial& term = monomials_[m];
      value += term.coefficient * x[term.a] * (term.power == 0 ? 1.0 : power_of(x[term.b], term.power));
    }
    values[r] = value;
  }
}

void SplineNlp::jacobian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(jacobian_rows_.begin(), jacobian_rows_.end(), rows.begin());
  std::copy(jacobian_columns_.begin(), jacobian_columns_.end(), columns.begin());
}

void SplineNlp::jacobian_values(std::span<const double> x, std::span<double> values) const {
  std::fill(values.begin(), values.end(), 0.0);
  for (const Monomial& term : monomials_) {
    if (term.power == 0) {
      values[term.jacobian_a] += term.coefficient;
      continue;
    }
    values[term.jacobian_a] += term.coefficient * power_of(x[term.b], term.power);
    values[term.jacobian_b] += term.coefficient * term.power * x[term.a] * power_of(x[term.b], term.power - 1);
  }
}

void SplineNlp::hessian_structure(std::span<int> rows, std::span<int> columns) const {
  std::copy(hessian_rows_.begin(), hessian_rows_.end(), rows.begin());
  std::copy(hessian_columns_.begin(), hessian_columns_.end(), columns.begin());
}

void SplineNlp::hessian_values(std::span<const double> x, double /*objective_factor*/, std::span<const double> multipliers,
                               std::span<double> values) const {
  // The objective is linear: only the constraints' bilinear and quadratic terms contribute.
  std::fill(values.begin(), values.end(), 0.0);
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const double multiplier = multipliers[r];
    if (multiplier == 0.0) continue;
    for (int m = rows_[r].first; m < rows_[r].end; ++m) {
      const Monomial& term = monomials_[m];
      if (term.power == 0) continue;
      const double square = term.a == term.b ? 2.0 : 1.0;  // c x_a^2
      values[term.hessian_ab] += square * multiplier * term.coefficient * term.power * power_of(x[term.b], term.power - 1);
      if (term.power == 2) values[term.hessian_bb] += multiplier * term.coefficient * 2.0 * x[term.a];
    }
  }
}

std::vector<double> SplineNlp::variables_from_spline(const detail::KnotSpline& spline) const {
  std::vector<double> x(static_cast<std::size_t>(variable_count_), 0.0);
  for (int i = 0; i < layout_.piece_count(); ++i) x[duration_index(i)] = spline.durations[i] / time_unit_;
  for (int j = 0; j < problem_.joint_count(); ++j) {
    const double velocity_limit = problem_.limits.velocity(j);
    for (int k = 0; k < layout_.knot_count(); ++k) {
      x[velocity_index(j, k)] = spline.velocities(j, k) / velocity_limit;
      x[acceleration_index(j, k)] = spline.accelerations(j, k) / acceleration_unit(j);
      if (const int p = position_index(j, k); p >= 0) x[p] = spline.positions(j, k) / (velocity_limit * time_unit_);
    }
  }
  set_margins(x);
  return x;
}

void SplineNlp::set_margins(std::span<double> x) const {
  const double bound = 1.0 - kLimitMargin;
  for (int j = 0; j < problem_.joint_count(); ++j) {
    const double ratio = acceleration_unit(j) * time_unit_ / problem_.limits.velocity(j);
    for (int i = 0; i < layout_.piece_count(); ++i) {
      if (margin_index(j, i, 0) < 0) continue;
      const double b0 = x[velocity_index(j, i)], b2 = x[velocity_index(j, i + 1)];
      const double b1 = b0 + ratio * x[acceleration_index(j, i)] * x[duration_index(i)] / 2.0;
      for (const int side : {0, 1}) {
        const double s = side == 0 ? 1.0 : -1.0;
        // Midway between the two rows' limits, w >= -c_1 and w <= sqrt(c_0 c_2), when the piece is within them.
        const double least = std::max(0.0, -(bound - s * b1));
        const double most = std::sqrt(std::max(0.0, (bound - s * b0) * (bound - s * b2)));
        x[margin_index(j, i, side)] = std::min(2.0, 0.5 * (least + most));
      }
    }
  }
}

std::vector<double> SplineNlp::cold_start() const {
  detail::KnotSpline spline;
  std::vector<double> segment_durations;
  for (int s = 0; s < problem_.segment_count(); ++s)
    segment_durations.push_back(std::max(minimum_piece_duration_ * layout_.pieces_per_segment[s],
                                         rest_to_rest_segment_duration(SegmentPolynomial::cubic, problem_.waypoint(s),
                                                                       problem_.waypoint(s + 1), problem_.limits)));
  spline.durations = layout_.piece_durations(segment_durations);
  const int joints = problem_.joint_count();
  spline.positions = Eigen::MatrixXd::Zero(joints, layout_.knot_count());
  spline.velocities = Eigen::MatrixXd::Zero(joints, layout_.knot_count());
  spline.accelerations = Eigen::MatrixXd::Zero(joints, layout_.knot_count());
  for (int s = 0; s < problem_.segment_count(); ++s) {
    const int first = layout_.waypoint_knots[s], pieces = layout_.pieces_per_segment[s];
    for (int k = 0; k <= pieces; ++k)
      spline.positions.col(first + k) =
          problem_.waypoint(s) + (problem_.waypoint(s + 1) - problem_.waypoint(s)) * (static_cast<double>(k) / pieces);
  }
  spline.velocities.col(0) = problem_.start_velocity;
  spline.velocities.col(layout_.knot_count() - 1) = problem_.end_velocity;
  return variables_from_spline(spline);
}

std::vector<double> SplineNlp::durations(std::span<const double> x) const {
  std::vector<double> durations;
  for (int i = 0; i < layout_.piece_count(); ++i) durations.push_back(x[duration_index(i)] * time_unit_);
  return durations;
}

Eigen::MatrixXd SplineNlp::extra_knot_positions(std::span<const double> x) const {
  Eigen::MatrixXd positions = Eigen::MatrixXd::Zero(problem_.joint_count(), layout_.knot_count());
  for (int j = 0; j < problem_.joint_count(); ++j)
    for (int k = 0; k < layout_.knot_count(); ++k)
      if (const int p = position_index(j, k); p >= 0)
        positions(j, k) = x[p] * problem_.limits.velocity(j) * time_unit_;
  return positions;
}

detail::KnotSpline SplineNlp::spline_of(std::span<const double> x) const {
  detail::KnotSpline spline;
  spline.durations = durations(x);
  spline.positions = extra_knot_positions(x);
  for (int w = 0; w < problem_.waypoint_count(); ++w) spline.positions.col(layout_.waypoint_knots[w]) = problem_.waypoint(w);
  spline.velocities.resize(problem_.joint_count(), layout_.knot_count());
  spline.accelerations.resize(problem_.joint_count(), layout_.knot_count());
  for (int j = 0; j < problem_.joint_count(); ++j)
    for (int k = 0; k < layout_.knot_count(); ++k) {
      spline.velocities(j, k) = x[velocity_index(j, k)] * problem_.limits.velocity(j);
      spline.accelerations(j, k) = x[acceleration_index(j, k)] * acceleration_unit(j);
    }
  return spline;
}

}  // namespace toptraj
