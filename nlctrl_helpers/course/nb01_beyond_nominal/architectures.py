"""Every disturbance-rejection architecture of notes 1.2 on the same vehicle and wind.

:func:`compare_architectures` regulates the vehicle's position to zero under one
wind scenario (:func:`wind_scenario`: a gust plus turbulence, noisy sensors, a
noisy wind measurement) with five designs:

1. feedforward only (measured wind, no feedback trim);
2. feedback only: the single-loop PID;
3. feedforward with the PID as feedback trim;
4. cascade (PI speed loop inside a P position loop);
5. cascade with the same feedforward.

The two feedback designs have the same reference-step speed (90 % rise time
about 1.1 s), so the comparison is at equal tracking performance.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0.0, 12.0, 1201)
>>> runs = compare_architectures(t, wind_scenario(t))
>>> list(runs)[:2]
['feedforward only', 'feedback only (PID)']
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nlctrl_helpers.core._lti import lsim
from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.course.nb01_beyond_nominal.cascade import (
    CascadeGains,
    pid_for_bandwidth,
    vehicle_loop,
)
from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import (
    VEHICLE,
    gust,
    sensor_noise,
    vehicle_plant,
    wind,
)
from nlctrl_helpers.course.nb01_beyond_nominal.performance import Performance, measure

__all__ = [
    "DEFAULT_CASCADE",
    "DEFAULT_PID",
    "ArchitectureRun",
    "WindScenario",
    "compare_architectures",
    "wind_scenario",
]

#: The notebook's cascade design (inner PI on speed, outer P on position).
DEFAULT_CASCADE = CascadeGains(kv=50.0, kiv=100.0, kp=2.0)
#: The single-loop PID with the same reference-step speed (poles at -5).
DEFAULT_PID = pid_for_bandwidth(5.0)


@dataclass(frozen=True)
class WindScenario:
    """Disturbance and sensor signals shared by all architectures.

    Attributes
    ----------
    t : numpy.ndarray
        Time in s.
    w : numpy.ndarray
        True wind force in N.
    w_measured : numpy.ndarray
        Measured wind force (what a feedforward sees) in N.
    position_noise : numpy.ndarray
        Position sensor error in m.
    velocity_noise : numpy.ndarray
        Speed sensor error in m/s.

    Examples
    --------
    >>> z = np.zeros(3)
    >>> WindScenario(np.arange(3.0), z, z, z, z).w.shape
    (3,)
    """

    t: np.ndarray
    w: np.ndarray
    w_measured: np.ndarray
    position_noise: np.ndarray
    velocity_noise: np.ndarray


def wind_scenario(
    t,
    amplitude: float = 2.0,
    frequency: float = 1.0,
    wind_noise: float = 0.1,
    position_noise: float = 0.002,
    velocity_noise: float = 0.01,
    seed: int = 0,
) -> WindScenario:
    """Build the shared scenario: a gust of ``amplitude`` N at t = 2 s, plus turbulence.

    Parameters
    ----------
    t : array_like, shape (N,)
        Evenly spaced time grid in s.
    amplitude : float
        Gust peak in N, ``>= 0``.
    frequency : float
        Typical turbulence frequency in rad/s, ``> 0``.
    wind_noise : float
        Standard deviation of the wind-measurement noise in N.
    position_noise, velocity_noise : float
        Standard deviations of the sensor noises (m, m/s).
    seed : int
        Seed of all random parts.

    Returns
    -------
    WindScenario

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> sc = wind_scenario(t, amplitude=2.0)
    >>> bool(np.max(np.abs(sc.w)) <= 3.0)
    True
    """
    t = finite_array(t, "t", ndim=1)
    a = finite_scalar(amplitude, "amplitude", low=0.0)
    w = gust(t, a, start=2.0, duration=2.0) + wind(t, 0.0, 0.5 * a, frequency, seed=seed)
    return WindScenario(
        t=t,
        w=w,
        w_measured=w + sensor_noise(t, wind_noise, seed=seed + 1),
        position_noise=sensor_noise(t, position_noise, seed=seed + 2),
        velocity_noise=sensor_noise(t, velocity_noise, seed=seed + 3),
    )


@dataclass(frozen=True)
class ArchitectureRun:
    """Position and force of one architecture.

    Attributes
    ----------
    name : str
    t : numpy.ndarray
        Time in s.
    p : numpy.ndarray
        Position in m (the error, since the reference is 0).
    u : numpy.ndarray
        Force command in N.

    Examples
    --------
    >>> z = np.zeros(2)
    >>> ArchitectureRun("x", np.arange(2.0), z, z).performance().peak_error
    0.0
    """

    name: str
    t: np.ndarray
    p: np.ndarray
    u: np.ndarray

    def performance(self) -> Performance:
        """Peak error, IAE and effort of this run (reference 0: error = -p)."""
        return measure(self.t, -self.p, self.u, self.name)


def compare_architectures(
    t,
    scenario: WindScenario,
    *,
    pid=DEFAULT_PID,
    cascade: CascadeGains = DEFAULT_CASCADE,
    feedforward_tau: float = 0.02,
    mass: float = VEHICLE["mass"],
    actuator_lag: float = VEHICLE["actuator_lag"],
) -> dict[str, ArchitectureRun]:
    """Run the five architectures from rest on the same scenario.

    Parameters
    ----------
    t : array_like, shape (N,)
        Evenly spaced time grid (the scenario's).
    scenario : WindScenario
        From :func:`wind_scenario`.
    pid : PIDGains
        Single-loop design.
    cascade : CascadeGains
        Cascade design.
    feedforward_tau : float
        Filter time constant of the feedforward's inverse lag, s.
    mass, actuator_lag : float
        The *true* vehicle (the designs assume the nominal one).

    Returns
    -------
    dict of str to ArchitectureRun

    Examples
    --------
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> runs = compare_architectures(t, wind_scenario(t))
    >>> peaks = {k: r.performance().peak_error for k, r in runs.items()}
    >>> bool(peaks["cascade + feedforward"] < peaks["cascade"])
    True
    """
    import control

    t = finite_array(t, "t", ndim=1)
    if scenario.w.shape != t.shape:
        raise ValueError("scenario must be built on the same time grid t")
    z = np.zeros_like(t)
    U = np.vstack(
        [z, scenario.w, scenario.w_measured, scenario.position_noise, scenario.velocity_noise]
    )
    kw = {"mass": mass, "actuator_lag": actuator_lag}
    runs = {}
    # 1. feedforward only: the vehicle driven by u_ff = -Q w_m alone
    lag = VEHICLE["actuator_lag"]
    Q = control.tf(
        [lag, 1.0], [finite_scalar(feedforward_tau, "feedforward_tau", low=0.0, low_open=True), 1.0]
    )
    u_ff = -lsim(Q, t, scenario.w_measured)[0]
    plant = vehicle_plant(mass, VEHICLE["drag"], actuator_lag)
    p = lsim(plant, t, np.vstack([u_ff, scenario.w]))[0]
    runs["feedforward only"] = ArchitectureRun("feedforward only", t, p, u_ff)
    designs = {
        "feedback only (PID)": ("single", pid, None),
        "feedforward + PID trim": ("single", pid, feedforward_tau),
        "cascade": ("cascade", cascade, None),
        "cascade + feedforward": ("cascade", cascade, feedforward_tau),
    }
    for name, (structure, gains, tau) in designs.items():
        loop = vehicle_loop(structure, gains, feedforward_tau=tau, **kw)
        out = lsim(loop, t, U)
        runs[name] = ArchitectureRun(name, t, out[0], out[2])
    return runs
