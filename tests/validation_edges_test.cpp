// Validation at the edges of every range: each bound itself is accepted and the next double beyond it is
// rejected with a message naming the field, the joint and the value (limits, jerk too, in [1e-9, 1e9], coordinates of
// magnitude <= 1e9, boundary speeds up to their limits, tolerance >= 0, durations > 0), for every joint and
// through the problem-file loader as well. Problems at the accepted edges go through every method.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "test_support.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

constexpr double kLargestLimit = 1e9;
constexpr double kSmallestLimit = 1e-9;
constexpr double kLargestCoordinate = 1e9;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

double above(double value) { return std::nextafter(value, kInfinity); }
double below(double value) { return std::nextafter(value, -kInfinity); }

Problem three_joint_problem() {
  return testing::make_problem({{0.0, 0.0, 0.0}, {1.0, -1.0, 0.5}, {2.0, 0.0, 1.0}}, {1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}, 0.1);
}

std::string error_of(const Problem& problem) { return problem.validate().message(); }

void expect_accepted(const Problem& problem, const std::string& what) {
  EXPECT_TRUE(problem.validate().is_ok()) << what << ": " << problem.validate().message();
}

void expect_rejected_naming(const Problem& problem, const std::string& field, const std::string& what) {
  const Status status = problem.validate();
  ASSERT_FALSE(status.is_ok()) << what << " was accepted";
  EXPECT_TRUE(status.message().starts_with(field + ":")) << what << ": " << status.message();
}

TEST(ValidationEdges, LimitsAtTheirBoundsAreAcceptedAndTheNextDoubleBeyondIsRejected) {
  for (const char* field : {"limits.velocity", "limits.acceleration", "limits.jerk"})
    for (int joint = 0; joint < 3; ++joint) {
      const std::string name = std::string(field) + "[" + std::to_string(joint) + "]";
      for (const auto& [value, accepted] : {std::pair{kLargestLimit, true}, std::pair{kSmallestLimit, true},
                                            std::pair{above(kLargestLimit), false}, std::pair{below(kSmallestLimit), false},
                                            std::pair{1e10, false}, std::pair{1e-10, false}}) {
        Problem problem = three_joint_problem();
        problem.limits.jerk = Eigen::Vector3d(10.0, 20.0, 30.0);
        const std::string name_of_field(field);
        Eigen::VectorXd& limits = name_of_field == "limits.velocity"       ? problem.limits.velocity
                                  : name_of_field == "limits.acceleration" ? problem.limits.acceleration
                                                                           : problem.limits.jerk;
        limits(joint) = value;
        problem.start_velocity.setZero();
        problem.end_velocity.setZero();
        const std::string what = name + " = " + std::to_string(value);
        if (accepted) expect_accepted(problem, what);
        else expect_rejected_naming(problem, name, what);
      }
    }
  Problem problem = three_joint_problem();
  problem.limits.velocity(2) = above(kLargestLimit);
  EXPECT_EQ(error_of(problem), "limits.velocity[2]: must lie in [1e-09, 1e+09], got 1000000000.0000001");
}

TEST(ValidationEdges, CoordinatesUpToTheLargestMagnitudeAreAccepted) {
  for (double sign : {1.0, -1.0})
    for (int joint = 0; joint < 3; ++joint) {
      Problem problem = three_joint_problem();
      problem.waypoints(joint, 1) = sign * kLargestCoordinate;
      expect_accepted(problem, "waypoint coordinate " + std::to_string(sign * kLargestCoordinate));
      problem.waypoints(joint, 1) = sign * above(kLargestCoordinate);
      expect_rejected_naming(problem, "waypoints[1][" + std::to_string(joint) + "]", "coordinate just beyond 1e9");
    }
}

TEST(ValidationEdges, BoundarySpeedExactlyAtItsLimitIsAcceptedAndJustAboveRejected) {
  for (const char* field : {"start_velocity", "end_velocity"})
    for (int joint = 0; joint < 3; ++joint)
      for (double sign : {1.0, -1.0}) {
        Problem problem = three_joint_problem();
        Eigen::VectorXd& velocity = std::string(field) == "start_velocity" ? problem.start_velocity : problem.end_velocity;
        velocity(joint) = sign * problem.limits.velocity(joint);
        expect_accepted(problem, std::string(field) + " at its limit");
        velocity(joint) = sign * above(problem.limits.velocity(joint));
        expect_rejected_naming(problem, std::string(field) + "[" + std::to_string(joint) + "]", "speed just above its limit");
      }
}

TEST(ValidationEdges, ToleranceAndDurationsAtTheirBounds) {
  Problem problem = three_joint_problem();
  problem.tolerance = 0.0;
  expect_accepted(problem, "tolerance 0");
  problem.tolerance = below(0.0);
  expect_rejected_naming(problem, "tolerance", "tolerance just below 0");
  for (double bad : {kInfinity, std::numeric_limits<double>::quiet_NaN()}) {
    problem.tolerance = bad;
    expect_rejected_naming(problem, "tolerance", "tolerance " + std::to_string(bad));
  }
  problem.tolerance = 0.1;
  problem.durations = {std::numeric_limits<double>::denorm_min(), 1.0};
  expect_accepted(problem, "smallest positive duration");
  problem.durations = {1.0, 0.0};
  expect_rejected_naming(problem, "durations[1]", "duration 0");
  problem.durations = {1.0, -kInfinity};
  expect_rejected_naming(problem, "durations[1]", "duration -inf");
}

TEST(ValidationEdges, ProblemFilesRejectALimitAboveTheLargestNamingTheFile) {
  const std::string file = R"({"name": "edge", "waypoints": [[0, 0], [1, 1]],
    "limits": {"velocity": [1, 1000000000.0000001], "acceleration": [1, 1e9]}})";
  try {
    parse_problem_file(file, "edge.json");
    FAIL() << "a velocity limit above 1e9 was accepted";
  } catch (const ProblemFileError& error) {
    EXPECT_EQ(std::string(error.what()), "edge.json: limits.velocity[1]: must lie in [1e-09, 1e+09], got 1000000000.0000001");
  }
  const std::string at_bound = R"({"name": "edge", "waypoints": [[0, 0], [1, 1]],
    "limits": {"velocity": [1e-9, 1e9], "acceleration": [1e9, 1e-9]}, "start_velocity": [1e-9, -1e9]})";
  EXPECT_NO_THROW(parse_problem_file(at_bound, "edge.json"));
}

// Problems at the accepted edges: every method returns a checked, usable trajectory of finite duration.
TEST(ValidationEdges, EveryMethodOnProblemsAtTheAcceptedEdges) {
  std::vector<std::pair<std::string, Problem>> problems;
  Problem largest = testing::make_problem({{0.0, 0.0}, {kLargestCoordinate, -kLargestCoordinate}, {-kLargestCoordinate, 0.0}},
                                          {kLargestLimit, kLargestLimit}, {kLargestLimit, kLargestLimit}, 1.0);
  problems.emplace_back("largest coordinates and limits", largest);
  Problem smallest = testing::make_problem({{0.0, 0.0}, {1e-9, 0.0}, {1e-9, 1e-9}}, {kSmallestLimit, kSmallestLimit},
                                           {kSmallestLimit, kSmallestLimit}, 1e-10);
  problems.emplace_back("smallest limits", smallest);
  Problem mixed = testing::make_problem({{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.0}}, {kSmallestLimit, kLargestLimit},
                                        {kLargestLimit, kSmallestLimit}, 0.01);
  problems.emplace_back("mixed extreme limits", mixed);
  Problem moving = testing::make_problem({{0.0, 0.0}, {1.0, 1.0}, {2.0, 0.0}}, {1.0, 2.0}, {3.0, 4.0}, 0.05);
  moving.start_velocity = (Eigen::VectorXd(2) << 1.0, -2.0).finished();  // exactly at the limits
  moving.end_velocity = (Eigen::VectorXd(2) << -1.0, 2.0).finished();
  problems.emplace_back("boundary speeds at their limits", moving);
  for (const auto& [name, problem] : problems) {
    ASSERT_TRUE(problem.validate().is_ok()) << name << ": " << problem.validate().message();
    for (const MethodInfo& method : available_methods()) {
      const SolveResult result = solve(problem, method.name);
      const std::string context = name + ", " + std::string(method.name) + ": " + result.status;
      ASSERT_TRUE(result.is_usable()) << context;
      EXPECT_TRUE(std::isfinite(result.trajectory.duration())) << context;
      EXPECT_TRUE(result.check.passes(problem)) << context;
    }
  }
}

// A fuzz finding (fuzz/regressions/solve/finding-blend-subnormal-stop-blend-mixed-limits): an end velocity of
// 2.2e-312 rad/s on the joint with the largest acceleration limit (1,000 rad/s^2; velocity limits 0.001 / 1 / 1000,
// accelerations 1000 / 1 / 0.001, tolerance 0). blend's stop blend from it lasted a subnormal time, and their
// quotient, 1000.0000011 rad/s^2, broke the plan's consistency check: blend threw. Subnormal boundary velocities are
// now taken as rest (zero_subnormal_boundary_velocities()).
TEST(ValidationEdges, SubnormalBoundaryVelocitiesAreTakenAsRest) {
  Problem problem = testing::make_problem({{0.0, 1.3913e-320, 0.0}, {0.1, 0.3, -0.05}, {0.2, 0.0, -0.1}, {0.3, 0.3, -0.15},
                                           {0.4, 0.0, -0.2}, {0.5, 0.3001838235294115, -0.25}},
                                          {0.001, 1.0, 1000.0}, {1000.0, 1.0, 0.001}, 0.0);
  problem.start_velocity = (Eigen::VectorXd(3) << 0.0, 1.1818212630765742e-125, 0.0).finished();
  problem.end_velocity = (Eigen::VectorXd(3) << 2.185655664694e-312, 0.0, 0.0).finished();
  ASSERT_TRUE(problem.validate().is_ok()) << problem.validate().message();
  Problem prepared = problem;
  zero_subnormal_boundary_velocities(prepared);
  EXPECT_EQ(prepared.end_velocity(0), 0.0);
  EXPECT_EQ(prepared.start_velocity(1), 1.1818212630765742e-125);  // normal: kept
  for (const MethodInfo& method : available_methods()) {
    const SolveResult result = solve(problem, method.name);
    const std::string context = std::string(method.name) + ": " + result.status;
    EXPECT_TRUE(result.is_usable()) << context;
    EXPECT_TRUE(result.check.passes(problem)) << context;  // against the problem as given
  }
}

}  // namespace
}  // namespace toptraj
