"""Discrete-time nonlinear plants for the optimal-control and MPC examples (notes section 2).

Both plants are explicit-Euler discretisations ``x[k+1] = x_k + dt * F(x_k, u_k)`` of a
mechanical system, built as discrete :class:`~nlctrl_helpers.core.systems.SymbolicSystem` objects:

* :func:`inverted_pendulum` - a pendulum near its upright position (2 states, 1 input);
* :func:`spring_chain` - ``N`` masses joined by stiffening (cubic) springs, pushed at the
  free end (``2N`` states, 1 input): the family used to time MPC as the state dimension grows.

Examples
--------
>>> pend = inverted_pendulum()
>>> pend.kind, pend.state_names, pend.n_inputs
('discrete', ('theta', 'omega'), 1)
>>> spring_chain(3).n_states
6
"""

from __future__ import annotations

import sympy as sp

from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

__all__ = ["inverted_pendulum", "spring_chain"]


def inverted_pendulum(dt: float = 0.1) -> SymbolicSystem:
    r"""Euler-discretised pendulum, angle measured from the upright position.

    Continuous model ``theta' = omega``, ``omega' = a sin(theta) - c omega + b u`` with
    ``a = g/l`` (gravity over length), viscous damping ``c`` and input gain
    ``b = 1/(m l^2)``; ``theta = 0`` is the (unstable) upright equilibrium. One Euler
    step of length ``dt`` gives

    .. math:: \theta_{k+1} = \theta_k + dt\,\omega_k,\qquad
              \omega_{k+1} = \omega_k + dt\,(a\sin\theta_k - c\,\omega_k + b\,u_k).

    Parameters
    ----------
    dt : float, optional
        Sampling period in seconds (default 0.1; allowed ``(0, 0.5]``).

    Returns
    -------
    SymbolicSystem
        Discrete system with states ``(theta, omega)`` [rad, rad/s], input ``u``
        [N m for m l^2 = 1 kg m^2] and parameters ``a``, ``c``, ``b``, ``dt``.

    Examples
    --------
    >>> pend = inverted_pendulum()
    >>> A, B = pend.linearize([0.0, 0.0])
    >>> A.round(3).tolist(), B.ravel().tolist()
    ([[1.0, 0.1], [1.0, 0.99]], [0.0, 0.1])
    """
    if not (0 < float(dt) <= 0.5):
        raise ValueError(f"dt must be in (0, 0.5] s, got {dt!r}")
    theta, omega, u = sp.symbols("theta omega u")
    a = Parameter("a", 10.0, 0.0, 30.0, 0.1, "gravity over length g/l", "1/s^2")
    c = Parameter("c", 0.1, 0.0, 2.0, 0.01, "viscous damping", "1/s")
    b = Parameter("b", 1.0, 0.1, 5.0, 0.05, "input gain 1/(m l^2)", "1/(kg m^2)")
    h = Parameter("dt", float(dt), 0.001, 0.5, 0.001, "sampling period", "s")
    A, C, Bg, H = a.symbol, c.symbol, b.symbol, h.symbol
    rhs = [theta + H * omega, omega + H * (A * sp.sin(theta) - C * omega + Bg * u)]
    return SymbolicSystem(
        [theta, omega],
        rhs,
        inputs=[u],
        params=[a, c, b, h],
        kind="discrete",
        name="inverted pendulum (Euler)",
    )


def spring_chain(n_masses: int, dt: float = 0.05) -> SymbolicSystem:
    r"""Chain of unit masses joined by stiffening springs, force on the last mass.

    Mass ``i`` sits at displacement ``p_i``; spring ``i`` joins mass ``i-1`` to mass
    ``i`` (mass 0 is the wall, ``p_0 = 0``) and pulls with ``k_s e + kappa e^3`` for an
    extension ``e = p_i - p_{i-1}``; every mass has damping ``d``. The input pushes the
    last mass. States are ordered ``(p_1..p_N, v_1..v_N)``; one Euler step of length
    ``dt`` gives ``p_{k+1} = p_k + dt v_k``, ``v_{k+1} = v_k + dt a(p_k, v_k, u_k)``.

    Parameters
    ----------
    n_masses : int
        Number of masses ``N >= 1`` (``2N`` states).
    dt : float, optional
        Sampling period in seconds (default 0.05; allowed ``(0, 0.5]``).

    Returns
    -------
    SymbolicSystem
        Discrete system with parameters ``k_s`` (linear stiffness), ``kappa`` (cubic
        stiffness), ``d`` (damping) and ``dt``.

    Examples
    --------
    >>> chain = spring_chain(2)
    >>> chain.state_names
    ('p1', 'p2', 'v1', 'v2')
    >>> chain.numeric_rhs()(0, [0.0, 0.0, 0.0, 0.0], u=[1.0]).tolist()
    [0.0, 0.0, 0.0, 0.05]
    """
    if isinstance(n_masses, bool) or not isinstance(n_masses, int) or n_masses < 1:
        raise ValueError(f"n_masses must be an integer >= 1, got {n_masses!r}")
    if not (0 < float(dt) <= 0.5):
        raise ValueError(f"dt must be in (0, 0.5] s, got {dt!r}")
    p = sp.symbols(f"p1:{n_masses + 1}")
    v = sp.symbols(f"v1:{n_masses + 1}")
    u = sp.Symbol("u")
    k = Parameter("k_s", 1.0, 0.0, 10.0, 0.1, "linear spring stiffness", "N/m")
    kappa = Parameter("kappa", 0.5, 0.0, 10.0, 0.1, "cubic spring stiffness", "N/m^3")
    d = Parameter("d", 0.1, 0.0, 2.0, 0.01, "damping", "N s/m")
    h = Parameter("dt", float(dt), 0.001, 0.5, 0.001, "sampling period", "s")
    K, KAP, D, H = k.symbol, kappa.symbol, d.symbol, h.symbol

    def spring(e):
        return K * e + KAP * e**3

    pos = (0,) + tuple(p)
    acc = []
    for i in range(1, n_masses + 1):
        force = -spring(pos[i] - pos[i - 1]) - D * v[i - 1]
        if i < n_masses:
            force += spring(pos[i + 1] - pos[i])
        else:
            force += u
        acc.append(force)
    rhs = [pi + H * vi for pi, vi in zip(p, v, strict=True)]
    rhs += [vi + H * ai for vi, ai in zip(v, acc, strict=True)]
    return SymbolicSystem(
        [*p, *v],
        rhs,
        inputs=[u],
        params=[k, kappa, d, h],
        kind="discrete",
        name=f"spring chain of {n_masses} masses (Euler)",
    )
