// The problem generator: reproducible, within its ranges, planner-like, and the source of problems/random/.

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "test_support.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/problem_generator.hpp"

namespace toptraj {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::TemporaryDirectory;

GeneratorOptions options_with(std::uint64_t seed, int count) {
  GeneratorOptions options;
  options.seed = seed;
  options.count = count;
  return options;
}

TEST(ProblemGenerator, SameSeedGivesIdenticalFiles) {
  const TemporaryDirectory first, second;
  const GeneratorOptions options = options_with(77, 25);
  const auto first_paths = write_generated_problems(options, first.path());
  const auto second_paths = write_generated_problems(options, second.path());
  ASSERT_EQ(first_paths.size(), 25u);
  ASSERT_EQ(second_paths.size(), 25u);
  for (std::size_t i = 0; i < first_paths.size(); ++i) {
    EXPECT_EQ(first_paths[i].filename(), second_paths[i].filename());
    EXPECT_EQ(read_text(first_paths[i]), read_text(second_paths[i]));
  }
  char expected_name[32];
  std::snprintf(expected_name, sizeof expected_name, "random-%04d.json", 24);
  EXPECT_EQ(first_paths.back().filename().string(), expected_name);
}

TEST(ProblemGenerator, ProblemDependsOnlyOnSeedAndIndex) {
  const std::vector<Problem> few = generate_problems(options_with(5, 3));
  const std::vector<Problem> many = generate_problems(options_with(5, 10));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(problem_to_json(few[i]), problem_to_json(many[i]));
  EXPECT_EQ(problem_to_json(generate_problem(options_with(5, 1), 7)), problem_to_json(many[7]));
}

TEST(ProblemGenerator, DifferentSeedsGiveDifferentProblems) {
  std::set<std::string> texts;
  for (std::uint64_t seed = 0; seed < 20; ++seed) texts.insert(problem_to_json(generate_problem(options_with(seed, 1), 0)));
  EXPECT_EQ(texts.size(), 20u);
  std::set<std::string> neighbours;
  for (int index = 0; index < 20; ++index) neighbours.insert(problem_to_json(generate_problem(options_with(1, 20), index)));
  EXPECT_EQ(neighbours.size(), 20u);
}

TEST(ProblemGenerator, ProblemsStayWithinTheirRanges) {
  GeneratorOptions options = options_with(123, 400);
  options.joints = {3, 5};
  options.waypoints = {4, 9};
  options.tolerance = {0.1, 0.2};
  std::set<int> joint_counts, waypoint_counts;
  int at_minimum_tolerance = 0;
  for (const Problem& problem : generate_problems(options)) {
    ASSERT_TRUE(problem.validate().is_ok()) << problem.validate().message();
    joint_counts.insert(problem.joint_count());
    waypoint_counts.insert(problem.waypoint_count());
    EXPECT_GE(problem.tolerance, 0.1);
    EXPECT_LE(problem.tolerance, 0.2);
    if (problem.tolerance == 0.1) ++at_minimum_tolerance;
    for (int j = 0; j < problem.joint_count(); ++j) {
      EXPECT_GE(problem.limits.velocity(j), 1.0);
      EXPECT_LE(problem.limits.velocity(j), 7.0);
      EXPECT_GE(problem.limits.acceleration(j), 2.0);
      EXPECT_LE(problem.limits.acceleration(j), 20.0);
      if (j > 0) {
        EXPECT_LE(problem.limits.velocity(j - 1), problem.limits.velocity(j)) << "the base is the slowest joint";
      }
    }
    EXPECT_LE(problem.waypoints.cwiseAbs().maxCoeff(), 2.8);
    EXPECT_EQ(problem.start_velocity, Eigen::VectorXd::Zero(problem.joint_count()));
    EXPECT_EQ(problem.end_velocity, Eigen::VectorXd::Zero(problem.joint_count()));
  }
  // Every count in the ranges is drawn, and about one problem in five takes the minimum tolerance exactly.
  EXPECT_EQ(joint_counts, (std::set<int>{3, 4, 5}));
  EXPECT_EQ(waypoint_counts, (std::set<int>{4, 5, 6, 7, 8, 9}));
  EXPECT_GT(at_minimum_tolerance, 40);
  EXPECT_LT(at_minimum_tolerance, 130);
}

TEST(ProblemGenerator, SingleValuesAreExact) {
  GeneratorOptions options = options_with(9, 30);
  options.joints = {6, 6};
  options.waypoints = {12, 12};
  options.tolerance = {0.05, 0.05};
  for (const Problem& problem : generate_problems(options)) {
    EXPECT_EQ(problem.joint_count(), 6);
    EXPECT_EQ(problem.waypoint_count(), 12);
    EXPECT_EQ(problem.tolerance, 0.05);
  }
}

TEST(ProblemGenerator, ManyJointsGetPathsThatMoveEveryJoint) {
  // Beyond 10 joints the directions are normalized sums of uniform numbers (the unit ball is too small a part of
  // the cube to draw in: at 18 joints the command took minutes, at 100 it never ended).
  for (int joints : {11, 18, 100}) {
    GeneratorOptions options = options_with(5, 3);
    options.joints = {joints, joints};
    options.waypoints = {50, 50};
    for (const Problem& problem : generate_problems(options)) {
      ASSERT_EQ(problem.joint_count(), joints);
      EXPECT_LE(problem.waypoints.cwiseAbs().maxCoeff(), 2.8 + 1e-6) << problem.name;
      Eigen::VectorXd largest_move = Eigen::VectorXd::Zero(joints);
      for (int i = 1; i < problem.waypoint_count(); ++i) {
        const Eigen::VectorXd step = problem.waypoint(i) - problem.waypoint(i - 1);
        EXPECT_GT(step.norm(), 0.01) << problem.name << " waypoint " << i;
        EXPECT_LT(step.norm(), 2.0 + 1e-5) << problem.name << " waypoint " << i;
        // A direction concentrated on one joint would mean the normalization went wrong.
        EXPECT_LT(step.cwiseAbs().maxCoeff(), 0.9 * step.norm() + 1e-6) << problem.name << " waypoint " << i;
        largest_move = largest_move.cwiseMax(step.cwiseAbs());
      }
      EXPECT_GT(largest_move.minCoeff(), 0.0) << problem.name << ": a joint never moves";
    }
  }
}

TEST(ProblemGenerator, PathsLookLikeAPlannersOutput) {
  // Mostly short steps with an occasional long move; no repeated waypoints; heading persists.
  int short_steps = 0, long_steps = 0, steps = 0, turns_under_90_degrees = 0;
  for (const Problem& problem : generate_problems(options_with(2024, 200))) {
    for (int i = 1; i < problem.waypoint_count(); ++i) {
      const double length = (problem.waypoint(i) - problem.waypoint(i - 1)).norm();
      ASSERT_GT(length, 0.01) << problem.name << " waypoint " << i;
      ASSERT_LT(length, 2.0 + 1e-5) << problem.name << " waypoint " << i;
      short_steps += length < 0.4;
      long_steps += length > 0.6;
      ++steps;
      if (i >= 2) {
        const Eigen::VectorXd before = problem.waypoint(i - 1) - problem.waypoint(i - 2);
        const Eigen::VectorXd after = problem.waypoint(i) - problem.waypoint(i - 1);
        turns_under_90_degrees += before.dot(after) > 0.0;
      }
    }
  }
  EXPECT_GT(short_steps, 0.75 * steps);
  EXPECT_GT(long_steps, 0.08 * steps);
  EXPECT_LT(long_steps, 0.22 * steps);
  EXPECT_GT(turns_under_90_degrees, 0.6 * (steps - 200));
}

TEST(ProblemGenerator, GeneratedFilesLoadBack) {
  const TemporaryDirectory directory;
  const GeneratorOptions options = options_with(3, 20);
  const auto paths = write_generated_problems(options, directory.path());
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const ProblemFile file = load_problem_file(paths[i]);
    EXPECT_TRUE(file.warnings.empty());
    EXPECT_NE(file.description.find("--seed 3"), std::string::npos) << file.description;
    EXPECT_EQ(problem_to_json(file.problem), problem_to_json(generate_problem(options, static_cast<int>(i))));
  }
}

TEST(ProblemGenerator, ReproducesTheShippedRandomProblems) {
  // problems/random/README.md: --joints 2-7 --waypoints 3-50 --tolerance 0-0.5 --seed 4602 --count 300.
  GeneratorOptions options = options_with(4602, 300);
  options.joints = parse_integer_range("2-7", "--joints");
  options.waypoints = parse_integer_range("3-50", "--waypoints");
  options.tolerance = parse_real_range("0-0.5", "--tolerance");
  const TemporaryDirectory directory;
  const auto paths = write_generated_problems(options, directory.path());
  const fs::path shipped = fs::path(TOPTRAJ_SOURCE_DIR) / "problems" / "random";
  int compared = 0;
  for (const fs::path& path : paths) {
    ASSERT_TRUE(fs::exists(shipped / path.filename())) << path.filename();
    EXPECT_EQ(read_text(path), read_text(shipped / path.filename())) << path.filename();
    ++compared;
  }
  EXPECT_EQ(compared, 300);
}

TEST(ProblemGeneratorRanges, ParsesRangesAndSingleValues) {
  const IntegerRange joints = parse_integer_range("2-7", "--joints");
  EXPECT_EQ(joints.min, 2);
  EXPECT_EQ(joints.max, 7);
  const IntegerRange single = parse_integer_range("12", "--waypoints");
  EXPECT_EQ(single.min, 12);
  EXPECT_EQ(single.max, 12);
  const RealRange tolerance = parse_real_range("0-0.5", "--tolerance");
  EXPECT_EQ(tolerance.min, 0.0);
  EXPECT_EQ(tolerance.max, 0.5);
  const RealRange value = parse_real_range("0.25", "--tolerance");
  EXPECT_EQ(value.min, 0.25);
  EXPECT_EQ(value.max, 0.25);
}

std::string invalid_argument_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "no error";
}

TEST(ProblemGeneratorRanges, BadRangesNameTheArgument) {
  EXPECT_EQ(invalid_argument_of([] { parse_integer_range("7-2", "--joints"); }), "--joints: MIN must be <= MAX, got '7-2'");
  EXPECT_EQ(invalid_argument_of([] { parse_integer_range("two", "--joints"); }),
            "--joints: expected a number or a range MIN-MAX, got 'two'");
  EXPECT_EQ(invalid_argument_of([] { parse_integer_range("2-", "--joints"); }),
            "--joints: expected a number or a range MIN-MAX, got '2-'");
  EXPECT_EQ(invalid_argument_of([] { parse_integer_range("", "--joints"); }),
            "--joints: expected a number or a range MIN-MAX, got ''");
  EXPECT_EQ(invalid_argument_of([] { parse_real_range("0.5-0.1", "--tolerance"); }),
            "--tolerance: must be finite with 0 <= MIN <= MAX, got '0.5-0.1'");
  EXPECT_EQ(invalid_argument_of([] { parse_real_range("-1", "--tolerance"); }),
            "--tolerance: must be finite with 0 <= MIN <= MAX, got '-1'");
  EXPECT_EQ(invalid_argument_of([] { parse_real_range("nan", "--tolerance"); }),
            "--tolerance: must be finite with 0 <= MIN <= MAX, got 'nan'");
  EXPECT_EQ(invalid_argument_of([] { parse_real_range("0-inf", "--tolerance"); }),
            "--tolerance: must be finite with 0 <= MIN <= MAX, got '0-inf'");
}

TEST(ProblemGeneratorRanges, UnusableOptionsAreRefused) {
  GeneratorOptions options;
  options.joints = {0, 3};
  EXPECT_EQ(generator_options_error(options), "--joints: must be a range within 1-100 with MIN <= MAX, got 0-3");
  options = {};
  options.waypoints = {1, 1};
  EXPECT_EQ(generator_options_error(options), "--waypoints: must be a range within 2-100000 with MIN <= MAX, got 1");
  options = {};
  options.count = 0;
  EXPECT_EQ(generator_options_error(options), "--count: must be between 1 and 100000, got 0");
  EXPECT_THROW(generate_problems(options), std::invalid_argument);
  EXPECT_EQ(invalid_argument_of([] { generate_problem(GeneratorOptions{}, -1); }), "index: must be >= 0, got -1");
  EXPECT_EQ(generator_options_error(GeneratorOptions{}), "");
}

}  // namespace
}  // namespace toptraj
