"""Notebook 07 (visual servoing) in a real kernel: its panels and every "Try this" prompt.

The notebook only shows; these tests set each panel to the values its prompt names and
check that what the prompt predicts happens, and that the status line agrees.
"""

import math

import pytest
from kernel import assert_answers_not_before
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

DEFAULTS = {
    "g_panel": {"gamma": 0.5, "n_points": 4.0},
    "loop_panel": {
        "gamma": 0.5,
        "dT": 0.1,
        "n_points": 4.0,
        "pose_error": 0.5,
        "rule": "fixed",
        "speed limit": False,
    },  # fmt: skip
    "rob_panel": {"gamma": 0.5, "noise": 0.005, "range_scale": 1.0, "pose_error": 0.3},
}
V_LIN = "panel.artists['linear'].get_ydata()"


@pytest.fixture
def reset(nbk):
    """Put every panel back to its defaults after a test drove it."""
    yield nbk
    nbk.run("; ".join(f"{name}.reset()" for name in DEFAULTS))


def test_panels_open_in_the_state_their_text_starts_from(nbk):
    for name, values in DEFAULTS.items():
        assert nbk.value(f"{name}.values") == values
        assert nbk.value(f"{{n: c.value for n, c in {name}.controls.items()}}") == values
        assert nbk.value(f"{name}.ok"), nbk.value(f"{name}.status")
    assert "escaped" not in nbk.value("loop_panel.status")  # not left in a failure state
    assert nbk.value("loop_panel.status").startswith("ran 60 steps")


def test_unanswered_exercises_say_not_answered_yet(nbk):
    checks = [i for i, src in nbk.cells() if "nb.check_" in src and "..." in src]
    assert len(checks) == 6
    for i in checks:
        assert "not answered yet" in nbk.outputs_text(i).lower(), (i, nbk.outputs_text(i))


def test_no_answer_before_its_check(nbk):
    before = {  # exercise check -> forms of its answer that must not appear above it
        "nb.check_translation_partition(": ["L_point", "L_notes", "jacobian([*v, *w])"],
        "nb.check_lyapunov_ratio(": ["1 - 0.5 * 1.5", "-gamma(2-gamma) V", "(1 - gamma)**2"],
    }
    assert_answers_not_before(nbk, before)


def test_square_pinv_law_decreases_v_uniformly(nbk):
    # moved from the notebook (it gave exercise 2 away): Delta V = -gamma (2 - gamma) V
    ratio = nbk.value("float(np.sum(runs3[0.5].x[:, 1] ** 2) / np.sum(e3**2))")
    assert math.isclose(ratio, 1 - 0.5 * 1.5, rel_tol=1e-9)


def test_each_figure_once_and_no_stray_reprs(nbk):
    sweep = next(i for i, src in nbk.cells() if "codes = np.array(" in src)
    images = [o for o in nbk.nb.cells[sweep].outputs if "image/png" in o.get("data", {})]
    assert len(images) == 1
    for i, _ in nbk.cells():
        for out in nbk.nb.cells[i].outputs:
            text = out.get("data", {}).get("text/plain", "")
            assert not text.startswith(("Text(", "[<matplotlib", "<matplotlib")), (i, text)


def _gamma_panel(nbk, **values):
    nbk.run(f"panel = g_panel; panel.set(**{values!r})")
    lin = nbk.value(f"[float(v) for v in {V_LIN}]")
    return lin, nbk.value("panel.status")


def test_try_this_gamma_panel(reset):
    nbk = reset
    # "with N = 3 set gamma = 1: the linear model reaches the reference in one step"
    lin, status = _gamma_panel(nbk, gamma=1.0, n_points=3)
    assert lin[1] < 1e-20 * lin[0] and "linear model converges" in status
    # "at gamma = 1.8 the linear model still converges, but the true camera already runs away"
    lin, status = _gamma_panel(nbk, gamma=1.8)
    assert lin[-1] < 1e-6 * lin[0] and "linear model converges" in status
    assert "escaped" in status and "running away" in status
    # "past 2 (2.1) the linear model diverges too (V grows about 2000-fold in 40 steps)"
    lin, status = _gamma_panel(nbk, gamma=2.1)
    assert math.isclose(lin[-1] / lin[0], 1.1**80, rel_tol=1e-6)  # |1 - gamma|^(2 * 40)
    assert "linear model diverges" in status and " ok" not in status
    # "with N = 4 the true camera still converges at gamma = 1.9"
    _, status = _gamma_panel(nbk, gamma=1.9, n_points=4)
    assert status.endswith("from the reference pose") and "ran 40 steps" in status
    assert nbk.value("float(panel.artists['true'].get_ydata()[-1])") < 1e-2 * lin[0]


def test_try_this_servo_panel(reset):
    nbk = reset
    run = "loop_panel.state['run']"
    # "raise pose_error to 1.25: the fixed gain fails (escaped; V grew), lookahead converges"
    nbk.run("loop_panel.set(pose_error=1.25)")
    assert "escaped" in nbk.value("loop_panel.status")
    assert nbk.value(f"bool(np.nanmax({run}.dV) > 0)")
    nbk.run("loop_panel.set(rule='lookahead')")
    assert nbk.value("loop_panel.status").startswith("ran 60 steps")
    assert nbk.value(f"float({run}.position_error[-1])") < 1e-6
    # "back at 0.5, change dT: without the speed limit the same samples, with it the path changes"
    nbk.run(f"loop_panel.set(rule='fixed', pose_error=0.5, dT=0.1); _s1 = {run}.s.copy()")
    nbk.run(f"loop_panel.set(dT=0.3); _s3 = {run}.s.copy()")
    assert nbk.value("bool(np.allclose(_s1, _s3))")
    nbk.run(f"loop_panel.set(**{{'speed limit': True}}); _l3 = {run}.s.copy()")
    nbk.run(f"loop_panel.set(dT=0.1); _l1 = {run}.s.copy()")
    assert not nbk.value("bool(np.allclose(_l1, _l3))")
    assert "peak |v| = 0.5 m/s" in nbk.value("loop_panel.status")


def test_try_this_robustness_panel(reset):
    nbk = reset
    floors = []
    # "raise gamma with the noise on: the error settles on the predicted floor, which rises"
    for gamma in (0.5, 1.0, 1.5):
        nbk.run(f"rob_panel.set(gamma={gamma})")
        floor = nbk.value("float(rob_panel.artists['floor'].get_ydata()[0])")
        rms = nbk.value("float(np.sqrt(np.mean(rob_panel.artists['error'].get_ydata()[40:] ** 2)))")
        assert math.isclose(rms, floor, rel_tol=0.25)
        assert "inside" in nbk.value("rob_panel.status")
        floors.append(floor)
    assert floors[0] < floors[1] < floors[2]
    # "set range_scale to 2: the largest gamma that still converges is just below 2/kappa = 1"
    nbk.run("rob_panel.set(range_scale=2.0, gamma=0.95)")
    status = nbk.value("rob_panel.status")
    assert "inside" in status and "ran 120 steps" in status
    err = nbk.value("[float(v) for v in rob_panel.artists['error'].get_ydata()[[0, -1]]]")
    assert err[1] < 0.5 * err[0]
    nbk.run("rob_panel.set(gamma=1.0)")
    status = nbk.value("rob_panel.status")
    assert "OUTSIDE" in status and "escaped" in status
