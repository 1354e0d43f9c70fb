#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/result_json.hpp"
#include "toptraj/solve.hpp"
#include "model/number_format.hpp"

namespace toptraj::cli {
namespace {

/// More rows than this in a --samples file is surely a mistaken --dt (a 1 ms grid for 2.7 hours).
constexpr long long kMaxSampleRows = 10'000'000;

struct SolveArguments {
  std::string problem_path;
  std::string method;
  std::string samples_path;
  double time_step = 0.001;
  std::string solver = "auto";
  int max_iterations = SolveOptions{}.max_iterations;
  double max_solve_time = SolveOptions{}.max_solve_time;
  bool cold_start = false;
  bool measure_cold_start = false;
  int spline_opt_extra_knots = 0;
  int repeat = 1;
};

void require_positive(double value, const std::string& flag) {
  if (!std::isfinite(value) || !(value > 0.0)) throw BadInput(flag + ": must be finite and > 0, got " + detail::format_number(value));
}

SolveOptions solve_options(const SolveArguments& arguments) {
  require_positive(arguments.time_step, "--dt");
  require_positive(arguments.max_solve_time, "--max-time");
  if (arguments.repeat < 1) throw BadInput("--repeat: must be >= 1, got " + std::to_string(arguments.repeat));
  if (arguments.max_iterations < 1)
    throw BadInput("--max-iterations: must be >= 1, got " + std::to_string(arguments.max_iterations));
  SolveOptions options;
  options.nlp_solver = *nlp_solver_named(arguments.solver);  // checked by the option's IsMember
  options.max_iterations = arguments.max_iterations;
  options.max_solve_time = arguments.max_solve_time;
  options.warm_start = !arguments.cold_start;
  options.measure_cold_start = arguments.measure_cold_start;
  if (arguments.spline_opt_extra_knots < 0 || arguments.spline_opt_extra_knots > 20)
    throw BadInput("--extra-knots: must lie in [0, 20], got " + std::to_string(arguments.spline_opt_extra_knots));
  options.spline_opt_extra_knots = arguments.spline_opt_extra_knots;
  return options;
}

void require_known_method(const std::string& method) {
  if (is_known_method(method)) return;
  std::string known;
  for (const MethodInfo& info : available_methods()) known += (known.empty() ? "" : ", ") + std::string(info.name);
  throw BadInput("--method: unknown method '" + method + "' (known: " + (known.empty() ? "none registered" : known) + ")");
}

/// CSV with header t,q0..,qd0..,qdd0.. and one row per sample of Trajectory::sample(time_step).
void write_samples(const Trajectory& trajectory, double time_step, const std::string& path) {
  const double rows = trajectory.duration() / time_step + 2.0;
  if (rows > static_cast<double>(kMaxSampleRows))
    throw BadInput("--dt: " + detail::format_number(time_step) + " s gives about " + detail::format_number(std::floor(rows)) +
                   " samples for this " + detail::format_number(trajectory.duration()) + " s trajectory, more than " +
                   std::to_string(kMaxSampleRows));
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) throw BadInput("--samples: cannot write '" + path + "'");
  const TrajectorySamples samples = trajectory.sample(time_step);
  const int joints = trajectory.joint_count();
  file << "t";
  for (const char* prefix : {"q", "qd", "qdd"})
    for (int j = 0; j < joints; ++j) file << ',' << prefix << j;
  file << '\n';
  for (Eigen::Index row = 0; row < samples.times.size(); ++row) {
    file << detail::format_number(samples.times(row));
    for (const Eigen::MatrixXd* values : {&samples.positions, &samples.velocities, &samples.accelerations})
      for (int j = 0; j < joints; ++j) file << ',' << detail::format_number((*values)(row, j));
    file << '\n';
  }
  file.close();
  if (!file) throw BadInput("--samples: write error on '" + path + "'");
}

/// The JSON line with the --repeat keys appended (docs/problem-format.md).
std::string with_repeat_times(const std::string& line, double first_ms, std::vector<double> repeated_ms) {
  std::sort(repeated_ms.begin(), repeated_ms.end());
  const std::size_t n = repeated_ms.size();
  const double median = n % 2 == 1 ? repeated_ms[n / 2] : (repeated_ms[n / 2 - 1] + repeated_ms[n / 2]) / 2.0;
  return line.substr(0, line.rfind('}')) + ",\"repeat\":" + std::to_string(n + 1) +
         ",\"first_solve_time_ms\":" + detail::format_number(first_ms) +
         ",\"repeat_median_solve_time_ms\":" + detail::format_number(median) +
         ",\"repeat_min_solve_time_ms\":" + detail::format_number(repeated_ms.front()) + "}";
}

}  // namespace

void add_solve_command(CLI::App& app, int& exit_status) {
  auto arguments = std::make_shared<SolveArguments>();
  CLI::App* command = app.add_subcommand("solve", "Time a problem file with one method; prints one line of JSON");
  command->add_option("problem", arguments->problem_path, "Problem file (docs/problem-format.md)")->required();
  command->add_option("--method", arguments->method, "Method name (see `toptraj methods`)")->required();
  command->add_option("--samples", arguments->samples_path, "Write samples as CSV: t,q0..,qd0..,qdd0..");
  command->add_option("--dt", arguments->time_step, "Sample period [s] of --samples")->capture_default_str();
  command->add_option("--solver", arguments->solver,
                      "NLP back-end (auto: SLSQP on small problems from a near-optimal start, else Ipopt, with SLSQP's second opinion where Ipopt falls back on up to 500 variables, except in spline-opt)")
      ->check(CLI::IsMember({"auto", "ipopt", "nlopt"}))
      ->capture_default_str();
  command->add_option("--max-iterations", arguments->max_iterations, "NLP iteration limit")->capture_default_str();
  command->add_option("--max-time", arguments->max_solve_time, "NLP wall-clock limit [s]")->capture_default_str();
  command->add_option("--extra-knots", arguments->spline_opt_extra_knots,
                      "spline-opt: free knots added inside every segment (0: the classic formulation)")
      ->capture_default_str();
  command->add_flag("--cold-start", arguments->cold_start, "Start the NLP cold, not from the closed-form blend law");
  command->add_flag("--measure-cold-start", arguments->measure_cold_start,
                    "Also solve cold and report its iterations (nlp_cold_iterations)");
  command->add_option("--repeat", arguments->repeat,
                      "Solve N times in this process; adds the first and the steady-state solve times to the JSON")
      ->capture_default_str();
  command->callback([arguments, &exit_status] {
    const SolveOptions options = solve_options(*arguments);
    require_known_method(arguments->method);
    const ProblemFile file = load_problem_file(arguments->problem_path);
    for (const std::string& warning : file.warnings)
      std::cerr << "toptraj: warning: " << arguments->problem_path << ": " << warning << "\n";

    const SolveResult result = solve(file.problem, arguments->method, options);
    std::vector<double> repeated_ms;
    for (int run = 1; run < arguments->repeat; ++run) repeated_ms.push_back(solve(file.problem, arguments->method, options).solve_time_ms);
    if (!arguments->samples_path.empty()) {
      if (result.is_usable())
        write_samples(result.trajectory, arguments->time_step, arguments->samples_path);
      else
        std::cerr << "toptraj: --samples: not written, the method found no valid trajectory\n";
    }
    std::string line = result_to_json(file.problem, result);
    if (!repeated_ms.empty()) line = with_repeat_times(line, result.solve_time_ms, repeated_ms);
    std::cout << line << std::endl;
    exit_status = result.is_usable() ? kValidTrajectory : kNoValidTrajectory;
  });
}

}  // namespace toptraj::cli
