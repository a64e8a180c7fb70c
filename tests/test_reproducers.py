"""The reproducers of issue 13 (D1, D2, D3, D5-D13), each asserting the right behaviour: a
DsmcError naming the argument, a MemoryError naming the size, a KeyboardInterrupt soon after the
signal, or a correct finite result. Never an abort, a hang or a NaN: every call that a broken
implementation would make long has a bounded size, so that it fails detectably instead of hanging."""

import importlib.util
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


def test_d7_a_cutoff_above_nyquist_is_refused_by_a_sweep_before_any_run():
    """Once recorded as every run's error (each run failed alike); since E16 refused up front."""
    with pytest.raises(dsmc.DsmcError, match="cutoff_hz"):
        dsmc.sweep([dsmc.Controller()], [PENDULUM], SINE, X0, horizon=0.1, dt=DT, cutoff_hz=1e308)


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


# Issue 24 (hardening, round 2): E1-E21 --------------------------------------------------------------

#: A sweep of one of these runs would go on for a minute or more (1e5 RK4 substeps a sample) if
#: nothing stopped it.
LONG_SWEEP = dict(horizon=5.0, dt=DT, mode="sampled", plant_substeps=100_000)


def _pool(kind, workers):
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    return (ThreadPoolExecutor if kind == "threads" else ProcessPoolExecutor)(workers)


def _free_within(executor, seconds):
    """True when every worker of ``executor`` takes new work within ``seconds`` (a chunk still
    running would hold its worker for minutes)."""
    futures = [executor.submit(abs, -k) for k in range(4)]
    start = time.monotonic()
    for future in futures:
        future.result(timeout=max(0.01, seconds - (time.monotonic() - start)))
    return time.monotonic() - start < seconds


@pytest.mark.parametrize("kind", ["threads", "processes"])
def test_e2_ctrl_c_stops_the_running_chunks_of_an_executor(kind):
    """E2: Ctrl-C during sweep(executor=...) raises within the bound, and the chunks already
    running stop too (before, a thread pool's chunks ran to their end: the process stayed alive)."""
    with _pool(kind, 2) as executor:
        _free_within(executor, 60.0)  # the workers started (a process pool's take a moment)
        plants = [PENDULUM, dsmc.InvertedPendulum(cart_mass=1.2)]
        late = interrupted(
            lambda: dsmc.sweep([dsmc.Controller()], plants, SINE, X0, executor=executor, chunks=2, **LONG_SWEEP)
        )
        assert late < BOUND
        assert _free_within(executor, BOUND), "a chunk is still running after Ctrl-C"


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="dask.distributed is not installed")
def test_e2_ctrl_c_stops_the_running_chunks_on_a_dask_cluster():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, Client(cluster) as client:
        executor = client.get_executor()
        late = interrupted(
            lambda: dsmc.sweep([dsmc.Controller()], [PENDULUM], SINE, X0, executor=executor, **LONG_SWEEP)
        )
        assert late < BOUND
        assert client.submit(abs, -1, pure=False).result(timeout=BOUND + 1.0) == 1


def test_e2_tune_on_a_thread_pool_answers_ctrl_c():
    pytest.importorskip("cma")
    with _pool("threads", 2) as executor:
        late = interrupted(
            lambda: dsmc.tune("paper", [PENDULUM], SINE, X0, budget=4, popsize=2, executor=executor, **LONG_SWEEP)
        )
        assert late < BOUND
        assert _free_within(executor, BOUND)


class _RaisingProgress:
    """A progress callback that raises on its third call: about 100 ms in when it is called
    every 50 ms; never, before E3's fix, while no run had finished."""

    def __init__(self):
        self.calls = 0

    def __call__(self, done, total):
        self.calls += 1
        if self.calls >= 3:
            raise RuntimeError("stop from progress")


@pytest.mark.parametrize("where", ["local", "python plant", "threads"])
def test_e3_progress_is_called_every_50_ms_while_runs_go_on(where):
    """E3: progress is called about every 50 ms even when no run finishes, so that an exception
    from it stops a sweep of long runs at once (before: 9.5 s, the first run's end)."""
    plants = [SlowPlant()] if where == "python plant" else [PENDULUM]
    # A Python plant's sample is one look (SlowPlant's 1e5 substeps would take 10 s): its run is
    # long through its samples instead (1e5 of them, 40 s).
    settings = dict(horizon=100.0, dt=DT) if where == "python plant" else LONG_SWEEP
    progress = _RaisingProgress()
    start = time.monotonic()
    with _pool("threads", 1) as executor:
        extra = dict(executor=executor) if where == "threads" else {}
        with pytest.raises(RuntimeError, match="stop from progress"):
            dsmc.sweep([dsmc.Controller()], plants, SINE, X0, progress=progress, **extra, **settings)
        assert time.monotonic() - start < 0.15 + BOUND
        if where == "threads":
            assert _free_within(executor, BOUND)


@pytest.mark.parametrize("kind", ["differentiator", "observer"])
@pytest.mark.parametrize(
    "order, filtering",
    [(2**64 - 1, 1), (2, 2**64 - 1), (2**64 - 1, 2**64 - 1), (2**63, 2**63), (2**32 - 1, 1)],
)
def test_e1_a_tampered_estimator_pickle_with_a_huge_order_is_refused(kind, order, filtering):
    """E1: order + filtering wrapped in the core (order 2^64 - 1 and filtering 1 restored an
    'order 255' differentiator whose velocity stayed 0); now a DsmcError naming the order."""
    from dsmc._dsmc import _restore

    with pytest.raises(dsmc.DsmcError, match="order"):
        _restore("Estimator", (kind, (order, 1.0, filtering), None))
    with pytest.raises((dsmc.DsmcError, OverflowError)):
        _restore("Estimator", (kind, (2**64, 1.0, 0), None))


def test_e1_a_good_estimator_pickle_still_round_trips():
    import pickle

    d = dsmc.Differentiator(2, 5.0, filtering=1)
    d.update(0.3, 1e-3)
    assert pickle.loads(pickle.dumps(d)).__reduce__() == d.__reduce__()


def test_e4_the_issues_function_first_evaluated_at_rest():
    """E4: f = -c abs(x2) x2 first evaluated at rest, where both methods give 0; before, the
    complex step was kept and df/dx2 was half the true value everywhere else."""
    plant = dsmc.model_from(lambda t, x1, x2: -0.3 * abs(x2) * x2, lambda t, x1, x2: 1.0 + 0.0 * x1)
    plant.model(0.0, (0.0, 0.0))
    m = plant.model(0.1, (0.2, -1.5))
    assert math.isclose(m.df_dx2, -2.0 * 0.3 * 1.5, rel_tol=1e-8)
    assert plant.method["f"] == "central-difference"
    assert "disagrees" in plant.method_reason["f"] and "x2=-1.5" in plant.method_reason["f"]
    plant = dsmc.model_from(lambda t, x1, x2: abs(x1), lambda t, x1, x2: 1.0 + 0.0 * x1)
    plant.model(0.0, (0.0, 0.0))
    assert math.isclose(plant.model(0.0, (0.7, 0.0)).df_dx1, 1.0, rel_tol=1e-8)


@pytest.mark.parametrize("value", ["1.5", b"1.5", np.array("1.5"), np.datetime64("2020-01-01")])
def test_e19_model_from_refuses_a_function_returning_text(value):
    """E19: a function returning the string "1.5" was read as the number 1.5."""
    plant = dsmc.model_from(lambda t, x1, x2: value, lambda t, x1, x2: 1.0)
    with pytest.raises(dsmc.DsmcError, match="not numbers"):
        plant.model(0.0, (0.1, 0.0))


# The command line's convention (E5-E11, E17, E21 and issue 25's snags) ---------------------------


def run_cli(capsys, *argv):
    """``python -m dsmc *argv`` in this process: (exit status, stdout, stderr)."""
    from dsmc.cli import main

    try:
        code = main(list(argv), prog="dsmc")
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def assert_usage_error(capsys, argv, *words):
    """Exit status 2, one line on stderr naming ``words``, no traceback, nothing on stdout."""
    code, out, err = run_cli(capsys, *argv)
    assert code == 2, (code, err)
    assert err.count("\n") == 1 and "Traceback" not in err and out == "", err
    for word in words:
        assert word in err, err
    return err


def test_e5_an_unwritable_out_is_one_line_before_any_work(capsys, tmp_path):
    """E5: --out in an unwritable place was a traceback, after the whole study ran."""
    start = time.monotonic()
    assert_usage_error(capsys, ["paper", "--out", "/proc/forbidden"], "--out /proc/forbidden", "cannot write")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert_usage_error(capsys, ["paper", "--out", str(blocker)], "not a directory")
    assert_usage_error(capsys, ["paper", "--out", str(blocker / "below")], "cannot write")
    assert time.monotonic() - start < 5.0  # the paper study takes longer: it did not run


def test_e6_figures_and_json_are_written_whole_or_not_at_all(tmp_path):
    """E6: Ctrl-C while a figure was written left a truncated PNG."""
    from dsmc.plotting import save
    from dsmc.studies.common import write_json

    class Interrupted:
        def savefig(self, path, **kw):
            with open(path, "wb") as f:
                f.write(b"\x89PNG half")
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        save(Interrupted(), tmp_path, "figure")
    assert list(tmp_path.iterdir()) == []
    write_json(tmp_path / "a.json", {"x": 1.0})
    with pytest.raises(TypeError):
        write_json(tmp_path / "a.json", {"x": object()})
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]
    assert (tmp_path / "a.json").read_text() == '{\n  "x": 1.0\n}\n'


def test_e6_a_failed_study_leaves_no_empty_out(capsys, tmp_path):
    out = tmp_path / "new"
    code, _, err = run_cli(capsys, "compare", "--out", str(out), "--dt", "-1")
    assert code == 1 and "dt must be > 0" in err
    assert not out.exists()


@pytest.mark.parametrize("dpi", ["0", "1201", "1000000", "-3", "x"])
def test_e7_dpi_has_a_range(capsys, dpi):
    """E7: --dpi 1000000 was a std::bad_alloc traceback and 5000 took 218 s."""
    assert_usage_error(capsys, ["paper", "--out", "unused", "--dpi", dpi], "--dpi", "[1, 1200]")


@pytest.mark.parametrize(
    "argv, word",
    [(["--step-at", "20"], "--step-at"), (["--step-at", "0"], "--step-at"), (["--gains-at", "3"], "--gains-at"),
     (["--gains-at", "11.8"], "--gains-at"), (["--window", "0"], "--window"), (["--window", "nan"], "--window")],
)
def test_e8_setpoint_times_out_of_order_are_named(capsys, tmp_path, argv, word):
    """E8: bad times gave NumPy's "zero-size array" message, after the runs."""
    assert_usage_error(capsys, ["setpoint", "--out", str(tmp_path / "o"), *argv], word)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    "argv, word",
    [(["--counts", "0"], "--counts"), (["--counts", "-5"], "--counts"), (["--seeds", "0"], "--seeds"),
     (["--noise", "-1"], "--noise"), (["--horizon", "1"], "--horizon"), (["--seed", "-1"], "--seed")],
)
def test_e9_e10_sensors_bad_arguments_are_named(capsys, argv, word):
    """E9: sensors --counts 0 answered "no cutoff of the scan kept the pendulum up" (issue 25: it
    exits 2 naming counts); E10: --seeds 0 wrote NaN tokens into the JSON."""
    assert_usage_error(capsys, ["sensors", "--out", "unused", *argv], word)


def test_e9_sensors_run_raises_a_bad_setting_instead_of_calling_it_a_failed_run():
    from dsmc.studies.sensors import SensorSettings, run

    with pytest.raises(dsmc.DsmcError, match="counts"):
        run(SensorSettings(horizon=2.5, counts=0))


def test_e10_json_is_strict_with_a_note_of_each_null():
    """E10: NaN tokens, which strict parsers (JSON itself) reject."""
    import json

    from dsmc.studies.common import NULL_NOTE, write_json

    def strict(token):
        raise ValueError(f"not JSON: {token}")

    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        path = write_json(Path(d) / "x.json", {"a": math.nan, "b": [1.0, math.inf], "c": {"d": -math.inf}})
        data = json.loads(path.read_text(), parse_constant=strict)
    assert data["a"] is None and data["b"] == [1.0, None] and data["c"] == {"d": None}
    assert data[NULL_NOTE] == {"a": "nan", "b[1]": "inf", "c.d": "-inf"}


@pytest.mark.parametrize("runs", ["10000000000", "0", "1e10"])
def test_e11_robustness_runs_has_a_range(capsys, runs):
    """E11: --runs 1e10 (10000000000) was a NumPy memory traceback."""
    assert_usage_error(capsys, ["robustness", "--out", "unused", "--runs", runs], "--runs")


@pytest.mark.parametrize("tolerance", ["nan", "-1", "0", "inf"])
def test_e21_robustness_tolerance_must_be_positive(capsys, tolerance):
    """E21: --tolerance nan or -1 was accepted and reported 0 %."""
    assert_usage_error(capsys, ["robustness", "--out", "unused", "--tolerance", tolerance], "--tolerance")


@pytest.mark.parametrize(
    "study, option", [("soak", "--hours"), ("paper", "--horizon"), ("compare", "--dt"), ("arm", "--terminal-time")]
)
def test_e17_a_nan_option_is_named_as_the_option(capsys, study, option):
    """E17: --hours nan was reported as the core's "t_final"; now every float option is finite."""
    assert_usage_error(capsys, [study, "--out", "unused", option, "nan"], option, "finite")


def test_e17_a_nan_horizon_is_called_horizon():
    with pytest.raises(dsmc.DsmcError, match="horizon") as error:
        dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, X0, horizon=math.nan, dt=DT)
    assert "t_final" not in str(error.value)


class NanPlant:
    """The paper's pendulum whose acceleration turns NaN at t >= 0.1 s."""

    def model(self, t, x):
        return PENDULUM.model(t, x)

    def acceleration(self, t, x, u):
        return math.nan if t >= 0.1 else PENDULUM.acceleration(t, x, u)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_e17_a_plant_returning_nan_is_not_called_an_unstable_loop(mode):
    """Sampled, the NaN reached the plant state through RK4 and was called a divergence."""
    with pytest.raises(dsmc.DsmcError) as error:
        dsmc.simulate(dsmc.Controller(), NanPlant(), SINE, X0, horizon=1.0, dt=DT, mode=mode)
    assert "unstable loop" not in str(error.value) and "not finite" in str(error.value)
    assert error.value.diverged is False


@pytest.mark.parametrize(
    "argv, suggestion",
    [(["paper", "--terminal_time", "1"], "--terminal-time"), (["paper", "--horizn", "1"], "--horizon"),
     (["robustness", "--tolerence=1"], "--tolerance"), (["sensors", "--count", "4"], None)],
)
def test_issue_25_a_misspelt_option_gets_a_did_you_mean(capsys, argv, suggestion):
    """Before any other check (here --out is missing too)."""
    if suggestion is None:  # a unique prefix is argparse's abbreviation, not a misspelling
        assert_usage_error(capsys, argv, "--out")
    else:
        assert_usage_error(capsys, argv, f"did you mean {suggestion}?")


def test_e12_metrics_answers_ctrl_c_during_the_call():
    """E12: metrics ignored Ctrl-C until the call ended (1.7-7.3 s on 3e7-5e7 samples). Here 6e7
    samples (t 480 MB; e and u broadcast views, which metrics reads in place, as any float64
    array): the call is timed whole first, then interrupted a quarter of the way in, and must stop
    long before its end (it looks between chunks of 16,384 samples)."""
    n = 60_000_000
    t = np.arange(n) * 1e-3
    e, u = np.broadcast_to(0.01, n), np.broadcast_to(1.0, n)
    start = time.monotonic()
    dsmc.metrics(t, e, u)
    whole = time.monotonic() - start
    if whole < 0.4:
        pytest.skip(f"the whole call took {whole:.2f} s: too quick to interrupt a quarter in")

    def handler(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, handler)
    start = time.monotonic()
    signal.setitimer(signal.ITIMER_REAL, whole / 4)
    try:
        with pytest.raises(KeyboardInterrupt):
            dsmc.metrics(t, e, u)
        late = time.monotonic() - start - whole / 4
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    assert late < whole / 4, f"stopped {late:.2f} s after the signal, the whole call takes {whole:.2f} s"


@pytest.mark.parametrize(
    "settings, word",
    [(dict(error_weight=1e200), "error_weight"), (dict(effort_weight=1e300, max_force=1e9), "effort_weight"),
     (dict(max_force=1e200), "max_force"), (dict(dt=1.0), "dt"), (dict(fall_angle=10.0), "fall_angle"),
     (dict(horizon=1e9, dt=1e-6), "horizon / dt")],
)
def test_e13_gym_settings_that_give_an_infinite_reward_are_refused(settings, word):
    """E13: finite settings gave a reward of -inf."""
    pytest.importorskip("gymnasium")
    import dsmc.gym

    with pytest.raises(dsmc.DsmcError, match=word):
        dsmc.gym.PendulumTrackingEnv(**settings)


def test_e13_the_largest_gym_settings_give_finite_rewards():
    pytest.importorskip("gymnasium")
    import dsmc.gym

    env = dsmc.gym.PendulumTrackingEnv(error_weight=1e9, effort_weight=1e9, max_force=1e9, dt=0.1, fall_angle=1.5)
    env.reset(seed=0)
    for action in ([1.0], [-1.0], [1.0]):
        _, reward, terminated, _, _ = env.step(np.array(action))
        assert math.isfinite(reward)
        if terminated:
            break


@pytest.mark.parametrize("action", [np.zeros(2), np.zeros((1, 1)), np.zeros(0), [0.1, 0.2]])
def test_e13_a_gym_action_of_another_shape_is_refused(action):
    """E13: a shape-(2,) action was accepted (its first entry used)."""
    pytest.importorskip("gymnasium")
    import dsmc.gym

    env = dsmc.gym.PendulumTrackingEnv()
    env.reset(seed=0)
    with pytest.raises(dsmc.DsmcError, match="shape"):
        env.step(action)
    env.step(np.array([0.1]))
    env.step(0.1)


@pytest.mark.parametrize("u", [sys.float_info.max, -sys.float_info.max, 1.0000001e9, 1e300])
def test_e14_start_from_refuses_an_output_past_u0s_range(u):
    """E14: start_from accepted the largest double, and every step then failed with OVERFLOW."""
    controller = dsmc.Controller()
    with pytest.raises(dsmc.DsmcError, match=r"u must be in \[-1e9, 1e9\]|u .*\[-1e9, 1e9\]"):
        controller.start_from(u)
    assert controller == dsmc.Controller()
    controller.start_from(1e9)
    assert math.isfinite(controller.step(0.0, (0.2, 0.0), 0.2, PENDULUM, DT).u)


@pytest.mark.parametrize(
    "change, message",
    [(dict(x0=[math.nan, 0.0]), "x0 is not finite"), (dict(x0=[0.0, math.inf]), "x0 is not finite"),
     (dict(cutoff_hz=1e308), "cutoff_hz"), (dict(cutoff_hz=500.0), "cutoff_hz"),
     (dict(estimator="other dt"), "designed for dt = 0.01")],
)
@pytest.mark.parametrize("how", ["sweep", "tune"])
def test_e16_settings_that_fail_every_run_are_refused_up_front(change, message, how):
    """E16: a NaN x0, cutoff_hz=1e308 or an estimator designed for another dt made every run
    fail; tune then reported a misleading calibration error."""
    settings = dict(x0=X0, horizon=0.05, dt=DT)
    settings.update(change)
    if settings.get("estimator") == "other dt":
        settings.update(estimator=dsmc.FilteredDifference(20.0, 1e-2), mode="sampled")
    x0 = settings.pop("x0")
    if how == "tune":
        pytest.importorskip("cma")
        call = lambda: dsmc.tune("paper", [PENDULUM], SINE, x0, budget=2, **settings)  # noqa: E731
    else:
        call = lambda: dsmc.sweep([dsmc.Controller()], [PENDULUM, SlowPlant()], SINE, x0, **settings)  # noqa: E731
    start = time.monotonic()
    with pytest.raises(dsmc.DsmcError, match=message):
        call()
    assert time.monotonic() - start < 5.0


def test_e6_ctrl_c_in_a_study_is_one_line_and_leaves_no_empty_out(capsys, tmp_path, monkeypatch):
    """Ctrl-C during a study: exit status 130, one line, and the --out it created removed."""
    import dsmc.studies.setpoint as setpoint

    def interrupted_main(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(setpoint, "main", interrupted_main)
    out = tmp_path / "new"
    code, stdout, err = run_cli(capsys, "setpoint", "--out", str(out))
    assert (code, stdout, err) == (130, "", "dsmc setpoint: interrupted\n")
    assert not out.exists()
