#include "laws/knot_spline.hpp"

#include "laws/banded_lu.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace toptraj::detail {

KnotLayout KnotLayout::classic(int segment_count, int extra_knots_per_segment) {
  if (segment_count < 1) throw std::invalid_argument("KnotLayout::classic: need at least 1 segment");
  if (extra_knots_per_segment < 0) throw std::invalid_argument("KnotLayout::classic: extra knots must be >= 0");
  KnotLayout layout;
  layout.pieces_per_segment.assign(static_cast<std::size_t>(segment_count), 1 + extra_knots_per_segment);
  layout.pieces_per_segment.front() += 1;
  layout.pieces_per_segment.back() += 1;
  layout.waypoint_knots.push_back(0);
  for (int pieces : layout.pieces_per_segment) layout.waypoint_knots.push_back(layout.waypoint_knots.back() + pieces);
  return layout;
}

bool KnotLayout::is_waypoint(int knot) const {
  return std::binary_search(waypoint_knots.begin(), waypoint_knots.end(), knot);
}

std::vector<double> KnotLayout::piece_durations(std::span<const double> segment_durations) const {
  std::vector<double> durations;
  for (std::size_t s = 0; s < pieces_per_segment.size(); ++s)
    durations.insert(durations.end(), static_cast<std::size_t>(pieces_per_segment[s]),
                     segment_durations[s] / pieces_per_segment[s]);
  return durations;
}

namespace {

// The unknowns of one joint (the same for all joints): -1 where the value is known.
struct Unknowns {
  std::vector<int> velocity, acceleration, position;
  int count = 0;
};

}  // namespace

std::optional<KnotSpline> solve_knot_spline(const Problem& problem, const KnotLayout& layout,
                                            std::span<const double> durations, KnotSplineEnds ends,
                                            const Eigen::MatrixXd* given_extra_positions) {
  const int pieces = layout.piece_count();
  const int knots = layout.knot_count();
  const int joints = problem.joint_count();
  if (static_cast<int>(durations.size()) != pieces)
    throw std::invalid_argument("solve_knot_spline: expected " + std::to_string(pieces) + " durations, got " +
                                std::to_string(durations.size()));
  std::vector<int> extra;  // extra knots in order
  for (int k = 0; k < knots; ++k)
    if (!layout.is_waypoint(k)) extra.push_back(k);
  const bool zero_ends = ends == KnotSplineEnds::zero_acceleration;
  if (zero_ends && extra.size() < 2) throw std::invalid_argument("solve_knot_spline: zero end accelerations need 2 extra knots");

  // Which extra knots are free, which keep the jerk continuous, which take a given position.
  int jerk_continuous = 0;
  Unknowns unknowns;
  unknowns.velocity.assign(static_cast<std::size_t>(knots), -1);
  unknowns.acceleration.assign(static_cast<std::size_t>(knots), -1);
  unknowns.position.assign(static_cast<std::size_t>(knots), -1);
  // Numbered knot by knot, so that the matrix is banded (the equations below are ordered the same way).
  std::vector<char> free_position(static_cast<std::size_t>(knots), 0), keeps_jerk(static_cast<std::size_t>(knots), 0);
  for (std::size_t e = 0; e < extra.size(); ++e) {
    const bool end_knot = e == 0 || e + 1 == extra.size();
    if (zero_ends && end_knot) {
      free_position[extra[e]] = 1;
    } else if (given_extra_positions == nullptr) {
      free_position[extra[e]] = 1;
      keeps_jerk[extra[e]] = 1;
      ++jerk_continuous;
    }
  }
  for (int k = 0; k < knots; ++k) {
    if (k > 0 && k + 1 < knots) unknowns.velocity[k] = unknowns.count++;
    if (!zero_ends || (k != 0 && k != knots - 1)) unknowns.acceleration[k] = unknowns.count++;
    if (free_position[k]) unknowns.position[k] = unknowns.count++;
  }
  const int equations = 2 * pieces + jerk_continuous;
  if (equations != unknowns.count)
    throw std::logic_error("solve_knot_spline: " + std::to_string(equations) + " equations for " +
                           std::to_string(unknowns.count) + " unknowns");

  // Known positions: the waypoints and the given extra knots.
  Eigen::MatrixXd known_positions = Eigen::MatrixXd::Zero(joints, knots);
  for (int w = 0; w < problem.waypoint_count(); ++w) known_positions.col(layout.waypoint_knots[w]) = problem.waypoint(w);
  if (given_extra_positions != nullptr)
    for (int k : extra) known_positions.col(k) = given_extra_positions->col(k);
  Eigen::MatrixXd known_velocities = Eigen::MatrixXd::Zero(joints, knots);
  known_velocities.col(0) = problem.start_velocity;
  known_velocities.col(knots - 1) = problem.end_velocity;

  std::vector<BandedLu::Entry> entries;
  Eigen::MatrixXd solution = Eigen::MatrixXd::Zero(unknowns.count, joints);  // the right-hand side until solved
  int row = 0, lower = 0, upper = 0;
  // coefficient * value of (kind, knot): into the matrix when unknown, else onto the right-hand side.
  auto term = [&](const std::vector<int>& unknown, const Eigen::MatrixXd* known, int knot, double coefficient) {
    if (const int column = unknown[knot]; column >= 0) {
      entries.push_back({row, column, coefficient});
      lower = std::max(lower, row - column);
      upper = std::max(upper, column - row);
    } else if (known != nullptr) {
      solution.row(row) -= coefficient * known->col(knot).transpose();
    }
  };
  for (int i = 0; i < pieces; ++i) {
    const double h = durations[i];
    // Position equation divided by h: (p_(i+1) - p_i) / h - v_i - (a_i / 3 + a_(i+1) / 6) h = 0.
    term(unknowns.position, &known_positions, i + 1, 1.0 / h);
    term(unknowns.position, &known_positions, i, -1.0 / h);
    term(unknowns.velocity, &known_velocities, i, -1.0);
    term(unknowns.acceleration, nullptr, i, -h / 3.0);
    term(unknowns.acceleration, nullptr, i + 1, -h / 6.0);
    ++row;
    // Velocity equation: v_(i+1) - v_i - (a_i + a_(i+1)) h / 2 = 0.
    term(unknowns.velocity, &known_velocities, i + 1, 1.0);
    term(unknowns.velocity, &known_velocities, i, -1.0);
    term(unknowns.acceleration, nullptr, i, -h / 2.0);
    term(unknowns.acceleration, nullptr, i + 1, -h / 2.0);
    ++row;
    if (const int k = i + 1; keeps_jerk[k]) {  // an extra knot, so k < knots - 1
      // (a_(k+1) - a_k) / h_k - (a_k - a_(k-1)) / h_(k-1) = 0, times the mean duration.
      const double before = durations[k - 1], after = durations[k], mean = 0.5 * (before + after);
      term(unknowns.acceleration, nullptr, k + 1, mean / after);
      term(unknowns.acceleration, nullptr, k, -mean / after - mean / before);
      term(unknowns.acceleration, nullptr, k - 1, mean / before);
      ++row;
    }
  }
  const std::optional<BandedLu> lu = BandedLu::factorize(unknowns.count, lower, upper, entries);
  if (!lu) return std::nullopt;
  lu->solve(solution);
  if (!solution.allFinite()) return std::nullopt;

  KnotSpline spline;
  spline.durations.assign(durations.begin(), durations.end());
  spline.positions = known_positions;
  spline.velocities = known_velocities;
  spline.accelerations = Eigen::MatrixXd::Zero(joints, knots);
  for (int k = 0; k < knots; ++k) {
    if (unknowns.position[k] >= 0) spline.positions.col(k) = solution.row(unknowns.position[k]).transpose();
    if (unknowns.velocity[k] >= 0) spline.velocities.col(k) = solution.row(unknowns.velocity[k]).transpose();
    if (unknowns.acceleration[k] >= 0) spline.accelerations.col(k) = solution.row(unknowns.acceleration[k]).transpose();
  }
  return spline;
}

Trajectory knot_spline_trajectory(const KnotSpline& spline, const KnotLayout& layout) {
  const auto joints = spline.positions.rows();
  Trajectory trajectory(static_cast<int>(joints));
  for (int i = 0; i < layout.piece_count(); ++i) {
    const double h = spline.durations[static_cast<std::size_t>(i)];
    PieceCoefficients piece = PieceCoefficients::Zero(joints, kMaxPieceDegree + 1);
    piece.col(0) = spline.positions.col(i);
    piece.col(1) = spline.velocities.col(i);
    piece.col(2) = 0.5 * spline.accelerations.col(i);
    piece.col(3) = (spline.accelerations.col(i + 1) - spline.accelerations.col(i)) / (6.0 * h);
    trajectory.append_piece(h, piece);
  }
  std::vector<double> waypoint_times;
  for (int knot : layout.waypoint_knots) waypoint_times.push_back(trajectory.breakpoints()[static_cast<std::size_t>(knot)]);
  trajectory.set_waypoint_times(std::move(waypoint_times));
  return trajectory;
}

}  // namespace toptraj::detail
