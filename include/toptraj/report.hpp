#pragma once
// Comparison reports: every method on every problem (in parallel over problems), one row per
// (problem, method), summaries per problem set, and the files of `toptraj report`:
// index.html (self-contained, inline SVG plots), report.md, results.csv and results.json.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "toptraj/problem.hpp"
#include "toptraj/solve.hpp"

namespace toptraj {

/// A problem to report on and the set it belongs to (normally the folder its file is in).
struct ReportProblem {
  std::string set;          ///< e.g. "seed", "robots"
  Problem problem;          ///< its name labels the rows; must be unique within the set for readable output
  std::string description;  ///< shown under the problem's heading, may be empty
};

/// Options of run_report().
struct ReportOptions {
  std::vector<std::string> methods;             ///< empty means every method of available_methods()
  int threads = 0;                              ///< worker threads over problems; 0 means all cores
  SolveOptions solve;                           ///< passed to every method
  std::string reference_method = "blend-opt";   ///< durations are compared with this method's
};

/// Every method's result on one problem.
struct ProblemResults {
  ReportProblem input;
  std::vector<SolveResult> results;  ///< one per method, in ReportData::methods order
};

/// What run_report() computed; the order of `problems` is the input order, whatever the thread count.
struct ReportData {
  std::vector<std::string> methods;
  std::string reference_method;
  std::vector<ProblemResults> problems;
};

/// Called after each finished problem with (problems done, problems in total), from the worker threads
/// (one call at a time).
using ReportProgress = std::function<void(int done, int total)>;

/// Runs every method on every problem on a pool of std::threads, results placed by index.
/// blend-opt runs with measure_cold_start so that warm and cold iteration counts can be compared.
/// The Ipopt back-end (MUMPS) is not thread-safe, so Ipopt solves are serialized; everything else runs in
/// parallel. Throws std::invalid_argument naming the method when a method is unknown, or when threads < 0.
ReportData run_report(std::vector<ReportProblem> problems, const ReportOptions& options,
                      const ReportProgress& progress = {});

/// One (problem, method) line of results.csv / results.json. Non-finite numbers mean "not available".
struct ReportRow {
  std::string set;
  std::string problem;
  std::string method;
  int joint_count = 0;
  int waypoint_count = 0;
  std::string termination;                ///< "success", "fallback" or "failure"
  std::string status;                     ///< "ok", "fallback: ...", or why it failed
  double duration = 0.0;                  ///< [s] NaN when the method failed
  double duration_ratio = 0.0;            ///< duration / the reference method's duration; NaN if either failed
  double max_velocity_ratio = 0.0;        ///< max |qd_j| / vmax_j by the exact check; NaN on failure
  double max_acceleration_ratio = 0.0;    ///< max |qdd_j| / amax_j by the exact check; NaN on failure
  double max_jerk_ratio = 0.0;            ///< max |qddd_j| / jmax_j by the exact check; NaN on failure or without a jerk limit
  double max_acceleration_jump = 0.0;     ///< [rad/s^2] largest acceleration step (breakpoints and ends); NaN on failure
  double max_deviation = 0.0;             ///< [rad] largest waypoint deviation by the exact check; NaN on failure
  double max_path_deviation = 0.0;        ///< [rad] distance from the waypoints' polyline (bound); NaN on failure
  double solve_time_ms = 0.0;             ///< [ms] wall-clock, without blend-opt's extra cold run (a timing column)
  int nlp_iterations = 0;                 ///< NlpStatistics::iterations; 0 for closed-form methods
  int warm_iterations = -1;               ///< -1 when not run
  int cold_iterations = -1;               ///< -1 when not run
};

/// The rows, problem by problem, methods in ReportData::methods order.
std::vector<ReportRow> report_rows(const ReportData& data);

/// One method's figures over one problem set.
struct MethodSummary {
  std::string method;
  int problem_count = 0;
  int success_count = 0;
  int fallback_count = 0;
  int failure_count = 0;
  int ratio_count = 0;                ///< problems where this method and the reference both gave a duration
  double geometric_mean_ratio = 0.0;  ///< of duration_ratio over those problems; NaN when ratio_count == 0
  double median_solve_time_ms = 0.0;  ///< [ms] over every problem of the set, failures included
  double median_warm_iterations = 0.0;  ///< NLP iterations warm-started; NaN when the method ran no NLP
  double median_cold_iterations = 0.0;  ///< NLP iterations cold-started; NaN when not measured
  bool exact_passage = false;           ///< a valid trajectory on every problem, each through every waypoint (1e-9 rad)
  double max_path_deviation = 0.0;      ///< [rad] largest over the set; NaN when the method has no valid trajectory
};

/// The summary of one problem set.
struct SetSummary {
  std::string set;
  int problem_count = 0;
  std::vector<MethodSummary> methods;  ///< in the order of `methods`
  /// Among the methods with a duration ratio on every problem of the set, the smallest geometric mean ratio:
  /// of those with exact passage, and of all (every valid trajectory keeps the tolerance). Empty when none.
  std::string fastest_exact_method;
  std::string fastest_method;
};

/// Summaries per set, sets in order of first appearance in `rows`.
std::vector<SetSummary> summarize_sets(const std::vector<ReportRow>& rows, const std::vector<std::string>& methods);

/// The explanation of each method shown in reports.
struct MethodExplanation {
  std::string method;
  std::string text;  ///< plain text (Markdown inline code kept as `...`)
};

/// The first paragraph of each method's section ("## name") in the methods document, for every name in
/// `methods`; a method without a section gets its available_methods() summary. When `document` is empty,
/// docs/methods.md of the source tree this library was built from is read, if it exists.
std::vector<MethodExplanation> method_explanations(const std::vector<std::string>& methods,
                                                   const std::filesystem::path& document = {});

/// results.csv: a header line, then one line per row (RFC 4180 quoting; empty field for non-finite numbers).
std::string report_csv(const std::vector<ReportRow>& rows);

/// results.json: {"reference_method", "methods", "summaries": [...], "rows": [...]}; each row holds the keys
/// of result_to_json() plus set, problem, duration_ratio.
std::string report_json(const ReportData& data, const std::vector<ReportRow>& rows,
                        const std::vector<SetSummary>& summaries);

/// report.md: the summary per set, then one table of the methods per problem.
std::string report_markdown(const ReportData& data, const std::vector<ReportRow>& rows,
                            const std::vector<SetSummary>& summaries,
                            const std::vector<MethodExplanation>& explanations);

/// index.html: self-contained (inline CSS and SVG, no script, no network), well-formed, with per problem a
/// table of the methods, position/velocity/acceleration plots of the reference and the best closed-form
/// method with the limits drawn, a bar chart of durations and, for 2-joint problems, the joint-space path.
std::string report_html(const ReportData& data, const std::vector<ReportRow>& rows,
                        const std::vector<SetSummary>& summaries,
                        const std::vector<MethodExplanation>& explanations);

/// Writes index.html, report.md, results.csv and results.json into `directory` (created if needed).
/// Throws std::runtime_error naming the file when one cannot be written.
void write_report(const ReportData& data, const std::filesystem::path& directory,
                  const std::filesystem::path& methods_document = {});

}  // namespace toptraj
