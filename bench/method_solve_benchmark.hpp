#pragma once
// The NLP benchmarks' common bodies: whole solve() of one method, with the NLP's figures as counters.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <vector>

#include "arm_walk.hpp"
#include "toptraj/solve.hpp"

namespace toptraj::bench {

/// Times `solve(problem, method, options)`; reports success, NLP iterations, the duration and the warm start's.
inline void time_method_solve(benchmark::State& state, const Problem& problem, const char* method,
                              const SolveOptions& options = {}) {
  SolveResult result;
  for (auto _ : state) {
    result = solve(problem, method, options);
    benchmark::DoNotOptimize(result);
  }
  if (!result.is_usable()) state.SkipWithError(result.status.c_str());
  state.counters["success"] = result.termination == Termination::success ? 1 : 0;
  state.counters["iterations"] = result.nlp.iterations;
  state.counters["duration_s"] = result.trajectory.duration();
  state.counters["warm_start_s"] = result.nlp.warm_start_duration;
}

/// Seeded walks per size (issue 10: the median over seeded random problems): 7 up to 1,000 waypoints, 3 at 10,000.
inline int walk_count(int waypoints) { return waypoints >= 10'000 ? 3 : 7; }

inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2.0;
}

/// The whole method on the seeded walks (seeds 1..walk_count) of `state.range(0)` waypoints; each iteration solves
/// every walk once. Counters: median over the walks of each walk's best time [ms], median iterations, how many
/// walks ended other than `success`, and how many used SLSQP's run (NlpStatistics::solver).
inline void time_method_on_walks(benchmark::State& state, const char* method, const SolveOptions& options = {}) {
  const int waypoints = static_cast<int>(state.range(0));
  std::vector<Problem> problems;
  for (int seed = 1; seed <= walk_count(waypoints); ++seed) problems.push_back(arm_walk(waypoints, seed));
  std::vector<double> best_ms(problems.size(), std::numeric_limits<double>::infinity());
  std::vector<double> iterations(problems.size());
  int not_success = 0, slsqp = 0;
  for (auto _ : state) {
    not_success = 0;
    slsqp = 0;
    for (std::size_t p = 0; p < problems.size(); ++p) {
      const auto started = std::chrono::steady_clock::now();
      const SolveResult result = solve(problems[p], method, options);
      const double elapsed = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
      benchmark::DoNotOptimize(result);
      best_ms[p] = std::min(best_ms[p], elapsed);
      iterations[p] = result.nlp.iterations;
      not_success += result.termination != Termination::success;
      slsqp += result.nlp.solver == "nlopt";
    }
  }
  state.counters["median_ms"] = median(best_ms);
  state.counters["iterations"] = median(iterations);
  state.counters["not_success"] = not_success;
  state.counters["slsqp_runs"] = slsqp;
}

}  // namespace toptraj::bench
