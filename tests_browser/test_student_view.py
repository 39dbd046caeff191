"""Every course notebook in a real JupyterLab, as a student and a lecturer see it.

One Run All per notebook (a module-scoped fixture), then, in this order:

1. no error output, no widget error, no stray repr: read from the notebook model and
   from the page;
2. every panel opens in its documented initial state: the slider values the page
   shows equal the kernel's values and the defaults the panel was made with;
3. screenshots at 100 % and 150 % zoom and on a 1366x768 screen (``build/browser/``),
   each checked for figures wider than the notebook, clipped widget labels and slider
   descriptions running into another control; no panel taller than 900 px;
4. a scripted student: moves the first panel's sliders with the keyboard and by
   dragging, runs the next cell (which must keep the student's setting), then answers
   one exercise wrongly (red "Not yet") and with the reference solution (green
   "Correct").
"""

from __future__ import annotations

import base64
import json
import math
import pathlib
import re
import time
from dataclasses import dataclass

import pytest
from labdriver import ROOT, KernelProbe, NotebookPage, kernel_panels

NOTEBOOKS = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
SOLUTIONS = ROOT / "notebooks" / "solutions"

#: the three screens: (CSS width, CSS height, device pixels per CSS pixel). Chromium's
#: 150 % zoom of a 1400x1000 window is a 933x667 CSS viewport drawn at 1.5 device pixels.
SCREENS = {
    "100": (1400, 1000, 1.0),
    "150": (933, 667, 1.5),
    "1366x768": (1366, 768, 1.0),
}
MAX_PANEL_HEIGHT = 900  # px: a panel must fit a lecturer's projector / a laptop screen

#: what must never be seen in an output: widget failures and reprs of Python objects
WIDGET_ERRORS = ("Error displaying widget", "model not found")
STRAY_REPRS = re.compile(
    r"^Text\(-?[\d.e+-]+, -?[\d.e+-]+, |<Figure size|<AnswerCheck|<matplotlib\.|\[<matplotlib"
    r"|<Panel |<function |<bound method | object at 0x|Line2D\(|<Axes|<nlctrl_helpers\.",
    re.M,
)

#: the check's feedback box (grading.checks.CheckResult): border colours as computed
RED, GREEN = "rgb(207, 34, 46)", "rgb(26, 127, 55)"

EXERCISE = re.compile(r"^(\w+) = \.\.\.[^\n]*$", re.M)
#: notebooks without exercises: the toolkit notebook applies the package to textbook
#: problems and checks its results itself (every other notebook must have an exercise)
NO_EXERCISES = {"08_toolkit"}


@dataclass
class Opened:
    name: str
    nb: NotebookPage
    run_state: dict
    probe: KernelProbe

    @property
    def stem(self) -> str:
        return pathlib.Path(self.name).stem


@pytest.fixture(scope="module", params=NOTEBOOKS)
def opened(request, lab, browser):
    """The notebook after Run All, in its own browser context; shut down afterwards."""
    name = request.param
    width, height, scale = SCREENS["100"]
    context = browser.new_context(
        viewport={"width": width, "height": height}, device_scale_factor=scale
    )
    nb = NotebookPage(context.new_page(), lab, name).open()
    probe = None
    try:
        state = nb.run_all()
        probe = KernelProbe(lab, name)
        yield Opened(name, nb, state, probe)
    finally:
        if probe is not None:
            probe.close()
        nb.shutdown()
        context.close()


# ----------------------------------------------------------------------------- helpers
def _panels(opened) -> tuple[list[dict], list[dict]]:
    """(kernel panels, page panels), both in the order the notebook shows them."""
    top = [mid for cell in opened.nb.cells() for mid in cell["views"]]
    return kernel_panels(opened.probe, top), opened.nb.page_panels()


def _shown(value, fmt: str) -> str:
    return format(float(value), fmt)


def _readout(text: str) -> str:
    """A slider readout as Python formats it (the page writes U+2212 for minus)."""
    return text.replace("\u2212", "-")


def _same(a, b, step: float) -> bool:
    """Equal as slider values: the page and the kernel compute a grid point
    ``low + k * step`` each in its own floating point, so they may differ in the last
    bits; half a millionth of a step apart is the same grid point."""
    return math.isclose(float(a), float(b), rel_tol=0.0, abs_tol=step * 1e-6)


def _disagreements(kernel: list[dict], page: list[dict], *, defaults: bool) -> list[str]:
    """Where the page, the kernel (and, with ``defaults``, the panels' defaults) differ."""
    problems = []
    if len(kernel) != len(page):
        return [f"the kernel has {len(kernel)} displayed panels, the page shows {len(page)}"]
    for i, (kp, pp) in enumerate(zip(kernel, page, strict=True)):
        names = [s["name"] for s in kp["sliders"]]
        labels = [s["label"] for s in pp["sliders"]]
        if names != labels:
            problems.append(f"panel {i}: kernel sliders {names}, page shows {labels}")
            continue
        for ks, ps in zip(kp["sliders"], pp["sliders"], strict=True):
            where = f"panel {i} slider {ks['name']}"
            kernel_shown = _shown(ks["value"], ks["format"])
            if _readout(ps["readout"]) != kernel_shown:
                problems.append(
                    f"{where}: page shows {ps['readout']}, kernel has {ks['value']!r}"
                    + (f", default {ks['default']!r}" if defaults else "")
                )
            if not _same(ks["widget"], ks["value"], ks["step"]):
                problems.append(
                    f"{where}: kernel slider widget {ks['widget']!r}, panel.values {ks['value']!r}"
                )
            if defaults and not _same(ks["value"], ks["default"], ks["step"]):
                problems.append(
                    f"{where}: kernel {ks['value']!r} (page {ps['readout']}) is not the "
                    f"default {ks['default']!r}"
                )
        for kc in kp["choices"] if defaults else ():
            if kc["value"] != kc["default"]:
                problems.append(
                    f"panel {i} choice {kc['name']}: {kc['value']!r} is not the default "
                    f"{kc['default']!r}"
                )
        if defaults and not kp["ok"]:
            problems.append(f"panel {i}: opens with a failure: {kp['status']}")
        if defaults and "parameters changed" in kp["status"]:
            problems.append(f"panel {i}: after Run All, nobody touched it, yet: {kp['status']}")
        if kp["status"] not in pp["status"]:
            problems.append(f"panel {i}: page status {pp['status']!r}, kernel {kp['status']!r}")
    return problems


def _errors_in(outputs) -> list[str]:
    found = []
    for o in outputs:
        if o["output_type"] == "error":
            found.append(f"{o['ename']}: {o['evalue']}")
        elif o["output_type"] == "stream" and o.get("name") == "stderr":
            found.append(f"stderr: {''.join(o['text'])[:300]}")
    return found


def _plain_text(output) -> str:
    """Text a student sees for this output when nothing richer is shown."""
    if output["output_type"] == "stream":
        return "".join(output["text"])
    data = output.get("data") or {}
    if set(data) == {"text/plain"}:
        return "".join(data["text/plain"])
    return ""


def _settle(opened, timeout: float = 8.0):
    """Kernel and page panels once they agree (or the last reading after ``timeout``)."""
    deadline = time.time() + timeout
    while True:
        kernel, page = _panels(opened)
        if not _disagreements(kernel, page, defaults=False) or time.time() > deadline:
            return kernel, page
        time.sleep(0.25)


def _slider_values(kernel_panel) -> dict:
    return {s["name"]: s["value"] for s in kernel_panel["sliders"]}


def _same_values(kernel_panel, values: dict) -> bool:
    return all(_same(s["value"], values[s["name"]], s["step"]) for s in kernel_panel["sliders"])


def _find_exercise(cells):
    """The first ``name = ...`` cell that passes ``name`` to an ``nb.check_...``."""
    for cell in cells:
        for m in EXERCISE.finditer(cell["source"]):
            name = m.group(1)
            check = re.search(rf"\bnb\.(check_\w+)\(\s*{name}\s*\)", cell["source"])
            if check:
                return cell, m, check.group(1)
    return None


def _solution_source(stem: str, check: str) -> str | None:
    """What a student pastes from the reference solution: every code cell up to the
    first one that calls ``nb.<check>`` (its imports and the working that the answer
    uses; the exercise picked is a notebook's first, so this is its solution)."""
    path = SOLUTIONS / f"{stem}_solutions.ipynb"
    if not path.exists():
        return None
    code = [
        "".join(c["source"])
        for c in json.loads(path.read_text())["cells"]
        if c["cell_type"] == "code"
    ]
    calls = [i for i, src in enumerate(code) if re.search(rf"\bnb\.{check}\(", src)]
    return "\n\n".join(code[: calls[0] + 1]) if calls else None


# ----------------------------------------------------------------------------- the tests
def test_run_all_shows_no_error_widget_error_or_stray_repr(opened):
    state = opened.run_state
    problems = list(state["errors"])
    if not (state["pending"] == 0 and state["status"] == "idle"):
        problems.append(f"Run All did not finish: {state}")
    for cell in opened.nb.cells():
        problems += [f"cell {cell['index']}: {e}" for e in _errors_in(cell["outputs"])]
        for output in cell["outputs"]:
            for m in STRAY_REPRS.finditer(_plain_text(output)):
                line = _plain_text(output)[m.start() :].splitlines()[0][:80]
                problems.append(f"cell {cell['index']}: stray repr in the notebook: {line!r}")
    for cell in opened.nb.output_text():
        for err in WIDGET_ERRORS:
            if err in cell["text"]:
                problems.append(f"cell {cell['index']}: the page shows {err!r}")
        for m in STRAY_REPRS.finditer(cell["text"]):
            line = cell["text"][m.start() :].splitlines()[0][:80]
            problems.append(f"cell {cell['index']}: the page shows a stray repr {line!r}")
    assert not problems, "\n".join(dict.fromkeys(problems))


def test_every_panel_opens_in_its_documented_state(opened):
    kernel, page = _panels(opened)
    assert kernel, "no panel found in the notebook"
    problems = _disagreements(kernel, page, defaults=True)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("screen", list(SCREENS))
def test_layout_on_screen(opened, screenshots, screen):
    page = opened.nb.page
    width, height, scale = SCREENS[screen]
    # Chromium's own emulation (Playwright's page.screenshot would undo it, so the
    # screenshot is taken through the same DevTools session)
    cdp = page.context.new_cdp_session(page)
    cdp.send(
        "Emulation.setDeviceMetricsOverride",
        {"width": width, "height": height, "deviceScaleFactor": scale, "mobile": False},
    )
    try:
        page.evaluate("() => window.dispatchEvent(new Event('resize'))")
        time.sleep(1.5)  # JupyterLab and ipympl re-lay out after a resize
        seen = page.evaluate("() => [innerWidth, innerHeight, devicePixelRatio]")
        assert seen == [width, height, scale], f"the screen is {seen}, not {screen}"
        # the first panel at the top of the window: the screenshot shows it
        opened.nb.panel(0).evaluate("el => el.scrollIntoView({block: 'start'})")
        time.sleep(0.5)
        problems = opened.nb.layout_problems()
        if screen == "100":
            problems += [
                f"panel {i} is {h} px tall (more than {MAX_PANEL_HEIGHT})"
                for i, h in enumerate(opened.nb.panel_heights())
                if h > MAX_PANEL_HEIGHT
            ]
        shot = cdp.send("Page.captureScreenshot", {"format": "png"})["data"]
        (screenshots / f"{opened.stem}-{screen}.png").write_bytes(base64.b64decode(shot))
    finally:
        cdp.send("Emulation.clearDeviceMetricsOverride")
        cdp.detach()
        page.evaluate("() => window.dispatchEvent(new Event('resize'))")
        time.sleep(0.5)
    assert not problems, "\n".join(dict.fromkeys(problems))


def test_student_moves_the_sliders_and_runs_the_next_cell(opened, screenshots):
    nb = opened.nb
    kernel, _ = _panels(opened)
    assert kernel, "no panel found in the notebook"
    first = kernel[0]
    cells = nb.cells()
    panel_cell = next(c["index"] for c in cells if first["top"] in c["views"])
    panel = nb.panel(0)
    live = panel.locator(".nlctrl-run").count() == 0
    n_sliders = len(first["sliders"])
    assert n_sliders, "the first panel has no slider"

    def redraw(before, what):
        if not live:  # a Run-button panel computes only when asked
            panel.locator(".nlctrl-run").click()
        assert nb.wait_for_change(panel, before, timeout=20), f"no repaint after {what}"
        return nb.fingerprint(panel)

    # 1. keyboard on the first slider, a drag on the second (or the first again)
    before = nb.fingerprint(panel)
    assert before != "none", "the panel shows no canvas or image"
    nb.press_slider(panel, "ArrowRight", index=0)
    nb.press_slider(panel, "ArrowRight", index=0)
    after_keys = redraw(before, "two ArrowRight presses")
    dragged = 1 if n_sliders > 1 else 0
    nb.drag_slider(panel, dx=60, index=dragged)
    redraw(after_keys, "a drag")
    panel.screenshot(path=str(screenshots / f"{opened.stem}-panel.png"))
    assert nb.ink_fraction(panel) > 0.005, "the figure lost its background after redraws"
    status = nb.status_text(panel)
    assert "update failed" not in status and "Traceback" not in status, status

    kernel, page = _settle(opened)
    assert not _disagreements(kernel, page, defaults=False), _disagreements(
        kernel, page, defaults=False
    )
    moved = _slider_values(kernel[0])
    for index in {0, dragged}:
        s = kernel[0]["sliders"][index]
        assert not _same(moved[s["name"]], s["default"], s["step"]), f"{s['name']} did not move"

    # 2. the next cell keeps the student's setting
    following = [c["index"] for c in cells if c["index"] > panel_cell]
    if following:
        state = nb.run_cell(following[0])
        source = next(c["source"] for c in cells if c["index"] == following[0])
        assert not _errors_in(state["outputs"]), (
            f"after moving the sliders, running the next cell ({following[0]}: "
            f"{source.splitlines()[0][:70]!r}...) gives {_errors_in(state['outputs'])}"
        )
        kernel, page = _settle(opened)
        problems = _disagreements(kernel, page, defaults=False)
        if not _same_values(kernel[0], moved):
            problems.append(
                f"running cell {following[0]} changed the panel from {moved} to "
                f"{_slider_values(kernel[0])}"
            )
        assert not problems, "\n".join(problems)


def test_student_answers_an_exercise_wrongly_then_rightly(opened):
    nb = opened.nb
    found = _find_exercise(nb.cells())
    if opened.stem in NO_EXERCISES:
        assert not found, f"{opened.stem} has an exercise now: remove it from NO_EXERCISES"
        pytest.skip(f"{opened.stem} has no exercise to answer")
    assert found, "no exercise cell (name = ... then nb.check_...(name)) found"
    cell, match, check = found
    index, source = cell["index"], cell["source"]
    wrong = source[: match.start()] + f"{match.group(1)} = 0" + source[match.end() :]
    nb.type_into_cell(index, wrong)
    typed = next(c for c in nb.cells() if c["index"] == index)["source"]
    assert typed == wrong, f"the editor holds {typed!r}, not what was typed"
    state = nb.run_typed_cell(index)
    assert not _errors_in(state["outputs"]), _errors_in(state["outputs"])
    feedback = nb.feedback(index)
    assert feedback, f"cell {index}: no feedback box after a wrong answer"
    assert "Not yet" in feedback["text"] and feedback["border"] == RED, feedback

    solution = _solution_source(opened.stem, check)
    if solution is None:
        pytest.skip(f"no reference solution calls nb.{check} in {SOLUTIONS.name}/")
    nb.type_into_cell(index, solution)
    typed = next(c for c in nb.cells() if c["index"] == index)["source"]
    assert typed == solution, "the editor changed the pasted solution"
    state = nb.run_typed_cell(index)
    assert not _errors_in(state["outputs"]), _errors_in(state["outputs"])
    feedback = nb.feedback(index)
    assert feedback, f"cell {index}: no feedback box after the reference answer"
    assert "Correct" in feedback["text"] and feedback["border"] == GREEN, feedback
