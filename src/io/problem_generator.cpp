#include "toptraj/problem_generator.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "toptraj/problem_file.hpp"
#include "model/number_format.hpp"

namespace toptraj {
namespace {

// Realistic robot-arm ranges, spanning the arms of problems/robots/ (iiwa 14: 1.5 rad/s at the base,
// IRB 120: 7 rad/s at the wrist; accelerations from pi rad/s^2 (UR5e) to 20 rad/s^2 (Panda wrist)).
constexpr RealRange kVelocityLimit{1.0, 7.0};       // [rad/s] skewed low, sorted so the base is slowest
constexpr RealRange kAccelerationLimit{2.0, 20.0};  // [rad/s^2] skewed low
constexpr RealRange kStartPosition{-1.5, 1.5};      // [rad] per joint
constexpr double kJointRange = 2.8;                 // [rad] positions stay in [-this, this] (about +-160 deg)
constexpr RealRange kShortMove{0.03, 0.35};         // [rad] Euclidean, skewed low: a planner's dense steps
constexpr RealRange kLongMove{0.6, 2.0};            // [rad] Euclidean, uniform: an occasional long free move
constexpr double kLongMoveShare = 0.15;
constexpr double kDirectionPersistence = 0.6;  // weight of the previous direction in the next one
constexpr double kExactMinimumToleranceShare = 0.2;
constexpr int kMaxJoints = 100;
constexpr int kMaxBallRejectionJoints = 10;  // UniformSource::direction: 1 draw in 400 lands in the ball at 10
constexpr int kMaxWaypoints = 100000;
constexpr int kMaxCount = 100000;

// Reproducible on every platform: std::mt19937_64 is fully specified, and everything below uses only
// operations IEEE 754 rounds exactly (+, -, *, /, sqrt, round) in a fixed order: no std::uniform_*
// distribution, no pow/log/cos, no vectorized reductions.
class UniformSource {
 public:
  explicit UniformSource(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1) from the top 53 bits.
  double unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double between(double lower, double upper) { return lower + (upper - lower) * unit(); }
  /// In [lower, upper) with density falling linearly towards upper (small values more likely).
  double skewed_low(double lower, double upper) {
    const double u = unit();
    return lower + (upper - lower) * u * u;
  }
  int integer_between(int lower, int upper) {
    const int drawn = lower + static_cast<int>(unit() * (static_cast<double>(upper) - lower + 1.0));
    return std::min(drawn, upper);
  }
  /// A random unit vector. Up to kMaxBallRejectionJoints joints uniformly distributed: a point drawn in the cube,
  /// kept if inside the unit ball, normalized. With more joints the ball fills too little of the cube (18 joints:
  /// 3e-6 of it, 100 joints: 2e-70), so each coordinate is instead an approximately normal number, the sum of
  /// 12 uniform numbers minus 6 (Irwin-Hall), and the vector normalized: nearly uniform on the sphere.
  Eigen::VectorXd direction(int size) {
    Eigen::VectorXd point(size);
    for (;;) {
      if (size <= kMaxBallRejectionJoints) {
        for (int j = 0; j < size; ++j) point(j) = between(-1.0, 1.0);
      } else {
        for (int j = 0; j < size; ++j) {
          double sum = -6.0;
          for (int k = 0; k < 12; ++k) sum += unit();
          point(j) = sum;
        }
      }
      const double length = euclidean_norm(point);
      if ((length <= 1.0 || size > kMaxBallRejectionJoints) && length > 1e-3) return point / length;
    }
  }
  /// Sum of squares in joint order (Eigen's vectorized norm may sum in another order on another machine).
  static double euclidean_norm(const Eigen::VectorXd& vector) {
    double sum = 0.0;
    for (Eigen::Index j = 0; j < vector.size(); ++j) sum += vector(j) * vector(j);
    return std::sqrt(sum);
  }

 private:
  std::mt19937_64 engine_;
};

/// SplitMix64 finalizer (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", 2014):
/// decorrelates the seeds of neighbouring problems.
std::uint64_t mix_bits(std::uint64_t value) {
  value += 0x9e3779b97f4a7c15ULL;
  value = (value ^ (value >> 30)) * 0xbf58476d1ce4e5b9ULL;
  value = (value ^ (value >> 27)) * 0x94d049bb133111ebULL;
  return value ^ (value >> 31);
}

/// `value` to `decimals` decimal places: an integer over a power of ten, so it prints short and exactly.
double rounded(double value, int decimals) {
  double scale = 1.0;
  for (int d = 0; d < decimals; ++d) scale *= 10.0;
  return std::round(value * scale) / scale;
}

/// A unit vector close to `previous` (a planner keeps heading roughly the same way).
Eigen::VectorXd next_direction(UniformSource& uniform, const Eigen::VectorXd& previous) {
  for (;;) {
    const Eigen::VectorXd fresh = uniform.direction(static_cast<int>(previous.size()));
    Eigen::VectorXd blended(previous.size());
    for (Eigen::Index j = 0; j < previous.size(); ++j)
      blended(j) = kDirectionPersistence * previous(j) + (1.0 - kDirectionPersistence) * fresh(j);
    const double length = UniformSource::euclidean_norm(blended);
    if (length > 1e-3) return blended / length;
  }
}

/// The next waypoint: `length` along `direction`, reflected at the joint range (which turns the direction).
Eigen::VectorXd step_within_range(const Eigen::VectorXd& position, double length, Eigen::VectorXd& direction) {
  Eigen::VectorXd next(position.size());
  for (Eigen::Index j = 0; j < position.size(); ++j) {
    next(j) = position(j) + length * direction(j);
    if (std::abs(next(j)) > kJointRange) {
      next(j) = std::copysign(2.0 * kJointRange, next(j)) - next(j);
      direction(j) = -direction(j);
    }
    next(j) = rounded(next(j), 6);
  }
  return next;
}

std::string range_text(const IntegerRange& range) {
  return range.min == range.max ? std::to_string(range.min) : std::to_string(range.min) + "-" + std::to_string(range.max);
}

std::string range_text(const RealRange& range) {
  return range.min == range.max ? detail::format_number(range.min) : detail::format_number(range.min) + "-" + detail::format_number(range.max);
}

std::string generator_command(const GeneratorOptions& options) {
  return "toptraj generate --joints " + range_text(options.joints) + " --waypoints " + range_text(options.waypoints) +
         " --tolerance " + range_text(options.tolerance) + " --seed " + std::to_string(options.seed);
}

std::string file_name(int index) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "random-%04d", index);
  return buffer;
}

template <typename Number>
Number parse_number(std::string_view text, std::string_view argument, std::string_view whole) {
  Number value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty())
    throw std::invalid_argument(std::string(argument) + ": expected a number or a range MIN-MAX, got '" + std::string(whole) + "'");
  return value;
}

/// Splits "MIN-MAX" at the dash that follows the first character; a single value is both ends.
std::pair<std::string_view, std::string_view> split_range(std::string_view text) {
  const auto dash = text.find('-', 1);
  if (dash == std::string_view::npos) return {text, text};
  return {text.substr(0, dash), text.substr(dash + 1)};
}

}  // namespace

std::string generator_options_error(const GeneratorOptions& options) {
  if (options.joints.min < 1 || options.joints.max > kMaxJoints || options.joints.min > options.joints.max)
    return "--joints: must be a range within 1-" + std::to_string(kMaxJoints) + " with MIN <= MAX, got " +
           range_text(options.joints);
  if (options.waypoints.min < 2 || options.waypoints.max > kMaxWaypoints || options.waypoints.min > options.waypoints.max)
    return "--waypoints: must be a range within 2-" + std::to_string(kMaxWaypoints) + " with MIN <= MAX, got " +
           range_text(options.waypoints);
  if (!std::isfinite(options.tolerance.min) || !std::isfinite(options.tolerance.max) || options.tolerance.min < 0.0 ||
      options.tolerance.min > options.tolerance.max)
    return "--tolerance: must be a finite range with 0 <= MIN <= MAX, got " + range_text(options.tolerance);
  if (options.count < 1 || options.count > kMaxCount)
    return "--count: must be between 1 and " + std::to_string(kMaxCount) + ", got " + std::to_string(options.count);
  return {};
}

Problem generate_problem(const GeneratorOptions& options, int index) {
  if (const std::string error = generator_options_error(options); !error.empty()) throw std::invalid_argument(error);
  if (index < 0) throw std::invalid_argument("index: must be >= 0, got " + std::to_string(index));
  UniformSource uniform(mix_bits(options.seed ^ mix_bits(static_cast<std::uint64_t>(index))));

  const int joints = uniform.integer_between(options.joints.min, options.joints.max);
  const int waypoints = uniform.integer_between(options.waypoints.min, options.waypoints.max);
  Problem problem;
  problem.name = file_name(index);
  problem.limits.velocity.resize(joints);
  problem.limits.acceleration.resize(joints);
  for (int j = 0; j < joints; ++j) {
    problem.limits.velocity(j) = rounded(uniform.skewed_low(kVelocityLimit.min, kVelocityLimit.max), 3);
    problem.limits.acceleration(j) = rounded(uniform.skewed_low(kAccelerationLimit.min, kAccelerationLimit.max), 3);
  }
  std::sort(problem.limits.velocity.begin(), problem.limits.velocity.end());

  // A planner's path: a random walk of mostly short steps in a slowly turning direction, with an
  // occasional long move, reflected at the joint range. Values rounded to 1e-6 rad as a planner would print them.
  problem.waypoints.resize(joints, waypoints);
  Eigen::VectorXd position(joints);
  for (int j = 0; j < joints; ++j) position(j) = rounded(uniform.between(kStartPosition.min, kStartPosition.max), 6);
  Eigen::VectorXd direction = uniform.direction(joints);
  problem.waypoints.col(0) = position;
  for (int i = 1; i < waypoints; ++i) {
    Eigen::VectorXd next;
    do {  // a reflection can bring a one-joint step back onto its start: draw again
      const bool long_move = uniform.unit() < kLongMoveShare;
      const double length = long_move ? uniform.between(kLongMove.min, kLongMove.max)
                                      : uniform.skewed_low(kShortMove.min, kShortMove.max);
      direction = next_direction(uniform, direction);
      next = step_within_range(position, length, direction);
    } while (UniformSource::euclidean_norm(next - position) < 0.5 * kShortMove.min);
    position = next;
    problem.waypoints.col(i) = position;
  }

  const bool exact_minimum = options.tolerance.min < options.tolerance.max && uniform.unit() < kExactMinimumToleranceShare;
  problem.tolerance =
      exact_minimum ? options.tolerance.min
                    : std::clamp(rounded(uniform.between(options.tolerance.min, options.tolerance.max), 4),
                                 options.tolerance.min, options.tolerance.max);
  return problem.with_defaults();
}

std::vector<Problem> generate_problems(const GeneratorOptions& options) {
  if (const std::string error = generator_options_error(options); !error.empty()) throw std::invalid_argument(error);
  std::vector<Problem> problems;
  for (int index = 0; index < options.count; ++index) problems.push_back(generate_problem(options, index));
  return problems;
}

std::vector<std::filesystem::path> write_generated_problems(const GeneratorOptions& options,
                                                            const std::filesystem::path& directory) {
  if (const std::string error = generator_options_error(options); !error.empty()) throw std::invalid_argument(error);
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw std::runtime_error(directory.string() + ": cannot create directory: " + error.message());
  std::vector<std::filesystem::path> written;
  for (int index = 0; index < options.count; ++index) {
    const Problem problem = generate_problem(options, index);
    const std::filesystem::path path = directory / (file_name(index) + ".json");
    save_problem_file(problem, path,
                      "Generated by `" + generator_command(options) + "`, problem " + std::to_string(index) +
                          ": a planner-like random walk (docs/problem-format.md, section Generated problems); "
                          "limits drawn in the ranges of the arms in problems/robots/.");
    written.push_back(path);
  }
  return written;
}

IntegerRange parse_integer_range(std::string_view text, std::string_view argument) {
  const auto [lower, upper] = split_range(text);
  const IntegerRange range{parse_number<int>(lower, argument, text), parse_number<int>(upper, argument, text)};
  if (range.min > range.max)
    throw std::invalid_argument(std::string(argument) + ": MIN must be <= MAX, got '" + std::string(text) + "'");
  return range;
}

RealRange parse_real_range(std::string_view text, std::string_view argument) {
  const auto [lower, upper] = split_range(text);
  const RealRange range{parse_number<double>(lower, argument, text), parse_number<double>(upper, argument, text)};
  if (!std::isfinite(range.min) || !std::isfinite(range.max) || range.min < 0.0 || range.min > range.max)
    throw std::invalid_argument(std::string(argument) + ": must be finite with 0 <= MIN <= MAX, got '" + std::string(text) + "'");
  return range;
}

}  // namespace toptraj
