"""Time the symbolic and Lyapunov checks a notebook cell typically runs.

Run with ``.venv/bin/python benchmarks/bench_lyapunov.py [--repeat N]``. Prints the
median and 90th-percentile milliseconds of each call. The child-process start of
``bounded_simplify`` is the fixed cost of every time-bounded check (a few ms with
``fork``); the rest is sympy and the numeric sampling. **Target:** each call's median
<= 500 ms (a notebook cell that runs one check answers within half a second). Ends with one
``ok:``/``OVER:`` line (the slowest median); exits 1 when a call raised, 2 when over target.
"""

import argparse
import sys
import time

import numpy as np
import sympy as sp
from _verdict import verdict  # benchmarks/ is on sys.path when a script runs

from nlctrl_helpers.core.lyapunov import (
    check_definite,
    decrease_region_estimate,
    jacobian_at,
    lie_derivative,
    solve_continuous_lyapunov,
)
from nlctrl_helpers.core.symbolic import bounded_simplify, check_identity

TARGET_MS = 500.0
RESULTS: list = []  # (median ms, label), or (None, label: error)


def timed(label, func, repeat):
    samples = []
    try:
        for _ in range(repeat):
            t0 = time.perf_counter()
            func()
            samples.append(1e3 * (time.perf_counter() - t0))
    except Exception as exc:  # noqa: BLE001 - reported; the exit status says so
        RESULTS.append((None, f"{label}: {type(exc).__name__}: {exc}"))
        print(f"{label:<58s} NOT MEASURED ({type(exc).__name__}: {exc})")
        return
    med, p90 = np.median(samples), np.percentile(samples, 90)
    RESULTS.append((float(med), label))
    print(f"{label:<58s} median {med:8.1f} ms   p90 {p90:8.1f} ms")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=10)
    repeat = parser.parse_args().repeat

    x, y = sp.symbols("x y")
    xs, xm, k, a, am, gamma = sp.symbols("x x_m k a a_m gamma")
    e1, kt = xs - xm, k - (a + am)
    f_mrac = [a * xs - k * xs, -am * xm, gamma * e1 * xs]
    V = e1**2 / 2 + kt**2 / (2 * gamma)
    th, w = sp.symbols("theta omega")
    pend = ([w, -sp.sin(th) - w], [th, w])
    P = solve_continuous_lyapunov(jacobian_at(pend, [0, 0]), np.eye(2))

    timed(
        "bounded_simplify(sin^2 + cos^2 - 1)",
        lambda: bounded_simplify(sp.sin(x) ** 2 + sp.cos(x) ** 2 - 1),
        repeat,
    )
    timed(
        "check_identity(MRAC Vdot, -am e1^2)",
        lambda: check_identity(lie_derivative(V, (f_mrac, [xs, xm, k])), -am * e1**2),
        repeat,
    )
    timed(
        "check_definite(x^2 + y^2) [symbolic + sampling]",
        lambda: check_definite(x**2 + y**2, [x, y]),
        repeat,
    )
    timed(
        "check_definite(1 - cos x + y^2) [sampling + refinement]",
        lambda: check_definite(1 - sp.cos(x) + y**2, [x, y]),
        repeat,
    )
    timed(
        "solve_continuous_lyapunov (5x5)",
        lambda: solve_continuous_lyapunov(-np.eye(5) + np.triu(np.ones((5, 5)), 1), np.eye(5)),
        repeat,
    )
    timed(
        "decrease_region_estimate(pendulum, 404 rays)",
        lambda: decrease_region_estimate(pend, P),
        repeat,
    )
    failed = [label for med, label in RESULTS if med is None]
    measured = [(med, label) for med, label in RESULTS if med is not None]
    worst = max(measured, default=(0.0, "nothing"))
    return verdict(failed, worst, TARGET_MS, "slowest median")


if __name__ == "__main__":
    sys.exit(main())
