"""``python -m dsmc sample-time``: the sgn laws against the sample time, explicit and implicit.

Conventional SMC, super-twisting and dsmc with ``switching="sign"`` on the paper's pendulum, each
discretized explicitly (the switching term at the sample's sliding variable) and implicitly (the
set-valued term solved per sample on the model: Acary and Brogliato 2010 for SMC and dsmc,
Brogliato, Polyakov and Efimov 2020 for super-twisting), at several sample times.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import dsmc
from dsmc.studies.common import write_json

NAME = "sample-time"
HELP = "classic SMC, super-twisting and dsmc's sgn switching against the sample time, explicit and implicit"
DESCRIPTION = """\
The paper's pendulum (measured acceleration) under conventional SMC (sgn), super-twisting and
dsmc with switching="sign", each with discretization="explicit" and "implicit", sampled at each
of --dt (s) over --horizon s.

Writes sample_time.json (rows: {controller, discretization, dt, max_abs_error_after_2s,
total_variation_u}; a run that fails has null values and its error) and sample_time.<format>
(TV(u) and max |e| against dt, one line per controller and discretization)."""

__all__ = ["CONTROLLERS", "DESCRIPTION", "HELP", "NAME", "SampleTimeSettings", "add_arguments", "main", "run"]

#: The controllers of the study, by name: a constructor taking discretization=.
CONTROLLERS = {
    "smc": lambda d: dsmc.Smc(switching="sign", discretization=d),
    "super-twisting": lambda d: dsmc.SuperTwisting(discretization=d),
    "dsmc-sign": lambda d: dsmc.Controller(switching="sign", discretization=d),
}


@dataclass(frozen=True)
class SampleTimeSettings:
    """The settings of the study; all recorded in sample_time.json."""

    dts: tuple[float, ...] = (1e-4, 1e-3, 5e-3, 1e-2, 2e-2)
    horizon: float = 10.0


def run(settings: SampleTimeSettings) -> list[dict[str, Any]]:
    """One row per controller, discretization and sample time."""
    rows = []
    for name, make in CONTROLLERS.items():
        for discretization in ("explicit", "implicit"):
            for dt in settings.dts:
                row: dict[str, Any] = {"controller": name, "discretization": discretization, "dt": dt}
                try:
                    sim = dsmc.simulate(
                        make(discretization), dsmc.InvertedPendulum.paper(), dsmc.Sine.paper(), [0.5, -1.0],
                        horizon=settings.horizon, dt=dt, mode="sampled", record=["x", "u", "reference"],
                    )
                except dsmc.DsmcError as error:
                    row.update(max_abs_error_after_2s=None, total_variation_u=None, error=str(error))
                else:
                    e = sim.x[:, 0] - sim.reference[:, 0]
                    row["max_abs_error_after_2s"] = float(np.max(np.abs(e[sim.t >= 2.0])))
                    row["total_variation_u"] = float(np.sum(np.abs(np.diff(sim.u))))
                rows.append(row)
    return rows


def figure(rows: list[dict[str, Any]]) -> Any:
    """TV(u) and max |e| against dt."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for i, name in enumerate(CONTROLLERS):
        for discretization, style in (("explicit", "--"), ("implicit", "-")):
            mine = [r for r in rows if r["controller"] == name and r["discretization"] == discretization and r.get("error") is None]
            dts = [r["dt"] for r in mine]
            axes[0].loglog(dts, [r["total_variation_u"] for r in mine], style, marker="o", color=f"C{i}", label=f"{name}, {discretization}")
            axes[1].loglog(dts, [r["max_abs_error_after_2s"] for r in mine], style, marker="o", color=f"C{i}")
    axes[0].set_ylabel("TV(u) (N)")
    axes[1].set_ylabel("max |e| after 2 s (rad)")
    axes[1].set_xlabel("sample time dt (s)")
    for ax in axes:
        ax.grid(True, which="both", color="0.92")
    axes[0].legend(fontsize=7, ncol=2)
    return fig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's own options."""
    d = SampleTimeSettings()
    parser.add_argument("--dt", type=float, nargs="+", default=list(d.dts), metavar="DT", help="sample times, s")
    parser.add_argument("--horizon", type=float, default=d.horizon, help="length of each run, s (> 2)")


def main(args: argparse.Namespace) -> list[Path]:
    """Runs every row and writes sample_time.json and the figure into args.out."""
    if args.horizon <= 2.0:
        raise ValueError(f"--horizon must exceed the 2 s the errors are measured after, not {args.horizon}")
    settings = SampleTimeSettings(dts=tuple(args.dt), horizon=args.horizon)
    rows = run(settings)
    out = Path(args.out)
    path = write_json(out / "sample_time.json", {"settings": asdict(settings), "rows": rows})
    from dsmc.plotting import save

    fig_path = save(figure(rows), out, "sample_time", args)
    for r in rows:
        if r.get("error"):
            print(f"{r['controller']}, {r['discretization']}, dt {r['dt']:g}: {r['error']}")
        else:
            print(
                f"{r['controller']}, {r['discretization']}, dt {r['dt']:g}: max |e| {r['max_abs_error_after_2s']:.3g} rad, "
                f"TV(u) {r['total_variation_u']:.4g} N"
            )
    return [path, fig_path]
