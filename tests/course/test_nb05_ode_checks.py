import math

import numpy as np
import pytest
import sympy as sp

from nlctrl_helpers.core.simulation import simulate
from nlctrl_helpers.core.systems import SymbolicSystem
from nlctrl_helpers.course.nb05_backstepping.ode_checks import (
    SolverComparison,
    SolverRun,
    compare_solvers,
    escape_time,
)

# integral of 1 / (x^4 + sin x + 7.4) from 1.8 to infinity, by mpmath at 30 digits
TOY_ESCAPE = 0.04418015511116567633


def toy(x):
    return x**4 + math.sin(x) + 7.4


def test_escape_time_closed_forms():
    assert escape_time(lambda x: x**2, 2.0) == pytest.approx(0.5, rel=1e-10)
    # x' = x^3 from 1: x(t) = 1 / sqrt(1 - 2t), escape at 1/2
    assert escape_time(lambda x: x**3, 1.0) == pytest.approx(0.5, rel=1e-10)
    # escaping downwards: x' = -x^2 from -1 escapes to -inf at t = 1
    assert escape_time(lambda x: -(x**2), -1.0) == pytest.approx(1.0, rel=1e-10)


def test_escape_time_of_the_toy_open_loop():
    assert escape_time(toy, 1.8) == pytest.approx(TOY_ESCAPE, rel=1e-10)
    xi, eta, nu = sp.symbols("xi eta nu", real=True)
    plant = SymbolicSystem([xi, eta], [xi**4 + sp.sin(xi) + eta, nu], inputs=[nu])
    tr = simulate(plant, [1.8, 7.4], 1.0)
    assert tr.status == "escaped"
    assert tr.t_escape == pytest.approx(TOY_ESCAPE, rel=1e-6)


def test_no_escape_cases_return_inf():
    assert escape_time(lambda x: x**2 - 4, 1.0) == math.inf  # runs into x = -2
    assert escape_time(lambda x: x**4 + math.sin(x) - 20.0, 1.8) == math.inf  # equilibrium
    assert escape_time(lambda x: x, 1.0) == math.inf  # exponential growth only
    assert escape_time(lambda x: 0.0 * x, 1.0) == math.inf


def test_escape_time_bad_input():
    with pytest.raises(ValueError, match="x0 must be finite"):
        escape_time(lambda x: x**2, float("nan"))
    with pytest.raises(ValueError, match="g\\(x0\\) must be finite"):
        escape_time(lambda x: float("inf"), 1.0)
    with pytest.raises(ValueError, match=r"x_far must be in \(1, inf\)"):
        escape_time(lambda x: x**2, 1.0, x_far=0.5)


DECAY = SymbolicSystem([sp.Symbol("x")], [-sp.Symbol("x")])
T = np.linspace(0.0, 2.0, 41)
REF = np.exp(-T)[None, :]


def test_compare_solvers_rows_and_errors():
    c = compare_solvers(
        DECAY,
        [1.0],
        T,
        REF,
        methods=["RK23", "RK45", "Radau"],
        tolerances=[(1e-3, 1e-6), (1e-8, 1e-10)],
    )
    assert [(r.method, r.rtol) for r in c.runs] == [
        ("RK23", 1e-3),
        ("RK45", 1e-3),
        ("Radau", 1e-3),
        ("RK23", 1e-8),
        ("RK45", 1e-8),
        ("Radau", 1e-8),
    ]
    for m in ("RK23", "RK45", "Radau"):
        loose, tight = c.get(m, 1e-3), c.get(m, 1e-8)
        assert loose.status == tight.status == "ok"
        assert tight.max_error < 1e-6 < loose.max_error * 10
        assert tight.max_error < loose.max_error
        assert tight.nfev > loose.nfev
    # the error is the true deviation from the reference: recompute one by hand
    tr = simulate(DECAY, [1.0], T, method="RK45", rtol=1e-3, atol=1e-6)
    assert c.get("RK45", 1e-3).max_error == pytest.approx(np.abs(tr.x[0] - REF[0]).max())
    table = c.to_markdown().splitlines()
    assert len(table) == 2 + 6 and "| RK45 | 1e-03 |" in table[3]


def test_compare_solvers_bad_input():
    with pytest.raises(ValueError, match="reference must have shape \\(1, 41\\)"):
        compare_solvers(DECAY, [1.0], T, REF[:, :-1])
    with pytest.raises(ValueError, match="at least one"):
        compare_solvers(DECAY, [1.0], T, REF, tolerances=[])
    with pytest.raises(ValueError, match="method must be one of"):
        compare_solvers(DECAY, [1.0], T, REF, methods=["Euler"])
    c = SolverComparison((SolverRun("RK45", 1e-3, 1e-6, "ok", 1, 1, 0.0, 0.0),))
    with pytest.raises(ValueError, match="no run of method 'RK23'"):
        c.get("RK23")


def test_failed_run_has_infinite_error():
    x = sp.Symbol("x")
    blowup = SymbolicSystem([x], [x**2])
    t = np.linspace(0.0, 2.0, 11)
    c = compare_solvers(blowup, [1.0], t, np.ones((1, 11)), methods=["RK45"])
    assert c.runs[0].status == "escaped" and c.runs[0].max_error == math.inf
