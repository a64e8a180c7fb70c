"""The studies the tuner can open (``--plant``): the plant, its reference, x0, horizon, sample time,
the controller it starts from, the units of its signals, and how exported code rebuilds it.

- ``paper``: the paper's Section 4 (the pendulum of eq. 29 with its disturbance, x1d = 0.5 sin t,
  x0 = (0.5, -1), 10 s at 1 kHz) and ``Controller.paper()``.
- ``motor``: the DC-motor position loop of docs/tuning.md section 5 (current in A, a model wrong
  by 10 % in inertia and 50 % in friction, a 0.05 N m load step at 2 s) and its controller.
- ``arm``: the two-link arm of ``python -m dsmc arm`` (dsmc.studies.arm: ``TwoLinkArm.standard()``,
  q1d = 0.5 sin t and q2d = 0.4 + 0.3 sin 1.5 t from q(0) = (0.2, 0.6) at rest, 15 s at 1 kHz, the
  paper's gains and law with psi = 50), sampled; every setting applies to both joints.
- ``PATH.py:NAME``: a plant of the user's, ``NAME`` in the Python file ``PATH.py``: an object with
  ``model`` and ``acceleration`` (a ``dsmc.model_from`` plant, a ``dsmc.Plant``), or a class of
  such objects built without arguments; the reference x1d = 0.5 sin t from rest, 5 s at 1 kHz,
  ``dsmc.Controller()``.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dsmc._dsmc import ArmDisturbance, Disturbance, Gains, InvertedPendulum, Model, Sine, TwoLinkArm
from dsmc.errors import DsmcError
from dsmc.plant import Plant

__all__ = ["NAMES", "Motor", "ScaledDisturbance", "Study", "plant_errors", "resolve"]

#: The built-in studies of ``--plant``.
NAMES = ("paper", "motor", "arm")


@dataclass(frozen=True)
class Study:
    """One plant and everything the tuner runs with it but does not let the user change."""

    #: What ``--plant`` said: "paper", "motor", "arm" or "PATH.py:NAME".
    spec: str
    #: The plant with its own disturbance (scale 1).
    plant: Any
    #: The reference, or one per channel.
    reference: Sine | tuple[Sine, ...]
    #: (x1, x2), or for N channels ((x1 per channel), (x2 per channel)).
    x0: tuple[Any, Any]
    horizon: float
    dt: float
    #: The keywords of ``dsmc.Controller`` the tuner starts from (gains included, as ``gains``).
    controller: dict[str, Any]
    #: |d| and |d'| bounds of this plant, for ``dsmc.design``.
    d_max: float
    d_rate_max: float | None
    #: Units of x1 and u for the plots' axes.
    units: dict[str, str] = field(default_factory=lambda: {"x1": "", "u": ""})
    #: A line of Python that rebuilds ``plant`` (scale 1) in exported code, given ``import dsmc``.
    plant_code: str = ""
    #: The names of the channels: () for one channel; for N, each control sets all N alike.
    channels: tuple[str, ...] = ()

    @property
    def is_pendulum(self) -> bool:
        """True for the Rust pendulum, whose disturbance scales in Rust."""
        return isinstance(self.plant, InvertedPendulum)

    def plant_with(self, scale: float) -> Any:
        """The plant with its disturbance multiplied by ``scale`` (1: the plant itself)."""
        if scale == 1.0:
            return self.plant
        if isinstance(self.plant, TwoLinkArm):
            return scaled_arm(self.plant, scale)
        if self.is_pendulum:
            p, d = self.plant, self.plant.disturbance
            return InvertedPendulum(
                cart_mass=p.cart_mass, pole_mass=p.pole_mass, half_length=p.half_length, gravity=p.gravity,
                disturbance=scaled_disturbance(d, scale),
            )
        return ScaledDisturbance(self.plant, scale)


@contextmanager
def plant_errors(study: Study) -> Iterator[None]:
    """Within it, anything a user's plant (``PATH.py:NAME``) raises is a DsmcError saying so: the
    run failed, not the tuner. The built-in plants' exceptions stay what they are (a defect)."""
    try:
        yield
    except (DsmcError, ArithmeticError):
        raise
    except Exception as error:
        if study.spec in NAMES:
            raise
        raise DsmcError(f"the plant {study.spec} raised {type(error).__name__}: {error}") from error


def scaled_disturbance(d: Disturbance, scale: float) -> Disturbance:
    """``d`` with its three amplitudes multiplied by ``scale``, its frequencies kept."""
    return Disturbance(
        state_amp=scale * d.state_amp, time_amp=scale * d.time_amp, time_freq=d.time_freq,
        input_amp=scale * d.input_amp, input_freq=d.input_freq,
    )


def scaled_arm(arm: TwoLinkArm, scale: float) -> TwoLinkArm:
    """``arm`` with its disturbance torque and friction multiplied by ``scale``, its frequencies kept."""
    d = arm.disturbance
    return TwoLinkArm(
        mass1=arm.mass1, length1=arm.length1, com1=arm.com1, inertia1=arm.inertia1, mass2=arm.mass2,
        length2=arm.length2, com2=arm.com2, inertia2=arm.inertia2, gravity=arm.gravity,
        disturbance=ArmDisturbance(
            amplitude1=scale * d.amplitude1, amplitude2=scale * d.amplitude2, frequency1=d.frequency1,
            frequency2=d.frequency2, viscous1=scale * d.viscous1, viscous2=scale * d.viscous2,
            coulomb1=scale * d.coulomb1, coulomb2=scale * d.coulomb2, coulomb_width=d.coulomb_width,
        ),
    )


class ScaledDisturbance:
    """A Python plant whose unknown part d = x2' - (f + b u) is multiplied by ``scale``: the same
    nominal model, the true acceleration f + b u + scale d."""

    def __init__(self, plant: Any, scale: float) -> None:
        self.plant, self.scale = plant, float(scale)

    def model(self, t: float, x: tuple[float, float]) -> Any:
        """The plant's own nominal model."""
        return self.plant.model(t, x)

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        """f + b u + scale (x2' - f - b u)."""
        nominal = self.plant.model(t, x).nominal_acceleration(u)
        return nominal + self.scale * (float(self.plant.acceleration(t, x, u)) - nominal)

    def __repr__(self) -> str:
        return f"ScaledDisturbance({self.plant!r}, scale={self.scale!r})"


class Motor:
    """The DC motor of docs/tuning.md section 5, SI units: x1 = angle (rad), x2 = speed (rad/s),
    u = current (A). The model: J x2' = -B_f x2 - T_c tanh(x2 / v_c) + K_t u, with the datasheet's
    J and T_c; the real motor has 10 % more inertia, 50 % more friction and a 0.05 N m load from
    t = 2 s, all of which is d. The partials are written out (the guide's ``dsmc.model_from``
    plant computes the same by complex step, at about 20 times the cost in Python)."""

    J, B_F, K_T = 2.0e-3, 1.0e-3, 0.1  # inertia kg m^2, viscous friction N m s/rad, torque constant N m/A
    T_C, V_C = 0.02, 0.05  # smooth Coulomb friction T_c tanh(x2 / v_c): N m, rad/s
    J_TRUE, T_C_TRUE = 1.1 * J, 0.03  # the real motor
    T_LOAD, T_STEP = 0.05, 2.0  # the load torque step, N m, from t = 2 s

    def model(self, t: float, x: tuple[float, float]) -> Model:
        """f = (-B_f x2 - T_c tanh(x2 / v_c)) / J and b = K_t / J, with df/dx2; the rest are 0."""
        tanh = math.tanh(x[1] / self.V_C)
        return Model(
            f=(-self.B_F * x[1] - self.T_C * tanh) / self.J, b=self.K_T / self.J,
            df_dx2=(-self.B_F - self.T_C * (1.0 - tanh * tanh) / self.V_C) / self.J,
        )

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        """The real motor's x2', the load included."""
        load = self.T_LOAD if t >= self.T_STEP else 0.0
        return (-self.B_F * x[1] - self.T_C_TRUE * math.tanh(x[1] / self.V_C) + self.K_T * u - load) / self.J_TRUE

    def __repr__(self) -> str:
        return "Motor()"


def _paper() -> Study:
    return Study(
        spec="paper", plant=InvertedPendulum.paper(), reference=Sine.paper(), x0=(0.5, -1.0), horizon=10.0,
        dt=1e-3,
        controller=dict(gains=Gains.paper(), terminal_time=1.0, adaptation="paper", switching="saturation",
                        phi=0.05, psi=4.5),
        d_max=1.2, d_rate_max=1.6, units={"x1": "rad", "u": "N"}, plant_code="dsmc.InvertedPendulum.paper()",
    )


def _motor() -> Study:
    gains = Gains.design(error_pole=-40.0, sigma_poles=(-40.0, -40.0), reaching_rate=100.0)
    return Study(
        spec="motor", plant=Motor(), reference=Sine(1.0, omega=2.0), x0=(0.0, 0.0), horizon=4.0, dt=1e-3,
        controller=dict(gains=gains, terminal_time=0.5, phi=5.0, psi=100.0, output_limit=2.0, d_max=32.0,
                        d_rate_max=300.0, disturbance_period=math.pi),
        d_max=32.0, d_rate_max=300.0, units={"x1": "rad", "u": "A"},
        plant_code="dsmc.tuner.plants.Motor()",
    )


def _arm() -> Study:
    from dsmc.studies import arm  # the study's setup, not a copy of it

    settings = arm.ArmSettings(mode="sampled")
    c = arm.controller(settings).channel(0)  # both joints alike
    return Study(
        spec="arm", plant=TwoLinkArm.standard(), reference=tuple(arm.arm_reference()), x0=arm.ARM_X0,
        horizon=settings.horizon, dt=settings.dt,
        controller=dict(gains=c.gains, terminal_time=c.terminal_time, switching=c.switching, phi=c.phi,
                        adaptation="paper", psi=c.psi, chi_hat0=c.chi_hat0, leakage=c.leakage,
                        chi_hat_max=c.chi_hat_max, u0=c.u0),
        d_max=20.0, d_rate_max=None, units={"x1": "rad", "u": "N m"}, plant_code="dsmc.TwoLinkArm.standard()",
        channels=arm.ARM_JOINTS,
    )


def _load_object(spec: str) -> Any:
    """``NAME`` of the file ``PATH.py`` in ``PATH.py:NAME``; DsmcError saying what is wrong."""
    path_text, sep, name = spec.rpartition(":")
    if not sep or not path_text.endswith(".py") or not name.isidentifier():
        raise DsmcError(f"--plant must be paper, motor, arm or PATH.py:NAME, not {spec!r}")
    path = Path(path_text)
    if not path.is_file():
        raise DsmcError(f"--plant {spec}: no file {path}")
    module_name = f"dsmc_tuner_user_{abs(hash(str(path.resolve())))}"
    loader_spec = importlib.util.spec_from_file_location(module_name, path)
    if loader_spec is None or loader_spec.loader is None:
        raise DsmcError(f"--plant {spec}: cannot import {path}")
    module = importlib.util.module_from_spec(loader_spec)
    sys.modules[module_name] = module  # dataclasses and pickling look the module up by name
    try:
        loader_spec.loader.exec_module(module)
    except Exception as error:  # the user's file: any error it raises is theirs to see
        raise DsmcError(f"--plant {spec}: importing {path} raised {type(error).__name__}: {error}") from error
    if not hasattr(module, name):
        raise DsmcError(f"--plant {spec}: {path} defines no {name}")
    value = getattr(module, name)
    if isinstance(value, type):
        try:
            value = value()
        except Exception as error:
            raise DsmcError(f"--plant {spec}: {name}() raised {type(error).__name__}: {error}") from error
    if not isinstance(value, Plant):
        raise DsmcError(
            f"--plant {spec}: {name} must be a plant (an object with model(t, x) and acceleration(t, x, u), "
            f"e.g. dsmc.model_from(f, b)) or a class of them, not {type(value).__name__}"
        )
    return value


def _user(spec: str) -> Study:
    plant = _load_object(spec)
    path_text, _, name = spec.rpartition(":")
    absolute = f"{Path(path_text).resolve()}:{name}"  # exported code runs from any folder
    return Study(
        spec=spec, plant=plant, reference=Sine(0.5), x0=(0.0, 0.0), horizon=5.0, dt=1e-3,
        controller=dict(gains=Gains.paper()), d_max=1.2, d_rate_max=1.6,
        plant_code=f"dsmc.tuner.plants.resolve({absolute!r}).plant",
    )


def resolve(spec: str) -> Study:
    """The study of ``--plant spec``: "paper", "motor", "arm" or "PATH.py:NAME". Raises DsmcError for a
    spec that names no plant, saying why."""
    if spec == "paper":
        return _paper()
    if spec == "motor":
        return _motor()
    if spec == "arm":
        return _arm()
    return _user(spec)
