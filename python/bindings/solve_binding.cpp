// toptraj.solve() and what it returns: Result with its Termination, exact Check and NlpStatistics; methods().

#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "model/number_format.hpp"
#include "toptraj/result_json.hpp"
#include "toptraj/solve.hpp"

namespace toptraj::python {
namespace {

/// What solve() returns: the C++ result and the problem it answers (the JSON line names it).
struct PythonResult {
  std::shared_ptr<PythonProblem> problem;
  SolveResult result;

  bool has_trajectory() const { return result.trajectory.piece_count() > 0; }
};

std::shared_ptr<PythonResult> solve_problem(std::shared_ptr<PythonProblem> problem, const std::string& method,
                                            const std::string& solver, int max_iterations, double max_solve_time,
                                            bool warm_start, bool measure_cold_start, double blend_fixed_half_time) {
  if (!is_known_method(method))
    throw py::value_error("method: unknown method '" + method + "' (known: " + known_methods() + ")");
  SolveOptions options;
  options.nlp_solver = nlp_solver(solver);
  if (max_iterations < 1) throw py::value_error("max_iterations: must be >= 1, got " + std::to_string(max_iterations));
  options.max_iterations = max_iterations;
  require_positive(max_solve_time, "max_solve_time");
  options.max_solve_time = max_solve_time;
  options.warm_start = warm_start;
  options.measure_cold_start = measure_cold_start;
  require_positive(blend_fixed_half_time, "blend_fixed_half_time");
  options.blend_fixed_half_time = blend_fixed_half_time;

  auto answer = std::make_shared<PythonResult>();
  answer->problem = std::move(problem);
  {
    py::gil_scoped_release release;  // other Python threads run while this one solves
    answer->result = solve(answer->problem->problem, method, options);
  }
  return answer;
}

/// A figure of an NLP run that did not happen (-1) is None, as null in the command's JSON.
template <typename Number>
std::optional<Number> measured(Number value) {
  if (value < 0) return std::nullopt;
  return value;
}

std::optional<int> joint_index(int index) {
  if (index < 0) return std::nullopt;
  return index;
}

void bind_check(py::module_& module) {
  py::class_<TrajectoryCheck, std::shared_ptr<TrajectoryCheck>>(module, "Check", R"doc(
What the exact check measured on a trajectory, from its polynomial pieces (roots of the derivatives, never
sampling). Ratios are |value| / limit: at most 1 (within 1e-9) when the trajectory is valid.
)doc")
      .def_readonly("max_velocity_ratio", &TrajectoryCheck::max_velocity_ratio,
                    "Max over joints and time of |qd_j| / velocity_j.")
      .def_readonly("max_acceleration_ratio", &TrajectoryCheck::max_acceleration_ratio,
                    "Max over joints and time of |qdd_j| / acceleration_j.")
      .def_property_readonly(
          "max_jerk_ratio",
          [](const TrajectoryCheck& self) {
            return std::isnan(self.max_jerk_ratio) ? std::nullopt : std::optional<double>(self.max_jerk_ratio);
          },
          "Max over joints and time of |jerk_j| / jerk limit_j; None when the problem has no jerk limit.")
      .def_property_readonly(
          "worst_velocity_joint", [](const TrajectoryCheck& self) { return joint_index(self.worst_velocity_joint); },
          "The joint of max_velocity_ratio (None when no joint moves).")
      .def_property_readonly(
          "worst_acceleration_joint",
          [](const TrajectoryCheck& self) { return joint_index(self.worst_acceleration_joint); },
          "The joint of max_acceleration_ratio (None when no joint accelerates).")
      .def_property_readonly(
          "worst_jerk_joint", [](const TrajectoryCheck& self) { return joint_index(self.worst_jerk_joint); },
          "The joint of max_jerk_ratio (None without a jerk limit).")
      .def_readonly("max_position_jump", &TrajectoryCheck::max_position_jump, "Largest jump [rad] at a breakpoint.")
      .def_readonly("max_velocity_jump", &TrajectoryCheck::max_velocity_jump, "Largest jump [rad/s] at a breakpoint.")
      .def_readonly("max_acceleration_jump", &TrajectoryCheck::max_acceleration_jump,
                    "Largest step [rad/s^2] at a breakpoint or an end (from and to zero acceleration): a violation "
                    "with a jerk limit, reported otherwise (bang-coast-bang profiles step by design).")
      .def_readonly("start_position_error", &TrajectoryCheck::start_position_error,
                    "Euclidean distance [rad] of the start from the first waypoint.")
      .def_readonly("start_velocity_error", &TrajectoryCheck::start_velocity_error,
                    "Euclidean error [rad/s] of the start velocity.")
      .def_readonly("end_position_error", &TrajectoryCheck::end_position_error,
                    "Euclidean distance [rad] of the end from the last waypoint.")
      .def_readonly("end_velocity_error", &TrajectoryCheck::end_velocity_error,
                    "Euclidean error [rad/s] of the end velocity.")
      .def_property_readonly(
          "waypoint_deviations", [](const TrajectoryCheck& self) { return read_only(to_array(self.waypoint_deviations)); },
          "Distance [rad] from each waypoint to the trajectory: N values, 0 for the first and last.")
      .def_readonly("max_deviation", &TrajectoryCheck::max_deviation,
                    "Largest distance [rad] from an interior waypoint to the trajectory (at most the tolerance).")
      .def_readonly("max_path_deviation", &TrajectoryCheck::max_path_deviation,
                    "Upper bound [rad] on the trajectory's largest distance from the waypoints' polyline (docs/methods.md).")
      .def("__repr__", [](const TrajectoryCheck& self) {
        return "<toptraj.Check velocity ratio " + detail::format_number(self.max_velocity_ratio) +
               ", acceleration ratio " + detail::format_number(self.max_acceleration_ratio) + ", deviation " +
               detail::format_number(self.max_deviation) + ">";
      });
}

void bind_nlp_statistics(py::module_& module) {
  py::class_<NlpStatistics, std::shared_ptr<NlpStatistics>>(module, "NlpStatistics",
                                                           "What an NLP run reported (zeros and None for closed-form methods).")
      .def_readonly("iterations", &NlpStatistics::iterations, "Solver iterations behind the result (see NlpStatistics::iterations in toptraj/solve.hpp).")
      .def_property_readonly(
          "warm_iterations", [](const NlpStatistics& self) { return measured(self.warm_iterations); },
          "Iterations of the warm-started run; None when not run.")
      .def_property_readonly(
          "cold_iterations", [](const NlpStatistics& self) { return measured(self.cold_iterations); },
          "Iterations of the cold-started run (measure_cold_start=True); None when not run.")
      .def_property_readonly(
          "warm_solve_time_ms", [](const NlpStatistics& self) { return measured(self.warm_solve_time_ms); },
          "Wall-clock time [ms] of the warm-started run; None when not run.")
      .def_property_readonly(
          "cold_solve_time_ms", [](const NlpStatistics& self) { return measured(self.cold_solve_time_ms); },
          "Wall-clock time [ms] of the cold-started run; None when not run.")
      .def_property_readonly(
          "warm_start_duration", [](const NlpStatistics& self) { return measured(self.warm_start_duration); },
          "Duration [s] of the warm start; None when not run.")
      .def_property_readonly(
          "solver", [](const NlpStatistics& self) { return self.solver.empty() ? py::object(py::none()) : py::object(py::str(self.solver)); },
          "The NLP back-end whose run was used, 'ipopt' or 'nlopt'; None without an NLP run.")
      .def("__repr__", [](const NlpStatistics& self) {
        return "<toptraj.NlpStatistics " + std::to_string(self.iterations) + " iterations>";
      });
}

void bind_result(py::module_& module) {
  py::class_<PythonResult, std::shared_ptr<PythonResult>>(module, "Result", R"doc(
The answer of one method on one problem, as the ``toptraj solve`` command prints it.

``usable`` is True when ``trajectory`` is valid by the exact check (termination success or fallback).
A method that finds nothing returns ``usable == False`` with ``status`` saying why; it does not raise.
)doc")
      .def_property_readonly(
          "method", [](const PythonResult& self) { return self.result.method; }, "The method's name.")
      .def_property_readonly(
          "status", [](const PythonResult& self) { return self.result.status; },
          "'ok', 'fallback: <why>', or why the method failed.")
      .def_property_readonly(
          "termination", [](const PythonResult& self) { return self.result.termination; }, "How the method ended.")
      .def_property_readonly(
          "usable", [](const PythonResult& self) { return self.result.is_usable(); },
          "True when trajectory is valid by the exact check.")
      .def_property_readonly(
          "duration",
          [](const PythonResult& self) {
            return self.has_trajectory() ? std::optional<double>(self.result.trajectory.duration()) : std::nullopt;
          },
          "Duration [s] of the trajectory; None when the method returned none.")
      .def_property_readonly(
          "trajectory",
          [](const std::shared_ptr<PythonResult>& self) {
            // Shares ownership of this result: the trajectory lives as long as either object.
            return self->has_trajectory() ? std::shared_ptr<Trajectory>(self, &self->result.trajectory) : nullptr;
          },
          "The timed trajectory; None when the method returned none. Valid by the exact check when usable.")
      .def_property_readonly(
          "check",
          [](const std::shared_ptr<PythonResult>& self) {
            return self->has_trajectory() ? std::shared_ptr<TrajectoryCheck>(self, &self->result.check) : nullptr;
          },
          "The exact check of trajectory; None when the method returned none.")
      .def_property_readonly(
          "nlp",
          [](const std::shared_ptr<PythonResult>& self) { return std::shared_ptr<NlpStatistics>(self, &self->result.nlp); },
          "What the NLP reported (blend-opt); zeros and None for closed-form methods.")
      .def_property_readonly(
          "solve_time_ms", [](const PythonResult& self) { return self.result.solve_time_ms; },
          "Wall-clock time [ms] of the method, the exact check excluded.")
      .def_property_readonly(
          "problem", [](const PythonResult& self) { return self.problem; }, "The problem this result answers.")
      .def(
          "to_json", [](const PythonResult& self) { return result_to_json(self.problem->problem, self.result); },
          "The line of JSON that ``toptraj solve`` prints for this result (keys in docs/problem-format.md).")
      .def(
          "to_dict",
          [](const PythonResult& self) {
            return py::module_::import("json").attr("loads")(result_to_json(self.problem->problem, self.result));
          },
          "to_json() as a dict.")
      .def("__repr__", [](const PythonResult& self) {
        std::string text = "<toptraj.Result " + self.result.method + " " +
                           std::string(termination_name(self.result.termination));
        if (self.has_trajectory()) text += " " + detail::format_number(self.result.trajectory.duration()) + " s";
        return text + ": " + self.result.status + ">";
      });
}

}  // namespace

std::string known_methods() {
  std::string known;
  for (const MethodInfo& info : available_methods()) known += (known.empty() ? "" : ", ") + std::string(info.name);
  return known;
}

void require_positive(double value, const char* name) {
  if (!std::isfinite(value) || !(value > 0.0))
    throw py::value_error(std::string(name) + ": must be finite and > 0, got " + detail::format_number(value));
}

NlpSolver nlp_solver(const std::string& solver) {
  if (const std::optional<NlpSolver> named = nlp_solver_named(solver)) return *named;
  throw py::value_error("solver: must be 'auto', 'ipopt' or 'nlopt', got '" + solver + "'");
}

void bind_solve(py::module_& module) {
  py::enum_<Termination>(module, "Termination", "How a method ended.")
      .value("success", Termination::success, "The method's own answer, valid by the exact check.")
      .value("fallback", Termination::fallback,
             "A valid trajectory, but not the method's own answer (e.g. the NLP failed: its warm start is returned).")
      .value("failure", Termination::failure, "No valid trajectory; status says why.");
  bind_check(module);
  bind_nlp_statistics(module);
  bind_result(module);

  const SolveOptions defaults;
  module.def("solve", &solve_problem, py::arg("problem"), py::arg("method") = "blend-opt", py::kw_only(),
             py::arg("solver") = "auto", py::arg("max_iterations") = defaults.max_iterations,
             py::arg("max_solve_time") = defaults.max_solve_time, py::arg("warm_start") = defaults.warm_start,
             py::arg("measure_cold_start") = defaults.measure_cold_start,
             py::arg("blend_fixed_half_time") = defaults.blend_fixed_half_time, R"doc(
Times ``problem`` with ``method`` (see methods()); returns a Result.

Every trajectory it returns usable has passed the exact limit check. A method that finds no valid
trajectory returns a Result with ``usable == False`` and a status saying why; an unknown method or a bad
option raises ValueError. The GIL is released while the method runs, so threads solve in parallel
(blend-opt's Ipopt solves take turns: MUMPS is not thread-safe).

Options:
    solver: blend-opt's NLP back-end, 'auto' (SLSQP on small problems from a near-optimal start, else Ipopt), 'ipopt' or 'nlopt'.
    max_iterations: blend-opt's NLP iteration limit (>= 1).
    max_solve_time: blend-opt's NLP wall-clock limit [s].
    warm_start: blend-opt starts from the closed-form blend laws (False: cold start).
    measure_cold_start: blend-opt also solves cold and reports its iterations in nlp.cold_iterations.
    blend_fixed_half_time: blend-fixed's predefined blend time [s] on each side of a waypoint.
)doc");

  module.def(
      "methods",
      [](bool jerk_limited) {
        py::dict methods;
        for (const MethodInfo& info : available_methods())
          if (!jerk_limited || info.meets_jerk_limits)
            methods[py::str(info.name.data(), info.name.size())] = py::str(info.summary.data(), info.summary.size());
        return methods;
      },
      py::arg("jerk_limited") = false, R"doc(
Every method's name and one line on what it does, in a fixed order.

With jerk_limited=True only the methods that can meet a jerk limit (continuous acceleration, zero at both
ends); the others answer a jerk-limited problem with usable == False.
)doc");
}

}  // namespace toptraj::python
