// toptraj_soak: the soak of docs/reliability.md. Examples:
//   toptraj_soak --count 1000000 --nlp-stride 10 --threads 2 --log soak.jsonl   (resumable; prints Markdown)
//   toptraj_soak --methods blend-fixed,blend --stride blend-fixed=10 ...         (chosen methods and subsets)
//   toptraj_soak --shard 0/4 ...                                                  (chunks 0, 4, 8, ...)
//   toptraj_soak --report a.jsonl b.jsonl                                         (merge logs, print Markdown)
//   toptraj_soak --seed 1 --problem 1234 [--methods blend-opt]                    (one problem: file and results)
//   toptraj_soak --max-time 300 ...                  (the NLP methods' wall-clock budget per solve, default 30 s)
// Exit status: 0 no violation, 1 a violation, 2 bad arguments.

#include <charconv>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "soak/soak_run.hpp"
#include "toptraj/problem_file.hpp"
#include "toptraj/solve.hpp"

namespace {

using toptraj::soak::SoakOptions;

template <typename Number>
Number parse(const std::string& text, const std::string& flag) {
  Number value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) throw std::invalid_argument(flag + ": expected a number, got '" + text + "'");
  return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (std::size_t end; (end = text.find(separator, begin)) != std::string::npos; begin = end + 1) parts.push_back(text.substr(begin, end - begin));
  parts.push_back(text.substr(begin));
  return parts;
}

int show_problem(const SoakOptions& options, std::int64_t index) {
  const toptraj::soak::SoakProblem drawn = toptraj::soak::draw_soak_problem(options.seed, index);
  std::cout << toptraj::problem_to_json(drawn.problem, "soak problem, kind " + std::string(toptraj::soak::kind_name(drawn.kind))) << "\n";
  toptraj::soak::Tally tally;
  toptraj::SolveOptions solve_options;
  solve_options.max_solve_time = options.max_solve_time;
  for (const std::string& method : toptraj::soak::soak_methods(options)) {
    const std::optional<toptraj::SolveResult> result = toptraj::soak::soak_one(drawn, index, method, tally, solve_options);
    if (result)  // a throw is in the tally's notable problems
      std::cout << method << ": " << result->status << " (duration " << result->trajectory.duration() << " s, solve "
                << 1e-3 * result->solve_time_ms << " s)\n";
  }
  std::cout << toptraj::soak::tally_markdown(tally);
  return tally.violations() == 0 ? 0 : 1;
}

int run(int argc, char** argv) {
  SoakOptions options;
  options.progress = true;
  std::vector<std::filesystem::path> reports;
  std::int64_t problem = -1;
  for (int a = 1; a < argc; ++a) {
    const std::string flag = argv[a];
    if (flag == "--report") {
      while (a + 1 < argc) reports.emplace_back(argv[++a]);
      continue;
    }
    if (a + 1 >= argc) throw std::invalid_argument(flag + ": missing value");
    const std::string value = argv[++a];
    if (flag == "--seed") options.seed = parse<std::uint64_t>(value, flag);
    else if (flag == "--count") options.count = parse<std::int64_t>(value, flag);
    else if (flag == "--nlp-stride") options.nlp_stride = parse<int>(value, flag);
    else if (flag == "--methods") options.methods = split(value, ',');
    else if (flag == "--stride") {  // METHOD=N: that method on one block of problems in N
      const std::vector<std::string> parts = split(value, '=');
      if (parts.size() != 2) throw std::invalid_argument("--stride: expected METHOD=N, got '" + value + "'");
      options.method_strides[parts[0]] = parse<int>(parts[1], flag);
    }
    else if (flag == "--threads") options.threads = parse<int>(value, flag);
    else if (flag == "--chunk-size") options.chunk_size = parse<int>(value, flag);
    else if (flag == "--log") options.log = value;
    else if (flag == "--max-time") options.max_solve_time = parse<double>(value, flag);
    else if (flag == "--problem") problem = parse<std::int64_t>(value, flag);
    else if (flag == "--shard") {
      const std::vector<std::string> parts = split(value, '/');
      if (parts.size() != 2) throw std::invalid_argument("--shard: expected K/N, got '" + value + "'");
      options.shard_index = parse<int>(parts[0], flag);
      options.shard_count = parse<int>(parts[1], flag);
    } else {
      throw std::invalid_argument("unknown flag " + flag);
    }
  }
  if (!(options.max_solve_time > 0.0) || !std::isfinite(options.max_solve_time))
    throw std::invalid_argument("--max-time: must be a finite number of seconds > 0");
  if (options.count < 1 || options.nlp_stride < 1 || options.threads < 1 || options.chunk_size < 1 || options.shard_count < 1 ||
      options.shard_index < 0 || options.shard_index >= options.shard_count)
    throw std::invalid_argument("--count, --nlp-stride, --threads, --chunk-size must be >= 1 and --shard K/N needs 0 <= K < N");
  for (const auto& [method, stride] : options.method_strides)
    if (!toptraj::is_known_method(method) || stride < 1) throw std::invalid_argument("--stride: unknown method or N < 1: " + method);
  for (const std::string& method : options.methods)
    if (!toptraj::is_known_method(method)) throw std::invalid_argument("--methods: unknown method '" + method + "'");
  if (problem >= 0) return show_problem(options, problem);
  const toptraj::soak::Tally tally = reports.empty() ? toptraj::soak::run_soak(options) : toptraj::soak::read_soak_logs(reports);
  std::cout << toptraj::soak::tally_markdown(tally);
  return tally.violations() == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::invalid_argument& error) {
    std::cerr << "toptraj_soak: " << error.what() << "\n";
    return 2;
  }
}
