"""The page checks of the notebook tests find what they look for.

A small page with JupyterLab's and ipywidgets' class names: a figure wider than the
notebook, a clipped slider label and a description running into the next slider are
each reported, and the same page laid out properly gives no report. No Lab server.
"""

import pytest
from labdriver import NotebookPage

SLIDER = """<div class="widget-hbox" style="display:flex; width:{row}px">
  <div class="nlctrl-slider" style="display:flex; width:{slider}px">
    <label class="widget-label" style="width:{label}px; overflow:hidden; white-space:nowrap">
      {name}</label>
    <div class="slider-container" style="width:120px; height:20px"></div>
    <div class="widget-readout" style="width:40px">1.00</div>
  </div>
  <div class="widget-html"><div class="widget-html-content"
     style="white-space:nowrap; width:{note_box}px; text-align:{align}">{note}</div></div>
</div>"""

NOTES = (("zeta", "damping ratio of the closed loop"), ("omega", "rad/s"))


def _page(*, figure: int, label: int, row: int, notes=NOTES, align="left") -> str:
    sliders = "".join(
        SLIDER.format(
            row=row, slider=250, label=label, name=name, note_box=row - 250, note=note, align=align
        )
        for name, note in notes
    )
    return f"""<html><body style="margin:0">
<div class="jp-NotebookPanel"><div class="jp-Notebook" style="width:800px">
 <div class="jp-Cell"><div class="jp-OutputArea-output">
  <canvas width="{figure}" height="50" style="width:{figure}px; height:50px"></canvas>
 </div></div>
 <div class="jp-Cell"><div class="jp-OutputArea-output">
  <div class="nlctrl-panel"><div style="display:flex; flex-flow:row wrap">{sliders}</div></div>
 </div></div>
</div></div></body></html>"""


@pytest.fixture()
def blank(browser):
    context = browser.new_context(viewport={"width": 1000, "height": 700})
    yield NotebookPage(context.new_page(), server=None, notebook="")
    context.close()


def test_a_well_laid_out_page_gives_no_report(blank):
    blank.page.set_content(_page(figure=600, label=60, row=560))
    assert blank.layout_problems() == []


def test_each_layout_fault_is_reported(blank):
    blank.page.set_content(_page(figure=1200, label=15, row=300))
    problems = "\n".join(blank.layout_problems())
    assert "canvas 1200 px wide" in problems
    assert 'label "zeta" clipped' in problems and 'label "omega" clipped' in problems
    # the first slider's long description spills over the second slider's row
    assert 'note "damping ratio of the closed loop" runs into' in problems


def test_a_description_flush_against_the_next_slider_is_reported(blank):
    notes = (("zeta", "ratio"), ("omega", "rad/s"))
    blank.page.set_content(_page(figure=600, label=60, row=300, notes=notes, align="right"))
    problems = blank.layout_problems()
    assert problems == ['panel 0: note "ratio" is only 0 px before label "omega" (reads as one)']
