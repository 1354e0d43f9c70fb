#include "nlp/ipopt/ipopt_backend.hpp"

#include "nlp/ipopt/ipopt_cpu_clock.hpp"
#include "nlp/ipopt/kkt_ldl_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace toptraj::detail {
namespace {

using Clock = std::chrono::steady_clock;

// Ipopt 3.11 with sequential MUMPS is not thread-safe (MUMPS' fake MPI layer and instance counters are
// global; see coin-or/Ipopt#733: only 3.14 serializes MUMPS itself), so every Ipopt call holds this lock.
std::mutex& ipopt_mutex() {
  static std::mutex mutex;
  return mutex;
}

std::string solver_return_name(Ipopt::SolverReturn status) {
  switch (status) {
    case Ipopt::SUCCESS: return "Solve_Succeeded";
    case Ipopt::MAXITER_EXCEEDED: return "Maximum_Iterations_Exceeded";
    case Ipopt::CPUTIME_EXCEEDED: return "Maximum_CpuTime_Exceeded";
    case Ipopt::STOP_AT_TINY_STEP: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "Solved_To_Acceptable_Level";
    case Ipopt::LOCAL_INFEASIBILITY: return "Infeasible_Problem_Detected";
    case Ipopt::USER_REQUESTED_STOP: return "User_Requested_Stop";
    case Ipopt::FEASIBLE_POINT_FOUND: return "Feasible_Point_Found";
    case Ipopt::DIVERGING_ITERATES: return "Diverging_Iterates";
    case Ipopt::RESTORATION_FAILURE: return "Restoration_Failed";
    case Ipopt::ERROR_IN_STEP_COMPUTATION: return "Error_In_Step_Computation";
    case Ipopt::INVALID_NUMBER_DETECTED: return "Invalid_Number_Detected";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::INVALID_OPTION: return "Invalid_Option";
    case Ipopt::OUT_OF_MEMORY: return "Insufficient_Memory";
    case Ipopt::INTERNAL_ERROR: return "Internal_Error";
    default: return "Unknown_Error";
  }
}

// Collects everything Ipopt prints into a string (used for the derivative checker's report).
class StringJournal : public Ipopt::Journal {
 public:
  StringJournal(std::string& sink, Ipopt::EJournalLevel level) : Ipopt::Journal("toptraj-capture", level), sink_(sink) {}

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* text) override { sink_ += text; }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* format, va_list arguments) override {
    va_list copy;
    va_copy(copy, arguments);
    const int size = std::vsnprintf(nullptr, 0, format, copy);
    va_end(copy);
    if (size <= 0) return;
    std::string text(static_cast<std::size_t>(size) + 1, '\0');
    std::vsnprintf(text.data(), text.size(), format, arguments);
    text.resize(static_cast<std::size_t>(size));
    sink_ += text;
  }
  void FlushBufferImpl() override {}

 private:
  std::string& sink_;
};

// NlpRunOptions::accept_unpivoted_stall: a run stops once Ipopt's overall error and complementarity are within ten
// times tol and its constraint violation within ten times constr_viol_tol (set_fixed_options) for this many
// iterations in a row. On the 100-waypoint walk without jerk the unpivoted run's overall error stays at 7.3e-10
// from its 17th iteration on (Ipopt's Hessian regularization of about 1e-5 times the step), which took 29
// iterations (Ipopt's acceptable level, 1e-6 for 15 iterations) and a MUMPS rerun of 21 before; the stopped
// run's duration is 4.5e-11 longer than MUMPS' answer. (Ipopt's acceptable level itself set to these values
// would lose its use: a run stalled between 1e-9 and 1e-6 would then go on to max_iter.)
constexpr double kStallTolerance = 1e-9;
constexpr double kStallConstraintViolation = 1e-10;
constexpr int kStallIterations = 3;
constexpr const char* kStoppedNearTolerance = "Stopped_Near_Tolerance";

// A run stalled at Ipopt's acceptable level is continued from its point and multipliers. The unpivoted factorization
// continues it first on KKT systems of at least this many rows (variables and constraints), where MUMPS' iterations
// are dear: spline-opt's 100-waypoint walks (about 6,000 rows) 18 ms per MUMPS iteration against 1.3 ms per
// unpivoted one. The unpivoted continuation reaches the tolerance in 1 of 4 to 1 of 10 stalls; the others stall again
// after Ipopt's 15 acceptable iterations and MUMPS continues them as before. Summed over generated problems'
// continuations: -11 % of their time on these systems (80-200 waypoints), +8 % on smaller ones (3-50 waypoints),
// which therefore keep MUMPS at once (docs/performance.md, "Session 18").
constexpr int kUnpivotedContinuationRows = 4000;

// Multipliers of the constraints and variable bounds at a point, as Ipopt defines them (Lagrangian
// f + lambda' g - z_lower' (x - x_lower) + z_upper' (x - x_upper)).
struct Multipliers {
  std::vector<double> constraints, lower_bounds, upper_bounds;
};

// Forwards every call to the formulation.
class ForwardingTnlp : public Ipopt::TNLP {
 public:
  ForwardingTnlp(const SparseNlp& nlp, std::span<const double> start, const Multipliers* start_multipliers,
                 Clock::time_point deadline, bool stop_near_tolerance)
      : nlp_(nlp),
        start_(start.begin(), start.end()),
        start_multipliers_(start_multipliers),
        deadline_(deadline),
        stop_near_tolerance_(stop_near_tolerance) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& jacobian_nonzeros, Ipopt::Index& hessian_nonzeros,
                    IndexStyleEnum& index_style) override {
    n = nlp_.variable_count();
    m = nlp_.constraint_count();
    jacobian_nonzeros = nlp_.jacobian_nonzero_count();
    hessian_nonzeros = nlp_.hessian_nonzero_count();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_lower, Ipopt::Number* x_upper, Ipopt::Index m,
                       Ipopt::Number* g_lower, Ipopt::Number* g_upper) override {
    nlp_.variable_bounds({x_lower, static_cast<std::size_t>(n)}, {x_upper, static_cast<std::size_t>(n)});
    nlp_.constraint_bounds({g_lower, static_cast<std::size_t>(m)}, {g_upper, static_cast<std::size_t>(m)});
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool init_z, Ipopt::Number* z_lower,
                          Ipopt::Number* z_upper, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override {
    std::copy(start_.begin(), start_.begin() + n, x);
    // Ipopt asks for multipliers only with warm_start_init_point, which set_run_options sets only with them.
    if (init_z || init_lambda) {
      const Multipliers* given = start_multipliers_;
      if (given == nullptr || given->lower_bounds.size() != static_cast<std::size_t>(n) ||
          given->upper_bounds.size() != static_cast<std::size_t>(n) ||
          given->constraints.size() != static_cast<std::size_t>(m))
        return false;
      if (init_z) {
        std::copy(given->lower_bounds.begin(), given->lower_bounds.end(), z_lower);
        std::copy(given->upper_bounds.begin(), given->upper_bounds.end(), z_upper);
      }
      if (init_lambda) std::copy(given->constraints.begin(), given->constraints.end(), lambda);
    }
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& value) override {
    value = nlp_.objective({x, static_cast<std::size_t>(n)});
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* gradient) override {
    nlp_.objective_gradient({x, static_cast<std::size_t>(n)}, {gradient, static_cast<std::size_t>(n)});
    return true;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    nlp_.constraints({x, static_cast<std::size_t>(n)}, {g, static_cast<std::size_t>(m)});
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nonzeros, Ipopt::Index* rows,
                  Ipopt::Index* columns, Ipopt::Number* values) override {
    const auto count = static_cast<std::size_t>(nonzeros);
    if (values == nullptr) nlp_.jacobian_structure({rows, count}, {columns, count});
    else nlp_.jacobian_values({x, static_cast<std::size_t>(n)}, {values, count});
    return true;
  }
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number objective_factor, Ipopt::Index m,
              const Ipopt::Number* multipliers, bool, Ipopt::Index nonzeros, Ipopt::Index* rows, Ipopt::Index* columns,
              Ipopt::Number* values) override {
    const auto count = static_cast<std::size_t>(nonzeros);
    if (values == nullptr) nlp_.hessian_structure({rows, count}, {columns, count});
    else
      nlp_.hessian_values({x, static_cast<std::size_t>(n)}, objective_factor, {multipliers, static_cast<std::size_t>(m)},
                          {values, count});
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* quantities) override {
    if (stop_near_tolerance_ && mode == Ipopt::RegularMode && quantities != nullptr) {
      // Ipopt's own measures, as its acceptable-level test takes them.
      const bool near = quantities->curr_nlp_error() <= kStallTolerance &&
                        quantities->unscaled_curr_complementarity(0.0, Ipopt::NORM_MAX) <= kStallTolerance &&
                        quantities->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX) <= kStallConstraintViolation;
      near_tolerance_iterations_ = near ? near_tolerance_iterations_ + 1 : 0;
      if (near_tolerance_iterations_ >= kStallIterations) {
        stopped_near_tolerance_ = true;
        return false;
      }
    }
    if (Clock::now() < deadline_) return true;
    timed_out_ = true;
    return false;
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_lower,
                         const Ipopt::Number* z_upper, Ipopt::Index m, const Ipopt::Number*, const Ipopt::Number* lambda,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    solution_.assign(x, x + n);
    multipliers_ = {};
    if (z_lower != nullptr && z_upper != nullptr && lambda != nullptr) {
      multipliers_.lower_bounds.assign(z_lower, z_lower + n);
      multipliers_.upper_bounds.assign(z_upper, z_upper + n);
      multipliers_.constraints.assign(lambda, lambda + m);
    }
  }

  Ipopt::SolverReturn status() const { return status_; }
  bool timed_out() const { return timed_out_; }
  bool stopped_near_tolerance() const { return stopped_near_tolerance_; }
  const std::vector<double>& solution() const { return solution_; }
  const Multipliers& multipliers() const { return multipliers_; }

 private:
  const SparseNlp& nlp_;
  std::vector<double> start_;
  const Multipliers* start_multipliers_;
  Clock::time_point deadline_;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  bool timed_out_ = false;
  bool stop_near_tolerance_ = false;
  int near_tolerance_iterations_ = 0;
  bool stopped_near_tolerance_ = false;
  std::vector<double> solution_;
  Multipliers multipliers_;
};

// Options that are the same for every run.
void set_fixed_options(Ipopt::OptionsList& list) {
  list.SetStringValue("sb", "yes");
  list.SetIntegerValue("print_level", 0);
  list.SetNumericValue("tol", 1e-10);
  list.SetNumericValue("constr_viol_tol", 1e-10);
  list.SetNumericValue("bound_relax_factor", 0.0);
  // SuiteSparse's factorization (kkt_ldl_solver.hpp, through MA27's interface) reports the exact space it
  // needs, and takes no MC19 scaling (which would need HSL's library).
  list.SetStringValue("linear_system_scaling", "none");
  list.SetNumericValue("ma27_la_init_factor", 1.0);
  list.SetNumericValue("ma27_liw_init_factor", 1.0);
  // It does not pivot, so a higher pivot tolerance would only refactorize the same matrix.
  list.SetNumericValue("ma27_pivtolmax", 1e-8);  // = ma27_pivtol
  // MUMPS' own preprocessing (maximum transversal, scaling) and the extra refinement solve cost more than they
  // return on this well-scaled, banded KKT system (docs/blend-opt.md: 1,000 waypoints 1.07 s -> 0.30 s).
  list.SetIntegerValue("mumps_permuting_scaling", 0);
  list.SetIntegerValue("mumps_scaling", 0);
  list.SetIntegerValue("min_refinement_steps", 0);
}

// Initial barrier parameter from a near-optimal start: the barrier starts about where it must end, so the
// iterations are spent on the last digits, not on walking the barrier down (docs/blend-opt.md: from the
// forward-backward plan, 1,000-waypoint walk 21 -> 14 iterations against mu_init 1e-6).
constexpr double kNearOptimalMuInit = 1e-11;
// MUMPS' run from a stalled unpivoted run's point and multipliers (solve_with_ipopt): the initial barrier parameter,
// and how far the point and the multipliers are pushed off their bounds (Ipopt's defaults, 1e-3, would undo the
// start). Measured on three stalled walks (10 and 100 waypoints, without jerk): mu_init 1e-9 gave MUMPS' own
// durations to 2e-15 in 5-7 iterations; 1e-11 took 2-4 iterations but stopped up to 1.4e-9 longer.
constexpr double kStalledPointMuInit = 1e-9;
constexpr double kStalledPointPush = 1e-9;
// MUMPS' work space over its estimate [%]. Its default (1,000 %) is allocated and touched on every factorization,
// which costs more than the factorization itself (page faults: 2.4 s of system time at 10,000 waypoints); 5 %
// suffices from a start (Ipopt enlarges it on MUMPS' out-of-space error, factorizing again). From a stalled run's
// point MUMPS delays more pivots: on the 1,000-waypoint walk it ran out at 5, 10 and 20 % (three factorizations
// more); 40 % saves those, 4 % of the whole solve's instructions (callgrind).
constexpr int kMumpsMemPercent = 5;
constexpr int kStalledPointMumpsMemPercent = 40;


// The linear solvers for Ipopt's KKT systems, in the order they are tried.
enum class KktSolver { suitesparse_ldl, mumps };

// Options that depend on the run. Every one of them is set on every run (to Ipopt's default where the run
// does not need another value), so that a reused application carries nothing over from the previous run.
// With `with_multipliers`, the run starts from given multipliers as well as from the point (warm_start_init_point).
void set_run_options(Ipopt::OptionsList& list, const NlpRunOptions& options, KktSolver kkt_solver,
                     bool with_multipliers) {
  list.SetStringValue("linear_solver", kkt_solver == KktSolver::suitesparse_ldl ? "ma27" : "mumps");
  list.SetIntegerValue("max_iter", std::max(0, options.max_iterations));
  list.SetNumericValue("max_cpu_time", std::max(1e-3, options.max_solve_time));
  // Measured on the bundled problems: the monotone barrier update needs fewer iterations from a warm start,
  // which is kept near its point by a small initial barrier and bound push. The adaptive update on request
  // (NlpRunOptions::adaptive_barrier).
  list.SetStringValue("mu_strategy", options.adaptive_barrier ? "adaptive" : "monotone");
  list.SetNumericValue("mu_init", with_multipliers              ? kStalledPointMuInit
                                  : !options.warm_start         ? 0.1
                                  : options.near_optimal_start ? kNearOptimalMuInit
                                                                : 1e-6);
  list.SetStringValue("warm_start_init_point", with_multipliers ? "yes" : "no");
  list.SetIntegerValue("mumps_mem_percent", with_multipliers ? kStalledPointMumpsMemPercent : kMumpsMemPercent);
  for (const char* push : {"warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                           "warm_start_slack_bound_frac", "warm_start_mult_bound_push"})
    list.SetNumericValue(push, with_multipliers ? kStalledPointPush : 1e-3);  // else Ipopt's defaults
  list.SetNumericValue("bound_push", options.warm_start ? 1e-8 : 1e-2);
  list.SetNumericValue("bound_frac", options.warm_start ? 1e-8 : 1e-2);
  // From a warm start the least-squares estimate of the constraint multipliers (one more factorization) does
  // not save an iteration: start them at 0.
  list.SetNumericValue("constr_mult_init_max", options.warm_start ? 0.0 : 1e3);
  // NlpRunOptions::constant_jacobian_regularization: delta_c = 1e-8 mu^exponent on a singular KKT matrix, Ipopt's
  // default exponent 0.25 otherwise.
  list.SetNumericValue("jacobian_regularization_exponent",
                       options.constant_jacobian_regularization && kkt_solver == KktSolver::suitesparse_ldl ? 0.0 : 0.25);
  // NlpRunOptions::fast_step_computation: no residuals of the KKT system, so no iterative refinement on their account.
  list.SetStringValue("fast_step_computation", options.fast_step_computation ? "yes" : "no");
  // NlpRunOptions::steep_barrier_decrease and bound_multiplier_step_for_constraints, from a warm start (not from a
  // stalled run's point and multipliers); Ipopt's defaults otherwise.
  const bool from_warm_point = options.warm_start && !with_multipliers;
  list.SetNumericValue("mu_superlinear_decrease_power", from_warm_point && options.steep_barrier_decrease ? 1.8 : 1.5);
  list.SetStringValue("alpha_for_y", from_warm_point && options.bound_multiplier_step_for_constraints ? "bound-mult" : "primal");
}

// A fresh application with the fixed options, initialized; null when Ipopt rejects the options.
Ipopt::SmartPtr<Ipopt::IpoptApplication> new_application(const NlpRunOptions& options) {
  install_kkt_ldl_solver();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  set_fixed_options(*app->Options());
  if (options.derivative_test) {
    app->Options()->SetStringValue("derivative_test", "second-order");
    app->Options()->SetNumericValue("derivative_test_perturbation", 1e-7);
    app->Options()->SetNumericValue("derivative_test_tol", 1e-5);
    app->Options()->SetNumericValue("point_perturbation_radius", 0.0);
  }
  // "": no options file. Ipopt would otherwise read ./ipopt.opt, and a stray one in the caller's working
  // directory would change every run of the process.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

// The application shared by every run without the derivative checker: creating one registers and parses all
// of Ipopt's options (about 8% of a 10-waypoint solve). Used only under ipopt_mutex().
Ipopt::SmartPtr<Ipopt::IpoptApplication> shared_application() {
  static Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new_application(NlpRunOptions{});
  return app;
}

// One Ipopt run with one linear solver, from `start_multipliers` as well as the point when given; the final
// point's multipliers go to `final_multipliers` when given. The caller holds ipopt_mutex().
NlpRun run_ipopt(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options,
                 Clock::time_point deadline, KktSolver kkt_solver, const Multipliers* start_multipliers = nullptr,
                 Multipliers* final_multipliers = nullptr) {
  NlpRun run;
  const auto started = Clock::now();
  Ipopt::SmartPtr<ForwardingTnlp> tnlp = new ForwardingTnlp(
      nlp, start, start_multipliers, deadline, options.accept_unpivoted_stall && kkt_solver == KktSolver::suitesparse_ldl);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = options.derivative_test ? new_application(options) : shared_application();
  if (Ipopt::IsNull(app)) {
    run.status = "Invalid_Option";
    return run;
  }
  set_run_options(*app->Options(), options, kkt_solver, start_multipliers != nullptr);
  if (options.derivative_test) {
    app->Options()->SetIntegerValue("max_iter", 0);
    Ipopt::SmartPtr<Ipopt::Journal> capture = new StringJournal(run.log, Ipopt::J_WARNING);
    capture->SetPrintLevel(Ipopt::J_DBG, Ipopt::J_NONE);
    app->Jnlst()->AddJournal(capture);
  }
  const Ipopt::ApplicationReturnStatus returned = app->OptimizeTNLP(Ipopt::GetRawPtr(tnlp));
  run.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> statistics = app->Statistics(); Ipopt::IsValid(statistics))
    run.iterations = statistics->IterationCount();
  if (kkt_solver == KktSolver::mumps) run.mumps_iterations = run.iterations;
  run.solution = tnlp->solution();
  if (final_multipliers != nullptr) *final_multipliers = tnlp->multipliers();
  if (tnlp->timed_out()) {
    run.status = "Maximum_WallTime_Exceeded";
  } else if (tnlp->stopped_near_tolerance() && !run.solution.empty()) {
    run.status = kStoppedNearTolerance;
  } else if (run.solution.empty()) {
    run.status = "Ipopt_Error_" + std::to_string(static_cast<int>(returned));
  } else {
    run.status = solver_return_name(tnlp->status());
    run.at_acceptable_level = tnlp->status() == Ipopt::STOP_AT_ACCEPTABLE_POINT;
  }
  // An acceptable point (Ipopt's acceptable_tol, 1e-6, met for 15 iterations in a row, but not tol) counts as
  // converged: the driver checks its feasibility and the exact check its trajectory (methods/nlp_method.hpp).
  // A run stopped near the tolerance (NlpRunOptions::accept_unpivoted_stall) counts as converged as well.
  run.converged = !tnlp->timed_out() && !run.solution.empty() &&
                  (tnlp->status() == Ipopt::SUCCESS || tnlp->status() == Ipopt::STOP_AT_ACCEPTABLE_POINT ||
                   (tnlp->stopped_near_tolerance() && tnlp->status() == Ipopt::USER_REQUESTED_STOP));
  return run;
}

// With NlpRunOptions::unpivoted_kkt_factorization, SuiteSparse's factorization first (kkt_ldl_solver.hpp), and
// MUMPS from the same start if that run does not converge: without pivoting, the factorization can lose the
// accuracy the last iterations need (a wrong inertia near the optimum, so Ipopt regularizes and stalls at its
// acceptable level), which MUMPS' pivoting keeps. The retry starts afresh so that its answer is MUMPS' own. With
// NlpRunOptions::accept_unpivoted_stall, a run stalled at Ipopt's acceptable level is first continued by MUMPS
// from its point and multipliers (a few iterations where the retry took 24-54 on the spline-opt walks), and the
// retry runs only if that does not reach Ipopt's tolerance. The run returned is the last one, with all runs'
// iterations and time.
// What follows a stalled unpivoted run `first` (solve_with_ipopt), with accept_unpivoted_stall: on a KKT system of
// at least kUnpivotedContinuationRows rows the unpivoted factorization's own continuation from its point and
// `multipliers`; MUMPS' continuation from there if that does not reach Ipopt's tolerance (or near it, as
// accept_unpivoted_stall allows); and MUMPS' run from `start` if that does not reach Ipopt's tolerance either.
// The caller holds ipopt_mutex().
NlpRun after_the_stall(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options,
                       Clock::time_point started, Clock::time_point deadline, const NlpRun& first,
                       const Multipliers& multipliers) {
  int iterations = first.iterations, mumps_iterations = first.mumps_iterations;
  // `run` with every iteration so far and the time from the start.
  const auto with_every_iteration = [&](NlpRun run) {
    run.iterations = iterations;
    run.mumps_iterations = mumps_iterations;
    run.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
    return run;
  };
  const bool continuable = options.accept_unpivoted_stall && first.at_acceptable_level && !multipliers.constraints.empty();
  if (continuable && nlp.variable_count() + nlp.constraint_count() >= kUnpivotedContinuationRows) {
    NlpRun continued = run_ipopt(nlp, first.solution, options, deadline, KktSolver::suitesparse_ldl, &multipliers);
    iterations += continued.iterations;
    if (continued.status == solver_return_name(Ipopt::SUCCESS) || continued.status == kStoppedNearTolerance ||
        Clock::now() >= deadline)
      return with_every_iteration(std::move(continued));
  }
  if (continuable) {
    NlpRun continued = run_ipopt(nlp, first.solution, options, deadline, KktSolver::mumps, &multipliers);
    iterations += continued.iterations;
    mumps_iterations += continued.mumps_iterations;
    if (continued.status == solver_return_name(Ipopt::SUCCESS) || Clock::now() >= deadline)
      return with_every_iteration(std::move(continued));
  }
  if (!options.rerun_with_mumps) return with_every_iteration(first);
  NlpRun retry = run_ipopt(nlp, start, options, deadline, KktSolver::mumps);
  iterations += retry.iterations;
  mumps_iterations += retry.mumps_iterations;
  return with_every_iteration(std::move(retry));
}

NlpRun solve_with_ipopt(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) {
  const auto started = Clock::now();
  const auto deadline = started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.max_solve_time));
  std::lock_guard<std::mutex> lock(ipopt_mutex());
  const IpoptCpuClockPause no_cpu_clock;  // ipopt_cpu_clock.hpp: about 85 system calls per iteration saved
  if (!options.unpivoted_kkt_factorization || options.derivative_test)
    return run_ipopt(nlp, start, options, deadline, KktSolver::mumps);
  const KktConstraintRowsHint constraint_rows(nlp.constraint_count());
  Multipliers stalled_multipliers;
  NlpRun first = run_ipopt(nlp, start, options, deadline, KktSolver::suitesparse_ldl, nullptr,
                           options.accept_unpivoted_stall ? &stalled_multipliers : nullptr);
  // Ipopt's own tolerance met: an acceptable point (which counts as converged) is the stall described above,
  // not kept; a run stopped near the tolerance (accept_unpivoted_stall) is.
  const bool stalled_near_tolerance = first.status == kStoppedNearTolerance;
  if ((first.converged && (first.status == solver_return_name(Ipopt::SUCCESS) || stalled_near_tolerance)) ||
      Clock::now() >= deadline)
    return first;
  if (first.at_acceptable_level && options.accept_unpivoted_stall && options.keep_acceptable_stall) {
    first.resume_stall = [&nlp, start = std::vector<double>(start.begin(), start.end()), options, started, deadline,
                          stalled = first, multipliers = std::move(stalled_multipliers)] {
      std::lock_guard<std::mutex> resumed_lock(ipopt_mutex());
      const IpoptCpuClockPause resumed_no_cpu_clock;
      const KktConstraintRowsHint resumed_constraint_rows(nlp.constraint_count());
      return after_the_stall(nlp, start, options, started, deadline, stalled, multipliers);
    };
    return first;
  }
  return after_the_stall(nlp, start, options, started, deadline, first, stalled_multipliers);
}

class IpoptBackend final : public NlpBackend {
 public:
  const char* name() const override { return "ipopt"; }
  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    return solve_with_ipopt(nlp, start, options);
  }
};

}  // namespace

const NlpBackend& ipopt_backend() {
  static const IpoptBackend backend;
  return backend;
}

}  // namespace toptraj::detail
