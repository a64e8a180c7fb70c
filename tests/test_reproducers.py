"""The reproducers of issue 13 (D1, D2, D3, D5-D13), each asserting the right behaviour: a
DsmcError naming the argument, a MemoryError naming the size, a KeyboardInterrupt soon after the
signal, or a correct finite result. Never an abort, a hang or a NaN: every call that a broken
implementation would make long has a bounded size, so that it fails detectably instead of hanging."""

import itertools
import math
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import dsmc

PENDULUM = dsmc.InvertedPendulum()
SINE = dsmc.Sine.paper()
X0 = [0.5, -1.0]
DT = 1e-3
ARM = dsmc.TwoLinkArm.standard()
ARM_X0 = [[0.1, -0.1], [0.0, 0.0]]
ARM_REFERENCE = [0.0, 0.0]

#: The alarm fires this long after the call starts.
ALARM = 0.2
#: Seconds after the alarm within which the call must have raised. The requirement is 0.5 s (the
#: binding looks every 50 ms, about 0.05 s late here); the margin is for a loaded 2-core machine,
#: and still catches a look put off by heavy samples (2 s late before Watch::for_mode). Every
#: interrupted call below would run for minutes if it ignored the signal.
BOUND = 2.0


def interrupted(call):
    """Runs call() with SIGALRM raising KeyboardInterrupt ALARM seconds in; returns the seconds from
    the alarm to the KeyboardInterrupt (asserting it came)."""

    def handler(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, handler)
    start = time.monotonic()
    signal.setitimer(signal.ITIMER_REAL, ALARM)
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        return time.monotonic() - (start + ALARM)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def assert_finite(value):
    assert np.all(np.isfinite(np.asarray(value, dtype=float)))


# D1: allocations that cannot succeed are a MemoryError naming the size, not an abort --------------


@pytest.mark.parametrize(
    "horizon, dt",
    [(1e9, 1e-3), (10.0, 1e-12)],
    ids=["horizon=1e9", "dt=1e-12"],
)
def test_d1_the_issues_runs_are_refused_for_their_time_resolution(horizon, dt):
    """The issue's own runs now stop earlier: their times t0 + k dt would not resolve dt."""
    controller = dsmc.Controller()
    with pytest.raises(dsmc.DsmcError, match="cannot resolve dt"):
        dsmc.simulate(controller, PENDULUM, SINE, X0, horizon=horizon, dt=dt)
    assert controller == dsmc.Controller()


def test_d1_simulate_too_many_samples_is_a_memory_error():
    """4e9 samples of every signal: the largest run whose times still resolve dt, far too big."""
    controller = dsmc.Controller()
    with pytest.raises(MemoryError, match=r"\d+ bytes .*horizon"):
        dsmc.simulate(controller, PENDULUM, SINE, X0, horizon=4e6, dt=1e-3)
    assert controller == dsmc.Controller()


def test_d1_simulate_multi_too_many_samples_is_a_memory_error():
    controller = dsmc.Controller(channels=2)
    with pytest.raises((MemoryError, dsmc.DsmcError), match=r"\d+ bytes|cannot resolve dt"):
        dsmc.simulate(controller, ARM, ARM_REFERENCE, ARM_X0, horizon=1e9, dt=1e-3)
    with pytest.raises(MemoryError, match=r"\d+ bytes"):
        dsmc.simulate(controller, ARM, ARM_REFERENCE, ARM_X0, horizon=4e6, dt=1e-3)
    assert controller.elapsed is None


def test_d1_under_an_address_space_limit_is_a_memory_error():
    """horizon=1e4 at 1 kHz records 1e7 samples of every signal (GiBs): under a 1 GiB
    address-space limit, a MemoryError (in a child, so that the limit does not stay)."""
    script = textwrap.dedent(
        """
        import resource
        import dsmc
        resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
        try:
            dsmc.simulate(dsmc.Controller(), dsmc.InvertedPendulum(), dsmc.Sine.paper(), [0.5, -1],
                          horizon=1e4, dt=1e-3)
        except MemoryError as error:
            print("MemoryError:", error)
        else:
            print("no error")
        """
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("MemoryError:") and "bytes" in result.stdout, result.stdout


def test_d1_a_run_need_not_record_every_sample():
    sim = dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=20.0, dt=DT, record_every=1000)
    assert len(sim.t) <= 22
    assert_finite(sim.x)


# D2: every long run answers Ctrl-C -------------------------------------------------------------


def test_d2_simulate_sampled_with_many_substeps_is_interrupted():
    controller = dsmc.Controller()
    # 1e5 samples of 1e5 RK4 substeps: minutes if the signal were ignored.
    late = interrupted(
        lambda: dsmc.simulate(
            controller, PENDULUM, SINE, X0, horizon=100.0, dt=DT, mode="sampled", plant_substeps=100_000
        )
    )
    assert late < BOUND
    assert controller == dsmc.Controller()


def test_d2_simulate_continuous_is_interrupted():
    controller = dsmc.Controller()
    late = interrupted(
        lambda: dsmc.simulate(controller, PENDULUM, SINE, X0, horizon=4e5, dt=1e-4, record_every=10**6)
    )
    assert late < BOUND
    assert controller == dsmc.Controller()


def test_d2_simulate_multi_is_interrupted():
    controller = dsmc.Controller(channels=2)
    late = interrupted(
        lambda: dsmc.simulate(
            controller, ARM, ARM_REFERENCE, ARM_X0, horizon=100.0, dt=DT, mode="sampled", plant_substeps=100_000
        )
    )
    assert late < BOUND
    assert controller.elapsed is None


def test_d2_a_sweep_in_progress_is_interrupted():
    controllers = [dsmc.Controller(chi_hat_max=3.0)]
    late = interrupted(
        lambda: dsmc.sweep(
            controllers, [PENDULUM], SINE, X0, horizon=100.0, dt=DT, mode="sampled", plant_substeps=100_000
        )
    )
    assert late < BOUND
    assert controllers[0] == dsmc.Controller(chi_hat_max=3.0)


class SlowPlant:
    """The paper's pendulum in Python, slow enough (a sleep per call) that one sample of 1e5 RK4
    substeps would take a minute."""

    def model(self, t, x):
        return PENDULUM.model(t, x)

    def acceleration(self, t, x, u):
        time.sleep(1e-4)
        return PENDULUM.acceleration(t, x, u)


def test_d2_a_python_plant_stops_within_the_sample():
    controller = dsmc.Controller()
    late = interrupted(
        lambda: dsmc.simulate(
            controller, SlowPlant(), SINE, X0, horizon=1.0, dt=DT, mode="sampled", plant_substeps=100_000
        )
    )
    assert late < BOUND
    assert controller == dsmc.Controller()


# D3: an infinite or huge iterable is refused without being iterated ------------------------------


@pytest.mark.parametrize(
    "make", [itertools.count, lambda: range(10**18)], ids=["count", "range(10**18)"]
)
def test_d3_step_refuses_an_endless_x(make):
    controller = dsmc.Controller()
    with pytest.raises(dsmc.DsmcError, match="x"):
        controller.step(0.0, make(), SINE, PENDULUM, DT)
    assert controller == dsmc.Controller()


@pytest.mark.parametrize(
    "make", [itertools.count, lambda: range(10**18)], ids=["count", "range(10**18)"]
)
def test_d3_step_refuses_an_endless_reference(make):
    with pytest.raises(dsmc.DsmcError, match="reference"):
        dsmc.Controller().step(0.0, X0, make(), PENDULUM, DT)


@pytest.mark.parametrize(
    "make", [itertools.count, lambda: range(10**18)], ids=["count", "range(10**18)"]
)
def test_d3_simulate_refuses_an_endless_x0(make):
    with pytest.raises(dsmc.DsmcError, match="x0"):
        dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, make(), horizon=0.01, dt=DT)


@pytest.mark.parametrize(
    "make", [itertools.count, lambda: range(10**18)], ids=["count", "range(10**18)"]
)
def test_d3_multi_step_refuses_an_endless_x(make):
    controller = dsmc.Controller(channels=2)
    with pytest.raises(dsmc.DsmcError, match="x"):
        controller.step(0.0, make(), ARM_REFERENCE, ARM, DT)
    assert controller.elapsed is None


# D5: the baselines refuse non-finite input ------------------------------------------------------


@pytest.mark.parametrize("make", [dsmc.Smc, dsmc.SuperTwisting, dsmc.Pid], ids=["Smc", "SuperTwisting", "Pid"])
def test_d5_baselines_refuse_a_nan_acceleration(make):
    controller = make()
    with pytest.raises(dsmc.DsmcError, match="acceleration"):
        controller.step(0.0, X0, SINE, PENDULUM, DT, acceleration=math.nan)


@pytest.mark.parametrize("make", [dsmc.Smc, dsmc.SuperTwisting, dsmc.Pid], ids=["Smc", "SuperTwisting", "Pid"])
def test_d5_baselines_never_return_an_infinite_output(make):
    controller = make()
    try:
        out = controller.step(0.0, [1e308, 0.0], SINE, PENDULUM, DT)
    except dsmc.DsmcError:
        return
    assert_finite([value for value in out.as_dict().values() if not isinstance(value, bool)])


# D6: configurations that can never step are refused ---------------------------------------------


@pytest.mark.parametrize("terminal_time", [1e-70, 1e200])
def test_d6_an_unusable_terminal_time_is_refused(terminal_time):
    with pytest.raises(dsmc.DsmcError, match="terminal_time"):
        dsmc.Controller(terminal_time=terminal_time)


def test_d6_a_denormal_gain_is_refused():
    with pytest.raises(dsmc.DsmcError, match="kd"):
        dsmc.Controller(gains=dsmc.Gains(kd=1e-320))


# D7: metrics are finite or an error -------------------------------------------------------------


def run_signals():
    t = np.arange(2001) * DT
    return t, 0.01 * np.sin(t), np.cos(t)


@pytest.mark.parametrize("cutoff_hz", [600.0, 1e308])
def test_d7_a_cutoff_above_nyquist_is_refused(cutoff_hz):
    t, e, u = run_signals()
    with pytest.raises(dsmc.DsmcError, match="cutoff_hz"):
        dsmc.metrics(t, e, u, cutoff_hz=cutoff_hz)


def test_d7_a_cutoff_above_nyquist_is_a_failed_run_of_a_sweep():
    """A sweep records each run's error in place of its metrics (it goes on with the others)."""
    result = dsmc.sweep([dsmc.Controller()], [PENDULUM], SINE, X0, horizon=0.1, dt=DT, cutoff_hz=1e308)
    assert "cutoff_hz" in result.errors[0][0]
    assert not np.asarray(result.completed).any()


def test_d7_huge_errors_give_finite_metrics_or_an_error():
    t, e, u = run_signals()
    try:
        result = dsmc.metrics(t, 1e200 * np.ones_like(e), u)
    except dsmc.DsmcError:
        return
    assert_finite([v for v in vars_of(result) if isinstance(v, float)])


def vars_of(result):
    return [getattr(result, name) for name in dir(result) if not name.startswith("_")]


def test_d7_a_non_uniform_t_is_refused():
    t, e, u = run_signals()
    t = t.copy()
    t[1000:] += 0.5 * DT
    with pytest.raises(dsmc.DsmcError, match="t"):
        dsmc.metrics(t, e, u)


# D8: odd inputs are refused, not converted ------------------------------------------------------


@pytest.mark.parametrize(
    "x",
    [{0: 0.49, 1: -0.9}, b"ab", {0.49, -0.9}, np.ma.masked_array([0.49, -0.9], mask=[0, 1]), [0.49 + 1j, -0.9],
     np.array([0.49 + 0j, -0.9])],
    ids=["dict", "bytes", "set", "masked", "complex", "complex array"],
)
def test_d8_odd_states_are_refused_naming_x(x):
    controller = dsmc.Controller()
    with pytest.raises(dsmc.DsmcError, match="x"):
        controller.step(0.0, x, SINE, PENDULUM, DT)
    assert controller == dsmc.Controller()


def test_d8_a_complex_gain_is_refused():
    with pytest.raises(dsmc.DsmcError, match="kp"):
        dsmc.Gains(kp=np.complex128(1 + 2j))


# D9: out-of-range integers are named errors ----------------------------------------------------


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: dsmc.MeasurementNoise(seed=-1), "seed"),
        (lambda: dsmc.sweep([dsmc.Controller()], [PENDULUM], SINE, X0, horizon=0.01, dt=DT, threads=-1), "threads"),
        (lambda: dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=0.01, dt=DT, mode="sampled",
                               plant_substeps=-1), "plant_substeps"),
        (lambda: dsmc.Controller(channels=-1), "channels"),
        (lambda: dsmc.Gains(kp=10**400), "kp"),
    ],
    ids=["seed", "threads", "plant_substeps", "channels", "kp"],
)
def test_d9_out_of_range_integers_are_named(call, name):
    with pytest.raises(dsmc.DsmcError, match=name):
        call()


# D10: a huge thread count is refused or harmless, quickly ----------------------------------------


def test_d10_a_huge_thread_count_is_quick():
    start = time.monotonic()
    try:
        results = dsmc.sweep([dsmc.Controller()], [PENDULUM], SINE, X0, horizon=0.01, dt=DT, threads=100_000)
    except dsmc.DsmcError as error:
        assert "threads" in str(error)
    else:
        assert len(results) == 1
    assert time.monotonic() - start < 5.0


# D11: one error family; the right names ----------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda: dsmc.Controller().step(0.0, [0.5, -1.0, 2.0], SINE, PENDULUM, DT),
        lambda: dsmc.Controller().step(0.0, np.zeros((2, 2)), SINE, PENDULUM, DT),
        lambda: dsmc.Controller().step(0.0, "ab", SINE, PENDULUM, DT),
        lambda: dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, [0.5], horizon=0.01, dt=DT),
        lambda: dsmc.Controller(channels=2).step(0.0, [0.0, 0.0], ARM_REFERENCE, ARM, DT),
        lambda: dsmc.metrics([0.0, DT], [0.0], [0.0, 0.0]),
    ],
    ids=["3 entries", "2x2", "string", "short x0", "multi x", "metrics lengths"],
)
def test_d11_shape_and_type_errors_are_dsmc_errors(call):
    with pytest.raises(dsmc.DsmcError):
        call()


def test_d11_horizon_is_called_horizon():
    with pytest.raises(dsmc.DsmcError, match="horizon") as info:
        dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=-1.0, dt=DT)
    assert "t_final" not in str(info.value)


def test_d11_a_singular_multi_b_is_named_b_as_a_matrix():
    controller = dsmc.Controller(channels=2)
    model = dsmc.MultiModel(f=[0.0, 0.0], b=[[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(dsmc.DsmcError, match="B") as info:
        controller.step(0.0, [[0.1, 0.1], [0.0, 0.0]], ARM_REFERENCE, model, DT)
    assert "b =" not in str(info.value)


# D12: the models refuse NaN and huge inputs like step does ---------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda: PENDULUM.model(0.0, [math.nan, 0.0]),
        lambda: PENDULUM.model(math.nan, [0.1, 0.0]),
        lambda: PENDULUM.acceleration(0.0, [math.nan, 0.0], 0.0),
        lambda: PENDULUM.acceleration(0.0, [0.1, 0.0], 1e308),
        lambda: ARM.model(0.0, [[math.nan, 0.0], [0.0, 0.0]]),
        lambda: ARM.acceleration(0.0, [[0.1, 0.0], [0.0, 0.0]], [math.nan, 0.0]),
        lambda: ARM.energy([math.nan, 0.0], [0.0, 0.0]),
        lambda: ARM.energy([0.0, 0.0], [1e300, 0.0]),
        lambda: SINE.at(math.nan),
        lambda: dsmc.Disturbance.paper()(math.nan, 0.0, 0.0),
        lambda: dsmc.Disturbance.paper()(0.0, 0.0, 1e308),
    ],
    ids=["model x", "model t", "acceleration x", "acceleration u", "arm model", "arm acceleration",
         "arm energy q", "arm energy huge", "sine", "disturbance t", "disturbance u"],
)
def test_d12_nan_or_huge_inputs_are_errors_not_nan(call):
    try:
        value = call()
    except dsmc.DsmcError:
        return
    if isinstance(value, dsmc.Model):
        value = list(value.as_dict().values())
    elif isinstance(value, dsmc.MultiModel):
        value = np.concatenate([np.ravel(value.f), np.ravel(value.b)])
    assert_finite(value)


# D13: a start time at which dt no longer counts is refused ---------------------------------------


def test_d13_a_huge_t0_is_refused():
    with pytest.raises(dsmc.DsmcError, match="t0"):
        dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=0.1, dt=DT, t0=1e17)


def test_d13_a_moderate_t0_has_distinct_times():
    sim = dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=0.1, dt=DT, t0=1e5)
    assert np.all(np.diff(sim.t) > 0)
