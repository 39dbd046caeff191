"""Input validation shared by the public functions.

Every check raises :class:`ValueError` whose message names the parameter and
the allowed range, so a student sees at once what to change.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


class BudgetExceeded(Exception):
    """A solve's wall-clock or step budget ran out (simulation, optimal control).

    Examples
    --------
    >>> str(BudgetExceeded("wall-clock budget of 1 s ran out"))
    'wall-clock budget of 1 s ran out'
    """


def finite_array(value, name: str, *, ndim=None, shape=None, dtype=float) -> np.ndarray:
    """Return ``value`` as a finite float array, or raise a clear ``ValueError``.

    Parameters
    ----------
    value : array_like
        The value to check.
    name : str
        Parameter name used in the error message.
    ndim : int or tuple of int, optional
        Allowed number(s) of dimensions.
    shape : tuple, optional
        Required shape; ``None`` entries match any length.
    dtype : numpy dtype, optional
        Target dtype (float by default).

    Returns
    -------
    numpy.ndarray
        The converted array.

    Examples
    --------
    >>> finite_array([1, 2], "x0", shape=(2,))
    array([1., 2.])
    """
    if callable(value) or isinstance(value, str | bytes):
        raise ValueError(f"{name} must be numeric, got {value!r} (a {type(value).__name__})")
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numeric, got {value!r}") from None
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if arr.ndim not in allowed:
            raise ValueError(
                f"{name} must have {' or '.join(map(str, allowed))} dimension(s), "
                f"got shape {arr.shape}"
            )
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            want is None or want == got for want, got in zip(shape, arr.shape, strict=True)
        )
        if not ok:
            parts = ["any" if s is None else str(s) for s in shape]
            want = f"({parts[0]},)" if len(parts) == 1 else "(" + ", ".join(parts) + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return arr


def finite_scalar(value, name: str, *, low=None, high=None, low_open=False, high_open=False):
    """Return ``value`` as a finite float within an optional range.

    Parameters
    ----------
    value : float
        The value to check.
    name : str
        Parameter name used in the error message.
    low, high : float, optional
        Bounds of the allowed range.
    low_open, high_open : bool, optional
        Whether the bounds are excluded.

    Returns
    -------
    float
        The value as a Python float.

    Examples
    --------
    >>> finite_scalar(0.5, "gamma", low=0, low_open=True)
    0.5
    """
    if isinstance(value, bool | np.bool_ | str | bytes):
        raise ValueError(f"{name} must be a real number, got {value!r} (a {type(value).__name__})")
    if not isinstance(value, numbers.Real | np.ndarray):
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if isinstance(value, np.ndarray) and value.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a real number, got {value!r}")
    arr = np.asarray(value, dtype=float)
    if arr.shape != ():
        raise ValueError(f"{name} must be a scalar, got shape {arr.shape}")
    x = float(arr)
    rng = _range_text(low, high, low_open, high_open)
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite, got {x}; allowed range {rng}")
    if low is not None and (x < low or (low_open and x == low)):
        raise ValueError(f"{name} must be in {rng}, got {x:g}")
    if high is not None and (x > high or (high_open and x == high)):
        raise ValueError(f"{name} must be in {rng}, got {x:g}")
    return x


def parameter_range(name, default, low, high, step=None, *, step_within_range=False):
    """Check a slider parameter: return finite ``(default, low, high, step)``.

    ``low < high``, ``default`` in ``[low, high]``, ``step > 0`` (at most ``high - low``
    with ``step_within_range``); ``step=None`` means 1/100 of the range, or, when ``default`` is
    not on that grid, the largest power of ten below it whose grid holds ``default``. Used by
    :class:`~nlctrl_helpers.core.systems.Parameter` and the panels' tuple parameters.

    Examples
    --------
    >>> parameter_range("k", 1, 0, 2)
    (1.0, 0.0, 2.0, 0.02)
    >>> parameter_range("k", 3, 0, 2)
    Traceback (most recent call last):
    ...
    ValueError: default of parameter k must be in [0, 2], got 3
    """
    low = finite_scalar(low, f"low of parameter {name}")
    high = finite_scalar(high, f"high of parameter {name}")
    if not low < high:
        raise ValueError(f"parameter {name}: low ({low:g}) must be < high ({high:g})")
    default = finite_scalar(default, f"default of parameter {name}", low=low, high=high)
    step = _default_step(default, low, high) if step is None else step
    step = finite_scalar(
        step,
        f"step of parameter {name}",
        low=0,
        high=high - low if step_within_range else None,
        low_open=True,
    )
    return default, low, high, step


def _default_step(default: float, low: float, high: float) -> float:
    step = (high - low) / 100
    if abs(default - low - round((default - low) / step) * step) <= step * 1e-9:
        return step
    nice = 10.0 ** math.floor(math.log10(step))
    for _ in range(12):
        if abs(default - low - round((default - low) / nice) * nice) <= nice * 1e-9:
            return nice
        nice /= 10
    return step


def on_grid(value, name: str, low: float, step: float) -> float:
    """Return the slider grid point ``low + k * step`` that ``value`` lies on.

    A slider only shows values of its grid: a value off it is moved by the browser
    (and sent back), so it is refused. The check allows ``step * 1e-9`` of rounding,
    and the returned point is rounded to the decimals of ``low`` and ``step``, so
    ``on_grid(0.1, "r", 0.01, 0.01)`` gives ``0.1``, not ``0.09999999999999999``.

    Examples
    --------
    >>> on_grid(0.1, "r", 0.01, 0.01)
    0.1
    >>> on_grid(7.4, "eta0", 0.5, 0.5)
    Traceback (most recent call last):
    ...
    ValueError: eta0 = 7.4 is not on its slider grid 0.5 + k * 0.5; nearest grid points: 7 and 7.5
    """
    value, low, step = float(value), float(low), float(step)
    k = round((value - low) / step)
    point = low + k * step
    digits = max(_decimals(low), _decimals(step))
    if digits is not None:
        point = round(point, digits)
    if abs(value - point) > step * 1e-9:
        below = math.floor((value - low) / step)
        around = [low + j * step for j in (below, below + 1)]
        if digits is not None:
            around = [round(p, digits) for p in around]
        raise ValueError(
            f"{name} = {value:g} is not on its slider grid {low:g} + k * {step:g}; "
            f"nearest grid points: {around[0]:g} and {around[1]:g}"
        )
    return point


def _decimals(x: float) -> int | None:
    for digits in range(13):
        if math.isclose(round(x, digits), x, rel_tol=1e-12, abs_tol=1e-15):
            return digits
    return None


def positive(value, name: str) -> float:
    """Return ``value`` if it is a finite number > 0, else raise ``ValueError``.

    Examples
    --------
    >>> positive(2, "gamma")
    2.0
    """
    return finite_scalar(value, name, low=0.0, low_open=True)


def square_matrix(value, name: str) -> np.ndarray:
    """Return ``value`` as a finite square 2-D float array.

    Examples
    --------
    >>> square_matrix([[1, 0], [0, 1]], "A").shape
    (2, 2)
    """
    arr = finite_array(value, name, ndim=2)
    if arr.shape[0] != arr.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {arr.shape}")
    return arr


def _range_text(low, high, low_open, high_open) -> str:
    left = "(" if (low is None or low_open) else "["
    right = ")" if (high is None or high_open) else "]"
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    return f"{left}{lo}, {hi}{right}"
