"""Issue 18 hard cases: status, error against an independent reference, and time.

Run: ``.venv/bin/python benchmarks/bench_honesty.py``. Prints one Markdown table row per
case (the table in README "Honest simulation") and ends with an ``ok:``/``OVER:`` line:
every default-path stop under 2 s.
"""

import time

import numpy as np
import scipy.linalg
import sympy as sp

from nlctrl_helpers.core.simulation import simulate, simulate_batch
from nlctrl_helpers.core.systems import SymbolicSystem

x, y, u = sp.symbols("x y u")


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def main():
    rows = []

    def row(cls, case, entry, tr, err, secs):
        extra = tr.message.split(";")[0][:70]
        rows.append((cls, case, entry, tr.status, err, secs, extra))

    # 1: finite escape, divergence, large transient
    tr, s = timed(lambda: simulate(SymbolicSystem([x], [x**2]), [1.0], 2.0))
    row(1, "x'=x^2, x0=1 (T=1)", "simulate", tr, f"|T-1|={abs(tr.t_escape - 1):.1e}", s)
    tr, s = timed(lambda: simulate(SymbolicSystem([x], [x]), [1.0], 20.0))
    row(1, "x'=x over 20 s", "simulate", tr, "no escape time (right)", s)
    big = SymbolicSystem([x, y], [-x + 1e7 * y, -2 * y])
    tr, s = timed(lambda: simulate(big, [0.0, 1.0], 8.0))
    ex = 1e7 * (np.exp(-tr.t) - np.exp(-2 * tr.t))
    row(1, "transient to 2.5e6, converges", "simulate", tr,
        f"rel {np.abs(tr.x[0] - ex).max() / 2.5e6:.1e}", s)  # fmt: skip
    from nlctrl_helpers.course.nb05_backstepping.backstepping import toy_design

    cl = toy_design().closed_loop()
    tr, s = timed(lambda: simulate(cl, [3.0, -20.0], 5.0, {"k1": 20.0, "k2": 20.0}))
    row(1, "toy backstepping k=20, x0=(3,-20)", "simulate", tr, "-", s)
    # 2/3: accuracy, per-run error
    A = np.array([[-0.1, 1e6], [-1e-6, -0.1]])
    bad = SymbolicSystem([x, y], list(sp.Matrix(A) * sp.Matrix([x, y])))
    for method in ("RK23", "RK45", "DOP853", "LSODA"):
        tr, s = timed(lambda m=method: simulate(bad, [0.0, 1.0], 30.0, method=m, rtol=1e-4))
        exact = np.array([scipy.linalg.expm(A * t) @ [0.0, 1.0] for t in tr.t]).T
        rel = (np.abs(tr.x - exact).max(axis=1) / np.abs(exact).max(axis=1)).max()
        row(2, f"scaled 1e6:1, rtol 1e-4, {method}", "simulate", tr, f"rel {rel:.1e}", s)
    osc = SymbolicSystem([x, y], [y, -x - 0.1 * y])
    X0 = np.random.default_rng(5).uniform(-1e3, 1e3, (2, 400))
    X0[:, 0] = [1e-3, 0.0]
    for m in (1, 400):
        tr, s = timed(lambda m=m: simulate_batch(osc, X0[:, :m], 10.0))
        e = np.array([scipy.linalg.expm(np.array([[0, 1], [-1, -0.1]]) * t) @ X0[:, 0]
                      for t in tr.t]).T  # fmt: skip
        row(3, f"run 0 of a {m}-run batch", "simulate_batch", tr,
            f"abs {np.abs(tr.x[:, 0] - e).max():.1e}", s)  # fmt: skip
    # 4: NaN, stiffness, horizon
    plant = SymbolicSystem([x], [-x + u], inputs=[u])
    tr, s = timed(lambda: simulate(plant, [1.0], 5.0, u=lambda t, z: [np.nan]))
    row(4, "u returns NaN", "simulate", tr, "-", s)
    k = 1e5
    st = SymbolicSystem([x, y], [y, -k * x - 2 * np.sqrt(k) * y])
    tr, s = timed(lambda: simulate(st, [1.0, 0.0], 1e4))
    row(4, "gain 1e5, 1e4 s (stiff)", "simulate", tr, f"method {tr.method}", s)
    th, w = sp.symbols("theta omega")
    pend = SymbolicSystem([th, w], [w, -sp.sin(th) - 0.5 * w])
    tr, s = timed(lambda: simulate(pend, [1.0, 0.0], 1e9))
    row(4, "pendulum, horizon 1e9", "simulate", tr, f"method {tr.method}", s)
    # 5: robot Jacobian at z3 = 0 and at the goal
    from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import polar_closed_loop

    for method in ("Radau", "BDF"):
        tr, s = timed(
            lambda m=method: simulate(polar_closed_loop(), [1.0, 0.0, 0.0], 3.0, method=m)
        )
        row(5, f"robot polar loop at z3=0, {method}", "simulate", tr, "-", s)
    print("| class | case | entry point | status | error vs reference | time | message |")
    print("|---|---|---|---|---|---|---|")
    for cls, case, entry, status, err, secs, msg in rows:
        print(f"| {cls} | {case} | `{entry}` | {status} | {err} | {secs:.2f} s | {msg} |")
    worst = max(r[5] for r in rows)
    print(("ok:" if worst < 2.0 else "OVER:") + f" slowest stop {worst:.2f} s (target < 2 s)")


if __name__ == "__main__":
    main()
