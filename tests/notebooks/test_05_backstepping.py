"""Notebook 05 run once in a kernel: panels open as the text says, every "Try this" holds,
and every number its prose quotes is pinned here.

The first test runs before any other sets a panel: it sees the state after Run All.
"""

import re

import numpy as np
import pytest
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

PANELS = ("panel", "limit_panel", "chain_panel")


def arr(nbk, expr):
    return np.array(nbk.value(f"np.asarray({expr}, dtype=float).tolist()"), dtype=float)


def status_peak(nbk, panel):
    """The peak effort the status line of ``panel`` reports (``peak |nu| = 764.5 at ...``)."""
    status = nbk.value(f"{panel}.status")
    match = re.match(r"peak \|\w+\| = ([-\d.e+]+) at t = ", status)
    assert match, status
    return float(match.group(1))


def line_peak(nbk, panel, name):
    return float(np.abs(arr(nbk, f"{panel}.artists[{name!r}].get_ydata()")).max())


def test_panels_open_in_the_state_their_prompt_starts_from(nbk):
    assert nbk.value("panel.values") == {"k1": 5.0, "k2": 5.0, "xi0": 1.8, "eta0": 7.4}
    assert nbk.value("limit_panel.values") == {"u_max": 800.0}
    assert nbk.value("chain_panel.values") == {"k1": 5.0, "k2": 5.0, "k3": 5.0}
    for name in PANELS:
        assert nbk.value(f"{name}.ok"), name
    # "peak effort about 760, in the status line" (eta0 = 7.4 lies on its slider grid; the
    # panel samples 301 points, so it reports 762 of the 764.5 the table finds)
    assert 755 < status_peak(nbk, "panel") < 765
    assert status_peak(nbk, "panel") == pytest.approx(line_peak(nbk, "panel", "nu"), rel=1e-3)
    assert nbk.value("limit_panel.status").startswith("converges")
    assert not nbk.value("limit_panel.artists['escape'].get_visible()")
    assert 115 < status_peak(nbk, "chain_panel") < 125  # "peak |u| about 120"


def test_no_student_cell_drives_a_panel(nbk):
    for _, src in nbk.cells():
        for name in PANELS:
            assert f"{name}.set(" not in src and f"{name}.artists" not in src, src


def test_response_prompt_k1_half_doubles_the_peak(nbk):
    before = status_peak(nbk, "panel")
    nbk.run("panel.set(k1=0.5)")
    after = status_peak(nbk, "panel")
    assert nbk.value("panel.ok") and 1.8 < after / before < 2.1  # "double"
    assert after == pytest.approx(line_peak(nbk, "panel", "nu"), rel=1e-3)
    nbk.run("panel.reset()")
    assert status_peak(nbk, "panel") == pytest.approx(before, rel=1e-9)


def test_response_prompt_swapped_gains_change_only_z(nbk):
    names = ("xi", "eta", "z", "nu")
    nbk.run("panel.set(k1=5.0, k2=0.5)")
    a = {n: arr(nbk, f"panel.artists[{n!r}].get_ydata()") for n in names}
    nbk.run("panel.set(k1=0.5, k2=5.0)")
    b = {n: arr(nbk, f"panel.artists[{n!r}].get_ydata()") for n in names}
    for n in ("xi", "eta", "nu"):
        assert np.allclose(a[n], b[n], rtol=1e-4, atol=1e-3 * np.abs(a[n]).max()), n
    assert not np.allclose(a["z"], b["z"], atol=1e-2)
    nbk.run("panel.reset()")


def test_response_prompt_small_start_needs_little_effort(nbk):
    # "back at k1 = k2 = 5, start from (0.5, 0): the peak drops from about 760 to about 20"
    nbk.run("panel.set(xi0=0.5, eta0=0.0)")
    assert nbk.value("panel.ok") and 15 < status_peak(nbk, "panel") < 25
    nbk.run("panel.reset()")


def test_limit_prompt_steps_of_50(nbk):
    nbk.run("limit_panel.set(u_max=750.0)")
    assert nbk.value("limit_panel.status").startswith("converges")
    nbk.run("limit_panel.set(u_max=700.0)")
    status = nbk.value("limit_panel.status")
    assert status.startswith("escaped at t = ")
    t_700 = float(status.split()[4])
    assert 0.07 < t_700 < 0.09  # "at about 0.08 s"
    assert nbk.value("limit_panel.artists['escape'].get_visible()")
    assert arr(nbk, "limit_panel.artists['escape'].get_xdata()")[0] == pytest.approx(
        t_700, abs=1e-4
    )
    assert line_peak(nbk, "limit_panel", "nu") <= 700.0 + 1e-9
    nbk.run("limit_panel.set(u_max=300.0)")
    t_300 = float(nbk.value("limit_panel.status").split()[4])
    T_open = nbk.value("T_escape")
    assert T_open == pytest.approx(0.044, abs=5e-4)  # "the open-loop escape at 0.044 s"
    assert T_open < t_300 < t_700 and t_300 == pytest.approx(0.05, abs=5e-3)
    nbk.run("limit_panel.reset()")
    assert nbk.value("limit_panel.status").startswith("converges")


def test_limit_threshold_quoted_in_section_7(nbk):
    # "converges if u_max is at least about 744 (a little below the peak effort of 764)"
    nbk.run(
        "def _escapes(level):\n"
        "    run = nb.simulate(limited, nb.NOTES_X0, nb.NOTES_T_FINAL, {'u_max': level})\n"
        "    return run.status == 'escaped'"
    )
    assert nbk.value("_escapes(743.5)") and not nbk.value("_escapes(744.5)")
    assert nbk.value("rows[0][3]") == pytest.approx(764, abs=1)  # the (5, 5) row


def test_chain_prompt_slow_mode_then_unit_gains(nbk):
    nbk.run("chain_panel.set(k3=0.2)")
    assert nbk.value("chain_panel.ok")
    eig = nbk.value(
        "sorted(np.linalg.eigvals(np.array(chain.A_z.subs(dict(zip(chain.gains, [5, 5, 0.2]))),"
        " dtype=float)).real.tolist())"
    )
    assert eig[-1] == pytest.approx(-0.4, abs=0.02)  # "an eigenvalue of A_z near -0.4"
    x1 = arr(nbk, "chain_panel.artists['x1'].get_ydata()")
    assert x1[-1] == pytest.approx(0.2, abs=0.01)  # "not settled after 4 s (x1(4) ~ 0.2)"
    assert 10 < status_peak(nbk, "chain_panel") < 18  # "far smaller (about 14)"
    nbk.run("chain_panel.set(k1=1.0, k2=1.0, k3=1.0)")
    peak = status_peak(nbk, "chain_panel")
    assert 3 < peak < 5  # "the peak of u is about 4"
    assert peak == pytest.approx(line_peak(nbk, "chain_panel", "u"), rel=1e-3)
    # each plot's scale follows its curves: the effort axis is no longer sized for 120
    low, high = nbk.value("list(chain_panel.fig.axes[2].get_ylim())")
    u = arr(nbk, "chain_panel.artists['u'].get_ydata()")
    assert (u.max() - u.min()) / (high - low) > 0.25  # was 1.7% of the old fixed (-250, 60)
    nbk.run("chain_panel.reset()")
    assert 115 < status_peak(nbk, "chain_panel") < 125


def test_gain_scan_quoted_numbers(nbk):
    rows = {(a, b): (n0, p) for a, b, n0, p in nbk.value("[r[:4] for r in rows]")}
    assert rows[5, 5][0] == pytest.approx(-670, abs=5)  # "nu(0) ~ -670"
    assert 760 < rows[5, 5][1] < 770  # "peaks near 760"
    peak = {g: p for g, (_, p) in rows.items()}
    assert peak[0.5, 5] > 1.8 * peak[5, 5] and peak[2, 2] > peak[5, 5]  # smaller gains: larger
    assert peak[10, 10] > peak[5, 5]  # larger gains: larger too ...
    assert peak[10, 10] == pytest.approx(abs(rows[10, 10][0]), rel=1e-9)  # ... it is |nu(0)|
    assert peak[6, 6] == min(peak.values()) and peak[6, 6] < peak[5, 5]  # smallest near 6


def test_chain_stays_below_its_lyapunov_bound(nbk):
    # V <= V(0) exp(-2 k_min t) with k_min = 2 (shown in the notebook without the formula)
    V, t = arr(nbk, "chain_run['V']"), arr(nbk, "chain_run.t")
    assert np.all(V <= V[0] * np.exp(-2 * 2.0 * t) * (1 + 1e-6))


def test_exercise_answers_not_given_away_in_figures(nbk):
    # exercise 6 asks for the rate: the chain figure (the last `fig`) names no formula
    texts = nbk.value(
        "[t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]"
    )
    assert texts and not any("exp" in t or "k_min" in t for t in texts)


def test_exercises_unanswered_report_not_answered(nbk):
    for answer, check in [
        ("answer_escape", "check_escape_time"),
        ("answer_phi", "check_virtual_control"),
        ("answer_law", "check_control_law"),
        ("answer_effort", "check_initial_effort"),
        ("answer_equilibrium", "check_equilibrium"),
        ("answer_decay", "check_decay_rate"),
    ]:
        res = f"nb.{check}({answer})"
        assert nbk.value(f"({res}.answered, {res}.passed)") == [False, False], check


def test_errata_rows_of_this_notebook(nbk):
    assert nbk.value("len(rows_05)") == 7
    assert nbk.value("sum(row.is_erratum for row in rows_05)") == 5
