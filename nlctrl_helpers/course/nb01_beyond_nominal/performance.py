"""Measured performance of a control run: peak error, IAE and control effort.

Every architecture of notebook 01 is judged by the same three numbers, computed
from its simulated error ``e(t)`` and control input ``u(t)``:

* peak error ``max |e|``;
* integrated absolute error ``IAE = integral |e| dt`` (trapezoidal rule);
* control effort, as the RMS value ``sqrt(mean(u^2))`` and the peak ``max |u|``.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 1.0, 101)
>>> row = measure(t, error=np.ones_like(t), u=2.0 * np.ones_like(t), name="constant")
>>> row.peak_error, round(row.iae, 12), row.effort_rms
(1.0, 1.0, 2.0)
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_array

__all__ = ["Performance", "measure", "performance_table"]


@dataclass(frozen=True)
class Performance:
    """The performance numbers of one run.

    Attributes
    ----------
    name : str
        Architecture or case.
    peak_error : float
        ``max |e|``.
    iae : float
        ``integral |e| dt``.
    effort_rms : float
        ``sqrt(mean(u^2))`` over the samples.
    effort_peak : float
        ``max |u|``.

    Examples
    --------
    >>> Performance("x", 1.0, 2.0, 3.0, 4.0).iae
    2.0
    """

    name: str
    peak_error: float
    iae: float
    effort_rms: float
    effort_peak: float


def measure(t, error, u, name: str = "") -> Performance:
    """Compute the performance numbers of one run.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing time grid in s.
    error : array_like, shape (N,)
        Error signal (reference minus output).
    u : array_like, shape (N,)
        Control input.
    name : str, optional
        Label of the row.

    Returns
    -------
    Performance

    Examples
    --------
    >>> t = np.linspace(0.0, np.pi, 2001)
    >>> round(measure(t, np.sin(t), np.zeros_like(t)).iae, 6)  # integral of sin over [0, pi]
    2.0
    """
    t = finite_array(t, "t", ndim=1)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a strictly increasing time grid with at least 2 points")
    e = finite_array(error, "error", shape=t.shape)
    u = finite_array(u, "u", shape=t.shape)
    ae = np.abs(e)
    iae = float(np.sum(0.5 * (ae[1:] + ae[:-1]) * np.diff(t)))
    return Performance(
        name=str(name),
        peak_error=float(ae.max()),
        iae=iae,
        effort_rms=float(np.sqrt(np.mean(u**2))),
        effort_peak=float(np.max(np.abs(u))),
    )


def performance_table(
    rows: Iterable[Performance], error_unit: str = "m", input_unit: str = "N", scale: float = 1.0
) -> str:
    """Format performance rows as a Markdown table (one line per architecture).

    Parameters
    ----------
    rows : iterable of Performance
    error_unit, input_unit : str
        Units shown in the header (after scaling).
    scale : float
        Factor applied to the error columns (e.g. ``1000`` with ``error_unit="mm"``).

    Returns
    -------
    str

    Examples
    --------
    >>> print(performance_table([Performance("PID", 0.01, 0.02, 0.4, 1.0)], "mm", scale=1e3))
    | architecture | peak error [mm] | IAE [mm s] | RMS effort [N] | peak effort [N] |
    |---|---:|---:|---:|---:|
    | PID | 10 | 20 | 0.4 | 1 |
    """
    lines = [
        f"| architecture | peak error [{error_unit}] | IAE [{error_unit} s] | "
        f"RMS effort [{input_unit}] | peak effort [{input_unit}] |",
        "|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        if not isinstance(r, Performance):
            raise ValueError(f"rows must be Performance objects, got {type(r).__name__}")
        lines.append(
            f"| {r.name} | {scale * r.peak_error:.3g} | {scale * r.iae:.3g} | "
            f"{r.effort_rms:.3g} | {r.effort_peak:.3g} |"
        )
    return "\n".join(lines)
