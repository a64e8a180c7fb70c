"""Many closed loops at once: every controller on every plant, reduced to metrics as it goes.

``sweep`` runs the whole grid in this process (the built-in pendulums in parallel in Rust,
plants written in Python one after another, as they need the GIL), or, given ``executor=`` (any
``concurrent.futures.Executor``), splits the plants into chunks that each run the local sweep on
a worker. Every dsmc object pickles, so the executor may run in other processes or machines (a
``ProcessPoolExecutor``, a Dask cluster's ``client.get_executor()``): that is how plants written
in Python use many cores (define their class at module level, so that it pickles). Each run is a
function of its own inputs (the noise of plant j is drawn from seed + j whatever chunk it lands
in), so the result is the same bit for bit however the work is split.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from dsmc._dsmc import sweep_local
from dsmc.errors import DsmcError, DsmcTypeError

__all__ = ["METRICS", "Sweep", "sweep"]

#: The metrics of each run, arrays of shape (controllers, plants).
METRICS = (
    "iae",
    "ise",
    "itae",
    "rms_after",
    "max_after",
    "settling_time",
    "control_energy",
    "max_abs_u",
    "total_variation_u",
    "high_frequency_energy_u",
    "final_chi_hat",
)


@dataclass(frozen=True, eq=False)
class Sweep:
    """The metrics of every run of a ``sweep``, as arrays of shape (controllers, plants): entry
    [i, j] is controller i on plant j, the metrics of ``dsmc.metrics`` on the true error x1 - x1d
    and the applied u. A run that stopped (e.g. the pendulum fell to |x1| = pi/2, where b = 0) has
    NaN metrics, ``completed`` False and its reason in ``errors[i][j]``."""

    iae: npt.NDArray[np.float64]
    ise: npt.NDArray[np.float64]
    itae: npt.NDArray[np.float64]
    rms_after: npt.NDArray[np.float64]
    max_after: npt.NDArray[np.float64]
    #: NaN where the run ended outside the band.
    settling_time: npt.NDArray[np.float64]
    control_energy: npt.NDArray[np.float64]
    max_abs_u: npt.NDArray[np.float64]
    total_variation_u: npt.NDArray[np.float64]
    high_frequency_energy_u: npt.NDArray[np.float64]
    #: The switching gain at the end (chi^ for the paper's controller; a baseline's fixed gain).
    final_chi_hat: npt.NDArray[np.float64]
    #: True where the run reached the horizon.
    completed: npt.NDArray[np.bool_]
    #: Why each run stopped, None for those that completed.
    errors: list[list[str | None]]

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> Sweep:
        """A Sweep from the engine's dict of arrays."""
        return cls(**{f.name: values[f.name] for f in dataclasses.fields(cls)})

    @classmethod
    def concatenate(cls, parts: Sequence[Sweep]) -> Sweep:
        """The sweeps of consecutive chunks of plants, side by side (along the plants axis)."""
        if not parts:
            raise DsmcError("no sweeps to concatenate")
        values: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            if f.name == "errors":
                rows = len(parts[0].errors)
                values["errors"] = [sum((p.errors[i] for p in parts), []) for i in range(rows)]
            else:
                values[f.name] = np.concatenate([getattr(p, f.name) for p in parts], axis=1)
        return cls(**values)

    @property
    def shape(self) -> tuple[int, int]:
        """(controllers, plants)."""
        return self.iae.shape  # type: ignore[return-value]

    def __eq__(self, other: object) -> bool:
        """Equal when every array is equal (NaN where NaN) and the errors are the same."""
        if not isinstance(other, Sweep):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if f.name == "errors":
                if a != b:
                    return False
            elif not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
                return False
        return True

    def __repr__(self) -> str:
        return f"Sweep({self.shape[0]} controllers x {self.shape[1]} plants)"


def sweep(
    controllers: Sequence[Any],
    plants: Sequence[Any],
    reference: Any,
    x0: Any,
    *,
    horizon: float,
    dt: float,
    model: Any = None,
    mode: str | None = None,
    acceleration: str | None = None,
    plant_substeps: int | None = None,
    noise: Any = None,
    estimator: Any = None,
    warmup: float | None = None,
    after: float | None = None,
    band: float | None = None,
    cutoff_hz: float | None = None,
    threads: int | None = None,
    progress: Callable[[int, int], object] | None = None,
    executor: Executor | None = None,
    chunks: int | None = None,
    actuator: Any = None,
) -> Sweep:
    """Runs every controller on every plant from x0 and returns the metrics of each run.

    Each run starts from a copy of its controller as it is (the objects are not changed).
    `plants`: InvertedPendulum objects (run in parallel in Rust, without the GIL) or plants
    written in Python (objects with model(t, x) and acceleration(t, x, u), run one after another
    under the GIL; to use all cores with them, give a process-based `executor`). `model`: the
    nominal pendulum every controller sees (e.g. the paper's, while the plants' masses differ);
    None: each plant's own. `reference`, `horizon`, `dt`, `mode`, `acceleration`,
    `plant_substeps`, `noise`, `estimator`, `warmup` as for `simulate`; the runs on plant j draw
    their noise from seed + j, so on one plant every controller meets the same noise. `actuator`:
    an Actuator between each controller and its plant, as for `simulate`. The metrics
    are those of `metrics` (`after`, `band`, `cutoff_hz`) on the true error and the applied u.

    `threads`: worker threads for the pendulums (None: one per core; 1: in order on one thread).
    `executor`: run the plants in `chunks` pieces (default: 4 per worker the executor reports,
    else 8) on this `concurrent.futures.Executor` and put the pieces together: the same result,
    bit for bit, as a local run (an executor in other processes needs every argument to pickle:
    dsmc's objects do, a Python plant or reference must be importable, e.g. defined at module
    level). `progress`:
    None or a callable progress(done, total), called about every 50 ms locally, or as each chunk
    completes with an executor; an exception it raises (or Ctrl-C) stops the sweep and is raised
    here (pending chunks are cancelled). Raises DsmcError for invalid settings.
    """
    controllers, plants = list(controllers), list(plants)
    options = dict(
        horizon=horizon,
        dt=dt,
        model=model,
        mode=mode,
        acceleration=acceleration,
        plant_substeps=plant_substeps,
        noise=noise,
        estimator=estimator,
        warmup=warmup,
        after=after,
        band=band,
        cutoff_hz=cutoff_hz,
        threads=threads,
        actuator=actuator,
    )
    if executor is None:
        if chunks is not None:
            raise DsmcTypeError("chunks applies only with an executor")
        return Sweep.from_dict(sweep_local(controllers, plants, reference, x0, progress=progress, **options))
    if not isinstance(executor, Executor):
        raise DsmcTypeError(f"executor must be a concurrent.futures.Executor, not {type(executor).__name__}")
    if not plants:
        return Sweep.from_dict(sweep_local(controllers, plants, reference, x0, **options))
    n = _chunk_count(executor, chunks, len(plants))
    bounds = np.linspace(0, len(plants), n + 1).round().astype(int)
    pieces = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]
    futures = [
        executor.submit(_chunk, controllers, plants[a:b], reference, x0, a, options) for a, b in pieces
    ]
    done = 0
    try:
        parts = []
        for (a, b), future in zip(pieces, futures):
            parts.append(Sweep.from_dict(future.result()))
            done += len(controllers) * (b - a)
            if progress is not None:
                progress(done, len(controllers) * len(plants))
    except BaseException:
        for future in futures:
            future.cancel()
        raise
    return Sweep.concatenate(parts)


def _chunk(
    controllers: list[Any], plants: list[Any], reference: Any, x0: Any, offset: int, options: dict[str, Any]
) -> dict[str, Any]:
    """One chunk on a worker: the local sweep of plants[offset:...], seeded as in the whole."""
    return sweep_local(controllers, plants, reference, x0, seed_offset=offset, **options)


def _chunk_count(executor: Executor, chunks: int | None, plants: int) -> int:
    """How many pieces to cut the plants into."""
    if chunks is not None:
        if isinstance(chunks, bool) or not isinstance(chunks, int) or chunks < 1:
            raise DsmcError(f"chunks must be an integer >= 1, not {chunks!r}")
        return min(chunks, plants)
    workers = getattr(executor, "_max_workers", None)
    return min(plants, 4 * workers if isinstance(workers, int) and workers > 0 else 8)
