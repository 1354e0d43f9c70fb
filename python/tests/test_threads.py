"""solve() from many Python threads: the answers are those of a serial run, bit for bit, and solve() releases the GIL.

Correctness only, no timing: how much faster two threads are depends on the machine's load and belongs in a
benchmark. The first test has several threads solve different problems with every method at once, each thread
in its own order, and compares every answer with the serial one (status, duration, breakpoints, every
coefficient, the exact check's figures, the NLP iterations). The second shows that the GIL is released: while
one thread is inside solve(), another Python thread makes progress, which is impossible while the first holds
the GIL. (The C++ program concurrency_test does the same as the first with more problems, and under
ThreadSanitizer in `ctest -L long`.)
"""

import threading

import numpy as np

import toptraj
from conftest import LONG_TESTS

THREADS = 4


def random_problems(count: int) -> list[toptraj.Problem]:
    """Seeded random walks of 1 to 6 joints and 3 to 9 waypoints, with and without a tolerance."""
    rng = np.random.default_rng(4602)
    problems = []
    for index in range(count):
        joints = int(rng.integers(1, 7))
        waypoints = np.cumsum(rng.uniform(-0.5, 0.5, size=(int(rng.integers(3, 10)), joints)), axis=0)
        problems.append(toptraj.Problem(waypoints, velocity=rng.uniform(0.5, 3.0, size=joints),
                                        acceleration=rng.uniform(2.0, 20.0, size=joints),
                                        tolerance=[0.0, 1e-3, 0.05][index % 3], name=f"walk-{index}"))
    return problems


def answer(problem: toptraj.Problem, method: str) -> tuple:
    """Everything of a result that must not depend on the thread (not the wall-clock times)."""
    result = toptraj.solve(problem, method)
    fields = [result.status, result.termination, result.usable, result.duration, result.nlp.iterations]
    if result.trajectory is not None:
        trajectory = result.trajectory
        fields.append(trajectory.breakpoints.tobytes())
        fields.append(trajectory.waypoint_times.tobytes())
        fields.extend(trajectory.piece_coefficients(piece).tobytes() for piece in range(trajectory.piece_count))
    if result.check is not None:
        fields.extend([result.check.max_velocity_ratio, result.check.max_acceleration_ratio,
                       result.check.max_deviation, result.check.waypoint_deviations.tobytes()])
    return tuple(fields)


def test_threads_solving_different_problems_with_every_method_match_the_serial_run_bit_for_bit():
    jobs = [(problem, method) for problem in random_problems(12 if LONG_TESTS else 4) for method in toptraj.methods()]
    serial = [answer(problem, method) for problem, method in jobs]
    assert any(fields[2] for fields in serial), "no usable answer: the comparison would show nothing"

    parallel = [[None] * len(jobs) for _ in range(THREADS)]
    errors = []
    barrier = threading.Barrier(THREADS)

    def run(thread: int) -> None:
        try:
            barrier.wait()
            # Each thread in its own order, so that different problems and methods run at the same time.
            for index in np.random.default_rng(thread).permutation(len(jobs)).tolist():
                problem, method = jobs[index]
                parallel[thread][index] = answer(problem, method)
        except Exception as error:  # noqa: BLE001 - reported by the main thread
            errors.append(error)

    threads = [threading.Thread(target=run, args=(thread,)) for thread in range(THREADS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not errors, errors
    for thread in range(THREADS):
        for index, (problem, method) in enumerate(jobs):
            assert parallel[thread][index] is not None, f"thread {thread} did not solve job {index}"
            assert parallel[thread][index] == serial[index], f"thread {thread}: {method} on {problem.name} differs"


def test_other_python_threads_run_while_one_solves():
    big = toptraj.Problem(np.cumsum(np.random.default_rng(1).uniform(-0.3, 0.3, size=(8000, 7)), axis=0),
                          velocity=1.0, acceleration=5.0)
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1

    progress = []
    counting = threading.Thread(target=count)
    counting.start()
    try:
        for _ in range(5):
            before = counter[0]
            result = toptraj.solve(big, "trapezoid-stop")
            progress.append(counter[0] - before)
            assert result.usable
    finally:
        stop.set()
        counting.join()
    # Holding the GIL, solve() would leave the counting thread no bytecode to run until it returns.
    assert min(progress) > 0, progress
