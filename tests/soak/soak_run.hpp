#pragma once
// The soak run: every registered method on every drawn problem, each result checked three ways (the exact
// check again, the sampled check, no exception and no NaN), in parallel, in chunks that can be sharded and
// resumed from a log of finished chunks.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "soak/soak_problems.hpp"
#include "soak/soak_tally.hpp"
#include "toptraj/solve.hpp"

namespace toptraj::soak {

/// What to run.
struct SoakOptions {
  std::uint64_t seed = 1;
  std::int64_t count = 10000;     ///< problems 0 .. count-1
  int nlp_stride = 1;             ///< NLP methods run on one block of problems in nlp_stride only
  std::map<std::string, int> method_strides;  ///< the same for named methods (overrides nlp_stride)
  std::vector<std::string> methods;  ///< empty: every method of available_methods()
  int threads = 1;
  int chunk_size = 1000;          ///< problems per chunk (the unit of sharding, resuming and logging)
  int shard_index = 0, shard_count = 1;  ///< this run takes the chunks c with c % shard_count == shard_index
  std::filesystem::path log;      ///< JSON lines, one per finished chunk; chunks already in it are skipped
  bool progress = false;          ///< a line on stderr per finished chunk
  /// [s] SolveOptions::max_solve_time of every solve (the NLP methods' wall-clock budget). A larger one than
  /// solve()'s default keeps a loaded machine from turning slow solves into fallbacks; it is part of the log's
  /// key only when it differs from the default, so that older logs still resume.
  double max_solve_time = SolveOptions{}.max_solve_time;
};

/// Whether problem `index` is in the subset of a method run on one block of problems in `stride`: blocks of
/// one problem per kind, so that every subset holds every kind.
bool in_stride(std::int64_t index, int stride);

/// Whether `method` runs an NLP (probed once: it reports NLP iterations on a square corner).
bool uses_nlp(const std::string& method);

/// The methods of `options` (all registered ones when empty).
std::vector<std::string> soak_methods(const SoakOptions& options);

/// One method on one problem (solved with `solve_options`), checked three ways, added to `tally`. Returns the
/// result, or nothing when solve() threw (a violation).
std::optional<SolveResult> soak_one(const SoakProblem& drawn, std::int64_t index, const std::string& method,
                                    Tally& tally, const SolveOptions& solve_options = {});

/// Runs the soak; returns the tally of every chunk this run's shard holds (from the log and newly run).
Tally run_soak(const SoakOptions& options);

/// The union of the chunk tallies in `logs` (a chunk found twice counts once).
Tally read_soak_logs(const std::vector<std::filesystem::path>& logs);

}  // namespace toptraj::soak
