"""Timings of the visual-servoing helpers (notebook 07): simulation steps and panel updates.

Run: .venv/bin/python benchmarks/bench_servoing.py

**Target:** every panel update (update callback + draw) <= 50 ms. Ends with one
``ok:``/``OVER:`` line (the slowest update); exits 1 when an update failed, 2 when over target.
"""

import sys
import time

import numpy as np
from _verdict import verdict  # benchmarks/ is on sys.path when a script runs

from nlctrl_helpers.course.nb07_visual_servoing.servo_panels import (
    gamma_panel,
    initial_pose,
    robustness_panel,
    servo_panel,
)
from nlctrl_helpers.course.nb07_visual_servoing.servoing import simulate_servo, target_points


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


TARGET_MS = 50.0


def main() -> int:
    P = target_points(4)
    for rule in ("fixed", "lookahead"):
        dt = best_of(lambda r=rule: simulate_servo(P, initial_pose(0.5), n_steps=60, gamma_rule=r))
        print(
            f"simulate_servo, 60 steps, {rule:9s}: {1e3 * dt:7.1f} ms ({1e6 * dt / 60:.0f} us/step)"
        )
    cases = [
        (gamma_panel, [{"gamma": 1.0}, {"gamma": 1.5}, {"n_points": 6}]),
        (servo_panel, [{"gamma": 1.0}, {"pose_error": 1.0}, {"rule": "lookahead"}]),
        (robustness_panel, [{"gamma": 1.0}, {"noise": 0.01}, {"range_scale": 1.5}]),
    ]
    worst, failed = (0.0, ""), []
    for make, changes in cases:
        panel = make(backend="image")
        updates, draws = [], []
        for _ in range(3):
            for change in changes:
                panel.set(**change)
                if not panel.ok:
                    failed.append(f"{make.__name__}.set({change}): {panel.status}")
                    continue
                total = 1e3 * (panel.last_timing["update"] + panel.last_timing["draw"])
                worst = max(worst, (total, f"{make.__name__}.set({change})"))
                updates.append(panel.last_timing["update"])
                draws.append(panel.last_timing["draw"])
        print(
            f"{make.__name__:17s}: update median {1e3 * np.median(updates):5.1f} ms, "
            f"draw median {1e3 * np.median(draws):5.1f} ms, full draws {panel.full_draws}"
        )
        panel.close()
    return verdict(failed, worst, TARGET_MS, "slowest update")


if __name__ == "__main__":
    sys.exit(main())
