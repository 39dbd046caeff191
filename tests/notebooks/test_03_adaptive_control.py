"""Notebook 03 run once in a kernel; its panels, prompts and exercise order checked there."""

import pytest
from kernel import prompt
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

PANELS = {
    "p_sched": "scheduling_panel",
    "p_mrac": "mrac_panel",
    "p_two": "second_order_panel",
}


def status(nbk, panel: str) -> str:
    return nbk.value(f"{panel}.status")


@pytest.mark.parametrize("panel", PANELS)
def test_after_run_all_every_panel_shows_its_defaults(nbk, panel):
    # the scheduling panel used to be left on a diverged run, the MRAC panel on 'sine'
    assert nbk.value(f"{panel}.values == nb.{PANELS[panel]}(backend='image').values")
    assert nbk.value(f"{panel}.ok") and not status(nbk, panel).startswith("diverged")


def test_scheduling_prompt(nbk):
    text = prompt(nbk, "p_sched")
    assert "pick 'fixed, designed at 2 kPa' and watch it diverge" in text
    nbk.run("p_sched.reset()")
    calm = status(nbk, "p_sched")
    assert calm.startswith("tracking error")
    peak = float(calm.split("peak ")[1].split()[0])
    n_before = nbk.value("len(p_sched.artists[0].get_ydata())")
    nbk.run("p_sched.set(controller='fixed, designed at 2 kPa')")
    diverged = status(nbk, "p_sched")
    # exponential growth, no finite escape time: "past the escape bound" (issue 18)
    assert nbk.value("p_sched.ok") and diverged.startswith(
        "diverged: past the escape bound at t = "
    )
    assert float(diverged.split("t = ")[1].split()[0]) > 10.0  # once the aircraft is fast
    after = nbk.value("p_sched.artists[0].get_ydata().tolist()")
    assert len(after) < n_before  # drawn up to the escape
    nbk.run(
        "p_sched.set(controller='schedule, interpolated', T_tr=0.5, tau_s=1.0)"
    )  # the fast transition
    burst = float(status(nbk, "p_sched").split("peak ")[1].split()[0])
    assert burst > 2.5 * peak
    nbk.run("p_sched.reset()")


def test_mrac_prompt(nbk):
    text = prompt(nbk, "p_mrac")
    assert "switch to 'sine'" in text and "raise gamma to 5" in text and "A = 0" in text
    nbk.run("p_mrac.reset()")
    k_none = nbk.value("float(p_mrac.artists[2].get_ydata()[-1])")
    assert abs(k_none - 3.0) > 0.5  # k stops short of k* ...
    assert status(nbk, "p_mrac").startswith("tracking error -> 0, estimates NOT converged")
    nbk.run("p_mrac.set(reference='sine')")
    k_sine = nbk.value("float(p_mrac.artists[2].get_ydata()[-1])")
    assert abs(k_sine - 3.0) < 0.5 * abs(k_none - 3.0)  # heads for k* ...
    nbk.run("p_mrac.set(gamma=5.0)")
    assert abs(nbk.value("float(p_mrac.artists[2].get_ydata()[-1])") - 3.0) < 0.01
    assert status(nbk, "p_mrac").startswith("converged: k = 3.00")  # ... and gets there
    nbk.run("p_mrac.set(A=0.0)")
    assert "estimates NOT converged" in status(nbk, "p_mrac")  # no excitation
    nbk.run("p_mrac.reset()")


def test_second_order_prompt(nbk):
    text = prompt(nbk, "p_two")
    assert "push gamma past 8 (A = 1)" in text and "gamma = 20 they run away" in text
    nbk.run("p_two.reset(); p_two.set(gamma=9.0)")
    assert status(nbk, "p_two").startswith("NOT converged")  # past 8: no convergence
    nbk.run("p_two.set(gamma=20.0)")
    runaway = status(nbk, "p_two")
    assert runaway.startswith("estimates DIVERGE")  # never "ok" while they run off
    assert nbk.value("float(abs(p_two.artists[3].get_ydata()).max())") > 20.0
    nbk.run("p_two.set(law='Lyapunov')")
    assert status(nbk, "p_two").startswith("converged: theta1 = -1.00")
    nbk.run("p_two.set(law='MIT rule', A=3.0, gamma=40.0)")
    # grows without a finite escape time: never "ok", and says the estimates run off
    assert status(nbk, "p_two").startswith(("diverged: past the escape bound", "estimates DIVERGE"))
    nbk.run("p_two.set(law='Lyapunov')")
    lyapunov = status(nbk, "p_two")
    assert lyapunov.startswith(("converged", "tracking error -> 0")), lyapunov
    nbk.run("p_two.reset()")


def test_mit_rule_status_below_the_threshold(nbk):
    nbk.run("p_two.reset(); p_two.set(gamma=4.0)")
    assert status(nbk, "p_two").startswith("converged: theta1 = -1.00 (true -1.00), theta2 = 1.00")
    nbk.run("p_two.reset()")


def _code_index(nbk, text: str) -> int:
    return next(i for i, src in nbk.cells("code") if text in src)


def _markdown_index(nbk, text: str) -> int:
    return next(i for i, src in nbk.cells("markdown") if text in src)


@pytest.mark.parametrize(
    ("check", "first_giveaway"),
    [
        ("check_schedule_gain", ("code", "table = {q: nb.design_gains(q)")),  # prints kp(10)
        ("check_lyapunov_conclusion", ("code", '"3.2.4-claim"')),
        ("check_lyapunov_conclusion", ("markdown", "**What this proves, and what it does not.**")),
        ("check_filtered_input", ("code", '"3.3.2-filtered"')),
        ("check_ideal_parameters", ("code", '"3.3.1-theta2"')),
    ],
)
def test_exercises_come_before_what_answers_them(nbk, check, first_giveaway):
    kind, text = first_giveaway
    where = _code_index(nbk, text) if kind == "code" else _markdown_index(nbk, text)
    assert _code_index(nbk, f"nb.{check}(") < where


def test_numbers_in_the_prose(nbk):
    # "qbar rises from 1.9 to 30 kPa", "the tracking error triples"
    qbar = nbk.value("[float(sched['qbar'][0]), float(sched['qbar'][-1])]")
    assert round(qbar[0], 1) == 1.9 and round(qbar[1]) == 30
    ratio = nbk.value("nb.tracking_rms(weak) / nb.tracking_rms(sched)")
    assert 2.7 < ratio < 3.5
