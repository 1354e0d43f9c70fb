// trapezoid-opt at scale: 7 joints, 10 / 100 / 1,000 waypoints of the arm walk, passed exactly (tolerance 0), and the
// seeded walks of 10 to 10,000 waypoints. Targets (issue 8): 10 waypoints <= 5 ms, 1,000 waypoints <= 1 s, cost
// linear in the waypoints; issue 10 (blend-opt's, median over seeded walks): 2 / 40 / 150 ms, 2 s at 10,000.

#include <benchmark/benchmark.h>

#include "arm_walk.hpp"
#include "method_solve_benchmark.hpp"
#include "laws/waypoint_velocity_timing.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/trapezoid_nlp.hpp"
#include "toptraj/solve.hpp"

namespace {

using namespace toptraj;
using bench::time_method_solve;

Problem exact_arm_walk(int waypoint_count) {
  Problem problem = bench::arm_walk(waypoint_count);
  problem.tolerance = 0.0;
  return problem;
}

// The whole method: warm starts (stop timing, spline velocities; checked), NLP, re-timing, build and exact check.
void BM_TrapezoidOptSolve(benchmark::State& state, NlpSolver solver) {
  const Problem problem = exact_arm_walk(static_cast<int>(state.range(0)));
  SolveOptions options;
  options.nlp_solver = solver;
  time_method_solve(state, problem, "trapezoid-opt", options);
}

// The whole method on the seeded walks (bench::time_method_on_walks; the walks' tolerance is not used by
// trapezoid-opt: it has no near-repeated waypoints to cover).
void BM_TrapezoidOptWalks(benchmark::State& state) { bench::time_method_on_walks(state, "trapezoid-opt"); }

// trapezoid-stop on the same problem, for the ratio.
void BM_TrapezoidStopSolve(benchmark::State& state) {
  const Problem problem = exact_arm_walk(static_cast<int>(state.range(0)));
  SolveResult result;
  for (auto _ : state) {
    result = solve(problem, "trapezoid-stop");
    benchmark::DoNotOptimize(result);
  }
  state.counters["duration_s"] = result.trajectory.duration();
}

// The NLP alone from the stop timing.
void BM_TrapezoidOptIpoptOnly(benchmark::State& state) {
  const Problem problem = exact_arm_walk(static_cast<int>(state.range(0)));
  const Eigen::MatrixXd stop = stop_waypoint_velocities(problem);
  const TrapezoidNlp nlp(problem);
  const std::vector<double> start = nlp.variables_from_timing(stop, time_waypoint_velocities(problem, stop));
  NlpRunOptions options;
  options.warm_start = true;
  NlpRun run;
  for (auto _ : state) {
    run = detail::ipopt_backend().solve(nlp, start, options);
    benchmark::DoNotOptimize(run);
  }
  state.counters["iterations"] = run.iterations;
  state.counters["variables"] = nlp.variable_count();
  state.counters["constraints"] = nlp.constraint_count();
}

BENCHMARK(BM_TrapezoidOptWalks)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_TrapezoidOptSolve, ipopt, NlpSolver::ipopt)
    ->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_TrapezoidOptSolve, nlopt, NlpSolver::nlopt)->Arg(10)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrapezoidStopSolve)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TrapezoidOptIpoptOnly)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
