"""The sensitivity method (MIT rule) for the second-order example of notes 3.3.1.

Plant ``ydd = -a1 yd - a2 y + u``, model ``ymdd = -2 ymd - ym + r``,
controller ``u = theta1 yd + theta2 y + r``, cost ``J = e^2/2`` with
``e = y - ym``. The MIT rule ``theta_i_dot = -gamma e dy/dtheta_i`` needs the
sensitivities, which obey (frozen parameters, ``p = d/dt``)

``dy/dtheta1 = p y / (p^2 + (a1 - theta1) p + (a2 - theta2))``,
``dy/dtheta2 = y / (p^2 + (a1 - theta1) p + (a2 - theta2))``.

They need the unknown ``a1, a2``. At the ideal parameters the denominator is the
model's ``(p + 1)^2``, which gives the implementable approximations
``dy/dtheta2 ~ s`` and ``dy/dtheta1 ~ sdot`` with ``sddot = -2 sdot - s + y``
(one filter serves both: the first sensitivity is the derivative of the second).

* :func:`sensitivity_transfer_functions` - exact and approximate sensitivities.
* :func:`mit_rule_system` - the adaptive closed loop (8 states).
* :func:`floquet_multiplier` - stability of the ideal solution for a sine reference
  (linearisation over one period); it depends on ``gamma * A^2`` only.
* :func:`classify_run`, :func:`mit_rule_threshold` - convergence of simulations and
  the bisection for the ``gamma`` beyond which the MIT rule stops converging.

Examples
--------
>>> sys_ = mit_rule_system("sine")
>>> sys_.state_names
('y', 'yd', 'ym', 'ymd', 's', 'sd', 'theta1', 'theta2')
>>> sys_.rhs[6]
-gamma*sd*(y - ym)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_scalar, positive
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import (
    REFERENCE_KINDS,
    T,
    reference_signal,
    second_order_symbols,
)

__all__ = [
    "RunClass",
    "adaptive_loop",
    "ThresholdResult",
    "classify_run",
    "floquet_multiplier",
    "mit_rule_system",
    "mit_rule_threshold",
    "second_order_parameters",
    "sensitivity_transfer_functions",
]

SENSITIVITIES = ("model", "plant")

#: Wall-clock budget passed to the simulators, in s: effectively none. The runs of this
#: module are bounded by step budgets instead, so their results (and whether they finish)
#: never depend on how loaded the machine is.
_NO_WALL_LIMIT = 1e9


def second_order_parameters() -> list[Parameter]:
    """Parameters (with slider ranges) of the second-order adaptive examples.

    ``a1, a2`` (unknown plant), ``gamma`` (adaptation gain), ``A`` and ``omega``
    (reference amplitude and frequency).

    Examples
    --------
    >>> [(p.name, p.default) for p in second_order_parameters()][:3]
    [('a1', 1.0), ('a2', 2.0), ('gamma', 1.0)]
    """
    s = second_order_symbols()
    return [
        Parameter(s["a1"], 1.0, -1.0, 5.0, 0.1, "plant damping coefficient a1"),
        Parameter(s["a2"], 2.0, -1.0, 5.0, 0.1, "plant stiffness coefficient a2"),
        Parameter(sp.Symbol("gamma", real=True), 1.0, 0.05, 40.0, 0.05, "adaptation gain"),
        Parameter(sp.Symbol("A", real=True), 1.0, 0.0, 3.0, 0.1, "reference amplitude"),
        Parameter(sp.Symbol("omega", real=True), 1.0, 0.2, 4.0, 0.1, "reference freq.", "rad/s"),
    ]


def adaptive_loop(reference: str) -> dict:
    """Return the part the MIT-rule and filtered-gradient loops share, by name.

    The plant ``y'' = -a1 y' - a2 y + u`` under ``u = theta1 y' + theta2 y + r``, the
    reference model ``ym'' = -2 ym' - ym + r`` and the reference ``r`` of kind
    ``reference``: the symbols of :func:`~.adaptive_plant.second_order_symbols`, and
    ``params`` (:func:`second_order_parameters`), ``gamma``, ``r``, ``u`` and ``rhs``
    (the right-hand sides of ``y, yd, ym, ymd``).

    Examples
    --------
    >>> loop = adaptive_loop("step")
    >>> loop["u"]
    A + theta1*yd + theta2*y
    """
    if reference not in REFERENCE_KINDS or reference == "none":
        raise ValueError(f"reference must be one of {REFERENCE_KINDS[1:]}, got {reference!r}")
    loop = dict(second_order_symbols())
    y, yd, ym, ymd, a1, a2 = (loop[n] for n in ("y", "yd", "ym", "ymd", "a1", "a2"))
    params = second_order_parameters()
    gamma, amplitude, omega = (p.symbol for p in params[2:5])
    r = reference_signal(reference, amplitude, omega)
    u = loop["theta1"] * yd + loop["theta2"] * y + r
    rhs = [yd, -a1 * yd - a2 * y + u, ymd, -2 * ymd - ym + r]
    loop.update(params=params, gamma=gamma, r=r, u=u, rhs=rhs)
    return loop


def sensitivity_transfer_functions() -> dict[str, sp.Expr]:
    """Sensitivities ``dY/dtheta_i`` as transfer functions from ``Y`` (Laplace variable ``s``).

    Returns
    -------
    dict
        ``"exact1"``, ``"exact2"`` (need ``a1, a2``) and ``"approx1"``,
        ``"approx2"`` (the model denominator ``(s + 1)^2``), each multiplying
        ``Y(s)``; symbols ``s, a1, a2, theta1, theta2``.

    Examples
    --------
    >>> tf = sensitivity_transfer_functions()
    >>> tf["approx2"]
    1/(s**2 + 2*s + 1)
    """
    s = sp.Symbol("s")
    sym = second_order_symbols()
    den = s**2 + (sym["a1"] - sym["theta1"]) * s + (sym["a2"] - sym["theta2"])
    model = s**2 + 2 * s + 1
    return {"exact1": s / den, "exact2": 1 / den, "approx1": s / model, "approx2": 1 / model}


@cache
def mit_rule_system(reference: str = "sine", sensitivity: str = "model") -> SymbolicSystem:
    """Build the MIT-rule adaptive closed loop for the plant of notes 3.3.1.

    Parameters
    ----------
    reference : {"step", "sine", "square"}
        Reference type; amplitude ``A`` and frequency ``omega`` are parameters.
    sensitivity : {"model", "plant"}
        ``"model"``: the implementable filter ``sddot = -2 sdot - s + y``;
        ``"plant"``: the filter with the true (unknown) coefficients
        ``sddot = -(a1 - theta1) sdot - (a2 - theta2) s + y``, for comparison only.

    Returns
    -------
    SymbolicSystem
        States ``y, yd, ym, ymd, s, sd, theta1, theta2`` (``s`` approximates
        ``dy/dtheta2``, ``sd`` approximates ``dy/dtheta1``); parameters of
        :func:`second_order_parameters`; outputs ``e``, ``u``, ``r``.

    Examples
    --------
    >>> mit_rule_system("step", "plant").rhs[5]
    -s*(a2 - theta2) + sd*(-a1 + theta1) + y
    """
    loop = adaptive_loop(reference)
    if sensitivity not in SENSITIVITIES:
        raise ValueError(f"sensitivity must be one of {SENSITIVITIES}, got {sensitivity!r}")
    y, yd, ym, ymd, a1, a2, th1, th2 = (
        loop[n] for n in ("y", "yd", "ym", "ymd", "a1", "a2", "theta1", "theta2")
    )
    g, r, u = loop["gamma"], loop["r"], loop["u"]
    s, sd = sp.symbols("s sd", real=True)
    e = y - ym
    if sensitivity == "model":
        sdd = -2 * sd - s + y
    else:
        sdd = -(a1 - th1) * sd - (a2 - th2) * s + y
    rhs = [*loop["rhs"], sd, sdd, -g * e * sd, -g * e * s]
    return SymbolicSystem(
        [y, yd, ym, ymd, s, sd, th1, th2],
        rhs,
        params=loop["params"],
        time=T,
        outputs={"e": e, "u": u, "r": r},
        name=f"MIT rule, {reference} reference, {sensitivity} sensitivities",
    )


@cache
def _variational_system() -> SymbolicSystem:
    """Linearisation of the MIT loop about the ideal periodic solution (sine, A = 1)."""
    w, k = sp.symbols("omega gamma_A2", real=True)
    phi = -2 * sp.atan(w)
    mag = 1 / (1 + w**2)  # |1/(j w + 1)^2|
    y_star = mag * sp.sin(w * T + phi)
    s_star = mag**2 * sp.sin(w * T + 2 * phi)
    dy, dyd, ds, dsd, d1, d2 = sp.symbols("dy dyd ds dsd dtheta1 dtheta2", real=True)
    rhs = [
        dyd,
        -2 * dyd - dy + sp.diff(y_star, T) * d1 + y_star * d2,
        dsd,
        -2 * dsd - ds + dy,
        -k * sp.diff(s_star, T) * dy,
        -k * s_star * dy,
    ]
    params = [Parameter(w, 1.0, 0.01, 100.0), Parameter(k, 1.0, 0.0, 1e6)]
    return SymbolicSystem([dy, dyd, ds, dsd, d1, d2], rhs, params=params, time=T)


def floquet_multiplier(gamma, amplitude=1.0, omega=1.0, *, max_steps: int = 20_000) -> float:
    """Largest Floquet multiplier of the MIT loop about its ideal solution (sine reference).

    With ``theta = theta*`` and the plant started on the model's periodic
    response to ``r = A sin(omega t)``, the tracking error is zero. The
    linearisation about that solution is a periodic linear system in
    ``(dy, dyd, ds, dsd, dtheta1, dtheta2)``; its monodromy matrix (one period)
    is computed from six unit initial states. The ideal solution is locally
    asymptotically stable when the largest multiplier modulus is < 1. The
    result depends on ``gamma * A**2`` and ``omega`` only, not on ``a1, a2``.

    Parameters
    ----------
    gamma : float
        Adaptation gain, > 0.
    amplitude : float, optional
        Reference amplitude ``A`` > 0.
    omega : float, optional
        Reference frequency in rad/s, > 0.
    max_steps : int, optional
        Step budget of the integration over one period (deterministic: there is
        no wall-clock budget).

    Returns
    -------
    float
        ``max |mu_i|`` over the multipliers.

    Raises
    ------
    RuntimeError
        If the step budget runs out.

    Examples
    --------
    >>> floquet_multiplier(2.0) < 1 < floquet_multiplier(20.0)
    True
    """
    from nlctrl_helpers.core.simulation import simulate_batch

    gamma = positive(gamma, "gamma")
    amplitude = positive(amplitude, "amplitude")
    omega = finite_scalar(omega, "omega", low=0.01, high=100.0)
    period = 2 * np.pi / omega
    tr = simulate_batch(
        _variational_system(),
        np.eye(6),
        (0.0, period),
        {"omega": omega, "gamma_A2": gamma * amplitude**2},
        method="DOP853",  # high order: ~40 steps per period at rtol 1e-10 (RK45 needs ~280)
        rtol=1e-10,
        atol=1e-12,
        n_points=2,
        max_steps=max_steps,
        max_wall=_NO_WALL_LIMIT,
    )
    if tr.status != "ok":
        raise RuntimeError(f"the monodromy matrix could not be computed: {tr.message}")
    monodromy = tr.x[:, :, -1]
    return float(np.max(np.abs(np.linalg.eigvals(monodromy))))


@dataclass(frozen=True)
class RunClass:
    """How an adaptive simulation ended, from :func:`classify_run`.

    Attributes
    ----------
    verdict : str
        ``"converged"`` (the tracking error decayed to ``rel_tol`` of its
        initial size), ``"not converged"`` (bounded, but it did not) or
        ``"escaped"`` (a state passed the escape bound).
    ratio : float
        RMS error over the last window / RMS error over the first window
        (``inf`` after an escape).
    trajectory : Trajectory
        The simulation.

    Examples
    --------
    >>> RunClass("converged", 1e-5, None).converged
    True
    """

    verdict: str
    ratio: float
    trajectory: object

    @property
    def converged(self) -> bool:
        """Whether the verdict is ``"converged"``."""
        return self.verdict == "converged"


def classify_run(
    system,
    params: dict,
    *,
    horizon: float = 150.0,
    window: float | None = None,
    rel_tol: float = 1e-3,
    escape_norm: float = 1e3,
    x0=None,
    max_steps: int = 50_000,
) -> RunClass:
    """Simulate an adaptive loop and say whether its tracking error converged.

    Parameters
    ----------
    system : SymbolicSystem
        A loop with an output ``e`` (e.g. :func:`mit_rule_system`).
    params : dict
        Parameter values.
    horizon : float, optional
        Simulated time in seconds, > 0.
    window : float, optional
        Length of the first and last windows; default two reference periods.
    rel_tol : float, optional
        Converged when ``rms(e, last window) <= rel_tol * rms(e, first window)``.
    escape_norm : float, optional
        Escape bound passed to :func:`~nlctrl_helpers.core.simulation.simulate`.
    x0 : array_like, optional
        Initial state (zeros by default).
    max_steps : int, optional
        Step budget of the simulation. There is no wall-clock budget, so the
        verdict never depends on the machine's load.

    Returns
    -------
    RunClass

    Raises
    ------
    RuntimeError
        If the step budget runs out (a verdict would be a guess).

    Examples
    --------
    >>> classify_run(mit_rule_system("sine"), {"gamma": 2.0}).verdict
    'converged'
    """
    from nlctrl_helpers.core.simulation import simulate

    horizon = positive(horizon, "horizon")
    rel_tol = positive(rel_tol, "rel_tol")
    values = dict(zip((p.name for p in system.params), system.resolve_params(params), strict=True))
    if window is None:
        window = 2 * 2 * np.pi / values.get("omega", 1.0)
    window = finite_scalar(window, "window", low=0.0, high=horizon / 2, low_open=True)
    x0 = np.zeros(system.n_states) if x0 is None else x0
    n_points = int(max(301, 20 * horizon / window))
    tr = simulate(
        system,
        x0,
        horizon,
        params,
        escape_norm=escape_norm,
        rtol=1e-6,  # the verdicts' error ratios agree with rtol=1e-9 runs to 5 digits
        atol=1e-9,
        n_points=n_points,
        max_steps=max_steps,
        max_wall=_NO_WALL_LIMIT,
    )
    if tr.status in ("escaped", "diverged"):  # a finite escape, or past escape_norm for good
        return RunClass("escaped", float("inf"), tr)
    if not tr.ok:
        raise RuntimeError(f"simulation did not finish: {tr.message}")
    e = tr["e"]
    first = np.sqrt(np.mean(e[tr.t <= window] ** 2))
    last = np.sqrt(np.mean(e[tr.t >= horizon - window] ** 2))
    ratio = float(last / first) if first > 0 else 0.0
    return RunClass("converged" if ratio <= rel_tol else "not converged", ratio, tr)


@dataclass(frozen=True)
class ThresholdResult:
    """Result of :func:`mit_rule_threshold`.

    Attributes
    ----------
    gamma : float
        Midpoint of the final bracket: the estimated threshold.
    low, high : float
        Final bracket: ``low`` converged, ``high`` did not.
    n_runs : int
        Number of simulations.
    verdicts : dict
        ``gamma -> verdict`` of every run.

    Examples
    --------
    >>> ThresholdResult(2.0, 1.9, 2.1, 5, {}).gamma
    2.0
    """

    gamma: float
    low: float
    high: float
    n_runs: int
    verdicts: dict


def mit_rule_threshold(
    system=None,
    params: dict | None = None,
    *,
    low: float = 1.0,
    high: float = 40.0,
    rel_width: float = 0.03,
    **classify_kwargs,
) -> ThresholdResult:
    """Bisect over ``gamma`` for the gain beyond which the MIT rule stops converging.

    Each trial is one :func:`classify_run`; ``"not converged"`` and ``"escaped"``
    both count as failure. Bisection is geometric (the threshold scales like
    ``1/A^2``), until ``high/low - 1 <= rel_width``.

    Parameters
    ----------
    system : SymbolicSystem, optional
        Default ``mit_rule_system("sine")``.
    params : dict, optional
        Other parameter values (``gamma`` is set by the bisection).
    low, high : float, optional
        Initial bracket; ``low`` must converge and ``high`` must fail.
    rel_width : float, optional
        Relative width of the final bracket, > 0.
    **classify_kwargs
        Passed to :func:`classify_run` (``horizon``, ``rel_tol``, ...).

    Returns
    -------
    ThresholdResult

    Raises
    ------
    ValueError
        If the bracket is invalid or does not bracket the threshold.

    Examples
    --------
    >>> res = mit_rule_threshold(low=4.0, high=16.0, rel_width=0.3)
    >>> 5.0 < res.gamma < 11.0
    True
    """
    system = mit_rule_system("sine") if system is None else system
    params = dict(params or {})
    low = positive(low, "low")
    high = finite_scalar(high, "high", low=low, low_open=True)
    rel_width = positive(rel_width, "rel_width")
    verdicts = {}

    def fails(gamma):
        res = classify_run(system, {**params, "gamma": gamma}, **classify_kwargs)
        verdicts[gamma] = res.verdict
        return not res.converged

    if fails(low):
        raise ValueError(f"low={low:g} must be a gain at which the MIT rule converges; lower it")
    if not fails(high):
        raise ValueError(f"high={high:g} must be a gain at which the MIT rule fails; raise it")
    while high / low - 1 > rel_width:
        mid = float(np.sqrt(low * high))
        if fails(mid):
            high = mid
        else:
            low = mid
    return ThresholdResult(float(np.sqrt(low * high)), low, high, len(verdicts), verdicts)
