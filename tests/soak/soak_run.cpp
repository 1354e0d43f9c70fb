#include "soak/soak_run.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <thread>
#include <time.h>

#include "soak/sampled_check.hpp"
#include "toptraj/solve.hpp"
#include "toptraj/trajectory_check.hpp"

namespace toptraj::soak {
namespace {

/// [s] CPU time of the calling thread: a chunk's cost, whatever share of a core a loaded machine gives it
/// (at nice 19 beside builds the soak got 2 % of one, so its wall clock says little about its work).
double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

bool all_finite(const TrajectoryCheck& check, bool has_jerk) {
  const double figures[] = {check.max_velocity_ratio,  check.max_acceleration_ratio, check.max_position_jump,
                            check.max_velocity_jump,   check.max_acceleration_jump,  check.start_position_error,
                            check.start_velocity_error, check.end_position_error,    check.end_velocity_error,
                            check.max_deviation};
  for (double figure : figures)
    if (!std::isfinite(figure)) return false;
  return !has_jerk || std::isfinite(check.max_jerk_ratio);
}

/// Why a usable result is not valid (empty when it is): NaN anywhere, the exact check run again on the
/// problem solve() prepared, and the sampled check on the problem as given.
std::string violation_of(const SolveResult& result, const Problem& problem) {
  if (!std::isfinite(result.trajectory.duration()) || !all_finite(result.check, problem.limits.has_jerk())) return "NaN or infinity in the result";
  Problem prepared = problem.with_defaults();
  merge_repeated_waypoints(prepared);
  if (std::string failure = check_trajectory(result.trajectory, prepared).first_failure(prepared); !failure.empty())
    return "exact check: " + failure;
  if (std::string failure = sampled_check_failure(result.trajectory, problem); !failure.empty()) return "sampled check: " + failure;
  return {};
}

nlohmann::json chunk_key(const SoakOptions& options, const std::vector<std::string>& methods, const std::vector<int>& strides) {
  nlohmann::json key = {{"seed", options.seed}, {"chunk_size", options.chunk_size}, {"methods", methods}, {"strides", strides}};
  if (options.max_solve_time != SolveOptions{}.max_solve_time) key["max_solve_time"] = options.max_solve_time;
  return key;
}

/// The chunk tallies of a log whose key matches (others and torn last lines are ignored).
std::map<std::int64_t, Tally> read_log(const std::filesystem::path& path, const nlohmann::json& key) {
  std::map<std::int64_t, Tally> chunks;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json entry = nlohmann::json::parse(line, nullptr, false);
    if (entry.is_discarded() || !entry.contains("chunk")) continue;
    if (entry.at("key") != key) continue;
    chunks.emplace(entry.at("chunk").get<std::int64_t>(), tally_from_json(entry.at("tally")));
  }
  return chunks;
}

}  // namespace

bool in_stride(std::int64_t index, int stride) {
  return (index / static_cast<std::int64_t>(all_problem_kinds().size())) % stride == 0;
}

bool uses_nlp(const std::string& method) {
  Problem corner;
  corner.name = "probe";
  corner.waypoints.resize(2, 3);
  corner.waypoints << 0, 1, 1, 0, 0, 1;
  corner.limits.velocity = Eigen::Vector2d(1.0, 1.0);
  corner.limits.acceleration = Eigen::Vector2d(1.0, 1.0);
  corner.tolerance = 0.05;
  const SolveResult result = solve(corner, method);
  return result.nlp.iterations > 0 || result.nlp.warm_iterations >= 0 || result.nlp.cold_iterations >= 0;
}

std::vector<std::string> soak_methods(const SoakOptions& options) {
  if (!options.methods.empty()) return options.methods;
  std::vector<std::string> methods;
  for (const MethodInfo& info : available_methods()) methods.emplace_back(info.name);
  return methods;
}

std::optional<SolveResult> soak_one(const SoakProblem& drawn, std::int64_t index, const std::string& method,
                                    Tally& tally, const SolveOptions& solve_options) {
  const std::string kind(kind_name(drawn.kind));
  OutcomeCounts& counts = tally.counts[method][kind];
  ++counts.problems;
  auto notable = [&](const char* outcome, const std::string& status) { tally.note({method, kind, outcome, status, index}); };
  SolveResult result;
  try {
    result = solve(drawn.problem, method, solve_options);
  } catch (const std::exception& error) {
    ++counts.violations;
    notable("violation", std::string("solve() threw: ") + error.what());
    return std::nullopt;
  } catch (...) {
    ++counts.violations;
    notable("violation", "solve() threw a non-standard exception");
    return std::nullopt;
  }
  counts.solve_seconds += 1e-3 * result.solve_time_ms;
  if (!result.is_usable()) {
    ++counts.failures[status_group(result.status)];
    notable("failure", result.status);
    return result;
  }
  if (std::string violation = violation_of(result, drawn.problem); !violation.empty()) {
    ++counts.violations;
    notable("violation", violation + " (status " + result.status + ")");
    return result;
  }
  if (result.termination == Termination::success) {
    ++counts.successes;
  } else {
    ++counts.fallbacks[status_group(result.status)];
    notable("fallback", result.status);
  }
  return result;
}

Tally run_soak(const SoakOptions& options) {
  const std::vector<std::string> methods = soak_methods(options);
  std::vector<int> strides;
  for (const std::string& method : methods) {
    const auto given = options.method_strides.find(method);
    strides.push_back(given != options.method_strides.end() ? given->second
                      : options.nlp_stride > 1 && uses_nlp(method) ? options.nlp_stride : 1);
  }
  const nlohmann::json key = chunk_key(options, methods, strides);
  SolveOptions solve_options;
  solve_options.max_solve_time = options.max_solve_time;

  Tally total;
  std::map<std::int64_t, Tally> done = options.log.empty() ? std::map<std::int64_t, Tally>{} : read_log(options.log, key);
  std::vector<std::int64_t> todo;
  const std::int64_t chunks = (options.count + options.chunk_size - 1) / options.chunk_size;
  for (std::int64_t chunk = 0; chunk < chunks; ++chunk) {
    if (chunk % options.shard_count != options.shard_index) continue;
    if (auto found = done.find(chunk); found != done.end()) total.add(found->second);
    else todo.push_back(chunk);
  }

  std::ofstream log;
  if (!options.log.empty()) log.open(options.log, std::ios::app);
  std::mutex merge;
  std::atomic<std::size_t> next{0};
  const auto started = std::chrono::steady_clock::now();
  auto work = [&] {
    for (std::size_t taken; (taken = next++) < todo.size();) {
      const std::int64_t chunk = todo[taken];
      Tally tally;
      const double cpu_started = thread_cpu_seconds();
      const std::int64_t end = std::min(options.count, (chunk + 1) * options.chunk_size);
      for (std::int64_t index = chunk * options.chunk_size; index < end; ++index) {
        const SoakProblem drawn = draw_soak_problem(options.seed, index);
        for (std::size_t m = 0; m < methods.size(); ++m)
          if (in_stride(index, strides[m])) soak_one(drawn, index, methods[m], tally, solve_options);
      }
      const double cpu_seconds = thread_cpu_seconds() - cpu_started;
      const std::lock_guard lock(merge);
      total.add(tally);
      if (log.is_open()) {
        log << nlohmann::json{{"key", key}, {"chunk", chunk}, {"tally", to_json(tally)}, {"cpu_seconds", cpu_seconds}}.dump() << "\n";
        log.flush();
      }
      if (options.progress)
        std::cerr << "chunk " << chunk << " done (" << taken + 1 << "/" << todo.size() << ", "
                  << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() << " s; this chunk "
                  << cpu_seconds << " CPU s), violations so far "
                  << total.violations() << "\n";
    }
  };
  std::vector<std::thread> workers;
  for (int t = 1; t < std::max(1, options.threads); ++t) workers.emplace_back(work);
  work();
  for (std::thread& worker : workers) worker.join();
  return total;
}

Tally read_soak_logs(const std::vector<std::filesystem::path>& logs) {
  std::map<std::string, Tally> chunks;  // by key and chunk number
  for (const auto& path : logs) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json entry = nlohmann::json::parse(line, nullptr, false);
      if (entry.is_discarded() || !entry.contains("chunk")) continue;
      chunks.emplace(entry.at("key").dump() + "#" + std::to_string(entry.at("chunk").get<std::int64_t>()),
                     tally_from_json(entry.at("tally")));
    }
  }
  Tally total;
  for (const auto& [id, tally] : chunks) total.add(tally);
  return total;
}

}  // namespace toptraj::soak
