"""Every row of docs/benchmarks.md as a ratio to the C port of the study, in one interleaved run.

Run by hand with a release build of dsmc (and a C compiler):

    .venv/bin/maturin develop --release && .venv/bin/python benches/ratios.py
    bash benches/venv-at.sh b376f6f /tmp/b376f6f    # a venv with the build at which issue 23 was filed
    .venv/bin/python benches/ratios.py --against /tmp/b376f6f/bin/python   # A/B (repeatable)

The study is the paper's: 10 s sampled at 1 kHz (10,001 samples), the pendulum of eq. (29) with its
disturbance, x1d = 0.5 sin t, T = 1 s, an RK4 plant step per sample with u held, the measured x2'.
Each round times every row once, one after the other, in this order (the rows in a worker process
of this script, the C port in a child):

- the C port (benches/c/study.c, compiled here with -O3 -ffp-contract=off as
  benches/count-instructions.sh does): `--runs` runs in a child process, its CPU time (user +
  system) less that of a child that runs none, per run; then the same for its all-signal build
  (-DRECORD_ALL: every signal simulate records, one array per signal, as simulate writes them);
- dsmc-core's own loop (the study bench's, compiled in the extension), the thread's CPU time;
- ``dsmc.simulate(mode="sampled")``, every signal recorded, and recording t, x, u and e only;
- the core's loop and ``dsmc.simulate`` in continuous mode (RK4 of controller and plant together);
- the Python step loop (``Controller.step`` + ``InvertedPendulum.step`` each sample, the README's);
- ``dsmc.sweep`` of one run (wall clock: the latency a caller sees, ``tune`` once per generation);
- ``dsmc.sweep`` of the robustness study's grid (5 controllers x 100 pendulums), one thread (the
  process's CPU time per run) and two (runs per second, wall clock).

With ``--against PYTHON`` (repeatable) another interpreter (another venv with another build of dsmc)
runs the same rows in a worker process, each row next to this one's (the builds taking turns going
first), so that all builds see the same load; the report adds its medians and this build's speed-up
over it. Times are medians over
``--rounds`` rounds; the "x C port" column is the median over rounds of the row's time over the C
port's time in the same round, and "x all-signal port" the same against the all-signal build: the
like-for-like reference of ``simulate`` with every signal recorded. No assertion here: a benchmark reports, the tests check results.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SAMPLES = 10_001


def c_port(directory: Path, *defines: str) -> Path:
    """The C port, compiled into `directory` with `defines` (e.g. -DRECORD_ALL)."""
    binary = directory / ("c-port" + "".join(defines))
    subprocess.run(
        [os.environ.get("CC", "cc"), "-O3", "-ffp-contract=off", "-std=c11", "-D_DEFAULT_SOURCE", *defines,
         str(HERE / "c" / "study.c"), "-o", str(binary), "-lm"],
        check=True,
    )
    return binary


def per_run(binary: Path, runs: int) -> float:
    """CPU seconds of one run of the study in `binary`, start-up excluded."""
    idle = child_cpu([str(binary), "0"])
    return (child_cpu([str(binary), str(runs)]) - idle) / runs


def child_cpu(command: list[str]) -> float:
    """CPU seconds (user + system) of a child process running `command`."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


class Rows:
    """The rows timed by this interpreter's dsmc; each call returns seconds per run."""

    def __init__(self, runs: int):
        sys.path.insert(0, str(HERE))
        import dsmc
        import python_speed
        import sweep_speed

        self.dsmc, self.runs = dsmc, runs
        self.simulate, self.simulate_some = python_speed.dsmc_simulate, python_speed.dsmc_simulate_some
        self.simulate_continuous = python_speed.dsmc_simulate_continuous
        self.step_loop = python_speed.dsmc_step_loop
        one = sweep_speed.paper_grid(1)
        grid = sweep_speed.grid(100)

        def sweep(setup, **keywords):
            controllers, plants, options = setup
            return dsmc.sweep(controllers, plants, dsmc.Sine.paper(), (0.5, -1.0), **options, **keywords)

        self.sweep_one = lambda: sweep(one, threads=1)
        self.grid = lambda threads: sweep(grid, threads=threads)
        self.grid_runs = len(grid[0]) * len(grid[1])
        for warm in (self.simulate, self.simulate_some, self.sweep_one, lambda: self.grid(1)):
            warm()

    def repeat(self, run, times: int, clock=time.thread_time) -> float:
        seconds = []
        for _ in range(times):
            start = clock()
            run()
            seconds.append(clock() - start)
        return statistics.median(seconds)

    def timed(self, row: str) -> float:
        """`time(row)` with garbage collection off, as timeit times (collected before)."""
        gc.collect()
        gc.disable()
        try:
            return self.time(row)
        finally:
            gc.enable()

    def time(self, row: str) -> float:
        if row == "core loop":
            start = time.thread_time()
            self.dsmc._dsmc._core_study_seconds("sampled", 1e-3, self.runs)
            return (time.thread_time() - start) / self.runs
        if row == "simulate":
            return self.repeat(self.simulate, self.runs)
        if row == "simulate (t, x, u, e)":
            return self.repeat(self.simulate_some, self.runs)
        if row == "core loop (continuous)":
            runs = max(3, self.runs // 4)
            start = time.thread_time()
            self.dsmc._dsmc._core_study_seconds("continuous", 1e-3, runs)
            return (time.thread_time() - start) / runs
        if row == "simulate (continuous)":
            return self.repeat(self.simulate_continuous, max(3, self.runs // 4))
        if row == "step loop":
            return self.repeat(self.step_loop, max(3, self.runs // 10))
        if row == "sweep, one run (wall)":
            return self.repeat(self.sweep_one, self.runs, time.perf_counter)
        if row == "sweep, grid, 1 thread (CPU per run)":
            start = time.process_time()
            self.grid(1)
            return (time.process_time() - start) / self.grid_runs
        if row == "sweep, grid, 2 threads (wall per run)":
            start = time.perf_counter()
            self.grid(2)
            return (time.perf_counter() - start) / self.grid_runs
        raise ValueError(f"no row {row!r}")


ROWS = (
    "core loop",
    "simulate",
    "simulate (t, x, u, e)",
    "core loop (continuous)",
    "simulate (continuous)",
    "step loop",
    "sweep, one run (wall)",
    "sweep, grid, 1 thread (CPU per run)",
    "sweep, grid, 2 threads (wall per run)",
)


def worker(runs: int) -> None:
    """Times the rows named on stdin, one a line, answering each with its seconds as JSON."""
    rows = Rows(runs)
    print(json.dumps({"ready": rows.dsmc.__file__}), flush=True)
    for line in sys.stdin:
        print(json.dumps(rows.timed(line.strip())), flush=True)


class Worker:
    """This script's --worker in the interpreter `python`: it times the rows it is sent."""

    def __init__(self, python: str, runs: int):
        self.process = subprocess.Popen(
            [python, __file__, "--worker", "--runs", str(runs)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, cwd=HERE.parent,
        )
        self.dsmc = json.loads(self.process.stdout.readline())["ready"]

    def time(self, row: str) -> float:
        self.process.stdin.write(row + "\n")
        self.process.stdin.flush()
        return json.loads(self.process.stdout.readline())

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()


def duration(seconds: float) -> str:
    return f"{seconds * 1e3:.3f} ms" if seconds >= 1e-4 else f"{seconds * 1e6:.1f} µs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--runs", type=int, default=40, help="runs of the study per row and round (default 40)")
    parser.add_argument("--against", metavar="PYTHON", action="append", default=[],
                        help="another interpreter whose dsmc runs the same rows (repeatable)")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.runs)
        return

    with tempfile.TemporaryDirectory() as directory:
        binary, all_signals = c_port(Path(directory)), c_port(Path(directory), "-DRECORD_ALL")
        # Every build runs in a worker process of the same making, so that none has the
        # driver's objects and imports in its heap.
        workers = [Worker(python, args.runs) for python in (sys.executable, *args.against)]
        times: dict[str, list[float]] = {row: [] for row in ("C port", "C port (all signals)")}
        builds: list[dict[str, list[float]]] = [{row: [] for row in ROWS} for _ in workers]
        for round_ in range(args.rounds):
            times["C port"].append(per_run(binary, args.runs))
            times["C port (all signals)"].append(per_run(all_signals, args.runs))
            for row in ROWS:
                # The builds take turns going first, so that none gains from its place.
                shift = round_ % len(workers)
                for index in (*range(shift, len(workers)), *range(shift)):
                    builds[index][row].append(workers[index].time(row))
            print(f"round {round_ + 1} of {args.rounds} done", file=sys.stderr, flush=True)
        for worker_ in workers:
            worker_.close()
    times.update(builds[0])

    head = subprocess.run(["git", "-C", str(HERE.parent), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip()
    print(f"repo at {head}; dsmc from {Path(workers[0].dsmc).parent}; load average {os.getloadavg()[0]:.2f};"
          f" {args.rounds} rounds of {args.runs} runs; medians")
    for number, (python, worker_) in enumerate(zip(args.against, workers[1:]), start=1):
        print(f"against {number}: {python} (dsmc from {Path(worker_.dsmc).parent})")
    print()
    header = "| row | per run | × C port | × all-signal port |"
    rule = "| --- | ---: | ---: | ---: |"
    for number in range(1, len(workers)):
        header += f" against {number}: per run | × C port | speed-up over it |"
        rule += " ---: | ---: | ---: |"
    print(header)
    print(rule)
    c, c_all = times["C port"], times["C port (all signals)"]
    for row, values in times.items():
        ratio = statistics.median(v / base for v, base in zip(values, c))
        ratio_all = statistics.median(v / base for v, base in zip(values, c_all))
        line = f"| {row} | {duration(statistics.median(values))} | {ratio:.2f} | {ratio_all:.2f} |"
        for other in builds[1:]:
            if row in other:
                theirs = other[row]
                their_ratio = statistics.median(v / base for v, base in zip(theirs, c))
                speedup = statistics.median(t / v for v, t in zip(values, theirs))
                line += f" {duration(statistics.median(theirs))} | {their_ratio:.2f} | {speedup:.2f}x |"
            else:
                line += " | | |"
        print(line)
    print()
    for name, build in zip(("this build", *(f"against {n}" for n in range(1, len(workers)))), builds):
        grid_wall = statistics.median(build["sweep, grid, 2 threads (wall per run)"])
        print(f"sweep of the robustness grid, 2 threads, {name}: {1 / grid_wall:,.0f} runs/s")


if __name__ == "__main__":
    main()
