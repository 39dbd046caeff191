"""Time notebook 05's heavy steps: the solver comparison and the panel updates.

Run:  .venv/bin/python benchmarks/bench_backstepping.py

Prints RHS evaluations, steps and errors of each solver on the notes' figure-7 run, and
the time of panel updates that blit (the axes keep their limits) and of one that forces a
full redraw. **Target:** every ``set()`` <= 50 ms (a slider update anywhere in the course).
Ends with one ``ok:``/``OVER:`` line (the slowest update); exits 1 when an update failed,
2 when the target is missed.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from _verdict import verdict  # benchmarks/ is on sys.path when a script runs

from nlctrl_helpers.course.nb05_backstepping.backstepping import (
    NOTES_GAINS,
    NOTES_T_FINAL,
    NOTES_X0,
    toy_design,
)
from nlctrl_helpers.course.nb05_backstepping.backstepping_panels import response_panel
from nlctrl_helpers.course.nb05_backstepping.ode_checks import compare_solvers

TARGET_MS = 50.0


def main() -> int:
    design = toy_design()
    closed = design.closed_loop()
    t = np.linspace(0.0, NOTES_T_FINAL, 201)
    reference = design.exact_response(NOTES_X0, t, NOTES_GAINS)
    comparison = compare_solvers(
        closed, NOTES_X0, t, reference, params=NOTES_GAINS, tolerances=[(1e-3, 1e-6), (1e-6, 1e-9)]
    )
    print(comparison.to_markdown())
    start = time.perf_counter()
    panel = response_panel(design, x0_ranges=[(-2.5, 2.5), (-15.0, 15.0)], backend="image")
    print(f"\npanel creation: {1e3 * (time.perf_counter() - start):.0f} ms")
    worst, failed = (0.0, ""), []
    for k1 in (4.9, 4.8, 4.7, 0.5, 5.0):
        start = time.perf_counter()
        panel.set(k1=k1)
        elapsed = 1e3 * (time.perf_counter() - start)
        if not panel.ok:
            failed.append(f"set(k1={k1}): {panel.status}")
            continue
        worst = max(worst, (elapsed, f"set(k1={k1})"))
        timing = panel.last_timing
        print(
            f"set(k1={k1}): {1e3 * (time.perf_counter() - start):5.0f} ms "
            f"(simulate {1e3 * timing['update']:.0f} ms, draw {1e3 * timing['draw']:.0f} ms, "
            f"{'full redraw' if timing['full'] else 'blit'})"
        )
    panel.close()
    return verdict(failed, worst, TARGET_MS, "slowest panel update")


if __name__ == "__main__":
    sys.exit(main())
