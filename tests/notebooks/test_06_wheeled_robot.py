"""Notebook 06 (wheeled robot) in a real kernel: its panels and every "Try this" prompt.

The notebook only shows; these tests set each panel to the values its prompt names and
check that what the prompt predicts happens, and that the status line agrees.
"""

import math
import re

import pytest
from kernel import assert_answers_not_before
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

STEERING_DEFAULTS = {"x0": -2.0, "y0": 1.0, "theta0_deg": 0.0, "gamma": 1.0, "k": 1.0, "h": 1.0}
NOISE_DEFAULTS = {"v_max": 1.0, "w_max": 1.0, "sigma": 0.0, "r_park": 0.0, "limits": "scale"}
SIGMA = 0.02


@pytest.fixture
def reset(nbk):
    """Put both panels back to their defaults after a test drove them."""
    yield nbk
    nbk.run("panel.reset(); panel_noise.reset()")


def _worst(status):
    """(worst final distance [m], worst heading error [deg]) from the noise panel's status."""
    m = re.fullmatch(r"worst final distance (\S+) m, heading error (\S+) deg", status)
    assert m, status
    return float(m.group(1)), float(m.group(2))


def test_panels_open_in_the_state_their_text_starts_from(nbk):
    # nothing in the notebook drives a panel: Run All leaves the defaults, in kernel and controls
    assert nbk.value("panel.values") == STEERING_DEFAULTS
    assert nbk.value("panel_noise.values") == NOISE_DEFAULTS
    for name in ("panel", "panel_noise"):
        assert nbk.value(f"{name}.ok"), nbk.value(f"{name}.status")
        assert nbk.value(f"{{n: c.value for n, c in {name}.controls.items()}}") == nbk.value(
            f"{name}.values"
        )


def test_unanswered_exercises_say_not_answered_yet(nbk):
    checks = [i for i, src in nbk.cells() if "nb.check_" in src and "..." in src]
    assert len(checks) == 5
    for i in checks:  # exercise 2 (a function with an unfinished body) included
        assert "not answered yet" in nbk.outputs_text(i).lower(), (i, nbk.outputs_text(i))


def test_no_answer_before_its_check(nbk):
    before = {  # exercise check -> forms of its answer that must not appear above it
        "nb.check_z2dot(": ["-U1 * sp.sin(nb.Z3) / nb.Z1", "transform_field"],
        "nb.check_vdot_zero_set(": ["z_1 = z_3 = 0", "z1 = z3 = 0", "z = (0, 1, 0)"],
        "nb.check_turn_law(": ["derive_turn_law", "u_t = k z_3 + \\gamma"],
        "nb.check_critical_gain(": ["2 gamma sqrt(h)", "2\\gamma\\sqrt"],
    }
    assert_answers_not_before(nbk, before)


def test_try_this_turn_around(reset):
    # "start in front of the goal facing it (2, 0, 180): the robot must turn around, its
    # heading goes from 180 deg to 0 on the way in"
    nbk = reset
    nbk.run("panel.set(x0=2.0, y0=0.0, theta0_deg=180.0)")
    assert nbk.value("panel.ok") and nbk.value("panel.status") == "ok"
    path = nbk.value("panel.artists['path'][0].get_xydata().tolist()")
    assert path[0] == [2.0, 0.0] and math.hypot(*path[-1]) < 1.01e-3  # starts there, arrives
    heading = nbk.value(
        "[float(nb.wrap_angle(a - b)) for a, b in zip(panel.artists['z'][1].get_ydata(),"
        " panel.artists['z'][2].get_ydata())]"
    )
    assert abs(abs(heading[0]) - math.pi) < 1e-9 and abs(heading[-1]) < 1e-2


def test_try_this_small_h_arrives_before_z2_settles(reset):
    # "start at (-2, 1), heading 0, lower h to 0.1: it still arrives, but z2 has hardly moved
    # towards 0 when it gets there (about 100 deg off the +x axis), with h = 1 it lines up"
    nbk = reset
    end = "[panel.artists['z'][i].get_ydata()[-1] for i in range(3)]"
    nbk.run("panel.set(x0=-2.0, y0=1.0, theta0_deg=0.0, h=0.1)")
    assert nbk.value("panel.status") == "ok"
    z1, z2, _ = nbk.value(end)
    z2_start = nbk.value("panel.artists['z'][1].get_ydata()[0]")
    assert z1 < 1.01e-3  # arrived (parked within 1 mm)
    assert 90 < math.degrees(z2) < 110 and z2 > 0.6 * z2_start  # hardly moved towards 0
    nbk.run("panel.set(h=1.0)")
    z1, z2, _ = nbk.value(end)
    assert z1 < 1.01e-3 and abs(z2) < 0.05  # lined up with the +x axis


def test_try_this_noise_twitches_within_about_sigma(reset):
    # "raise sigma to 0.02 m: the distance stops converging and twitches within about sigma
    # of the goal, and the status reports heading errors near 100 deg"
    nbk = reset
    nbk.run(f"panel_noise.set(sigma={SIGMA})")
    nbk.run("_tails = [l.get_ydata()[l.get_xdata() > 10] for l in panel_noise.artists['dist']]")
    tails = nbk.value("[(float(y.min()), float(y.max())) for y in _tails]")
    for low, high in tails:
        assert 1e-4 < low and 0.25 * SIGMA < high < 1.5 * SIGMA  # no convergence, within ~sigma
    dist, head = _worst(nbk.value("panel_noise.status"))
    assert dist < 1.5 * SIGMA and 80 < head < 130
    # "then raise r_park to 4 sigma = 0.08 m: it stops inside that circle, heading a few deg"
    nbk.run("panel_noise.set(r_park=0.08)")
    finals = nbk.value("[float(l.get_ydata()[-1]) for l in panel_noise.artists['dist']]")
    assert all(0.01 < d < 0.08 for d in finals)
    dist, head = _worst(nbk.value("panel_noise.status"))
    assert dist < 0.08 and head < 5


def test_try_this_clip_leaves_the_path_scale_is_slower(reset):
    # "lower w_max to 0.3: with clip the robot leaves the unlimited path (by more than a
    # metre) and is 0.6 m out after 15 s; with scale it stays within 0.1 m, 0.4 m out"
    nbk = reset
    first = "np.array(panel_noise.artists['paths'][0].get_xydata()).T"
    nbk.run(f"panel_noise.set(w_max=0.3, limits='none'); _free = {first}")
    nbk.run(f"panel_noise.set(limits='clip'); _clip = {first}")
    clip_dist, _ = _worst(nbk.value("panel_noise.status"))
    nbk.run(f"panel_noise.set(limits='scale'); _scale = {first}")
    scale_dist, _ = _worst(nbk.value("panel_noise.status"))
    assert nbk.value("nb.path_gap(_clip, _free)") > 1.0 and 0.55 < clip_dist < 0.65
    assert nbk.value("nb.path_gap(_scale, _free)") < 0.1 and 0.35 < scale_dist < 0.45


def test_noise_table_numbers_quoted_in_the_prose(nbk):
    # "twitching within a fraction of sigma of the goal (... about 0.2 sigma)"
    assert 0.15 < nbk.value("rows[(0.02, 0.0)][0] / 0.02") < 0.25
    assert 0.15 < nbk.value("rows[(0.005, 0.0)][0] / 0.005") < 0.3


def test_animation_has_the_25_frames_the_text_announces(nbk):
    # "the first 12 s; 25 frames, press play" (moved from the notebook: an implementation detail)
    assert nbk.value("animation.data.count('data:image/png;base64')") == 25
    assert nbk.value("float(anim_run.t[keep][-1])") <= 12.0
