// Ipopt reads no options file: by default it reads ./ipopt.opt, and a stray one in the caller's working directory
// would change every NLP solve of the process. Its own executable, so that the first Ipopt application is created
// after the change of directory below.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {
namespace {

TEST(IpoptOptionsFile, AnIpoptOptFileInTheWorkingDirectoryIsIgnored) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "toptraj_ipopt_options_file_test";
  std::filesystem::create_directories(directory);
  std::ofstream(directory / "ipopt.opt") << "max_iter 0\n";
  const std::filesystem::path previous = std::filesystem::current_path();
  std::filesystem::current_path(directory);
  SolveOptions options;
  options.nlp_solver = NlpSolver::ipopt;
  const Problem square = testing::make_problem({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}}, {1, 1}, {1, 1}, 0.05);
  const SolveResult result = solve(square, "blend-opt", options);
  std::filesystem::current_path(previous);
  std::filesystem::remove_all(directory);
  EXPECT_EQ(result.termination, Termination::success) << result.status;
  EXPECT_GT(result.nlp.iterations, 0);
}

}  // namespace
}  // namespace toptraj
