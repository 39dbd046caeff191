"""Notebook 01 run once in a kernel; its panels and "Try this" prompts checked there.

Each prompt test sets the panel to the values the prompt names (as a student would, one
step after the other from the panel's defaults) and asserts the outcome the prompt predicts
and that the status line agrees. The key phrase of each prompt is asserted too, so that the
text and the behaviour cannot drift apart.
"""

import pytest
from kernel import prompt
from test_answers_hidden import no_answer_in_the_outputs_above_its_check

# the outputs of this notebook's Run All (nbval's), searched for the answers of its exercises
test_no_answer_in_the_outputs_above_its_check = no_answer_in_the_outputs_above_its_check

PANELS = {
    "disturbance": "disturbance_panel",
    "sensitivity": "sensitivity_panel",
    "feedforward": "feedforward_panel",
    "tracking": "tracking_panel",
    "cascade": "cascade_panel",
    "family": "family_panel",
}


def y(nbk, panel: str, artist: str, tail: str = "") -> list:
    return nbk.value(f"{panel}.artists[{artist!r}].get_ydata(){tail}.tolist()")


@pytest.mark.parametrize("panel", PANELS)
def test_after_run_all_every_panel_shows_its_defaults(nbk, panel):
    # no cell a student runs moves a panel: each is in the state its prompt starts from
    assert nbk.value(f"{panel}.values == nb.{PANELS[panel]}(backend='image').values")
    assert nbk.value(f"{panel}.ok"), nbk.value(f"{panel}.status")


def test_no_cell_drives_a_panel(nbk):
    for _, src in nbk.cells():
        for name in PANELS:
            assert f"{name}.set(" not in src and f"{name}.artists" not in src


def test_disturbance_prompt(nbk):
    text = prompt(nbk, "disturbance")
    assert "exactly bias away from 1 m/s" in text and "mass_factor to 6" in text
    nbk.run("disturbance.reset()")
    nominal = y(nbk, "disturbance", "nominal")
    nbk.run("disturbance.set(bias=0.4)")
    assert nbk.value("disturbance.ok")
    assert abs(y(nbk, "disturbance", "sensor bias")[-1] - 0.6) < 1e-3  # 1 - bias
    slow = y(nbk, "disturbance", "model error")
    nbk.run("disturbance.set(mass_factor=6.0)")
    heavy = y(nbk, "disturbance", "model error")
    t90 = [next(i for i, v in enumerate(run) if v > 0.9) for run in (nominal, slow, heavy)]
    assert t90[0] < t90[1] < t90[2]  # slower ...
    assert max(heavy) > 1.15 > max(nominal)  # ... and it rings
    # what the notebook cell used to drive: a negative bias and a heavier vehicle
    nbk.run("disturbance.set(bias=-0.3, mass_factor=5.0)")
    assert abs(y(nbk, "disturbance", "sensor bias")[-1] - 1.3) < 0.01
    assert nbk.value("disturbance.values") == {
        "bias": -0.3,
        "noise_std": 0.05,
        "wind": 1.0,
        "mass_factor": 5.0,
    }
    nbk.run("disturbance.reset()")


def _amplitude(nbk, line):
    return max(abs(v) for v in y(nbk, "sensitivity", line, "[500:]"))  # t >= 10 s


def test_sensitivity_prompt(nbk):
    text = prompt(nbk, "sensitivity")
    assert "past about 8 rad/s" in text and "from 1.13 to 1.27" in text
    nbk.run("sensitivity.reset()")
    assert nbk.value("sensitivity.status") == "peak |S| = 1.13 at 13 rad/s"
    assert _amplitude(nbk, "v") < 0.2 * _amplitude(nbk, "open")  # 0.5 rad/s: rejected
    nbk.run("sensitivity.set(frequency=8.0)")
    assert nbk.value("sensitivity.artists['marker'].get_ydata()[0]") > 1.0  # |S| > 1 ...
    assert _amplitude(nbk, "v") > _amplitude(nbk, "open")  # ... the loop amplifies the wind
    nbk.run("sensitivity.set(frequency=0.5)")
    s_low = y(nbk, "sensitivity", "S")
    nbk.run("sensitivity.set(kp=20.0)")
    s_high = y(nbk, "sensitivity", "S")
    omega = nbk.value("list(sensitivity.artists['S'].get_xdata())")
    near_1 = min(range(len(omega)), key=lambda i: abs(omega[i] - 1.0))
    assert s_high[near_1] < 0.6 * s_low[near_1]  # |S| drops around 1 rad/s ...
    assert nbk.value("sensitivity.status").startswith("peak |S| = 1.27")  # ... the peak grows
    nbk.run("sensitivity.reset()")


def _rms(values):
    return (sum(v * v for v in values) / len(values)) ** 0.5


def test_feedforward_prompt(nbk):
    text = prompt(nbk, "feedforward")
    assert "leaves half of d (x = -0.5 d)" in text
    nbk.run("feedforward.reset()")
    d = y(nbk, "feedforward", "no control (d)")
    nbk.run("feedforward.set(model_error=0.5)")
    x_ff = y(nbk, "feedforward", "feedforward only")
    x_trim = y(nbk, "feedforward", "feedforward + trim")
    # x = -eps d: half of d, of the opposite sign, up to the realisable inverse's lag (which
    # leaves 3 % of d at model_error 0, so 1.5 x 3 % here)
    assert abs(_rms(x_ff) / _rms(d) - 0.5) < 0.01
    assert _rms([a + 0.5 * b for a, b in zip(x_ff, d, strict=True)]) < 0.06 * _rms(d)
    assert _rms(x_trim) < 0.25 * _rms(x_ff)  # the trim removes most of it
    status = nbk.value("feedforward.status")
    assert status.startswith("RMS x:") and f"feedforward {_rms(x_ff):.3f}" in status
    # noise and a faster inverse: every feedforward output gets noisier
    nbk.run("feedforward.set(noise_std=0.1)")
    noisy = _rms(y(nbk, "feedforward", "feedforward only"))
    nbk.run("feedforward.set(tau=0.005)")
    noisier = _rms(y(nbk, "feedforward", "feedforward only"))
    assert _rms(x_ff) < noisy < noisier
    # the RHP zero with model error and noise back at 0: the mirrored inverse falls short
    nbk.run("feedforward.reset()")
    exact = _rms(y(nbk, "feedforward", "feedforward only"))
    nbk.run("feedforward.set(plant='RHP zero')")
    assert nbk.value("feedforward.ok")
    assert _rms(y(nbk, "feedforward", "feedforward only")) > 10 * exact
    nbk.run("feedforward.reset()")


def test_tracking_prompt(nbk):
    assert "set mass_error to 0" in prompt(nbk, "tracking")
    nbk.run("tracking.reset(); tracking.set(mass_error=0.0)")
    e_ff, e_both = y(nbk, "tracking", "e_ff"), y(nbk, "tracking", "e_both")
    # the offset (0.5, -0.5) m stays: |error| = 0.5 sqrt(2) all along; the trim removes it
    assert all(abs(e - 0.5 * 2**0.5) < 0.01 for e in e_ff)
    assert max(e_both[100:]) < 1e-3
    nbk.run("tracking.set(mass_error=1.0, lap_time=10.0)")
    assert nbk.value("tracking.ok")
    ff_late, trim_late = (
        max(y(nbk, "tracking", "e_ff")[100:]),
        max(y(nbk, "tracking", "e_both")[100:]),
    )
    assert trim_late > 100 * max(e_both[100:])  # the trim has to work ...
    assert trim_late < 0.2 * ff_late
    nbk.run("tracking.set(q=100.0)")
    assert max(y(nbk, "tracking", "e_both")[100:]) < 0.6 * trim_late  # ... larger q helps
    nbk.run("tracking.reset()")


def test_cascade_prompt(nbk):
    text = prompt(nbk, "cascade")
    assert "ratio falls below 2" in text and "past about 17" in text
    nbk.run("cascade.reset()")
    calm = y(nbk, "cascade", "step cascade")
    nbk.run("cascade.set(kp=10.0)")
    ratio = float(nbk.value("cascade.status").split("= ")[1].split()[0])
    assert nbk.value("cascade.ok") and ratio < 2
    assert max(y(nbk, "cascade", "step cascade")) > 1.2 > max(calm)  # the step rings
    k_crit = nbk.value("nb.critical_outer_gain(nb.DEFAULT_CASCADE.kv, nb.DEFAULT_CASCADE.kiv)")
    assert abs(k_crit - 17.0) < 0.5  # "about 17"
    nbk.run("cascade.set(kp=16.5)")
    assert nbk.value("cascade.ok")
    nbk.run("cascade.set(kp=17.5)")  # a position the slider reaches: shown, with the reason
    status = nbk.value("cascade.status")
    assert nbk.value("cascade.ok") and "unstable" in status and f"kp < {k_crit:.1f}" in status
    nbk.run("cascade.reset()")
    wind = [max(abs(v) for v in y(nbk, "cascade", "dist cascade"))]
    for kv in (20.0, 10.0):
        nbk.run(f"cascade.set(kv={kv})")
        wind.append(max(abs(v) for v in y(nbk, "cascade", "dist cascade")))
    assert wind[0] < wind[1] < wind[2]  # lower kv: the wind error grows
    nbk.run("cascade.reset()")


def _unstable(nbk):
    status = nbk.value("family.status")
    counts = status.split("single ")[1]
    return int(counts.split("/")[0]), int(counts.split("cascade ")[1].split("/")[0])


def test_family_prompt(nbk):
    text = prompt(nbk, "family")
    assert "the PID breaks first" in text and "spread 3" in text and "past spread 5" in text
    nbk.run("family.reset()")
    assert _unstable(nbk) == (0, 0)
    before = y(nbk, "family", "single 0")
    nbk.run("family.set(spread=8.0)")
    assert _unstable(nbk)[1] == 0 and _unstable(nbk)[0] == 2  # PID: both ends; cascade: none
    assert before != y(nbk, "family", "single 0")
    nbk.run("family.set(parameter='actuator lag', spread=3.0)")
    assert _unstable(nbk) == (1, 0)  # the PID breaks first ...
    nbk.run("family.set(spread=5.0)")
    assert _unstable(nbk)[1] == 0
    nbk.run("family.set(spread=6.0)")
    assert _unstable(nbk)[1] == 1  # ... the cascade only past spread 5
    nbk.run("family.reset()")


def test_family_panel_has_a_legend_beside_the_data(nbk):
    labels = nbk.value("[t.get_text() for t in family.fig.axes[1].get_legend().get_texts()]")
    assert labels[2] == "nominal" and len(labels) == 5
    # the legend's box lies right of the axes, so it never covers a response
    assert nbk.value(
        "family.fig.axes[1].get_legend().get_window_extent().x0"
        " >= family.fig.axes[1].get_window_extent().x1"
    )
