#pragma once
// The spline-opt NLP (docs/spline-opt.md): the shortest C2 cubic spline through every waypoint on a knot layout
// (laws/knot_spline.hpp), after Lin, Chang & Luh (1983). Solver-independent; exact sparse derivatives.
//
// Variables, scaled (T = time_unit(), per joint j: V_j, A_j its limits, S_j = min(A_j, 100 V_j / T) its
// acceleration unit, acceleration_unit()):
//   x_i = h_i / T                   piece durations, i = 0..K-1 (K pieces, K+1 knots)
//   per joint j, knots k = 0..K:    v_jk / V_j, a_jk / S_j, and for extra knots p_jk / (V_j T)
//   then per exact (joint, piece):  w+_ji, w-_ji, the velocity margins' auxiliaries (below)
// Constraints per joint and piece i, with r_j = S_j T / V_j (hats are the scaled values):
//   position   p^_(i+1) - p^_i - v^_i x_i - r (a^_i / 3 + a^_(i+1) / 6) x_i^2 = 0
//   velocity   v^_(i+1) - v^_i - r (a^_i + a^_(i+1)) x_i / 2 = 0
//   peak speed, exact (per joint and piece, or SpeedBound::exact for all; the others conservative, below): the velocity on a piece is a quadratic with Bernstein coefficients b0 = v^_i,
//              b1 = v^_i + r a^_i x_i / 2, b2 = v^_(i+1); with the margins c_k = u - b_k (upper side) and
//              c_k = u + b_k (lower side), and one auxiliary w >= 0 per joint, piece and side:
//                c_1 + w >= 0,   w^2 - c_0 c_2 <= 0
//              (c_0, c_2 >= 0 are the knot bounds). Such a w exists iff c_1 >= -sqrt(c_0 c_2), which is exactly
//              the condition for a quadratic with end coefficients c_0, c_2 >= 0 to be >= 0 on the piece.
//   peak speed, conservative: |v^_i + r a^_i x_i / 4|, |v^_i + r (3 a^_i + a^_(i+1)) x_i / 8|,
//              |v^_(i+1) - r a^_(i+1) x_i / 4| <= u (the control points after one subdivision; no w). The middle
//              one, the midpoint's velocity, is the mean of the other two wherever the velocity row holds, so its
//              row can be left out without changing the feasible set (MidpointRows).
//   jerk       -x_i <= (S_j / (J_j T)) (a^_(i+1) - a^_i) <= x_i        (only with a jerk limit)
// Bounds: |v^| <= u and |a^| <= u A_j / S_j at every knot (u = 1 - kLimitMargin), boundary velocities fixed, end
// accelerations fixed at 0 with a jerk limit, x_i >= a small minimum.

#include <span>
#include <vector>

#include "laws/knot_spline.hpp"
#include "nlp/sparse_nlp.hpp"
#include "toptraj/problem.hpp"

namespace toptraj {

/// How the NLP bounds the speed inside a piece (docs/spline-opt.md).
enum class SpeedBound {
  /// The velocity's Bernstein control points after one subdivision within the limit: no auxiliaries, a linear
  /// bound at each knot, but an inner peak is overestimated by up to |a_(i+1) - a_i| h_i / 32.
  conservative,
  /// The rows at the top of this file: feasible exactly when the true peak is within the limit.
  exact,
};

/// Whether the conservative speed bound has a row for the velocity at a piece's midpoint (top of this file). The row
/// is implied by its two neighbours and the velocity row, so the feasible set is the same either way, but not Ipopt's
/// path: without it the conservative run ends in other local optima on some problems, the exact run does not
/// (docs/performance.md, "Session 12").
enum class MidpointRows { kept, omitted };

/// The spline-opt NLP (see the top of this file).
class SplineNlp final : public SparseNlp {
 public:
  /// Limits are shrunk by this share (a tenth of the exact check's allowance) so that the solver's rounding and the
  /// exact re-solve stay inside them.
  static constexpr double kLimitMargin = 1e-10;

  /// Formulation for `problem` (defaults filled in, no repeated waypoints) on `layout`. `time_unit` [s] > 0 scales
  /// the durations; `minimum_piece_duration` [s] > 0 bounds every piece from below. End accelerations are fixed at
  /// zero when the problem has a jerk limit, else free.
  SplineNlp(const Problem& problem, detail::KnotLayout layout, double time_unit, double minimum_piece_duration,
            SpeedBound speed_bound = SpeedBound::exact);
  /// The same with the speed bound chosen per joint and piece: `exact_pieces[j * piece_count + i]` nonzero makes
  /// joint j's piece i exact, the others conservative, with or without their midpoint rows.
  SplineNlp(const Problem& problem, detail::KnotLayout layout, double time_unit, double minimum_piece_duration,
            std::vector<char> exact_pieces, MidpointRows midpoint_rows = MidpointRows::kept);

  int variable_count() const override { return variable_count_; }
  int constraint_count() const override { return static_cast<int>(rows_.size()); }
  double time_unit() const { return time_unit_; }
  /// How many (joint, piece) pairs have the exact speed bound.
  int exact_piece_count() const { return exact_count_; }
  const detail::KnotLayout& layout() const { return layout_; }

  void variable_bounds(std::span<double> lower, std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override;
  /// Objective: total duration in time_unit().
  double objective(std::span<const double> x) const override;
  void objective_gradient(std::span<const double> x, std::span<double> gradient) const override;
  void constraints(std::span<const double> x, std::span<double> values) const override;
  int jacobian_nonzero_count() const override { return static_cast<int>(jacobian_rows_.size()); }
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const override;
  void jacobian_values(std::span<const double> x, std::span<double> values) const override;
  int hessian_nonzero_count() const override { return static_cast<int>(hessian_rows_.size()); }
  void hessian_structure(std::span<int> rows, std::span<int> columns) const override;
  void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const override;

  /// The variables of a spline on this layout (the velocity margins' auxiliaries midway in their range).
  std::vector<double> variables_from_spline(const detail::KnotSpline& spline) const;
  /// A generic start: each segment's pieces as long as a rest-to-rest cubic of the segment needs, knots at rest
  /// on the straight line between the waypoints.
  std::vector<double> cold_start() const;
  /// The piece durations [s] and the extra knots' positions (one row per joint, one column per knot) of x.
  std::vector<double> durations(std::span<const double> x) const;
  Eigen::MatrixXd extra_knot_positions(std::span<const double> x) const;
  /// The spline that x holds: its durations and knot values as they are, not re-solved (the equalities hold to the
  /// solver's residual).
  detail::KnotSpline spline_of(std::span<const double> x) const;

 private:
  // c x_a x_b^power (b < 0 when power is 0): every term of every constraint is of this form.
  struct Monomial {
    double coefficient;
    int a, b, power;
    int jacobian_a = -1, jacobian_b = -1;  // entries of d/dx_a and d/dx_b
    int hessian_ab = -1, hessian_bb = -1;  // entries of d2/dx_a dx_b and d2/dx_b^2
  };
  struct Row {
    double constant = 0.0;
    double lower = 0.0, upper = 0.0;
    int first = 0, end = 0;  // its monomials [first, end)
  };

  int duration_index(int piece) const { return piece; }
  int velocity_index(int joint, int knot) const;
  int acceleration_index(int joint, int knot) const;
  // A joint's accelerations in units of its limit, unless the limit is far above what the trajectory's time scale
  // asks (limits spanning six decades across joints: joint 0's accelerations were 1e-8 of a unit, and a step of
  // 1e-2 in one moved a position row by 1e6): then in units of kMaxAccelerationRatio V_j / T.
  double acceleration_unit(int joint) const;
  static constexpr double kMaxAccelerationRatio = 100.0;  // the largest r_j
  int position_index(int joint, int knot) const;  // -1 for a waypoint knot
  int margin_index(int joint, int piece, int side) const;  // side 0: upper (V - v), 1: lower (V + v)
  void add_rows();
  // Sets the velocity margins' auxiliaries of x from its other variables.
  void set_margins(std::span<double> x) const;
  void index_derivatives();

  Problem problem_;
  detail::KnotLayout layout_;
  double time_unit_;
  double minimum_piece_duration_;
  std::vector<char> exact_pieces_;  // per joint and piece: the exact speed rows (else the conservative ones)
  MidpointRows midpoint_rows_;
  std::vector<int> margin_slot_;    // per joint and piece: its index among the exact ones, -1 if conservative
  int exact_count_ = 0;
  std::vector<int> extra_slot_;  // per knot: its index among the extra knots, -1 for a waypoint
  int extra_count_ = 0;
  int per_joint_ = 0;
  int variable_count_ = 0;
  std::vector<Row> rows_;
  std::vector<Monomial> monomials_;
  std::vector<int> jacobian_rows_, jacobian_columns_;
  std::vector<int> hessian_rows_, hessian_columns_;
};

}  // namespace toptraj
