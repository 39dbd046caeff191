"""Notebook 08 (the toolkit), run once; its panel is driven here, never by a notebook cell."""


def test_the_friction_panel_opens_at_its_default_and_redraws(nbk):
    assert nbk.value("panel.ok") and nbk.value("panel.values['b']") == 0.5
    nbk.run("before = panel.artists.trajectories[0].get_ydata().copy()\npanel.set(b=1.5)")
    assert nbk.value("panel.ok"), nbk.value("panel.status")
    assert not nbk.value("bool(np.allclose(panel.artists.trajectories[0].get_ydata(), before))")
