"""What ``GET /api/run`` answers: one run of the tuner's settings, its signals and its metrics.

The metrics come from the full run. The signals are the full run too unless ``points`` asks for
fewer: then each signal is reduced to the minimum and the maximum of each of points / 2 equal
spans of samples (so a chattering u keeps its envelope on the plot), at the span's first and middle
time.

For a plant of N channels (``--plant arm``) each signal is a list of N lists, one per channel in
the order of ``channels`` (the channels' names), each as long as ``t``; ``metrics_per_channel``
holds each channel's metrics, and ``metrics`` the worse of them (the larger value of each; None
when a channel's is None).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from dsmc._dsmc import metrics, simulate
from dsmc.errors import DsmcError
from dsmc.tuner.plants import Study, plant_errors
from dsmc.tuner.settings import Run, SettingError, build, parse

__all__ = ["SIGNALS", "metrics_of", "run", "run_query", "worse"]

#: The signals of an answer besides t.
SIGNALS = ("x1", "reference", "u", "e", "sigma", "chi_hat")

_RECORD = ["t", "x", "u", "e", "sigma", "chi_hat", "saturated", "reference"]


def metrics_of(t: np.ndarray, e: np.ndarray, u: np.ndarray, saturated: np.ndarray, after: float) -> dict[str, Any]:
    """max |e| and RMS e after ``after`` (the terminal time), TV(u) and the rest of
    ``dsmc.metrics`` over the whole run (``after`` windows only the two errors), and the share of
    samples at the output limit."""
    m = metrics(t, e, u, after=after).as_dict()
    m["share_at_limit"] = float(np.mean(saturated)) if len(saturated) else 0.0
    m["after"] = after
    return m


def worse(per_channel: list[dict[str, Any]]) -> dict[str, Any]:
    """Of each metric the larger of the channels' values, None where a channel's is None."""
    return {
        k: None if any(m[k] is None for m in per_channel) else max(m[k] for m in per_channel)
        for k in per_channel[0]
    }


def _reduced(t: np.ndarray, signals: dict[str, np.ndarray], points: int) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Each signal (its last axis: time) as the (min, max) of points // 2 equal spans, at each span's
    first and middle time."""
    n = len(t)
    spans = max(points // 2, 1)
    if 2 * spans >= n:
        return t, signals
    edges = np.linspace(0, n, spans + 1).astype(np.int64)
    starts = edges[:-1]
    middles = (edges[:-1] + edges[1:] - 1) // 2
    times = np.empty(2 * spans)
    times[0::2], times[1::2] = t[starts], t[middles]
    out = {}
    for name, y in signals.items():
        reduced = np.empty(y.shape[:-1] + (2 * spans,))
        reduced[..., 0::2] = np.minimum.reduceat(y, starts, axis=-1)
        reduced[..., 1::2] = np.maximum.reduceat(y, starts, axis=-1)
        out[name] = reduced
    return times, out


def _json_list(y: np.ndarray) -> list[Any]:
    """``y`` as a list of floats (a list of such lists for 2-D), NaN and infinities as None (JSON has
    neither)."""
    if y.ndim == 2:
        return [_json_list(row) for row in y]
    values = y.tolist()
    if not np.isfinite(y).all():
        values = [v if math.isfinite(v) else None for v in values]
    return values


def _json_metrics(m: dict[str, Any]) -> dict[str, Any]:
    return {k: v if v is None or math.isfinite(v) else None for k, v in m.items()}


def run(study: Study, spec: Run, points: int | None = None) -> dict[str, Any]:
    """Simulates ``spec`` on ``study`` and returns the answer of /api/run: t, the signals, the
    metrics, the effective settings. Raises DsmcError for a run the core refuses or that fails,
    a user's plant raising included (whatever it raises: the run failed, not the tuner)."""
    reference = list(study.reference) if isinstance(study.reference, tuple) else study.reference
    x0 = [list(row) for row in study.x0] if study.channels else list(study.x0)
    with plant_errors(study):
        sim = simulate(spec.simulated, spec.plant, reference, x0, record=_RECORD, **spec.options)
    # (n,) per signal for one channel; (N, n) for N: one row per channel
    signals = {
        "x1": sim.x[:, 0], "reference": sim.reference[..., 0], "u": sim.u, "e": sim.e, "sigma": sim.sigma,
        "chi_hat": sim.chi_hat,
    }
    if study.channels:
        signals = {name: y.T for name, y in signals.items()}
    after = spec.controller.terminal_time
    try:
        if study.channels:
            per_channel = [metrics_of(sim.t, e, u, sat, after) for e, u, sat in zip(sim.e.T, sim.u.T, sim.saturated.T)]
            m = worse(per_channel)
        else:
            m = metrics_of(sim.t, sim.e, sim.u, sim.saturated, after)
    except DsmcError as error:
        raise SettingError("terminal_time", f"the metrics count from T: {error}") from error
    t, plotted = (sim.t, signals) if points is None else _reduced(sim.t, signals, points)
    answer: dict[str, Any] = {}
    if study.channels:
        answer = {"channels": list(study.channels), "metrics_per_channel": [_json_metrics(c) for c in per_channel]}
    return {
        **answer,
        "t": _json_list(t),
        **{name: _json_list(y) for name, y in plotted.items()},
        "metrics": _json_metrics(m),
        "output_limit": spec.controller.output_limit,
        "samples": len(sim.t),
        "settings": {k: v if not isinstance(v, float) or math.isfinite(v) else None for k, v in spec.values.items()},
    }


def run_query(study: Study, query: Mapping[str, str]) -> dict[str, Any]:
    """/api/run's answer to ``query`` (name -> text): the settings, and ``points`` (an integer >=
    100: reduce the signals to about that many points; default all). SettingError for a bad
    value, DsmcError for a run that fails."""
    query = dict(query)
    points_text = query.pop("points", None)
    points = None
    if points_text is not None:
        try:
            points = int(points_text)
        except ValueError:
            raise SettingError("points", f"must be a whole number >= 100, not {points_text!r}") from None
        if points < 100:
            raise SettingError("points", f"must be a whole number >= 100, not {points}")
    return run(study, build(study, parse(query)), points)
