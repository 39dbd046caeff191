"""Timings of the visual-servoing helpers (notebook 07): simulation steps and panel updates.

Run: .venv/bin/python benchmarks/bench_servoing.py
"""

import time

import numpy as np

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


def main():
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
    for make, changes in cases:
        panel = make(backend="image")
        updates, draws = [], []
        for _ in range(3):
            for change in changes:
                panel.set(**change)
                updates.append(panel.last_timing["update"])
                draws.append(panel.last_timing["draw"])
        print(
            f"{make.__name__:17s}: update median {1e3 * np.median(updates):5.1f} ms, "
            f"draw median {1e3 * np.median(draws):5.1f} ms, full draws {panel.full_draws}"
        )
        panel.close()


if __name__ == "__main__":
    main()
