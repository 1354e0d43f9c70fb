// Solver faults and every termination of every NLP method, injected through the adapter interface
// (SolveOptions::nlp_backend, src/nlp/sparse_nlp.hpp). A back-end that returns NaN, claims success at an
// infeasible point, throws, overruns its time limit or returns a point of the wrong size must end in a
// checked fallback whose status says what happened; not converged, converged but longer than the warm start,
// and converged and shorter must end as the driver's rules say (src/methods/nlp_method.hpp). The NLP methods
// are found by asking each registered method whether it calls the back-end, so new ones are covered too.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/sparse_nlp.hpp"
#include "test_support.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

// A result may exceed the warm start by the driver's rounding slack only.
constexpr double kWarmStartRounding = 1e-9;
// Problems on which the real solver beats the warm start by at least this share are used.
constexpr double kClearImprovement = 1e-4;
// How much longer than the warm start the injected "longer" optimum is asked to be.
constexpr double kLongerFactor = 1.1;

// The NLP with one more row: its own objective f(x) >= floor. Solved to optimality this is a converged,
// feasible point whose duration is kLongerFactor times the start's, for any formulation whose objective is
// the duration. The row's Hessian is f's, so it adds its multiplier to the objective factor.
class LongerNlp final : public SparseNlp {
 public:
  LongerNlp(const SparseNlp& inner, double floor) : inner_(inner), floor_(floor) {}
  int variable_count() const override { return inner_.variable_count(); }
  int constraint_count() const override { return inner_.constraint_count() + 1; }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override { inner_.variable_bounds(lower, upper); }
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override {
    const int m = inner_.constraint_count();
    inner_.constraint_bounds(lower.first(m), upper.first(m));
    lower[m] = floor_;
    upper[m] = std::numeric_limits<double>::infinity();
  }
  double objective(std::span<const double> x) const override { return inner_.objective(x); }
  void objective_gradient(std::span<const double> x, std::span<double> gradient) const override {
    inner_.objective_gradient(x, gradient);
  }
  void constraints(std::span<const double> x, std::span<double> values) const override {
    const int m = inner_.constraint_count();
    inner_.constraints(x, values.first(m));
    values[m] = inner_.objective(x);
  }
  int jacobian_nonzero_count() const override { return inner_.jacobian_nonzero_count() + variable_count(); }
  void jacobian_structure(std::span<int> rows, std::span<int> columns) const override {
    const int nonzeros = inner_.jacobian_nonzero_count();
    inner_.jacobian_structure(rows.first(nonzeros), columns.first(nonzeros));
    for (int i = 0; i < variable_count(); ++i) {
      rows[nonzeros + i] = inner_.constraint_count();
      columns[nonzeros + i] = i;
    }
  }
  void jacobian_values(std::span<const double> x, std::span<double> values) const override {
    const int nonzeros = inner_.jacobian_nonzero_count();
    inner_.jacobian_values(x, values.first(nonzeros));
    inner_.objective_gradient(x, values.subspan(nonzeros));
  }
  int hessian_nonzero_count() const override { return inner_.hessian_nonzero_count(); }
  void hessian_structure(std::span<int> rows, std::span<int> columns) const override { inner_.hessian_structure(rows, columns); }
  void hessian_values(std::span<const double> x, double objective_factor, std::span<const double> multipliers,
                      std::span<double> values) const override {
    const int m = inner_.constraint_count();
    inner_.hessian_values(x, objective_factor + multipliers[m], multipliers.first(m), values);
  }

 private:
  const SparseNlp& inner_;
  double floor_;
};

enum class Fault {
  none,                  // Ipopt's own run, passed through
  nan,                   // Ipopt's point with a NaN, claimed converged
  infeasible_success,    // a point off every finite bound, claimed converged
  throws,                // throws std::runtime_error
  overruns,              // sleeps past the time limit, then returns Ipopt's converged run
  wrong_size,            // Ipopt's point with one value too many, claimed converged
  not_converged,         // Ipopt's point, reported as an iteration limit
  converged_longer,      // the optimum with duration >= kLongerFactor times the start's, converged
  not_converged_longer,  // the same point, reported as an iteration limit
};

const char* fault_name(Fault fault) {
  switch (fault) {
    case Fault::none: return "none";
    case Fault::nan: return "nan";
    case Fault::infeasible_success: return "infeasible_success";
    case Fault::throws: return "throws";
    case Fault::overruns: return "overruns";
    case Fault::wrong_size: return "wrong_size";
    case Fault::not_converged: return "not_converged";
    case Fault::converged_longer: return "converged_longer";
    case Fault::not_converged_longer: return "not_converged_longer";
  }
  return "?";
}

// Ipopt with one fault injected, and a count of the calls it received.
class FaultyBackend final : public NlpBackend {
 public:
  explicit FaultyBackend(Fault fault) : fault_(fault) {}
  const char* name() const override { return "fake"; }
  int calls() const { return calls_; }

  NlpRun solve(const SparseNlp& nlp, std::span<const double> start, const NlpRunOptions& options) const override {
    ++calls_;
    const NlpBackend& ipopt = detail::ipopt_backend();
    NlpRunOptions real_options = options;
    real_options.max_solve_time = 30.0;  // the real run itself must not time out
    switch (fault_) {
      case Fault::none: return ipopt.solve(nlp, start, options);
      case Fault::throws: throw std::runtime_error("injected solver crash");
      case Fault::overruns: {
        std::this_thread::sleep_for(std::chrono::duration<double>(options.max_solve_time * 2.0 + 0.5));
        return ipopt.solve(nlp, start, real_options);
      }
      case Fault::converged_longer:
      case Fault::not_converged_longer: {
        const LongerNlp longer(nlp, kLongerFactor * nlp.objective(start));
        NlpRun run = ipopt.solve(longer, start, real_options);
        EXPECT_TRUE(run.converged) << "the longer optimum was not found: " << run.status;
        return fault_ == Fault::converged_longer ? run : not_converged(std::move(run));
      }
      default: break;
    }
    NlpRun run = ipopt.solve(nlp, start, real_options);
    EXPECT_TRUE(run.converged) << "Ipopt itself did not converge: " << run.status;
    switch (fault_) {
      case Fault::nan: run.solution.at(run.solution.size() / 2) = std::numeric_limits<double>::quiet_NaN(); break;
      case Fault::wrong_size: run.solution.push_back(1.0); break;
      case Fault::not_converged: return not_converged(std::move(run));
      case Fault::infeasible_success: run.solution = off_every_bound(nlp, start); break;
      default: break;
    }
    run.converged = true;
    run.status = "Solve_Succeeded";
    return run;
  }

 private:
  static NlpRun not_converged(NlpRun run) {
    run.converged = false;
    run.status = "Maximum_Iterations_Exceeded";
    return run;
  }
  // Each variable one unit (plus its bound's size) beyond a finite bound; unbounded ones keep the start.
  static std::vector<double> off_every_bound(const SparseNlp& nlp, std::span<const double> start) {
    const int n = nlp.variable_count();
    std::vector<double> lower(n), upper(n), x(start.begin(), start.end());
    nlp.variable_bounds(lower, upper);
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(upper[i])) x[i] = upper[i] + 1.0 + std::abs(upper[i]);
      else if (std::isfinite(lower[i])) x[i] = lower[i] - 1.0 - std::abs(lower[i]);
    }
    return x;
  }

  Fault fault_;
  mutable std::atomic<int> calls_{0};
};

// Every registered method that calls the NLP back-end.
std::vector<std::string> nlp_methods() {
  const Problem probe = testing::make_problem({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}, {1.0, 1.0}, {1.0, 1.0}, 0.05);
  std::vector<std::string> methods;
  for (const MethodInfo& method : available_methods()) {
    const FaultyBackend counting(Fault::none);
    SolveOptions options;
    options.nlp_backend = &counting;
    solve(probe, method.name, options);
    if (counting.calls() > 0) methods.emplace_back(method.name);
  }
  return methods;
}

// Random problems on which `method`'s real solver clearly beats its warm start (so that "shorter" and "the
// warm start" differ), with the durations the method finds.
struct ImprovedProblem {
  Problem problem;
  double optimum = 0.0;
  double warm_start = 0.0;
};

std::vector<ImprovedProblem> improved_problems(const std::string& method, int wanted) {
  std::mt19937_64 rng(120306);
  testing::RandomProblemOptions options;
  options.max_joints = 4;
  options.min_waypoints = 3;
  options.max_waypoints = 8;
  options.boundary_velocity_share = 0.3;
  std::vector<ImprovedProblem> found;
  for (int attempt = 0; attempt < 200 && static_cast<int>(found.size()) < wanted; ++attempt) {
    const Problem problem = testing::random_problem(rng, options);
    const SolveResult result = solve(problem, method);
    if (result.termination == Termination::success &&
        result.trajectory.duration() < result.nlp.warm_start_duration * (1.0 - kClearImprovement))
      found.push_back({problem, result.trajectory.duration(), result.nlp.warm_start_duration});
  }
  EXPECT_EQ(static_cast<int>(found.size()), wanted) << method << ": too few problems where the NLP improves";
  return found;
}

SolveResult solve_with(const ImprovedProblem& improved, const std::string& method, Fault fault, double max_solve_time = 30.0) {
  const FaultyBackend backend(fault);
  SolveOptions options;
  options.nlp_backend = &backend;
  options.max_solve_time = max_solve_time;
  SolveResult result = solve(improved.problem, method, options);
  EXPECT_GE(backend.calls(), 1) << method << " did not call the injected back-end";
  return result;
}

// A checked fallback: usable, passed the exact check, never longer than the warm start.
void expect_checked_fallback(const SolveResult& result, const ImprovedProblem& improved, const std::string& context) {
  EXPECT_EQ(result.termination, Termination::fallback) << context << ": " << result.status;
  ASSERT_TRUE(result.is_usable()) << context << ": " << result.status;
  EXPECT_TRUE(result.check.passes(improved.problem)) << context << ": " << result.check.first_failure(improved.problem);
  EXPECT_TRUE(std::isfinite(result.trajectory.duration())) << context;
  EXPECT_LE(result.trajectory.duration(), improved.warm_start * (1.0 + kWarmStartRounding)) << context;
  EXPECT_EQ(result.nlp.warm_start_duration, improved.warm_start) << context;
}

void expect_status(const SolveResult& result, const std::string& text, const std::string& context) {
  EXPECT_TRUE(result.status.starts_with("fallback: fake ")) << context << ": " << result.status;
  EXPECT_NE(result.status.find(text), std::string::npos) << context << ": status '" << result.status << "' does not say '" << text << "'";
}

TEST(NlpFaults, TheNlpMethodsAreFound) {
  const std::vector<std::string> methods = nlp_methods();
  EXPECT_NE(std::find(methods.begin(), methods.end(), "blend-opt"), methods.end());
  for (const std::string& method : methods) std::printf("NLP method: %s\n", method.c_str());
}

TEST(NlpFaults, MisbehavingBackEndsEndInACheckedFallbackThatSaysWhatHappened) {
  const std::vector<std::pair<Fault, std::string>> faults = {
      {Fault::nan, "returned a non-finite value"},
      {Fault::infeasible_success, "claimed convergence at an infeasible point"},
      {Fault::throws, "threw: injected solver crash"},
      {Fault::wrong_size, "values for"},
      {Fault::overruns, "exceeded the time limit"},
  };
  for (const std::string& method : nlp_methods())
    for (const ImprovedProblem& improved : improved_problems(method, 2))
      for (const auto& [fault, says] : faults) {
        const std::string context = method + " with fault " + fault_name(fault);
        const SolveResult result = solve_with(improved, method, fault, fault == Fault::overruns ? 0.2 : 30.0);
        expect_checked_fallback(result, improved, context);
        expect_status(result, says, context);
        // Only the overrun's point is a real optimum; every other fault leaves the warm start.
        if (fault != Fault::overruns) {
          EXPECT_EQ(result.trajectory.duration(), improved.warm_start) << context;
        }
      }
}

TEST(NlpFaults, EveryTerminationOfEveryNlpMethod) {
  for (const std::string& method : nlp_methods())
    for (const ImprovedProblem& improved : improved_problems(method, 2)) {
      const std::string context = method + " (optimum " + std::to_string(improved.optimum) + " s, warm start " +
                                  std::to_string(improved.warm_start) + " s)";
      {  // converged and shorter: the method's own answer
        const SolveResult result = solve_with(improved, method, Fault::none);
        EXPECT_EQ(result.termination, Termination::success) << context << ": " << result.status;
        EXPECT_EQ(result.status, "ok") << context;
        EXPECT_EQ(result.trajectory.duration(), improved.optimum) << context;
        EXPECT_TRUE(result.check.passes(improved.problem)) << context;
      }
      {  // not converged: a fallback that keeps the shorter checked point
        const SolveResult result = solve_with(improved, method, Fault::not_converged);
        expect_checked_fallback(result, improved, context + ", not converged");
        EXPECT_EQ(result.status, "fallback: fake returned Maximum_Iterations_Exceeded") << context;
        EXPECT_LT(result.trajectory.duration(), improved.warm_start) << context << ", not converged";
      }
      // Converged, objective 10 % above the start's. Where the objective is the duration (blend-opt) the
      // trajectory is longer than the warm start: never "ok", the warm start returned. Where it is not
      // (trapezoid-opt's repaired point can come out shorter), the answer may be "ok" but never longer.
      const bool objective_is_duration = method == "blend-opt";
      {
        const SolveResult result = solve_with(improved, method, Fault::converged_longer);
        ASSERT_TRUE(result.is_usable()) << context << ": " << result.status;
        EXPECT_LE(result.trajectory.duration(), improved.warm_start * (1.0 + kWarmStartRounding)) << context;
        if (objective_is_duration || result.termination != Termination::success) {
          expect_checked_fallback(result, improved, context + ", converged longer");
          expect_status(result, "longer than the warm start", context + ", converged longer");
          EXPECT_EQ(result.trajectory.duration(), improved.warm_start) << context;
        }
      }
      {  // not converged and longer: the warm start, or a shorter checked point
        const SolveResult result = solve_with(improved, method, Fault::not_converged_longer);
        expect_checked_fallback(result, improved, context + ", not converged longer");
        EXPECT_EQ(result.status, "fallback: fake returned Maximum_Iterations_Exceeded") << context;
        if (objective_is_duration) {
          EXPECT_EQ(result.trajectory.duration(), improved.warm_start) << context << ", not converged longer";
        }
      }
    }
}

// The real back-ends under a time limit they cannot meet end in a fallback naming their own status.
TEST(NlpFaults, RealBackEndsOutOfTimeFallBack) {
  std::mt19937_64 rng(120307);
  testing::RandomProblemOptions options;
  options.min_joints = options.max_joints = 6;
  options.min_waypoints = options.max_waypoints = 60;
  const Problem problem = testing::random_problem(rng, options);
  for (NlpSolver solver : {NlpSolver::ipopt, NlpSolver::nlopt}) {
    SolveOptions limited;
    limited.nlp_solver = solver;
    limited.max_solve_time = 1e-4;  // [s]; the adapters wait at least 1 ms
    const SolveResult result = solve(problem, "blend-opt", limited);
    const std::string context = solver == NlpSolver::ipopt ? "ipopt" : "nlopt";
    EXPECT_EQ(result.termination, Termination::fallback) << context << ": " << result.status;
    EXPECT_TRUE(result.status.starts_with("fallback: " + context + " returned ")) << result.status;
    EXPECT_TRUE(result.check.passes(problem.with_defaults())) << context;
  }
}

// max_solve_time bounds NlpSolver::automatic's two runs together: once SLSQP has used up the time, no Ipopt run
// is started (before, Ipopt got the whole limit again, so a solve could take twice max_solve_time).
TEST(NlpFaults, SolverAutoStartsNoIpoptRunOnceSlsqpHasUsedUpTheTimeLimit) {
  std::mt19937_64 rng(120310);
  testing::RandomProblemOptions options;
  options.min_joints = options.max_joints = 6;
  options.min_waypoints = options.max_waypoints = 12;  // SLSQP answers in auto in about 3-7 ms, 1 ms is too short
  const Problem problem = testing::random_problem(rng, options);
  const SolveResult ample = solve(problem, "blend-opt");
  ASSERT_EQ(ample.nlp.solver, "nlopt") << "auto must take SLSQP on this problem for the test to mean anything";
  SolveOptions limited;
  limited.max_solve_time = 1e-4;  // [s]; NLopt's run waits at least 1 ms, which leaves nothing for Ipopt
  const SolveResult result = solve(problem, "blend-opt", limited);
  EXPECT_EQ(result.nlp.solver, "nlopt") << result.status;
  if (result.termination == Termination::fallback) {
    EXPECT_TRUE(result.status.starts_with("fallback: nlopt returned ")) << result.status;
  }
  EXPECT_TRUE(result.check.passes(problem.with_defaults()));
}

}  // namespace
}  // namespace toptraj
