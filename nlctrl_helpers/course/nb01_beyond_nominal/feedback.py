"""Feedback-only disturbance rejection on the vehicle's speed loop, and its limits.

The speed loop is a PI controller ``C(s) = kp + ki / s`` acting on the measured
speed ``y = v + n`` (``n``: sensor bias and noise) of the vehicle of
:mod:`.disturbances`, with the wind force ``w`` entering the
dynamics. With ``L = C P`` the loop gain, ``S = 1 / (1 + L)`` and
``T = L / (1 + L)``::

    V = T R + S P_w W - T N.

So a loop rejects the wind only where ``|S(j omega)|`` is small, and it passes
sensor errors through with ``T``: at low frequency, where ``T ~ 1``, a sensor
bias goes straight into the speed. Bode's sensitivity integral says the area of
``ln |S|`` cannot be pushed below zero everywhere (:func:`bode_sensitivity_integral`).

python-control is imported inside the functions.

Examples
--------
>>> import numpy as np
>>> loop = speed_loop(kp=8.0, ki=4.0)
>>> t = np.linspace(0.0, 10.0, 1001)
>>> resp = simulate_loop(loop, t, r=np.ones_like(t))
>>> round(float(resp.v[-1]), 3)  # integral action: no steady-state error
1.0
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._lti import lsim
from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import (
    VEHICLE,
    sensor_noise,
    vehicle_plant,
    wind,
)

__all__ = [
    "LoopResponse",
    "bode_sensitivity_integral",
    "disturbance_cases",
    "pi_controller",
    "sensitivity_functions",
    "sensitivity_peak",
    "simulate_loop",
    "speed_loop",
    "speed_plant",
]


def pi_controller(kp: float, ki: float):
    """PI controller ``C(s) = kp + ki / s`` as a python-control transfer function.

    Parameters
    ----------
    kp : float
        Proportional gain, ``>= 0``.
    ki : float
        Integral gain, ``>= 0`` (``0`` gives a P controller).

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> C = pi_controller(2.0, 1.0)
    >>> complex(C(1j)).real, complex(C(1j)).imag
    (2.0, -1.0)
    """
    import control

    kp = finite_scalar(kp, "kp", low=0.0)
    ki = finite_scalar(ki, "ki", low=0.0)
    if ki == 0.0:
        return control.tf([kp], [1.0])
    return control.tf([kp, ki], [1.0, 0.0])


def speed_plant(
    mass: float = VEHICLE["mass"],
    drag: float = VEHICLE["drag"],
    actuator_lag: float = VEHICLE["actuator_lag"],
):
    """Transfer functions of the speed: from the force command and from the wind.

    Parameters
    ----------
    mass, drag, actuator_lag : float
        Vehicle parameters (see :func:`~.disturbances.vehicle_plant`).

    Returns
    -------
    P_u : control.TransferFunction
        ``V / F_cmd = 1 / ((m s + c)(tau_a s + 1))``.
    P_w : control.TransferFunction
        ``V / W = 1 / (m s + c)``.

    Examples
    --------
    >>> P_u, P_w = speed_plant(mass=2.0, drag=0.5, actuator_lag=0.0)
    >>> float(P_u(0).real), float(P_w(0).real)
    (2.0, 2.0)
    """
    import control

    vehicle_plant(mass, drag, actuator_lag)  # validates the parameters
    P_w = control.tf([1.0], [mass, drag])
    P_u = P_w * control.tf([1.0], [actuator_lag, 1.0]) if actuator_lag > 0 else P_w
    return P_u, P_w


def speed_loop(
    kp: float,
    ki: float,
    mass: float = VEHICLE["mass"],
    drag: float = VEHICLE["drag"],
    actuator_lag: float = VEHICLE["actuator_lag"],
):
    """Close the speed loop: inputs ``r, w, n``; outputs ``v, y, u``.

    Parameters
    ----------
    kp, ki : float
        PI gains (see :func:`pi_controller`).
    mass, drag, actuator_lag : float
        Parameters of the *true* vehicle (a model error is a loop whose gains
        were designed for other values).

    Returns
    -------
    control.StateSpace
        Inputs ``r`` (speed reference, m/s), ``w`` (wind force, N), ``n``
        (sensor error, m/s); outputs ``v`` (true speed), ``y = v + n``
        (measured speed) and ``u`` (force command, N).

    Examples
    --------
    >>> loop = speed_loop(8.0, 4.0)
    >>> loop.input_labels, loop.output_labels
    (['r', 'w', 'n'], ['v', 'y', 'u'])
    >>> bool(np.all(np.linalg.eigvals(loop.A).real < 0))
    True
    """
    import control

    full = vehicle_plant(mass, drag, actuator_lag)
    plant = control.ss(  # drop the position: the speed loop does not use it
        full.A[1:, 1:],
        full.B[1:],
        full.C[1:, 1:],
        full.D[1:],
        inputs=["F_cmd", "w"],
        outputs=["v"],
        name="vehicle",
    )
    C = control.tf2ss(pi_controller(kp, ki), inputs="e", outputs="F_cmd", name="C")
    sensor = control.summing_junction(inputs=["v", "n"], output="y", name="sensor")
    error = control.summing_junction(inputs=["r", "-y"], output="e", name="error")
    return control.interconnect(
        [plant, C, sensor, error],
        inplist=["r", "w", "n"],
        inputs=["r", "w", "n"],
        outlist=["v", "y", "F_cmd"],
        outputs=["v", "y", "u"],
        name="speed_loop",
    )


@dataclass(frozen=True)
class LoopResponse:
    """Signals of one closed-loop run.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Time in s.
    v : numpy.ndarray
        True speed in m/s.
    y : numpy.ndarray
        Measured speed in m/s.
    u : numpy.ndarray
        Force command in N.
    r : numpy.ndarray
        Reference in m/s.
    label : str
        Name of the case.

    Examples
    --------
    >>> z = np.zeros(3)
    >>> LoopResponse(np.arange(3.0), z, z, z, z, "still").label
    'still'
    """

    t: np.ndarray
    v: np.ndarray
    y: np.ndarray
    u: np.ndarray
    r: np.ndarray
    label: str = ""

    @property
    def error(self) -> np.ndarray:
        """True tracking error ``r - v``."""
        return self.r - self.v


def _signal(value, t, name):
    if value is None:
        return np.zeros_like(t)
    arr = finite_array(value, name, ndim=(0, 1))
    return np.full_like(t, float(arr)) if arr.ndim == 0 else finite_array(arr, name, shape=t.shape)


def simulate_loop(loop, t, r=None, w=None, n=None, label: str = "") -> LoopResponse:
    """Simulate a :func:`speed_loop` from rest for given reference, wind and sensor error.

    Parameters
    ----------
    loop : control.StateSpace
        A loop from :func:`speed_loop`.
    t : array_like, shape (N,)
        Increasing, evenly spaced time grid.
    r, w, n : float or array_like, shape (N,), optional
        Reference, wind force and sensor error (default zero).
    label : str, optional
        Name stored in the result.

    Returns
    -------
    LoopResponse

    Examples
    --------
    >>> t = np.linspace(0.0, 20.0, 2001)
    >>> biased = simulate_loop(speed_loop(8.0, 4.0), t, r=1.0, n=0.2)
    >>> round(float(biased.v[-1]), 3), round(float(biased.y[-1]), 3)
    (0.8, 1.0)
    """
    t = finite_array(t, "t", ndim=1)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a strictly increasing time grid with at least 2 points")
    U = np.vstack([_signal(r, t, "r"), _signal(w, t, "w"), _signal(n, t, "n")])
    out = lsim(loop, t, U)
    return LoopResponse(t, out[0], out[1], out[2], U[0], label)


def disturbance_cases(
    t,
    *,
    kp: float = 8.0,
    ki: float = 4.0,
    reference: float = 1.0,
    bias: float = 0.2,
    noise_std: float = 0.05,
    wind_amplitude: float = 1.0,
    wind_frequency: float = 1.0,
    mass_factor: float = 2.5,
    seed: int = 0,
) -> dict[str, LoopResponse]:
    """Run the same PI speed loop under each kind of disturbance of notes section 1.1.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing, evenly spaced time grid in s.
    kp, ki : float
        PI gains, designed for the nominal vehicle.
    reference : float
        Speed step in m/s applied at ``t = 0``.
    bias : float
        Constant sensor bias in m/s.
    noise_std : float
        Standard deviation of white sensor noise in m/s.
    wind_amplitude, wind_frequency : float
        Wind force: a mean of ``wind_amplitude`` N plus turbulence of the same
        size around ``wind_frequency`` rad/s (see :func:`~.disturbances.wind`).
    mass_factor : float
        True mass / design mass for the model-error case, in ``(0, 20]``.
    seed : int
        Seed of the noise and of the wind phases.

    Returns
    -------
    dict of str to LoopResponse
        Keys ``"nominal"``, ``"sensor bias"``, ``"sensor noise"``, ``"wind"``,
        ``"model error"``.

    Examples
    --------
    >>> t = np.linspace(0.0, 15.0, 1501)
    >>> cases = disturbance_cases(t)
    >>> list(cases)
    ['nominal', 'sensor bias', 'sensor noise', 'wind', 'model error']
    >>> round(float(cases["sensor bias"].error[-1]), 2)  # the bias is not rejected
    0.2
    """
    factor = finite_scalar(mass_factor, "mass_factor", low=0.0, high=20.0, low_open=True)
    nominal = speed_loop(kp, ki)
    wrong = speed_loop(kp, ki, mass=VEHICLE["mass"] * factor)
    gusts = wind(t, wind_amplitude, wind_amplitude, wind_frequency, seed=seed)
    noise = sensor_noise(t, noise_std, seed=seed)
    r = float(reference)
    return {
        "nominal": simulate_loop(nominal, t, r=r, label="nominal"),
        "sensor bias": simulate_loop(nominal, t, r=r, n=bias, label="sensor bias"),
        "sensor noise": simulate_loop(nominal, t, r=r, n=noise, label="sensor noise"),
        "wind": simulate_loop(nominal, t, r=r, w=gusts, label="wind"),
        "model error": simulate_loop(wrong, t, r=r, label=f"model error (mass x{factor:g})"),
    }


def sensitivity_functions(P, C):
    """Loop gain, sensitivity and complementary sensitivity of a one-loop design.

    Parameters
    ----------
    P, C : control.TransferFunction
        Plant (from the control input to the measured output) and controller.

    Returns
    -------
    L, S, T : control.TransferFunction
        ``L = C P``, ``S = 1 / (1 + L)``, ``T = L / (1 + L)``; ``S + T = 1``.

    Examples
    --------
    >>> P_u, _ = speed_plant()
    >>> L, S, T = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    >>> abs(complex(S(2j) + T(2j)) - 1) < 1e-12
    True
    """
    import control

    L = control.series(C, P)
    S = control.feedback(control.tf([1.0], [1.0]), L)
    T = control.feedback(L, control.tf([1.0], [1.0]))
    return L, S, T


def _gain(S, omega):
    return np.abs(np.asarray(S(1j * np.asarray(omega, float)), dtype=complex)).reshape(-1)


def sensitivity_peak(S, omega_min: float = 1e-3, omega_max: float = 1e3, n: int = 4000):
    """Largest ``|S(j omega)|`` on a log grid, and where it occurs.

    Parameters
    ----------
    S : control.TransferFunction
        A sensitivity function.
    omega_min, omega_max : float
        Frequency range in rad/s, ``0 < omega_min < omega_max``.
    n : int
        Number of grid points, ``>= 10``.

    Returns
    -------
    peak : float
        ``M_s = max |S(j omega)|`` (1/M_s is the distance of the Nyquist curve to -1).
    omega : float
        Frequency of the peak in rad/s.

    Examples
    --------
    >>> P_u, _ = speed_plant()
    >>> _, S, _ = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    >>> ms, w = sensitivity_peak(S)
    >>> bool(ms > 1.0)  # feedback amplifies disturbances somewhere
    True
    """
    lo = finite_scalar(omega_min, "omega_min", low=0.0, low_open=True)
    hi = finite_scalar(omega_max, "omega_max", low=lo, low_open=True)
    if not (isinstance(n, int) and n >= 10):
        raise ValueError(f"n must be an integer >= 10, got {n!r}")
    omega = np.logspace(np.log10(lo), np.log10(hi), n)
    mag = _gain(S, omega)
    i = int(np.argmax(mag))
    return float(mag[i]), float(omega[i])


def bode_sensitivity_integral(S) -> float:
    r"""Bode's sensitivity integral :math:`\int_0^\infty \ln|S(j\omega)|\,d\omega`.

    For a loop gain without right-half-plane poles it is ``0`` if ``L`` has
    relative degree at least 2, and ``-pi/2 * lim_{s->inf} s L(s)`` if it has
    relative degree 1: attenuation at some frequencies is paid for by
    amplification at others (the "waterbed").

    Parameters
    ----------
    S : control.TransferFunction
        A stable sensitivity function.

    Returns
    -------
    float
        The integral, computed by adaptive quadrature.

    Examples
    --------
    >>> P_u, _ = speed_plant()
    >>> _, S, _ = sensitivity_functions(P_u, pi_controller(8.0, 4.0))
    >>> abs(bode_sensitivity_integral(S)) < 1e-5
    True
    """
    # Gauss-Legendre on segments of log(omega): the integrand is smooth in
    # log(omega) and decays like omega**-2 (relative degree >= 2) or omega**-1.
    poles = np.abs(np.asarray(S.poles()))
    scale = float(np.max(poles[poles > 0])) if np.any(poles > 0) else 1.0
    nodes, weights = np.polynomial.legendre.leggauss(20)
    edges = np.linspace(np.log(scale * 1e-9), np.log(scale * 1e7), 321)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    u = (mid[:, None] + half[:, None] * nodes[None, :]).ravel()
    w = (half[:, None] * weights[None, :]).ravel()
    omega = np.exp(u)
    return float(np.sum(w * omega * np.log(_gain(S, omega))))
