"""Issue 18: honest simulation, one test per failure class, plus a seeded property sweep.

No timings and no step counts are asserted (see benchmarks/ for those).
"""

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.simulation import simulate, simulate_batch
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, y, u = sp.symbols("x y u")


# ------------------------------------------------------------ 1: escape / divergence / transient
def test_finite_escape_divergence_and_large_transient_are_told_apart():
    esc = simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0)
    assert esc.status == "escaped" and esc.t_escape == pytest.approx(1.0, rel=1e-5)
    div = simulate(SymbolicSystem([x], [x]), [1.0], 20.0)
    assert div.status == "diverged" and div.t_escape is None
    # t_bound is the end of the first step past the bound: after ln(1e6), within a step
    assert np.log(1e6) <= div.t_bound <= np.log(1e6) + 1.0
    assert "escape_norm=1e+06" in div.message
    # converges, but |x1| peaks at 2.5e6 (past escape_norm = 1e6): not a failure
    big = SymbolicSystem([x, y], [-x + 1e7 * y, -2 * y])
    tr = simulate(big, [0.0, 1.0], 8.0)
    exact = 1e7 * (np.exp(-tr.t) - np.exp(-2 * tr.t))
    assert tr.ok and "large transient" in tr.message
    assert np.max(np.abs(tr.x[0] - exact)) <= 10 * (1e-10 + 1e-8 * 2.5e6)


def test_batch_classifies_each_run():
    s = SymbolicSystem([x], [x**2 - 1])
    tr = simulate_batch(s, [[-2.0, 0.5, 2.0]], 3.0)
    assert tr.run_status.tolist() == ["ok", "ok", "escaped"]
    assert tr.t_escape[2] == pytest.approx(np.log(3) / 2, rel=1e-4)
    lin = simulate_batch(SymbolicSystem([x], [x]), [[1.0, -1e-3]], 20.0)
    assert lin.run_status.tolist() == ["diverged", "ok"] and lin.status == "diverged"


# ------------------------------------------------------------------------ 2: "ok" is accurate
@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA"])
def test_ok_means_within_tolerance_on_a_badly_scaled_run(method):
    # two states 1e6 apart in scale, loose tolerances: either accurate, or it says so
    A = np.array([[-0.1, 1e6], [-1e-6, -0.1]])
    sysm = SymbolicSystem([x, y], list(sp.Matrix(A) * sp.Matrix([x, y])))
    x0 = np.array([0.0, 1.0])
    tr = simulate(sysm, x0, 30.0, method=method, rtol=1e-4, atol=1e-9)
    exact = np.array([scipy.linalg.expm(A * t) @ x0 for t in tr.t]).T
    tol = 10 * (1e-9 + 1e-4 * np.abs(exact).max(axis=1))
    if tr.ok:
        assert np.all(np.abs(tr.x - exact).max(axis=1) <= tol)
    else:
        assert tr.status in ("inaccurate", "budget") and tr.message


# -------------------------------------------------------------- 3: per-run error and status
def test_batch_run_does_not_depend_on_the_rest_of_the_batch():
    s = SymbolicSystem([x, y], [y, -x - 0.1 * y])
    X0 = np.random.default_rng(5).uniform(-1e3, 1e3, (2, 400))
    X0[:, 0] = [1e-3, 0.0]
    alone = simulate_batch(s, X0[:, :1], 10.0)
    many = simulate_batch(s, X0, 10.0)
    assert np.allclose(alone.x[:, 0], many.x[:, 0], rtol=0, atol=1e-12)


def test_one_failing_run_does_not_stop_the_others_and_budget_leaves_runs_unfinished():
    s = SymbolicSystem([x], [-sp.sqrt(x) - 0.5 + 0 * x])
    tr = simulate_batch(s, [[0.01, 4.0, 9.0]], 2.0)
    assert tr.run_status.tolist()[0] == "error" and tr.run_status.tolist()[1:] == ["ok", "ok"]
    assert "run 0" in tr.message
    stiff = SymbolicSystem([x, y], [y, -1e4 * x - 1e2 * y])
    tb = simulate_batch(stiff, np.ones((2, 3)), 100.0, max_steps=20)
    assert tb.status == "budget" and set(tb.run_status) == {"unfinished"}
    assert tb.escaped.tolist() == [None, None, None]  # neither escaped nor not
    assert np.all(tb.t_reached < 100.0)


# ------------------------------------------------------------------ 4: NaN, stiffness, budget
def test_nan_from_the_input_or_rhs_is_named_at_once():
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    tr = simulate(plant, [1.0], 5.0, u=lambda t, s: [np.nan])
    assert tr.status == "error" and "u(t, x)" in tr.message and "t=0" in tr.message
    late = simulate(plant, [1.0], 5.0, u=lambda t, s: [np.nan if t > 1 else 0.0])
    assert late.status == "error" and "u(t, x)" in late.message
    boom = simulate(plant, [1.0], 5.0, u=lambda t, s: 1 / 0)
    assert boom.status == "error" and "ZeroDivisionError" in boom.message


def test_stiff_problem_switches_to_radau_and_says_so():
    k = 1e5  # huge gains: the explicit step is held at 2.8/sqrt(k)... for 1e4 s
    s = SymbolicSystem([x, y], [y, -k * x - 2 * np.sqrt(k) * y])
    tr = simulate(s, [1.0, 0.0], 1e4)
    assert tr.ok and tr.method == "Radau" and "stiff" in tr.message


def test_budget_message_says_what_to_change():
    osc = SymbolicSystem([x, y], [y, -x])
    tr = simulate(osc, [1.0, 0.0], 1e9, max_steps=500)
    assert tr.status == "budget" and "max_steps" in tr.message and "max_wall" in tr.message


# ------------------------------------------------------------------------- 6: input holes
k1 = Parameter("k1", 1.0, 0.0, 5.0)
SYS = SymbolicSystem([x], [-k1.symbol * x], params=[k1])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t": (5, 0)}, "t_final > t0"),
        ({"t": (0, -1)}, "t_final > t0"),
        ({"t": (0, 0)}, "t_final > t0"),
        ({"params": [1.0]}, "params must be a mapping"),
        ({"rtol": "1e-8"}, "rtol must be a real number"),
        ({"n_points": 0}, "n_points must be an integer >= 2"),
        ({"n_points": 2.5}, "n_points must be an integer >= 2"),
        ({"n_points": -3}, "n_points must be an integer >= 2"),
        ({"max_step": np.nan}, "max_step"),
        ({"params": {"k1": True}}, "k1 must be a real number"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    args = {"t": 1.0, **kwargs}
    t = args.pop("t")
    with pytest.raises(ValueError, match=match):
        simulate(SYS, [1.0], t, **args)


def test_a_strict_range_rejects_and_says_how_to_go_outside_it():
    assert simulate(SYS, [1.0], 1.0, {"k1": 9.0}).ok  # a slider range does not bind the API
    g = Parameter("g", 1.0, 0.5, 1.5, strict=True)
    s = SymbolicSystem([x], [-g.symbol * x], params=[g])
    with pytest.raises(ValueError, match=r"must be in \[0.5, 1.5\].*subs\("):
        simulate(s, [1.0], 1.0, {"g": 9.0})


def test_parameters_named_like_constants_or_functions_and_symbol_keys():
    e, pi_, sin_ = sp.symbols("e pi sin")
    ps = [Parameter(e, 0.5, 0, 1), Parameter(pi_, 0.25, 0, 1), Parameter(sin_, 2.0, 0, 3)]
    s = SymbolicSystem([x], [sp.E - x + e + sp.pi * pi_ + sin_ * sp.sin(x)], params=ps)
    f = s.numeric_rhs()
    want = np.e - 1.0 + 0.5 + np.pi * 0.25 + 2.0 * np.sin(1.0)
    assert f(0.0, [1.0])[0] == pytest.approx(want, rel=1e-14)
    assert f(0.0, np.ones((1, 3)))[0, 1] == pytest.approx(want, rel=1e-14)
    by_symbol = simulate(SYS, [1.0], 1.0, {k1.symbol: 2.0})
    by_param = simulate(SYS, [1.0], 1.0, {k1: 2.0})
    assert by_symbol.x[0, -1] == pytest.approx(np.exp(-2.0), rel=1e-7)
    assert by_param.x[0, -1] == by_symbol.x[0, -1]


def test_wrong_input_shape_is_a_clear_error():
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    with pytest.raises(ValueError, match=r"u\(t, x\) must return an array of shape \(1,\)"):
        simulate(plant, [1.0], 1.0, u=lambda t, s: [1.0, 2.0])
    with pytest.raises(ValueError, match=r"u must have shape \(1,\)"):
        simulate(plant, [1.0], 1.0, u=[1.0, 2.0])


# ------------------------------------------------------------------ property sweep (seeded)
def test_seeded_sweep_ok_runs_are_within_tolerance_and_others_say_why():
    rng = np.random.default_rng(18)
    methods = ["RK23", "RK45", "DOP853", "Radau", "BDF", "LSODA"]
    for _ in range(24):
        n = int(rng.integers(1, 3))
        A = rng.normal(size=(n, n)) * rng.choice([0.3, 1.0, 3.0])
        x0 = rng.normal(size=n) * 10.0 ** rng.integers(-3, 4)
        syms = sp.symbols(f"s0:{n}")
        s = SymbolicSystem(list(syms), list(sp.Matrix(A) * sp.Matrix(syms)))
        rtol = float(10.0 ** rng.uniform(-10, -3))
        atol = rtol * 1e-3
        T = float(rng.uniform(0.5, 10.0))
        method = methods[int(rng.integers(len(methods)))]
        tr = simulate(s, x0, T, method=method, rtol=rtol, atol=atol, n_points=51)
        exact = np.array([scipy.linalg.expm(A * t) @ x0 for t in tr.t]).T
        if tr.ok:
            tol = 10 * (atol + rtol * np.abs(exact).max(axis=1))
            assert np.all(np.abs(tr.x - exact).max(axis=1) <= tol), (method, rtol, A, x0)
        else:
            assert tr.status in ("diverged", "inaccurate", "budget") and tr.message


# ------------------------------------------------------------ solver_options (issue 16)
def test_solver_options_merge_over_defaults_and_name_the_allowed_keys():
    from nlctrl_helpers.core.simulation import SOLVER_KEYS, solver_options

    assert solver_options(None, rtol=1e-8) == {"rtol": 1e-8}
    assert solver_options({"method": "Radau"}, rtol=1e-8) == {"rtol": 1e-8, "method": "Radau"}
    with pytest.raises(ValueError, match="unknown key 'tol'; allowed: method, rtol") as info:
        solver_options({"tol": 1e-6})
    assert all(key in str(info.value) for key in SOLVER_KEYS)
    with pytest.raises(ValueError, match="solver_options must be a mapping"):
        solver_options([("rtol", 1e-6)])


def test_a_hopeless_horizon_stops_at_once_and_says_what_to_change():
    osc = SymbolicSystem([x, y], [y, -x])
    tr = simulate(osc, [1.0, 0.0], 1e9)  # ~1e9 steps at any tolerance: no waiting for it
    assert tr.status == "budget" and "cannot reach the final time" in tr.message
    assert "max_wall (now 2 s of CPU time)" in tr.message and "max_steps" in tr.message
    tb = simulate_batch(osc, np.ones((2, 3)), 1e9)
    assert tb.status == "budget" and "cannot reach the final time" in tb.message
    assert set(tb.run_status) == {"unfinished"}
