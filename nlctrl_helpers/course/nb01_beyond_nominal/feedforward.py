"""Feedforward with feedback trim (notes section 1.2.2), transfer-function form.

The plant output is ``X = P U + D`` with a measured disturbance ``D``. The
feedforward "inverts" the plant, ``P U_ff = -D``; the feedback trim
``U_fb = -C X`` handles what the inversion misses. With both,

    X = S (P U_ff + D),    S = 1 / (1 + P C),

so the trim multiplies the feedforward *residual* ``P U_ff + D`` by the
sensitivity. The inversion is exact only for a perfectly known plant and a
smooth, noise-free ``D``; :func:`approximate_inverse` gives the usual
realisable substitute when ``P`` is strictly proper or has right-half-plane
zeros. The state-space form (reference tracking) is in
:mod:`.tracking`.

python-control is imported inside the functions.

Examples
--------
>>> import control
>>> P = control.tf([1.0], [1.0, 1.0])            # 1 / (s + 1)
>>> Q = approximate_inverse(P, tau=0.01)          # (s + 1) / (0.01 s + 1)
>>> abs(complex(P(2j) * Q(2j)) - 1) < 0.03
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lti import lsim
from nlctrl_helpers.core._validate import finite_array, finite_scalar

__all__ = [
    "EXAMPLE_PLANTS",
    "FeedforwardResponse",
    "approximate_inverse",
    "example_plant",
    "exact_feedforward_signal",
    "feedforward_response",
    "inverse_obstacles",
]

#: The three plants of the notebook: numerator and denominator coefficients.
EXAMPLE_PLANTS = {
    "first order": ([1.0], [1.0, 1.0]),
    "second order": ([1.0], [0.5, 1.5, 1.0]),
    "RHP zero": ([-0.5, 1.0], [0.5, 1.5, 1.0]),
}


def example_plant(kind: str = "first order", gain_error: float = 0.0):
    """One of the notebook's plants, optionally with a relative gain error.

    ``"first order"`` is ``1 / (s + 1)``; ``"second order"`` is
    ``1 / ((s + 1)(0.5 s + 1))`` (relative degree 2); ``"RHP zero"`` is
    ``(1 - s / 2) / ((s + 1)(0.5 s + 1))`` (a right-half-plane zero at ``s = 2``).

    Parameters
    ----------
    kind : {"first order", "second order", "RHP zero"}
        Which plant.
    gain_error : float
        Relative error ``eps`` in ``[-0.9, 10]``: the result is ``(1 + eps) P``
        (use it as the *true* plant when the design used ``eps = 0``).

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> float(example_plant("RHP zero").zeros()[0].real)
    2.0
    >>> float(example_plant("first order", gain_error=0.2)(0).real)
    1.2
    """
    import control

    if kind not in EXAMPLE_PLANTS:
        raise ValueError(f"kind must be one of {list(EXAMPLE_PLANTS)}, got {kind!r}")
    eps = finite_scalar(gain_error, "gain_error", low=-0.9, high=10.0)
    num, den = EXAMPLE_PLANTS[kind]
    return control.tf([(1.0 + eps) * c for c in num], den)


def _coeffs(P):
    num = np.trim_zeros(np.atleast_1d(np.squeeze(P.num[0][0])).astype(float), "f")
    den = np.trim_zeros(np.atleast_1d(np.squeeze(P.den[0][0])).astype(float), "f")
    return num, den


def inverse_obstacles(P) -> dict:
    """Report what prevents the exact inverse ``1 / P``: relative degree, unstable zeros.

    Parameters
    ----------
    P : control.TransferFunction
        A SISO plant with a non-zero numerator.

    Returns
    -------
    dict
        ``"relative_degree"`` (``1 / P`` is improper if ``> 0``: it would need
        derivatives of the disturbance), ``"rhp_zeros"`` (zeros with
        ``Re >= 0``: they become unstable poles of ``1 / P``) and
        ``"exact"`` (``True`` when neither obstacle is present).

    Examples
    --------
    >>> info = inverse_obstacles(example_plant("RHP zero"))
    >>> info["relative_degree"], [complex(z) for z in info["rhp_zeros"]], info["exact"]
    (1, [(2+0j)], False)
    """
    num, den = _coeffs(P)
    if num.size == 0 or not np.any(num):
        raise ValueError("P must have a non-zero numerator")
    zeros = np.roots(num) if num.size > 1 else np.array([])
    rhp = [complex(z) for z in zeros if z.real >= 0]
    rel = int(den.size - num.size)
    return {"relative_degree": rel, "rhp_zeros": rhp, "exact": rel == 0 and not rhp}


def approximate_inverse(P, tau: float = 0.05):
    """Return a proper, stable approximation ``Q`` of ``1 / P`` (feedforward ``-Q D``).

    Two standard fixes are applied: each right-half-plane zero ``z`` of ``P``
    is mirrored to ``-conj(z)`` (this keeps ``|P(j omega)|`` and the DC gain,
    so ``Q P`` becomes an all-pass instead of 1), and the relative degree
    ``r`` is made up by a low-pass ``1 / (tau s + 1)^r``. For a minimum-phase
    plant ``Q -> 1 / P`` as ``tau -> 0``.

    Parameters
    ----------
    P : control.TransferFunction
        A SISO plant, stable or not, with no zero on the imaginary axis.
    tau : float
        Filter time constant in s, in ``(0, 100]``; unused when ``P`` is
        biproper and minimum-phase (then ``Q = 1 / P`` exactly).

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> Q = approximate_inverse(example_plant("RHP zero"), tau=0.1)
    >>> bool(np.all(Q.poles().real < 0)), round(float(Q(0).real), 6)
    (True, 1.0)
    """
    import control

    tau = finite_scalar(tau, "tau", low=0.0, high=100.0, low_open=True)
    info = inverse_obstacles(P)
    num, den = _coeffs(P)
    if any(abs(z.real) < 1e-12 for z in info["rhp_zeros"]):
        raise ValueError("P has a zero on the imaginary axis: 1/P has an undamped pole")
    zeros = np.roots(num) if num.size > 1 else np.array([])
    mirrored = np.array([complex(-z.real, z.imag) if z.real > 0 else z for z in zeros])
    # keep the DC gain: lead * prod(-z) unchanged
    lead = num[0] * np.prod(-zeros) / np.prod(-mirrored) if zeros.size else num[0]
    new_num = np.real_if_close(lead * np.poly(mirrored)) if zeros.size else np.array([lead])
    filt = np.array([1.0])
    for _ in range(info["relative_degree"]):
        filt = np.polymul(filt, [tau, 1.0])
    return control.tf(den, np.polymul(np.real(new_num), filt))


def exact_feedforward_signal(den, gain: float, d, t_symbol):
    """Exact feedforward for an all-pole plant ``P = gain / den(s)`` (sympy).

    ``P U_ff = -D`` with ``P = gain / den(s)`` means ``den(d/dt) d = -gain u_ff``,
    so ``u_ff = -den(d/dt)[d] / gain``: it needs as many derivatives of the
    disturbance as the relative degree (the "invert" step of the notes, in the
    time domain). Starting from rest it cancels ``d`` exactly if ``d`` and its
    first ``r - 1`` derivatives vanish at ``t = 0``.

    Parameters
    ----------
    den : sequence of numbers
        Denominator coefficients, highest power first.
    gain : float
        Numerator constant (non-zero).
    d : sympy expression
        The disturbance as a function of ``t_symbol``.
    t_symbol : sympy.Symbol
        The time symbol.

    Returns
    -------
    sympy expression
        ``u_ff(t)``.

    Examples
    --------
    >>> t = sp.Symbol("t", real=True)
    >>> exact_feedforward_signal([1, 1], 1, sp.sin(t), t)
    -sin(t) - cos(t)
    """
    g = sp.nsimplify(gain) if isinstance(gain, int | float) else sp.sympify(gain)
    if g == 0:
        raise ValueError("gain must be non-zero")
    coeffs = [sp.nsimplify(c) if isinstance(c, int | float) else sp.sympify(c) for c in den]
    if not coeffs:
        raise ValueError("den must have at least one coefficient")
    order = len(coeffs) - 1
    expr = sum(c * sp.diff(d, t_symbol, order - i) for i, c in enumerate(coeffs))
    return sp.expand(-expr / g)


@dataclass(frozen=True)
class FeedforwardResponse:
    """Output of the same plant under four control choices.

    Attributes
    ----------
    t : numpy.ndarray
        Time in s.
    d : numpy.ndarray
        True disturbance (the output with no control at all).
    d_measured : numpy.ndarray
        What the feedforward sees.
    u_ff : numpy.ndarray
        Feedforward input.
    x_ff : numpy.ndarray
        Output with feedforward only: the residual ``P u_ff + d``.
    x_fb : numpy.ndarray
        Output with feedback only: ``S d``.
    x_ff_fb : numpy.ndarray
        Output with feedforward and feedback trim: ``S (P u_ff + d)``.
    u_total : numpy.ndarray
        ``u_ff + u_fb`` of the combined design.

    Examples
    --------
    >>> z = np.zeros(2)
    >>> FeedforwardResponse(z, z, z, z, z, z, z, z).x_ff_fb.shape
    (2,)
    """

    t: np.ndarray
    d: np.ndarray
    d_measured: np.ndarray
    u_ff: np.ndarray
    x_ff: np.ndarray
    x_fb: np.ndarray
    x_ff_fb: np.ndarray
    u_total: np.ndarray


def feedforward_response(P_true, C, t, d, d_measured=None, *, Q=None, u_ff=None):
    """Simulate ``X = P U + D`` with feedforward, feedback, and both.

    Parameters
    ----------
    P_true : control.TransferFunction
        The real plant (the feedforward may have been designed for another).
    C : control.TransferFunction
        Feedback controller, ``U_fb = -C X``; the loop must be stable.
    t : array_like, shape (N,)
        Evenly spaced time grid in s.
    d : array_like, shape (N,)
        The disturbance as it appears at the output.
    d_measured : array_like, shape (N,), optional
        The measured disturbance fed to ``Q`` (default: ``d``, no noise).
    Q : control.TransferFunction, optional
        Approximate inverse of the *model*, ``U_ff = -Q D_measured``.
    u_ff : array_like, shape (N,), optional
        A precomputed feedforward signal instead of ``Q`` (e.g. the exact one
        from :func:`exact_feedforward_signal`). Give exactly one of ``Q``, ``u_ff``.

    Returns
    -------
    FeedforwardResponse

    Examples
    --------
    >>> import control
    >>> t = np.linspace(0.0, 10.0, 1001)
    >>> d = np.sin(t) ** 2
    >>> P = example_plant("first order")
    >>> res = feedforward_response(P, control.tf([2.0, 2.0], [1.0, 0.0]), t, d,
    ...                            Q=approximate_inverse(P, tau=0.01))
    >>> bool(np.abs(res.x_ff).max() < 0.05 < np.abs(res.x_fb).max())
    True
    """
    import control

    t = finite_array(t, "t", ndim=1)
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a strictly increasing time grid with at least 2 points")
    d = finite_array(d, "d", shape=t.shape)
    dm = d if d_measured is None else finite_array(d_measured, "d_measured", shape=t.shape)
    if (Q is None) == (u_ff is None):
        raise ValueError("give exactly one of Q (a filter) or u_ff (a signal)")
    if u_ff is None:
        u_ff = -lsim(Q, t, dm)[0]
    else:
        u_ff = finite_array(u_ff, "u_ff", shape=t.shape)
    x_ff = lsim(P_true, t, u_ff)[0] + d
    L = control.series(C, P_true)
    S = control.feedback(control.tf([1.0], [1.0]), L)
    if np.any(np.asarray(S.poles()).real >= 0):
        raise ValueError("the feedback loop with C and P_true is unstable; choose another C")
    x_fb = lsim(S, t, d)[0]
    x_ff_fb = lsim(S, t, x_ff)[0]
    u_fb = -lsim(C, t, x_ff_fb)[0]
    return FeedforwardResponse(t, d, dm, u_ff, x_ff, x_fb, x_ff_fb, u_ff + u_fb)
