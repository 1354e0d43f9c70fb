// Resource limits (issue 12): a problem too large for the memory it may use is refused by solve() with a message
// naming its size, before anything is allocated for it; the estimate behind the refusal is an upper bound on what
// the command measurably takes (docs/problem-format.md, "Size and memory").

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "methods/memory_estimate.hpp"
#include "test_support.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/result_json.hpp"
#include "toptraj/solve.hpp"

extern char** environ;

namespace toptraj {
namespace {

namespace fs = std::filesystem;
using testing::long_tests;

// A seeded random walk of `waypoints` waypoints of `joints` joints, steps up to 0.3 rad per joint.
Problem random_walk(int joints, int waypoints, double tolerance = 0.01) {
  std::mt19937_64 rng(static_cast<unsigned>(joints * 1000003 + waypoints));
  std::uniform_real_distribution<double> step(-0.3, 0.3);
  Problem problem;
  problem.name = "walk";
  problem.waypoints = Eigen::MatrixXd::Zero(joints, waypoints);
  for (int i = 1; i < waypoints; ++i)
    for (int j = 0; j < joints; ++j) problem.waypoints(j, i) = problem.waypoints(j, i - 1) + step(rng);
  problem.limits.velocity = Eigen::VectorXd::Constant(joints, 2.0);
  problem.limits.acceleration = Eigen::VectorXd::Constant(joints, 5.0);
  problem.tolerance = tolerance;
  return problem;
}

TEST(MemoryLimit, MillionWaypointsBeyondTheLimitAreRefusedNamingTheSize) {
  const Problem problem = random_walk(7, 1'000'000);
  SolveOptions options;
  options.memory_limit_bytes = 100u << 20;  // 100 MB: far below any method's estimate for 10^6 waypoints
  for (const MethodInfo& method : available_methods()) {
    SCOPED_TRACE(method.name);
    const SolveResult result = solve(problem, method.name, options);
    EXPECT_EQ(result.termination, Termination::failure);
    EXPECT_EQ(result.trajectory.piece_count(), 0);
    EXPECT_NE(result.status.find("problem too large: 1000000 waypoints x 7 joints needs about "), std::string::npos) << result.status;
    EXPECT_NE(result.status.find(" MB for " + std::string(method.name)), std::string::npos) << result.status;
    EXPECT_NE(result.status.find("more than the 100 MB allowed by SolveOptions::memory_limit_bytes"), std::string::npos)
        << result.status;
  }
}

// Without a limit of its own, solve() compares with the memory available to the process: 10^6 waypoints of 7
// joints for trapezoid-opt (an estimate above 170 GB) is refused on any machine that runs this suite.
TEST(MemoryLimit, WithoutALimitTheMemoryAvailableToTheProcessIsTheLimit) {
  const Problem problem = random_walk(7, 1'000'000);
  const double needed = detail::estimated_memory_bytes("trapezoid-opt", 7, 1'000'000);
  ASSERT_LT(detail::available_memory_bytes(), needed) << "this machine has more memory than the case assumes";
  const SolveResult result = solve(problem, "trapezoid-opt");
  EXPECT_EQ(result.termination, Termination::failure);
  EXPECT_NE(result.status.find("problem too large: 1000000 waypoints x 7 joints needs about "), std::string::npos) << result.status;
  EXPECT_NE(result.status.find(" MB available to the process"), std::string::npos) << result.status;
  // Small problems are never refused under the automatic limit (memory_estimate.hpp: no system figures read).
  EXPECT_TRUE(detail::memory_refusal("trapezoid-opt", 7, 100, 0).empty());
}

TEST(MemoryLimit, HundredJointsBeyondTheLimitAreRefusedAndWithinItSolve) {
  const Problem problem = random_walk(100, 10);
  for (const MethodInfo& method : available_methods()) {
    SCOPED_TRACE(method.name);
    const double needed = detail::estimated_memory_bytes(method.name, 100, 10);
    SolveOptions tight;
    tight.memory_limit_bytes = static_cast<std::size_t>(needed) - 1;
    const SolveResult refused = solve(problem, method.name, tight);
    EXPECT_EQ(refused.termination, Termination::failure);
    EXPECT_NE(refused.status.find("problem too large: 10 waypoints x 100 joints"), std::string::npos) << refused.status;
    SolveOptions enough;
    enough.memory_limit_bytes = static_cast<std::size_t>(needed) + 1;
    enough.max_solve_time = 5.0;
    const SolveResult solved = solve(problem, method.name, enough);
    EXPECT_TRUE(solved.is_usable()) << solved.status;
  }
}

TEST(MemoryLimit, EstimateGrowsWithSizeAndEveryMethodHasItsOwnFigures) {
  for (const MethodInfo& method : available_methods()) {
    SCOPED_TRACE(method.name);
    EXPECT_TRUE(detail::has_memory_figures(method.name));
    const double small = detail::estimated_memory_bytes(method.name, 2, 10);
    EXPECT_LT(small, detail::estimated_memory_bytes(method.name, 7, 10));
    EXPECT_LT(small, detail::estimated_memory_bytes(method.name, 2, 1000));
  }
  EXPECT_FALSE(detail::has_memory_figures("no-such-method"));
  EXPECT_GT(detail::available_memory_bytes(), 0.0);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// Under a sanitizer the resident size also holds the sanitizer's shadow memory and quarantine, which the estimate
// does not describe: there the peak is the heap's (what the program asked for), counted through the sanitizer's
// allocation hooks while this process does what `toptraj solve` does (load the file, solve, write the JSON line).
extern "C" {
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                              void (*free_hook)(const volatile void*));
std::size_t __sanitizer_get_allocated_size(const volatile void* pointer);
std::size_t __sanitizer_get_current_allocated_bytes();
}

std::atomic<bool> counting{false};
std::atomic<std::int64_t> heap_bytes{0}, heap_peak{0};  // since counting began

void count_malloc(const volatile void*, std::size_t size) {
  if (!counting) return;
  const std::int64_t now = heap_bytes += static_cast<std::int64_t>(size);
  for (std::int64_t peak = heap_peak; now > peak && !heap_peak.compare_exchange_weak(peak, now);) {
  }
}

void count_free(const volatile void* pointer) {
  if (counting) heap_bytes -= static_cast<std::int64_t>(__sanitizer_get_allocated_size(pointer));
}

double command_peak_bytes(const fs::path& file, const std::string& method) {
  static const bool hooked = __sanitizer_install_malloc_and_free_hooks(count_malloc, count_free) != 0;
  if (!hooked) return std::nan("");
  const double before = static_cast<double>(__sanitizer_get_current_allocated_bytes());
  heap_bytes = 0;
  heap_peak = 0;
  counting = true;
  {
    const ProblemFile loaded = load_problem_file(file);
    SolveOptions options;
    options.max_solve_time = 20.0;
    const std::string line = result_to_json(loaded.problem, solve(loaded.problem, method, options));
  }
  counting = false;
  // Everything is freed again: a count that stays near its peak would mean the frees were not seen.
  if (heap_bytes > heap_peak / 2) return std::nan("");
  return before + static_cast<double>(heap_peak);
}
#else
// Peak resident size [bytes] of `toptraj solve FILE --method NAME` in a process of its own.
double command_peak_bytes(const fs::path& file, const std::string& method) {
  std::vector<std::string> arguments = {TOPTRAJ_CLI_PATH, "solve", file.string(), "--method", method, "--max-time", "20"};
  std::vector<char*> argv;
  for (std::string& argument : arguments) argv.push_back(argument.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t child = 0;
  const int spawned = posix_spawn(&child, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return std::nan("");
  int status = 0;
  rusage usage{};
  if (wait4(child, &status, 0, &usage) != child || !WIFEXITED(status) || WEXITSTATUS(status) > 1) return std::nan("");
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}
#endif

TEST(MemoryLimit, EstimateBoundsTheMeasuredPeakOfTheCommand) {
  // The default suite measures the closed-form methods on 10^4 waypoints; the long run every method on 10^5.
  const int waypoints = long_tests() ? 100'000 : 10'000;
  const fs::path file = fs::temp_directory_path() / ("toptraj-memory-" + std::to_string(::getpid()) + ".json");
  save_problem_file(random_walk(7, waypoints), file);
  for (const MethodInfo& method : available_methods()) {
    const std::string name(method.name);
    if (!long_tests() && name.ends_with("-opt")) continue;
    SCOPED_TRACE(name);
    const double peak = command_peak_bytes(file, name);
    ASSERT_TRUE(std::isfinite(peak)) << "the command did not run, or its peak could not be measured";
    EXPECT_LE(peak, detail::estimated_memory_bytes(name, 7, waypoints)) << "measured peak " << peak / 1048576.0 << " MB";
  }
  fs::remove(file);
}

}  // namespace
}  // namespace toptraj
