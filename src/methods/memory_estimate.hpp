#pragma once
// Private: how much memory a method needs for a problem of a given size, and how much the process may use,
// so that solve() refuses a problem too large for the machine with a message instead of being killed by the
// system (docs/problem-format.md, "Size and memory").

#include <cstddef>
#include <string>
#include <string_view>

namespace toptraj::detail {

/// Upper bound [bytes] on the peak memory `method` needs for `waypoint_count` waypoints of `joint_count` joints:
/// a fixed part plus parts per waypoint and per waypoint and joint, from measured peak resident sizes with a
/// margin (the figures and how they were measured: docs/problem-format.md). An unknown name gets the largest
/// method's figures.
double estimated_memory_bytes(std::string_view method, int joint_count, int waypoint_count);

/// Whether `method` has figures of its own (every registered method must).
bool has_memory_figures(std::string_view method);

/// The memory [bytes] this process may still take: the smaller of MemAvailable in /proc/meminfo and the room
/// left under the address-space limit (RLIMIT_AS), the same under a cgroup memory limit; infinity when none
/// of these can be read.
double available_memory_bytes();

/// Empty when the estimate fits within `limit_bytes` (0: available_memory_bytes(), read only for estimates
/// above 256 MB, which are never refused otherwise), else the reason, naming the size, the estimate and the limit.
std::string memory_refusal(std::string_view method, int joint_count, int waypoint_count, std::size_t limit_bytes);

}  // namespace toptraj::detail
