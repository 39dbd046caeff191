"""MPC solve time per step as the horizon and the state dimension grow (notes 2.2, "key downside").

Run:  .venv/bin/python benchmarks/bench_mpc.py [--horizons 10 20 40 80 160]
                                              [--masses 1 4 16 32] [--steps 6] [--cold]

``--cold`` starts every solve from zero instead of the shifted previous plan: compare its
iterations column with a warm run's to see what warm starting saves (notebook 02 points here).

Plant: a chain of N masses with cubic springs (2N states, one input, Euler, dt = 0.05 s),
every mass displaced by 0.5 m; Q = I, R = 0.1, |u| <= 1. Each cell is a short MPC run
(single shooting, SLSQP, warm start); the table shows the median and the worst solve per
step, the mean SLSQP iterations, and whether the worst solve fits in one sampling period
(50 ms): if not, the controller cannot run in real time on this machine. BLAS threads are
pinned to one (small matrices only lose from threading, and the numbers become repeatable).

**Target:** the sizes notebook 02 runs (one mass, horizon <= 40) fit one sampling period
(worst solve <= 50 ms); the bigger cells are the notes' point (they do not fit) and are
reported, not judged. Ends with one ``ok:``/``OVER:`` line; exits 1 when a solve failed
(nothing can be said about its time), 2 when the target is missed.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

from nlctrl_helpers.course.nb02_optimisation_mpc.mpc import solve_time_study  # noqa: E402

PERIOD_MS = 50.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=int, nargs="+", default=[10, 20, 40, 80, 160])
    parser.add_argument("--masses", type=int, nargs="+", default=[1, 4, 16, 32])
    parser.add_argument("--steps", type=int, default=6)
    parser.add_argument("--cold", action="store_true", help="no warm start: every solve from zero")
    args = parser.parse_args()
    print(f"python {platform.python_version()} on {platform.machine()}, {os.cpu_count()} cores")
    start = time.perf_counter()
    print("cold starts (every solve from zero)" if args.cold else "warm starts")
    rows = solve_time_study(
        args.horizons, args.masses, n_steps=args.steps, warm_start=not args.cold
    )
    print(
        f"{'T':>4} {'states':>6} {'decisions':>9} {'median ms':>10} {'max ms':>9} "
        f"{'iterations':>10} {'fits 50 ms':>10}  status"
    )
    for r in rows:
        print(
            f"{r['horizon']:>4} {r['n_states']:>6} {r['n_decisions']:>9} "
            f"{r['median_ms']:>10.1f} {r['max_ms']:>9.1f} {r['mean_iterations']:>10.1f} "
            f"{'yes' if r['max_ms'] <= 50 else 'NO':>10}  "
            f"{'ok' if r['all_ok'] else 'SOME SOLVES FAILED'}"
        )
    print(f"total {time.perf_counter() - start:.1f} s")
    failed = [r for r in rows if not r["all_ok"]]
    judged = [r for r in rows if r["n_states"] <= 2 and r["horizon"] <= 40]
    late = sum(r["max_ms"] > PERIOD_MS for r in rows)
    if failed:
        print(f"OVER: {len(failed)} cell(s) with failed solves (T={failed[0]['horizon']}, "
              f"{failed[0]['n_states']} states): their times are not measurements")  # fmt: skip
        return 1
    if not judged:
        print("OVER: no cell of notebook 02's size (1 mass, horizon <= 40) was run")
        return 1
    worst = max(judged, key=lambda r: r["max_ms"])
    verdict = "ok" if worst["max_ms"] <= PERIOD_MS else "OVER"
    print(f"{verdict}: notebook-size worst solve {worst['max_ms']:.1f} ms (T={worst['horizon']}, "
          f"{worst['n_states']} states), target {PERIOD_MS:.0f} ms; {late} of {len(rows)} cells "
          "do not fit a period (the study's point)")  # fmt: skip
    return 0 if verdict == "ok" else 2


if __name__ == "__main__":
    sys.exit(main())
