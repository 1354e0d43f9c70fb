"""toptraj.solve(), its Result, and toptraj.methods(): what the C++ API and the command give, from Python."""

import json
import math

import pytest

import toptraj
from conftest import run_cli


def test_methods_are_the_commands_with_their_descriptions():
    listed = toptraj.methods()
    command_lines = run_cli("methods").stdout.splitlines()
    assert [line.split()[0] for line in command_lines] == list(listed)
    for line, (name, description) in zip(command_lines, listed.items()):
        assert line[len(name):].strip() == description
    assert {"trapezoid-stop", "blend", "blend-opt", "cubic-spline"} <= set(listed)


def test_the_default_method_is_blend_opt(square_corner):
    result = toptraj.solve(square_corner)
    assert result.method == "blend-opt"
    assert result.termination == toptraj.Termination.success and result.status == "ok" and result.usable
    assert result.nlp.iterations > 0 and result.nlp.warm_iterations == result.nlp.iterations
    assert result.nlp.cold_iterations is None and result.nlp.cold_solve_time_ms is None
    assert math.isclose(result.duration, 3.4681704103055013, rel_tol=1e-9)
    assert result.check.max_deviation <= square_corner.tolerance + 1e-9
    assert result.problem == square_corner


def test_a_closed_form_result_has_its_check_and_no_nlp(square_corner):
    result = toptraj.solve(square_corner, "trapezoid-stop")
    assert result.duration == 4.0  # two rest-to-rest unit moves at limits 1: 2 s each (§3)
    check = result.check
    assert check.max_velocity_ratio == pytest.approx(1.0) and check.max_acceleration_ratio == pytest.approx(1.0)
    assert check.worst_velocity_joint in (0, 1)
    assert check.waypoint_deviations.shape == (3,)
    assert result.nlp.iterations == 0 and result.nlp.warm_iterations is None
    assert result.solve_time_ms >= 0.0


def test_options_reach_the_method(square_corner):
    cold = toptraj.solve(square_corner, "blend-opt", measure_cold_start=True)
    assert cold.nlp.cold_iterations is not None and cold.nlp.cold_iterations > 0
    nlopt = toptraj.solve(square_corner, "blend-opt", solver="nlopt")
    assert nlopt.usable and nlopt.duration == pytest.approx(3.4681704103055013, rel=1e-6)
    # On the square corner itself the cut sets blend-fixed's window whatever the predefined half time (main gave
    # the two durations 1.3e-15 apart); with ten times its acceleration limit the predefined window is the one used:
    # 0.05 s and 0.2 s give 2.15 s and 2.2 s.
    agile = toptraj.Problem([[0, 0], [1, 0], [1, 1]], 1.0, 10.0, tolerance=0.05, name="square-corner-agile")
    short = toptraj.solve(agile, "blend-fixed", blend_fixed_half_time=0.05)
    long = toptraj.solve(agile, "blend-fixed", blend_fixed_half_time=0.2)
    assert short.usable and long.usable
    assert short.duration == pytest.approx(2.15, rel=1e-9) and long.duration == pytest.approx(2.2, rel=1e-9)


def test_a_method_that_finds_nothing_returns_an_unusable_result():
    # Prescribed durations far too short for the limits: cubic-spline keeps them and the exact check rejects it.
    problem = toptraj.Problem([[0, 0], [1, 0], [1, 1]], 1.0, 1.0, durations=[0.1, 0.1])
    result = toptraj.solve(problem, "cubic-spline")
    assert not result.usable and result.termination == toptraj.Termination.failure
    assert result.status.startswith("rejected by the exact check: max_velocity_ratio")
    assert result.check.max_velocity_ratio > 1.0  # what the check measured is still there
    line = json.loads(result.to_json())
    assert line["usable"] is False and line["termination"] == "failure"


def test_bad_arguments_raise_value_error_naming_them(square_corner):
    cases = [
        ({"method": "fastest"}, r"^method: unknown method 'fastest' \(known: trapezoid-stop, "),
        ({"solver": "gurobi"}, r"^solver: must be 'auto', 'ipopt' or 'nlopt', got 'gurobi'$"),
        ({"max_iterations": 0}, r"^max_iterations: must be >= 1, got 0$"),
        ({"max_solve_time": -1.0}, r"^max_solve_time: must be finite and > 0, got -1$"),
        ({"max_solve_time": float("inf")}, r"^max_solve_time: must be finite and > 0, got inf$"),
        ({"blend_fixed_half_time": 0.0}, r"^blend_fixed_half_time: must be finite and > 0, got 0$"),
    ]
    for arguments, message in cases:
        with pytest.raises(ValueError, match=message):
            toptraj.solve(square_corner, **arguments)
    with pytest.raises(TypeError):
        toptraj.solve(square_corner, "blend", tolerance=0.1)  # not an option: a field of the problem


def test_result_reads_well(square_corner):
    result = toptraj.solve(square_corner, "blend")
    assert repr(result).startswith("<toptraj.Result blend success 4.29")
    assert set(result.to_dict()) == set(json.loads(result.to_json()))
    assert str(toptraj.Termination.fallback) == "Termination.fallback"


def test_jerk_limited_problems_are_answered_honestly():
    problem = toptraj.Problem([[0, 0], [1, 0], [1, 1]], velocity=1.0, acceleration=1.0, jerk=2.0, tolerance=0.05)
    quintic = toptraj.solve(problem, "quintic-stop")
    assert quintic.usable, quintic.status
    assert quintic.check.max_jerk_ratio <= 1 + 1e-9 and quintic.check.worst_jerk_joint in (0, 1)
    assert quintic.check.max_acceleration_jump <= 1e-9
    free = toptraj.solve(toptraj.Problem(problem.waypoints, 1.0, 1.0, tolerance=0.05), "quintic-stop")
    assert quintic.duration > free.duration  # jerk 2 rad/s^3 is tighter than the limits alone
    assert free.check.max_jerk_ratio is None and free.check.worst_jerk_joint is None
    assert "quintic-stop" in toptraj.methods(jerk_limited=True)
    for method in toptraj.methods():
        if method not in toptraj.methods(jerk_limited=True):
            assert "cannot meet a jerk limit" in toptraj.solve(problem, method).status
    stepping = toptraj.solve(problem, "trapezoid-stop")
    assert not stepping.usable and stepping.trajectory is None and stepping.duration is None
    assert stepping.status.startswith("trapezoid-stop: cannot meet a jerk limit")
