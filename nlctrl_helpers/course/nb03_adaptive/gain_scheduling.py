"""Gain scheduling for an aircraft-style pitch loop (notes 3.2.1).

A simplified pitch-attitude model whose coefficients scale with the dynamic
pressure ``qbar = rho(h) V^2 / 2`` (kPa), with a second-order elevator actuator:

``theta_dot = q``, ``q_dot = qbar (m_alpha theta + m_q q + m_delta eta delta)``,
``delta_ddot = w_a^2 (delta_c - delta) - 2 z_a w_a delta_dot``.

``eta`` is the true control effectiveness relative to the nominal model (1:
as designed; < 1: e.g. a damaged or iced elevator) - the schedule does not know it.

**One design per operating point.** For frozen ``qbar_i`` (actuator ignored),
``delta_c = kr theta_ref - kp theta - kd q`` with
``kp = (w^2/qbar + m_alpha)/m_delta``, ``kd = (2 z w/qbar + m_q)/m_delta``,
``kr = w^2/(qbar m_delta)`` places the poles of ``s^2 + 2 z w s + w^2``
(:func:`design_gains`). During a manoeuvre the scheduler reads ``qbar`` through
an air-data filter with lag ``tau_s`` (state ``qhat``) and picks the gains by
``"interpolate"`` (piecewise linear in ``qbar`` between design points),
``"switch"`` (nearest design point) or keeps them ``"fixed"``.

Examples
--------
>>> round(dynamic_pressure(100.0, 0.0), 4)  # kPa at sea level, 100 m/s
6.125
>>> [round(k, 4) for k in design_gains(2.0)]
[2.0, 0.975, 2.25]
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar, positive
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem
from nlctrl_helpers.course.nb03_adaptive.adaptive_plant import T, reference_signal

__all__ = [
    "DESIGN_POINTS",
    "MODES",
    "Airframe",
    "air_density",
    "design_gains",
    "dynamic_pressure",
    "fly",
    "frozen_closed_loop",
    "frozen_growth_rate",
    "initial_state",
    "manoeuvre_qbar",
    "scheduled_pitch_system",
    "scheduling_parameters",
    "tracking_rms",
]

#: Design points (dynamic pressure, kPa) of the schedule.
DESIGN_POINTS = (2.0, 5.0, 10.0, 20.0, 40.0)
#: Scheduling modes of :func:`scheduled_pitch_system`.
MODES = ("interpolate", "switch", "fixed")


@dataclass(frozen=True)
class Airframe:
    """Coefficients of the pitch model (per kPa of dynamic pressure) and the actuator.

    Examples
    --------
    >>> Airframe().m_delta
    2.0
    """

    m_alpha: float = -0.5
    m_q: float = -0.15
    m_delta: float = 2.0
    actuator_omega: float = 10.0
    actuator_zeta: float = 0.5
    omega: float = 3.0
    zeta: float = 0.7


#: the course's airframe (the notes' numbers); frozen, so safe as a default argument
NOTES_AIRFRAME = Airframe()


def air_density(h) -> float:
    """Air density in kg/m^3 of an isothermal atmosphere, ``1.225 exp(-h / 8500 m)``.

    Examples
    --------
    >>> air_density(0.0)
    1.225
    """
    h = finite_scalar(h, "h", low=-500.0, high=30_000.0)
    return float(1.225 * np.exp(-h / 8500.0))


def dynamic_pressure(V, h) -> float:
    """Dynamic pressure ``rho(h) V^2 / 2`` in kPa (``V`` in m/s, ``h`` in m).

    Examples
    --------
    >>> round(dynamic_pressure(250.0, 2000.0), 2)
    30.26
    """
    V = finite_scalar(V, "V", low=0.0)
    return 0.5 * air_density(h) * V**2 / 1000.0


def design_gains(qbar, airframe: Airframe = NOTES_AIRFRAME) -> tuple[float, float, float]:
    """Gains ``(kp, kd, kr)`` of the frozen-``qbar`` pole-placement design.

    Parameters
    ----------
    qbar : float
        Design dynamic pressure in kPa, > 0.
    airframe : Airframe, optional
        Model coefficients and the target ``omega``, ``zeta``.

    Returns
    -------
    tuple of float

    Examples
    --------
    >>> kp, kd, kr = design_gains(40.0)
    >>> round(kp, 4), round(kd, 4), round(kr, 5)
    (-0.1375, -0.0225, 0.1125)
    """
    qbar = positive(qbar, "qbar")
    af = airframe
    kp = (af.omega**2 / qbar + af.m_alpha) / af.m_delta
    kd = (2 * af.zeta * af.omega / qbar + af.m_q) / af.m_delta
    kr = af.omega**2 / (qbar * af.m_delta)
    return float(kp), float(kd), float(kr)


def frozen_closed_loop(
    qbar, gains, eta: float = 1.0, airframe: Airframe = NOTES_AIRFRAME
) -> np.ndarray:
    """Closed-loop matrix (states ``theta, q, delta, delta_dot``) for frozen ``qbar`` and gains.

    Examples
    --------
    >>> A = frozen_closed_loop(2.0, design_gains(2.0))
    >>> bool(np.linalg.eigvals(A).real.max() < 0)
    True
    """
    qbar = finite_scalar(qbar, "qbar", low=0.0)
    kp, kd, _ = finite_array(gains, "gains", shape=(3,))
    eta = finite_scalar(eta, "eta", low=0.0)
    af = airframe
    wa2, c = af.actuator_omega**2, 2 * af.actuator_zeta * af.actuator_omega
    return np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [qbar * af.m_alpha, qbar * af.m_q, qbar * af.m_delta * eta, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-kp * wa2, -kd * wa2, -wa2, -c],
        ]
    )


def frozen_growth_rate(qbar, gains, eta: float = 1.0, airframe: Airframe = NOTES_AIRFRAME) -> float:
    """Largest real part of the frozen closed-loop eigenvalues (> 0: unstable), in 1/s.

    Examples
    --------
    >>> frozen_growth_rate(40.0, design_gains(2.0)) > 0  # low-speed gains at high speed
    True
    """
    return float(np.linalg.eigvals(frozen_closed_loop(qbar, gains, eta, airframe)).real.max())


def _schedule_expr(points, values, var, mode: str):
    """Piecewise gain of ``var`` (the scheduling variable) through the design points."""
    pts = [sp.Float(p) for p in points]
    vals = [sp.Float(v) for v in values]
    pieces = [(vals[0], var <= pts[0])]
    if mode == "interpolate":
        for i in range(len(pts) - 1):
            slope = (vals[i + 1] - vals[i]) / (pts[i + 1] - pts[i])
            pieces.append((vals[i] + slope * (var - pts[i]), var <= pts[i + 1]))
    else:  # switch: nearest design point on a log scale
        for i in range(len(pts) - 1):
            edge = sp.Float(float(np.sqrt(float(pts[i]) * float(pts[i + 1]))))
            pieces.append((vals[i], var <= edge))
    pieces.append((vals[-1], True))
    return sp.Piecewise(*pieces)


def manoeuvre_qbar(transition_time, *, t_mid: float = 10.0):
    """Dynamic pressure (kPa) along the manoeuvre, as a sympy expression of :data:`T`.

    A dive and acceleration from ``V = 100 m/s, h = 10 km`` to
    ``V = 250 m/s, h = 2 km`` (``qbar`` about 1.9 -> 30.3 kPa), along
    ``sigma(t) = (1 + tanh(4 (t - t_mid) / transition_time)) / 2``.

    Parameters
    ----------
    transition_time : float or sympy.Symbol
        Roughly the duration of the transition, in s.
    t_mid : float, optional
        Middle of the transition, in s.

    Examples
    --------
    >>> q = manoeuvre_qbar(2.0)
    >>> round(float(q.subs(T, 0)), 3), round(float(q.subs(T, 20)), 3)
    (1.889, 30.255)
    """
    sigma = (1 + sp.tanh(4 * (T - t_mid) / transition_time)) / 2
    V = 100 + 150 * sigma
    h = 10_000 - 8_000 * sigma
    return sp.Float(0.5 * 1.225 / 1000) * sp.exp(-h / 8500) * V**2


def scheduling_parameters() -> list[Parameter]:
    """Parameters (with slider ranges) of :func:`scheduled_pitch_system`.

    Examples
    --------
    >>> [p.name for p in scheduling_parameters()]
    ['T_tr', 'tau_s', 'eta', 'A']
    """
    return [
        Parameter(sp.Symbol("T_tr", positive=True), 8.0, 0.5, 20.0, 0.5, "transition time", "s"),
        Parameter(sp.Symbol("tau_s", positive=True), 0.1, 0.02, 2.0, 0.02, "air-data lag", "s"),
        Parameter(sp.Symbol("eta", positive=True), 1.0, 0.2, 1.5, 0.05, "true/nominal m_delta"),
        Parameter(sp.Symbol("A", real=True), 0.05, 0.0, 0.2, 0.01, "pitch command", "rad"),
    ]


@cache
def scheduled_pitch_system(
    mode: str = "interpolate",
    design_points: tuple = DESIGN_POINTS,
    fixed_at: float = 2.0,
    airframe: Airframe = NOTES_AIRFRAME,
) -> SymbolicSystem:
    """Build the gain-scheduled pitch loop flying :func:`manoeuvre_qbar`.

    Parameters
    ----------
    mode : {"interpolate", "switch", "fixed"}
        How the gains follow the measured dynamic pressure ``qhat``.
    design_points : tuple of float, optional
        Increasing design dynamic pressures (kPa).
    fixed_at : float, optional
        Design point of the ``"fixed"`` mode (kPa).
    airframe : Airframe, optional

    Returns
    -------
    SymbolicSystem
        States ``theta, q, delta, deltad, qhat, theta_m, q_m`` (``theta_m`` is
        the desired response ``theta_m'' = -w^2 theta_m - 2 z w q_m + w^2 theta_ref``);
        parameters of :func:`scheduling_parameters`; outputs ``qbar``, ``kp``,
        ``kd``, ``e = theta - theta_m``, ``theta_ref``, ``delta_c``.

    Examples
    --------
    >>> sys_ = scheduled_pitch_system("fixed", fixed_at=40.0)
    >>> sys_.n_states, float(sys_.outputs["kp"])
    (7, -0.1375)
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    pts = finite_array(design_points, "design_points", ndim=1)
    if pts.size < 2 or np.any(np.diff(pts) <= 0) or pts[0] <= 0:
        raise ValueError("design_points must be >= 2 increasing positive dynamic pressures")
    af = airframe
    th, q, d, dd, qh, thm, qm = sp.symbols("theta q delta deltad qhat theta_m q_m", real=True)
    params = scheduling_parameters()
    T_tr, tau_s, eta, A = (p.symbol for p in params)
    qbar = manoeuvre_qbar(T_tr)
    theta_ref = reference_signal("square", A, sp.pi / 2)  # period 4 s
    if mode == "fixed":
        kp, kd, kr = (sp.Float(k) for k in design_gains(fixed_at, af))
    else:
        table = np.array([design_gains(p, af) for p in pts])
        kp, kd, kr = (_schedule_expr(pts, table[:, i], qh, mode) for i in range(3))
    delta_c = kr * theta_ref - kp * th - kd * q
    w, z = af.omega, af.zeta
    wa, za = af.actuator_omega, af.actuator_zeta
    rhs = [
        q,
        qbar * (af.m_alpha * th + af.m_q * q + af.m_delta * eta * d),
        dd,
        wa**2 * (delta_c - d) - 2 * za * wa * dd,
        (qbar - qh) / tau_s,
        qm,
        -(w**2) * thm - 2 * z * w * qm + w**2 * theta_ref,
    ]
    return SymbolicSystem(
        [th, q, d, dd, qh, thm, qm],
        rhs,
        params=params,
        time=T,
        outputs={
            "qbar": qbar,
            "kp": kp,
            "kd": kd,
            "e": th - thm,
            "theta_ref": theta_ref,
            "delta_c": delta_c,
        },
        name=f"pitch loop, {mode} gains",
    )


def initial_state(system: SymbolicSystem, params: dict | None = None) -> np.ndarray:
    """Return the initial state of :func:`scheduled_pitch_system`: at rest, ``qhat = qbar(0)``.

    Examples
    --------
    >>> x0 = initial_state(scheduled_pitch_system())
    >>> round(float(x0[4]), 3)
    1.889
    """
    values = dict(zip((p.name for p in system.params), system.resolve_params(params), strict=True))
    q0 = float(manoeuvre_qbar(values["T_tr"]).subs(T, 0.0))
    x0 = np.zeros(system.n_states)
    x0[system.state_names.index("qhat")] = q0
    return x0


def tracking_rms(trajectory) -> float:
    """RMS of ``theta - theta_m`` along a trajectory (NaN-free part), in rad.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> tracking_rms(SimpleNamespace(outputs={"e": np.array([3.0, -3.0, np.nan])}))
    3.0
    """
    e = np.asarray(trajectory.outputs["e"], dtype=float)
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")


_FLIGHTS: dict = {}


def fly(
    mode: str = "interpolate",
    fixed_at: float = 2.0,
    params: dict | None = None,
    *,
    solver_options: dict | None = None,
    n_points: int = 401,
):
    """Simulate the manoeuvre for 20 s with one scheduling mode (picture accuracy).

    Results are memoised: the same arguments return the same
    :class:`~nlctrl_helpers.core.simulation.Trajectory` object (treat it as read-only),
    so a panel showing a case already computed redraws at once.

    Parameters
    ----------
    mode : {"interpolate", "switch", "fixed"}
        Scheduling mode.
    fixed_at : float, optional
        Design point of the ``"fixed"`` mode, kPa.
    params : dict, optional
        Values of :func:`scheduling_parameters`.
    solver_options : mapping, optional
        Solver keywords for :func:`~nlctrl_helpers.core.simulation.simulate` (defaults
        ``rtol=1e-6``, ``atol=1e-8``, ``escape_norm=1e3``).
    n_points : int, optional
        Number of output points.

    Returns
    -------
    Trajectory

    Examples
    --------
    >>> tr = fly("fixed", 2.0)  # low-speed gains: unstable once the aircraft is fast
    >>> tr.status, fly("fixed", 2.0) is tr  # grows exponentially: no finite escape time
    ('diverged', True)
    """
    from nlctrl_helpers.core.simulation import simulate
    from nlctrl_helpers.core.simulation import solver_options as merge

    system = scheduled_pitch_system(mode, fixed_at=float(fixed_at) if mode == "fixed" else 2.0)
    options = merge(solver_options, rtol=1e-6, atol=1e-8, escape_norm=1e3)
    options["n_points"] = n_points
    key = (mode, float(fixed_at), system.resolve_params(params), tuple(sorted(options.items())))
    if key not in _FLIGHTS:
        if len(_FLIGHTS) > 64:
            _FLIGHTS.clear()
        _FLIGHTS[key] = simulate(system, initial_state(system, params), 20.0, params, **options)
    return _FLIGHTS[key]
