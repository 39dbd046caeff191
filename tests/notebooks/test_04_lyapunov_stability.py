"""Notebook 04 run once in a kernel: its panels open as the text says, every "Try this" holds.

The notebook shows; these tests set each panel to the values its prompt names (in the live
kernel, through ``nbk.run``) and assert what the prompt predicts and that the status line
agrees. The first test runs before any other sets a panel: the state after Run All.
"""

import numpy as np
import pytest
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

HARMONIC = "harmonic oscillator (stable, not attractive)"
VINOGRAD = "Vinograd (attractive, NOT stable)"


def arr(nbk, expr):
    return np.array(nbk.value(f"np.asarray({expr}, dtype=float).tolist()"), dtype=float)


def pixels(nbk, panel, red_channel, radius):
    """How many sign-image pixels of ``panel`` have ``red_channel`` within ``radius`` of 0.

    The pixel at the origin itself is left out: there ``Vdot = 0`` for every candidate.
    """
    r = f"np.hypot(*{panel}.artists['art']['g'])"
    return nbk.value(
        f"int(np.sum(np.isclose(np.asarray({panel}.artists['art']['img'].get_array())[..., 0], "
        f"{red_channel}) & ({r} < {radius}) & ({r} > 1e-9)))"
    )


def red(nbk, panel, radius):
    return pixels(nbk, panel, 0.85, radius)


def yellow(nbk, panel, radius):
    return pixels(nbk, panel, 0.95, radius)


def test_panels_open_in_the_state_their_prompt_starts_from(nbk):
    assert nbk.value("concepts.values") == {"delta": 0.3, "example": HARMONIC}
    assert nbk.value("pendulum.values") == {"a": 1.0, "b": 0.5, "p12": 0.0}
    assert nbk.value("cubic_p.values") == {"sigma": -1.0, "w2": 1.0}
    assert nbk.value("region.values") == {"mu": 1.0, "q": 1.0}
    assert nbk.value("discrete.values") == {"lam": 0.8, "h": 2.0}
    for name in ("concepts", "pendulum", "cubic_p", "region", "discrete"):
        assert nbk.value(f"{name}.ok"), name
    assert "semidefinite" in nbk.value("pendulum.status")
    assert red(nbk, "cubic_p", 1.5) == 0 and nbk.value("cubic_p.status") == "sigma < 0: GAS"
    # the discrete panel opens stable, with both curves on its log axis
    assert "V decreases at every step" in nbk.value("discrete.status")
    norm, V = (
        arr(nbk, "discrete.artists[0].get_ydata()"),
        arr(nbk, "discrete.artists[1].get_ydata()"),
    )
    assert V.size == 41 and np.all(np.diff(V) < 0)
    assert norm.max() > 2  # "the norm first grows, to more than twice ||x_0||"


def test_no_student_cell_drives_a_panel(nbk):
    names = ("concepts", "pendulum", "cubic_p", "region", "discrete")
    for _, src in nbk.cells():
        for name in names:
            assert f"{name}.set(" not in src and f"{name}.artists" not in src, src


def test_concepts_prompt_vinograd_excursion_does_not_shrink(nbk):
    # "pick Vinograd and drag delta down to 0.01: the excursion stays of size about 1"
    peaks = {}
    for delta in (0.3, 0.1, 0.01):
        nbk.run(f"concepts.set(example={VINOGRAD!r}, delta={delta})")
        status = nbk.value("concepts.status")
        assert nbk.value("concepts.ok") and status.startswith("max ||x(t)|| =")
        peaks[delta] = float(status.split()[3])
        lines = [arr(nbk, f"concepts.artists['norms'][{i}].get_ydata()") for i in range(8)]
        assert np.isclose(max(line.max() for line in lines), peaks[delta], rtol=1e-2)
    assert 0.5 < peaks[0.01] < 2.0 and peaks[0.01] > 50 * 0.01


def test_concepts_prompt_harmonic_norm_stays_at_delta(nbk):
    # "the norm stays at delta for ever (stable, not attractive)"
    nbk.run(f"concepts.set(example={HARMONIC!r}, delta=0.3)")
    for i in range(8):
        assert np.allclose(arr(nbk, f"concepts.artists['norms'][{i}].get_ydata()"), 0.3, rtol=1e-3)
    assert float(nbk.value("concepts.status").split()[3]) == pytest.approx(0.3, rel=1e-3)


def test_pendulum_prompt_band_vanishes_then_red_past_b(nbk):
    nbk.run("pendulum.set(p12=0.0)")
    assert yellow(nbk, "pendulum", 1.0) > 20  # the band on x2 = 0 reaches the origin
    nbk.run("pendulum.set(p12=0.25)")  # about b/2
    assert yellow(nbk, "pendulum", 1.0) == 0 and red(nbk, "pendulum", 1.0) == 0
    assert "negative definite" in nbk.value("pendulum.status")
    nbk.run("pendulum.set(p12=0.6)")  # past b = 0.5
    assert red(nbk, "pendulum", 0.5) > 0
    assert "not positive definite" in nbk.value("pendulum.status")
    nbk.run("pendulum.set(p12=0.0)")


def test_cubic_prompt_w2_makes_red_wedges_sigma_positive_is_unstable(nbk):
    nbk.run("cubic_p.set(w2=2.0)")
    assert red(nbk, "cubic_p", 0.5) > 100
    assert "indefinite" in nbk.value("cubic_p.status")
    nbk.run("cubic_p.set(w2=1.0, sigma=0.5)")
    assert red(nbk, "cubic_p", 1.5) > 0  # Vdot = 2 sigma (x1^4 + x2^4) > 0 everywhere
    assert nbk.value("cubic_p.status") == "sigma > 0: unstable"
    nbk.run("cubic_p.set(sigma=-1.0)")


def test_region_prompt_best_q_never_fills_the_basin(nbk):
    cycle_area = nbk.value("float(nb.polygon_area(region.artists['cyc'].get_xydata().T))")
    areas = {}
    for q in (0.1, 0.3, 1.0, 3.0, 10.0):
        nbk.run(f"region.set(q={q})")
        assert nbk.value("region.ok") and nbk.value("region.status").startswith("c = ")
        areas[q] = nbk.value("float(nb.polygon_area(region.artists['ell'].get_xydata().T))")
    best = max(areas, key=areas.get)
    assert best not in (0.1, 10.0)  # an interior q is best: there is something to find
    assert max(areas.values()) < 0.9 * cycle_area  # it never fills the basin
    # "raise mu to 3: the basin changes shape and the estimate follows"
    nbk.run("region.set(q=1.0)")
    cyc1, ell1 = (
        arr(nbk, "region.artists['cyc'].get_xydata()"),
        arr(nbk, "region.artists['ell'].get_xydata()"),
    )
    c1 = nbk.value("region.status")
    nbk.run("region.set(mu=3.0)")
    cyc3 = arr(nbk, "region.artists['cyc'].get_xydata()")
    assert abs(cyc3[:, 1]).max() > 1.5 * abs(cyc1[:, 1]).max()  # the cycle is far taller
    assert nbk.value("region.status") != c1
    assert not np.allclose(ell1, arr(nbk, "region.artists['ell'].get_xydata()"))
    nbk.run("region.set(mu=1.0)")


def test_discrete_prompt_normal_nonnormal_and_unstable(nbk):
    k = np.arange(41)
    nbk.run("discrete.set(h=0.0)")  # normal A: ||x_k|| follows lam^k
    assert np.allclose(arr(nbk, "discrete.artists[0].get_ydata()"), 0.8**k, rtol=1e-12)
    nbk.run("discrete.set(h=5.0)")
    norm, V = (
        arr(nbk, "discrete.artists[0].get_ydata()"),
        arr(nbk, "discrete.artists[1].get_ydata()"),
    )
    assert np.all(np.diff(norm[:4]) > 0)  # the norm climbs for several steps ...
    assert np.all(np.diff(V) < 0)  # ... while x'Px falls at every step
    assert "V decreases at every step" in nbk.value("discrete.status")
    nbk.run("discrete.set(lam=1.05)")
    assert "no P exists, unstable" in nbk.value("discrete.status")
    norm = arr(nbk, "discrete.artists[0].get_ydata()")
    assert norm[-1] > 10 * norm[0] and arr(nbk, "discrete.artists[1].get_ydata()").size == 0
    nbk.run("discrete.set(lam=0.8, h=2.0)")


def test_exercises_unanswered_and_answerable_with_the_given_symbols(nbk):
    for check in ("vdot", "class", "stability_type", "lyapunov_P", "jacobian", "first_step"):
        res = f"nb.check_{check}(...)"
        assert nbk.value(f"({res}.answered, {res}.passed)") == [False, False], check
    # exercise 5's cell defines a, b: a student's answer in them is checked, no NameError
    assert nbk.value("nb.check_jacobian(sp.Matrix([[0, 1], [a, -b]])).passed")
    assert not nbk.value("nb.check_jacobian(sp.Matrix([[0, 1], [-a, -b]])).passed")
