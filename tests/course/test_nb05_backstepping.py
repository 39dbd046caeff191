import dataclasses

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import Parameter
from nlctrl_helpers.course.nb05_backstepping.backstepping import (
    NOTES_GAINS,
    NOTES_T_FINAL,
    NOTES_X0,
    backstep_chain,
    design_backstepping,
    saturate,
    toy_design,
)

XI = sp.Symbol("xi", real=True)
ETA, NU, Z = sp.symbols("eta nu z", real=True)
K1, K2 = sp.symbols("k1 k2", positive=True)


def is_zero(expr):
    return sp.simplify(expr) == 0


# ------------------------------------------------------------------ the notes' toy example
def test_toy_design_matches_the_hand_derivation():
    d = toy_design()
    assert (d.xi, d.eta, d.nu, d.z, d.k1, d.k2) == (XI, ETA, NU, Z, K1, K2)
    phi = -(XI**4) - sp.sin(XI) - K1 * XI
    assert is_zero(d.phi - phi)
    assert is_zero(d.V1dot + K1 * XI**2)
    assert is_zero(d.z_expr - (ETA + XI**4 + sp.sin(XI) + K1 * XI))
    assert is_zero(d.xi_dot_z - (Z - K1 * XI))
    assert is_zero(d.z_dot_z - (NU + (4 * XI**3 + sp.cos(XI) + K1) * (Z - K1 * XI)))
    # the corrected (4.33): -k2 z, not -k2 nu
    law_z = -XI - (4 * XI**3 + sp.cos(XI) + K1) * (Z - K1 * XI) - K2 * Z
    assert is_zero(d.law_z - law_z)
    assert is_zero(d.law - law_z.subs(Z, d.z_expr))
    assert d.Vdot == -K1 * XI**2 - K2 * Z**2
    assert d.A_z == sp.Matrix([[-K1, 1], [-1, -K2]])
    assert d.equilibrium == (0, 0)


def test_toy_vdot_before_the_law_is_the_notes_rearrangement():
    d = toy_design()
    rearranged = -K1 * XI**2 + Z * (XI + (4 * XI**3 + sp.cos(XI) + K1) * (Z - K1 * XI) + NU)
    assert is_zero(d.Vdot_nu - rearranged)


@pytest.fixture(scope="module")
def toy_checks():
    """``toy_design().verify()`` once for the module (each run proves nine identities)."""
    return toy_design().verify()


def test_toy_verify_all_steps_hold(toy_checks):
    checks = toy_checks
    assert set(checks) == {
        *("virtual_loop", "V1dot", "xi_dot", "z_dot", "Vdot", "law"),
        *("chain_z_dynamics", "chain_Vdot", "chain_inverse"),
    }
    assert all(checks.values()), {k: str(v) for k, v in checks.items() if not v}


def test_toy_initial_control_effort_by_hand():
    xi0, eta0 = NOTES_X0
    k1 = k2 = 5.0
    z0 = eta0 + xi0**4 + np.sin(xi0) + k1 * xi0
    nu0 = -xi0 - (4 * xi0**3 + np.cos(xi0) + k1) * (z0 - k1 * xi0) - k2 * z0
    cl = toy_design().closed_loop()
    out = cl.numeric_outputs()(0.0, list(NOTES_X0), p=NOTES_GAINS)
    assert out[list(cl.outputs).index("nu")] == pytest.approx(nu0, rel=1e-12)
    assert nu0 == pytest.approx(-671.46, abs=0.01)


def hand_closed_loop(t, x, k1=5.0, k2=5.0):
    """The notes' closed loop written out in numpy, independent of sympy."""
    xi, eta = x
    z = eta + xi**4 + np.sin(xi) + k1 * xi
    nu = -xi - (4 * xi**3 + np.cos(xi) + k1) * (z - k1 * xi) - k2 * z
    return [xi**4 + np.sin(xi) + eta, nu]


def test_exact_response_matches_a_tight_independent_integration():
    t = np.linspace(0.0, NOTES_T_FINAL, 51)
    exact = toy_design().exact_response(NOTES_X0, t, NOTES_GAINS)
    sol = solve_ivp(
        hand_closed_loop,
        (0, NOTES_T_FINAL),
        NOTES_X0,
        t_eval=t,
        rtol=1e-12,
        atol=1e-12,
        method="DOP853",
    )
    assert np.allclose(exact, sol.y, atol=1e-8)
    assert np.allclose(exact[:, 0], NOTES_X0, rtol=1e-14)


def test_simulated_closed_loop_matches_the_matrix_exponential():
    d = toy_design()
    cl = d.closed_loop()
    tr = simulate(cl, NOTES_X0, NOTES_T_FINAL, NOTES_GAINS)
    assert tr.ok
    exact = d.exact_response(NOTES_X0, tr.t, NOTES_GAINS)
    assert np.max(np.abs(tr.x - exact)) < 5e-5  # default rtol=1e-8: errors grow in the transient
    tight = simulate(cl, NOTES_X0, tr.t, NOTES_GAINS, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(tight.x - exact)) < 1e-8
    # in (xi, z) the closed loop is linear: z(t) = expm(A t) z(0)
    A = np.array([[-5.0, 1.0], [-1.0, -5.0]])
    w0 = d.to_z(NOTES_X0, NOTES_GAINS)
    w_end = expm(A * NOTES_T_FINAL) @ w0
    assert tr["z"][-1] == pytest.approx(w_end[1], abs=1e-9)
    # V decreases and obeys Vdot = -k1 xi^2 - k2 z^2 (integrated with the trapezoid rule)
    V = tr["V"]
    assert np.all(np.diff(V) < 0)
    vdot = -5.0 * tr["xi"] ** 2 - 5.0 * tr["z"] ** 2
    integral = np.concatenate([[0.0], np.cumsum((vdot[1:] + vdot[:-1]) / 2 * np.diff(tr.t))])
    assert np.allclose(V - V[0], integral, atol=2e-3 * V[0])


def test_gains_enter_xi_symmetrically():
    d = toy_design()
    s = sp.Symbol("s")
    charpoly = (s * sp.eye(2) - d.A_z).det()
    assert is_zero(charpoly - (s**2 + (K1 + K2) * s + 1 + K1 * K2))
    cl = d.closed_loop()
    a = simulate(cl, NOTES_X0, 2.0, {"k1": 1.0, "k2": 4.0})
    b = simulate(cl, NOTES_X0, 2.0, {"k1": 4.0, "k2": 1.0})
    assert np.allclose(a["xi"], b["xi"], atol=1e-7)
    assert np.allclose(a["nu"], b["nu"], rtol=1e-6, atol=1e-5)
    # eta = xi' - f(xi) follows xi; only z = xi' + k1 xi tells the two designs apart
    assert np.allclose(a["eta"], b["eta"], atol=1e-6)
    assert not np.allclose(a["z"], b["z"], atol=1e-2)


# ------------------------------------------------------------------ the general design (4.6.2)
A_PARAM = sp.Symbol("a", real=True)
F_CASES = [
    XI**2,
    XI * sp.sin(XI),
    sp.exp(XI) - 1,
    XI**3 - XI,
    XI * sp.Abs(XI),  # C1 but not C2
    A_PARAM * XI**2,
]


@pytest.mark.parametrize("f", F_CASES, ids=str)
def test_general_design_on_several_f(f):
    d = design_backstepping(f, XI)
    assert all(d.verify().values())
    phi = -f - K1 * XI
    phidot = sp.diff(phi, XI) * (f + ETA)
    corrected = -XI + phidot - K2 * (ETA - phi)
    printed = -XI - phidot - K2 * (ETA - phi)  # notes 4.6.2 as printed
    assert is_zero(d.law - corrected)
    assert not is_zero(d.law - printed)
    assert d.Vdot == -K1 * XI**2 - K2 * Z**2


def test_general_design_with_numeric_gains_is_exact():
    d = design_backstepping(XI**2, XI, k1=2, k2=0.5)
    assert d.k1 == 2 and d.k2 == sp.Rational(1, 2)
    assert d.phi == -(XI**2) - 2 * XI
    assert d.Vdot == -2 * XI**2 - Z**2 / 2
    assert d.closed_loop().params == ()


def test_nonzero_f0_moves_the_equilibrium():
    d = design_backstepping(sp.cos(XI), XI)
    assert d.equilibrium == (0, -1)
    cl = d.closed_loop()
    assert cl.numeric_rhs()(0.0, [0.0, 0.0], p={"k1": 2.0, "k2": 2.0})[0] == pytest.approx(1.0)
    assert np.allclose(cl.numeric_rhs()(0.0, [0.0, -1.0], p={"k1": 2, "k2": 2}), 0.0)
    tr = simulate(cl, [0.5, 0.5], 10.0, {"k1": 2.0, "k2": 2.0})
    assert np.allclose(tr.x[:, -1], [0.0, -1.0], atol=1e-6)


def test_model_parameters_need_a_parameter():
    d = design_backstepping(A_PARAM * XI**2, XI)
    with pytest.raises(ValueError, match="model parameter a needs a Parameter"):
        d.closed_loop()
    cl = d.closed_loop([Parameter(A_PARAM, 1.0, -2.0, 2.0)])
    assert [p.name for p in cl.params] == ["k1", "k2", "a"]
    tr = simulate(cl, [1.0, 0.0], 3.0, {"a": -1.5})
    exact = d.exact_response([1.0, 0.0], tr.t, {"k1": 5, "k2": 5, "a": -1.5})
    assert np.max(np.abs(tr.x - exact)) < 1e-7
    with pytest.raises(ValueError, match="does not use: \\['b'\\]"):
        d.closed_loop([Parameter(A_PARAM, 1.0, -2.0, 2.0), Parameter("b", 1.0, 0.0, 2.0)])


def test_design_rejects_bad_input():
    with pytest.raises(ValueError, match=r"k1 must be in \(0, inf\), got -1"):
        design_backstepping(XI**2, XI, k1=-1)
    with pytest.raises(ValueError, match=r"k2 must be in \(0, inf\), got 0"):
        design_backstepping(XI**2, XI, k2=0)
    with pytest.raises(ValueError, match="k1 must be a positive gain"):
        design_backstepping(XI**2, XI, k1=sp.Symbol("k1", negative=True))
    with pytest.raises(ValueError, match="f must be a function of xi .* uses \\['eta'\\]"):
        design_backstepping(XI + ETA, XI)
    with pytest.raises(ValueError, match="four different symbols"):
        design_backstepping(XI**2, XI, eta=XI)
    with pytest.raises(ValueError, match="xi must be a sympy Symbol"):
        design_backstepping(XI**2, 3)


def test_exact_response_needs_gain_values():
    with pytest.raises(ValueError, match="needs values for k2"):
        toy_design().exact_response(NOTES_X0, [0.0, 1.0], {"k1": 5.0})


# ------------------------------------------------------------------ recursive backstepping
X1, X2, X3, U = sp.symbols("x1 x2 x3 u", real=True)
CHAIN_FS = [X1**2, sp.sin(X1) * X2, X1 * X3]


def test_chain_z_dynamics_and_vdot():
    c = backstep_chain(CHAIN_FS, [X1, X2, X3], U)
    k = sp.symbols("k1:4", positive=True)
    assert c.gains == k
    assert c.A_z == sp.Matrix([[-k[0], 1, 0], [-1, -k[1], 1], [0, -1, -k[2]]])
    assert all(c.verify().values())
    assert c.Vdot == -sum(ki * zi**2 for ki, zi in zip(k, c.z_symbols, strict=True))
    # first virtual control cancels f1 and adds -k1 x1
    assert is_zero(c.alphas[0] - (-(X1**2) - k[0] * X1))
    # z2 dynamics by hand: z2' = -z1 - k2 z2 + z3
    zx = sp.Matrix(c.z)
    z2dot = (zx.jacobian([X1, X2, X3]) * c.closed_loop_rhs)[1]
    assert is_zero(sp.expand(z2dot - (-c.z[0] - k[1] * c.z[1] + c.z[2])))


def test_chain_simulation_matches_exact_and_v_decreases():
    c = backstep_chain(CHAIN_FS, [X1, X2, X3], U, gains=[2, 3, 4])
    x0 = [0.8, -0.5, 0.3]
    tr = simulate(c.closed_loop(), x0, 4.0)
    assert tr.ok
    exact = c.exact_response(x0, tr.t)
    assert np.max(np.abs(tr.x - exact)) < 1e-7
    assert np.all(np.diff(tr["V"]) < 0)
    # V(t) <= V(0) exp(-2 k_min t)
    assert np.all(tr["V"] <= tr["V"][0] * np.exp(-2 * 2 * tr.t) * (1 + 1e-6))
    z = c.to_z(tr.x)
    assert np.allclose(c.from_z(z), tr.x, atol=1e-12)
    assert np.allclose(z, np.vstack([tr["z1"], tr["z2"], tr["z3"]]), atol=1e-12)


def test_two_state_chain_is_the_general_design():
    f = XI**3
    d = design_backstepping(f, XI)
    c = backstep_chain([f, 0], [XI, ETA], NU)
    assert is_zero(c.law - d.law)
    assert is_zero(c.z[1] - d.z_expr)


def test_one_state_chain_is_feedback_linearisation():
    c = backstep_chain([X1**3], [X1], U, gains=[3])
    assert is_zero(c.law - (-(X1**3) - 3 * X1))


def test_chain_rejects_non_strict_feedback_and_bad_lengths():
    with pytest.raises(ValueError, match="fs\\[1\\] may use x1, x2 only .* uses x3"):
        backstep_chain([X1, X3, 0], [X1, X2, X3], U)
    with pytest.raises(ValueError, match="fs\\[0\\] may use x1 only .* uses u"):
        backstep_chain([U, 0], [X1, X2], U)
    with pytest.raises(ValueError, match="one entry per state \\(2\\), got 1"):
        backstep_chain([X1], [X1, X2], U)
    with pytest.raises(ValueError, match="gains must have one entry per state"):
        backstep_chain([X1, 0], [X1, X2], U, gains=[1])
    with pytest.raises(ValueError, match="u must not be one of the states"):
        backstep_chain([X1, 0], [X1, X2], X2)
    with pytest.raises(ValueError, match=r"gains\[1\] must be in \(0, inf\)"):
        backstep_chain([X1, 0], [X1, X2], U, gains=[1, -2])


def test_to_z_checks_shapes():
    c = backstep_chain([X1, 0], [X1, X2], U, gains=[1, 1])
    with pytest.raises(ValueError, match="x must have shape \\(2,\\)"):
        c.to_z([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="z must have shape \\(2,\\)"):
        c.from_z([[1.0], [2.0], [3.0]])


# ------------------------------------------------------------------ saturation
def test_saturate_clips_and_keeps_small_values():
    law = saturate(-10 * XI, 3)
    assert law.subs(XI, 2) == -3 and law.subs(XI, -2) == 3
    assert law.subs(XI, sp.Rational(1, 10)) == -1
    with pytest.raises(ValueError, match=r"limit must be in \(0, inf\)"):
        saturate(XI, 0)


def test_saturated_toy_escapes_below_the_peak_effort():
    d = toy_design(k1=5, k2=5)
    u_max = sp.Symbol("u_max", positive=True)
    sat = d.open_loop().close_loop(
        {d.nu: saturate(d.law, u_max)}, params=[Parameter(u_max, 800.0, 10.0, 2000.0)]
    )
    peak = np.abs(simulate(d.closed_loop(), NOTES_X0, 5.0)["nu"]).max()
    assert 700 < peak < 800
    assert simulate(sat, NOTES_X0, 5.0, {"u_max": float(np.ceil(peak))}).ok
    low = simulate(sat, NOTES_X0, 5.0, {"u_max": 300.0})
    assert low.status == "escaped" and low.t_escape < 0.1


def test_exact_response_uniform_and_irregular_grids_agree():
    d = toy_design()
    t_uniform = np.linspace(0.5, 3.0, 251)
    t_irregular = np.sort(np.concatenate([t_uniform[::10], [0.51, 1.234567]]))
    a = d.exact_response(NOTES_X0, t_uniform, NOTES_GAINS)
    b = d.exact_response(NOTES_X0, t_irregular, NOTES_GAINS)
    assert np.allclose(a[:, ::10], b[:, np.isin(t_irregular, t_uniform[::10])], atol=1e-12)
    A = np.array([[-5.0, 1.0], [-1.0, -5.0]])
    w0 = d.to_z(NOTES_X0, NOTES_GAINS)
    one_by_one = np.column_stack([expm(A * ti) @ w0 for ti in t_uniform])
    assert np.allclose(d.to_z(a, NOTES_GAINS), one_by_one, rtol=1e-12, atol=1e-12)


def test_default_closed_loop_is_built_once():
    d = toy_design()
    assert d.closed_loop() is d.closed_loop()
    assert d.chain.closed_loop() is d.chain.closed_loop()
    custom = d.closed_loop([Parameter(K1, 1.0, 0.0, 2.0)])
    assert custom is not d.closed_loop() and custom.parameter("k1").high == 2.0


def test_identity_shortcut_falls_back_to_the_full_check():
    from nlctrl_helpers.course.nb05_backstepping.backstepping import _check_identity

    quick = _check_identity(XI * (XI + 1), XI**2 + XI, (XI,), 5.0)  # expands to 0: a proof
    assert quick.holds and quick.method == "symbolic"
    trig = _check_identity(sp.sin(XI) ** 2 + sp.cos(XI) ** 2, 1, (XI,), 5.0)  # needs simplify
    assert trig.holds
    matrix = _check_identity(sp.Matrix([XI * (XI + 1), 1]), sp.Matrix([XI**2 + XI, 1]), (XI,), 5.0)
    assert matrix.holds
    wrong = _check_identity(sp.Matrix([XI, 1]), sp.Matrix([XI, 2]), (XI,), 5.0)
    assert not wrong.holds


def test_saturate_is_the_clipped_law():
    u_max = sp.Symbol("u_max", positive=True)
    law = toy_design().law
    args = (XI, ETA, K1, K2, u_max)
    fast = sp.lambdify(args, saturate(law, u_max))
    clipped = sp.lambdify(args, sp.Max(-u_max, sp.Min(u_max, law)))
    rng = np.random.default_rng(0)
    for xi, eta, level in zip(
        rng.uniform(-2, 2, 50), rng.uniform(-10, 10, 50), rng.uniform(1, 500, 50), strict=True
    ):
        assert fast(xi, eta, 5.0, 5.0, level) == clipped(xi, eta, 5.0, 5.0, level)
    assert saturate(5, 3) == 3 and saturate(-5, 3) == -3
    assert saturate(sp.Rational(1, 2), 3) == sp.Rational(1, 2)


# --------------------------------------------------------------------------- no fake proofs
def _not_proved(check):
    return not check.holds and check.method == "numeric" and check.counterexample


def test_each_verify_step_compares_independent_expressions():
    d = toy_design()
    flipped_law = d.law + 2 * d.k2 * d.z_expr  # the -k2 z term with the wrong sign
    wrong_phi = d.phi + 2 * d.k1 * d.xi  # the -k1 xi term with the wrong sign
    wrong = {
        "virtual_loop": dataclasses.replace(d, phi=wrong_phi),
        "V1dot": dataclasses.replace(d, phi=wrong_phi),
        "xi_dot": dataclasses.replace(d, xi_dot_z=d.z + d.k1 * d.xi),
        "z_dot": dataclasses.replace(d, z_dot_z=d.nu + d.z_dot_z),
        "Vdot": dataclasses.replace(d, law=flipped_law),
        "law": dataclasses.replace(d, law=flipped_law),
    }
    for step, design in wrong.items():
        assert _not_proved(design.verify()[step]), step
    # a wrong design fails only the steps that use what was changed
    v1dot = design.verify()["V1dot"]
    assert v1dot.holds and v1dot.method == "symbolic"


def test_each_chain_verify_step_fails_for_a_wrong_design():
    c = toy_design().chain
    z2 = c.z_symbols[1]
    flipped = dataclasses.replace(c, law=c.law + 2 * c.gains[1] * c.z[1]).verify()
    assert _not_proved(flipped["z_dynamics"])
    assert _not_proved(flipped["Vdot"])
    assert _not_proved(
        dataclasses.replace(c, Vdot=c.Vdot + 2 * c.gains[1] * z2**2).verify()["Vdot"]
    )
    wrong_z = (c.z[0], c.states[1] + c.alphas[0])
    assert _not_proved(dataclasses.replace(c, z=wrong_z).verify()["inverse"])


def test_a_proved_step_reports_a_real_spot_check(toy_checks):
    check = toy_checks["Vdot"]
    assert check.method == "symbolic" and check.n_points > 0
    assert "numeric spot check agrees" in check.message
