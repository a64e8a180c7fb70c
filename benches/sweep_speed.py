"""Sweep speed: runs per second of the robustness study's grid, locally and on a Dask cluster.

Run by hand, not by the tests, with a release build of dsmc and dask[distributed]:

    python3 -m venv /tmp/sweepvenv && /tmp/sweepvenv/bin/pip install ".[dask]"
    /tmp/sweepvenv/bin/python benches/sweep_speed.py

The grid is ``python -m dsmc robustness``'s: every controller of ``compare`` (the paper's, the
baselines) on pendulums drawn with masses and length within +-30 % and the disturbance scaled by
0..3 (seed 0), the paper's pendulum as the model, 10 s sampled at 1 kHz, metrics only. Timed, in
one process, one after the other:

- ``sweep(..., threads=1)`` and ``sweep(..., threads=2)``: the local sweep (rayon threads);
- ``sweep(..., executor=client.get_executor(pure=False), threads=1)`` on a
  ``LocalCluster(n_workers=2, threads_per_worker=1, processes=True)``: the grid cut into chunks
  (``--chunks``), each a one-thread local sweep in a worker process, pickled there and back. The
  cluster is started once, before timing (its start-up is printed apart), and one untimed sweep
  warms the workers (imports).

Each configuration is checked to give the local result bit for bit before it is timed. Timing is
``time.perf_counter`` around each sweep, ``--repeats`` times; the table gives the median and the
range. On a shared machine the numbers move with the load: compare rows of one invocation.

``--sweeps N`` times nothing: it runs the one-thread local sweep N times and exits, for instruction
counts (a process with N = 1 less one with N = 0, over the grid's runs x 10,001 samples):

    valgrind --tool=callgrind python benches/sweep_speed.py --runs 20 --sweeps 1   # and --sweeps 0
"""

from __future__ import annotations

import argparse
import statistics
import time

import dsmc
from dsmc.studies import robustness
from dsmc.studies.compare import CONTROLLERS


def paper_grid(runs: int):
    """The paper's study `runs` times: its controller (the paper's law, T = 1 s) on its pendulum,
    10 s sampled at 1 kHz, metrics only."""
    options = dict(horizon=10.0, dt=1e-3, mode="sampled", after=2.0)
    return [dsmc.Controller.paper(1.0)], [dsmc.InvertedPendulum()] * runs, options


def grid(runs: int):
    """The robustness study's controllers and `runs` drawn pendulums, and sweep's keywords."""
    settings = robustness.RobustnessSettings(runs=runs)
    controllers = [c.make(settings.compare_settings()) for c in CONTROLLERS]
    plants = robustness.plants(robustness.sample(settings))
    options = dict(
        horizon=settings.horizon, dt=settings.dt, model=dsmc.InvertedPendulum.paper(), mode=settings.mode,
        acceleration=settings.acceleration, after=settings.after, band=settings.band, cutoff_hz=settings.cutoff_hz,
    )
    return controllers, plants, options


def timed(run, repeats: int) -> list[float]:
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        seconds.append(time.perf_counter() - start)
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=100, help="pendulums drawn (runs = controllers x pendulums)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--chunks", type=int, default=8, help="chunks of the grid on the cluster")
    parser.add_argument(
        "--grid", choices=("robustness", "paper"), default="robustness",
        help="robustness: the robustness study's grid (default); paper: the paper's study --runs times",
    )
    parser.add_argument("--no-cluster", action="store_true", help="time the local sweep only")
    parser.add_argument("--sweeps", type=int, help="run the one-thread local sweep this many times, time nothing")
    args = parser.parse_args()

    controllers, plants, options = (paper_grid if args.grid == "paper" else grid)(args.runs)
    sweep = lambda **kw: dsmc.sweep(controllers, plants, dsmc.Sine.paper(), (0.5, -1.0), **options, **kw)  # noqa: E731
    if args.sweeps is not None:
        for _ in range(args.sweeps):
            sweep(threads=1)
        return
    local = sweep(threads=1)
    rows = [("local sweep, threads=1", lambda: sweep(threads=1)), ("local sweep, threads=2", lambda: sweep(threads=2))]
    assert sweep(threads=2) == local

    if args.no_cluster:
        report(controllers, plants, args, None, [(name, timed(run, args.repeats)) for name, run in rows])
        return
    from distributed import Client, LocalCluster

    start = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    startup = time.perf_counter() - start
    with cluster, client:
        # pure=False: Dask would otherwise recognise a repeat's chunks (same pickled arguments, so
        # the same keys) and hand back the results it still holds, timing nothing.
        executor = client.get_executor(pure=False)
        on_cluster = lambda: sweep(executor=executor, chunks=args.chunks, threads=1)  # noqa: E731
        assert on_cluster() == local  # also warms the workers
        rows.append((f"LocalCluster, 2 workers x 1 thread, {args.chunks} chunks", on_cluster))
        results = [(name, timed(run, args.repeats)) for name, run in rows]
    report(controllers, plants, args, startup, results)


def report(controllers, plants, args, startup: float | None, results) -> None:
    total = len(controllers) * len(plants)
    cluster = "" if startup is None else f"; cluster start-up {startup:.1f} s (not timed below)"
    print(f"{args.grid} grid: {len(controllers)} controllers x {len(plants)} pendulums = {total} runs of 10 s at 1 kHz, "
          f"metrics only; {args.repeats} repeats{cluster}")
    print(f"{'configuration':<48} {'median s':>9} {'runs/s':>9}  range runs/s")
    rate = {}
    for name, seconds in results:
        median = statistics.median(seconds)
        rate[name] = total / median
        print(f"{name:<48} {median:>9.3f} {total / median:>9.0f}  {total / max(seconds):.0f} .. {total / min(seconds):.0f}")
    two, one = rate["local sweep, threads=2"], rate["local sweep, threads=1"]
    print(f"target >= 1,500 runs/s with 2 threads: {two:,.0f}, {'met' if two >= 1500 else 'MISSED'}")
    print(f"target >= 1.8x from 1 to 2 threads: {two / one:.2f}x, {'met' if two / one >= 1.8 else 'MISSED'}")


if __name__ == "__main__":
    main()
