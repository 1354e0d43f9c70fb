// blend-opt at scale: 7 joints, 10 to 10,000 waypoints, warm-started.
// Targets (issue 10, docs/performance.md): whole solve(), median over seeded walks: 10 waypoints <= 2 ms,
// 100 <= 40 ms, 1,000 <= 150 ms, 10,000 <= 2 s.

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "arm_walk.hpp"
#include "method_solve_benchmark.hpp"
#include "nlp/blend_nlp.hpp"
#include "nlp/ipopt/ipopt_backend.hpp"
#include "nlp/nlopt/nlopt_backend.hpp"
#include "toptraj/parabolic_blend.hpp"
#include "toptraj/solve.hpp"

namespace {

using namespace toptraj;
using bench::time_method_solve;
using bench::arm_walk;

// The whole method (warm start, NLP, repair, build, exact check) on the seeded walks (bench::time_method_on_walks).
void BM_BlendOptWalks(benchmark::State& state, NlpSolver solver) {
  SolveOptions options;
  options.nlp_solver = solver;
  bench::time_method_on_walks(state, "blend-opt", options);
}

// The whole method on the single walk of each size (seed 0).
void BM_BlendOptSolve(benchmark::State& state, NlpSolver solver) {
  const Problem problem = arm_walk(static_cast<int>(state.range(0)));
  SolveOptions options;
  options.nlp_solver = solver;
  time_method_solve(state, problem, "blend-opt", options);
}

// The NLP alone from the given closed-form plan.
void BM_BlendOptIpoptOnly(benchmark::State& state, SegmentSpeeds start_plan) {
  const Problem problem = arm_walk(static_cast<int>(state.range(0)));
  const BlendedPlan warm = parabolic_blend_plan(problem, start_plan);
  const BlendNlp nlp(problem, warm);
  const std::vector<double> start = nlp.variables_from_plan(warm);
  NlpRunOptions options;
  options.warm_start = true;
  options.near_optimal_start = start_plan == SegmentSpeeds::forward_backward;
  NlpRun run;
  for (auto _ : state) {
    run = detail::ipopt_backend().solve(nlp, start, options);
    benchmark::DoNotOptimize(run);
  }
  state.counters["iterations"] = run.iterations;
  state.counters["variables"] = nlp.variable_count();
  state.counters["constraints"] = nlp.constraint_count();
}

// The forward-backward plan alone (the warm start of the walks).
void BM_ForwardBackwardPlan(benchmark::State& state) {
  const Problem problem = arm_walk(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(parabolic_blend_plan(problem, SegmentSpeeds::forward_backward));
}

BENCHMARK_CAPTURE(BM_BlendOptWalks, auto, NlpSolver::automatic)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_BlendOptWalks, ipopt, NlpSolver::ipopt)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_BlendOptWalks, nlopt, NlpSolver::nlopt)->Arg(10)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK_CAPTURE(BM_BlendOptSolve, ipopt, NlpSolver::ipopt)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_BlendOptSolve, nlopt, NlpSolver::nlopt)->Arg(10)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_BlendOptIpoptOnly, ramped, SegmentSpeeds::ramped)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_BlendOptIpoptOnly, forward_backward, SegmentSpeeds::forward_backward)
    ->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ForwardBackwardPlan)->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
