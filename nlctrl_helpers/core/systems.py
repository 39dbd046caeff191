"""Symbolic dynamical systems: defined once in sympy, simulated through lambdify.

One convention is used everywhere in the package (the same as python-control's
``updfcn(t, x, u, params)``):

* continuous time: ``xdot = f(t, x, u, p)``;
* discrete time: ``x[k+1] = f(k, x, u, p)``;
* states run along the first axis: a single state has shape ``(n,)``, a batch of
  ``m`` states has shape ``(n, m)``.

Examples
--------
>>> import sympy as sp
>>> x, v, u, c = sp.symbols("x v u c")
>>> sys = SymbolicSystem([x, v], [v, -c * v + u], inputs=[u],
...                      params=[Parameter(c, 0.5, 0.0, 2.0)], name="cart")
>>> closed = sys.close_loop({u: -x})
>>> closed.numeric_rhs()(0.0, [1.0, 0.0])
array([ 0., -1.])
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from nlctrl_helpers.core._lambdify import lambdify
from nlctrl_helpers.core._validate import finite_array, finite_scalar, parameter_range

__all__ = ["Parameter", "SymbolicSystem", "NumericFunction"]

_KINDS = ("continuous", "discrete")


@dataclass(frozen=True)
class Parameter:
    """A named model or controller parameter with the metadata a slider needs.

    Parameters
    ----------
    symbol : sympy.Symbol or str
        The symbol used in the equations (a string becomes ``sympy.Symbol(name)``,
        the same symbol ``sympy.symbols(name)`` gives).
    default : float
        Value used when nothing else is given.
    low, high : float
        The slider's range, ``low <= default <= high``. The range bounds sliders, not the
        API: ``simulate(..., params={...})`` accepts any finite value (a student may try
        a gain the slider does not reach), unless ``strict``.
    step : float, optional
        Slider step; defaults to 1/100 of the range.
    description : str, optional
        Short human-readable label (shown on the slider).
    unit : str, optional
        Physical unit, shown next to the slider.
    strict : bool, optional
        Reject values outside ``[low, high]`` everywhere (for a range that is the
        parameter's mathematical domain, not just a convenient slider span).

    Examples
    --------
    >>> k1 = Parameter("k1", 5.0, 0.0, 20.0, description="virtual-control gain")
    >>> k1.name, k1.step
    ('k1', 0.2)
    >>> k1.validate(35.0)  # beyond the slider: still a valid gain
    35.0
    """

    symbol: sp.Symbol
    default: float
    low: float
    high: float
    step: float | None = None
    description: str = ""
    unit: str = ""
    strict: bool = False

    def __post_init__(self):
        sym = self.symbol
        if isinstance(sym, str):
            sym = sp.Symbol(sym)
            object.__setattr__(self, "symbol", sym)
        if not isinstance(sym, sp.Symbol):
            raise ValueError(f"symbol must be a sympy Symbol or a string, got {sym!r}")
        default, low, high, step = parameter_range(
            sym, self.default, self.low, self.high, self.step
        )
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        object.__setattr__(self, "default", default)
        object.__setattr__(self, "step", step)

    @property
    def name(self) -> str:
        """The parameter's name (the symbol as a string)."""
        return str(self.symbol)

    def validate(self, value) -> float:
        """Return ``value`` as a float: finite, and in ``[low, high]`` when ``strict``.

        Examples
        --------
        >>> Parameter("gamma", 1.0, 0.01, 1.99).validate(2.5)
        2.5
        >>> Parameter("gamma", 1.0, 0.01, 1.99, strict=True).validate(2.5)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: gamma must be in [0.01, 1.99], got 2.5 (the range of parameter gamma is its ...
        """
        if not self.strict:
            return finite_scalar(value, self.name)
        try:
            return finite_scalar(value, self.name, low=self.low, high=self.high)
        except ValueError as exc:
            if "must be in" not in str(exc):
                raise
            raise ValueError(
                f"{exc} (the range of parameter {self.name} is its domain: strict=True; to "
                f"go outside it, substitute the value, system.subs({{{self.name!r}: value}}), "
                f"or give the design a Parameter({self.name!r}, default, low, high) with a "
                "wider range)"
            ) from None


def _as_symbols(items, what: str) -> tuple[sp.Symbol, ...]:
    out = []
    for item in items:
        sym = sp.Symbol(item) if isinstance(item, str) else item
        if not isinstance(sym, sp.Symbol):
            raise ValueError(f"{what} must be sympy Symbols (or names), got {item!r}")
        out.append(sym)
    if len(set(out)) != len(out):
        raise ValueError(f"{what} contain duplicates: {out}")
    return tuple(out)


def _as_column(exprs, what: str) -> sp.Matrix:
    if isinstance(exprs, sp.MatrixBase):
        mat = sp.Matrix(exprs)
        if mat.shape[1] != 1:
            mat = mat.reshape(mat.shape[0] * mat.shape[1], 1)
    else:
        mat = sp.Matrix([sp.sympify(e) for e in exprs])
    return mat


class SymbolicSystem:
    """A dynamical system given by sympy expressions.

    Parameters
    ----------
    states : sequence of sympy.Symbol
        State variables ``x``.
    rhs : sequence of sympy expressions or sympy.Matrix
        ``f(t, x, u, p)``: the time derivative (continuous) or the next state
        (discrete), one entry per state.
    inputs : sequence of sympy.Symbol, optional
        Input variables ``u`` (none for a closed-loop system).
    params : sequence of Parameter, optional
        Parameters with their defaults and ranges.
    kind : {"continuous", "discrete"}
        Time domain.
    time : sympy.Symbol, optional
        The time symbol (``t`` or ``k`` by default); it may appear in ``rhs``.
    outputs : mapping of str to expression, optional
        Named signals computed along a trajectory (e.g. the control effort).
    name : str, optional
        Label used in plots and messages.

    Examples
    --------
    >>> import sympy as sp
    >>> xi, eta, nu = sp.symbols("xi eta nu")
    >>> toy = SymbolicSystem([xi, eta], [xi**4 + sp.sin(xi) + eta, nu], inputs=[nu])
    >>> toy.n_states, toy.n_inputs, toy.kind
    (2, 1, 'continuous')
    """

    def __init__(
        self,
        states: Sequence,
        rhs,
        *,
        inputs: Sequence = (),
        params: Iterable[Parameter] = (),
        kind: str = "continuous",
        time: sp.Symbol | None = None,
        outputs: Mapping[str, sp.Expr] | None = None,
        name: str = "",
    ):
        if kind not in _KINDS:
            raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
        self.kind = kind
        self.states = _as_symbols(states, "states")
        if not self.states:
            raise ValueError("states must contain at least one symbol")
        self.inputs = _as_symbols(inputs, "inputs")
        params = tuple(params)
        for p in params:
            if not isinstance(p, Parameter):
                raise ValueError(f"params must be Parameter objects, got {p!r}")
        self.params = params
        if len({p.symbol for p in params}) != len(params):
            raise ValueError("params contain duplicate symbols")
        if time is None:
            time = (
                sp.Symbol("t", real=True) if kind == "continuous" else sp.Symbol("k", integer=True)
            )
        self.time = time
        self.rhs = _as_column(rhs, "rhs")
        if self.rhs.shape[0] != len(self.states):
            raise ValueError(
                f"rhs must have one entry per state ({len(self.states)}), got {self.rhs.shape[0]}"
            )
        self.outputs = {str(k): sp.sympify(v) for k, v in (outputs or {}).items()}
        self.name = name
        known = set(self.states) | set(self.inputs) | {p.symbol for p in params} | {time}
        used = set(self.rhs.free_symbols)
        for expr in self.outputs.values():
            used |= expr.free_symbols
        unknown = used - known
        if unknown:
            names = ", ".join(sorted(map(str, unknown)))
            same_name = sorted(str(s) for s in unknown if str(s) in {str(k) for k in known})
            hint = (
                f" ({', '.join(same_name)} share a name with a declared symbol but not its "
                "assumptions, e.g. real=True: create both the same way)"
                if same_name
                else ""
            )
            raise ValueError(
                f"rhs/outputs use symbols that are neither states, inputs, parameters nor time: "
                f"{names}{hint}; declare them as Parameter(...) or substitute values"
            )
        roles = [set(self.states), set(self.inputs), {p.symbol for p in params}, {time}]
        clash = set()
        for i, a in enumerate(roles):
            for b in roles[i + 1 :]:
                clash |= a & b
        names = [str(sym) for role in roles for sym in role]
        clash |= {sp.Symbol(n) for n in names if names.count(n) > 1}
        if clash:
            raise ValueError(
                f"a name is used in two roles (states, inputs, parameters, time "
                f"{time}): {sorted(map(str, clash))}; rename one of them"
            )

    # ------------------------------------------------------------------ basics
    def __repr__(self) -> str:
        label = f" {self.name!r}" if self.name else ""
        return (
            f"<SymbolicSystem{label}: {self.kind}, states {list(map(str, self.states))}, "
            f"inputs {list(map(str, self.inputs))}, params {[p.name for p in self.params]}>"
        )

    @property
    def n_states(self) -> int:
        """Number of states."""
        return len(self.states)

    @property
    def n_inputs(self) -> int:
        """Number of inputs."""
        return len(self.inputs)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the states, in order."""
        return tuple(map(str, self.states))

    @property
    def param_defaults(self) -> dict[str, float]:
        """Default parameter values by name."""
        return {p.name: p.default for p in self.params}

    def parameter(self, name: str) -> Parameter:
        """Return the :class:`Parameter` called ``name``.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> SymbolicSystem([x], [-sp.Symbol("a") * x],
        ...                params=[Parameter("a", 1.0, 0.0, 2.0)]).parameter("a").high
        2.0
        """
        for p in self.params:
            if p.name == name:
                return p
        raise ValueError(f"unknown parameter {name!r}; known: {[p.name for p in self.params]}")

    def resolve_params(self, params: Mapping[str, float] | None = None) -> tuple[float, ...]:
        """Return parameter values in declaration order, defaults filled in.

        Values are checked for finiteness (and against the range of a ``strict`` parameter).

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> s = SymbolicSystem([x], [-sp.Symbol("a") * x], params=[Parameter("a", 1.0, 0.0, 2.0)])
        >>> s.resolve_params({"a": 1.5})
        (1.5,)
        """
        params = self._params_by_name(params)
        names = {p.name for p in self.params}
        extra = set(params) - names
        if extra:
            raise ValueError(f"unknown parameter(s) {sorted(extra)}; known: {sorted(names)}")
        return tuple(
            p.validate(params[p.name]) if p.name in params else p.default for p in self.params
        )

    @staticmethod
    def _params_by_name(params) -> dict:
        """Normalise a params mapping: keys may be names, sympy symbols or Parameters."""
        if params is None:
            return {}
        if not isinstance(params, Mapping):
            raise ValueError(
                "params must be a mapping {name: value} (names, sympy symbols or Parameter "
                f"objects as keys), got a {type(params).__name__}: {params!r}"
            )
        out = {}
        for key, value in params.items():
            if isinstance(key, Parameter):
                key = key.name
            elif isinstance(key, sp.Symbol):
                key = str(key)
            elif not isinstance(key, str):
                raise ValueError(
                    f"params keys must be parameter names (str), sympy symbols or Parameter "
                    f"objects, got {key!r}"
                )
            if key in out:
                raise ValueError(f"params gives parameter {key!r} twice")
            out[key] = value
        return out

    # --------------------------------------------------------------- building
    def close_loop(
        self,
        law: Mapping[sp.Symbol, sp.Expr],
        *,
        params: Iterable[Parameter] = (),
        name: str | None = None,
    ) -> SymbolicSystem:
        """Substitute a control law for some (or all) inputs.

        The substituted laws are kept as outputs named after the inputs, so the
        control effort is available along every simulated trajectory.

        Parameters
        ----------
        law : mapping of input symbol to expression
            ``u = law(t, x, remaining inputs, p)``.
        params : sequence of Parameter, optional
            New parameters the law introduces (e.g. gains).
        name : str, optional
            Name of the closed-loop system.

        Returns
        -------
        SymbolicSystem
            The closed-loop system.

        Examples
        --------
        >>> import sympy as sp
        >>> x, u = sp.symbols("x u")
        >>> k = Parameter("k", 2.0, 0.0, 5.0)
        >>> cl = SymbolicSystem([x], [x + u], inputs=[u]).close_loop({u: -k.symbol * x}, params=[k])
        >>> cl.rhs[0], cl.outputs
        (-k*x + x, {'u': -k*x})
        """
        law = {(sp.Symbol(k) if isinstance(k, str) else k): sp.sympify(v) for k, v in law.items()}
        bad = [k for k in law if k not in self.inputs]
        if bad:
            raise ValueError(f"law keys must be inputs of the system {self.inputs}, got {bad}")
        all_params = self.params + tuple(params)
        rhs = self.rhs.subs(law)
        outputs = {k: v.subs(law) for k, v in self.outputs.items()}
        for sym, expr in law.items():
            outputs.setdefault(str(sym), expr)
        return SymbolicSystem(
            self.states,
            rhs,
            inputs=[u for u in self.inputs if u not in law],
            params=all_params,
            kind=self.kind,
            time=self.time,
            outputs=outputs,
            name=self.name if name is None else name,
        )

    def subs(self, mapping: Mapping, *, name: str | None = None) -> SymbolicSystem:
        """Substitute values or expressions for parameters (they leave the parameter list).

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> s = SymbolicSystem([x], [-sp.Symbol("a") * x], params=[Parameter("a", 1.0, 0.0, 2.0)])
        >>> s.subs({"a": 2}).rhs[0]
        -2*x
        """
        mapping = {
            (self.parameter(k).symbol if isinstance(k, str) else k): sp.sympify(v)
            for k, v in mapping.items()
        }
        return SymbolicSystem(
            self.states,
            self.rhs.subs(mapping),
            inputs=self.inputs,
            params=[p for p in self.params if p.symbol not in mapping],
            kind=self.kind,
            time=self.time,
            outputs={k: v.subs(mapping) for k, v in self.outputs.items()},
            name=self.name if name is None else name,
        )

    def jacobians(self) -> tuple[sp.Matrix, sp.Matrix]:
        """Return the symbolic Jacobians ``(df/dx, df/du)``.

        Examples
        --------
        >>> import sympy as sp
        >>> x, u = sp.symbols("x u")
        >>> SymbolicSystem([x], [sp.sin(x) + u], inputs=[u]).jacobians()
        (Matrix([[cos(x)]]), Matrix([[1]]))
        """
        a = self.rhs.jacobian(sp.Matrix(self.states))
        b = self.rhs.jacobian(sp.Matrix(self.inputs)) if self.inputs else sp.zeros(self.n_states, 0)
        return a, b

    def linearize(
        self, x_eq, u_eq=None, params=None, t=0.0, *, require_equilibrium: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """Numeric Jacobians ``A = df/dx``, ``B = df/du`` at an operating point.

        Parameters
        ----------
        x_eq : array_like, shape (n,)
            State at which to linearise.
        u_eq : array_like, shape (n_inputs,), optional
            Input at which to linearise (zeros by default).
        params : mapping, optional
            Parameter values (defaults otherwise).
        t : float, optional
            Time (for time-varying systems).
        require_equilibrium : bool, optional
            Refuse a point that is not an equilibrium (``f = 0``, or ``f(x) = x`` in
            discrete time), where the Jacobians say nothing about stability; pass
            ``False`` to linearise there anyway.

        Returns
        -------
        A, B : numpy.ndarray
            Shapes ``(n, n)`` and ``(n, n_inputs)``.

        Raises
        ------
        ValueError
            If ``require_equilibrium`` and the point is not an equilibrium (the message
            gives the residual).

        Examples
        --------
        >>> import sympy as sp
        >>> th, w = sp.symbols("theta omega")
        >>> pend = SymbolicSystem([th, w], [w, -sp.sin(th) - w / 2])
        >>> pend.linearize([0, 0])[0]
        array([[ 0. ,  1. ],
               [-1. , -0.5]])
        >>> pend.linearize([1.0, 0])
        Traceback (most recent call last):
        ...
        ValueError: x_eq = [1.0, 0.0] (u_eq = []) is not an equilibrium: f = [0.0, -0.841...]; ...
        """
        a, b = self.jacobians()
        x_eq = finite_array(x_eq, "x_eq", shape=(self.n_states,))
        u_eq = (
            np.zeros(self.n_inputs)
            if u_eq is None
            else finite_array(u_eq, "u_eq", shape=(self.n_inputs,))
        )
        pvals = self.resolve_params(params)
        subs = dict(zip(self.states, x_eq, strict=True))
        subs.update(zip(self.inputs, u_eq, strict=True))
        subs.update({p.symbol: v for p, v in zip(self.params, pvals, strict=True)})
        subs[self.time] = t
        if require_equilibrium:
            f = _evaluate_matrix(sp.Matrix(self.rhs), subs, self.states).ravel()
            residual = f - x_eq if self.kind == "discrete" else f
            if not np.all(np.abs(residual) <= 1e-9 * (1.0 + np.abs(x_eq))):
                what = "f(x) - x" if self.kind == "discrete" else "f"
                raise ValueError(
                    f"x_eq = {x_eq.tolist()} (u_eq = {u_eq.tolist()}) is not an equilibrium: "
                    f"{what} = {np.round(residual, 12).tolist()}; the Jacobians there say nothing "
                    "about stability (pass require_equilibrium=False to linearise anyway)"
                )
        A = _evaluate_matrix(a, subs, self.states)
        B = _evaluate_matrix(b, subs, self.states).reshape(self.n_states, self.n_inputs)
        return A, B

    # ---------------------------------------------------------------- numeric
    @cached_property
    def _arg_symbols(self) -> tuple:
        return (self.time, *self.states, *self.inputs, *(p.symbol for p in self.params))

    def numeric_rhs(self) -> NumericFunction:
        """Return the numeric right-hand side ``f(t, x, u=None, p=None)``.

        ``x`` may be a single state ``(n,)`` or a batch ``(n, m)``; the result has
        the same shape. ``p`` is a mapping by name or a tuple in declaration order.

        Examples
        --------
        >>> import sympy as sp
        >>> x, y = sp.symbols("x y")
        >>> f = SymbolicSystem([x, y], [y, -x]).numeric_rhs()
        >>> f(0.0, [[1.0, 2.0], [0.0, 0.0]])
        array([[ 0.,  0.],
               [-1., -2.]])
        """
        return self._numeric_rhs

    @cached_property
    def _numeric_rhs(self) -> NumericFunction:
        return NumericFunction(self, list(self.rhs))

    def numeric_outputs(self) -> NumericFunction | None:
        """Return the numeric outputs ``y(t, x, u, p)`` (rows in ``outputs`` order), or None.

        Examples
        --------
        >>> import sympy as sp
        >>> x, u = sp.symbols("x u")
        >>> cl = SymbolicSystem([x], [u], inputs=[u]).close_loop({u: -2 * x})
        >>> cl.numeric_outputs()(0.0, [3.0])
        array([-6.])
        """
        return self._numeric_outputs

    @cached_property
    def _numeric_outputs(self) -> NumericFunction | None:
        if not self.outputs:
            return None
        return NumericFunction(self, list(self.outputs.values()))

    def numeric_jacobian(self) -> NumericFunction:
        """Return the numeric state Jacobian ``df/dx(t, x, u, p)`` for a single state.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> SymbolicSystem([x], [-x**3]).numeric_jacobian()(0.0, [2.0])
        array([[-12.]])
        """
        return self._numeric_jacobian

    @cached_property
    def _numeric_jacobian(self) -> NumericFunction:
        a, _ = self.jacobians()
        return NumericFunction(self, list(a), shape=a.shape)


def _evaluate_matrix(mat: sp.Matrix, subs: dict, states) -> np.ndarray:
    """Evaluate a symbolic matrix at a point, filling removable singularities.

    An entry such as the derivative of sin(x)/x at 0 (0/0 when substituted) is
    replaced by its iterated limit over the states.
    """
    out = np.empty(mat.shape)
    for idx in np.ndindex(*mat.shape):
        expr = mat[idx]
        value = expr.subs(subs)
        if not value.is_finite:
            value = expr.subs({k: v for k, v in subs.items() if k not in states})
            for sym in states:
                value = sp.limit(value, sym, subs[sym])
        try:
            out[idx] = float(value)
        except TypeError:
            out[idx] = np.nan  # not finite even as a limit
    return out


@dataclass
class NumericFunction:
    """A lambdified function of ``(t, x, u, p)`` with the package's shape convention.

    Built by :meth:`SymbolicSystem.numeric_rhs`; common subexpressions are
    eliminated once at build time.

    Examples
    --------
    >>> import sympy as sp
    >>> x = sp.Symbol("x")
    >>> f = SymbolicSystem([x], [x**2]).numeric_rhs()
    >>> f(0.0, [3.0])
    array([9.])
    """

    system: SymbolicSystem
    exprs: list
    shape: tuple | None = None
    _fn: object = field(init=False, repr=False)

    def __post_init__(self):
        args = self.system._arg_symbols
        # numpy version: works on batches (arrays) and is what callers may use directly
        self._fn = lambdify(args, self.exprs, modules="numpy")
        # math version: ~5x faster on Python floats, used for single states (the hot
        # path of a one-trajectory simulation); math raises OverflowError/ValueError
        # where numpy would return inf/nan, and callers treat both as non-finite.
        try:
            self._fn_scalar = lambdify(args, self.exprs, modules="math")
            probe = [0.3 + 0.1 * i for i in range(len(args))]
            self._fn_scalar(*probe)
        except (NameError, TypeError, AttributeError, KeyError):
            self._fn_scalar = None
        except (ArithmeticError, ValueError):
            pass  # the probe point is singular for this expression; the function exists
        self._n_out = len(self.exprs)

    @property
    def scalar(self):
        """The math-module function of the flat arguments ``(t, *x, *u, *p)``, or ``None``.

        About 5x faster than :attr:`flat` on Python floats (one point at a time), and
        ``None`` when the expressions need numpy. It raises ``ValueError`` or
        ``OverflowError`` where numpy would return NaN or inf.

        Examples
        --------
        >>> import sympy as sp
        >>> x = sp.Symbol("x")
        >>> SymbolicSystem([x], [-2 * x]).numeric_rhs().scalar(0.0, 1.5)
        [-3.0]
        """
        return self._fn_scalar

    @property
    def flat(self):
        """The numpy function of the flat arguments ``(t, *x, *u, *p)``: one value per expression.

        Examples
        --------
        >>> import sympy as sp
        >>> x, k = sp.symbols("x k")
        >>> SymbolicSystem([x], [-k * x], params=[Parameter(k, 2.0, 0.0, 5.0)]).numeric_rhs().flat(
        ...     0.0, 3.0, 2.0
        ... )
        [-6.0]
        """
        return self._fn

    def bind(self, u=None, p=None):
        """Return a fast ``g(t, x)`` with inputs and parameters fixed.

        ``u`` may be a constant array of shape ``(n_inputs,)`` (or ``(n_inputs, m)``
        for a batch); ``p`` a mapping by name or a resolved tuple. ``g`` takes
        numpy arrays only (it is the hot path of every simulation); for a single
        state it may raise ``OverflowError``, ``ValueError`` or
        ``ZeroDivisionError`` where numpy would give inf or nan.

        Examples
        --------
        >>> import sympy as sp
        >>> x, u = sp.symbols("x u")
        >>> g = SymbolicSystem([x], [-x + u], inputs=[u]).numeric_rhs().bind(u=[1.0])
        >>> g(0.0, np.array([0.0]))
        array([1.])
        """
        sysm = self.system
        pvals = p if isinstance(p, tuple) else sysm.resolve_params(p)
        uvals: tuple = ()
        if sysm.n_inputs:
            if u is None:
                uvals = (0.0,) * sysm.n_inputs
            else:
                uarr = np.asarray(u, dtype=float)
                if uarr.shape[:1] != (sysm.n_inputs,):
                    raise ValueError(
                        f"u must have {sysm.n_inputs} entries along its first axis, "
                        f"got shape {uarr.shape}"
                    )
                uvals = tuple(uarr)
        fn, n_out, shape = self._fn, self._n_out, self.shape
        fn_scalar = self._fn_scalar
        extra = uvals + tuple(float(v) for v in pvals)
        scalar_ok = fn_scalar is not None and all(np.ndim(v) == 0 for v in uvals)
        extra_scalar = tuple(float(v) for v in extra) if scalar_ok else extra

        def g(t, x):
            if x.ndim == 1:
                if scalar_ok:
                    out = np.array(fn_scalar(float(t), *x.tolist(), *extra_scalar), dtype=float)
                else:
                    out = np.array(fn(t, *x, *extra), dtype=float)
            else:
                vals = fn(t, *x, *extra)
                out = np.empty((n_out,) + x.shape[1:])
                for i, v in enumerate(vals):
                    out[i] = v
            if shape is not None:
                out = out.reshape(shape + out.shape[1:])
            return out

        return g

    def __call__(self, t, x, u=None, p=None):
        """Evaluate at time ``t`` and state(s) ``x``; see the class docstring."""
        x = np.asarray(x, dtype=float)
        n = self.system.n_states
        if x.ndim not in (1, 2) or x.shape[0] != n:
            raise ValueError(f"x must have shape ({n},) or ({n}, m), got {x.shape}")
        return self.bind(u, p)(t, x)
