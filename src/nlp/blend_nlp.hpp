#pragma once
// The blend-opt NLP (docs/blend-opt.md): the fastest member of the blended family (blended_plan.hpp) as a
// sparse nonlinear programme over segment-level variables, with exact first and second derivatives.
// Solver-independent: the Ipopt and NLopt adapters only forward calls to this class.
//
// Variables (scaled: speeds in speed_unit(), times in time_unit()), in path order so that the Jacobian and
// the Hessian are banded:
//   [start blend speed]  p_0 c_0  e_1 x_1 b_1  p_1 c_1  ...  p_(n-1) c_(n-1)  [end blend speed]
// p_i peak speed and c_i coast duration of segment i (§3: ramps at the line's acceleration limit A_i,
// eqs. 23-27), e_k / x_k / b_k entry speed, exit speed and duration of the blend at interior waypoint k.
// Boundary blend durations are taken from the reference plan and kept fixed; their speeds are variables.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "nlp/blend_nlp_acceleration_forms.hpp"
#include "nlp/sparse_nlp.hpp"
#include "toptraj/blended_plan.hpp"
#include "toptraj/problem.hpp"

namespace toptraj {

/// How an interior waypoint enters the NLP.
enum class CornerKind {
  stop,   ///< real corner with tolerance 0: entry = exit = duration = 0
  pass,   ///< collinear, same direction: passed at speed (entry = exit, duration 0)
  blend,  ///< real corner with tolerance > 0: parabolic blend, speeds and duration free
  /// A blend corner whose blend is naturally far shorter than the time unit (a near-collinear turn or a tiny
  /// tolerance): passed at one speed v (entry = exit), at most the tolerance's cap sqrt(8 tol R / |turn|), by
  /// the shortest blend for it, duration v / R (R = min_j amax_j / |turn_j|). Two linear rows instead of the
  /// blend's acceleration and deviation rows, whose terms cancel there (docs/blend-opt.md).
  short_blend,
};

/// The member of the family that stops at every interior waypoint (`trapezoid-stop` along the lines): each
/// segment rest to rest with peak min(V, sqrt(A L)) (§3 eqs. 28 and 32); a nonzero boundary velocity is
/// braked to rest by a boundary blend of duration max_j |v_j| / amax_j. Always a consistent start for the NLP.
BlendedPlan stop_at_every_corner_plan(const Problem& problem);

/// The blend-opt NLP (see the top of this file).
class BlendNlp final : public SparseNlp {
 public:
  /// Formulation for `problem` (defaults filled in, no repeated waypoints) on the lines of `reference`;
  /// the reference's boundary blend durations stay fixed. A blend corner whose shortest blend at its fastest
  /// speed lasts less than `short_blend_duration` (in time_unit(); 0: none) is a CornerKind::short_blend, and an
  /// interior segment between two corners that do not stop, shorter than its speed limit times that duration,
  /// coasts: entry = peak = exit, no ramps (its length row would otherwise be a difference of nearly equal
  /// terms divided by its length). Such a segment also coasts where `coasting[i]` is nonzero (segments_unresolved_at()).
  /// Throws std::invalid_argument on size mismatch.
  BlendNlp(const Problem& problem, const BlendedPlan& reference, double short_blend_duration = 0.0,
           const std::vector<char>& coasting = {});

  int variable_count() const override { return variable_count_; }
  int constraint_count() const override { return constraint_count_; }
  /// Speed [rad/s] and time [s] that one unit of a scaled variable stands for.
  double speed_unit() const { return speed_unit_; }
  double time_unit() const { return time_unit_; }
  CornerKind corner_kind(int waypoint) const { return corners_[waypoint - 1].kind; }
  int short_blend_count() const;
  int coasting_segment_count() const;
  /// Per segment, nonzero where the segment could coast but its length row cannot be resolved at x: the row's
  /// terms (2 p^2 + e^2 + x^2) / (2 A) over its length, times the unit roundoff, exceed the constraint tolerance
  /// the solver must meet (kResolvableLengthRow), so neither its value nor one ulp of p, e or x is finer than that.
  /// A segment that short changes its speed by at most about A L / p along it (docs/blend-opt.md).
  std::vector<char> segments_unresolved_at(std::span<const double> x) const;

  /// Bounds of the variables and of the constraint values (infinite where unbounded).
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override;

  /// Objective: plan duration in time_unit() (linear in the variables).
  double objective(std::span<const double> x) const override;
  void objective_gradient(std::span<const double> x, std::span<double> gradient) const override;
  /// Constraint values g(x).
  void constraints(std::span<const double> x, std::span<double> values) const override;

  /// Sparse Jacobian of g in triplet form; the structure does not depend on x.
  int jacobian_nonzero_count() const override { return static_cast<int>(jacobian_rows_.size()); }
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const override;
  void jacobian_values(std::span<const double> x, std::span<double> values) const override;

  /// Lower triangle (row >= column) of the Hessian of objective_factor f + sum multipliers_r g_r.
  int hessian_nonzero_count() const override { return static_cast<int>(hessian_rows_.size()); }
  void hessian_structure(std::span<int> rows, std::span<int> columns) const override;
  void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const override;

  /// Variables of a plan (coast durations derived from the lengths at the ramp acceleration limit).
  std::vector<double> variables_from_plan(const BlendedPlan& plan) const;
  /// A generic start: every free speed at half its limit, blends just long enough for them, no coast.
  std::vector<double> cold_start() const;
  /// The natural magnitude of each variable, for VariableScaledNlp: 1, except at a blend corner whose
  /// tolerance is far below the segment lengths. There deviation and acceleration together bound the speeds
  /// e = x = v and the duration b: v |turn| b <= 8 tol and v / b <= R, R = min_j amax_j / |turn_j| (§2.4,
  /// turn = u_out - u_in), so v <= sqrt(8 tol R / |turn|) (at most about 1) and b >= v / R; when either is
  /// below 1e-4, the blend's speeds are scaled by that v and its duration by v / R (docs/blend-opt.md). The
  /// second case is a near-collinear corner, passed near full speed by a very short blend.
  std::vector<double> variable_scales() const;
  /// The plan of a (near-)solution, repaired so that it is a consistent family member: speeds clipped to
  /// their bounds, blends shortened to the tolerance, peaks re-derived from the lengths. `shrink` < 1
  /// scales every free speed down to make room for rounding. Duration in seconds via plan_duration().
  BlendedPlan plan_from_variables(std::span<const double> x, double shrink = 1.0) const;
  /// The repaired plan of x that passes plan_inconsistency(), trying ever larger shrink factors;
  /// empty message on success, else why no repair worked.
  std::string repaired_plan(std::span<const double> x, BlendedPlan& plan) const;

 private:
  struct Term {      // a variable, or a constant when index < 0
    int index = -1;
    double constant = 0.0;
  };
  struct Segment {
    int peak = -1, coast = -1;
    Term entry_speed, exit_speed;        // of the segment's own profile
    Term entry_share, exit_share;        // durations whose blends take speed*duration/2 of the line
    double length = 0.0;                 // scaled length of the line with zero boundary speeds
    double speed_limit = 0.0, acceleration_limit = 0.0;
    bool coasts_only = false;            // a short segment: entry = peak = exit (rows 2 and 3 equalities)
    int length_row = -1;
  };
  struct Corner {
    CornerKind kind = CornerKind::stop;
    int entry = -1, exit = -1, duration = -1;
    Eigen::VectorXd incoming, outgoing;  // unit directions of segments k-1 and k
    double cos_angle = 1.0;
    double deviation_scale = 0.0;        // 1 / (8 tol)^2, scaled
    double speed_per_duration = 0.0;     // R = min_j amax_j / |turn_j|, scaled (blend and short_blend)
    double speed_cap = 0.0;              // sqrt(8 tol R / |turn|): the fastest e = x that the tolerance allows
    std::vector<int> moving_joints;      // joints with a nonzero direction component on either line
    std::vector<BlendAccelerationForm> acceleration_forms;  // the binding rows alpha e + beta x <= b
    int first_row = -1;
  };
  struct Boundary {
    int speed = -1;                      // variable index, -1 when the blend is absent (duration 0)
    double duration = 0.0;               // scaled, fixed
    double fixed_speed = 0.0;            // scaled, used when speed < 0
    Eigen::VectorXd direction;           // of the adjacent line
    Eigen::VectorXd velocity;            // scaled boundary velocity
    std::vector<int> moving_joints;
  };

  double value(const Term& term, std::span<const double> x) const {
    return term.index >= 0 ? x[term.index] : term.constant;
  }
  double blend_minimum_duration(const Corner& corner, double entry, double exit) const;
  double corner_speed_limit(int corner) const;  // upper bound of the corner's speeds (short_blend: one speed)
  double boundary_speed_lower(const Boundary& boundary, double speed_limit) const;
  double boundary_speed_upper(const Boundary& boundary, double speed_limit) const;
  template <class Emit>
  void visit_jacobian(std::span<const double> x, Emit&& emit) const;
  template <class Emit>
  void visit_hessian(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                     Emit&& emit) const;

  Problem problem_;
  BlendedPlan reference_;
  double speed_unit_ = 1.0, acceleration_unit_ = 1.0, time_unit_ = 1.0, length_unit_ = 1.0;
  Eigen::VectorXd acceleration_limits_;  // scaled, per joint
  Eigen::VectorXd velocity_limits_;      // scaled, per joint
  std::vector<Segment> segments_;
  std::vector<Corner> corners_;
  Boundary start_, end_;
  int variable_count_ = 0, constraint_count_ = 0;
  std::vector<int> jacobian_rows_, jacobian_columns_;
  std::vector<int> hessian_rows_, hessian_columns_;
  std::vector<int> hessian_slot_of_emission_;
};

}  // namespace toptraj
