"""The commands ``compare`` and ``robustness`` of ``python -m dsmc``: the studies beyond the paper."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from dsmc.compare import CONTROLLERS, SCENARIOS, CompareSettings, compare, drift, markdown_table, to_json
from dsmc.robustness import ProgressBar, RobustnessSettings, run, summary
from dsmc.robustness import to_json as robustness_json

__all__ = ["add_commands"]

COMPARE_DEFAULTS = CompareSettings()
ROBUSTNESS_DEFAULTS = RobustnessSettings()

COMPARE_HELP = """\
Runs the paper's adaptive PID dynamic sliding mode controller and four baselines, each with a
paper-like default tuning (conventional SMC with sgn, the same with a boundary layer, super-
twisting, PID), on the paper's pendulum and disturbance from x(0) = [0.5, -1] tracking
x1d = 0.5 sin(t), in three scenarios: (a) the paper's disturbance in continuous time, (b) plus
seeded measurement noise, sampled at 1/dt, (c) sampled at 1/dt without noise.

Writes comparison.md and comparison.json (IAE, ISE, ITAE, RMS and max |e| after --after,
settling time, control energy, max |u|, total variation of u, energy of u above the cutoff),
control_{disturbance,noise,sampled}.png (u of every controller, whole run and a 0.1 s window
where chattering shows), error.png, chi_hat.png, and drift.png: chi^ of the paper's law over
--drift-horizon seconds under the noise, against a dead zone, leakage and a bound."""

ROBUSTNESS_HELP = """\
Monte Carlo over the plant: each of --runs pendulums has its cart mass, pole mass and pole
half-length drawn within +-30 % of the paper's and the paper's disturbance amplitudes scaled
by a factor drawn in [0, 3], while every controller keeps the paper's pendulum as its model.
The runs go in parallel in Rust; the result depends on --seed and --runs only.

Writes robustness.json (settings, drawn parameters, every run's metrics, and per controller
the share of runs within --tolerance and percentiles of the metrics) and robustness.png
(distributions per controller, and the share of runs within a tolerance as it varies)."""


def _out(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", default=argparse.SUPPRESS,
        help="output directory (created if missing)",
    )


def add_commands(commands: Any, formatter: type[argparse.HelpFormatter]) -> None:
    """Adds ``compare`` and ``robustness`` to the subcommands of ``python -m dsmc``; each parser
    sets ``handler`` to the function that runs it."""
    p = commands.add_parser(
        "compare", help="the paper's controller against SMC, super-twisting and PID; chi^ drift",
        description=COMPARE_HELP, formatter_class=formatter,
    )
    _out(p)
    p.add_argument("--seed", type=int, default=COMPARE_DEFAULTS.seed, help="seed of the measurement noise")
    p.add_argument("--horizon", type=float, default=COMPARE_DEFAULTS.horizon, help="simulated time, s")
    p.add_argument(
        "--dt", type=float, default=COMPARE_DEFAULTS.dt,
        help="RK4 step of (a) and sampling period of (b), (c), s",
    )
    p.add_argument(
        "--drift-horizon", type=float, default=COMPARE_DEFAULTS.drift_horizon,
        help="simulated time of the chi^ drift study, s",
    )
    p.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=COMPARE_DEFAULTS.acceleration,
        help="the x2' the paper's controller uses (the baselines use none)",
    )
    p.add_argument("--dpi", type=int, default=150, help="resolution of the PNG files")
    p.set_defaults(handler=_compare)

    p = commands.add_parser(
        "robustness", help="Monte Carlo over masses, length and disturbance with the model fixed",
        description=ROBUSTNESS_HELP, formatter_class=formatter,
    )
    _out(p)
    p.add_argument("--runs", type=int, required=True, default=argparse.SUPPRESS, help="number of pendulums drawn")
    p.add_argument("--seed", type=int, default=ROBUSTNESS_DEFAULTS.seed, help="seed of the draws")
    p.add_argument("--horizon", type=float, default=ROBUSTNESS_DEFAULTS.horizon, help="simulated time, s")
    p.add_argument("--dt", type=float, default=ROBUSTNESS_DEFAULTS.dt, help="sampling period (RK4 step), s")
    p.add_argument(
        "--mode", choices=("continuous", "sampled"), default=ROBUSTNESS_DEFAULTS.mode,
        help="sampled: controllers step every dt; continuous: integrated with the plant by RK4",
    )
    p.add_argument(
        "--tolerance", type=float, default=ROBUSTNESS_DEFAULTS.tolerance,
        help="a run is within tolerance if max |x1 - x1d| for t >= 2 s is at most this, rad",
    )
    p.add_argument("--noise", action="store_true", help="add compare's measurement noise (sampled mode)")
    p.add_argument("--threads", type=int, default=None, help="worker threads (default: one per core)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--dpi", type=int, default=150, help="resolution of the PNG file")
    p.set_defaults(handler=_robustness)


def _compare(args: argparse.Namespace) -> list[Path]:
    """Runs the comparison and the drift study; writes the tables and figures."""
    import matplotlib  # noqa: F401  (fail before simulating when the plot extra is missing)

    from dsmc.study_figures import chi_hat_figure, control_figure, drift_figure, error_figure

    settings = CompareSettings(
        horizon=args.horizon, dt=args.dt, acceleration=args.acceleration, seed=args.seed,
        drift_horizon=args.drift_horizon,
    )
    comparison = compare(settings)
    drift_runs = drift(settings)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for scenario in SCENARIOS:
        path = out / f"control_{scenario.key}.png"
        start = min(5.0, 0.5 * settings.horizon)
        window = (start, min(start + 0.1, settings.horizon))
        control_figure(comparison.runs[scenario.key], scenario.title, window).savefig(path, dpi=args.dpi)
        paths.append(path)
    for name, fig in (
        ("error.png", error_figure(comparison)),
        ("chi_hat.png", chi_hat_figure(comparison)),
        ("drift.png", drift_figure(drift_runs, settings)),
    ):
        fig.savefig(out / name, dpi=args.dpi)
        paths.append(out / name)
    (out / "comparison.md").write_text(markdown_table(comparison))
    table = to_json(comparison, drift_runs)
    (out / "comparison.json").write_text(json.dumps(table, indent=2) + "\n")
    paths += [out / "comparison.md", out / "comparison.json"]
    for path in paths:
        print(path)
    for scenario in SCENARIOS:
        row = comparison.metrics[scenario.key]
        cells = ", ".join(
            f"{c.key} {row[c.key].rms_after:.2g} rad / TV {row[c.key].total_variation_u:.3g} N" for c in CONTROLLERS
        )
        print(f"{scenario.title}: RMS e / TV(u): {cells}")
    chi = table["drift"]["variants"]
    print("chi^ at the end of the drift study: " + ", ".join(f"{k} {v['chi_hat_at'].get(f'{settings.drift_horizon:g}', float('nan')):.3g}" for k, v in chi.items()))
    return paths


def _robustness(args: argparse.Namespace) -> list[Path]:
    """Runs the Monte Carlo study; writes robustness.json and robustness.png."""
    import matplotlib  # noqa: F401

    from dsmc.study_figures import robustness_figure

    settings = RobustnessSettings(
        runs=args.runs, seed=args.seed, horizon=args.horizon, dt=args.dt, mode=args.mode, noise=args.noise,
        tolerance=args.tolerance,
    )
    progress = None if args.no_progress else ProgressBar("robustness")
    study = run(settings, threads=args.threads, progress=progress)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    figure = out / "robustness.png"
    robustness_figure(study).savefig(figure, dpi=args.dpi)
    data = out / "robustness.json"
    data.write_text(json.dumps(robustness_json(study), indent=2) + "\n")
    print(figure)
    print(data)
    shares = summary(study)
    print(
        f"share of runs with max |e| <= {settings.tolerance:g} rad for t >= {settings.after:g} s: "
        + ", ".join(f"{key} {s['within_tolerance']:.0%}" for key, s in shares.items())
    )
    return [figure, data]
