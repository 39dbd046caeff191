"""Benchmarks of the core: cold import, one simulation, a 400-initial-condition batch.

Run: ``.venv/bin/python benchmarks/bench_core.py``. Prints a table of medians; targets
from the design card: import < 1 s, simulation <= 5 ms, 400-IC batch <= 30 ms (both with
the a-posteriori accuracy check of issue 18). Ends with one ``ok:``/``OVER:`` line (the
worst median against its target) and exits non-zero when a row could not be measured.
Other jobs on the machine inflate every row: the load average is printed with the table.
"""

import os
import statistics
import subprocess
import sys
import time

import numpy as np
import sympy as sp

from nlctrl_helpers.core.simulation import simulate, simulate_batch
from nlctrl_helpers.core.systems import SymbolicSystem


def timed(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), max(times)


def cold_import(modules="nlctrl_helpers", repeat=5):
    code = f"import time; t=time.perf_counter(); import {modules}; print(time.perf_counter()-t)"
    vals = [
        float(
            subprocess.run(
                [sys.executable, "-c", code], capture_output=True, text=True, check=True
            ).stdout
        )
        for _ in range(repeat)
    ]
    return statistics.median(vals), max(vals)


def main():
    th, w = sp.symbols("theta omega")
    pendulum = SymbolicSystem([th, w], [w, -sp.sin(th) - 0.5 * w], name="damped pendulum")
    X0 = np.random.default_rng(0).uniform(-3, 3, (2, 400))
    # build the lambdified functions once; a run that is not ok measures nothing
    for tr in (simulate(pendulum, [1.0, 0.0], 5.0), simulate_batch(pendulum, X0, 5.0)):
        if not tr.ok:
            raise RuntimeError(f"the timed run is not ok: {tr.status}: {tr.message}")
    xi, eta = sp.symbols("xi eta")
    blowup = SymbolicSystem([xi, eta], [xi**4 + sp.sin(xi) + eta, -eta])
    simulate_batch(blowup, X0, 0.1)
    rows = [
        ("cold import nlctrl_helpers", *cold_import(), 1.0),
        (
            "cold import + first use (systems, simulation)",
            *cold_import("nlctrl_helpers.core.systems, nlctrl_helpers.core.simulation"),
            1.0,
        ),
        (
            "simulate: pendulum, 5 s, rtol 1e-8 (DOP853)",
            *timed(lambda: simulate(pendulum, [1.0, 0.0], 5.0), 30),
            0.005,
        ),
        (
            "simulate_batch: 400 ICs, 5 s, rtol 1e-6",
            *timed(lambda: simulate_batch(pendulum, X0, 5.0), 10),
            0.030,
        ),
        (
            "simulate_batch: 400 ICs, 228 escape (xi^4)",
            *timed(lambda: simulate_batch(blowup, X0, 5.0), 3),
            1.0,
        ),
    ]
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} (2 cores)")
    print(f"{'benchmark':48s} {'median':>10s} {'max':>10s} {'target':>10s}")
    for name, med, worst, target in rows:
        flag = "" if med <= target else "  (over target)"
        print(f"{name:48s} {med * 1e3:8.2f}ms {worst * 1e3:8.2f}ms {target * 1e3:8.0f}ms{flag}")
    name, med, _, target = max(rows, key=lambda r: r[1] / r[3])
    word = "ok:" if med <= target else "OVER:"
    print(f"{word} worst {name}: median {med * 1e3:.2f} ms (target {target * 1e3:.0f} ms)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except Exception as exc:  # noqa: BLE001 - any failure: say so and exit non-zero
        print(f"OVER: could not measure: {type(exc).__name__}: {exc}")
        sys.exit(2)
