"""The one-call phase portrait on textbook systems not in the notes."""

import matplotlib.pyplot as plt
import numpy as np
import pytest
import sympy as sp
from matplotlib.collections import LineCollection

from nlctrl_helpers.core.lyapunov import decrease_region_estimate
from nlctrl_helpers.widgets.phase_portrait import phase_portrait

x1, x2 = sp.symbols("x1 x2")


def teardown_function():
    plt.close("all")


def test_tunnel_diode_portrait_matches_khalil():
    # Khalil (3rd ed.), tunnel-diode circuit (Sections 1.2.2, 2.1): two stable nodes split by the
    # stable manifold of the saddle Q2 = (0.285, 0.61)
    h = 17.76 * x1 - 103.79 * x1**2 + 229.62 * x1**3 - 226.31 * x1**4 + 83.72 * x1**5
    sysm = ([0.5 * (-h + x2), 0.2 * (-x1 - 1.5 * x2 + 1.2)], [x1, x2])
    res = phase_portrait(sysm, [(-0.4, 1.6), (-0.4, 1.6)], t_final=30)
    assert [c.type for c in res.classifications] == ["stable node", "saddle", "stable node"]
    assert isinstance(res.portrait.field, LineCollection)
    # 4 manifold branches of the one saddle; the unstable ones end at the two nodes
    assert len(res.separatrices) == 4
    ends = [
        line.get_xydata()[np.isfinite(line.get_xydata()).all(axis=1)][-1]
        for line in res.separatrices
        if line.get_linestyle() == "-"
    ]
    nodes = res.equilibria.points[:, [0, 2]].T
    for end in ends:
        assert np.min(np.linalg.norm(nodes - end, axis=1)) < 1e-2
    # every seeded trajectory ends near one of the stable nodes
    final = res.trajectories.x[:, :, -1].T
    dist = np.min(np.linalg.norm(final[:, None, :] - nodes[None], axis=2), axis=1)
    assert np.all(dist < 0.05)


def test_escaping_runs_marked_and_nullclines_and_level_sets():
    # x1' = x1^2 - x2, x2' = -x2: runs starting right of the origin escape in finite time
    sysm = ([x1**2 - x2, -x2], [x1, x2])
    res = phase_portrait(
        sysm, 2, nullclines=True, V=x1**2 + x2**2, levels=[0.5, 1.0], separatrices=False
    )
    assert res.trajectories.escaped.any() and not res.trajectories.escaped.all()
    assert len(res.nullclines) == 2
    assert list(res.portrait.contours.levels) == [0.5, 1.0]
    assert res.separatrices == []


def test_region_estimate_is_drawn():
    sysm = ([-x1 + x1**3 + x2, -x2], [x1, x2])
    est = decrease_region_estimate(sysm, np.eye(2), radius=2.0)
    res = phase_portrait(sysm, 1.5, estimate=est, trajectories=False, separatrices=False)
    b = res.estimate_line.get_xydata()
    assert est.contains(b.T * 0.99).all() and not est.contains(b.T * 1.01).any()


def test_bad_arguments_are_named():
    x3 = sp.Symbol("x3")
    with pytest.raises(ValueError, match="2 states"):
        phase_portrait(([x2, x3, -x1], [x1, x2, x3]), 1)
    with pytest.raises(ValueError, match="field"):
        phase_portrait(([x2, -x1], [x1, x2]), 1, field="arrows")
