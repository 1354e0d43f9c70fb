// spline-opt: the shortest C2 cubic spline through every waypoint (Lin, Chang & Luh 1983; docs/spline-opt.md), by
// a sparse NLP over the piece durations (src/nlp/spline_nlp.hpp) solved with Ipopt or NLopt, warm-started by the
// closed-form laws. The answer is a spline of the family, re-solved exactly through the waypoints from the
// solver's durations, that passes the exact check and is never longer than the warm start (methods/nlp_method.hpp).

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "laws/knot_spline.hpp"
#include "methods/method_registry.hpp"
#include "methods/nlp_method.hpp"
#include "methods/waypoints_within_tolerance.hpp"
#include "model/trajectory_check_criteria.hpp"
#include "nlp/spline_nlp.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj::detail {
namespace {

// Without a jerk limit the family has no shortest member: pieces shrinking to nothing approach acceleration steps.
// Every piece keeps at least this share of the warm start's mean piece duration; with a jerk limit the limit
// itself keeps pieces apart and the bound only keeps the NLP away from zero durations.
constexpr double kMinimumPieceShare = 1e-3;
constexpr double kMinimumPieceShareWithJerk = 1e-6;
// Scaling a warm start into the limits: at most this many re-solves (each one exact for rest boundaries).
constexpr int kMaxScalingRounds = 40;
constexpr double kUnlimitedStretch = std::numeric_limits<double>::infinity();
// The solver's point, re-solved exactly, may break a limit by its rounding; it is stretched by at most this much
// (short pieces at the minimum duration amplify the solver's residuals in the accelerations).
constexpr double kRoundingStretch = 1.0 + 1e-6;
// The exact speed bound's NLP starts at the conservative optimum, which is feasible for it; at most this many
// iterations (where the peak sits on a knot the exact rows are degenerate and Ipopt can creep for hundreds).
constexpr int kExactRefinementIterations = 150;
// A conservative speed row counts as active above this share of the limit.
constexpr double kActiveSpeedShare = 1.0 - 1e-6;

// The (joint, piece) pairs of `spline` (one row per joint, one column per piece, flattened joint by joint) where
// the conservative speed bound (nlp/spline_nlp.hpp) binds and is looser than the true peak: one of the velocity's
// control points after one subdivision is within kActiveSpeedShare of the limit while the true peak is below that
// control point. Only there can the exact bound move the optimum; on the other pieces the conservative rows are
// inactive, or exact (peak at a knot or the midpoint), and the exact rows would only add degenerate ones.
std::vector<char> pieces_where_the_bound_is_loose(const Problem& problem, const KnotSpline& spline) {
  const Eigen::Index pieces = static_cast<Eigen::Index>(spline.durations.size());
  std::vector<char> loose(static_cast<std::size_t>(spline.velocities.rows() * pieces), 0);
  for (Eigen::Index j = 0; j < spline.velocities.rows(); ++j) {
    for (Eigen::Index i = 0; i < pieces; ++i) {
      const double h = spline.durations[static_cast<std::size_t>(i)];
      const double v0 = spline.velocities(j, i), v1 = spline.velocities(j, i + 1);
      const double a0 = spline.accelerations(j, i), a1 = spline.accelerations(j, i + 1);
      double hull = 0.0;
      for (const double point : {v0 + a0 * h / 4.0, v0 + (3.0 * a0 + a1) * h / 8.0, v1 - a1 * h / 4.0})
        hull = std::max(hull, std::abs(point));
      double peak = std::max(std::abs(v0), std::abs(v1));
      if (a0 * a1 < 0.0) {  // the velocity's vertex is inside the piece
        const double tau = -a0 * h / (a1 - a0);
        peak = std::max(peak, std::abs(v0 + a0 * tau + (a1 - a0) * tau * tau / (2.0 * h)));
      }
      if (hull > kActiveSpeedShare * problem.limits.velocity(j) && peak < hull * (1.0 - 1e-9))
        loose[static_cast<std::size_t>(j * pieces + i)] = 1;
    }
  }
  return loose;
}

struct WarmSpline {
  KnotSpline spline;
  CheckedTrajectory checked;
};

// A trajectory that passed every criterion of the exact check (check_trajectory_criteria), without its check:
// solve() checks the one that is returned in full. The path deviation, which is no criterion, costs as much as the
// criteria, and of the five or more splines per solve that pass, one is returned (4.5 % of a 10-waypoint solve's
// instructions with jerk, docs/performance.md, "Session 18").
CheckedTrajectory passed_criteria(Trajectory trajectory, double duration) {
  return CheckedTrajectory{std::move(trajectory), duration, std::nullopt};
}

KnotSplineEnds ends_of(const Problem& problem) {
  return problem.limits.has_jerk() ? KnotSplineEnds::zero_acceleration : KnotSplineEnds::free_acceleration;
}

// The family member with these piece durations (and the given extra knots, if any), stretched until it passes the
// exact check, by at most `max_stretch` in all. A spline at rest at both ends scales exactly (velocity 1/f,
// acceleration 1/f^2, jerk 1/f^3); boundary velocities do not shrink, so then the stretch is repeated.
std::optional<WarmSpline> scaled_into_limits(const Problem& problem, const KnotLayout& layout, std::vector<double> durations,
                                             const Eigen::MatrixXd* given_extra_positions, double max_stretch,
                                             std::string& why) {
  double stretch = 1.0;
  for (int round = 0; round < kMaxScalingRounds; ++round) {
    const std::optional<KnotSpline> spline =
        solve_knot_spline(problem, layout, durations, ends_of(problem), given_extra_positions);
    if (!spline) {
      why = "the spline system is singular";
      return std::nullopt;
    }
    Trajectory trajectory = knot_spline_trajectory(*spline, layout);
    const TrajectoryCheck check = check_trajectory_criteria(trajectory, problem);
    if (const std::string failure = check.first_failure(problem); !failure.empty()) {
      why = failure;
    } else {
      const double duration = trajectory.duration();
      return WarmSpline{*spline, passed_criteria(std::move(trajectory), duration)};
    }
    double factor = std::max(check.max_velocity_ratio, std::sqrt(check.max_acceleration_ratio));
    if (problem.limits.has_jerk()) factor = std::max(factor, std::cbrt(check.max_jerk_ratio));
    if (!std::isfinite(factor)) return std::nullopt;
    factor = std::max(factor * (1.0 + 1e-12), round < 10 ? 1.0 + 1e-9 : 1.01);
    if ((stretch *= factor) > max_stretch) return std::nullopt;
    for (double& duration : durations) duration *= factor;
  }
  return std::nullopt;
}

// The locally stretched start (jerk limit only; docs/spline-opt.md, "Warm starts"): this many rounds, each solving
// the spline and scaling every piece by the square root of its own limit ratio (piece_limit_ratios), by at most
// kLocalScalingStep either way and to no less than kLocalScalingFloor of its first duration. Measured on the
// jerk-limited walks (docs/performance.md, "Session 13"): 10 rounds start 5-15 % above the conservative optimum at
// 10 to 1,000 waypoints (the uniform stretch 9-43 %); 5, 20 or 40 rounds took about as many iterations or more.
// Without a jerk limit the same start moved bundled answers into other local optima, 4 of them longer (up to 1.2 %).
constexpr int kLocalScalingRounds = 10;
constexpr double kLocalScalingExponent = 0.5;
constexpr double kLocalScalingStep = 2.0;
constexpr double kLocalScalingFloor = 0.01;

// Per piece of `spline`, the largest over the joints of its limit ratios, each as the uniform stretch it would
// need on its own: the conservative speed bound's control points over the velocity limit (so that the start is
// feasible for the conservative run, nlp/spline_nlp.hpp), the square root of the knot accelerations' ratio, the
// cube root of the jerk's.
std::vector<double> piece_limit_ratios(const Problem& problem, const KnotSpline& spline) {
  const std::size_t pieces = spline.durations.size();
  std::vector<double> ratios(pieces, 0.0);
  for (Eigen::Index j = 0; j < spline.velocities.rows(); ++j) {
    const double max_velocity = problem.limits.velocity(j), max_acceleration = problem.limits.acceleration(j);
    for (std::size_t i = 0; i < pieces; ++i) {
      const Eigen::Index k = static_cast<Eigen::Index>(i);
      const double h = spline.durations[i];
      const double v0 = spline.velocities(j, k), v1 = spline.velocities(j, k + 1);
      const double a0 = spline.accelerations(j, k), a1 = spline.accelerations(j, k + 1);
      double speed = std::max(std::abs(v0), std::abs(v1));
      for (const double point : {v0 + a0 * h / 4.0, v0 + (3.0 * a0 + a1) * h / 8.0, v1 - a1 * h / 4.0})
        speed = std::max(speed, std::abs(point));
      double ratio = std::max(speed / max_velocity, std::sqrt(std::max(std::abs(a0), std::abs(a1)) / max_acceleration));
      if (problem.limits.has_jerk()) ratio = std::max(ratio, std::cbrt(std::abs(a1 - a0) / h / problem.limits.jerk(j)));
      ratios[i] = std::max(ratios[i], ratio);
    }
  }
  return ratios;
}

// `durations` stretched piece by piece: kLocalScalingRounds rounds of piece_limit_ratios() (one tight piece no
// longer slows every other), then one uniform stretch until no ratio exceeds 1 (repeated: boundary velocities do
// not scale). The caller checks the result exactly (scaled_into_limits).
std::vector<double> locally_scaled_durations(const Problem& problem, const KnotLayout& layout, std::vector<double> durations) {
  const std::vector<double> first = durations;
  for (int round = 0; round < kLocalScalingRounds; ++round) {
    const std::optional<KnotSpline> spline = solve_knot_spline(problem, layout, durations, ends_of(problem));
    if (!spline) return first;
    const std::vector<double> ratios = piece_limit_ratios(problem, *spline);
    for (std::size_t i = 0; i < durations.size(); ++i) {
      const double factor = std::clamp(std::pow(ratios[i], kLocalScalingExponent), 1.0 / kLocalScalingStep, kLocalScalingStep);
      durations[i] = std::max(durations[i] * factor, kLocalScalingFloor * first[i]);
    }
  }
  for (int round = 0; round < kMaxScalingRounds; ++round) {
    const std::optional<KnotSpline> spline = solve_knot_spline(problem, layout, durations, ends_of(problem));
    if (!spline) return first;
    const std::vector<double> ratios = piece_limit_ratios(problem, *spline);
    const double worst = *std::max_element(ratios.begin(), ratios.end());
    if (!std::isfinite(worst)) return first;
    if (worst <= 1.0) break;
    for (double& duration : durations) duration *= worst * (1.0 + 1e-12);
  }
  return durations;
}

std::vector<double> segment_durations_of(const Trajectory& trajectory) {
  std::vector<double> durations;
  const std::vector<double>& times = trajectory.waypoint_times();
  for (std::size_t i = 1; i < times.size(); ++i) durations.push_back(times[i] - times[i - 1]);
  return durations;
}

// Segment durations split among their pieces with the very first and the very last piece (those of the extra knots
// nearest the ends) at `end_share` of their segment and the segments' other pieces sharing the rest evenly.
std::vector<double> with_short_end_pieces(const KnotLayout& layout, std::span<const double> segment_durations,
                                          double end_share) {
  std::vector<double> durations = layout.piece_durations(segment_durations);
  const int segments = static_cast<int>(layout.pieces_per_segment.size());
  for (const int s : {0, segments - 1}) {
    const int pieces = layout.pieces_per_segment[s];
    const int first = layout.waypoint_knots[s];
    const int shortened = (s == 0 ? 1 : 0) + (s == segments - 1 ? 1 : 0);
    if (pieces <= shortened) continue;
    const double rest = segment_durations[s] * (1.0 - shortened * end_share) / (pieces - shortened);
    for (int i = first; i < first + pieces; ++i) durations[i] = rest;
    if (s == 0) durations[first] = end_share * segment_durations[s];
    if (s == segments - 1) durations[first + pieces - 1] = end_share * segment_durations[s];
  }
  return durations;
}

// When the even split of every closed-form start fails: its end pieces at this share of their segment. With a
// boundary velocity at its limit and zero end accelerations (a jerk limit), the first and last pieces must bend the
// velocity away from the limit at once; with evenly split end segments the spline overshoots it by a factor that no
// stretch removes (soak 8/2883: 1.25 times joint 0's limit), with end pieces of 0.2 of their segment or less a
// stretch reaches the limits (docs/reliability.md).
constexpr double kShortEndPieceShare = 0.1;

// The shortest of the closed-form starts: cubic-spline's segment durations (its clamped spline of §2.3 is a
// member when there is no jerk limit) and trapezoid-stop's, each split evenly among its pieces and scaled into the
// limits, and with a jerk limit the shorter of them also stretched piece by piece (locally_scaled_durations);
// when neither passes, the same with short end pieces (with_short_end_pieces).
std::optional<WarmSpline> best_warm_start(const Problem& problem, const KnotLayout& layout, const SolveOptions& options,
                                          std::string& why) {
  Problem without_jerk = problem;
  without_jerk.limits.jerk.resize(0);
  Problem scaled = without_jerk;  // cubic-spline scales its own durations only when none are given
  scaled.durations.clear();
  std::optional<WarmSpline> best;
  using Law = MethodOutcome (*)(const Problem&, const SolveOptions&);
  struct Start {
    const char* name;
    Law run;
    const Problem* problem;
  };
  std::vector<Start> starts{{"cubic-spline", &run_cubic_spline, &scaled}, {"trapezoid-stop", &run_trapezoid_stop, &scaled}};
  if (!problem.durations.empty()) starts.push_back({"cubic-spline with the given durations", &run_cubic_spline, &without_jerk});
  std::vector<std::pair<const char*, std::vector<double>>> segment_durations;
  for (const auto& [name, run, input] : starts) {
    const MethodOutcome law = run(*input, options);
    if (law.termination == Termination::failure) why += std::string(name) + ": " + law.status + "; ";
    else segment_durations.emplace_back(name, segment_durations_of(law.trajectory));
  }
  for (const bool short_end_pieces : {false, true}) {
    for (const auto& [name, durations] : segment_durations) {
      std::string rejected;
      std::optional<WarmSpline> candidate = scaled_into_limits(
          problem, layout,
          short_end_pieces ? with_short_end_pieces(layout, durations, kShortEndPieceShare) : layout.piece_durations(durations),
          nullptr, kUnlimitedStretch, rejected);
      if (!candidate) why += std::string(name) + (short_end_pieces ? " durations, short end pieces: " : " durations: ") + rejected + "; ";
      else if (!best || candidate->checked.duration < best->checked.duration) best = std::move(candidate);
    }
    if (best && !short_end_pieces && problem.limits.has_jerk()) {
      std::string rejected;
      std::optional<WarmSpline> local = scaled_into_limits(
          problem, layout, locally_scaled_durations(problem, layout, best->spline.durations), nullptr, kUnlimitedStretch,
          rejected);
      if (!local) why += "the shortest start stretched piece by piece: " + rejected + "; ";
      else if (local->checked.duration < best->checked.duration) best = std::move(local);
    }
    if (best) break;
  }
  return best;
}

// A spline on layout `coarse` as a member of `layout` (as dense or denser): each segment's knot times, with new
// knots put in the middle of its longest piece one by one, and the knot values read off the spline (which stays
// the same curve).
std::optional<WarmSpline> refined(const Problem& problem, const KnotLayout& coarse, const KnotLayout& layout,
                                  const Trajectory& classic, std::string& why) {
  if (classic.piece_count() != coarse.piece_count()) {
    why = "the spline has " + std::to_string(classic.piece_count()) + " pieces, its layout " +
          std::to_string(coarse.piece_count());
    return std::nullopt;
  }
  const std::vector<double>& breakpoints = classic.breakpoints();
  std::vector<double> times{0.0};
  for (int s = 0; s < problem.segment_count(); ++s) {
    std::vector<double> segment(breakpoints.begin() + coarse.waypoint_knots[s], breakpoints.begin() + coarse.waypoint_knots[s + 1] + 1);
    while (static_cast<int>(segment.size()) < layout.pieces_per_segment[s] + 1) {
      std::size_t longest = 0;
      for (std::size_t i = 1; i + 1 < segment.size(); ++i)
        if (segment[i + 1] - segment[i] > segment[longest + 1] - segment[longest]) longest = i;
      segment.insert(segment.begin() + static_cast<std::ptrdiff_t>(longest) + 1, 0.5 * (segment[longest] + segment[longest + 1]));
    }
    times.insert(times.end(), segment.begin() + 1, segment.end());
  }
  KnotSpline spline;
  const int knots = layout.knot_count();
  spline.positions.resize(problem.joint_count(), knots);
  spline.velocities.resize(problem.joint_count(), knots);
  spline.accelerations.resize(problem.joint_count(), knots);
  for (int k = 0; k < knots; ++k) {
    const JointState state = classic.state_at(times[k]);
    spline.positions.col(k) = state.position;
    spline.velocities.col(k) = state.velocity;
    spline.accelerations.col(k) = state.acceleration;
    if (k > 0) spline.durations.push_back(times[k] - times[k - 1]);
  }
  for (int w = 0; w < problem.waypoint_count(); ++w) spline.positions.col(layout.waypoint_knots[w]) = problem.waypoint(w);
  try {
    Trajectory trajectory = knot_spline_trajectory(spline, layout);
    if (why = check_trajectory_criteria(trajectory, problem).first_failure(problem); !why.empty()) return std::nullopt;
    const double duration = trajectory.duration();
    return WarmSpline{spline, passed_criteria(std::move(trajectory), duration)};
  } catch (const std::exception& error) {
    why = error.what();
    return std::nullopt;
  }
}

// The runs of spline-opt's NLP (docs/spline-opt.md, "Two runs"): the conservative one, the same keeping a stall at
// Ipopt's acceptable level as its answer, the exact one, and the exact one from a kept stall, which is not rerun by
// MUMPS when it fails (both runs go again instead).
enum class SplineRun { conservative, conservative_keeping_a_stall, exact, exact_from_a_kept_stall };

// One NLP run on `layout` from `warm`, with the exact speed bound on `exact_pieces` (docs/spline-opt.md); the
// exact run with its own options below.
MethodOutcome solve_on_layout(const Problem& problem, const KnotLayout& layout, WarmSpline warm,
                              const std::vector<char>& exact_pieces, const SolveOptions& options, SplineRun kind) {
  const bool exact_run = kind == SplineRun::exact || kind == SplineRun::exact_from_a_kept_stall;
  const KnotSpline warm_spline = warm.spline;
  const double time_unit = warm.checked.duration / layout.piece_count();
  const double minimum_piece =
      time_unit * (problem.limits.has_jerk() ? kMinimumPieceShareWithJerk : kMinimumPieceShare);
  return run_nlp_method(std::move(warm.checked), [&] {
    // The exact run's conservative pieces without their implied midpoint rows: 10-14 % of a 10-waypoint solve's
    // instructions, answers within 1e-9 on the walks and the bundled sets; the conservative run keeps them, without
    // them it ended in other local optima up to 0.83 % longer (docs/performance.md, "Session 12").
    auto nlp = std::make_unique<SplineNlp>(problem, layout, time_unit, minimum_piece, exact_pieces,
                                           exact_run ? MidpointRows::omitted : MidpointRows::kept);
    NlpMethodParts parts;
    parts.warm_variables = nlp->variables_from_spline(warm_spline);
    parts.cold_variables = nlp->cold_start();
    // Measured on the bundled sets: the same durations as with MUMPS to 1e-9 relative (docs/performance.md).
    parts.unpivoted_kkt_factorization = true;
    // An unpivoted run that stalls within ten times the tolerance is its answer, without MUMPS' rerun
    // (docs/spline-opt.md: measured on the bundled sets, durations within 1e-9 of the reruns').
    parts.accept_unpivoted_stall = true;
    parts.keep_acceptable_stall = kind == SplineRun::conservative_keeping_a_stall;
    parts.rerun_with_mumps = kind != SplineRun::exact_from_a_kept_stall;
    // A stall serves only as the exact run's start: where its point has no loose piece, MUMPS continues it.
    if (parts.keep_acceptable_stall)
      parts.stall_serves = [&problem, &layout](const CheckedTrajectory& point) {
        std::string why;
        const std::optional<WarmSpline> start = refined(problem, layout, layout, point.trajectory, why);
        if (!start) return false;
        const std::vector<char> loose = pieces_where_the_bound_is_loose(problem, start->spline);
        return std::find(loose.begin(), loose.end(), 1) != loose.end();
      };
    parts.constant_jacobian_regularization = exact_run;
    // Ipopt takes its search directions without the KKT residuals: 20 % of a 10-waypoint solve's instructions, the
    // same answers to 1e-9 on the walks and the bundled sets (docs/performance.md, "Session 12").
    parts.fast_step_computation = true;
    // SLSQP on this NLP took 13.4 s at 10 waypoints and ended 2.2 % longer (docs/performance.md, session 6): no
    // second opinion from it.
    parts.slsqp_second_opinion = false;
    parts.checked_solution = [&problem, &layout, &formulation = *nlp](std::span<const double> x, std::string& rejected) {
      // The solver's durations and extra knots, re-solved exactly through the waypoints.
      const Eigen::MatrixXd extra_positions = formulation.extra_knot_positions(x);
      const std::vector<double> durations = formulation.durations(x);
      std::optional<WarmSpline> solved =
          scaled_into_limits(problem, layout, durations, &extra_positions, kRoundingStretch, rejected);
      if (solved) return std::optional<CheckedTrajectory>(std::move(solved->checked));
      // Short pieces can amplify the solver's residuals in the re-solve beyond a stretch's reach (with boundary
      // velocities it does not scale): then the solver's own spline, whose equalities hold to its residual.
      std::string as_solved_why;
      std::optional<CheckedTrajectory> as_solved = checked_trajectory(
          problem, [&] { return knot_spline_trajectory(formulation.spline_of(x), layout); }, as_solved_why);
      if (!as_solved) rejected += "; as solved: " + as_solved_why;
      return as_solved;
    };
    parts.nlp = std::move(nlp);
    return parts;
  }, options);
}

// The conservative run and, where its bound is loose at the optimum, the exact run from there (docs/spline-opt.md,
// "Two runs"). With `keep_a_stall`, a conservative run that Ipopt ends at its acceptable level is not continued by
// MUMPS when the exact run follows: its point only starts that run, and from it the answers came out shorter and
// in fewer iterations (docs/performance.md, "Session 16"). Where the stalled point has no loose piece, MUMPS
// continues the run as before (solve_on_layout); where the exact run from it does not deliver, both runs go again
// without the stall kept, so that the answer is the usual one.
MethodOutcome conservative_then_exact(const Problem& problem, const KnotLayout& layout, const WarmSpline& warm,
                                      const SolveOptions& options, bool keep_a_stall) {
  const std::vector<char> none(static_cast<std::size_t>(problem.joint_count() * layout.piece_count()), 0);
  MethodOutcome conservative = solve_on_layout(
      problem, layout, warm, none, options, keep_a_stall ? SplineRun::conservative_keeping_a_stall : SplineRun::conservative);
  const bool stall_kept = keep_a_stall && conservative.solver_at_acceptable_level;
  const auto without_the_stall = [&] {
    MethodOutcome again = conservative_then_exact(problem, layout, warm, options, false);
    add_attempt_cost(again.nlp, conservative.nlp);
    return again;
  };
  // Only a converged first run is refined: from a fallback (the closed-form start) the exact rows are no better
  // placed than the conservative ones were.
  if (conservative.termination != Termination::success) return stall_kept ? without_the_stall() : conservative;
  std::string why;
  std::optional<WarmSpline> start = refined(problem, layout, layout, conservative.trajectory, why);
  if (!start) return stall_kept ? without_the_stall() : conservative;
  const std::vector<char> loose = pieces_where_the_bound_is_loose(problem, start->spline);
  if (std::find(loose.begin(), loose.end(), 1) == loose.end()) return stall_kept ? without_the_stall() : conservative;
  SolveOptions exact_options = options;
  exact_options.warm_start = true;
  exact_options.measure_cold_start = false;
  exact_options.max_iterations = std::min(options.max_iterations, kExactRefinementIterations);
  // The exact run's zero pivots get a constraint regularization that does not vanish with the barrier parameter:
  // fewer iterations on the walks (its stall at 1,000 waypoints gone), durations within 1e-9 on the bundled sets
  // (docs/performance.md, Session 8). Not the conservative run: there it lengthened some answers. Its conservative
  // pieces go without their midpoint rows (solve_on_layout).
  MethodOutcome exact = solve_on_layout(problem, layout, std::move(*start), loose, exact_options,
                                        stall_kept ? SplineRun::exact_from_a_kept_stall : SplineRun::exact);
  if (exact.termination != Termination::success) {
    if (stall_kept) {
      add_attempt_cost(conservative.nlp, exact.nlp);
      return without_the_stall();
    }
    // The exact run did not converge: its answer is the conservative optimum or a shorter checked point.
    exact.termination = Termination::success;
    exact.status = conservative.status;
  }
  const NlpStatistics& first = conservative.nlp;
  NlpStatistics& both = exact.nlp;
  both.iterations += first.iterations;
  if (first.warm_iterations >= 0) both.warm_iterations = first.warm_iterations + std::max(0, both.warm_iterations);
  if (first.warm_solve_time_ms >= 0) both.warm_solve_time_ms = first.warm_solve_time_ms + std::max(0.0, both.warm_solve_time_ms);
  both.cold_iterations = first.cold_iterations;
  both.cold_solve_time_ms = first.cold_solve_time_ms;
  both.warm_start_duration = first.warm_start_duration;
  return exact;
}

MethodOutcome spline_through_every_waypoint(const Problem& problem, const SolveOptions& options) {
  const KnotLayout layout = KnotLayout::classic(problem.segment_count(), options.spline_opt_extra_knots);
  std::string why;
  std::optional<WarmSpline> warm;
  if (options.spline_opt_extra_knots > 0) {
    // More knots start from the classic answer, so that they can only shorten it.
    SolveOptions classic_options = options;
    classic_options.spline_opt_extra_knots = 0;
    const MethodOutcome classic = spline_through_every_waypoint(problem, classic_options);
    if (classic.termination == Termination::failure) return classic;
    warm = refined(problem, KnotLayout::classic(problem.segment_count()), layout, classic.trajectory, why);
  } else {
    warm = best_warm_start(problem, layout, options, why);
  }
  if (!warm) return method_failure("spline-opt: no feasible warm start: " + why);
  return conservative_then_exact(problem, layout, *warm, options, true);
}

}  // namespace

MethodOutcome run_spline_opt(const Problem& problem, const SolveOptions& options) {
  // Waypoints that the tolerance already covers get no piece of their own (methods/waypoints_within_tolerance.hpp).
  MethodOutcome outcome = without_covered_waypoints(problem, options, spline_through_every_waypoint);
  if (!drop_covered_waypoints(problem).any()) return outcome;
  // Through every waypoint the NLP never ends longer than its warm start (cubic-spline's spline is one of them).
  // Without the covered waypoints it starts from other splines and may end longer, so that start is compared here.
  std::string why;
  std::optional<WarmSpline> through_every = best_warm_start(problem, KnotLayout::classic(problem.segment_count()), options, why);
  if (!through_every ||
      (outcome.termination != Termination::failure && !(through_every->checked.duration < outcome.trajectory.duration())))
    return outcome;
  MethodOutcome fallback;
  fallback.termination = Termination::fallback;
  fallback.status = "fallback: the warm start through every waypoint is shorter than the NLP's answer without the "
                    "waypoints the tolerance covers (" + outcome.status + ")";
  fallback.trajectory = std::move(through_every->checked.trajectory);
  fallback.check = std::move(through_every->checked.check);
  fallback.nlp = outcome.nlp;
  fallback.nlp.warm_start_duration = through_every->checked.duration;
  return fallback;
}

}  // namespace toptraj::detail
