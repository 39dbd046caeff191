import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, v, u, c, k = sp.symbols("x v u c k")


def cart():
    return SymbolicSystem(
        [x, v], [v, -c * v + u], inputs=[u], params=[Parameter(c, 0.5, 0.0, 2.0)], name="cart"
    )


def test_parameter_metadata_and_validation():
    p = Parameter("gamma", 1.0, 0.01, 1.99, description="adaptation gain")
    assert p.symbol == sp.Symbol("gamma")
    assert p.step == pytest.approx(0.0198)
    assert p.validate(1.5) == 1.5
    assert p.validate(2.5) == 2.5  # the range bounds the slider, not the API
    strict = Parameter("gamma", 1.0, 0.01, 1.99, strict=True)
    with pytest.raises(ValueError, match=r"gamma must be in \[0.01, 1.99\], got 2.5"):
        strict.validate(2.5)
    for q in (p, strict):
        with pytest.raises(ValueError, match="gamma must be finite"):
            q.validate(float("nan"))


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("a", 3.0, 0.0, 1.0), "default of parameter a must be in"),
        (("a", 0.5, 1.0, 0.0), r"low \(1\) must be < high \(0\)"),
        (("a", 0.5, 0.0, 1.0, -0.1), "step of parameter a must be in"),
        (("a", float("nan"), 0.0, 1.0), "default of parameter a must be finite"),
        ((3, 0.5, 0.0, 1.0), "symbol must be a sympy Symbol"),
    ],
)
def test_parameter_rejects_bad_metadata(args, match):
    with pytest.raises(ValueError, match=match):
        Parameter(*args)


def test_numeric_rhs_single_and_batch_agree_with_sympy():
    sys_ = cart()
    f = sys_.numeric_rhs()
    out = f(0.0, [1.0, 2.0], u=[0.5], p={"c": 1.5})
    assert np.allclose(out, [2.0, -1.5 * 2.0 + 0.5])
    batch = np.array([[1.0, -1.0, 0.0], [2.0, 0.5, 3.0]])
    outb = f(0.0, batch, u=[0.5], p={"c": 1.5})
    assert outb.shape == (2, 3)
    for j in range(3):
        expected = [
            float(e) for e in sys_.rhs.subs({x: batch[0, j], v: batch[1, j], u: 0.5, c: 1.5})
        ]
        assert np.allclose(outb[:, j], expected)


def test_batch_with_constant_entry_broadcasts():
    # dv/dt = 1 is a constant: the batch result must still have one column per state
    s = SymbolicSystem([x, v], [v, sp.Integer(1)])
    out = s.numeric_rhs()(0.0, np.zeros((2, 4)))
    assert out.shape == (2, 4)
    assert np.all(out[1] == 1.0)


def test_scalar_path_matches_numpy_path_for_transcendental_rhs():
    s = SymbolicSystem([x, v], [sp.sin(x) * sp.exp(-v), sp.atan2(v, x) + sp.sqrt(x**2 + 1)])
    f = s.numeric_rhs()
    pt = np.array([0.7, -0.3])
    single = f(0.0, pt)
    batch = f(0.0, pt[:, None])[:, 0]
    assert np.allclose(single, batch, rtol=1e-14)


def test_close_loop_substitutes_and_records_control_as_output():
    kp = Parameter(k, 2.0, 0.0, 5.0)
    cl = cart().close_loop({u: -k * x}, params=[kp])
    assert cl.inputs == ()
    assert sp.simplify(cl.rhs[1] - (-c * v - k * x)) == 0
    assert sp.simplify(cl.outputs["u"] - (-k * x)) == 0
    assert [p.name for p in cl.params] == ["c", "k"]


def test_close_loop_rejects_non_inputs():
    with pytest.raises(ValueError, match="law keys must be inputs"):
        cart().close_loop({x: 0})


def test_unknown_symbols_are_reported_with_assumption_hint():
    with pytest.raises(ValueError, match="neither states, inputs, parameters nor time: b"):
        SymbolicSystem([x], [-sp.Symbol("b") * x])
    xr = sp.Symbol("x", real=True)
    with pytest.raises(ValueError, match="share a name with a declared symbol"):
        SymbolicSystem([x], [-xr])


def test_shape_and_kind_errors():
    with pytest.raises(ValueError, match="one entry per state"):
        SymbolicSystem([x, v], [v])
    with pytest.raises(ValueError, match="kind must be one of"):
        SymbolicSystem([x], [x], kind="hybrid")
    with pytest.raises(ValueError, match="duplicates"):
        SymbolicSystem([x, x], [x, x])
    with pytest.raises(ValueError, match=r"x must have shape \(2,\) or \(2, m\)"):
        cart().numeric_rhs()(0.0, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="unknown parameter"):
        cart().resolve_params({"d": 1.0})
    assert cart().resolve_params({"c": 3.0})[-1] == 3.0  # past the slider: allowed
    with pytest.raises(ValueError, match="c must be finite"):
        cart().resolve_params({"c": float("nan")})


def test_linearize_pendulum_and_jacobian():
    th, w = sp.symbols("theta omega")
    b = Parameter("b", 0.5, 0.0, 2.0)
    pend = SymbolicSystem([th, w], [w, -sp.sin(th) - b.symbol * w], params=[b])
    A, B = pend.linearize([np.pi, 0.0], params={"b": 1.0})
    assert np.allclose(A, [[0, 1], [1, -1]])
    assert B.shape == (2, 0)
    J = pend.numeric_jacobian()(0.0, [0.0, 0.0], p={"b": 1.0})
    assert np.allclose(J, [[0, 1], [-1, -1]])


def test_subs_removes_parameter():
    s = cart().subs({"c": 1})
    assert s.params == ()
    assert s.rhs[1] == -v + u


def test_states_named_like_cse_temporaries_evaluate_correctly():
    # sympy < 1.13 used x0, x1, ... for CSE temporaries, shadowing states named x1, x2
    x0, x1, x2 = sp.symbols("x0 x1 x2")
    r2 = x1**2 + x2**2
    s = SymbolicSystem(
        [x1, x2],
        [(x1**2 * (x2 - x1) + x2**5) / r2, x2**2 * (x0 + x2) / r2],
        params=[Parameter(x0, 1.0, 0.0, 2.0)],
    )
    f = s.numeric_rhs()
    assert np.allclose(f(0.0, [1.0, 0.0]), [-1.0, 0.0])
    assert np.allclose(f(0.0, np.array([[1.0], [0.0]]))[:, 0], [-1.0, 0.0])
    assert np.allclose(f(0.0, [1.0, 2.0]), [(1.0 + 32.0) / 5.0, 4.0 * 3.0 / 5.0])


def test_parameter_named_like_the_time_symbol_is_rejected():
    with pytest.raises(ValueError, match=r"two roles.*\['k'\]"):
        SymbolicSystem([x], [-k * x], params=[Parameter(k, 1.0, 0.0, 2.0)], kind="discrete")
    with pytest.raises(ValueError, match=r"two roles.*\['x'\]"):
        SymbolicSystem([x], [x], inputs=[sp.Symbol("x", real=True)])


def test_linearize_fills_removable_singularities_with_limits():
    # xdot = sin(x)/x - 1 + v, vdot = -v: the Jacobian entry d/dx (sin x / x) is 0/0 at x = 0
    s = SymbolicSystem([x, v], [sp.sin(x) / x - 1 + v, -v])
    A, _ = s.linearize([0.0, 0.0])
    assert np.allclose(A, [[0.0, 1.0], [0.0, -1.0]])
    A1, _ = s.linearize([1.0, 0.0], require_equilibrium=False)  # (1, 0) is no equilibrium
    assert np.isclose(A1[0, 0], np.cos(1.0) - np.sin(1.0))
    with pytest.raises(ValueError, match=r"not an equilibrium: f = \[-0.158"):
        s.linearize([1.0, 0.0])


def test_linearize_checks_discrete_equilibria_as_fixed_points():
    d = SymbolicSystem([x], [x / 2 + 1], kind="discrete")  # fixed point x = 2
    assert np.allclose(d.linearize([2.0])[0], [[0.5]])
    with pytest.raises(ValueError, match=r"f\(x\) - x = \[1.0\]"):
        d.linearize([0.0])


def test_min_max_laws_evaluate_on_batches():
    # a saturated law: sympy <= 1.13.0 printed Min/Max so that arrays failed
    lim = Parameter("L", 3.0, 0.5, 10.0)
    s = SymbolicSystem([x], [sp.Max(-lim.symbol, sp.Min(lim.symbol, -10 * x))], params=[lim])
    f = s.numeric_rhs()
    assert np.allclose(f(0.0, np.array([[0.5, 0.1, -1.0]])), [[-3.0, -1.0, 3.0]])
    assert np.allclose(f(0.0, [0.5]), [-3.0])
