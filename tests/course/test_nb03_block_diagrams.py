"""Block diagrams of notes section 3."""

import pytest
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from nlctrl_helpers.course.nb03_adaptive.block_diagrams import FIGURES, Diagram, figure


@pytest.mark.parametrize("name", list(FIGURES))
def test_every_figure_draws_without_overlaps_and_inside_the_area(name):
    d = figure(name)
    assert d.overlaps() == []
    for key, b in d.blocks.items():
        x0, y0, x1, y1 = b.bbox()
        assert d.xlim[0] <= x0 and x1 <= d.xlim[1] and d.ylim[0] <= y0 and y1 <= d.ylim[1], key
    assert any(isinstance(p, FancyArrowPatch) for p in d.ax.patches)
    assert {"controller", "plant"} <= set(d.blocks)


def test_the_adaptive_figures_show_the_adjustment_and_the_design_one_does_not():
    for name in ("adaptive", "configuration", "scheduling", "indirect", "mrac"):
        assert any(label == "adjusts" for _, label in figure(name).arrows), name
    assert not any(label == "adjusts" for _, label in figure("design").arrows)


def test_mrac_has_reference_model_and_error():
    d = figure("mrac")
    labels = [lab for _, lab in d.arrows]
    assert "$e = y - y_m$" in labels and "$y_m$" in labels
    texts = [t.get_text() for t in d.ax.texts]
    assert "reference model" in texts
    n_boxes = sum(isinstance(p, FancyBboxPatch) for p in d.ax.patches)
    assert n_boxes == 4  # model, adaptation, controller, plant


def test_errors():
    d = Diagram("t")
    d.block("a", "A", 1, 1)
    with pytest.raises(ValueError, match="block key 'a' is used twice"):
        d.block("a", "B", 3, 1)
    with pytest.raises(ValueError, match="at least two points"):
        d.connect([(0, 0)])
    with pytest.raises(ValueError, match="name must be one of"):
        figure("nope")
