"""The tuner's Export: the current setting as code.

- Python: a script that reruns the plotted run through the public API and prints its metrics as
  JSON (the same numbers the page shows, from the same simulation).
- Rust: a function returning dsmc-core's ``Config<f64>`` of the controller.
- C: a function filling a ``dsmc_config_f64`` (crates/dsmc-ffi/include/dsmc.h).

Every number is written with ``repr``, which reads back as the same double in all three
languages, so the exported controller is the plotted one bit for bit. The Rust and C exports are
the controller only: the plant, the reference and the sample loop are the firmware's; a comment
in each says how the plotted run sampled and measured. They are one channel's: for a plant of N
channels (``--plant arm``), whose law couples the channels through B, they are refused
(``SettingError`` on ``language``) and the Python export runs the N channels.
"""

from __future__ import annotations

from dsmc._dsmc import Sine
from dsmc.tuner.plants import Study
from dsmc.tuner.settings import Run, SettingError, canonical_keywords

__all__ = ["LANGUAGES", "export"]

LANGUAGES = ("python", "rust", "c")


def _run_comment(study: Study, spec: Run) -> str:
    v = spec.values
    sensors = "the state x1, x2" if v["sensors"] == "state" else f"x1 alone through the {v['sensors']}"
    noise = "" if not (v["noise"] or v["counts"]) else f", noise {v['noise']!r} on x1, {int(v['counts'])} counts/turn"
    return (
        f"plant {study.spec}, sampled every {v['dt']!r} s for {v['horizon']!r} s, {sensors}{noise}, "
        f"acceleration {v['acceleration'] if v['sensors'] == 'state' else 'estimated'}"
    )


def _plant_code(study: Study, scale: float) -> str:
    if scale == 1.0:
        return study.plant_code
    if study.is_pendulum:
        p, d = study.plant, study.plant.disturbance
        return (
            f"dsmc.InvertedPendulum(cart_mass={p.cart_mass!r}, pole_mass={p.pole_mass!r}, "
            f"half_length={p.half_length!r}, gravity={p.gravity!r}, disturbance=dsmc.Disturbance(\n"
            f"    state_amp={scale * d.state_amp!r}, time_amp={scale * d.time_amp!r}, time_freq={d.time_freq!r},\n"
            f"    input_amp={scale * d.input_amp!r}, input_freq={d.input_freq!r}))"
        )
    if study.channels:
        return f"dsmc.tuner.plants.scaled_arm({study.plant_code}, {scale!r})"
    return f"dsmc.tuner.plants.ScaledDisturbance({study.plant_code}, {scale!r})"


def _python(study: Study, spec: Run) -> str:
    kw = canonical_keywords(spec.controller)
    gains = ", ".join(f"{k}={v!r}" for k, v in kw.pop("gains").as_dict().items())
    keywords = ",\n    ".join(f"{k}={v!r}" for k, v in kw.items())
    v, r = spec.values, study.reference
    options = [f"horizon={v['horizon']!r}", f"dt={v['dt']!r}", 'mode="sampled"']
    if spec.options["acceleration"] is not None:
        options.append(f"acceleration={spec.options['acceleration']!r}")
    noise = spec.options["noise"]
    if noise is not None:
        options.append(f"noise=dsmc.MeasurementNoise(x1={noise.x1!r}, quantization={noise.quantization!r}, "
                       f"seed={noise.seed!r})")
    if v["sensors"] != "state":
        make = "Observer" if v["sensors"] == "observer" else "Differentiator"
        lipschitz = "" if v["lipschitz"] is None else f"lipschitz={v['lipschitz']!r}"
        options.append(f"estimator=dsmc.{make}({lipschitz})")
    plant = _plant_code(study, v["disturbance"])
    imports = "import dsmc\n" + ("import dsmc.tuner.plants\n" if "dsmc.tuner." in plant else "")
    channels = f"channels={len(study.channels)},\n    " if study.channels else ""
    if isinstance(r, tuple):
        reference = "[" + ", ".join(_sine(one) for one in r) + "]"
        x0 = repr([list(row) for row in study.x0])
        metrics = (
            "metrics = [\n"
            "    dict(dsmc.metrics(sim.t, sim.e[:, i], sim.u[:, i], after=controller.terminal_time[i]).as_dict(),\n"
            "         share_at_limit=float(sim.saturated[:, i].mean()))\n"
            f"    for i in range({len(study.channels)})  # {', '.join(study.channels)}\n"
            "]"
        )
    else:
        reference, x0 = _sine(r), repr(list(study.x0))
        metrics = (
            "metrics = dsmc.metrics(sim.t, sim.e, sim.u, after=controller.terminal_time).as_dict()\n"
            'metrics["share_at_limit"] = float(sim.saturated.mean())'
        )
    return f'''"""The run dsmc's tuner plotted ({_run_comment(study, spec)}): prints its metrics as JSON."""
import json

{imports}
gains = dsmc.Gains({gains})
controller = dsmc.Controller(
    gains,
    {channels}{keywords},
)
plant = {plant}
reference = {reference}
sim = dsmc.simulate(
    controller, plant, reference, {x0},
    {", ".join(options)},
)
{metrics}
print(json.dumps(metrics))
'''


def _sine(r: Sine) -> str:
    return f"dsmc.Sine({r.amplitude!r}, omega={r.omega!r}, phase={r.phase!r}, offset={r.offset!r})"


def _optional(value: float | None, none: str) -> str:
    return none if value is None else repr(float(value))


def _rust(study: Study, spec: Run) -> str:
    c = spec.controller
    gains = ", ".join(f"{k}: {float(v)!r}" for k, v in c.gains.as_dict().items())
    switching = "Switching::Sign" if c.switching == "sign" else f"Switching::Saturation {{ phi: {c.phi!r} }}"
    if c.adaptive:
        bound = "None" if c.chi_hat_max is None else f"Some({c.chi_hat_max!r})"
        adaptation = (
            f"Adaptation::Adaptive {{\n            psi: {c.psi!r},\n            chi_hat0: {c.chi_hat0!r},\n"
            f"            guard: DriftGuard {{ dead_zone: {c.dead_zone!r}, leakage: {c.leakage!r}, max: {bound} }},\n"
            "        }"
        )
    else:
        adaptation = f"Adaptation::Fixed {{ chi: {c.chi!r} }}"
    limit = "None" if c.output_limit is None else f"Some({c.output_limit!r})"
    rate_limit = "None" if c.rate_limit is None else f"Some({c.rate_limit!r})"
    discretization = "Discretization::Implicit" if c.discretization == "implicit" else "Discretization::Explicit"
    return f"""// The controller dsmc's tuner plotted ({_run_comment(study, spec)}).
use dsmc_core::{{Adaptation, Config, Discretization, DriftGuard, Gains, Switching}};

/// The tuned configuration: `dsmc_core::Controller::new(tuned_config())` validates it.
pub fn tuned_config() -> Config<f64> {{
    Config {{
        gains: Gains {{ {gains} }},
        switching: {switching},
        adaptation: {adaptation},
        terminal_time: {c.terminal_time!r},
        u0: {c.u0!r},
        output_limit: {limit},
        rate_limit: {rate_limit},
        discretization: {discretization},
        min_input_gain: {c.min_input_gain!r},
    }}
}}
"""


def _c(study: Study, spec: Run) -> str:
    c = spec.controller
    fields = [f"  config->{k} = {float(v)!r};" for k, v in c.gains.as_dict().items()]
    if c.switching == "sign":
        fields += ["  config->switching = DSMC_SWITCHING_SIGN;", "  config->phi = 0.0; /* unused */"]
    else:
        fields += ["  config->switching = DSMC_SWITCHING_SATURATION;", f"  config->phi = {c.phi!r};"]
    if c.adaptive:
        fields += [
            "  config->adaptation = DSMC_ADAPTATION_ADAPTIVE;", "  config->chi = 0.0; /* unused */",
            f"  config->psi = {c.psi!r};", f"  config->chi_hat0 = {c.chi_hat0!r};",
            f"  config->dead_zone = {c.dead_zone!r};", f"  config->leakage = {c.leakage!r};",
            f"  config->chi_hat_max = {_optional(c.chi_hat_max, 'INFINITY')};",
        ]
    else:
        fields += [
            "  config->adaptation = DSMC_ADAPTATION_FIXED;", f"  config->chi = {c.chi!r};",
            "  config->psi = 1.0; /* unused */", "  config->chi_hat0 = 0.0;", "  config->dead_zone = 0.0;",
            "  config->leakage = 0.0;", "  config->chi_hat_max = INFINITY;",
        ]
    fields += [
        f"  config->terminal_time = {c.terminal_time!r};", f"  config->u0 = {c.u0!r};",
        f"  config->output_limit = {_optional(c.output_limit, 'INFINITY')};",
        f"  config->rate_limit = {_optional(c.rate_limit, 'INFINITY')};",
        "  config->discretization = DSMC_DISCRETIZATION_"
        + ("IMPLICIT;" if c.discretization == "implicit" else "EXPLICIT;"),
        f"  config->min_input_gain = {c.min_input_gain!r};",
    ]
    body = "\n".join(fields)
    return f"""/* The controller dsmc's tuner plotted ({_run_comment(study, spec)}). */
#include <math.h>

#include "dsmc.h"

/* Fills *config with the tuned configuration and validates it (DSMC_STATUS_OK when it holds). */
dsmc_status tuned_config(dsmc_config_f64 *config) {{
  if (config == NULL) return DSMC_STATUS_NULL_POINTER;
{body}
  return dsmc_config_validate_f64(config);
}}
"""


def export(study: Study, spec: Run, language: str) -> str:
    """The code of ``language`` ("python", "rust" or "c") for the run ``spec`` on ``study``.
    SettingError for Rust or C on a plant of N channels."""
    if study.channels and language != "python":
        raise SettingError(
            "language", f"the {language} export is one channel's Config (dsmc-core's scalar controller), and "
            f"--plant {study.spec} has {len(study.channels)} coupled channels: export python",
        )
    return {"python": _python, "rust": _rust, "c": _c}[language](study, spec)

