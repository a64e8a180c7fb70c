"""``python -m dsmc design-study``: ``dsmc.design`` on five plants that are not the pendulum, each
run on a true plant that differs from the model the design sees, against the default
``Controller()`` on the same plants.

For each plant of ``dsmc.studies.plants`` and each sensor set (the state; x1 alone, quantized),
the design is given the model, the sample time, the output limit, the reference, x0 and bounds on
d = (true acceleration) - (model's f + b u): d_max and d_rate_max are 1.5 times the largest |d|
and |d'| along the reference with the inverse-dynamics input u* of the true plant (the load step left
out of d': a step has no bound on d'), what an engineer measures from a logged run. Each row
then holds, from t = 2 s on, max |x1 - x1d| over the reference's amplitude, TV(u) over the TV of
u* along the reference on the true plant, and the share of the samples at the output limit.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dsmc._dsmc import Controller, simulate
from dsmc.design import design, reference_values
from dsmc.errors import DsmcError
from dsmc.estimators import Observer
from dsmc.studies.common import write_json
from dsmc.studies.plants import CASES, Case

NAME = "design-study"
HELP = "dsmc.design on five plants that are not the pendulum, against the default Controller()"
DESCRIPTION = """\
dsmc.design sizes the controller for five plants (a DC motor with friction and a load step,
magnetic levitation, a stiff hardening spring, an arm whose b depends on its angle, a linear
stage in metres), each simulated on a true plant that differs from the model the design sees,
sampled at --dt, for sensors "state" and "position" (x1 alone, quantized), and the same plants
under the default Controller() (with the actuator's output limit). Writes design.json: per plant
the designs (as_dict) and rows with max_abs_error_after_2s_relative (to the reference's amplitude),
total_variation_ratio (TV(u) over TV of the true plant's inverse-dynamics u*) and
saturated_share, all from t = 2 s; the targets (state <= 2 % and <= 3x, position <= 5 % and
<= 10x, every row <= 5 % saturated) and which rows meet them."""

__all__ = ["DESCRIPTION", "HELP", "NAME", "TARGETS", "StudySettings", "add_arguments", "main", "run"]

#: (max error relative, TV ratio, saturated share) that each designed row must stay within.
TARGETS = {"state": (0.02, 3.0, 0.05), "position": (0.05, 10.0, 0.05)}


@dataclass(frozen=True)
class StudySettings:
    """The settings of the study; all recorded in design.json."""

    horizon: float = 6.0
    dt: float = 1e-3
    #: The rows count t >= after, s.
    after: float = 2.0
    #: The margin on the measured |d| and |d'|.
    margin: float = 1.5
    seed: int = 0


def inverse_dynamics(case: Case, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u* along the reference on the true plant and on the model: the input that gives x1d''
    at (x1d, x1d', t) (both plants are affine in u)."""
    true, model = np.empty(t.size), np.empty(t.size)
    for k, tk in enumerate(t):
        r = reference_values(case.reference, float(tk))
        x = (r[0], r[1])
        for plant, out in ((case.true, true), (case.model, model)):
            a0 = plant.acceleration(float(tk), x, 0.0)
            out[k] = (r[2] - a0) / (plant.acceleration(float(tk), x, 1.0) - a0)
    return true, model


def disturbance_bounds(case: Case, settings: StudySettings) -> tuple[float, float]:
    """(d_max, d_rate_max): ``margin`` times the largest |d| and |d'| along the reference with the
    true plant's u*, d' by central differences on the sample grid; the samples of a step of d (the
    load) are left out of d' (a step has no bound on d'; projection caps chi^ anyway)."""
    t = np.arange(0.0, settings.horizon, settings.dt)
    u_true, _ = inverse_dynamics(case, t)
    d = np.empty(t.size)
    for k, tk in enumerate(t):
        r = reference_values(case.reference, float(tk))
        x = (r[0], r[1])
        m = case.model.model(float(tk), x)
        d[k] = case.true.acceleration(float(tk), x, u_true[k]) - (m.f + m.b * u_true[k])
    rate = np.gradient(d, settings.dt)
    if case.d_steps > 0.0:
        # The step's own samples: where |d'| exceeds the step spread over two samples' tenth.
        smooth = np.abs(rate) < 0.1 * case.d_steps / settings.dt
        rate = rate[smooth]
    d_max = settings.margin * float(np.max(np.abs(d)))
    return d_max, settings.margin * float(np.max(np.abs(rate)))


def _row(case: Case, sim: Any, u_star_tv: float, settings: StudySettings) -> dict[str, float]:
    late = sim.t >= settings.after
    error = sim.x[:, 0] - sim.reference[:, 0]
    tv = float(np.sum(np.abs(np.diff(sim.u[late]))))
    return {
        "max_abs_error_after_2s": float(np.max(np.abs(error[late]))),
        "max_abs_error_after_2s_relative": float(np.max(np.abs(error[late]))) / case.reference.amplitude,
        "total_variation_u": float(tv),
        "total_variation_ratio": float(tv) / u_star_tv,
        "saturated_share": float(np.mean(sim.saturated[late])),
        "completed": True,
    }


def _failed(error: Exception) -> dict[str, Any]:
    nan = math.nan
    return {
        "max_abs_error_after_2s": nan,
        "max_abs_error_after_2s_relative": nan,
        "total_variation_u": nan,
        "total_variation_ratio": nan,
        "saturated_share": nan,
        "completed": False,
        "error": str(error),
    }


def _simulate(controller: Any, case: Case, settings: StudySettings, **keywords: Any) -> Any:
    return simulate(controller, case.plant(), case.reference, case.x0, horizon=settings.horizon, dt=settings.dt,
                    mode="sampled", record=["x", "u", "reference", "saturated"], **keywords)


def run_case(case: Case, settings: StudySettings) -> dict[str, Any]:
    """The designs and the four rows of one plant."""
    d_max, d_rate_max = disturbance_bounds(case, settings)
    t = np.arange(0.0, settings.horizon + 0.5 * settings.dt, settings.dt)
    u_true, _ = inverse_dynamics(case, t)
    u_star_tv = float(np.sum(np.abs(np.diff(u_true[t >= settings.after]))))
    noise = case.noise(settings.seed)
    out: dict[str, Any] = {
        "description": case.description,
        "units": case.units,
        "reference": {"amplitude": case.reference.amplitude, "omega": case.reference.omega,
                      "offset": case.reference.offset},
        "x0": list(case.x0),
        "output_limit": case.output_limit,
        "quantum": case.quantum,
        "d_max": d_max,
        "d_rate_max": d_rate_max,
        "u_star_total_variation_after_2s": u_star_tv,
        "designs": {},
        "rows": {},
    }
    for sensors in ("state", "position"):
        keywords: dict[str, Any] = {"noise": noise} if sensors == "position" else {}
        try:
            chosen = design(case.model, dt=settings.dt, output_limit=case.output_limit, reference=case.reference,
                            x0=case.x0, d_max=d_max, d_rate_max=d_rate_max, sensors=sensors,
                            horizon=settings.horizon, **keywords)
        except (DsmcError, ArithmeticError) as error:
            out["designs"][sensors] = {"error": str(error)}
            out["rows"][f"design_{sensors}"] = _failed(error)
            continue
        out["designs"][sensors] = chosen.as_dict()
        out["designs"][sensors]["report"] = chosen.report()
        if sensors == "position":
            keywords.update(estimator=chosen.estimator, warmup=chosen.warmup)
        try:
            out["rows"][f"design_{sensors}"] = _row(case, _simulate(chosen.controller, case, settings, **keywords),
                                                     u_star_tv, settings)
        except (DsmcError, ArithmeticError) as error:
            out["rows"][f"design_{sensors}"] = _failed(error)
    for sensors in ("state", "position"):
        keywords = {"noise": noise, "estimator": Observer()} if sensors == "position" else {}
        try:
            sim = _simulate(Controller(output_limit=case.output_limit), case, settings, **keywords)
            out["rows"][f"default_{sensors}"] = _row(case, sim, u_star_tv, settings)
        except (DsmcError, ArithmeticError) as error:
            out["rows"][f"default_{sensors}"] = _failed(error)
    return out


def judge(plants: dict[str, Any]) -> dict[str, Any]:
    """Which designed rows meet their targets, and by how much (value / target, <= 1 met)."""
    verdict: dict[str, Any] = {}
    for name, plant in plants.items():
        for sensors, (error, tv, saturated) in TARGETS.items():
            row = plant["rows"][f"design_{sensors}"]
            ratios = {
                "error": row["max_abs_error_after_2s_relative"] / error,
                "total_variation": row["total_variation_ratio"] / tv,
                "saturated": row["saturated_share"] / saturated,
            }
            met = row["completed"] and all(r <= 1.0 for r in ratios.values())
            verdict[f"{name}/{sensors}"] = {"met": bool(met), "of_target": ratios}
    return verdict


def run(settings: StudySettings | None = None) -> dict[str, Any]:
    """The whole study as a JSON-ready dict."""
    import warnings

    settings = settings or StudySettings()
    plants = {}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for case in CASES:
            plants[case.name] = run_case(case, settings)
    return {
        "settings": asdict(settings),
        "targets": {k: dict(zip(("max_abs_error_after_2s_relative", "total_variation_ratio", "saturated_share"), v))
                    for k, v in TARGETS.items()},
        "plants": plants,
        "verdict": judge(plants),
        "warnings": sorted({str(w.message) for w in caught}),
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's options."""
    parser.add_argument("--dt", type=float, default=StudySettings.dt, help="sample time, s")
    parser.add_argument("--horizon", type=float, default=StudySettings.horizon, help="run length, s")
    parser.add_argument("--seed", type=int, default=StudySettings.seed, help="seed of the position sensor's noise")


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the study, writes design.json into args.out and prints a table."""
    settings = StudySettings(horizon=args.horizon, dt=args.dt, seed=args.seed)
    if not (settings.horizon > settings.after and settings.dt > 0.0):
        raise ValueError(f"--horizon must exceed {settings.after} s and --dt be > 0")
    result = run(settings)
    path = write_json(Path(args.out) / "design.json", result)
    print(f"{'plant/row':24} {'max|e|/A':>10} {'TV ratio':>9} {'saturated':>9}")
    for name, plant in result["plants"].items():
        for row, r in plant["rows"].items():
            print(f"{name + '/' + row:24} {r['max_abs_error_after_2s_relative']:10.2e} "
                  f"{r['total_variation_ratio']:9.2f} {100 * r['saturated_share']:8.1f}%")
    met = sum(v["met"] for v in result["verdict"].values())
    print(f"designed rows within their targets: {met} of {len(result['verdict'])}")
    return [path]
