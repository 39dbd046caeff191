"""Backstepping for strict-feedback systems, built and checked with sympy (notes 4.6.1-4.6.2).

* :func:`design_backstepping` - the two-state design of notes 4.6.2 for
  ``xi_dot = f(xi) + eta``, ``eta_dot = nu``: virtual control ``phi``, the change
  of variables ``z = eta - phi(xi)``, the transformed dynamics, the composite
  Lyapunov function, the control law and ``Vdot``, each as a sympy expression.
* :func:`toy_design` - the same for the notes' example ``f = xi**4 + sin(xi)``.
* :func:`backstep_chain` - recursive backstepping for a longer chain
  ``x_i' = f_i(x_1..x_i) + x_{i+1}``, ``x_n' = f_n(x) + u``.
* :func:`saturate` - clip a control law to ``[-limit, limit]`` (actuator limits).

Escape times and solver comparisons live in :mod:`.ode_checks`.

In the error coordinates ``z`` every design here is *linear*:
``z' = A_z z`` with ``A_z`` tridiagonal (``-k_i`` on the diagonal, ``+1`` above,
``-1`` below), so ``z(t) = expm(A_z t) z(0)`` is an exact reference that shares
no code with the ODE solvers (:meth:`ChainDesign.exact_response`).

Examples
--------
>>> d = toy_design()
>>> d.law_z
-k2*z - xi - (-k1*xi + z)*(k1 + 4*xi**3 + cos(xi))
>>> d.Vdot
-k1*xi**2 - k2*z**2
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

from nlctrl_helpers.core._validate import finite_array, finite_scalar
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

__all__ = [
    "NOTES_GAINS",
    "NOTES_T_FINAL",
    "NOTES_X0",
    "BacksteppingDesign",
    "ChainDesign",
    "backstep_chain",
    "design_backstepping",
    "saturate",
    "toy_design",
]

#: Gains of the notes' simulation (figure 7).
NOTES_GAINS = {"k1": 5.0, "k2": 5.0}
#: Initial state ``(xi(0), eta(0))`` of the notes' simulation.
NOTES_X0 = (1.8, 7.4)
#: Final time of the notes' simulation, in seconds.
NOTES_T_FINAL = 5.0

_DEFAULT_GAIN = (5.0, 0.1, 20.0)  # default, low, high of a gain slider
_CLOSED_LOOP_NAME = "backstepping closed loop"


# --------------------------------------------------------------------------- helpers
def _symbol(value, name: str, **assumptions) -> sp.Symbol:
    if value is None:
        return sp.Symbol(name, **assumptions)
    if isinstance(value, str):
        return sp.Symbol(value, **assumptions)
    if not isinstance(value, sp.Symbol):
        raise ValueError(f"{name} must be a sympy Symbol or a name, got {value!r}")
    return value


def _gain(value, name: str):
    """Return a gain: a positive number (kept exact) or a symbol (positive if from a str)."""
    if isinstance(value, str):
        return sp.Symbol(value, positive=True)
    if isinstance(value, sp.Symbol):
        if value.is_positive is False or value.is_real is False:
            raise ValueError(f"{name} must be a positive gain, got the symbol {value} ")
        return value
    number = finite_scalar(value, name, low=0.0, low_open=True)
    return sp.nsimplify(number, rational=True)


def _values_for(symbols, values: Mapping | None, what: str) -> tuple[float, ...]:
    values = {str(k): v for k, v in dict(values or {}).items()}
    out, missing = [], []
    for s in symbols:
        if str(s) in values:
            out.append(finite_scalar(values[str(s)], str(s)))
        else:
            missing.append(str(s))
    if missing:
        raise ValueError(f"{what} needs values for {', '.join(missing)} (pass values={{...}})")
    return tuple(out)


def saturate(expr, limit):
    """Clip a control law to ``[-limit, limit]`` (an actuator limit).

    Parameters
    ----------
    expr : sympy expression
        The unconstrained law.
    limit : float or sympy.Symbol
        The largest allowed magnitude (> 0).

    Returns
    -------
    sympy expression
        ``Piecewise((-limit, expr < -limit), (limit, expr > limit), (expr, True))``,
        the same function as ``Max(-limit, Min(limit, expr))``; a ``Piecewise``
        compiles much faster (``Min`` and ``Max`` compare their arguments
        symbolically whenever sympy rebuilds them).

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x", real=True)
    >>> saturate(-10 * x, 3).subs(x, 2)
    -3
    >>> saturate(5, 3)
    3
    """
    if not isinstance(limit, sp.Symbol):
        limit = sp.nsimplify(finite_scalar(limit, "limit", low=0.0, low_open=True), rational=True)
    expr = sp.sympify(expr)
    return sp.Piecewise((-limit, expr < -limit), (limit, expr > limit), (expr, True))


def _check_identity(a, b, symbols, timeout: float):
    """:func:`~nlctrl_helpers.core.symbolic.check_identity` of ``a == b``, expanded first.

    The two sides are always obtained independently (one computed from the
    design, one the claimed form), so a wrong design fails. The identities are
    small polynomials: expanding ``a - b`` in this process proves them in
    milliseconds, and the numeric spot check still compares ``a`` with ``b``.
    """
    from nlctrl_helpers.core.symbolic import check_identity

    return check_identity(a, b, symbols, timeout=timeout, expand_first=True)


# --------------------------------------------------------------------------- chains
@dataclass(frozen=True, eq=False)
class ChainDesign:
    """Recursive backstepping design for a strict-feedback chain.

    The plant is ``x_i' = f_i(x_1, ..., x_i) + x_{i+1}`` (``i < n``) and
    ``x_n' = f_n(x) + u``. Built by :func:`backstep_chain`.

    Attributes
    ----------
    states : tuple of sympy.Symbol
        ``x_1 ... x_n``.
    input : sympy.Symbol
        ``u``.
    fs : tuple of sympy expressions
        ``f_1 ... f_n``.
    gains : tuple
        ``k_1 ... k_n`` (positive symbols or exact numbers).
    z_symbols : tuple of sympy.Symbol
        Names of the error coordinates ``z_1 ... z_n``.
    z : tuple of sympy expressions
        ``z_1 = x_1``, ``z_i = x_i - alpha_{i-1}(x_1..x_{i-1})``.
    alphas : tuple of sympy expressions
        Virtual controls ``alpha_1 ... alpha_{n-1}`` and the law ``alpha_n = u``,
        in the original states.
    law : sympy expression
        The control law ``u(x)``.
    V : sympy expression
        ``(z_1**2 + ... + z_n**2) / 2`` in the ``z_symbols``.
    Vdot : sympy expression
        ``-(k_1 z_1**2 + ... + k_n z_n**2)`` in the ``z_symbols``.
    A_z : sympy.Matrix
        Closed loop in error coordinates, ``z' = A_z z``.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2, x3, u = sp.symbols("x1 x2 x3 u", real=True)
    >>> c = backstep_chain([x1**2, x1 * x2, 0], [x1, x2, x3], u, gains=[1, 2, 3])
    >>> c.A_z
    Matrix([
    [-1,  1,  0],
    [-1, -2,  1],
    [ 0, -1, -3]])
    >>> all(c.verify().values())
    True
    """

    states: tuple
    input: sp.Symbol
    fs: tuple
    gains: tuple
    z_symbols: tuple
    z: tuple
    alphas: tuple
    law: sp.Expr
    V: sp.Expr
    Vdot: sp.Expr
    A_z: sp.Matrix

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def gain_symbols(self) -> tuple:
        """The gains that are symbols (they become parameters of the systems)."""
        return tuple(k for k in self.gains if isinstance(k, sp.Symbol))

    @cached_property
    def model_symbols(self) -> tuple:
        """Free symbols of the ``f_i`` other than the states (model parameters)."""
        free = set().union(*(sp.sympify(f).free_symbols for f in self.fs)) - set(self.states)
        return tuple(sorted(free, key=str))

    @cached_property
    def open_loop_rhs(self) -> sp.Matrix:
        """Right-hand side of the plant, ``(f_1 + x_2, ..., f_n + u)``."""
        nxt = (*self.states[1:], self.input)
        return sp.Matrix([f + x for f, x in zip(self.fs, nxt, strict=True)])

    @cached_property
    def closed_loop_rhs(self) -> sp.Matrix:
        """Right-hand side with ``u = law`` substituted."""
        return self.open_loop_rhs.subs(self.input, self.law)

    @cached_property
    def V_x(self) -> sp.Expr:
        """The Lyapunov function in the original states."""
        return self.V.xreplace(dict(zip(self.z_symbols, self.z, strict=True)))

    def _parameters(self, params) -> list[Parameter]:
        given = {p.symbol: p for p in (params or ())}
        for p in given.values():
            if not isinstance(p, Parameter):
                raise ValueError(f"params must be Parameter objects, got {p!r}")
        out = []
        for k in self.gain_symbols:
            out.append(
                given.pop(k, None)
                or Parameter(k, *_DEFAULT_GAIN, step=0.1, description="backstepping gain")
            )
        for s in self.model_symbols:
            if s not in given:
                raise ValueError(
                    f"the model parameter {s} needs a Parameter(...) in params "
                    "(default and range), or substitute a number into f"
                )
            out.append(given.pop(s))
        if given:
            raise ValueError(
                f"params name symbols the design does not use: {sorted(map(str, given))}"
            )
        return out

    def open_loop(self, params: Sequence[Parameter] = (), name: str = "plant") -> SymbolicSystem:
        """Return the plant as a :class:`~nlctrl_helpers.core.systems.SymbolicSystem` (input ``u``).

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> backstep_chain([x1**2, 0], [x1, x2], u).open_loop().rhs.T
        Matrix([[x1**2 + x2, u]])
        """
        model = [p for p in self._parameters(params) if p.symbol in self.model_symbols]
        return SymbolicSystem(
            self.states, self.open_loop_rhs, inputs=[self.input], params=model, name=name
        )

    def closed_loop(
        self, params: Sequence[Parameter] | None = None, name: str = _CLOSED_LOOP_NAME
    ) -> SymbolicSystem:
        """Return the closed loop, with outputs ``u`` (control effort), ``V`` and the ``z_i``.

        Parameters
        ----------
        params : sequence of Parameter, optional
            Slider metadata for symbolic gains (default ``5`` in ``[0.1, 20]``)
            and for every model parameter (required).
        name : str, optional
            Name of the system.

        Returns
        -------
        SymbolicSystem

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> cl = backstep_chain([x1**2, 0], [x1, x2], u).closed_loop()
        >>> [p.name for p in cl.params], sorted(cl.outputs)
        (['k1', 'k2'], ['V', 'u', 'z1', 'z2'])

        Without arguments every call returns the same system, so its numeric
        functions are compiled once (by the first simulation) and then shared:

        >>> c = backstep_chain([x1**2, 0], [x1, x2], u)
        >>> c.closed_loop() is c.closed_loop()
        True
        """
        if params is None and name == _CLOSED_LOOP_NAME:
            return self._default_closed_loop
        return self._build_closed_loop(params, name)

    @cached_property
    def _default_closed_loop(self) -> SymbolicSystem:
        return self._build_closed_loop(None, _CLOSED_LOOP_NAME)

    def _build_closed_loop(self, params, name) -> SymbolicSystem:
        outputs = {str(self.input): self.law, "V": self.V_x}
        outputs.update({str(s): e for s, e in zip(self.z_symbols, self.z, strict=True)})
        return SymbolicSystem(
            self.states,
            self.closed_loop_rhs,
            params=self._parameters(params),
            outputs=outputs,
            name=name,
        )

    def verify(self, timeout: float = 5.0) -> dict:
        """Check the design: each claimed form against one computed from the law.

        Each identity compares two independently obtained expressions with
        :func:`~nlctrl_helpers.core.symbolic.check_identity` (expanding the
        difference to 0 is the proof; otherwise a time-bounded simplification,
        and random points, whose agreement is evidence only).

        Returns
        -------
        dict of str to IdentityCheck
            ``"z_dynamics"``: along the closed loop, ``d/dt z(x) = A_z z(x)``;
            ``"Vdot"``: the Lie derivative of ``V(x)`` is ``-sum k_i z_i(x)**2``;
            ``"inverse"``: ``x`` is recovered from ``z`` by ``x_i = z_i + alpha_{i-1}``.

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> {k: bool(v) for k, v in backstep_chain([sp.sin(x1), 0], [x1, x2], u).verify().items()}
        {'z_dynamics': True, 'Vdot': True, 'inverse': True}
        """
        from nlctrl_helpers.core.lyapunov import lie_derivative

        zx = sp.Matrix(self.z)
        f = self.closed_loop_rhs
        zdot = zx.jacobian(sp.Matrix(self.states)) * f
        target = self.A_z * zx
        vdot = lie_derivative(self.V_x, (f, self.states))
        vdot_target = self.Vdot.xreplace(dict(zip(self.z_symbols, self.z, strict=True)))
        inverse = sp.Matrix(
            [self.z[0]] + [self.z[i] + self.alphas[i - 1] for i in range(1, self.n)]
        )
        syms = self._all_symbols
        return {
            "z_dynamics": _check_identity(zdot, target, syms, timeout),
            "Vdot": _check_identity(vdot, vdot_target, syms, timeout),
            "inverse": _check_identity(inverse, sp.Matrix(self.states), syms, timeout),
        }

    @property
    def _all_symbols(self) -> tuple:
        # explicit symbols: check_identity cannot sample an expression without any
        return self.states + self.gain_symbols + self.model_symbols

    # ------------------------------------------------------------------ numeric
    def _numeric_args(self, values) -> tuple:
        syms = self.gain_symbols + self.model_symbols
        return syms, _values_for(syms, values, "a numeric evaluation of the design")

    def A_z_numeric(self, values: Mapping | None = None) -> np.ndarray:
        """``A_z`` as a float array, with gain values by name.

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> backstep_chain([0, 0], [x1, x2], u).A_z_numeric({"k1": 2, "k2": 3})
        array([[-2.,  1.],
               [-1., -3.]])
        """
        syms, vals = self._numeric_args(values)
        return np.array(self.A_z.subs(dict(zip(syms, vals, strict=True))), dtype=float)

    @cached_property
    def _z_fn(self):
        syms = self.gain_symbols + self.model_symbols
        return sp.lambdify((*self.states, *syms), list(self.z), modules="numpy")

    @cached_property
    def _alpha_fns(self):
        syms = self.gain_symbols + self.model_symbols
        return [sp.lambdify((*self.states, *syms), a, modules="numpy") for a in self.alphas[:-1]]

    def to_z(self, x, values: Mapping | None = None) -> np.ndarray:
        """Error coordinates ``z(x)`` of states ``x`` of shape ``(n,)`` or ``(n, N)``.

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> backstep_chain([x1**2, 0], [x1, x2], u).to_z([1.0, 2.0], {"k1": 1, "k2": 1})
        array([1., 4.])
        """
        x = finite_array(x, "x", ndim=(1, 2))
        if x.shape[0] != self.n:
            raise ValueError(f"x must have shape ({self.n},) or ({self.n}, N), got {x.shape}")
        _, vals = self._numeric_args(values)
        out = self._z_fn(*x, *vals)
        return np.array([np.broadcast_to(np.asarray(v, float), x.shape[1:]) for v in out])

    def from_z(self, z, values: Mapping | None = None) -> np.ndarray:
        """States ``x`` from error coordinates ``z`` (shape ``(n,)`` or ``(n, N)``).

        Examples
        --------
        >>> import sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> c = backstep_chain([x1**2, 0], [x1, x2], u)
        >>> c.from_z(c.to_z([1.0, 2.0], {"k1": 1, "k2": 1}), {"k1": 1, "k2": 1})
        array([1., 2.])
        """
        z = finite_array(z, "z", ndim=(1, 2))
        if z.shape[0] != self.n:
            raise ValueError(f"z must have shape ({self.n},) or ({self.n}, N), got {z.shape}")
        _, vals = self._numeric_args(values)
        x = np.empty_like(z)
        x[0] = z[0]
        for i in range(1, self.n):
            pad = [x[j] for j in range(i)] + [np.zeros_like(z[0])] * (self.n - i)
            x[i] = z[i] + np.asarray(self._alpha_fns[i - 1](*pad, *vals), float)
        return x

    def exact_response(self, x0, t, values: Mapping | None = None) -> np.ndarray:
        """Exact closed-loop states at times ``t``: ``z(t) = expm(A_z t) z(0)``, mapped back.

        Independent of any ODE solver, so it is the reference for checking
        simulations.

        Parameters
        ----------
        x0 : array_like, shape (n,)
            Initial state.
        t : array_like, shape (N,)
            Times.
        values : mapping, optional
            Gain (and model parameter) values by name.

        Returns
        -------
        numpy.ndarray, shape (n, N)

        Examples
        --------
        >>> import numpy as np, sympy as sp
        >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
        >>> c = backstep_chain([0, 0], [x1, x2], u, gains=[1, 1])
        >>> x = c.exact_response([1.0, -1.0], [0.0, 1.0])
        >>> exact = np.exp(-1) * np.array([np.cos(1), -np.cos(1) - np.sin(1)])  # by hand
        >>> bool(np.allclose(x[:, 1], exact, rtol=1e-12))
        True
        """
        from scipy.linalg import expm

        x0 = finite_array(x0, "x0", shape=(self.n,))
        t = finite_array(t, "t", ndim=1)
        A = self.A_z_numeric(values)
        z0 = self.to_z(x0, values)
        return self.from_z(_propagate(A, z0, t, expm), values)


def _propagate(A, z0, t, expm) -> np.ndarray:
    """Return ``expm(A t_k) z0`` for all ``t_k`` (columns).

    On a uniform grid one ``expm(A dt)`` is applied repeatedly (``E**k = expm(A k dt)``,
    exact up to rounding and far faster than one ``expm`` per point); otherwise each
    point gets its own ``expm``.
    """
    Z = np.empty((z0.size, t.size))
    if t.size > 2:
        dt = (t[-1] - t[0]) / (t.size - 1)
        grid = t[0] + dt * np.arange(t.size)
        if np.all(np.abs(t - grid) <= 1e-12 * (1.0 + np.abs(t))):
            step = expm(A * dt)
            Z[:, 0] = expm(A * t[0]) @ z0
            for k in range(1, t.size):
                Z[:, k] = step @ Z[:, k - 1]
            return Z
    for k, tk in enumerate(t):
        Z[:, k] = expm(A * tk) @ z0
    return Z


def backstep_chain(fs: Sequence, states: Sequence, u, gains: Sequence | None = None) -> ChainDesign:
    """Recursive backstepping for ``x_i' = f_i(x_1..x_i) + x_{i+1}``, ``x_n' = f_n(x) + u``.

    With ``z_1 = x_1`` and ``z_i = x_i - alpha_{i-1}``, the virtual controls are

    ``alpha_i = -z_{i-1} - k_i z_i - f_i + sum_{j<i} (d alpha_{i-1} / d x_j) x_j'``

    (``z_0 = 0``), and ``u = alpha_n``. Then ``z_i' = -z_{i-1} - k_i z_i + z_{i+1}``
    and ``V = sum z_i**2 / 2`` has ``Vdot = -sum k_i z_i**2``.

    Parameters
    ----------
    fs : sequence of sympy expressions
        ``f_1 ... f_n``; ``f_i`` may use ``x_1 .. x_i`` only (strict-feedback
        form) and model parameters, and must be differentiable often enough
        (``alpha_i`` uses derivatives of order ``i`` of the ``f_j``).
    states : sequence of sympy.Symbol
        ``x_1 ... x_n`` (n >= 1).
    u : sympy.Symbol
        The input.
    gains : sequence, optional
        ``k_1 ... k_n``: positive numbers or symbols; default positive symbols
        ``k1 ... kn``.

    Returns
    -------
    ChainDesign

    Raises
    ------
    ValueError
        If an ``f_i`` uses a later state or the input, a gain is not positive,
        or lengths do not match.

    Examples
    --------
    >>> import sympy as sp
    >>> x1, x2, u = sp.symbols("x1 x2 u", real=True)
    >>> c = backstep_chain([x1**2, 0], [x1, x2], u)
    >>> c.alphas[0]
    -k1*x1 - x1**2
    >>> backstep_chain([x2, 0], [x1, x2], u)
    Traceback (most recent call last):
    ...
    ValueError: fs[0] may use x1 only (strict-feedback form), but uses x2
    """
    states = tuple(_symbol(s, f"states[{i}]") for i, s in enumerate(states))
    n = len(states)
    if n < 1 or len(set(states)) != n:
        raise ValueError(f"states must be one or more distinct symbols, got {states}")
    u = _symbol(u, "u")
    if u in states:
        raise ValueError(f"u must not be one of the states, got {u}")
    fs = tuple(sp.sympify(f) for f in fs)
    if len(fs) != n:
        raise ValueError(f"fs must have one entry per state ({n}), got {len(fs)}")
    for i, f in enumerate(fs):
        later = sorted((f.free_symbols & (set(states[i + 1 :]) | {u})), key=str)
        if later:
            allowed = ", ".join(map(str, states[: i + 1]))
            raise ValueError(
                f"fs[{i}] may use {allowed} only (strict-feedback form), but uses "
                + ", ".join(map(str, later))
            )
    if gains is None:
        gains = [f"k{i + 1}" for i in range(n)]
    gains = tuple(_gain(k, f"gains[{i}]") for i, k in enumerate(gains))
    if len(gains) != n:
        raise ValueError(f"gains must have one entry per state ({n}), got {len(gains)}")
    z_symbols = tuple(sp.Symbol(f"z{i + 1}", real=True) for i in range(n))

    xdot = [fs[i] + states[i + 1] for i in range(n - 1)]
    zs, alphas = [], []
    prev_alpha, prev_z = sp.S.Zero, sp.S.Zero
    for i in range(n):
        z_i = states[i] - prev_alpha
        d_prev = sum((sp.diff(prev_alpha, states[j]) * xdot[j] for j in range(i)), sp.S.Zero)
        alpha_i = -prev_z - gains[i] * z_i - fs[i] + d_prev
        zs.append(z_i)
        alphas.append(alpha_i)
        prev_alpha, prev_z = alpha_i, z_i

    A = sp.zeros(n, n)
    for i in range(n):
        A[i, i] = -gains[i]
        if i + 1 < n:
            A[i, i + 1] = 1
            A[i + 1, i] = -1
    V = sum((s**2 for s in z_symbols), sp.S.Zero) / 2
    Vdot = -sum((k * s**2 for k, s in zip(gains, z_symbols, strict=True)), sp.S.Zero)
    return ChainDesign(
        states=states,
        input=u,
        fs=fs,
        gains=gains,
        z_symbols=z_symbols,
        z=tuple(zs),
        alphas=tuple(alphas),
        law=alphas[-1],
        V=V,
        Vdot=Vdot,
        A_z=A,
    )


# --------------------------------------------------------------------------- two states
@dataclass(frozen=True, eq=False)
class BacksteppingDesign:
    """The two-state backstepping design of notes 4.6.2, step by step.

    For ``xi' = f(xi) + eta``, ``eta' = nu``. Built by :func:`design_backstepping`.

    Attributes
    ----------
    f : sympy expression
        ``f(xi)``.
    xi, eta, nu, z : sympy.Symbol
        States, input and the error coordinate.
    k1, k2 : sympy.Symbol or number
        Gains.
    phi : sympy expression
        Virtual control ``phi(xi) = -f(xi) - k1 xi``.
    V1, V1dot : sympy expression
        ``xi**2 / 2`` and its derivative along ``xi' = f + phi`` (``-k1 xi**2``).
    z_expr : sympy expression
        ``z = eta - phi(xi)`` in the original states.
    xi_dot_z, z_dot_z : sympy expression
        Dynamics in ``(xi, z)``: ``z - k1 xi`` and ``nu - phi'(xi) (z - k1 xi)``.
    V : sympy expression
        ``(xi**2 + z**2) / 2``.
    Vdot_nu : sympy expression
        ``xi xi' + z z'`` before the law is chosen (contains ``nu``).
    law_z, law : sympy expression
        ``nu = -xi + phi'(xi) (z - k1 xi) - k2 z`` in ``(xi, z)`` and in ``(xi, eta)``.
    Vdot : sympy expression
        ``Vdot_nu`` with the law substituted, expanded: ``-k1 xi**2 - k2 z**2``.
    A_z : sympy.Matrix
        ``[[-k1, 1], [-1, -k2]]``: the closed loop in ``(xi, z)``.
    equilibrium : tuple
        Closed-loop equilibrium in ``(xi, eta)``: ``(0, phi(0)) = (0, -f(0))``.
    chain : ChainDesign
        The same design as a two-state chain (for simulation and checks).

    Examples
    --------
    >>> import sympy as sp
    >>> xi = sp.Symbol("xi", real=True)
    >>> d = design_backstepping(xi**2, xi)
    >>> d.phi, d.Vdot
    (-k1*xi - xi**2, -k1*xi**2 - k2*z**2)
    """

    f: sp.Expr
    xi: sp.Symbol
    eta: sp.Symbol
    nu: sp.Symbol
    z: sp.Symbol
    k1: object
    k2: object
    phi: sp.Expr
    V1: sp.Expr
    V1dot: sp.Expr
    z_expr: sp.Expr
    xi_dot_z: sp.Expr
    z_dot_z: sp.Expr
    V: sp.Expr
    Vdot_nu: sp.Expr
    law_z: sp.Expr
    law: sp.Expr
    Vdot: sp.Expr
    A_z: sp.Matrix
    equilibrium: tuple
    chain: ChainDesign

    @property
    def states(self) -> tuple:
        """``(xi, eta)``."""
        return (self.xi, self.eta)

    def open_loop(self, params: Sequence[Parameter] = ()) -> SymbolicSystem:
        """Return the plant, with input ``nu``.

        Examples
        --------
        >>> toy_design().open_loop().rhs.T
        Matrix([[eta + xi**4 + sin(xi), nu]])
        """
        return self.chain.open_loop(params, name="backstepping plant")

    def closed_loop(self, params: Sequence[Parameter] | None = None) -> SymbolicSystem:
        """Return the closed loop in ``(xi, eta)`` with outputs ``nu``, ``V`` and ``z``.

        Examples
        --------
        >>> sorted(toy_design().closed_loop().outputs)
        ['V', 'nu', 'z']

        Without ``params`` every call returns the same system (compiled once):

        >>> d = toy_design()
        >>> d.closed_loop() is d.closed_loop()
        True
        """
        if params is None:
            return self._default_closed_loop
        return self._build_closed_loop(params)

    @cached_property
    def _default_closed_loop(self) -> SymbolicSystem:
        return self._build_closed_loop(None)

    def _build_closed_loop(self, params) -> SymbolicSystem:
        cl = self.chain.closed_loop(params)
        outputs = {str(self.nu): self.law, "V": self.chain.V_x, str(self.z): self.z_expr}
        return SymbolicSystem(
            cl.states, cl.rhs, params=cl.params, outputs=outputs, name="backstepping closed loop"
        )

    def verify(self, timeout: float = 5.0) -> dict:
        """Check every step of the design (expanded to 0, else sympy and random points).

        Returns
        -------
        dict of str to IdentityCheck
            ``"virtual_loop"`` (``xi' = -k1 xi`` when ``eta = phi``), ``"V1dot"``
            (``xi (f + phi) = -k1 xi**2``), ``"xi_dot"`` and ``"z_dot"`` (the
            transformed dynamics agree with the chain rule applied to
            ``z = eta - phi``), ``"Vdot"`` (``dV/dt`` along the plant with the law
            ``nu(xi, eta)`` is ``-k1 xi**2 - k2 z**2``), ``"law"`` (the law in
            ``(xi, eta)`` is the law in ``(xi, z)``), and the chain's checks as
            ``"chain_z_dynamics"``, ``"chain_Vdot"`` and ``"chain_inverse"``.

        Examples
        --------
        >>> all(toy_design().verify().values())
        True
        """
        xi, eta, z, nu, k1, k2 = self.xi, self.eta, self.z, self.nu, self.k1, self.k2
        to_x = {z: self.z_expr}
        xi_dot = self.f + eta
        zdot_chain_rule = sp.diff(self.z_expr, eta) * nu + sp.diff(self.z_expr, xi) * xi_dot
        syms = (xi, eta, z, nu) + self.chain.gain_symbols + self.chain.model_symbols
        # computed here from the design's phi and law, never taken from its stored results
        v1dot = xi * (self.f + self.phi)
        V_x = self.V.xreplace(to_x)
        vdot_law = sp.diff(V_x, xi) * xi_dot + sp.diff(V_x, eta) * self.law

        def same(a, b):
            return _check_identity(a, b, syms, timeout)

        checks = {
            "virtual_loop": same(xi_dot.subs(eta, self.phi), -k1 * xi),
            "V1dot": same(v1dot, -k1 * xi**2),
            "xi_dot": same(self.xi_dot_z.xreplace(to_x), xi_dot),
            "z_dot": same(self.z_dot_z.xreplace(to_x), zdot_chain_rule),
            "Vdot": same(vdot_law, (-k1 * xi**2 - k2 * z**2).xreplace(to_x)),
            "law": same(self.law_z.xreplace(to_x), self.law),
        }
        # prefixed: the chain's own "Vdot" must not replace the two-state "Vdot" above
        chain = self.chain.verify(timeout=timeout)
        checks.update({f"chain_{name}": check for name, check in chain.items()})
        return checks

    def exact_response(self, x0, t, values: Mapping | None = None) -> np.ndarray:
        """Exact closed-loop ``(xi, eta)`` at times ``t`` via the matrix exponential.

        Examples
        --------
        >>> import numpy as np
        >>> x = toy_design().exact_response([1.8, 7.4], [0.0, 5.0], NOTES_GAINS)
        >>> bool(np.allclose(x[:, 0], [1.8, 7.4])), bool(np.abs(x[:, 1]).max() < 1e-8)
        (True, True)
        """
        return self.chain.exact_response(x0, t, values)

    def to_z(self, x, values: Mapping | None = None) -> np.ndarray:
        """``(xi, z)`` from ``(xi, eta)``; see :meth:`ChainDesign.to_z`.

        Examples
        --------
        >>> toy_design().to_z([0.0, 1.0], NOTES_GAINS)
        array([0., 1.])
        """
        return self.chain.to_z(x, values)


def design_backstepping(
    f, xi, eta=None, nu=None, *, k1="k1", k2="k2", z=None
) -> BacksteppingDesign:
    """Backstepping design for ``xi' = f(xi) + eta``, ``eta' = nu`` (notes 4.6.2).

    Step 1 stabilises ``xi`` with the virtual control ``phi = -f - k1 xi``
    (``V1 = xi**2 / 2``). Step 2 sets ``z = eta - phi(xi)``, so that
    ``xi' = z - k1 xi`` and ``z' = nu - phi'(xi) xi'``, and picks
    ``nu = -xi + phi'(xi) xi' - k2 z``, giving ``Vdot = -k1 xi**2 - k2 z**2``
    for ``V = (xi**2 + z**2) / 2``.

    Parameters
    ----------
    f : sympy expression
        ``f(xi)``, continuously differentiable; it may contain model
        parameters but not ``eta`` or ``nu``.
    xi : sympy.Symbol
        The first state.
    eta, nu, z : sympy.Symbol or str, optional
        Second state, input and error coordinate (real symbols ``eta``, ``nu``,
        ``z`` by default).
    k1, k2 : positive number, sympy.Symbol or str
        Gains; a string gives a positive symbol (default ``k1``, ``k2``).

    Returns
    -------
    BacksteppingDesign

    Raises
    ------
    ValueError
        If ``f`` uses ``eta``, ``nu`` or ``z``, or a gain is not positive.

    Examples
    --------
    >>> import sympy as sp
    >>> xi = sp.Symbol("xi", real=True)
    >>> d = design_backstepping(sp.exp(xi), xi, k1=2, k2=3)
    >>> d.law_z
    -xi - 3*z - (-2*xi + z)*(exp(xi) + 2)
    >>> d.equilibrium
    (0, -1)
    >>> design_backstepping(xi, xi, k1=-1)
    Traceback (most recent call last):
    ...
    ValueError: k1 must be in (0, inf), got -1
    """
    xi = _symbol(xi, "xi")
    eta = _symbol(eta, "eta", real=True)
    nu = _symbol(nu, "nu", real=True)
    z = _symbol(z, "z", real=True)
    if len({xi, eta, nu, z}) != 4:
        raise ValueError(f"xi, eta, nu and z must be four different symbols, got {xi, eta, nu, z}")
    f = sp.sympify(f)
    bad = sorted(map(str, f.free_symbols & {eta, nu, z}))
    if bad:
        raise ValueError(f"f must be a function of xi (and parameters) only, but uses {bad}")
    k1 = _gain(k1, "k1")
    k2 = _gain(k2, "k2")
    chain = backstep_chain([f, 0], [xi, eta], nu, gains=[k1, k2])

    phi = chain.alphas[0]
    dphi = sp.diff(phi, xi)
    xi_dot_z = z - k1 * xi
    z_dot_z = nu - dphi * xi_dot_z
    V1 = xi**2 / 2
    V1dot = sp.expand(xi * (f + phi))
    V = (xi**2 + z**2) / 2
    Vdot_nu = xi * xi_dot_z + z * z_dot_z
    law_z = -xi - sp.expand(-dphi) * xi_dot_z - k2 * z
    Vdot = sp.expand(Vdot_nu.subs(nu, law_z))
    A_z = sp.Matrix([[-k1, 1], [-1, -k2]])
    return BacksteppingDesign(
        f=f,
        xi=xi,
        eta=eta,
        nu=nu,
        z=z,
        k1=k1,
        k2=k2,
        phi=phi,
        V1=V1,
        V1dot=V1dot,
        z_expr=chain.z[1],
        xi_dot_z=xi_dot_z,
        z_dot_z=z_dot_z,
        V=V,
        Vdot_nu=Vdot_nu,
        law_z=law_z,
        law=chain.law,
        Vdot=Vdot,
        A_z=A_z,
        equilibrium=(sp.S.Zero, sp.simplify(phi.subs(xi, 0))),
        chain=chain,
    )


def toy_design(k1="k1", k2="k2") -> BacksteppingDesign:
    """Design for the notes' example ``xi' = xi**4 + sin(xi) + eta``, ``eta' = nu`` (4.6.1).

    Examples
    --------
    >>> toy_design().phi
    -k1*xi - xi**4 - sin(xi)
    """
    xi = sp.Symbol("xi", real=True)
    return design_backstepping(xi**4 + sp.sin(xi), xi, k1=k1, k2=k2)
