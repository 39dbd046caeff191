"""Notebook 02 run once in a kernel; its two panels and their "Try this" prompts checked there.

The prompt of each panel is stated twice (in the markdown cell above it and in the panel);
both are tested against what the panel does from its defaults.
"""

import pytest
from kernel import prompt
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check


def markdown_with(nbk, phrase: str) -> str:
    (text,) = (src for _, src in nbk.cells("markdown") if phrase in src)
    return " ".join(text.split())


@pytest.mark.parametrize(
    ("panel", "factory"),
    [
        ("oc_panel", "nb.optimal_control_panel(x0, backend='image')"),
        ("mpc_live", "nb.mpc_panel(x0, n_steps=30, backend='image')"),
    ],
)
def test_after_run_all_every_panel_shows_its_defaults(nbk, panel, factory):
    assert nbk.value(f"{panel}.values == {factory}.values")
    assert nbk.value(f"{panel}.values['r']") == 0.1  # on the grid, not 0.09999999999999999


def test_optimal_control_panel_certifies_its_defaults(nbk):
    # the defaults T = 25, r = 0.1, u_max = 5 used to report "update failed ... 8.4e-05"
    nbk.run("oc_panel.reset()")
    status = nbk.value("oc_panel.status")
    assert nbk.value("oc_panel.ok") and "KKT residual" in status and "NOT" not in status
    assert nbk.value("float(oc_panel.status.split('KKT residual ')[1])") < 1e-5


def test_optimal_control_panel_never_certifies_an_uncertified_plan(nbk):
    # up to T = 30 every plan at every r and u_max of a coarse grid passes the check; past
    # it single shooting gets ill-conditioned and the status says "NOT certified"
    verdicts = nbk.value(
        "[(T, r, u, oc_panel.set(T=T, r=r, u_max=u) or oc_panel.ok, oc_panel.status)"
        " for T in (5.0, 20.0, 30.0) for r in (0.01, 0.3, 2.0) for u in (2.0, 5.0, 15.0)]"
    )
    for T, r, u_max, ok, status in verdicts:
        assert ok and "NOT" not in status, (T, r, u_max, status)
    nbk.run("oc_panel.set(T=60.0, r=0.1, u_max=5.0)")
    status = nbk.value("oc_panel.status")
    kkt = float(status.split("KKT residual ")[1].split()[0])
    assert (kkt > 1e-5) == ("NOT certified optimal" in status)
    nbk.run("oc_panel.reset()")


def test_optimal_control_prompt(nbk):
    text = markdown_with(nbk, "*Try this:* lower `u_max` to 2")
    assert "only slow the fall" in text and "raise `r` to 2: the torque barely changes" in text
    assert "raise r to 2: the torque barely changes" in prompt(nbk, "oc_panel")
    # "the 3.9 N m that gravity needs at 0.4 rad": a sin(0.4) / b
    assert nbk.value("round(float(a * np.sin(0.4) / b), 1)") == 3.9
    nbk.run("oc_panel.reset(); oc_panel.set(u_max=2.0)")
    u = nbk.value("oc_panel.artists['u'].get_ydata().tolist()")
    theta = nbk.value("oc_panel.artists['theta'].get_ydata().tolist()")
    assert nbk.value("oc_panel.ok") and max(abs(v) for v in u) <= 2.0 + 1e-9
    assert sum(abs(v) > 2.0 - 1e-6 for v in u) > len(u) // 2  # rides its bound ...
    assert theta[-1] > 1.6  # ... and the pendulum falls over
    # back at u_max = 5, raise r to 2: the torque barely changes, the final angle grows
    rms, end = [], []
    for r in (0.1, 2.0):
        nbk.run(f"oc_panel.set(u_max=5.0, r={r})")
        u = nbk.value("oc_panel.artists['u'].get_ydata()[:-1].tolist()")
        rms.append((sum(v * v for v in u) / len(u)) ** 0.5)
        end.append(nbk.value("float(oc_panel.artists['theta'].get_ydata()[-1])"))
        assert nbk.value("oc_panel.ok") and "NOT" not in nbk.value("oc_panel.status")
    assert abs(rms[1] - rms[0]) < 0.02 * rms[0]
    assert end[1] > 3 * end[0]
    # T = 3: the plan stops caring what happens after 0.3 s
    nbk.run("oc_panel.reset(); oc_panel.set(T=3.0)")
    u = nbk.value("oc_panel.artists['u'].get_ydata().tolist()")
    assert len(u) == 4 and max(abs(v) for v in u) < 0.2 * 5.0  # hardly acts ...
    assert nbk.value("float(oc_panel.artists['theta'].get_ydata()[-1])") > 0.4  # still falling
    assert "KKT residual" in nbk.value("oc_panel.status")
    # what the notebook cell used to drive: a bound of 2 over 15 steps
    nbk.run("oc_panel.set(u_max=2.0, T=15)")
    u = nbk.value("oc_panel.artists['u'].get_ydata().tolist()")
    assert nbk.value("oc_panel.ok") and len(u) == 16 and max(abs(v) for v in u) <= 2.0 + 1e-9
    nbk.run("oc_panel.reset()")


def test_mpc_prompt(nbk):
    text = markdown_with(nbk, "`T = 4`")
    assert "set `T = 4` and press **Run**: the pendulum falls" in text and "both fall" in text
    assert "set T = 4 and Run: the pendulum falls" in prompt(nbk, "mpc_live")
    nbk.run("mpc_live.reset()")
    theta_before = nbk.value("mpc_live.artists['theta'].get_ydata().tolist()")
    nbk.run("mpc_live.set(T=4.0); mpc_live.run()")
    assert nbk.value("mpc_live.ok") and "NOT stabilised" in nbk.value("mpc_live.status")
    assert theta_before != nbk.value("mpc_live.artists['theta'].get_ydata().tolist()")
    nbk.run("mpc_live.set(terminal_cost=True); mpc_live.run()")
    assert nbk.value("mpc_live.ok") and nbk.value("mpc_live.status").startswith("stabilised")
    assert nbk.value("mpc_live.progress_bar.value") == 100
    # untick it and find the shortest T that brings it up within the 3 s shown: longer than
    # the horizon plot's threshold (stability near upright only)
    shortest = None
    for T in range(4, 21):
        nbk.run(f"mpc_live.set(T={float(T)}, terminal_cost=False); mpc_live.run()")
        if nbk.value("mpc_live.status").startswith("stabilised"):
            shortest = T
            break
    assert shortest is not None and shortest > nbk.value("int(T_stable[0])")
    # u_max = 2.5: under MPC and under the clipped LQR the pendulum falls over
    nbk.run("mpc_live.reset(); mpc_live.set(u_max=2.5); mpc_live.run()")
    assert nbk.value("mpc_live.ok") and "NOT stabilised" in nbk.value("mpc_live.status")
    for line in ("theta", "theta_lqr"):
        assert nbk.value(f"float(abs(mpc_live.artists[{line!r}].get_ydata()).max())") > 1.6
    nbk.run("mpc_live.reset()")


def test_exercise_4_comes_before_the_erratum_that_answers_it(nbk):
    cells = [src for _, src in nbk.cells("code")]
    exercise = next(i for i, s in enumerate(cells) if "check_printed_cost_effect" in s)
    erratum = next(i for i, s in enumerate(cells) if "2.2-applied-input-unweighted" in s)
    assert exercise < erratum
