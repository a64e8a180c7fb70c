"""The nominal model's partial derivatives computed for you, and a check of hand-written ones.

The law (13) needs, besides f and b of x2' = f(t, x1, x2) + b(t, x1, x2) u + d, their six first
partials. ``dsmc.Model`` defaults each partial to 0, so a forgotten one raises nothing and only
shows as a worse tracking error. This module removes the trap in two ways:

* ``model_from(f, b, d=...)`` takes f and b written as plain Python functions ``f(t, x1, x2)``
  (``math`` or NumPy) and returns a complete plant: ``model(t, x)`` gives a ``dsmc.Model`` with
  all six partials, ``acceleration(t, x, u)`` the true acceleration with the disturbance ``d``.
  ``model_from_multi`` is the same for N coupled channels (``dsmc.MultiModel``).
* ``check_model(plant, t, states)`` compares any plant's partials with central differences of
  its own f and b and warns, naming the partial, when one is off. ``simulate`` runs it on a Python
  plant at x(0) before each run and, after the first run with that plant object, at 24 states
  (16 along the run's trajectory, 8 beside the reference; ``check_along_run``, 312 ``model`` calls),
  so that a partial right at the start and wrong where the plant goes is caught.

How the partials are computed
-----------------------------
*Complex step* (where a function accepts complex input, e.g. NumPy's or ``cmath``'s functions,
``**``, arithmetic): g'(v) = Im g(v + i h) / h with h = 1e-20. There is no subtraction, so no
cancellation: the truncation error is h^2 |g'''| / 6 (about 1e-40 relative) and the result is g'
to rounding, as accurate as a closed form.

*Central differences* (otherwise, e.g. ``math.sin``, comparisons, ``abs``):
D(h) = (g(v + h) - g(v - h)) / (2 h). Its error is the truncation h^2 g'''/6 plus the rounding
of the two values, at most c eps |g| / h when each value carries a relative error c eps
(eps = 2.2e-16, c a few ulps; |g| the size of the terms summed in g, which exceeds |g| where
they cancel). The sum is smallest at h^3 = 3 c eps |g| / |g'''|; with |g| and |g'''| of the same
size on the scale max(1, |v|) of the variable this is h = cbrt(eps) max(1, |v|) = 6.1e-6
max(1, |v|) (the default), and the error is then about c eps^(2/3) = c 3.7e-11 times that
scale: ``central_difference_error`` (c = 4) gives 1.5e-10, i.e. about ten correct digits for a
smooth, well-scaled function; worse in proportion to |g'''| h^2 where g varies on lengths much
shorter than max(1, |v|). Measured on the paper's pendulum: at most 1.3e-10 absolute on df/dx1
(about 1e-11 relative), within the prediction (test_modeling.py).
The step is rounded so that v + h and v - h are exact (h is taken as their difference).

``method="auto"`` (the default) decides per function, at the first ``model`` call: the complex
step is used if the function accepts complex input *and* its complex-step partials agree there
with central differences within the latter's error estimate (this catches functions that accept
complex input but drop its imaginary part: ``abs``, ``np.abs``, ``np.real``, ``np.sign``, a
float array filled in place, ...); otherwise central differences. ``.method`` and repr say which
was chosen, ``.method_reason`` why. A function that later fails on complex input (a branch not
taken at the first point) is switched to central differences for good.

Cost per ``model`` call and function: one real evaluation plus 3 complex ones (2N + 1 for N
channels), or plus 6 real ones (4N + 2) with central differences.
"""

from __future__ import annotations

import math
import warnings
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from dsmc._dsmc import Model, MultiModel
from dsmc.errors import DsmcError

__all__ = [
    "CENTRAL_STEP",
    "COMPLEX_STEP",
    "AutoMultiPlant",
    "AutoPlant",
    "ModelCheck",
    "PartialCheck",
    "Point",
    "check_along_run",
    "check_model",
    "central_difference_error",
    "model_from",
    "model_from_multi",
]

#: Machine epsilon of float64.
EPS = float(np.finfo(np.float64).eps)

#: The default relative step of central differences, cbrt(eps) = 6.06e-6: h = CENTRAL_STEP max(1, |v|).
CENTRAL_STEP = EPS ** (1.0 / 3.0)

#: The complex step h of Im g(v + i h) / h.
COMPLEX_STEP = 1e-20

#: The relative agreement with central differences that "auto" asks of complex-step partials.
_DECIDE_RTOL = 1e-7

#: The smallest normal float64.
_TINY = float(np.finfo(np.float64).tiny)

#: The names of the two methods, as ``.method`` reports them.
COMPLEX = "complex-step"
CENTRAL = "central-difference"

#: A bound on the relative rounding error of one evaluation of a plant function, in units of eps
#: (a few roundings of sin, cos, products and a division).
_ROUNDING_ULPS = 4.0

#: How far beyond its own error estimate a finite difference may be off before a mismatch is
#: reported: the estimate is itself an estimate (of the leading truncation term and a bound on
#: rounding), good to a small factor.
_SAFETY = 10.0

_ComplexWarning: type[Warning] = getattr(np, "exceptions", np).ComplexWarning

_METHODS = {"auto": None, "complex": COMPLEX, "central": CENTRAL}

#: The six partials, in ``dsmc.Model`` order: (name, function, variable index in z = (x1, x2, t)).
_PARTIALS = (
    ("df_dx1", "f", 0),
    ("df_dx2", "f", 1),
    ("df_dt", "f", 2),
    ("db_dx1", "b", 0),
    ("db_dx2", "b", 1),
    ("db_dt", "b", 2),
)


def central_difference_error(value_scale: float, third_derivative: float, h: float) -> float:
    """The predicted error of a central difference with step h: h^2 |g'''| / 6 + 4 eps |g| / h.

    ``value_scale`` bounds the size of the terms that make up g (|g| itself unless they cancel),
    ``third_derivative`` bounds |g'''| near the point; 4 eps is the relative rounding assumed of
    one evaluation. With h = cbrt(eps) and both of order 1 this is 1.5e-10 (6e-12 truncation,
    1.5e-10 rounding).
    """
    return h * h * abs(third_derivative) / 6.0 + _ROUNDING_ULPS * EPS * abs(value_scale) / h


def _step(v: float, relative: float) -> float:
    """``relative`` max(1, |v|)."""
    return relative * max(1.0, abs(v))


# Evaluation of one user function at z = (x1..., x2..., t) ------------------------------------------


def _describe(z: np.ndarray, channels: int | None) -> str:
    """The point z as text, for messages."""
    v = np.real(z).tolist()
    if channels is None:
        return f"t={v[2]!r}, x1={v[0]!r}, x2={v[1]!r}"
    n = channels
    return f"t={v[2 * n]!r}, x1={v[:n]!r}, x2={v[n : 2 * n]!r}"


class _Function:
    """One of the user's f, b: evaluated at real or complex points, differentiated."""

    def __init__(
        self,
        name: str,
        fn: Callable[..., Any],
        shape: tuple[int, ...],
        channels: int | None,
        method: str,
        step: float,
    ) -> None:
        self.name = name
        self.fn = fn
        self.shape = shape
        self.channels = channels
        self.requested = method
        self.method: str | None = _METHODS[method]
        self.reason = (
            "requested" if self.method is not None else "not decided yet (decided at the first model call)"
        )
        self.step = step
        self.size = 3 if channels is None else 2 * channels + 1

    # -- calls -------------------------------------------------------------------------------------

    def _call(self, z: np.ndarray) -> Any:
        if self.channels is None:
            x1, x2, t = z.tolist()
            return self.fn(t, x1, x2)
        n = self.channels
        return self.fn(z[2 * n].item(), z[:n].copy(), z[n : 2 * n].copy())

    def _shape_error(self, out: np.ndarray, z: np.ndarray) -> DsmcError:
        expected = "a number" if not self.shape else f"an array of shape {self.shape}"
        return DsmcError(
            f"{self.name}({_describe(z, self.channels)}) returned shape {out.shape}; expected {expected}"
        )

    def real(self, z: np.ndarray) -> np.ndarray:
        """g(z) as a float array of the function's shape; DsmcError unless finite."""
        value = self._call(z)
        if type(value) is float and not self.shape:
            if not math.isfinite(value):
                raise DsmcError(
                    f"{self.name}({_describe(z, self.channels)}) = {value!r}, not a finite number"
                )
            return np.asarray(value)
        out = np.asarray(value)
        if out.shape != self.shape:
            raise self._shape_error(out, z)
        if np.iscomplexobj(out):
            # cmath returns complex numbers for real input: fine while the imaginary part is 0.
            if np.any(out.imag != 0.0):
                raise DsmcError(
                    f"{self.name}({_describe(z, self.channels)}) returned a complex value {value!r} "
                    "for real input"
                )
            out = out.real
        try:
            out = out.astype(np.float64)
        except (TypeError, ValueError):
            raise DsmcError(
                f"{self.name}({_describe(z, self.channels)}) returned {value!r}, not numbers"
            ) from None
        if not np.all(np.isfinite(out)):
            raise DsmcError(f"{self.name}({_describe(z, self.channels)}) = {value!r}, not finite")
        return out

    def _complex(self, z: np.ndarray) -> np.ndarray:
        """The complex-step partials, shape (size,) + shape; raises whatever the function raises
        on complex input (a ComplexWarning as an error: the imaginary part was dropped)."""
        out = np.empty((self.size, *self.shape))
        zc = z.astype(np.complex128)
        with warnings.catch_warnings():
            warnings.simplefilter("error", _ComplexWarning)
            for k in range(self.size):
                zk = zc.copy()
                zk[k] = complex(z[k], COMPLEX_STEP)
                value = np.asarray(self._call(zk))
                if value.shape != self.shape:
                    raise self._shape_error(value, z)
                if value.dtype == object:
                    raise TypeError(f"{self.name} returned objects for complex input")
                out[k] = value.imag / COMPLEX_STEP
        return out

    def central(self, z: np.ndarray, factor: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """D(h) for every variable (shape (size,) + shape), with h = factor step max(1, |z_k|):
        the differences, the steps h (size,) and the largest |g| on each stencil."""
        out = np.empty((self.size, *self.shape))
        steps = np.empty(self.size)
        largest = np.empty((self.size, *self.shape))
        for k in range(self.size):
            h = _step(z[k], factor * self.step)
            zp, zm = z.copy(), z.copy()
            zp[k] += h
            zm[k] -= h
            width = zp[k] - zm[k]  # exact: the step actually taken, twice
            gp, gm = self.real(zp), self.real(zm)
            out[k] = (gp - gm) / width
            steps[k] = 0.5 * width
            largest[k] = np.maximum(np.abs(gp), np.abs(gm))
        return out, steps, largest

    # -- the partials ------------------------------------------------------------------------------

    def partials(self, z: np.ndarray) -> np.ndarray:
        """dg/dz_k for every k, shape (size,) + shape, by the method in use (deciding it first if
        "auto" has not yet)."""
        if self.method is None:
            self._decide(z)
        if self.method == COMPLEX:
            try:
                out = self._complex(z)
            except DsmcError:
                raise
            except Exception as error:
                if self.requested != "auto":
                    raise DsmcError(
                        f"{self.name} does not accept complex input at {_describe(z, self.channels)} "
                        f"({type(error).__name__}: {error}); use method='central' or 'auto'"
                    ) from error
                self.method = CENTRAL
                self.reason = (
                    f"failed on complex input at {_describe(z, self.channels)} "
                    f"({type(error).__name__}: {error})"
                )
                out = self.central(z)[0]
        else:
            out = self.central(z)[0]
        if not np.all(np.isfinite(out)):
            k = int(np.argwhere(~np.isfinite(out.reshape(self.size, -1)))[0][0])
            raise DsmcError(
                f"d{self.name}/d{_variable(k, self.channels)} at {_describe(z, self.channels)} is not finite "
                f"({self.method}): {out[k].tolist()!r}"
            )
        return out + 0.0  # no negative zeros

    def _decide(self, z: np.ndarray) -> None:
        """Complex step if the function takes complex input and agrees with central differences."""
        try:
            complex_partials = self._complex(z)
        except DsmcError:
            raise
        except Exception as error:
            self.method = CENTRAL
            self.reason = f"does not accept complex input ({type(error).__name__}: {error})"
            return
        d1, h, largest = self.central(z)
        d2 = self.central(z, 2.0)[0]
        # The complex step resolves g' only down to tiny / h: below, h g' underflows. A function
        # that drops imaginary parts gets a partial grossly wrong (0, or a real part's), so 1e-7
        # of the partial is allowed too: the rounding estimate scales with |g|, which cancellation
        # between large terms can make far smaller than the terms that round.
        tolerance = _tolerance(d1, d2, h, largest, rtol=_DECIDE_RTOL, atol=_TINY / COMPLEX_STEP)
        off = np.abs(complex_partials - d1) > tolerance
        if np.any(off) or not np.all(np.isfinite(complex_partials)):
            k = int(
                np.argwhere(
                    off.reshape(self.size, -1) | ~np.isfinite(complex_partials.reshape(self.size, -1))
                )[0][0]
            )
            self.method = CENTRAL
            self.reason = (
                f"accepts complex input but its complex-step d{self.name}/d{_variable(k, self.channels)} "
                f"({complex_partials[k].tolist()!r}) disagrees with central differences "
                f"({d1[k].tolist()!r}) at {_describe(z, self.channels)}: it drops imaginary parts "
                "(abs, np.real, np.sign, float(), ...)"
            )
            return
        self.method = COMPLEX
        self.reason = (
            f"accepts complex input and agrees with central differences at {_describe(z, self.channels)}"
        )


def _variable(k: int, channels: int | None) -> str:
    if channels is None:
        return ("x1", "x2", "t")[k]
    n = channels
    return "t" if k == 2 * n else f"x{1 + k // n}[{k % n}]"


def _tolerance(
    d1: np.ndarray, d2: np.ndarray, h: np.ndarray, largest: np.ndarray, *, rtol: float, atol: float
) -> np.ndarray:
    """How far a true partial may lie from the central difference D(h), elementwise.

    D(h) = g' + g''' h^2 / 6 + O(h^4) + rounding. The truncation is estimated by Richardson:
    D(h) - D(2h) = -g''' h^2 / 2 + ..., so |D(h) - D(2h)| / 3 is D(h)'s truncation error (to all
    orders, as D(h) - D(2h) is made of the same terms). The rounding is at most about
    ulps eps max|g| / h. The sum times a safety factor, plus the caller's rtol |D(h)| + atol.
    """
    shape = (-1,) + (1,) * (d1.ndim - 1)
    truncation = np.abs(d1 - d2) / 3.0
    rounding = _ROUNDING_ULPS * EPS * largest / h.reshape(shape)
    return _SAFETY * (truncation + rounding) + rtol * np.abs(d1) + atol


# The plants ----------------------------------------------------------------------------------------


def _callable(fn: Any, name: str, signature: str) -> Callable[..., Any]:
    if not callable(fn):
        raise TypeError(f"{name} must be a callable {name}{signature}, not {type(fn).__name__}")
    return fn


def _settings(method: str, step: float | None) -> float:
    if method not in _METHODS:
        raise DsmcError(f"method must be 'auto', 'complex' or 'central', not {method!r}")
    if step is None:
        return CENTRAL_STEP
    step = float(step)
    if not (math.isfinite(step) and 0.0 < step < 1.0):
        raise DsmcError(f"step must be a relative step in (0, 1), not {step!r}")
    return step


def _finite_time(t: Any) -> float:
    t = float(t)
    if not math.isfinite(t):
        raise DsmcError(f"t must be finite, not {t!r}")
    return t


class AutoPlant:
    """A plant x1' = x2, x2' = f + b u + d from plain functions f, b, d: made by ``model_from``.

    ``model(t, x)`` is the nominal model (f, b and their six partials), ``acceleration(t, x, u)``
    the true acceleration f + b u + d; so it serves ``Controller.step`` and ``simulate`` like the
    built-in pendulum. ``method`` maps "f" and "b" to the method used for their partials
    ("complex-step" or "central-difference"; None until the first ``model`` call decides it under
    ``method="auto"``), ``method_reason`` says why.
    """

    def __init__(
        self,
        f: Callable[[float, float, float], float],
        b: Callable[[float, float, float], float],
        d: Callable[[float, float, float, float], float] | None,
        method: str,
        step: float,
    ) -> None:
        self.f = _callable(f, "f", "(t, x1, x2)")
        self.b = _callable(b, "b", "(t, x1, x2)")
        self.d = None if d is None else _callable(d, "d", "(t, x1, x2, u)")
        self.step = step
        self._f = _Function("f", f, (), None, method, step)
        self._b = _Function("b", b, (), None, method, step)

    @property
    def method(self) -> Mapping[str, str | None]:
        """The method of each function's partials: {"f": ..., "b": ...}."""
        return MappingProxyType({"f": self._f.method, "b": self._b.method})

    @property
    def method_reason(self) -> Mapping[str, str]:
        """Why each method was chosen."""
        return MappingProxyType({"f": self._f.reason, "b": self._b.reason})

    def _point(self, t: Any, x: Any) -> np.ndarray:
        try:
            x1, x2 = x
        except (TypeError, ValueError):
            raise DsmcError(f"x must be the state (x1, x2), not {x!r}") from None
        z = np.array([float(x1), float(x2), _finite_time(t)])
        if not np.all(np.isfinite(z)):
            raise DsmcError(f"x must be finite, not {x!r}")
        return z

    def model(self, t: float, x: tuple[float, float] | npt.ArrayLike) -> Model:
        """f, b and their six partials at time t and state x = (x1, x2), as a ``dsmc.Model``."""
        z = self._point(t, x)
        f, b = float(self._f.real(z)), float(self._b.real(z))
        fz, bz = self._f.partials(z), self._b.partials(z)
        return Model(
            f=f,
            b=b,
            df_dx1=float(fz[0]),
            df_dx2=float(fz[1]),
            df_dt=float(fz[2]),
            db_dx1=float(bz[0]),
            db_dx2=float(bz[1]),
            db_dt=float(bz[2]),
        )

    def acceleration(self, t: float, x: tuple[float, float] | npt.ArrayLike, u: float) -> float:
        """The true acceleration f + b u + d(t, x1, x2, u) (d = 0 if none was given)."""
        z = self._point(t, x)
        u = float(u)
        value = float(self._f.real(z)) + float(self._b.real(z)) * u
        if self.d is not None:
            x1, x2, t = z.tolist()
            d = self.d(t, x1, x2, u)
            try:
                d = float(d)
            except (TypeError, ValueError):
                raise DsmcError(f"d({_describe(z, None)}, u={u!r}) returned {d!r}, not a number") from None
            if not math.isfinite(d):
                raise DsmcError(f"d({_describe(z, None)}, u={u!r}) = {d!r}, not a finite number")
            value += d
        return value

    def __repr__(self) -> str:
        d = "0" if self.d is None else _name(self.d)
        return f"AutoPlant(f={_name(self.f)}, b={_name(self.b)}, d={d}, method={dict(self.method)!r})"


class AutoMultiPlant:
    """An N-channel plant x1' = x2, x2' = f + B u + d from plain functions: made by
    ``model_from_multi``. The state x is a (2, N) array (x1, x2); ``model(t, x)`` returns a
    ``dsmc.MultiModel``, ``acceleration(t, x, u)`` an (N,) array. ``method`` and
    ``method_reason`` as for ``AutoPlant``.
    """

    def __init__(
        self,
        f: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike],
        b: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike],
        channels: int,
        d: Callable[[float, np.ndarray, np.ndarray, np.ndarray], npt.ArrayLike] | None,
        method: str,
        step: float,
    ) -> None:
        self.f = _callable(f, "f", "(t, x1, x2)")
        self.b = _callable(b, "b", "(t, x1, x2)")
        self.d = None if d is None else _callable(d, "d", "(t, x1, x2, u)")
        if isinstance(channels, bool) or not isinstance(channels, (int, np.integer)) or channels < 1:
            raise DsmcError(f"channels must be a positive integer, not {channels!r}")
        self.channels = n = int(channels)
        self.step = step
        self._f = _Function("f", f, (n,), n, method, step)
        self._b = _Function("b", b, (n, n), n, method, step)

    method = AutoPlant.method
    method_reason = AutoPlant.method_reason

    def _point(self, t: Any, x: Any) -> np.ndarray:
        n = self.channels
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (2, n):
            raise DsmcError(f"x must be the state (x1, x2) of shape (2, {n}), not shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise DsmcError(f"x must be finite, not {x.tolist()!r}")
        return np.concatenate([x.ravel(), [_finite_time(t)]])

    def model(self, t: float, x: npt.ArrayLike) -> MultiModel:
        """f, B and their partials at time t and state x (shape (2, N)), as a ``dsmc.MultiModel``."""
        z = self._point(t, x)
        return MultiModel(
            **_multi_fields(self._f.real(z), self._b.real(z), self._f.partials(z), self._b.partials(z))
        )

    def acceleration(self, t: float, x: npt.ArrayLike, u: npt.ArrayLike) -> np.ndarray:
        """The true accelerations f + B u + d(t, x1, x2, u), shape (N,)."""
        n = self.channels
        z = self._point(t, x)
        u = np.asarray(u, dtype=np.float64)
        if u.shape != (n,):
            raise DsmcError(f"u must have shape ({n},), not {u.shape}")
        value = self._f.real(z) + self._b.real(z) @ u
        if self.d is not None:
            d = np.asarray(self.d(z[2 * n].item(), z[:n].copy(), z[n : 2 * n].copy(), u.copy()))
            if d.shape != (n,) or np.iscomplexobj(d):
                raise DsmcError(
                    f"d({_describe(z, n)}, u={u.tolist()!r}) returned {d!r}; expected {n} real numbers"
                )
            d = d.astype(np.float64)
            if not np.all(np.isfinite(d)):
                raise DsmcError(f"d({_describe(z, n)}, u={u.tolist()!r}) = {d.tolist()!r}, not finite")
            value = value + d
        return value

    def __repr__(self) -> str:
        d = "0" if self.d is None else _name(self.d)
        return (
            f"AutoMultiPlant({self.channels} channels, f={_name(self.f)}, b={_name(self.b)}, d={d}, "
            f"method={dict(self.method)!r})"
        )


def _multi_fields(f: np.ndarray, b: np.ndarray, fz: np.ndarray, bz: np.ndarray) -> dict[str, np.ndarray]:
    """The MultiModel fields from the partials w.r.t. z = (x1, x2, t): fz (2N+1, N), bz (2N+1, N, N)."""
    n = f.shape[0]
    return {
        "f": f,
        "b": b,
        "df_dx1": fz[:n].T.copy(),  # (i, j) = df_i / dx1_j
        "df_dx2": fz[n : 2 * n].T.copy(),
        "df_dt": fz[2 * n].copy(),
        "db_dx1": bz[:n].copy(),  # [k] = dB / dx1_k
        "db_dx2": bz[n : 2 * n].copy(),
        "db_dt": bz[2 * n].copy(),
    }


def _name(fn: Any) -> str:
    return getattr(fn, "__qualname__", None) or repr(fn)


def model_from(
    f: Callable[[float, float, float], float],
    b: Callable[[float, float, float], float],
    *,
    d: Callable[[float, float, float, float], float] | None = None,
    method: Literal["auto", "complex", "central"] = "auto",
    step: float | None = None,
) -> AutoPlant:
    """A complete plant from the nominal f(t, x1, x2), b(t, x1, x2) and the disturbance
    d(t, x1, x2, u) (default 0), written in plain Python with ``math`` or NumPy.

    The six partials of ``model(t, x)`` are by complex step (exact to rounding) where a function
    accepts complex input, else by central differences (about 1e-10 relative; see the module
    docstring); ``method="complex"`` or ``"central"`` forces one. ``step`` is the relative step
    of central differences, h = step max(1, |v|) (default cbrt(eps) = 6.1e-6, the step that
    minimizes truncation plus rounding). Raises TypeError for a non-callable, DsmcError for an
    unknown method or a bad step, and, when evaluated, DsmcError naming the function and the
    point for a non-finite value or partial.
    """
    return AutoPlant(f, b, d, method, _settings(method, step))


def model_from_multi(
    f: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike],
    b: Callable[[float, np.ndarray, np.ndarray], npt.ArrayLike],
    channels: int,
    *,
    d: Callable[[float, np.ndarray, np.ndarray, np.ndarray], npt.ArrayLike] | None = None,
    method: Literal["auto", "complex", "central"] = "auto",
    step: float | None = None,
) -> AutoMultiPlant:
    """``model_from`` for N = ``channels`` coupled channels: f(t, x1, x2) returns N numbers,
    b(t, x1, x2) the N x N input matrix, d(t, x1, x2, u) N numbers (default 0); x1, x2 and u
    are (N,) arrays (complex ones when differentiating by complex step). ``model(t, x)`` (x of
    shape (2, N)) returns a ``dsmc.MultiModel`` with the Jacobians df/dx1, df/dx2, df/dt,
    dB/dx1_k, dB/dx2_k and dB/dt.
    """
    return AutoMultiPlant(f, b, channels, d, method, _settings(method, step))


# The check -----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Point:
    """Where a mismatch is: time t, state x ((x1, x2), or (2, N) for N channels), and the entry of
    the partial (() for a scalar plant; (i, j) of a Jacobian; (k, i, j) of dB/dx1_k)."""

    t: float
    x: tuple[Any, ...]
    index: tuple[int, ...] = ()


@dataclass(frozen=True)
class PartialCheck:
    """One partial over all points: its worst mismatch with central differences of f or b.

    ``max_abs`` is the largest |reported - estimate|, ``max_rel`` the largest
    |reported - estimate| / max(|reported|, |estimate|) (1 where a partial is reported 0 but is
    not), ``worst_ratio`` the largest mismatch in units of its tolerance (over 1: off), each
    with where it occurred; ``reported``, ``estimate`` and ``tolerance`` are the values at
    ``worst_at``.
    """

    name: str
    max_abs: float
    max_abs_at: Point
    max_rel: float
    max_rel_at: Point
    worst_ratio: float
    worst_at: Point
    reported: float
    estimate: float
    tolerance: float

    @property
    def ok(self) -> bool:
        """Within tolerance at every point."""
        return self.worst_ratio <= 1.0


@dataclass(frozen=True)
class ModelCheck:
    """What ``check_model`` found: one ``PartialCheck`` per partial, over ``points`` points."""

    partials: Mapping[str, PartialCheck]
    points: int
    rtol: float
    atol: float

    @property
    def ok(self) -> bool:
        """Every partial within tolerance."""
        return all(p.ok for p in self.partials.values())

    @property
    def off(self) -> tuple[str, ...]:
        """The names of the partials out of tolerance."""
        return tuple(name for name, p in self.partials.items() if not p.ok)

    def __getitem__(self, name: str) -> PartialCheck:
        return self.partials[name]

    def __str__(self) -> str:
        lines = [
            f"check_model over {self.points} points: "
            + ("all partials agree" if self.ok else "OFF: " + ", ".join(self.off))
        ]
        lines.append(f"{'partial':8} {'max abs':>10} {'max rel':>10} {'/ tol':>10}")
        for name, p in self.partials.items():
            flag = "" if p.ok else "  <- off"
            lines.append(f"{name:8} {p.max_abs:10.3g} {p.max_rel:10.3g} {p.worst_ratio:10.3g}{flag}")
        return "\n".join(lines)


def _model_values(model: Any, channels: int | None) -> np.ndarray:
    """(f, b) of a Model or MultiModel as one flat float array."""
    if channels is None:
        return np.array([model.f, model.b], dtype=np.float64)
    return np.concatenate(
        [np.asarray(model.f, dtype=np.float64), np.asarray(model.b, dtype=np.float64).ravel()]
    )


def _reported(model: Any, channels: int | None) -> np.ndarray:
    """The reported partials as an array like the differences: (variable k, output), outputs f then b."""
    if channels is None:
        return np.array(
            [[model.df_dx1, model.db_dx1], [model.df_dx2, model.db_dx2], [model.df_dt, model.db_dt]],
            dtype=np.float64,
        )
    n = channels
    out = np.empty((2 * n + 1, n + n * n))
    out[:n, :n] = np.asarray(model.df_dx1).T
    out[n : 2 * n, :n] = np.asarray(model.df_dx2).T
    out[2 * n, :n] = np.asarray(model.df_dt)
    out[:n, n:] = np.asarray(model.db_dx1).reshape(n, n * n)
    out[n : 2 * n, n:] = np.asarray(model.db_dx2).reshape(n, n * n)
    out[2 * n, n:] = np.asarray(model.db_dt).ravel()
    return out


def _entries(channels: int | None) -> dict[str, list[tuple[int, int, tuple[int, ...]]]]:
    """For each partial, its (variable k, output column, entry index) cells in the arrays above."""
    if channels is None:
        return {name: [(k, 0 if fn == "f" else 1, ())] for name, fn, k in _PARTIALS}
    n = channels
    cells: dict[str, list[tuple[int, int, tuple[int, ...]]]] = {name: [] for name, _, _ in _PARTIALS}
    for j in range(n):
        for i in range(n):
            cells["df_dx1"].append((j, i, (i, j)))
            cells["df_dx2"].append((n + j, i, (i, j)))
    for i in range(n):
        cells["df_dt"].append((2 * n, i, (i,)))
    for k in range(n):
        for i in range(n):
            for j in range(n):
                cells["db_dx1"].append((k, n + i * n + j, (k, i, j)))
                cells["db_dx2"].append((n + k, n + i * n + j, (k, i, j)))
    for i in range(n):
        for j in range(n):
            cells["db_dt"].append((2 * n, n + i * n + j, (i, j)))
    return cells


class _ModelOf:
    """A plant's model(t, x) at z, as the flat (f, b) values."""

    def __init__(self, plant: Any, channels: int | None) -> None:
        self.plant = plant
        self.channels = channels

    def state(self, z: np.ndarray) -> Any:
        if self.channels is None:
            return (float(z[0]), float(z[1]))
        n = self.channels
        return z[: 2 * n].reshape(2, n).copy()

    def model(self, z: np.ndarray) -> Any:
        return self.plant.model(float(z[-1]), self.state(z))

    def values(self, z: np.ndarray) -> np.ndarray:
        out = _model_values(self.model(z), self.channels)
        if not np.all(np.isfinite(out)):
            raise DsmcError(
                f"plant.model at {_describe(z, self.channels)} has non-finite f or b: {out.tolist()!r}"
            )
        return out

    def central(self, z: np.ndarray, factor: float, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = z.size
        out, steps, largest = np.empty((m, size)), np.empty(m), np.empty((m, size))
        for k in range(m):
            h = _step(z[k], factor * CENTRAL_STEP)
            zp, zm = z.copy(), z.copy()
            zp[k] += h
            zm[k] -= h
            width = zp[k] - zm[k]
            gp, gm = self.values(zp), self.values(zm)
            out[k] = (gp - gm) / width
            steps[k] = 0.5 * width
            largest[k] = np.maximum(np.abs(gp), np.abs(gm))
        return out, steps, largest


def check_model(
    plant: Any,
    t: float | npt.ArrayLike,
    states: npt.ArrayLike,
    *,
    rtol: float = 0.0,
    atol: float = 0.0,
    warn: bool = True,
) -> ModelCheck:
    """Compare a plant's six partials (from ``plant.model(t, x)``) with central differences of
    its own f and b (also from ``plant.model``), at each of the given points.

    ``states`` is an array of states of shape (n, 2) ((x1, x2) each; a single (2,) state is
    accepted), or (n, 2, N) for an N-channel plant whose ``model`` returns a ``dsmc.MultiModel``;
    ``t`` one time for all or n times. Works for any object with ``model(t, x)``: the built-in
    plants, a plant written by hand, one from ``model_from``.

    The tolerance, entry by entry, is the error analysis of the central difference used,
    D(h) = (g(v + h) - g(v - h)) / (2 h) with h = cbrt(eps) max(1, |v|) (the step that balances
    the two errors):

        tolerance = 10 (|D(h) - D(2h)| / 3 + 4 eps max|g| / h) + rtol |D(h)| + atol

    The first term is D(h)'s truncation error g''' h^2 / 6, measured at the point by Richardson
    (D(h) - D(2h) = -g''' h^2 / 2 + ...) instead of guessed, so it scales with the plant's own
    curvature; the second bounds the rounding of the two values (each good to a few eps |g|,
    their difference divided by 2 h); the factor 10 covers these being estimates. A correct
    closed-form partial differs from D(h) by D(h)'s own error, which the bracket estimates: where
    truncation dominates, the Richardson term is that error, so a correct partial uses 1/10 of
    the tolerance; its own rounding (eps |g'| or so) is far inside the rounding term (40 eps |g|
    / h, 1.5e-9 |g| on a unit scale). So rtol = atol = 0 by default; raise them for partials
    that are approximate on purpose. A forgotten partial is off by its whole size and is flagged
    wherever it exceeds the bound: above about 1.5e-9 |g| plus 10 times the truncation. Measured
    on the pendulum: its analytic partials use at most 0.1 of the tolerance, a df_dx2 left out
    exceeds it 2.5e7-fold, a db_dx1 wrong by 1e-6 relative is flagged.

    Returns a ``ModelCheck``; with ``warn`` (default) also issues one ``UserWarning`` per partial
    out of tolerance, naming it and giving the size of the mismatch and where it is worst.
    """
    rtol, atol = float(rtol), float(atol)
    if not (rtol >= 0.0 and atol >= 0.0 and math.isfinite(rtol) and math.isfinite(atol)):
        raise DsmcError(f"rtol and atol must be finite and >= 0, not {rtol!r}, {atol!r}")
    model = getattr(plant, "model", None)
    if not callable(model):
        raise TypeError(f"plant must have a model(t, x) method, not be {type(plant).__name__}")
    states = np.asarray(states, dtype=np.float64)
    if states.ndim == 1:
        states = states[None]
    if states.ndim == 2:
        if states.shape[1] != 2:
            raise DsmcError(f"states must have shape (n, 2) or (n, 2, N), not {states.shape}")
        channels = None
    elif states.ndim == 3 and states.shape[1] == 2:
        channels = states.shape[2]
    else:
        raise DsmcError(f"states must have shape (n, 2) or (n, 2, N), not {states.shape}")
    n_points = states.shape[0]
    if n_points == 0:
        raise DsmcError("states is empty: give at least one state")
    times = (
        np.broadcast_to(np.asarray(t, dtype=np.float64), (n_points,))
        if np.ndim(t) == 0
        else np.asarray(t, dtype=np.float64)
    )
    if times.shape != (n_points,):
        raise DsmcError(f"t must be one time or {n_points} times (one per state), not shape {times.shape}")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(states))):
        raise DsmcError("t and states must be finite")

    of = _ModelOf(plant, channels)
    cells = _entries(channels)
    expected = "a dsmc.Model" if channels is None else f"a dsmc.MultiModel with {channels} channels"
    worst: dict[str, dict[str, Any]] = {name: {"abs": -1.0, "rel": -1.0, "ratio": -1.0} for name in cells}
    for p in range(n_points):
        z = np.concatenate([states[p].ravel(), [times[p]]])
        here = of.model(z)
        if not (
            isinstance(here, Model)
            if channels is None
            else isinstance(here, MultiModel) and here.channels == channels
        ):
            raise DsmcError(
                f"plant.model(t, x) returned {type(here).__name__}; with states of shape "
                f"{states.shape} expected {expected}"
            )
        reported = _reported(here, channels)
        d1, h, largest = of.central(z, 1.0, reported.shape[1])
        d2 = of.central(z, 2.0, reported.shape[1])[0]
        # A difference below the smallest normal number is subnormal rounding, not a wrong partial.
        tolerance = _tolerance(d1, d2, h, largest, rtol=rtol, atol=atol + _TINY)
        mismatch = np.abs(reported - d1)
        scale = np.maximum(np.abs(reported), np.abs(d1))
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = np.where(scale > 0, mismatch / scale, 0.0)
            ratio = np.where(tolerance > 0, mismatch / tolerance, np.where(mismatch > 0, np.inf, 0.0))
        where_x = tuple(states[p].tolist())
        for name, entries in cells.items():
            w = worst[name]
            for k, col, index in entries:
                at = Point(float(times[p]), where_x, index)
                if mismatch[k, col] > w["abs"]:
                    w["abs"], w["abs_at"] = float(mismatch[k, col]), at
                if rel[k, col] > w["rel"]:
                    w["rel"], w["rel_at"] = float(rel[k, col]), at
                if ratio[k, col] > w["ratio"]:
                    w["ratio"], w["at"] = float(ratio[k, col]), at
                    w["reported"], w["estimate"], w["tolerance"] = (
                        float(reported[k, col]),
                        float(d1[k, col]),
                        float(tolerance[k, col]),
                    )
    partials = {
        name: PartialCheck(
            name=name,
            max_abs=w["abs"],
            max_abs_at=w["abs_at"],
            max_rel=w["rel"],
            max_rel_at=w["rel_at"],
            worst_ratio=w["ratio"],
            worst_at=w["at"],
            reported=w["reported"],
            estimate=w["estimate"],
            tolerance=w["tolerance"],
        )
        for name, w in worst.items()
    }
    report = ModelCheck(partials=MappingProxyType(partials), points=n_points, rtol=rtol, atol=atol)
    if warn:
        for name in report.off:
            c = report.partials[name]
            of_what = "f" if name.startswith("df") else "b"
            entry = f"{list(c.worst_at.index)}" if c.worst_at.index else ""
            warnings.warn(
                f"check_model: {name} is off by up to {c.max_abs:.3g} (relative {c.max_rel:.3g}) over "
                f"{report.points} points; worst against its tolerance at t={c.worst_at.t!r}, "
                f"x={list(c.worst_at.x)!r}: the plant reports {name}{entry} = {c.reported:.6g}, central "
                f"differences of its {of_what} give {c.estimate:.6g} (tolerance {c.tolerance:.3g})",
                UserWarning,
                stacklevel=2,
            )
    return report


_checked: weakref.WeakSet[Any] = weakref.WeakSet()
_checked_ids: set[int] = set()


def check_first_use(plant: Any, t: float, x: tuple[float, float]) -> None:
    """``check_model(plant, t, [x])`` the first time a controller steps with this plant object,
    and never again for it (what ``Controller.step`` calls with a Python plant unless
    ``check_model=False``). Objects that cannot be weakly referenced are remembered by id."""
    try:
        if plant in _checked:
            return
        _checked.add(plant)
    except TypeError:
        if id(plant) in _checked_ids:
            return
        _checked_ids.add(id(plant))
    check_model(plant, t, [x])


#: How many states along a run ``simulate`` checks a Python plant's partials at, the first time it
#: runs with that plant object, and how many beside the reference.
RUN_POINTS = 16
REFERENCE_POINTS = 8

_checked_along: weakref.WeakSet[Any] = weakref.WeakSet()
_checked_along_ids: set[int] = set()


def _first_time(plant: Any) -> bool:
    """True the first time this plant object is seen here (by weak reference, else by id)."""
    try:
        if plant in _checked_along:
            return False
        _checked_along.add(plant)
    except TypeError:
        if id(plant) in _checked_along_ids:
            return False
        _checked_along_ids.add(id(plant))
    return True


def check_along_run(plant: Any, samples: npt.ArrayLike) -> ModelCheck | None:
    """``check_model`` at states the first run with ``plant`` went through (what ``simulate`` calls
    after its first run with a Python plant, unless ``check_model=False``), once per plant object.

    ``samples`` has one row (t, x1, x2, x1d, x1d') per sample that the run kept for it: up to
    ``RUN_POINTS`` spread evenly over the run. The check takes those states, and ``REFERENCE_POINTS``
    states beside the reference at evenly spaced rows (x1d + a, x1d' - a', then x1d - a, x1d' + a',
    with a and a' a tenth of the reference's and the run's spread in x1 and x2, at least 1e-3),
    so that a partial right at x(0) and wrong where the plant goes is caught, with the reference's
    neighbourhood covered even where the run tracks closely. Cost: 13 ``plant.model`` calls per
    point (the value and the central differences at h and 2 h), 312 for the 24 points. Returns the
    check, or None when this plant was checked along a run before.
    """
    if not _first_time(plant):
        return None
    rows = np.asarray(samples, dtype=np.float64).reshape(-1, 5)
    rows = rows[np.all(np.isfinite(rows), axis=1)]
    if rows.shape[0] == 0:
        return None
    run = rows[np.unique(np.linspace(0, rows.shape[0] - 1, min(RUN_POINTS, rows.shape[0])).astype(int))]
    spread = [max(1e-3, 0.1 * float(np.ptp(np.concatenate([rows[:, 1 + k], rows[:, 3 + k]])))) for k in (0, 1)]
    beside = rows[np.linspace(0, rows.shape[0] - 1, REFERENCE_POINTS).astype(int)]
    signs = np.where(np.arange(REFERENCE_POINTS) % 2 == 0, 1.0, -1.0)
    reference_states = np.column_stack([beside[:, 3] + signs * spread[0], beside[:, 4] - signs * spread[1]])
    times = np.concatenate([run[:, 0], beside[:, 0]])
    states = np.concatenate([run[:, 1:3], reference_states])
    return check_model(plant, times, states)
