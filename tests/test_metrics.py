"""dsmc.metrics against values computed by hand on simple signals, and its errors."""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest

import dsmc
from conftest import X0


def grid(t_final, dt):
    return np.arange(round(t_final / dt) + 1) * dt


def test_constant_error_and_a_ramp_of_control():
    # e = 0.2 and u = t on [0, 2]: IAE = 0.4, ISE = 0.08, ITAE = 0.2 * 2^2 / 2 = 0.4, TV(u) = 2,
    # max |u| = 2; the trapezoid is exact on these, and on u^2 = t^2 it errs by dt^2 T / 6.
    t = grid(2.0, 1e-3)
    m = dsmc.metrics(t, np.full_like(t, 0.2), t, after=1.0)
    assert m.iae == pytest.approx(0.4, abs=1e-12) and m.ise == pytest.approx(0.08, abs=1e-12)
    assert m.itae == pytest.approx(0.4, abs=1e-12)
    assert m.control_energy == pytest.approx(8.0 / 3.0, abs=2.0 * 1e-6 / 6.0 + 1e-12)
    assert m.total_variation_u == pytest.approx(2.0, abs=1e-12) and m.max_abs_u == 2.0
    assert m.rms_after == pytest.approx(0.2, abs=1e-13) and m.max_after == 0.2
    assert m.settling_time is None  # 0.2 never enters the default band of 0.01


def test_after_counts_only_the_late_samples():
    # e = 1 before t = 1, then 0.1: max and RMS after 1 s see only 0.1.
    t = grid(2.0, 0.01)
    e = np.where(t < 1.0 - 1e-9, 1.0, 0.1)
    m = dsmc.metrics(t, e, np.zeros_like(t), after=1.0)
    assert m.max_after == 0.1 and m.rms_after == pytest.approx(0.1, rel=1e-14)
    assert dsmc.metrics(t, e, np.zeros_like(t), after=0.0).max_after == 1.0


def test_settling_time_is_the_entry_into_the_band_for_good():
    # e = exp(-t) enters |e| <= band at t = ln(1 / band): the first sample at or after it.
    t = grid(10.0, 1e-3)
    e = np.exp(-t)
    for band in (0.01, 0.1):
        settle = dsmc.metrics(t, e, e, band=band).settling_time
        assert math.log(1 / band) <= settle < math.log(1 / band) + 1e-3
    late = e.copy()
    late[9000] = 0.5  # an excursion at t = 9 s restarts the clock
    assert dsmc.metrics(t, late, e).settling_time == pytest.approx(9.001, abs=1e-9)


def test_chattering_lives_above_the_cutoff():
    # u = +-1 alternating every sample at 1 kHz (500 Hz): TV = 2 per sample, and the 5 Hz
    # high-pass keeps all of its energy (|H|^2 = r^4 / (1 + r^4), r = 100: 1 - 1e-8), while a
    # 0.5 Hz sine of the same energy keeps r^4 = 1e-4 of it (plus a start-up transient).
    t = grid(10.0, 1e-3)
    square = np.where(np.arange(len(t)) % 2 == 0, 1.0, -1.0)
    m = dsmc.metrics(t, np.zeros_like(t), square)
    assert m.total_variation_u == pytest.approx(2.0 * (len(t) - 1), rel=1e-15)
    assert m.control_energy == pytest.approx(10.0, rel=1e-12)
    # The bilinear filter's gain at Nyquist is exactly 1: the share is 1 but for the first samples.
    assert m.high_frequency_energy_u == pytest.approx(10.0, rel=2e-3)
    slow = math.sqrt(2.0) * np.sin(2 * math.pi * 0.5 * t)
    # The sine starts as a ramp of slope 2 pi f A; its high-passed start (height ~ A f / fc,
    # decaying at 2 pi fc) adds up to (A f / fc)^2 / (2 pi fc) of energy; 2 % covers the warping.
    for fc in (5.0, 1.0):  # the cutoff is an argument
        r4 = (0.5 / fc) ** 4
        transient = 2.0 * (0.5 / fc) ** 2 / (2 * math.pi * fc) / 10.0
        share = dsmc.metrics(t, np.zeros_like(t), slow, cutoff_hz=fc).high_frequency_energy_u / 10.0
        assert abs(share - r4 / (1 + r4)) < 0.02 * r4 / (1 + r4) + transient, (fc, share)


def test_metrics_of_a_simulation_match_numpy():
    controller = dsmc.Controller()
    sim = dsmc.simulate(controller, dsmc.InvertedPendulum(), dsmc.Sine.paper(), X0, horizon=5.0, dt=1e-3)
    e = sim.x[:, 0] - sim.reference[:, 0]
    m = dsmc.metrics(sim.t, e, sim.u, after=2.0)
    trapezoid = getattr(np, "trapezoid", None) or np.trapz
    assert m.iae == pytest.approx(trapezoid(np.abs(e), sim.t), rel=1e-12)
    assert m.ise == pytest.approx(trapezoid(e**2, sim.t), rel=1e-12)
    assert m.itae == pytest.approx(trapezoid(sim.t * np.abs(e), sim.t), rel=1e-12)
    assert m.control_energy == pytest.approx(trapezoid(sim.u**2, sim.t), rel=1e-12)
    late = sim.t >= 2.0
    assert m.rms_after == pytest.approx(np.sqrt(np.mean(e[late] ** 2)), rel=1e-12)
    assert m.max_after == np.max(np.abs(e[late])) and m.max_abs_u == np.max(np.abs(sim.u))
    assert m.total_variation_u == pytest.approx(np.sum(np.abs(np.diff(sim.u))), rel=1e-12)


def test_sequences_and_integer_arrays_are_accepted_and_as_dict_lists_every_field():
    # Samples 1 s apart: the chattering cutoff must lie below their Nyquist frequency, 0.5 Hz.
    m = dsmc.metrics([0, 1, 2], [1, 1, 1], np.array([0, 1, 0]), cutoff_hz=0.25)
    assert m.iae == 2.0 and m.total_variation_u == 2.0
    d = m.as_dict()
    assert set(d) == {
        "iae", "ise", "itae", "rms_after", "max_after", "settling_time", "control_energy", "max_abs_u",
        "total_variation_u", "high_frequency_energy_u",
    }
    assert d["settling_time"] is None and d["iae"] == 2.0
    assert m == dsmc.metrics([0, 1, 2], [1, 1, 1], [0, 1, 0], cutoff_hz=0.25)


def test_the_cutoff_lies_below_nyquist_and_the_step_is_constant():
    t = np.arange(5) * 1e-3
    assert dsmc.metrics(t, np.zeros(5), np.zeros(5), cutoff_hz=499.0).iae == 0.0
    with pytest.raises(dsmc.DsmcError, match=r"cutoff_hz must lie in \(0, 1 / \(2 dt\)\): below the Nyquist frequency"):
        dsmc.metrics(t, np.zeros(5), np.zeros(5), cutoff_hz=500.0)
    with pytest.raises(dsmc.DsmcError, match="cutoff_hz must lie in"):
        dsmc.metrics([0, 1, 2], [0, 0, 0], [0, 0, 0])  # the default 5 Hz above 0.5 Hz
    with pytest.raises(dsmc.DsmcError, match=r"time step must lie in one constant step \(to 1e-6 of it\)"):
        dsmc.metrics([0.0, 1.0, 2.5], [0, 0, 0], [0, 0, 0], cutoff_hz=0.1)
    assert dsmc.metrics([0.0, 1e-3, 2.0000001e-3], [0, 0, 0], [0, 0, 0]).iae == 0.0  # within 1e-6 of the step
    with pytest.raises(dsmc.DsmcError, match="the metrics' sums overflowed"):
        dsmc.metrics(t, np.full(5, 1e200), np.zeros(5))


BAD = {
    "lengths differ": (dict(e=[0.0, 0.0]), dsmc.DsmcError, "t, e and u must have the same length"),
    "NaN in e": (dict(e=[0.0, math.nan, 0.0]), dsmc.DsmcError, "e is not finite"),
    "t not increasing": (dict(t=[0.0, 1e-3, 1e-3]), dsmc.DsmcError, "time step must be > 0"),
    "negative band": (dict(band=-0.1), dsmc.DsmcError, "band must be >= 0"),
    "zero cutoff": (dict(cutoff_hz=0.0), dsmc.DsmcError, "cutoff_hz must be > 0"),
    "NaN after": (dict(after=math.nan), dsmc.DsmcError, "after is not finite"),
    "2-D t": (dict(t=np.zeros((3, 1))), dsmc.DsmcError, r"t must have one entry per sample \(1-D\), got an array of shape \[3, 1\]"),
    "strings in u": (dict(u=["a", "b", "c"]), dsmc.DsmcTypeError, r"u\[0\] must be a number, not str"),
    "bools in e": (dict(e=[True, False, True]), dsmc.DsmcTypeError, r"e\[0\] must be a number, not bool"),
    "a number for e": (dict(e=1.0), dsmc.DsmcTypeError, "e must be a 1-D list, tuple or array of numbers, not float"),
    "a masked t": (
        dict(t=np.ma.masked_array([0.0, 1e-3, 2e-3], mask=[0, 1, 0])), dsmc.DsmcTypeError, "masked array.s hidden values"
    ),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_input_raises_naming_the_culprit(case):
    change, exception, message = BAD[case]
    args = dict(t=[0.0, 1e-3, 2e-3], e=[0.0, 0.0, 0.0], u=[0.0, 0.0, 0.0])  # valid as they stand
    args.update(change)
    with pytest.raises(exception, match=message):
        dsmc.metrics(**args)


def test_the_valid_base_of_the_bad_inputs_passes():
    assert dsmc.metrics(t=[0.0, 1e-3, 2e-3], e=[0.0, 0.0, 0.0], u=[0.0, 0.0, 0.0]).iae == 0.0


def test_long_runs_are_read_in_chunks_in_place_and_agree_with_numpy():
    """Past the binding's chunk of 16,384 samples (two chunks and a part), from a strided view, a
    contiguous array, lists and float32 arrays (converted): the same bits for the first two, and the
    integrals NumPy's trapezoid gives."""
    n = 2 * 16_384 + 77
    t = np.arange(n) * 1e-3
    wide = np.zeros((n, 2))
    wide[:, 0] = 0.3 * np.cos(5 * t) * np.exp(-t)
    e_strided, u = wide[:, 0], np.sin(2 * t) + 0.1 * np.sign(np.sin(40 * t))
    assert not e_strided.flags.c_contiguous
    m = dsmc.metrics(t, e_strided, u)
    assert m == dsmc.metrics(t, np.ascontiguousarray(e_strided), u)
    assert m == dsmc.metrics(t, list(e_strided), u.tolist())
    e = np.ascontiguousarray(e_strided)
    assert m.iae == pytest.approx(np.trapezoid(np.abs(e), t), rel=1e-12)
    assert m.ise == pytest.approx(np.trapezoid(e * e, t), rel=1e-12)
    assert m.itae == pytest.approx(np.trapezoid(t * np.abs(e), t), rel=1e-12)
    assert m.control_energy == pytest.approx(np.trapezoid(u * u, t), rel=1e-12)
    assert m.total_variation_u == pytest.approx(np.abs(np.diff(u)).sum(), rel=1e-12)
    assert m.max_abs_u == np.abs(u).max()
    single = dsmc.metrics(t, e.astype(np.float32), u.astype(np.float32))
    assert single.iae == pytest.approx(m.iae, rel=1e-6)


def test_arrays_that_cannot_be_read_in_place_are_converted_first():
    """A field of a packed record array (a stride of 12 bytes, not a whole float64) and a
    misaligned buffer give the metrics of their values, as a contiguous copy does."""
    n = 3 * 16_384 + 5
    t = np.arange(n) * 1e-3
    e, u = 0.2 * np.sin(3 * t), np.cos(t)
    want = dsmc.metrics(t, e, u)
    packed = np.zeros(n, dtype=[("e", "f8"), ("k", "i4"), ("u", "f8")])
    packed["e"], packed["k"], packed["u"] = e, -1, u
    assert packed["e"].strides == (20,)
    assert dsmc.metrics(t, packed["e"], packed["u"]) == want
    misaligned = np.ndarray((n,), dtype=np.float64, buffer=bytearray(8 * n + 1), offset=1)
    misaligned[:] = e
    assert not misaligned.flags.aligned
    assert dsmc.metrics(t, misaligned, u) == want


def test_an_array_resized_by_a_signal_handler_mid_call_is_an_error():
    """Between chunks Python may run (a signal handler); an array it resized is refused, not read."""
    n = 60_000_000
    t = np.arange(n) * 1e-3
    e, u = np.broadcast_to(0.01, n), np.broadcast_to(1.0, n)

    def handler(signum, frame):
        t.resize(1000, refcheck=False)

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, 0.05)
    try:
        with pytest.raises(dsmc.DsmcError, match="t changed shape while metrics read it"):
            dsmc.metrics(t, e, u)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
