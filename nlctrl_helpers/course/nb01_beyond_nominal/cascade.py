"""Single-loop and cascade position control of the vehicle (notes section 1.2.3).

Both loops drive the vehicle of :mod:`.disturbances` (position
``p``, speed ``v``, motor lag) to a position reference ``r`` while a force
``w`` (wind) pushes it:

* **single loop**: one PID on the position (measured position only), in the
  "I-PD" form ``F_cmd = ki/s (r - p) - (kp + kd s/(tf s + 1)) p`` so that a
  reference step does not kick the motor (same loop, same disturbance response
  as a textbook PID);
* **cascade**: an outer P loop turns the position error into a speed set point
  ``v_ref = kp (r - p)``, an inner PI loop tracks it with the measured speed,
  ``F_cmd = (kv + kiv/s)(v_ref - v)``.

The force ``w`` enters where the inner loop acts, so the inner loop corrects it
as soon as it changes the speed, before it builds up in the position. Either
loop can add a measured-wind feedforward ``u_ff = -Q w_m`` (notes 1.2.2).

The inner loop must be clearly faster than the outer one (a bandwidth ratio of
about 5-10 is the usual rule, :func:`bandwidths`); made too fast, the outer
loop couples with the inner one, the response rings, and past
:func:`critical_outer_gain` it is unstable.

Examples
--------
>>> import numpy as np
>>> loop = vehicle_loop("cascade", CascadeGains(kv=20.0, kiv=40.0, kp=2.0))
>>> loop.input_labels, loop.output_labels
(['r', 'w', 'w_m', 'n_p', 'n_v'], ['p', 'v', 'u'])
>>> bool(np.all(np.linalg.eigvals(loop.A).real < 0))
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._validate import finite_scalar
from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import VEHICLE, vehicle_plant

__all__ = [
    "CascadeGains",
    "PIDGains",
    "bandwidths",
    "critical_outer_gain",
    "pid_for_bandwidth",
    "vehicle_loop",
]


@dataclass(frozen=True)
class PIDGains:
    """Gains of the single-loop position PID.

    Attributes
    ----------
    kp : float
        Proportional gain in N/m.
    ki : float
        Integral gain in N/(m s).
    kd : float
        Derivative gain in N s/m.
    tf : float
        Derivative filter time constant in s (``> 0``).

    Examples
    --------
    >>> PIDGains(24.0, 16.0, 11.5).tf
    0.02
    """

    kp: float
    ki: float
    kd: float
    tf: float = 0.02

    def __post_init__(self):
        for name in ("kp", "ki", "kd"):
            finite_scalar(getattr(self, name), name, low=0.0)
        finite_scalar(self.tf, "tf", low=0.0, high=10.0, low_open=True)


@dataclass(frozen=True)
class CascadeGains:
    """Gains of the cascade: inner PI on speed, outer P on position.

    Attributes
    ----------
    kv : float
        Inner proportional gain in N s/m.
    kiv : float
        Inner integral gain in N/m.
    kp : float
        Outer gain in 1/s (speed set point per metre of position error).

    Examples
    --------
    >>> CascadeGains(20.0, 40.0, 2.0).kp
    2.0
    """

    kv: float
    kiv: float
    kp: float

    def __post_init__(self):
        finite_scalar(self.kv, "kv", low=0.0, low_open=True)
        finite_scalar(self.kiv, "kiv", low=0.0)
        finite_scalar(self.kp, "kp", low=0.0, low_open=True)


def pid_for_bandwidth(
    omega: float, mass: float = VEHICLE["mass"], drag: float = VEHICLE["drag"], tf: float = 0.02
) -> PIDGains:
    """PID gains placing the closed-loop poles at ``-omega`` (triple), ignoring the lag.

    With ``F = (kp + ki/s + kd s)(r - p)`` on ``m p'' + c p' = F`` the
    characteristic polynomial is ``m s^3 + (c + kd) s^2 + kp s + ki``; matching
    ``m (s + omega)^3`` gives ``kd = 3 m omega - c``, ``kp = 3 m omega^2``,
    ``ki = m omega^3``.

    Parameters
    ----------
    omega : float
        Desired pole magnitude in rad/s, with ``3 m omega >= c``.
    mass, drag : float
        Design model.
    tf : float
        Derivative filter time constant in s.

    Returns
    -------
    PIDGains

    Examples
    --------
    >>> pid_for_bandwidth(2.0)
    PIDGains(kp=24.0, ki=16.0, kd=11.5, tf=0.02)
    """
    m = finite_scalar(mass, "mass", low=0.0, low_open=True)
    c = finite_scalar(drag, "drag", low=0.0)
    w = finite_scalar(omega, "omega", low=c / (3 * m), high=1e3)
    return PIDGains(kp=3 * m * w**2, ki=m * w**3, kd=3 * m * w - c, tf=tf)


def _pd_tf(g: PIDGains):
    import control

    return control.tf([g.kp * g.tf + g.kd, g.kp], [g.tf, 1.0])  # kp + kd s / (tf s + 1)


def _pi_tf(kp, ki):
    import control

    return control.tf([kp, ki], [1.0, 0.0]) if ki > 0 else control.tf([kp], [1.0])


def vehicle_loop(
    structure: str,
    gains,
    *,
    mass: float = VEHICLE["mass"],
    drag: float = VEHICLE["drag"],
    actuator_lag: float = VEHICLE["actuator_lag"],
    feedforward_tau: float | None = None,
    design_lag: float = VEHICLE["actuator_lag"],
):
    """Close the position loop of the vehicle (inputs ``r, w, w_m, n_p, n_v``; outputs ``p, v, u``).

    Parameters
    ----------
    structure : {"single", "cascade"}
        Single-loop PID (``gains``: :class:`PIDGains`) or cascade
        (``gains``: :class:`CascadeGains`).
    gains : PIDGains or CascadeGains
    mass, drag, actuator_lag : float
        The *true* vehicle.
    feedforward_tau : float, optional
        If given, add the measured-wind feedforward ``U_ff = -Q W_m`` with
        ``Q = (design_lag s + 1) / (feedforward_tau s + 1)``, the realisable
        inverse of the motor lag (the wind acts where the force does, so the
        ideal feedforward is ``-w`` passed through the inverse lag).
    design_lag : float
        Motor lag the feedforward was designed for.

    Returns
    -------
    control.StateSpace
        Inputs ``r`` (m), ``w`` (true wind force, N), ``w_m`` (measured wind,
        N, used only with feedforward), ``n_p`` and ``n_v`` (position and
        speed sensor errors, m and m/s; the single loop measures only the
        position); outputs ``p`` (m), ``v`` (m/s) and
        ``u`` (force command ``F_cmd``, N).

    Examples
    --------
    >>> import control
    >>> loop = vehicle_loop("single", pid_for_bandwidth(2.0), actuator_lag=0.0)
    >>> poles = np.linalg.eigvals(loop.A)
    >>> bool(np.all(poles.real < 0)), bool(np.min(np.abs(poles)) > 1.0)
    (True, True)
    """
    import control

    plant = vehicle_plant(mass, drag, actuator_lag)
    Ap, Bp, Cp = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C))
    n_p = Ap.shape[0]
    # controller: inputs c = [r, p_m, v_m] -> u_fb, built by hand (interconnect is slow)
    if structure == "single":
        if not isinstance(gains, PIDGains):
            raise ValueError("a single loop needs PIDGains")
        if gains.ki <= 0:
            raise ValueError("the single loop needs ki > 0 (its reference enters via the integral)")
        pd = control.ss(_pd_tf(gains))  # kp + kd s / (tf s + 1), acting on p_m
        Ad, Bd, Cd, Dd = (np.asarray(m, dtype=float) for m in (pd.A, pd.B, pd.C, pd.D))
        nd = Ad.shape[0]
        Ak = np.zeros((1 + nd, 1 + nd))
        Ak[1:, 1:] = Ad
        Bk = np.zeros((1 + nd, 3))
        Bk[0, :2] = [1.0, -1.0]  # integral of r - p_m
        Bk[1:, 1] = Bd[:, 0]
        Ck = np.hstack([[[gains.ki]], -Cd])
        Dk = np.array([[0.0, -Dd[0, 0], 0.0]])
    elif structure == "cascade":
        if not isinstance(gains, CascadeGains):
            raise ValueError("a cascade needs CascadeGains")
        kv, kiv, kp = gains.kv, gains.kiv, gains.kp
        e_v = np.array([[kp, -kp, -1.0]])  # v_ref - v_m with v_ref = kp (r - p_m)
        if kiv > 0:
            Ak, Bk, Ck = np.zeros((1, 1)), e_v, np.array([[kiv]])
        else:
            Ak, Bk, Ck = np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((1, 0))
        Dk = kv * e_v
    else:
        raise ValueError(f"structure must be 'single' or 'cascade', got {structure!r}")
    if feedforward_tau is None:
        Af, Bf, Cf, Df = np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.zeros((1, 1))
    else:
        tau_f = finite_scalar(feedforward_tau, "feedforward_tau", low=0.0, high=10.0, low_open=True)
        lag = finite_scalar(design_lag, "design_lag", low=0.0, high=10.0)
        ff = control.ss(-control.tf([lag, 1.0], [tau_f, 1.0]))
        Af, Bf, Cf, Df = (np.asarray(m, dtype=float) for m in (ff.A, ff.B, ff.C, ff.D))
    nk, nf = Ak.shape[0], Af.shape[0]
    # c = Cz xp + Dz inputs, inputs = [r, w, w_m, n_p, n_v]
    Cz = np.vstack([np.zeros((1, n_p)), Cp])
    Dz = np.zeros((3, 5))
    Dz[0, 0], Dz[1, 3], Dz[2, 4] = 1.0, 1.0, 1.0
    e_wm = np.zeros((1, 5))
    e_wm[0, 2] = 1.0
    e_w = np.zeros((1, 5))
    e_w[0, 1] = 1.0
    # u = F_cmd = Cu x + Du inputs, x = [xp, xk, xf]
    Cu = np.hstack([Dk @ Cz, Ck, Cf])
    Du = Dk @ Dz + Df @ e_wm
    b_F, b_w = Bp[:, :1], Bp[:, 1:]
    n = n_p + nk + nf
    A = np.zeros((n, n))
    A[:n_p, :n_p] = Ap
    A[:n_p] += b_F @ Cu
    A[n_p : n_p + nk, :n_p] = Bk @ Cz
    A[n_p : n_p + nk, n_p : n_p + nk] = Ak
    A[n_p + nk :, n_p + nk :] = Af
    B = np.vstack([b_F @ Du + b_w @ e_w, Bk @ Dz, Bf @ e_wm])
    C = np.vstack([np.hstack([Cp, np.zeros((2, nk + nf))]), Cu])
    D = np.vstack([np.zeros((2, 5)), Du])
    return control.ss(
        A,
        B,
        C,
        D,
        inputs=["r", "w", "w_m", "n_p", "n_v"],
        outputs=["p", "v", "u"],
        name=f"{structure} loop",
    )


def _bandwidth(T, omega):
    mag = np.abs(np.asarray(T(1j * omega), dtype=complex)).reshape(-1)
    dc = mag[0]
    below = np.nonzero(mag < dc / np.sqrt(2.0))[0]
    return float(omega[below[0]]) if below.size else float("inf")


def bandwidths(
    gains: CascadeGains,
    mass: float = VEHICLE["mass"],
    drag: float = VEHICLE["drag"],
    actuator_lag: float = VEHICLE["actuator_lag"],
) -> dict:
    """-3 dB bandwidths of the inner speed loop and the whole position loop.

    Parameters
    ----------
    gains : CascadeGains
    mass, drag, actuator_lag : float
        Vehicle parameters.

    Returns
    -------
    dict
        ``"inner"`` (rad/s, ``v / v_ref``), ``"outer"`` (rad/s, ``p / r``) and
        ``"ratio"`` = inner / outer (the bandwidth separation; 5-10 or more is
        comfortable).

    Examples
    --------
    >>> b = bandwidths(CascadeGains(20.0, 40.0, 2.0))
    >>> bool(b["ratio"] > 4)
    True
    """
    import control

    if not isinstance(gains, CascadeGains):
        raise ValueError("gains must be CascadeGains")
    vehicle_plant(mass, drag, actuator_lag)
    P_v = control.tf([1.0], [mass, drag])
    if actuator_lag > 0:
        P_v = P_v * control.tf([1.0], [actuator_lag, 1.0])
    T_in = control.feedback(_pi_tf(gains.kv, gains.kiv) * P_v, 1)
    T_out = control.feedback(gains.kp * T_in * control.tf([1.0], [1.0, 0.0]), 1)
    omega = np.logspace(-3, 4, 3000)
    inner, outer = _bandwidth(T_in, omega), _bandwidth(T_out, omega)
    return {"inner": inner, "outer": outer, "ratio": inner / outer}


def critical_outer_gain(
    kv: float,
    kiv: float,
    mass: float = VEHICLE["mass"],
    drag: float = VEHICLE["drag"],
    actuator_lag: float = VEHICLE["actuator_lag"],
    kp_max: float = 1e4,
) -> float:
    """Smallest outer gain ``kp`` at which the cascade loses stability.

    Found by bisection on the largest real part of the closed-loop poles (the
    loop is stable for small ``kp``). Without motor lag the cascade of a
    second-order vehicle may stay stable for every ``kp``: then ``inf``.

    Parameters
    ----------
    kv, kiv : float
        Inner PI gains.
    mass, drag, actuator_lag : float
        Vehicle parameters.
    kp_max : float
        Largest gain searched.

    Returns
    -------
    float
        The critical gain in 1/s, or ``inf`` if none below ``kp_max``.

    Examples
    --------
    >>> kc = critical_outer_gain(20.0, 40.0)
    >>> bool(10.0 < kc < 100.0)
    True
    """

    def unstable(kp):
        loop = vehicle_loop(
            "cascade",
            CascadeGains(kv, kiv, kp),
            mass=mass,
            drag=drag,
            actuator_lag=actuator_lag,
        )
        return bool(np.max(np.linalg.eigvals(loop.A).real) > 0)

    hi = finite_scalar(kp_max, "kp_max", low=0.0, low_open=True)
    if unstable(1e-6):
        raise ValueError("the cascade is unstable even for a tiny outer gain: check kv, kiv")
    if not unstable(hi):
        return float("inf")
    lo = 1e-6
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return float(hi)
