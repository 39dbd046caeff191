"""The small vehicle plant of notebook 01 and the disturbance signals it meets.

One plant serves the whole notebook: a vehicle of mass ``m`` moving along a line
with linear drag ``c``, pushed by a force ``F`` that its motor delivers with a
first-order lag ``tau_a``, and by an external force ``w`` (wind)::

    p' = v,    m v' = -c v + F + w,    tau_a F' = F_cmd - F.

The signals are the three kinds of disturbance of notes section 1.1: sensor
errors (:func:`sensor_noise`, a constant bias), forces entering the dynamics
(:func:`gust`, :func:`wind`, :func:`sinusoid`); a model error is a plant built
with other parameters than the design assumed.

All signals are deterministic functions of the time grid (random ones take a
``seed``), so notebooks rerun identically.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 4.0, 401)
>>> w = gust(t, amplitude=2.0, start=1.0, duration=2.0)
>>> float(w.max()), float(w[0]), float(w[-1])
(2.0, 0.0, 0.0)
"""

from __future__ import annotations

import numpy as np

from nlctrl_helpers.core._validate import finite_array, finite_scalar

__all__ = [
    "VEHICLE",
    "gust",
    "sensor_noise",
    "sinusoid",
    "vehicle_plant",
    "wind",
]

#: Nominal vehicle parameters: mass [kg], drag [N s/m], actuator lag [s].
VEHICLE = {"mass": 2.0, "drag": 0.5, "actuator_lag": 0.05}


def _time(t) -> np.ndarray:
    t = finite_array(t, "t", ndim=1)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a strictly increasing time grid with at least 2 points")
    return t


def vehicle_plant(mass: float = 2.0, drag: float = 0.5, actuator_lag: float = 0.05):
    """State-space model of the vehicle, inputs ``F_cmd, w``, outputs ``p, v``.

    Parameters
    ----------
    mass : float
        Mass ``m`` in kg, in ``(0, 1000]``.
    drag : float
        Linear drag coefficient ``c`` in N s/m, in ``[0, 1000]``.
    actuator_lag : float
        Motor time constant ``tau_a`` in s, in ``[0, 10]``; ``0`` means the
        commanded force acts at once (then the state is ``p, v`` only).

    Returns
    -------
    control.StateSpace
        States ``p, v[, F]``; named inputs ``F_cmd`` (commanded force, N) and
        ``w`` (external force, N); named outputs ``p`` (m) and ``v`` (m/s).

    Examples
    --------
    >>> plant = vehicle_plant()
    >>> plant.input_labels, plant.output_labels
    (['F_cmd', 'w'], ['p', 'v'])
    >>> plant.nstates
    3
    """
    import control

    m = finite_scalar(mass, "mass", low=0.0, high=1000.0, low_open=True)
    c = finite_scalar(drag, "drag", low=0.0, high=1000.0)
    tau = finite_scalar(actuator_lag, "actuator_lag", low=0.0, high=10.0)
    if tau == 0.0:
        A = [[0.0, 1.0], [0.0, -c / m]]
        B = [[0.0, 0.0], [1.0 / m, 1.0 / m]]
        C = np.eye(2)
        states = ["p", "v"]
    else:
        A = [[0.0, 1.0, 0.0], [0.0, -c / m, 1.0 / m], [0.0, 0.0, -1.0 / tau]]
        B = [[0.0, 0.0], [0.0, 1.0 / m], [1.0 / tau, 0.0]]
        C = np.eye(3)[:2]
        states = ["p", "v", "F"]
    return control.ss(
        A,
        B,
        C,
        np.zeros((2, 2)),
        inputs=["F_cmd", "w"],
        outputs=["p", "v"],
        states=states,
        name="vehicle",
    )


def sinusoid(t, amplitude: float = 1.0, frequency: float = 1.0, phase: float = 0.0) -> np.ndarray:
    """Return the sinusoidal disturbance ``amplitude * sin(frequency * t + phase)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing time grid in s.
    amplitude : float
        Amplitude, any finite number.
    frequency : float
        Angular frequency in rad/s, ``>= 0``.
    phase : float
        Phase in rad.

    Returns
    -------
    numpy.ndarray, shape (N,)

    Examples
    --------
    >>> sinusoid([0.0, np.pi / 2], amplitude=3.0).round(12).tolist()
    [0.0, 3.0]
    """
    t = _time(t)
    a = finite_scalar(amplitude, "amplitude")
    w = finite_scalar(frequency, "frequency", low=0.0)
    ph = finite_scalar(phase, "phase")
    return a * np.sin(w * t + ph)


def gust(t, amplitude: float = 1.0, start: float = 1.0, duration: float = 2.0) -> np.ndarray:
    """Return a "1 - cosine" gust: zero, a smooth bump of height ``amplitude``, zero.

    ``w(t) = amplitude * (1 - cos(2 pi (t - start) / duration)) / 2`` for
    ``start <= t <= start + duration``, zero elsewhere (the standard discrete
    gust shape of flight dynamics; it and its slope are continuous).

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing time grid in s.
    amplitude : float
        Peak value (e.g. force in N).
    start : float
        Onset time in s.
    duration : float
        Length of the gust in s, ``> 0``.

    Returns
    -------
    numpy.ndarray, shape (N,)

    Examples
    --------
    >>> gust([0.0, 2.0, 3.0], amplitude=1.0, start=1.0, duration=2.0).round(12).tolist()
    [0.0, 1.0, 0.0]
    """
    t = _time(t)
    a = finite_scalar(amplitude, "amplitude")
    t0 = finite_scalar(start, "start")
    d = finite_scalar(duration, "duration", low=0.0, low_open=True)
    inside = (t >= t0) & (t <= t0 + d)
    return np.where(inside, a * 0.5 * (1.0 - np.cos(2.0 * np.pi * (t - t0) / d)), 0.0)


def wind(
    t,
    mean: float = 0.0,
    amplitude: float = 1.0,
    frequency: float = 1.0,
    seed: int = 0,
    n_components: int = 12,
) -> np.ndarray:
    """Wind-like force: a mean plus smooth turbulence around a typical frequency.

    The turbulence is a sum of ``n_components`` sinusoids with angular
    frequencies spread log-uniformly over ``[frequency / 4, 4 frequency]``,
    amplitudes falling off like ``1 / (1 + (omega / frequency)^2)`` and random
    phases (seeded). The amplitudes are scaled to sum to ``amplitude``, so
    ``|w - mean| <= amplitude`` always. The signal does not depend on the time
    step of the grid (unlike filtered white noise), so refining ``t`` samples
    the same wind.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing time grid in s.
    mean : float
        Mean value (e.g. a steady headwind force in N).
    amplitude : float
        Bound on the turbulent part, ``>= 0``.
    frequency : float
        Typical angular frequency of the turbulence in rad/s, ``> 0``.
    seed : int
        Seed of the random phases.
    n_components : int
        Number of sinusoids, 1 to 200.

    Returns
    -------
    numpy.ndarray, shape (N,)

    Examples
    --------
    >>> t = np.linspace(0.0, 50.0, 5001)
    >>> w = wind(t, mean=1.0, amplitude=0.5, frequency=2.0, seed=3)
    >>> bool(np.all(np.abs(w - 1.0) <= 0.5)), bool(np.allclose(w, wind(t, 1.0, 0.5, 2.0, 3)))
    (True, True)
    """
    t = _time(t)
    mu = finite_scalar(mean, "mean")
    a = finite_scalar(amplitude, "amplitude", low=0.0)
    w0 = finite_scalar(frequency, "frequency", low=0.0, low_open=True)
    if not (isinstance(n_components, int | np.integer) and 1 <= n_components <= 200):
        raise ValueError(f"n_components must be an integer in [1, 200], got {n_components!r}")
    if not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    rng = np.random.default_rng(int(seed))
    omegas = w0 * np.logspace(np.log10(0.25), np.log10(4.0), n_components)
    weights = 1.0 / (1.0 + (omegas / w0) ** 2)
    weights *= a / weights.sum()
    phases = rng.uniform(0.0, 2.0 * np.pi, n_components)
    return mu + np.sin(np.outer(t, omegas) + phases) @ weights


def sensor_noise(t, std: float = 0.1, seed: int = 0) -> np.ndarray:
    """Gaussian white measurement noise, one independent sample per time point.

    Parameters
    ----------
    t : array_like, shape (N,)
        Increasing time grid (only its length is used).
    std : float
        Standard deviation, ``>= 0``.
    seed : int
        Seed of the generator (``numpy.random.default_rng``).

    Returns
    -------
    numpy.ndarray, shape (N,)

    Examples
    --------
    >>> n = sensor_noise(np.linspace(0, 1, 20001), std=0.2, seed=1)
    >>> bool(abs(n.std() - 0.2) < 0.01), bool(abs(n.mean()) < 0.01)
    (True, True)
    """
    t = _time(t)
    s = finite_scalar(std, "std", low=0.0)
    if not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    return s * np.random.default_rng(int(seed)).standard_normal(t.size)
