"""One-call phase portrait against python-control's ``phase_plane_plot``, same systems.

Run with ``.venv/bin/python benchmarks/bench_phase_portrait.py [--repeat N]``. Both draw
into an Agg figure and the canvas is rendered (``fig.canvas.draw()``) inside the timing.

Features compared on each system (same box):

* nlctrl ``phase_portrait(system, box)``: equilibria found (symbolic + Newton) **and
  classified**, streamlines, saddle separatrices (stable and unstable manifolds),
  36 trajectories with escapes marked.
* python-control ``phase_plane_plot(sys, box, 12)``: its defaults, streamplot,
  equilibrium points (found by ``find_eqpt`` from a grid) and separatrices; no
  classification and no trajectories beyond the streamplot.

The target (issue 20) is nlctrl at least 3x faster with at least the same features. The last
line is ``ok:`` or ``OVER:`` with the smallest speed-up over the systems; the script exits
non-zero when python-control is missing or a run fails.
"""

import argparse
import sys
import time
import warnings

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import sympy as sp  # noqa: E402

from nlctrl_helpers.widgets.phase_portrait import phase_portrait  # noqa: E402

x1, x2 = sp.symbols("x1 x2")
_H = 17.76 * x1 - 103.79 * x1**2 + 229.62 * x1**3 - 226.31 * x1**4 + 83.72 * x1**5

# name: (sympy field, box [(lo, hi), (lo, hi)])
SYSTEMS = {
    "pendulum with friction (Khalil Ex. 2.2)": (
        [x2, -sp.sin(x1) - 0.5 * x2],
        [(-2 * np.pi - 0.5, 2 * np.pi + 0.5), (-3.0, 3.0)],
    ),
    "tunnel diode (Khalil Ex. 2.1)": (
        [0.5 * (-_H + x2), 0.2 * (-x1 - 1.5 * x2 + 1.2)],
        [(-0.4, 1.6), (-0.4, 1.6)],
    ),
    "Van der Pol, eps = 1 (Khalil Ex. 2.6)": (
        [x2, -x1 + (1 - x1**2) * x2],
        [(-3.0, 3.0), (-3.0, 3.0)],
    ),
}


def best_of(func, repeat):
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        samples.append(time.perf_counter() - t0)
        plt.close("all")
    return min(samples), float(np.median(samples))


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=3)
    repeat = parser.parse_args().repeat
    try:
        import control
    except ImportError:
        print("OVER: python-control is not installed, nothing to compare")
        return 1

    ratios = []
    print(f"{'system':<42s} {'nlctrl (ms)':>12s} {'control (ms)':>13s} {'speed-up':>9s}")
    for name, (f, box) in SYSTEMS.items():
        fn = sp.lambdify([x1, x2], f, "numpy")

        def updfcn(t, x, u, params, fn=fn):
            return np.array(fn(x[0], x[1]), dtype=float)

        csys = control.nlsys(updfcn, states=2, inputs=0, outputs=2, name="s")
        limits = [box[0][0], box[0][1], box[1][0], box[1][1]]

        def ours(f=f, box=box):
            res = phase_portrait((f, [x1, x2]), box)
            res.fig.canvas.draw()
            return res

        def theirs(csys=csys, limits=limits):
            fig, ax = plt.subplots(figsize=(5.5, 4.8))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                control.phase_plane_plot(csys, limits, 12, ax=ax)
            fig.canvas.draw()

        try:
            res = ours()
            n_eq, types = len(res.equilibria), [c.type for c in res.classifications]
            plt.close("all")
            t_ours, med_ours = best_of(ours, repeat)
            t_theirs, med_theirs = best_of(theirs, repeat)
        except Exception as exc:  # noqa: BLE001 - report and fail the script
            print(f"OVER: {name}: a run failed: {type(exc).__name__}: {exc}")
            return 1
        ratio = med_theirs / med_ours
        ratios.append(ratio)
        print(
            f"{name:<42s} {1e3 * med_ours:12.0f} {1e3 * med_theirs:13.0f} {ratio:8.1f}x"
            f"   ({n_eq} equilibria: {', '.join(types)})"
        )
    worst = min(ratios)
    verdict = "ok" if worst >= 3.0 else "OVER"
    print(f"{verdict}: phase portrait at least {worst:.1f}x faster than python-control (target 3x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
