"""dsmc: adaptive chattering-free PID sliding mode control with dynamic sliding manifolds.

After S. Mobayen, "An adaptive chattering-free PID sliding mode control based on dynamic sliding
manifolds for a class of uncertain nonlinear systems", Nonlinear Dynamics (2015),
DOI 10.1007/s11071-015-2137-7. The controller, the paper's inverted pendulum and the closed-loop
simulator are the Rust crate dsmc-core; this package drives them from Python:

>>> import dsmc
>>> controller = dsmc.Controller.paper(terminal_time=1.0)  # the paper's law exactly
>>> sim = dsmc.simulate(controller, dsmc.InvertedPendulum(), dsmc.Sine.paper(), [0.5, -1.0],
...                     horizon=10.0, dt=1e-3)
>>> bool(abs(sim.e[-1]) < 1e-3)
True

``dsmc.Controller()`` is the same controller with the recommended bounded adaptation, for runs
longer than the paper's. ``simulate`` never changes the controller passed in: the controller as
the run left it is ``sim.controller``, and the run's settings ``sim.settings``.

Step by step (what firmware runs once per sample): ``Controller.step``. Whole runs in Rust, with
the results as NumPy arrays: ``simulate``. Figures of any run: ``dsmc.plotting`` (needs the
``plot`` extra). Every bad input raises ``DsmcError``, a ``ValueError`` (``DsmcTypeError`` for a
wrong type, also a ``TypeError``).

Beyond the paper: the baselines ``Smc``, ``SuperTwisting`` and ``Pid`` run through the same
``simulate``; ``MeasurementNoise`` feeds any controller a noisy state; ``metrics`` scores a run
(tracking, control effort, chattering); ``sweep`` runs many controllers on many plants in
parallel, also on other processes or a Dask cluster (``executor=``): every dsmc object pickles
and deep-copies with its state; ``tune`` searches a controller's gains and settings for the lowest
robust cost over many plants (CMA-ES, the ``tune`` extra). The studies built on them (``python -m
dsmc paper``, ``arm``, ``compare``, ``robustness``, ``tune``, ...) are the modules of
``dsmc.studies``; ``dsmc.cli`` is their command line.

Optional, each with its extra: ``dsmc.control`` (``control``) makes the controller a
continuous-time python-control block; ``dsmc.gym`` (``gym``) registers the paper's study as the
Gymnasium environment ``dsmc/PendulumTracking-v0`` and drives CartPole-v1; ``dsmc.mujoco``
(``mujoco``) drives plants that MuJoCo integrates, with nominal models from MuJoCo's dynamics.
"""

from dsmc.errors import DsmcError, DsmcTypeError
from dsmc._dsmc import (
    Controller,
    ControllerState,
    Disturbance,
    Gains,
    InvertedPendulum,
    Model,
    Simulation,
    Sine,
    StepOutput,
    __version__,
    simulate,
)
from dsmc.plant import MultiPlant, Plant

# N coupled channels: Controller(channels=N) with its model and the two-link arm; the N-only
# names of before are deprecated aliases (dsmc._deprecated).
from dsmc._dsmc import ArmDisturbance, DecoupledPendulums, MultiModel, TwoLinkArm
from dsmc._deprecated import __getattr__ as __getattr__

# Baselines, measurement noise, metrics and parallel sweeps (issue 5).
from dsmc._dsmc import MeasurementNoise, Metrics, Pid, Smc, SuperTwisting, metrics
from dsmc.sweep import Sweep, sweep

# Actuators as they are (issue 22): a delay, quantization, slew limit, lag and limit between the
# controller and the plant in simulate and sweep.
from dsmc._dsmc import Actuator, Schedule

# Tuning at scale (issue 15): CMA-ES over Monte Carlo plant sets (needs the ``tune`` extra to run).
from dsmc.tune import tune
from dsmc.tuning import RobustCost, Space, TuneResult

# Position-only control (issue 10): estimators of x2 and x2' from x1.
from dsmc.estimators import Differentiator, Estimator, FilteredDifference, Observer

# Plants from their f and b (the partial derivatives by automatic differentiation), and the check
# of a hand-written model against finite differences.
from dsmc.modeling import check_model, model_from, model_from_multi

# The whole controller sized for a plant from its model, the sample time and the actuator (issue 20).
from dsmc.design import Design, design

__all__ = [
    "Controller",
    "ControllerState",
    "Disturbance",
    "DsmcError",
    "DsmcTypeError",
    "Gains",
    "InvertedPendulum",
    "Model",
    "Plant",
    "Simulation",
    "Sine",
    "StepOutput",
    "__version__",
    "simulate",
]

__all__ += [
    "ArmDisturbance",
    "DecoupledPendulums",
    "MultiModel",
    "MultiPlant",
    "TwoLinkArm",
]

__all__ += ["MeasurementNoise", "Metrics", "Pid", "Smc", "SuperTwisting", "Sweep", "metrics", "sweep"]

__all__ += ["RobustCost", "Space", "TuneResult", "tune"]

__all__ += ["Differentiator", "Estimator", "FilteredDifference", "Observer"]

__all__ += ["Actuator", "Schedule"]

__all__ += ["check_model", "model_from", "model_from_multi"]

__all__ += ["Design", "design"]
