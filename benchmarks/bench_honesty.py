"""Issue 18 hard cases: status, error against an independent reference, and time.

Run: ``.venv/bin/python benchmarks/bench_honesty.py``. Prints one Markdown table row per
case (the table in README "Honest simulation"), the load average, and ends with one
``ok:``/``OVER:`` line: every default-path stop under 2 s. Exits non-zero when a case
could not be measured (an unexpected exception; a bad input's ValueError is a result).
"""

import os
import sys
import time

import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.simulation import simulate, simulate_batch
from nlctrl_helpers.core.systems import Parameter, SymbolicSystem

x, y, u = sp.symbols("x y u")
ROWS = []
FAILED = []


def case(cls, name, entry, fn, error=None):
    """Time ``fn()``; record its status, ``error(result)`` and the first words of its message."""
    start = time.perf_counter()
    try:
        tr = fn()
    except ValueError as exc:  # class 6: bad input must be a clear error
        secs = time.perf_counter() - start
        ROWS.append((cls, name, entry, "ValueError", "-", secs, str(exc)[:80]))
        return
    except Exception as exc:  # noqa: BLE001 - could not measure: reported, exit non-zero
        FAILED.append(f"{name}: {type(exc).__name__}: {exc}")
        return
    secs = time.perf_counter() - start
    err = error(tr) if error else "-"
    status = tr.status
    if getattr(tr, "run_status", None) is not None:
        kinds, counts = np.unique(tr.run_status, return_counts=True)
        status += " (" + ", ".join(f"{c} {k}" for k, c in zip(kinds, counts, strict=True)) + ")"
    ROWS.append((cls, name, entry, status, err, secs, tr.message.split(";")[0][:80]))


def expm_path(A, x0, t):
    return np.array([scipy.linalg.expm(A * ti) @ x0 for ti in t]).T


def rel_err(xs, A, x0, t):
    ex = expm_path(A, x0, t)
    return (np.abs(xs - ex).max(axis=1) / np.abs(ex).max(axis=1)).max()


def main():
    # 1: finite escape, divergence, large transient
    case(
        1,
        "x'=x^2, x0=1 (T=1)",
        "simulate",
        lambda: simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0),
        lambda tr: f"abs(T-1)={abs(tr.t_escape - 1):.1e}",
    )
    case(
        1,
        "x'=x over 20 s",
        "simulate",
        lambda: simulate(SymbolicSystem([x], [x]), [1.0], 20.0),
        lambda tr: f"t_bound={tr.t_bound:.2f} (ln 1e6 = 13.82)",
    )
    big = SymbolicSystem([x, y], [-x + 1e7 * y, -2 * y])

    def big_err(tr):
        ex = 1e7 * (np.exp(-tr.t) - np.exp(-2 * tr.t))
        return f"rel {np.abs(tr.x[0] - ex).max() / 2.5e6:.1e}"

    case(
        1,
        "transient to 2.5e6, converges",
        "simulate",
        lambda: simulate(big, [0.0, 1.0], 8.0),
        big_err,
    )
    case(
        1,
        "x'=x^2-1 from -2, 0.5, 2",
        "simulate_batch",
        lambda: simulate_batch(SymbolicSystem([x], [x**2 - 1]), [[-2.0, 0.5, 2.0]], 3.0),
        lambda tr: f"abs(T-ln3/2)={abs(tr.t_escape[2] - np.log(3) / 2):.1e}",
    )
    from nlctrl_helpers.course.nb05_backstepping.backstepping import toy_design

    cl = toy_design().closed_loop()
    case(
        1,
        "toy backstepping k=20, x0=(3,-20)",
        "simulate",
        lambda: simulate(cl, [3.0, -20.0], 5.0, {"k1": 20.0, "k2": 20.0}),
    )
    from nlctrl_helpers.course.nb03_adaptive.gain_scheduling import fly

    case(1, "gain schedule fixed at 2 kPa", "fly (course)", lambda: fly("fixed", 2.0))
    # 2: "ok" is accurate: a badly scaled run at a loose tolerance
    A = np.array([[-0.1, 1e6], [-1e-6, -0.1]])
    bad = SymbolicSystem([x, y], list(sp.Matrix(A) * sp.Matrix([x, y])))

    def bad_err(tr):
        ex = expm_path(A, [0.0, 1.0], tr.t)
        return f"rel {(np.abs(tr.x - ex).max(axis=1) / np.abs(ex).max(axis=1)).max():.1e}"

    for method in ("RK23", "RK45", "DOP853", "Radau", "LSODA"):
        case(
            2,
            f"scaled 1e6:1, rtol 1e-4, {method}",
            "simulate",
            lambda m=method: simulate(bad, [0.0, 1.0], 30.0, method=m, rtol=1e-4),
            bad_err,
        )
    X0s = np.vstack([np.zeros(5), np.linspace(0.5, 1.5, 5)])
    case(
        2,
        "scaled 1e6:1, 5 runs, rtol 1e-4",
        "simulate_batch",
        lambda: simulate_batch(bad, X0s, 30.0, rtol=1e-4, escape_norm=1e9),
        lambda tr: f"rel {max(rel_err(tr.x[:, j], A, X0s[:, j], tr.t) for j in range(5)):.1e}",
    )
    # 3: per-run error control
    osc = SymbolicSystem([x, y], [y, -x - 0.1 * y])
    A_osc = np.array([[0.0, 1.0], [-1.0, -0.1]])
    X0 = np.random.default_rng(5).uniform(-1e3, 1e3, (2, 400))
    X0[:, 0] = [1e-3, 0.0]
    for m in (1, 400):
        case(
            3,
            f"run 0 of a {m}-run batch",
            "simulate_batch",
            lambda m=m: simulate_batch(osc, X0[:, :m], 10.0),
            lambda tr: f"abs {np.abs(tr.x[:, 0] - expm_path(A_osc, X0[:, 0], tr.t)).max():.1e}",
        )
    case(
        3,
        "sqrt(x) run hits x<0, 2 others fine",
        "simulate_batch",
        lambda: simulate_batch(
            SymbolicSystem([x], [-sp.sqrt(x) - 0.5 + 0 * x]), [[0.01, 4.0, 9.0]], 2.0
        ),
    )
    # 4: NaN, stiffness, horizon
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    case(
        4, "u returns NaN", "simulate", lambda: simulate(plant, [1.0], 5.0, u=lambda t, z: [np.nan])
    )
    case(
        4,
        "u raises ZeroDivisionError",
        "simulate",
        lambda: simulate(plant, [1.0], 5.0, u=lambda t, z: 1 / 0),
    )
    k = 1e5
    st = SymbolicSystem([x, y], [y, -k * x - 2 * np.sqrt(k) * y])
    case(
        4,
        "gain 1e5, 1e4 s (stiff)",
        "simulate",
        lambda: simulate(st, [1.0, 0.0], 1e4),
        lambda tr: f"method {tr.method}",
    )
    th, w = sp.symbols("theta omega")
    pend = SymbolicSystem([th, w], [w, -sp.sin(th) - 0.5 * w])
    case(
        4,
        "pendulum, horizon 1e9",
        "simulate",
        lambda: simulate(pend, [1.0, 0.0], 1e9),
        lambda tr: f"method {tr.method}, t_reached {tr.t_reached:.3g}",
    )
    case(
        4,
        "pendulum batch of 20, horizon 1e9",
        "simulate_batch",
        lambda: simulate_batch(pend, np.ones((2, 20)), 1e9),
    )
    # 5: Jacobians at removable singularities (the robot)
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_sim import simulate_robot
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import polar_closed_loop

    for method in ("Radau", "BDF"):
        case(
            5,
            f"robot polar loop at z3=0, {method}",
            "simulate",
            lambda m=method: simulate(polar_closed_loop(), [1.0, 0.0, 0.0], 3.0, method=m),
        )
        case(
            5,
            f"robot at the goal, {method}",
            "simulate_robot (course)",
            lambda m=method: simulate_robot([0.0, 0.0, 0.0], 2.0, solver_options={"method": m}),
        )
    # 6: input holes
    k1 = Parameter("k1", 1.0, 0.0, 5.0)
    s1 = SymbolicSystem([x], [-k1.symbol * x], params=[k1])
    case(6, "t = (5, 0)", "simulate", lambda: simulate(s1, [1.0], (5, 0)))
    case(6, "n_points = 2.5", "simulate", lambda: simulate(s1, [1.0], 1.0, n_points=2.5))
    case(6, "params {'k1': True}", "simulate", lambda: simulate(s1, [1.0], 1.0, {"k1": True}))
    case(
        6,
        "params keyed by the sympy symbol",
        "simulate",
        lambda: simulate(s1, [1.0], 1.0, {k1.symbol: 2.0}),
        lambda tr: f"abs {abs(tr.x[0, -1] - np.exp(-2.0)):.1e}",
    )
    e_ = sp.Symbol("e")
    se = SymbolicSystem([x], [sp.E - x + e_], params=[Parameter(e_, 0.5, 0, 1)])
    case(
        6,
        "parameter named e next to E",
        "simulate",
        lambda: simulate(se, [0.0], 30.0),
        lambda tr: f"abs {abs(tr.x[0, -1] - (np.e + 0.5)):.1e} (x -> E + e)",
    )
    case(
        6,
        "solver_options={'tol': 1e-6}",
        "simulate_robot (course)",
        lambda: simulate_robot([1.0, 0.0, 0.0], 1.0, solver_options={"tol": 1e-6}),
    )

    print("| class | case | entry point | status | error vs reference | time | message |")
    print("|---|---|---|---|---|---|---|")
    for cls, name, entry, status, err, secs, msg in ROWS:
        print(f"| {cls} | {name} | `{entry}` | {status} | {err} | {secs:.2f} s | {msg} |")
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} (2 cores)")
    for text in FAILED:
        print(f"could not measure: {text}")
    worst = max(ROWS, key=lambda r: r[5])
    word = "ok:" if worst[5] < 2.0 and not FAILED else "OVER:"
    print(f"{word} slowest stop {worst[5]:.2f} s ({worst[1]}; target < 2 s)")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
