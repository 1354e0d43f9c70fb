#include "methods/memory_estimate.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "model/number_format.hpp"

namespace toptraj::detail {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kMegabyte = 1024.0 * 1024.0;

// Peak memory of one solve, bytes = fixed + N (per_waypoint + J per_joint_waypoint + J^2 per_joint_pair_waypoint) for
// N waypoints of J joints: peak resident sizes of `toptraj solve` (which holds the problem file's JSON as well),
// measured on random walks of 10^5 waypoints x 7 joints and 2,000 x 100 (50 x 100 for the fixed part), solved for
// the per-size figures, doubled as the margin and rounded up (docs/problem-format.md, "Size and memory"). The
// trajectory and the closed forms grow with N J; the NLP methods that couple the joints of a waypoint (dense
// J x J blocks in their derivatives and Ipopt's factorization) with N J^2.
struct MemoryModel {
  std::string_view method;
  double per_waypoint;             // [bytes]
  double per_joint_waypoint;       // [bytes]
  double per_joint_pair_waypoint;  // [bytes]
};
constexpr double kFixedBytes = 64.0 * kMegabyte;  // the program and its libraries: 8.5 MB measured
// Under the automatic limit an estimate up to this is never refused, without reading the system's figures:
// reading them (four files: 57 us measured) costs more than solving a small problem with a closed-form method
// (blend on problems/seed's first problem: 38 us).
constexpr double kAlwaysAvailableBytes = 256.0 * kMegabyte;
constexpr std::array kModels = {
    MemoryModel{"trapezoid-stop", 350.0, 220.0, 0.0},
    MemoryModel{"cubic-stop", 250.0, 120.0, 0.0},
    MemoryModel{"quintic-stop", 250.0, 120.0, 0.0},
    MemoryModel{"cubic-spline", 150.0, 500.0, 0.0},
    MemoryModel{"blend-fixed", 1800.0, 480.0, 0.0},
    MemoryModel{"blend", 550.0, 300.0, 0.0},
    MemoryModel{"blend-opt", 20000.0, 900.0, 0.0},
    MemoryModel{"trapezoid-opt", 150000.0, 900.0, 600.0},
    MemoryModel{"spline-opt", 110000.0, 900.0, 200.0},
};

// The first number of the line of `path` that starts with `key`, times `unit`; NaN when there is none.
double number_after(const char* path, std::string_view key, double unit) {
  std::ifstream file(path);
  std::string line;
  while (std::getline(file, line))
    if (line.compare(0, key.size(), key) == 0) {
      std::istringstream rest(line.substr(key.size()));
      double value = 0.0;
      if (rest >> value) return value * unit;
    }
  return std::nan("");
}

// The room [bytes] under a cgroup's memory limit, the limit file holding a number (or "max") and the usage file
// the bytes in use; infinity when there is no limit to read.
double cgroup_room(const char* limit_path, const char* usage_path) {
  std::ifstream limit_file(limit_path), usage_file(usage_path);
  double limit = 0.0, usage = 0.0;
  if (!(limit_file >> limit) || !(usage_file >> usage)) return kInfinity;
  return std::max(0.0, limit - usage);
}

}  // namespace

double estimated_memory_bytes(std::string_view method, int joint_count, int waypoint_count) {
  const auto* found = std::find_if(kModels.begin(), kModels.end(), [&](const MemoryModel& model) { return model.method == method; });
  MemoryModel model = kModels.front();
  if (found != kModels.end()) model = *found;
  else
    for (const MemoryModel& candidate : kModels)
      if (candidate.per_joint_pair_waypoint > model.per_joint_pair_waypoint) model = candidate;
  const double waypoints = waypoint_count, joints = joint_count;
  return kFixedBytes +
         waypoints * (model.per_waypoint + joints * model.per_joint_waypoint + joints * joints * model.per_joint_pair_waypoint);
}

bool has_memory_figures(std::string_view method) {
  return std::any_of(kModels.begin(), kModels.end(), [&](const MemoryModel& model) { return model.method == method; });
}

double available_memory_bytes() {
  double available = number_after("/proc/meminfo", "MemAvailable:", 1024.0);
  if (std::isnan(available)) available = kInfinity;
  if (rlimit limit{}; getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const double mapped = number_after("/proc/self/statm", "", static_cast<double>(sysconf(_SC_PAGESIZE)));
    available = std::min(available, std::max(0.0, static_cast<double>(limit.rlim_cur) - (std::isnan(mapped) ? 0.0 : mapped)));
  }
  available = std::min(available, cgroup_room("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"));
  available = std::min(available, cgroup_room("/sys/fs/cgroup/memory/memory.limit_in_bytes",
                                              "/sys/fs/cgroup/memory/memory.usage_in_bytes"));
  return available;
}

std::string memory_refusal(std::string_view method, int joint_count, int waypoint_count, std::size_t limit_bytes) {
  const double needed = estimated_memory_bytes(method, joint_count, waypoint_count);
  const bool automatic = limit_bytes == 0;
  if (automatic && needed <= kAlwaysAvailableBytes) return {};
  const double limit = automatic ? available_memory_bytes() : static_cast<double>(limit_bytes);
  if (needed <= limit) return {};
  return "problem too large: " + std::to_string(waypoint_count) + " waypoints x " + std::to_string(joint_count) +
         " joints needs about " + format_number(std::ceil(needed / kMegabyte)) + " MB for " + std::string(method) +
         " (estimate, docs/problem-format.md), more than the " + format_number(std::floor(limit / kMegabyte)) + " MB " +
         (automatic ? "available to the process" : "allowed by SolveOptions::memory_limit_bytes");
}

}  // namespace toptraj::detail
