"""Five plants that are not the pendulum, for ``python -m dsmc design-study``: each a model (what
``dsmc.design`` sees) and a true plant that differs from it.

- ``motor``: the DC motor of docs/tuning.md (rad, A): viscous and smooth Coulomb friction; the
  real one has 10 % more inertia, 50 % more friction and a load torque step.
- ``maglev``: magnetic levitation (m, A^2): x1 the gap below the magnet, b = -c / x1^2, open-loop
  unstable; the real magnet is 20 % weaker.
- ``spring``: a mass on a stiff hardening spring, k1 x + k3 x^3 (m, N); the real spring is 30 %
  stiffer in its cubic term, the mass 10 % heavier, the damping doubled.
- ``arm``: a rotary arm under gravity whose inertia depends on its angle (rad, N m), so b does;
  the real arm is 10 % heavier in inertia, 20 % in gravity torque, with twice the friction.
- ``stage``: a linear stage in metres (m, N) with Coulomb friction; the real one is 15 % heavier,
  with more friction and a cable that pulls like a spring, which the model leaves out.

Every model gives its six partials in closed form (``dsmc.check_model`` confirms them in
tests/test_design.py), so that the study runs fast; ``Mismatched(model, true)`` is the plant a
simulation runs: the model's ``model`` for the controller, the true plant's ``acceleration``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from dsmc._dsmc import MeasurementNoise, Model, Sine

__all__ = ["CASES", "Arm", "Case", "Maglev", "Mismatched", "Motor", "Spring", "Stage"]


class _Affine:
    """acceleration(t, x, u) = f + b u of the plant's own ``model``."""

    def model(self, t: float, x: tuple[float, float]) -> Model:  # pragma: no cover - overridden
        raise NotImplementedError

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        m = self.model(t, x)
        return m.f + m.b * u


def _sech2(v: float) -> float:
    c = math.cosh(v)
    return 1.0 / (c * c)


@dataclass(frozen=True)
class Motor(_Affine):
    """J x'' = -B x' - T_c tanh(x' / v_c) + K_t u - T_L(t), T_L = load from t_load on."""

    J: float = 2.0e-3
    B: float = 1.0e-3
    K_t: float = 0.1
    T_c: float = 0.02
    v_c: float = 0.05
    load: float = 0.0
    t_load: float = 3.0

    def model(self, t: float, x: tuple[float, float]) -> Model:
        x2 = x[1]
        load = self.load if t >= self.t_load else 0.0
        return Model(
            f=(-self.B * x2 - self.T_c * math.tanh(x2 / self.v_c) - load) / self.J,
            b=self.K_t / self.J,
            df_dx2=(-self.B - self.T_c / self.v_c * _sech2(x2 / self.v_c)) / self.J,
        )


@dataclass(frozen=True)
class Maglev(_Affine):
    """x'' = g - c u / x^2: x the gap below the magnet (m), u the coil current squared (A^2)."""

    c: float = 2.0e-3
    g: float = 9.81

    def model(self, t: float, x: tuple[float, float]) -> Model:
        x1 = x[0]
        return Model(f=self.g, b=-self.c / (x1 * x1), db_dx1=2.0 * self.c / (x1 * x1 * x1))


@dataclass(frozen=True)
class Spring(_Affine):
    """m x'' = -k1 x - k3 x^3 - c x' + u (m, N)."""

    m: float = 0.5
    k1: float = 200.0
    k3: float = 2.0e6
    c: float = 0.5

    def model(self, t: float, x: tuple[float, float]) -> Model:
        x1, x2 = x
        return Model(
            f=-(self.k1 * x1 + self.k3 * x1**3 + self.c * x2) / self.m,
            b=1.0 / self.m,
            df_dx1=-(self.k1 + 3.0 * self.k3 * x1 * x1) / self.m,
            df_dx2=-self.c / self.m,
        )


@dataclass(frozen=True)
class Arm(_Affine):
    """J(x) x'' = -B x' - mgl sin x + u, J(x) = J0 (1 + cos^2 x / 2) (rad, N m): b = 1 / J(x)."""

    J0: float = 0.05
    B: float = 0.02
    mgl: float = 1.0

    def model(self, t: float, x: tuple[float, float]) -> Model:
        x1, x2 = x
        inertia = self.J0 * (1.0 + 0.5 * math.cos(x1) ** 2)
        inertia_dx1 = -0.5 * self.J0 * math.sin(2.0 * x1)
        torque = -self.B * x2 - self.mgl * math.sin(x1)
        return Model(
            f=torque / inertia,
            b=1.0 / inertia,
            df_dx1=-self.mgl * math.cos(x1) / inertia - torque * inertia_dx1 / inertia**2,
            df_dx2=-self.B / inertia,
            db_dx1=-inertia_dx1 / inertia**2,
        )


@dataclass(frozen=True)
class Stage(_Affine):
    """m x'' = -B x' - F_c tanh(x' / v_s) - k x + u (m, N); k is the cable, 0 in the model."""

    m: float = 2.0
    B: float = 5.0
    F_c: float = 2.0
    v_s: float = 0.01
    k: float = 0.0

    def model(self, t: float, x: tuple[float, float]) -> Model:
        x1, x2 = x
        return Model(
            f=-(self.B * x2 + self.F_c * math.tanh(x2 / self.v_s) + self.k * x1) / self.m,
            b=1.0 / self.m,
            df_dx1=-self.k / self.m,
            df_dx2=-(self.B + self.F_c / self.v_s * _sech2(x2 / self.v_s)) / self.m,
        )


class Mismatched:
    """The plant a simulation runs: ``model``'s model for the controller, ``true``'s acceleration."""

    def __init__(self, model: Any, true: Any) -> None:
        self._model = model
        self._true = true

    def model(self, t: float, x: tuple[float, float]) -> Model:
        return self._model.model(t, x)

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        return self._true.acceleration(t, x, u)


@dataclass(frozen=True)
class Case:
    """One plant of the study: the model, the true plant, the task and the encoder."""

    name: str
    description: str
    units: str
    model: Any
    true: Any
    reference: Sine
    x0: tuple[float, float]
    output_limit: float
    #: The quantization step of the position sensor (x1 alone), in x1's unit.
    quantum: float
    #: The size of a step in d the model misses (the load): its samples are left out of d'.
    d_steps: float = 0.0

    def noise(self, seed: int = 0) -> MeasurementNoise:
        """The position sensor: x1 quantized to ``quantum``."""
        return MeasurementNoise(quantization=self.quantum, seed=seed)

    def plant(self) -> Mismatched:
        """The plant to simulate."""
        return Mismatched(self.model, self.true)


CASES = (
    Case(
        "motor", "DC motor with friction, a 10 % inertia error and a 0.05 N m load step at 3 s", "rad, A",
        Motor(), Motor(J=2.2e-3, T_c=0.03, load=0.05), Sine(1.0, omega=2.0), (0.0, 0.0), 2.0,
        2.0 * math.pi / 4096, d_steps=0.05 / 2.2e-3,
    ),
    Case(
        "maglev", "magnetic levitation, b = -c / x1^2 (open-loop unstable), the magnet 20 % weaker", "m, A^2",
        Maglev(), replace(Maglev(), c=1.6e-3), Sine(0.002, omega=2.0, offset=0.01), (0.0105, 0.0), 1.5, 1e-5,
    ),
    Case(
        "spring", "mass on a stiff hardening spring k1 x + k3 x^3; k3 30 % higher, m 10 %, damping x2", "m, N",
        Spring(), Spring(m=0.55, k3=2.6e6, c=1.0), Sine(0.02, omega=5.0), (0.0, 0.0), 40.0, 1e-5,
    ),
    Case(
        "arm", "rotary arm under gravity, b = 1 / J(x1); inertia +10 %, gravity +20 %, friction x2", "rad, N m",
        Arm(), Arm(J0=0.055, B=0.04, mgl=1.2), Sine(0.8, omega=1.5), (0.0, 0.0), 3.0, 2.0 * math.pi / 4096,
    ),
    Case(
        "stage", "linear stage in metres; mass +15 %, more friction, a 30 N/m cable the model lacks", "m, N",
        Stage(), Stage(m=2.3, B=8.0, F_c=3.0, k=30.0), Sine(0.1, omega=3.0), (0.0, 0.0), 15.0, 1e-6,
    ),
)
