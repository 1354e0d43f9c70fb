// spline-opt at scale: 7 joints, 10 / 100 / 1,000 waypoints, with and without the Panda's jerk limit (7,500 rad/s^3).
// Targets (issue 9): 10 waypoints <= 5 ms, 1,000 waypoints <= 1 s, cost linear in the waypoints; issue 10: 2 / 40 /
// 150 ms at 10 / 100 / 1,000 waypoints, median over seeded walks.

#include <benchmark/benchmark.h>

#include "arm_walk.hpp"
#include "method_solve_benchmark.hpp"
#include "toptraj/solve.hpp"

namespace {

using namespace toptraj;
using bench::time_method_solve;
using bench::arm_walk;

// The whole method: warm starts (cubic-spline and trapezoid-stop durations, scaled and checked), NLP, exact
// re-solve and exact check. range(1) = 1 adds the jerk limit.
void BM_SplineOptSolve(benchmark::State& state) {
  Problem problem = arm_walk(static_cast<int>(state.range(0)));
  if (state.range(1) == 1) problem.limits.jerk = Eigen::VectorXd::Constant(problem.joint_count(), 7500.0);
  time_method_solve(state, problem, "spline-opt");
}

BENCHMARK(BM_SplineOptSolve)
    ->ArgsProduct({{10, 100, 1000}, {0, 1}})
    ->ArgNames({"waypoints", "jerk"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The whole method on the seeded walks (bench::time_method_on_walks: seeds 1-7, the median of each walk's best), as
// issue 10's targets are stated; without jerk.
void BM_SplineOptWalks(benchmark::State& state) { bench::time_method_on_walks(state, "spline-opt"); }

BENCHMARK(BM_SplineOptWalks)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_SplineOptWalks)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The reference in the same run (the machine is shared): cubic-spline, spline-opt's first warm start, whole solve().
void BM_CubicSplineSolve(benchmark::State& state) {
  const Problem problem = arm_walk(static_cast<int>(state.range(0)));
  SolveResult result;
  for (auto _ : state) {
    result = solve(problem, "cubic-spline");
    benchmark::DoNotOptimize(result);
  }
  if (!result.is_usable()) state.SkipWithError(result.status.c_str());
}

BENCHMARK(BM_CubicSplineSolve)->Arg(10)->Arg(100)->Arg(1000)->ArgName("waypoints")->Unit(benchmark::kMillisecond);

}  // namespace
