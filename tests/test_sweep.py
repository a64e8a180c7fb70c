"""dsmc.sweep: every controller on every plant, in parallel in Rust without the GIL, each run
reduced to its metrics; checked against simulate + metrics run one by one."""

from __future__ import annotations

import numpy as np
import pytest

import dsmc
from conftest import X0

PAPER = dsmc.InvertedPendulum.paper()
SINE = dsmc.Sine.paper()
FIELDS = ("iae", "ise", "itae", "rms_after", "max_after", "settling_time", "control_energy", "max_abs_u",
          "total_variation_u", "high_frequency_energy_u")


def controllers():
    return [dsmc.Controller(), dsmc.Smc(), dsmc.Smc(switching="saturation"), dsmc.SuperTwisting(), dsmc.Pid()]


def perturbed(k):
    """Three pendulums unlike the model: heavier, lighter and longer, with more disturbance."""
    return [
        dsmc.InvertedPendulum(cart_mass=1.2, pole_mass=0.08, half_length=0.6,
                              disturbance=dsmc.Disturbance(state_amp=0.6, time_amp=0.4, input_amp=0.2)),
        dsmc.InvertedPendulum(cart_mass=0.8, pole_mass=0.12, half_length=0.4),
        dsmc.InvertedPendulum(half_length=0.64, disturbance=dsmc.Disturbance(state_amp=0.9)),
    ][:k]


class Mismatched:
    """The same plant as sweep's, written in Python: the paper's model, another pendulum's motion."""

    def __init__(self, actual):
        self.actual = actual

    def model(self, t, x):
        return PAPER.model(t, x)

    def acceleration(self, t, x, u):
        return self.actual.acceleration(t, x, u)


def sweep(cs, plants, **kw):
    args = dict(horizon=3.0, dt=1e-3, model=PAPER, mode="sampled", after=2.0)
    args.update(kw)
    return dsmc.sweep(cs, plants, SINE, X0, **args)


def test_each_run_is_simulate_then_metrics_with_the_model_fixed():
    """An independent path: simulate with the mismatch written in Python, then metrics."""
    plants = perturbed(3)
    result = sweep(controllers(), plants)
    assert result.iae.shape == (5, 3) and result.completed.all()
    for i in range(5):
        for j, plant in enumerate(plants):
            c = controllers()[i]
            sim = dsmc.simulate(c, Mismatched(plant), SINE, X0, horizon=3.0, dt=1e-3, mode="sampled")
            m = dsmc.metrics(sim.t, sim.x[:, 0] - sim.reference[:, 0], sim.u, after=2.0).as_dict()
            for name in FIELDS:
                expected = np.nan if m[name] is None else m[name]
                np.testing.assert_equal(getattr(result, name)[i, j], expected, err_msg=f"{name} [{i}, {j}]")
            assert result.final_chi_hat[i, j] == sim.chi_hat[-1]
    # The mismatch matters: without `model` each plant is its own model, and the runs differ.
    own = sweep(controllers(), plants, model=None)
    assert not np.array_equal(own.iae, result.iae)
    sim = dsmc.simulate(dsmc.Controller(), plants[1], SINE, X0, horizon=3.0, dt=1e-3, mode="sampled")
    assert own.iae[0, 1] == dsmc.metrics(sim.t, sim.x[:, 0] - sim.reference[:, 0], sim.u).iae


def test_parallel_equals_serial_and_the_controllers_are_left_alone():
    cs = controllers()
    plants = [p for p in perturbed(3) for _ in range(4)]  # 60 runs, enough to spread over threads
    results = [sweep(cs, plants, threads=n, noise=dsmc.MeasurementNoise(x1=1e-3, seed=5)) for n in (None, 1, 2, 3)]
    for other in results[1:]:
        for name in (*FIELDS, "final_chi_hat", "completed"):
            np.testing.assert_array_equal(getattr(other, name), getattr(results[0], name), err_msg=name)
    assert cs[0] == dsmc.Controller() and cs[0].elapsed is None and cs[3].v == 0.0 and cs[4].integral == 0.0


def test_noise_of_run_on_plant_j_is_drawn_from_seed_plus_j():
    noise = dsmc.MeasurementNoise(x1=1e-3, x2=1e-2, seed=11)
    plants = perturbed(3)
    result = sweep([dsmc.SuperTwisting()], plants, noise=noise)
    sim = dsmc.simulate(dsmc.SuperTwisting(), Mismatched(plants[2]), SINE, X0, horizon=3.0, dt=1e-3,
                        mode="sampled", noise=noise.with_seed(13))
    assert result.total_variation_u[0, 2] == dsmc.metrics(sim.t, sim.x[:, 0] - sim.reference[:, 0], sim.u).total_variation_u


def test_a_run_that_fails_is_recorded_not_raised():
    falling = dsmc.InvertedPendulum(disturbance=dsmc.Disturbance(state_amp=1e3))
    result = dsmc.sweep([dsmc.Controller(), dsmc.Pid()], [PAPER, falling], SINE, (0.1, 0.0), horizon=3.0,
                        dt=1e-3, mode="sampled")
    assert result.completed.tolist() == [[True, False], [True, True]]
    assert np.isnan(result.iae[0, 1]) and np.isfinite(result.iae[1, 1])
    assert result.errors[0][0] is None and "simulation stopped at step" in result.errors[0][1]
    assert result.errors[1] == [None, None]


def test_progress_is_reported_and_an_exception_in_it_stops_the_sweep():
    calls = []
    sweep(controllers(), perturbed(2), progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (10, 10) and all(t == 10 for _, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep(controllers(), perturbed(3) * 20, progress=stop)


@pytest.mark.parametrize(
    "change, exception, message",
    [
        (dict(controllers=[object()]), TypeError, r"controllers\[0\] must be a Controller, Smc, SuperTwisting or Pid"),
        (dict(plants=[PAPER, "pendulum"]), dsmc.DsmcTypeError,
         r"plant must be an InvertedPendulum or an object with model\(t, x\) and acceleration\(t, x, u\) methods, not str"),
        (dict(reference="sine"), dsmc.DsmcTypeError, "reference"),
        (dict(threads=0), dsmc.DsmcError, r"threads must be an integer in \[1, 256\], not 0"),
        (dict(threads=257), dsmc.DsmcError, r"threads must be an integer in \[1, 256\], not 257"),
        (dict(threads=2.0), dsmc.DsmcTypeError, "threads must be an integer, not float"),
        (dict(chunks=2), dsmc.DsmcTypeError, "chunks applies only with an executor"),
        (dict(executor="pool"), dsmc.DsmcTypeError, "executor must be a concurrent.futures.Executor, not str"),
        (dict(mode="continuous", noise=dsmc.MeasurementNoise(x1=1e-3)), dsmc.DsmcError, "needs the sampled mode"),
        (dict(band=-1.0), dsmc.DsmcError, "band must be >= 0"),
        (dict(dt=0.0), dsmc.DsmcError, "dt must be > 0"),
        (dict(x0=[0.5]), dsmc.DsmcError, "x0 must have 2 entries"),
    ],
)
def test_bad_sweeps_raise_naming_the_culprit(change, exception, message):
    args = dict(controllers=[dsmc.Pid()], plants=[PAPER], reference=SINE, x0=X0, horizon=1.0, dt=1e-3,
                mode="sampled")
    args.update(change)
    with pytest.raises(exception, match=message):
        dsmc.sweep(**args)


def test_python_plants_and_callable_references_run_as_the_built_in_ones():
    """sweep takes plants written in Python (run in order, under the GIL) and callable references:
    the same numbers as the pendulum and the Sine."""
    cs = [dsmc.Controller(), dsmc.Pid()]
    result = dsmc.sweep(cs, [Mismatched(PAPER), PAPER], lambda t: SINE.at(t), X0, horizon=1.0, dt=1e-3, mode="sampled")
    native = dsmc.sweep(cs, [PAPER], SINE, X0, horizon=1.0, dt=1e-3, mode="sampled")
    assert result.completed.all() and result.shape == (2, 2) and repr(result) == "Sweep(2 controllers x 2 plants)"
    for name in (*FIELDS, "final_chi_hat"):
        np.testing.assert_array_equal(getattr(result, name)[:, 0], getattr(native, name)[:, 0], err_msg=name)
        np.testing.assert_array_equal(getattr(result, name)[:, 1], getattr(native, name)[:, 0], err_msg=name)


def test_an_executor_gives_the_local_result_bit_for_bit():
    """The plants cut into chunks, each a local sweep on a worker seeded as in the whole run."""
    from concurrent.futures import ThreadPoolExecutor

    cs, plants = controllers(), [p for p in perturbed(3) for _ in range(2)]
    noise = dsmc.MeasurementNoise(x1=1e-3, seed=5)
    local = sweep(cs, plants, noise=noise)
    calls = []
    with ThreadPoolExecutor(2) as executor:
        for chunks in (None, 1, 4, 100):
            split = sweep(cs, plants, noise=noise, executor=executor, chunks=chunks,
                          progress=lambda done, total: calls.append((done, total)))
            assert split == local, chunks
    assert calls[-1] == (30, 30)
    assert dsmc.Sweep.concatenate([local]) == local
    with pytest.raises(dsmc.DsmcError, match="chunks must be an integer >= 1"):
        with ThreadPoolExecutor(1) as executor:
            sweep(cs, plants, executor=executor, chunks=0)


def test_a_process_executor_gives_the_local_result():
    from concurrent.futures import ProcessPoolExecutor

    cs, plants = [dsmc.Controller(), dsmc.Pid()], perturbed(2)
    with ProcessPoolExecutor(2) as executor:
        assert sweep(cs, plants, executor=executor) == sweep(cs, plants)
