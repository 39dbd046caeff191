"""Independent numeric references for ODE simulations: escape times and solver comparisons.

* :func:`escape_time` - finite escape time of a scalar ``x' = g(x)`` by quadrature
  (no ODE solver involved), to check a simulation's detected escape.
* :func:`compare_solvers` - run several scipy integrators and report their cost
  (right-hand-side evaluations, steps) and their error against a reference
  solution (e.g. a closed form), as a :class:`SolverComparison` table.

Examples
--------
>>> round(escape_time(lambda x: x**2, 2.0), 9)  # x' = x^2 escapes at t = 1 / x0
0.5
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.core.systems import SymbolicSystem

__all__ = ["SolverComparison", "SolverRun", "compare_solvers", "escape_time"]


def escape_time(g: Callable[[float], float], x0: float, *, x_far: float = 1e6) -> float:
    """Return the finite escape time of the scalar ODE ``x' = g(x)`` from ``x0``, by quadrature.

    If ``g`` keeps the sign of ``g(x0)`` on the way to infinity, the state
    reaches infinity at ``T = integral dx / g(x)`` from ``x0`` to ``+-inf``;
    this is finite when ``|g|`` grows faster than linearly. The integral is split
    at ``x0 +- x_far``; beyond it ``|g|`` is taken as a power law ``c |x|**p``
    fitted there (an error below ``1e-12`` for the toy system's ``xi**4``). The
    method assumes such power-law growth: a barely superlinear ``g`` such as
    ``x log x`` (whose solutions do not escape) is misjudged as escaping.

    Parameters
    ----------
    g : callable
        ``g(x)`` for a float ``x``.
    x0 : float
        Initial state.
    x_far : float, optional
        Where the tail starts (relative to ``x0``), > 1.

    Returns
    -------
    float
        The escape time, or ``inf`` when the state does not escape: ``g(x0)``
        is 0, ``g`` changes sign on the way (sampled on a dense log-spaced
        grid; a zero that only touches 0 can be missed), or ``|g|`` grows at
        most linearly.

    Raises
    ------
    ValueError
        If ``x0`` or ``g(x0)`` is not finite, or ``x_far <= 1``.
    RuntimeError
        If the quadrature does not converge.

    Examples
    --------
    >>> round(escape_time(lambda x: x**2, 1.0), 9)  # x' = x^2 escapes at t = 1/x0
    1.0
    >>> escape_time(lambda x: x**2 - 4, 1.0)  # runs into the equilibrium x = -2
    inf
    """
    from scipy import integrate

    x0 = finite_scalar(x0, "x0")
    x_far = finite_scalar(x_far, "x_far", low=1.0, low_open=True)
    g0 = float(g(x0))
    if not math.isfinite(g0):
        raise ValueError(f"g(x0) must be finite, got {g0}")
    if g0 == 0.0:
        return math.inf
    direction = 1.0 if g0 > 0 else -1.0
    offsets = np.concatenate([np.linspace(0.0, 1.0, 2001)[1:], np.geomspace(1.0, x_far, 4001)])
    xs = x0 + direction * offsets
    with np.errstate(all="ignore"):
        gs = np.array([direction * float(g(x)) for x in xs])
    if not np.all(gs > 0):
        return math.inf
    # tail: |g| ~ c x^p beyond x_far, so integral_X^inf dx / g = X / ((p - 1) g(X))
    x1, x2 = x0 + direction * x_far, x0 + direction * 2 * x_far
    p = math.log(direction * float(g(x2)) / (direction * float(g(x1)))) / math.log(
        abs(x2) / abs(x1) if x1 != 0 else 2.0
    )
    if p <= 1.0 + 1e-6:
        return math.inf
    tail = abs(x1) / ((p - 1.0) * direction * float(g(x1)))
    pieces = np.concatenate([[0.0], np.geomspace(1e-3, x_far, 40)])
    total = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error", integrate.IntegrationWarning)
        try:
            for a, b in zip(pieces[:-1], pieces[1:], strict=True):
                val, _ = integrate.quad(
                    lambda s: 1.0 / (direction * float(g(x0 + direction * s))),
                    a,
                    b,
                    epsabs=1e-14,
                    epsrel=1e-12,
                    limit=200,
                )
                total += val
        except integrate.IntegrationWarning as exc:
            raise RuntimeError(f"the escape-time quadrature did not converge: {exc}") from None
    return total + tail


# --------------------------------------------------------------------------- solvers
@dataclass(frozen=True)
class SolverRun:
    """One integrator run of :func:`compare_solvers`.

    Attributes
    ----------
    method : str
        scipy integrator name.
    rtol, atol : float
        Tolerances used.
    status : str
        The trajectory's status (``"ok"`` when it reached the final time).
    nfev, nsteps : int
        Right-hand-side evaluations and accepted steps (the cost).
    max_error : float
        Largest ``|x - x_ref|`` over all states and output times.
    wall_time : float
        Seconds (machine-dependent; shown, never asserted).

    Examples
    --------
    >>> SolverRun("RK45", 1e-3, 1e-6, "ok", 100, 16, 1e-3, 0.01).method
    'RK45'
    """

    method: str
    rtol: float
    atol: float
    status: str
    nfev: int
    nsteps: int
    max_error: float
    wall_time: float


@dataclass(frozen=True)
class SolverComparison:
    """Rows of :class:`SolverRun`, with a Markdown table for the notebook.

    Examples
    --------
    >>> c = SolverComparison((SolverRun("RK45", 1e-3, 1e-6, "ok", 100, 16, 1e-3, 0.01),))
    >>> c.get("RK45").nfev
    100
    >>> c.to_markdown().splitlines()[0]
    '| method | rtol | atol | status | max error |'
    """

    runs: tuple

    def get(self, method: str, rtol: float | None = None) -> SolverRun:
        """Return the run of ``method`` (at ``rtol`` if several tolerances were compared)."""
        for run in self.runs:
            if run.method == method and (rtol is None or math.isclose(run.rtol, rtol)):
                return run
        raise ValueError(f"no run of method {method!r} at rtol={rtol}")

    def to_markdown(self) -> str:
        """Return the comparison as a Markdown table: what each run got right, not its cost.

        The cost columns are left out: a wall time is the machine's, and evaluation and step
        counts follow each release's step-size control (they stay in the runs: ``nfev``,
        ``nsteps``, ``wall_time``).
        """
        lines = ["| method | rtol | atol | status | max error |", "|---|---|---|---|---|"]
        for r in self.runs:
            lines.append(
                f"| {r.method} | {r.rtol:.0e} | {r.atol:.0e} | {r.status} | {r.max_error:.2e} |"
            )
        return "\n".join(lines)

    def _repr_markdown_(self) -> str:
        return self.to_markdown()


def compare_solvers(
    system: SymbolicSystem,
    x0,
    t,
    reference,
    *,
    params: Mapping | None = None,
    methods: Sequence[str] = ("RK23", "RK45", "DOP853", "LSODA", "Radau"),
    tolerances: Sequence[tuple[float, float]] = ((1e-3, 1e-6),),
) -> SolverComparison:
    """Run several integrators and measure cost and error against a reference.

    Parameters
    ----------
    system : SymbolicSystem
        Continuous-time system without inputs.
    x0 : array_like, shape (n,)
        Initial state.
    t : array_like, shape (N,)
        Output times (the error is measured there).
    reference : array_like, shape (n, N)
        The reference solution at ``t`` (e.g. a closed form).
    params : mapping, optional
        Parameter values.
    methods : sequence of str
        scipy integrators.
    tolerances : sequence of (rtol, atol)
        Tolerance pairs; ``(1e-3, 1e-6)`` are MATLAB's ``ode23``/``ode45`` defaults.

    Returns
    -------
    SolverComparison

    Examples
    --------
    >>> import numpy as np, sympy as sp
    >>> x = sp.Symbol("x")
    >>> t = np.linspace(0, 1, 11)
    >>> c = compare_solvers(SymbolicSystem([x], [-x]), [1.0], t, np.exp(-t)[None, :],
    ...                     methods=["RK45"], tolerances=[(1e-8, 1e-10)])
    >>> c.get("RK45").max_error < 1e-7
    True
    """
    from nlctrl_helpers.core.simulation import simulate

    t = finite_array(t, "t", ndim=1)
    reference = finite_array(reference, "reference", shape=(system.n_states, t.size))
    if not tolerances:
        raise ValueError("tolerances must contain at least one (rtol, atol) pair")
    runs = []
    for rtol, atol in tolerances:
        for method in methods:
            start = time.perf_counter()
            tr = simulate(system, x0, t, params, method=method, rtol=rtol, atol=atol)
            wall = time.perf_counter() - start
            err = float(np.max(np.abs(tr.x - reference[:, : tr.x.shape[1]]))) if tr.ok else math.inf
            runs.append(
                SolverRun(
                    method, float(rtol), float(atol), tr.status, tr.nfev, tr.nsteps, err, wall
                )
            )
    return SolverComparison(tuple(runs))
