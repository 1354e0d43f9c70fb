#pragma once
// Shared helpers for the tests: problem builders, seeded random problems, named tolerances.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "toptraj/problem.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/trajectory.hpp"

namespace toptraj::testing {

/// Allowed rounding on a limit ratio (the exact check's own allowance).
inline constexpr double kLimitRatioSlack = 1e-9;
/// Allowed rounding on positions and times in known-solution tests.
inline constexpr double kExact = 1e-12;

/// The solve fuzzer's input of session 15 (fuzz/regressions/solve/finding-trapezoid-stop-dropped-ramps-on-1.7e10-s-
/// segment): 1.5e-5-s ramps to joint 2's 1.5e-5 rad/s limit on segments of 1.7e10 s, with ramps of 5.8e-11 s and
/// 1.7e-49 s on the other joints.
inline Problem fuzz_problem_with_short_ramps_on_very_long_segments() {
  Problem problem;
  problem.name = "fuzz-finding-dropped-ramps";
  problem.waypoints.resize(3, 4);
  problem.waypoints << 0.0, 1.0, 1.00000000001, 2.000001907348633,  //
      0.0, 1.0, 2.938735888003363e-39, 0.0,                         //
      0.0, 1.0, -262144.0, 3.051757823158141e-05;
  problem.limits.velocity = Eigen::Vector3d(1.0, 1.0, 1.52587890625e-05);
  problem.limits.acceleration = Eigen::Vector3d(1.0000000000142675, 1.0, 1.0);
  problem.tolerance = 0.001;
  return problem;
}

/// A rest-to-rest problem from waypoints given as rows (one row per waypoint).
inline Problem make_problem(const std::vector<std::vector<double>>& waypoint_rows, const std::vector<double>& velocity_limits,
                            const std::vector<double>& acceleration_limits, double tolerance = 0.0) {
  Problem problem;
  problem.name = "test";
  const int joints = static_cast<int>(velocity_limits.size());
  problem.waypoints.resize(joints, static_cast<Eigen::Index>(waypoint_rows.size()));
  for (std::size_t i = 0; i < waypoint_rows.size(); ++i)
    for (int j = 0; j < joints; ++j) problem.waypoints(j, static_cast<Eigen::Index>(i)) = waypoint_rows[i][j];
  problem.limits.velocity = Eigen::Map<const Eigen::VectorXd>(velocity_limits.data(), joints);
  problem.limits.acceleration = Eigen::Map<const Eigen::VectorXd>(acceleration_limits.data(), joints);
  problem.tolerance = tolerance;
  return problem.with_defaults();
}

/// Largest acceleration step [rad/s^2] at an interior breakpoint, from the pieces' coefficients (the exact check's
/// max_acceleration_jump also counts the steps from and to zero acceleration at the ends).
inline double largest_breakpoint_acceleration_step(const Trajectory& trajectory) {
  double largest = 0.0;
  for (int piece = 0; piece + 1 < trajectory.piece_count(); ++piece) {
    const PieceCoefficients& coefficients = trajectory.piece_coefficients(piece);
    const double tau = trajectory.piece_duration(piece);
    Eigen::VectorXd before = Eigen::VectorXd::Zero(trajectory.joint_count());
    for (int k = kMaxPieceDegree; k >= 2; --k) before = before * tau + k * (k - 1) * coefficients.col(k);
    const Eigen::VectorXd after = 2.0 * trajectory.piece_coefficients(piece + 1).col(2);
    largest = std::max(largest, (before - after).cwiseAbs().maxCoeff());
  }
  return largest;
}

/// Options of random_problem().
struct RandomProblemOptions {
  int min_joints = 1, max_joints = 7;
  int min_waypoints = 2, max_waypoints = 12;
  double max_tolerance = 0.3;            ///< [rad] tolerance drawn from [0, this], 0 one time in four
  double boundary_velocity_share = 0.0;  ///< probability of nonzero start/end velocities
  double collinear_share = 0.0;   ///< probability per waypoint (from the third) of lying on the previous segment's
                                  ///< line: w_(i-1) + t (w_(i-1) - w_(i-2)), t in [-1, 2]; t < 0 turns back
  double durations_share = 0.0;   ///< probability of given segment durations, each in [0.05, 3] s
  double jerk_share = 0.0;        ///< probability of a jerk limit, per joint in [1, 100] rad/s^3
};

/// A seeded random problem: waypoints in [-3, 3], limits spanning two decades.
inline Problem random_problem(std::mt19937_64& rng, const RandomProblemOptions& options = {}) {
  std::uniform_int_distribution<int> joint_count(options.min_joints, options.max_joints);
  std::uniform_int_distribution<int> waypoint_count(options.min_waypoints, options.max_waypoints);
  std::uniform_real_distribution<double> coordinate(-3.0, 3.0), unit(0.0, 1.0);
  const int joints = joint_count(rng);
  const int waypoints = waypoint_count(rng);
  Problem problem;
  problem.name = "random";
  problem.waypoints.resize(joints, waypoints);
  for (int i = 0; i < waypoints; ++i)
    for (int j = 0; j < joints; ++j) problem.waypoints(j, i) = coordinate(rng);
  if (options.collinear_share > 0.0) {  // no extra draws otherwise, so existing seeds keep their problems
    std::uniform_real_distribution<double> along(-1.0, 2.0);
    for (int i = 2; i < waypoints; ++i) {
      if (!(unit(rng) < options.collinear_share)) continue;
      double t = along(rng);
      if (std::abs(t) < 0.05) t = 0.05;  // keep consecutive waypoints apart
      problem.waypoints.col(i) = problem.waypoints.col(i - 1) + t * (problem.waypoints.col(i - 1) - problem.waypoints.col(i - 2));
    }
  }
  problem.limits.velocity.resize(joints);
  problem.limits.acceleration.resize(joints);
  for (int j = 0; j < joints; ++j) {
    problem.limits.velocity(j) = 0.2 * std::pow(10.0, 1.5 * unit(rng));
    problem.limits.acceleration(j) = 0.5 * std::pow(10.0, 1.5 * unit(rng));
  }
  problem.tolerance = unit(rng) < 0.25 ? 0.0 : options.max_tolerance * unit(rng);
  problem = problem.with_defaults();
  if (unit(rng) < options.boundary_velocity_share) {
    for (int j = 0; j < joints; ++j) {
      problem.start_velocity(j) = (2.0 * unit(rng) - 1.0) * problem.limits.velocity(j);
      problem.end_velocity(j) = (2.0 * unit(rng) - 1.0) * problem.limits.velocity(j);
    }
  }
  if (options.durations_share > 0.0 && unit(rng) < options.durations_share) {
    std::uniform_real_distribution<double> duration(0.05, 3.0);
    for (int i = 0; i + 1 < waypoints; ++i) problem.durations.push_back(duration(rng));
  }
  if (options.jerk_share > 0.0 && unit(rng) < options.jerk_share) {  // drawn last: other seeds keep their problems
    problem.limits.jerk.resize(joints);
    for (int j = 0; j < joints; ++j) problem.limits.jerk(j) = std::pow(10.0, 2.0 * unit(rng));
  }
  return problem;
}

/// True with TOPTRAJ_LONG_TESTS=1: the long randomized runs (ctest label `long`).
inline bool long_tests() {
  const char* value = std::getenv("TOPTRAJ_LONG_TESTS");
  return value != nullptr && std::string(value) == "1";
}

/// 10 in a build under AddressSanitizer or ThreadSanitizer (scripts/sanitize.sh, which .ci/run runs), else 1. The
/// slowest randomized tests check one draw in this many there (the first ones, or every this-many-th): the same
/// draws as the Release suite, fewer of them, so that the instrumented suite fits in .ci/run's budget. Every test
/// and every fixed case still runs, and every test can still fail.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr int kSanitizerStride = 10;
#else
inline constexpr int kSanitizerStride = 1;
#endif

/// Whether bundled_problems() includes the problems with a jerk limit (which most methods cannot meet).
enum class JerkLimited { excluded, included };

/// Every bundled problem file with at most `max_waypoints`, named by its file; in quick runs only every tenth
/// of the generated problems/random set, every kSanitizerStride-th of those under a sanitizer (all of them with
/// TOPTRAJ_LONG_TESTS=1).
inline std::vector<Problem> bundled_problems(int max_waypoints, JerkLimited jerk_limited = JerkLimited::excluded) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::filesystem::path(TOPTRAJ_SOURCE_DIR) / "problems"))
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<Problem> problems;
  int random_index = 0;
  for (const auto& path : files) {
    if (path.parent_path().filename() == "random" && random_index++ % (10 * kSanitizerStride) != 0 && !long_tests()) continue;
    Problem problem = load_problem_file(path).problem;
    problem.name = path.filename().string();
    if (problem.limits.has_jerk() && jerk_limited == JerkLimited::excluded) continue;
    if (problem.waypoint_count() <= max_waypoints) problems.push_back(std::move(problem));
  }
  return problems;
}

/// A fresh folder under the system's temporary directory, removed with everything in it at scope exit.
class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    std::random_device entropy;
    path_ = std::filesystem::temp_directory_path() / ("toptraj-test-" + std::to_string(entropy()) + std::to_string(entropy()));
    std::filesystem::create_directories(path_);
  }
  ~TemporaryDirectory() { std::filesystem::remove_all(path_); }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The whole content of a text file ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream stream(path);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

}  // namespace toptraj::testing
