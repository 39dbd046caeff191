"""Notebook 00 (start here) in a real kernel: the oscillator panel and its "Try this" prompt."""

import pytest
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check


@pytest.fixture
def reset(nbk):
    yield nbk
    nbk.run("panel.reset()")


def test_panel_opens_in_the_state_its_text_starts_from(nbk):
    assert nbk.value("panel.values") == {"zeta": 0.2, "omega": 2.0}
    assert nbk.value("{n: c.value for n, c in panel.controls.items()}") == {
        "zeta": 0.2,
        "omega": 2.0,
    }
    assert nbk.value("panel.ok"), nbk.value("panel.status")


def test_exercise_unanswered_says_not_answered_yet(nbk):
    (i,) = (i for i, src in nbk.cells() if "nb.check_" in src and "..." in src)
    assert "not answered yet" in nbk.outputs_text(i).lower()


def test_try_this_critical_damping_then_none(reset):
    nbk = reset
    before = nbk.value("panel.artists['x'].get_ydata().tolist()")
    assert min(before) < -0.3  # zeta = 0.2 overshoots below zero
    # "set zeta to 1: x falls to 0 without going below it"
    nbk.run("panel.set(zeta=1.0)")
    assert nbk.value("panel.ok"), nbk.value("panel.status")
    x = nbk.value("panel.artists['x'].get_ydata().tolist()")
    assert x != before and min(x) > -1e-9 and x[-1] < 1e-3
    # "then 0: the spiral closes into an ellipse, the oscillation never dies out"
    nbk.run("panel.set(zeta=0.0)")
    x = nbk.value("panel.artists['x'].get_ydata().tolist()")
    v = nbk.value("panel.artists['v'].get_ydata().tolist()")
    energy = [xi**2 + (vi / 2.0) ** 2 for xi, vi in zip(x, v, strict=True)]  # omega = 2
    assert max(energy) - min(energy) < 1e-4 and max(x[-100:]) > 0.99
