import asyncio
import base64
import io
import sys
import types
from types import SimpleNamespace

import ipywidgets as widgets
import numpy as np
import pytest
from matplotlib._pylab_helpers import Gcf
from PIL import Image
from scipy.integrate import solve_ivp

from nlctrl_helpers.widgets._canvas import tick_label_problems
from nlctrl_helpers.widgets._coalesce import Coalescer
from nlctrl_helpers.widgets.panels import PANEL_CLASS, STATUS_CLASS, Panel
from nlctrl_helpers.widgets.plots import plot_phase_portrait, plot_time_response

T = np.linspace(0.0, 2.0, 201)
SINE = {"w": (1.0, 0.5, 10.0, 0.5), "a": (1.0, 0.1, 2.0)}


def sine_setup(fig):
    ax = fig.add_subplot()
    ax.set_xlabel("t [s]")
    (line,) = ax.plot(T, np.sin(T), label="sine")
    return line


def sine_update(values, line):
    line.set_ydata(values["a"] * np.sin(values["w"] * T))


def sine_panel(**kwargs):
    kwargs.setdefault("backend", "image")
    return Panel(SINE, sine_setup, sine_update, **kwargs)


def pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


class ManualTimers:
    """A stand-in for the event loop with its own clock: timers run only when told."""

    def __init__(self):
        self.timers = []
        self.now = 0.0

    def clock(self):
        return self.now

    def call_later(self, delay, callback):
        handle = SimpleNamespace(callback=callback, cancelled=False, due=self.now + delay)
        handle.cancel = lambda: setattr(handle, "cancelled", True)
        self.timers.append(handle)
        return handle

    def fire(self):
        """Run every timer now, whatever its due time."""
        due, self.timers = self.timers, []
        for handle in due:
            if not handle.cancelled:
                handle.callback()

    def advance(self, dt):
        """Let ``dt`` seconds pass, running timers as they fall due."""
        target = self.now + dt
        while True:
            due = [h for h in self.timers if not h.cancelled and h.due <= target]
            if not due:
                break
            handle = min(due, key=lambda h: h.due)
            self.timers.remove(handle)
            self.now = max(self.now, handle.due)
            handle.callback()
        self.now = max(self.now, target)


# ---------------------------------------------------------------- construction
def test_sliders_follow_parameter_metadata():
    panel = sine_panel()
    w, a = panel.controls["w"], panel.controls["a"]
    assert isinstance(w, widgets.FloatSlider) and w.continuous_update
    assert (w.value, w.min, w.max, w.step, w.description) == (1.0, 0.5, 10.0, 0.5, "w")
    assert a.step == pytest.approx(0.01)  # 1/100 of the range (0.019) holds no default 1.0
    assert panel.values == {"w": 1.0, "a": 1.0}
    assert panel.ok and panel.status == "ok"
    assert panel.update_count == 1  # computed once with the defaults


def test_parameter_objects_give_units_and_descriptions():
    systems = pytest.importorskip("nlctrl_helpers.core.systems")
    k = systems.Parameter("k1", 2.0, 0.0, 5.0, step=0.1, description="spring gain", unit="N/m")
    panel = Panel([k], sine_setup, lambda v, line: line.set_ydata(v["k1"] * np.sin(T)))
    slider = panel.controls["k1"]
    assert (slider.value, slider.min, slider.max, slider.step) == (2.0, 0.0, 5.0, 0.1)
    assert slider.tooltip == "spring gain"
    notes = " ".join(w.value for w in _all_widgets(panel.widget) if isinstance(w, widgets.HTML))
    assert "[N/m]" in notes and "spring gain" in notes
    panel.set(k1=4.0)
    np.testing.assert_allclose(panel.artists.get_ydata(), 4.0 * np.sin(T))


def _all_widgets(widget):
    yield widget
    for child in getattr(widget, "children", ()):
        yield from _all_widgets(child)


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"k": (5.0, 0.0, 1.0)}, r"default of parameter k must be in \[0, 1\], got 5"),
        ({"k": (0.5, 1.0, 0.0)}, r"parameter k: low \(1\) must be < high \(0\)"),
        ({"k": (0.5, 0.0, 1.0, -1.0)}, r"step of parameter k must be in \(0, 1\]"),
        ({"k": "fast"}, "parameter 'k' must be a Parameter or a tuple"),
        ({}, "at least one parameter"),
        (42, "params must be a dict"),
    ],
)
def test_bad_parameter_metadata_is_rejected(params, match):
    with pytest.raises(ValueError, match=match):
        Panel(params, sine_setup, sine_update, backend="image")


def test_setup_must_return_artists_and_backend_is_checked():
    with pytest.raises(ValueError, match="setup\\(fig\\) must return the artists"):
        Panel(SINE, lambda fig: fig.add_subplot(), sine_update, backend="image")
    with pytest.raises(ValueError, match="backend must be one of 'auto', 'ipympl', 'image'"):
        sine_panel(backend="svg")


def test_backend_choice_and_environment_override(monkeypatch):
    pytest.importorskip("ipympl")
    monkeypatch.setenv("NLCTRL_PANEL_BACKEND", "image")
    assert sine_panel(backend="auto").backend == "image"
    assert sine_panel(backend="ipympl").backend == "ipympl"  # explicit choice wins
    monkeypatch.setenv("NLCTRL_PANEL_BACKEND", "ipympl")
    assert sine_panel(backend="auto").backend == "ipympl"
    monkeypatch.setenv("NLCTRL_PANEL_BACKEND", "svg")
    with pytest.raises(ValueError, match="NLCTRL_PANEL_BACKEND must be 'ipympl' or 'image'"):
        sine_panel(backend="auto")
    monkeypatch.delenv("NLCTRL_PANEL_BACKEND")
    monkeypatch.setitem(sys.modules, "google.colab", types.ModuleType("google.colab"))
    assert sine_panel(backend="auto").backend == "image"  # Colab lacks ipympl's front end


def test_css_classes_for_browser_tests():
    panel = sine_panel(prompt="double <i>w</i>")
    assert PANEL_CLASS in panel.widget._dom_classes
    assert STATUS_CLASS in panel.status_line._dom_classes
    assert panel.status_line in list(_all_widgets(panel.widget))
    prompts = [w for w in _all_widgets(panel.widget) if "nlctrl-prompt" in w._dom_classes]
    assert len(prompts) == 1 and "Try this" in prompts[0].value


# ---------------------------------------------------------------- updating
def test_set_updates_artists_in_place():
    panel = sine_panel()
    line = panel.artists
    panel.set(w=3.0)
    assert panel.artists is line
    np.testing.assert_allclose(line.get_ydata(), np.sin(3.0 * T))
    assert panel.values == {"w": 3.0, "a": 1.0}
    assert panel.controls["w"].value == 3.0
    assert panel.update_count == 2


def test_moving_a_slider_updates():
    panel = sine_panel()
    panel.controls["a"].value = 0.5
    np.testing.assert_allclose(panel.artists.get_ydata(), 0.5 * np.sin(T))
    assert panel.values["a"] == 0.5


def test_out_of_range_value_names_parameter_and_range_then_recovers():
    panel = sine_panel()
    panel.set(w=2.0)
    before = panel.artists.get_ydata().copy()
    with pytest.raises(ValueError, match=r"w must be in \[0.5, 10\], got 12"):
        panel.set(w=12.0)
    assert not panel.ok
    assert "w must be in [0.5, 10]" in panel.status
    assert "b00020" in panel.status_line.value  # shown in red
    np.testing.assert_array_equal(panel.artists.get_ydata(), before)
    assert panel.values["w"] == 2.0
    panel.set(w=4.0)
    assert panel.ok
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(4.0 * T))


def test_unknown_parameter_is_rejected():
    panel = sine_panel()
    with pytest.raises(ValueError, match="unknown parameter 'k'; this panel has: w, a"):
        panel.set(k=1.0)
    with pytest.raises(ValueError, match="needs at least one"):
        panel.set()


def test_exception_in_update_keeps_last_good_plot():
    def update(values, line):
        line.set_ydata(np.zeros_like(T))  # half-done change, then failure
        if values["w"] > 5:
            raise RuntimeError("solver diverged")
        line.set_ydata(np.sin(values["w"] * T))

    panel = Panel(SINE, sine_setup, update, backend="image")
    panel.set(w=2.0)
    good_png = panel.png()
    good = panel.artists.get_ydata().copy()

    panel.controls["w"].value = 6.0  # through the widget callback: must not raise
    assert not panel.ok
    assert "RuntimeError: solver diverged" in panel.status
    assert "w=6" in panel.status
    assert isinstance(panel.last_error, RuntimeError)
    np.testing.assert_array_equal(panel.artists.get_ydata(), good)
    assert panel.png() == good_png
    assert panel.good_values["w"] == 2.0

    panel.set(w=3.0)
    assert panel.ok and panel.status == "ok"
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(3.0 * T))


def test_non_finite_data_is_a_failure():
    def update(values, line):
        line.set_ydata(np.full_like(T, np.inf) if values["w"] > 5 else np.sin(values["w"] * T))

    panel = Panel(SINE, sine_setup, update, backend="image")
    good = panel.artists.get_ydata().copy()
    panel.set(w=7.0)
    assert not panel.ok and "line 'sine' has infinite values" in panel.status
    np.testing.assert_array_equal(panel.artists.get_ydata(), good)


def test_result_status_other_than_ok_is_a_failure():
    def update(values, line):
        line.set_ydata(values["a"] * np.sin(T))
        if values["a"] > 1.5:
            return SimpleNamespace(status="escaped", message="|x| > 1e6 at t = 0.3")
        return SimpleNamespace(status="ok", message="")

    panel = Panel(SINE, sine_setup, update, backend="image")
    panel.set(a=1.8)
    assert not panel.ok
    assert "simulation status 'escaped': |x| > 1e6 at t = 0.3" in panel.status
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(T))


def test_returned_text_is_a_note():
    panel = Panel(SINE, sine_setup, lambda v, line: f"period {2 * np.pi / v['w']:.2f} s",
                  backend="image")  # fmt: skip
    panel.set(w=2.0)
    assert panel.ok and panel.status == "period 3.14 s"


def test_error_while_drawing_restores_data():
    def update(values, line):
        if values["w"] > 5:
            line.set_data(T, np.ones(3))  # mismatched lengths fail only when drawn
        else:
            line.set_ydata(np.sin(values["w"] * T))

    panel = Panel(SINE, sine_setup, update, backend="image")
    good = panel.artists.get_ydata().copy()
    panel.set(w=6.0)
    assert not panel.ok
    np.testing.assert_array_equal(panel.artists.get_ydata(), good)
    panel.set(w=2.0)
    assert panel.ok


# ---------------------------------------------------------------- drawing
def test_blit_while_data_stay_inside_full_redraw_when_they_leave():
    panel = sine_panel()
    panel.set(w=5.0)  # the sine now spans [-1, 1]
    full = panel.full_draws
    panel.set(w=4.0)
    panel.set(w=6.0)
    assert panel.full_draws == full  # blitted
    assert panel.last_timing["full"] is False
    panel.set(a=2.0)  # amplitude doubles: data leave the y limits
    assert panel.full_draws == full + 1
    assert panel.fig.axes[0].get_ylim()[1] >= 2.0


def test_resized_figure_gets_a_full_redraw_not_a_stale_background():
    panel = sine_panel()
    panel.set(w=5.0)
    full = panel.full_draws
    panel.fig.set_dpi(2 * panel.fig.dpi)  # what a HiDPI browser asks ipympl to do
    panel.set(w=4.0)
    assert panel.full_draws == full + 1
    width, height = panel.fig.canvas.get_width_height(physical=True)
    assert pixels(panel.png()).shape[:2] == (height, width)


def test_image_fallback_sends_changed_png():
    panel = sine_panel()
    first = bytes(panel.widget.children[-2].value)
    assert first[:8] == b"\x89PNG\r\n\x1a\n"
    frames = panel.frames
    panel.set(w=4.0)
    second = bytes(panel._display.widget.value)
    assert second != first
    assert panel.frames == frames + 1
    changed = np.any(pixels(first) != pixels(second), axis=-1)
    assert 0 < changed.mean() < 0.5  # only the curve moved


def front_end_says(canvas, content):
    """Deliver a custom message as if the browser view had sent it (through ipywidgets)."""
    canvas._handle_msg(
        {"content": {"data": {"method": "custom", "content": content}}, "buffers": []}
    )


def test_ipympl_canvas_gets_diff_frames():
    pytest.importorskip("ipympl")
    from ipympl.backend_nbagg import Canvas

    n_before = Gcf.get_num_fig_managers()
    panel = sine_panel(backend="ipympl")
    canvas = panel.fig.canvas
    assert isinstance(canvas, Canvas) and canvas in list(_all_widgets(panel.widget))
    assert Gcf.get_num_fig_managers() == n_before  # not registered with pyplot
    # the browser view is sized from the resize event; inside a box nobody else sends it
    assert tuple(canvas._size) == (800.0, 350.0)
    sent = []
    canvas.send_binary = sent.append  # what would go to the browser
    front_end_says(canvas, {"type": "initialized"})
    front_end_says(canvas, {"type": "draw"})  # the view's reply to the requested draw
    assert canvas._current_image_mode == "full"
    panel.set(w=4.0)
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(4.0 * T))
    assert canvas._current_image_mode == "diff"
    frame = pixels(sent[-1])
    assert frame.shape[:2] == canvas.get_renderer().buffer_rgba().shape[:2]
    assert (frame[..., 3] == 0).mean() > 0.5  # unchanged pixels are left out
    shown = np.asarray(canvas.get_renderer().buffer_rgba())
    changed = frame[..., 3] > 0
    np.testing.assert_array_equal(frame[changed], shown[changed])

    front_end_says(canvas, {"type": "refresh"})  # e.g. the browser asked for a refresh
    panel.set(w=5.0)
    assert canvas._current_image_mode == "full"
    np.testing.assert_array_equal(pixels(sent[-1]), np.asarray(canvas.get_renderer().buffer_rgba()))
    panel.close()


def test_repr_mimebundle_has_widget_and_png():
    panel = sine_panel()
    panel.set(w=2.0)
    bundle = panel._repr_mimebundle_()
    view = bundle["application/vnd.jupyter.widget-view+json"]
    assert view["model_id"] == panel.widget.model_id
    png = base64.b64decode(bundle["image/png"])
    assert png == panel.png()
    assert "w=2" in bundle["text/plain"]


def test_close_releases_widgets():
    panel = sine_panel()
    slider = panel.controls["w"]
    count = panel.update_count
    panel.close()
    assert panel.closed
    assert panel.widget.comm is None and slider.comm is None
    assert panel.status_line.comm is None
    slider.value = 3.0  # late events are ignored
    assert panel.update_count == count
    assert "image/png" in panel._repr_mimebundle_()


# ---------------------------------------------------------------- choices, run mode
def test_dropdown_and_checkbox_choices():
    seen = []

    def update(values, line):
        seen.append(dict(values))
        sign = -1.0 if values["flip"] else 1.0
        func = np.sin if values["shape"] == "sine" else np.cos
        line.set_ydata(sign * func(values["w"] * T))

    panel = Panel(SINE, sine_setup, update, choices={"shape": ["sine", "cosine"], "flip": False},
                  backend="image")  # fmt: skip
    assert isinstance(panel.controls["shape"], widgets.Dropdown)
    assert isinstance(panel.controls["flip"], widgets.Checkbox)
    assert seen[-1] == {"w": 1.0, "a": 1.0, "shape": "sine", "flip": False}
    panel.controls["flip"].value = True
    np.testing.assert_allclose(panel.artists.get_ydata(), -np.sin(T))
    panel.set(shape="cosine")
    np.testing.assert_allclose(panel.artists.get_ydata(), -np.cos(T))
    with pytest.raises(ValueError, match=r"shape must be one of \['sine', 'cosine'\]"):
        panel.set(shape="square")
    with pytest.raises(ValueError, match="flip must be True or False"):
        panel.set(flip="yes")
    with pytest.raises(ValueError, match="parameter names must be unique"):
        Panel(SINE, sine_setup, update, choices={"w": True}, backend="image")


def test_run_button_mode_with_progress():
    calls = []

    def update(values, line, progress):
        calls.append(values["w"])
        for k in range(1, 5):
            progress(k / 4)
        line.set_ydata(np.sin(values["w"] * T))

    panel = Panel(SINE, sine_setup, update, live=False, run_on_start=False, backend="image")
    assert calls == [] and "Run" in panel.status
    panel.controls["w"].value = 3.0  # sliders alone do not compute
    panel.set(w=2.0)
    assert calls == [] and panel.update_count == 0
    progress_values = []
    panel.progress_bar.observe(lambda ch: progress_values.append(ch["new"]), names="value")
    panel.run_button.click()
    assert calls == [2.0]
    assert progress_values == [25, 50, 75, 100]
    assert not panel.run_button.disabled and panel.ok
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(2.0 * T))


# ---------------------------------------------------------------- coalescing
def test_fifty_quick_slider_moves_compute_only_the_newest():
    timers = ManualTimers()
    seen = []

    def update(values, line):
        seen.append(values["w"])
        line.set_ydata(np.sin(values["w"] * T))

    # min_gap: any change within 10 s of the last run waits for the timer
    panel = Panel(SINE, sine_setup, update, backend="image", call_later=timers.call_later,
                  min_gap=10.0)  # fmt: skip
    moves = np.linspace(1.2, 10.0, 50)
    for w in moves:
        panel.controls["w"].value = float(w)
    assert len(timers.timers) == 1  # one timer, not a queue of 48 calls
    timers.fire()
    # start-up run, the first move (at once, nothing was running), then the newest values
    assert seen == [1.0, 1.2, 10.0]
    assert panel.update_count == 3
    assert panel.values["w"] == 10.0
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(10.0 * T))


def test_coalescing_on_a_real_event_loop():
    seen = []

    def update(values, line):
        seen.append(values["w"])
        line.set_ydata(np.sin(values["w"] * T))

    async def drag():
        panel = Panel(SINE, sine_setup, update, backend="image", min_gap=0.2)
        for w in np.linspace(1.5, 9.5, 50):  # 50 changes, far quicker than 0.2 s
            panel.controls["w"].value = float(w)
        await asyncio.sleep(0.5)
        return panel

    panel = asyncio.run(drag())
    assert panel.update_count < 10
    assert seen[-1] == 9.5
    np.testing.assert_allclose(panel.artists.get_ydata(), np.sin(9.5 * T))


def test_coalescer_runs_newest_value_submitted_during_a_run():
    seen = []

    def func(value):
        seen.append(value)
        if value == 1:  # e.g. a callback that moves another slider
            c.submit(2)
            c.submit(3)

    c = Coalescer(func)
    c.submit(1)
    assert seen == [1, 3]
    assert (c.calls, c.submitted, c.pending) == (2, 3, False)


def test_coalescer_throttles_by_the_duration_of_a_run():
    loop = ManualTimers()
    seen = []

    def slow(value):
        seen.append(value)
        loop.now += 0.1  # each run takes 100 ms

    c = Coalescer(slow, call_later=loop.call_later, clock=loop.clock)
    for i in range(30):  # a change every 10 ms
        c.submit(i)
        loop.advance(0.01)
    loop.advance(1.0)
    # runs at 0 s, then at most one per 200 ms (100 ms run + 100 ms pause)
    assert seen[0] == 0 and seen[-1] == 29
    assert 3 <= c.calls <= 5
    assert seen == sorted(seen)
    assert not c.pending


def test_flush_cancels_timer_and_runs_now():
    timers = ManualTimers()
    seen = []
    c = Coalescer(seen.append, call_later=timers.call_later, min_gap=5.0)
    c.submit("a")
    c.submit("b")
    c.submit("c")
    assert seen == ["a"] and c.pending
    c.flush()
    assert seen == ["a", "c"] and timers.timers[0].cancelled


# ---------------------------------------------------------------- a real simulation
def _pendulum(k, d):
    def rhs(_, x):
        return [x[1], -k * np.sin(x[0]) - d * x[1]]

    sol = solve_ivp(rhs, (0.0, 5.0), [1.0, 0.0], t_eval=np.linspace(0, 5, 251), rtol=1e-6)
    return SimpleNamespace(t=sol.t, x=sol.y, status="ok" if sol.success else "error",
                           message=sol.message)  # fmt: skip


def test_panel_with_simulation_and_phase_portrait():
    def setup(fig):
        ax1, ax2 = fig.subplots(1, 2)
        traj = _pendulum(1.0, 0.5)
        _, _, lines = plot_time_response(ax1, traj.t, traj.x, ["angle", "rate"], ["rad", "rad/s"])
        pp = plot_phase_portrait(
            lambda X: np.vstack([X[1], -np.sin(X[0]) - 0.5 * X[1]]),
            (-2, 2), (-2, 2), trajectories=[traj.x], ax=ax2,
        )  # fmt: skip
        return {"lines": lines, "portrait": pp.dynamic_artists, "pp": pp}

    def update(values, artists):
        traj = _pendulum(values["k"], values["d"])
        for line, row in zip(artists["lines"], traj.x, strict=True):
            line.set_ydata(row)
        artists["pp"].set_trajectories([traj.x])
        return traj

    panel = Panel({"k": (1.0, 0.1, 5.0, 0.1), "d": (0.5, 0.0, 2.0, 0.05)}, setup, update,
                  backend="image")  # fmt: skip
    panel.set(d=1.5)
    expected = _pendulum(1.0, 1.5).x
    np.testing.assert_allclose(panel.artists["lines"][0].get_ydata(), expected[0])
    np.testing.assert_allclose(panel.artists["pp"].trajectories[0].get_xdata(), expected[0])
    assert panel.ok
    # the quiver (static background) is not among the redrawn artists
    assert panel.artists["pp"].field not in panel._blitter.artists


def test_ipympl_view_initialisation_gets_a_full_frame():
    # the browser view repaints from the last image it got after sizing its canvas; a diff
    # frame (changed pixels only) there would leave a figure without axes: send full ones
    pytest.importorskip("ipympl")
    t = np.linspace(0, 1, 20)
    panel = Panel(
        {"a": (1.0, 0.0, 2.0)},
        lambda fig: fig.add_subplot().plot(t, t)[0],
        lambda v, line: line.set_ydata(v["a"] * t),
        backend="ipympl",
    )
    canvas = panel.fig.canvas
    sent, events = [], []
    canvas.send_binary = lambda data: sent.append((canvas._current_image_mode, pixels(data)))
    canvas.send_event = lambda name, **kw: events.append(name)
    front_end_says(canvas, {"type": "initialized"})
    panel.set(a=1.2)  # the first frame after the view connected is full
    assert sent[-1][0] == "full"
    panel.set(a=1.5)  # then diff frames
    assert sent[-1][0] == "diff"
    assert (sent[-1][1][..., 3] == 0).any()  # transparent where nothing changed
    front_end_says(canvas, {"type": "resize", "width": 800, "height": 350})
    assert "draw" in events  # the repaint asked the view for a draw
    front_end_says(canvas, {"type": "draw"})  # the view's reply
    mode, frame = sent[-1]
    assert mode == "full"
    np.testing.assert_array_equal(frame, np.asarray(canvas.get_renderer().buffer_rgba()))
    assert (frame[..., 3] == 255).all()  # axes, ticks and the line: every pixel painted


def test_ipympl_repaint_is_repeated_on_the_event_loop():
    pytest.importorskip("ipympl")
    panel = sine_panel(backend="ipympl")
    display = panel._display

    async def scenario():
        front_end_says(panel.fig.canvas, {"type": "initialized"})
        first = display.repaints
        await asyncio.sleep(max(display.REPAINT_DELAYS) + 0.2)
        return first, display.repaints

    first, last = asyncio.run(scenario())
    assert first == 1 and last == 1 + len(display.REPAINT_DELAYS)
    panel.close()
    display.request_full_frame()  # closed: does nothing, raises nothing
    assert display.repaints == last


def browser_sends(control, value):
    """An incoming state message from the page, as ipywidgets delivers it."""
    control.set_state({"value": value})


def test_defaults_off_the_slider_grid_are_refused_and_float_grid_points_snap():
    with pytest.raises(ValueError, match=r"default of parameter eta0 = 7.4 is not on its slider"):
        Panel({"eta0": (7.4, -15.0, 15.0, 0.3)}, sine_setup, sine_update, backend="image")
    panel = Panel({"r": (0.1, 0.01, 1.0, 0.01)}, sine_setup, lambda v, line: None, backend="image")
    assert panel.values["r"] == 0.1  # 0.01 + 9 * 0.01 would be 0.09999999999999999
    panel.set(r=0.37000000001)
    assert panel.values["r"] == 0.37 and panel.controls["r"].value == 0.37
    panel.set(r=0.374)  # off the grid: the page would move it, so the kernel does first
    assert panel.values["r"] == 0.37


def test_multi_slider_set_is_one_batch_and_reaches_the_page():
    panel = sine_panel()
    sent = []
    for name, control in panel.controls.items():
        # record the value each control holds when its state goes out
        control.send_state = lambda key=None, c=control, name=name: sent.append(
            (name, "value" if key == "value" else "held", c.value)
        )
    panel.set(w=4.0, a=1.0)  # a unchanged: sent again anyway
    # one message per control: w's when its hold_sync ends (all values set), a's explicit
    assert sorted(sent) == [("a", "value", 1.0), ("w", "held", 4.0)]
    assert panel.values == {"w": 4.0, "a": 1.0}
    assert [panel.controls[n].value for n in ("w", "a")] == [4.0, 1.0]


def test_browser_echo_of_an_older_value_never_overwrites_a_set():
    panel = sine_panel()
    count = panel.update_count
    panel.set(w=5.0, a=1.5)
    browser_sends(panel.controls["w"], 1.0)  # the page still had the old value
    assert panel.values == {"w": 5.0, "a": 1.5}
    assert panel.controls["w"].value == 5.0 and panel.update_count == count + 1
    browser_sends(panel.controls["w"], 5.0)  # the page confirms the new value
    browser_sends(panel.controls["w"], 1.0)  # now a real move by the user
    assert panel.values["w"] == 1.0 and panel.update_count == count + 2


def test_reset_returns_every_control_and_drops_the_echo():
    panel = Panel(
        {"x0": (0.0, -3.0, 3.0, 0.5)}, sine_setup, lambda v, line: None,
        choices={"mode": ["a", "b"], "show": False}, backend="image",
    )  # fmt: skip
    panel.set(x0=2.0, mode="b", show=True)
    panel.reset()
    assert panel.values == {"x0": 0.0, "mode": "a", "show": False}
    browser_sends(panel.controls["x0"], 2.0)  # the page brings x0=2 back
    browser_sends(panel.controls["mode"], "b")
    assert panel.values == {"x0": 0.0, "mode": "a", "show": False}


def test_echo_guard_expires():
    from nlctrl_helpers.widgets import panels

    panel = sine_panel()
    now = [0.0]
    panel._echo_guard.clock = lambda: now[0]
    panel.set(w=5.0)
    now[0] = panels.ECHO_WINDOW + 1.0
    browser_sends(panel.controls["w"], 1.0)  # a user move, much later
    assert panel.values["w"] == 1.0


def test_the_pages_own_float_for_a_grid_point_is_that_grid_point_not_a_change():
    # the page computes 0.01 + 9 * 0.01 = 0.09999999999999999 and sends it back unasked
    panel = Panel(
        {"r": (0.1, 0.01, 2.0, 0.01)}, sine_setup, lambda v, line, progress=None: None,
        live=False, backend="image",
    )  # fmt: skip
    status = panel.status
    browser_sends(panel.controls["r"], 0.01 + 9 * 0.01)
    assert panel.values["r"] == 0.1 and panel.controls["r"].value == 0.1
    assert panel.status == status and "parameters changed" not in panel.status
    browser_sends(panel.controls["r"], 0.01 + 36 * 0.01)  # a real move, to 0.37
    assert panel.values["r"] == 0.37 and "parameters changed" in panel.status


# ------------------------------------------------- the layout kept across rescales
def decades_panel():
    """Two axes side by side whose y data span 10**k: wider tick labels as k grows."""

    def setup(fig):
        left, right = fig.subplots(1, 2)
        right.set_ylabel("y [m]")
        lines = [ax.plot(T, np.sin(T), label=name)[0] for ax, name in ((left, "a"), (right, "b"))]
        left.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))  # outside, on the right
        return lines

    def update(values, lines):
        for sign, line in zip((1, -1), lines, strict=True):
            line.set_ydata(sign * 10 ** values["k"] * np.sin(3 * T))

    return Panel({"k": (0.0, 0.0, 6.0, 1.0)}, setup, update, backend="image")


def positions(fig):
    return np.array([ax.get_position().bounds for ax in fig.axes])


def test_a_rescale_whose_labels_fit_keeps_the_layout_and_redraws_without_it():
    panel = decades_panel()
    layout = panel._blitter.layout
    first, before = layout.layouts, positions(panel.fig)
    assert first == 1  # the first draw ran the constrained layout
    panel.fig.axes[0].set_ylim(-0.5, 0.5, auto=True)  # data outside: the update rescales
    panel.set(k=0.0)
    assert panel.last_timing["full"] is True
    assert layout.layouts == first  # labels as wide as before: the layout was kept
    np.testing.assert_array_equal(positions(panel.fig), before)
    assert tick_label_problems(panel.fig) == []


def test_a_rescale_to_large_numbers_lays_out_again_and_clips_no_tick_label():
    panel = decades_panel()
    layout = panel._blitter.layout
    for k in (3.0, 5.0):
        before = layout.layouts
        panel.set(k=k)
        assert panel.last_timing["full"] is True
        assert layout.layouts == before + 1  # wider labels: the layout ran again
        assert tick_label_problems(panel.fig) == []
    assert max(abs(v) for v in panel.fig.axes[1].get_ylim()) > 1e5


def test_labels_that_shrink_back_get_the_first_layout_again():
    panel = decades_panel()
    start = positions(panel.fig)
    panel.set(k=5.0)
    assert not np.allclose(positions(panel.fig), start)  # room for "-100000"
    panel.set(k=0.0)
    np.testing.assert_allclose(positions(panel.fig), start, atol=1e-9)


def test_without_the_layout_check_a_rescale_would_clip_labels(monkeypatch):
    # the check above can fail: keeping the first layout blindly clips the labels
    from nlctrl_helpers.widgets._canvas import KeptLayout

    monkeypatch.setattr(KeptLayout, "_fits", lambda self, ax, extents: True)
    panel = decades_panel()
    panel.set(k=5.0)  # labels such as "-100000"
    assert panel._blitter.layout.layouts == 1
    assert tick_label_problems(panel.fig) != []


def test_the_room_recorded_at_a_layout_is_what_the_layout_engine_measures():
    panel = decades_panel()
    panel.set(k=3.0)  # a second layout, with other labels
    renderer = panel.fig.canvas.get_renderer()
    to_figure = panel.fig.transFigure.inverted()
    room = panel._blitter.layout._room["axes"]
    for ax in panel.fig.axes:
        engine_box = ax.get_tightbbox(renderer, for_layout_only=True).transformed(to_figure)
        np.testing.assert_allclose(room[ax]["box"], engine_box.extents, atol=1e-9)


def test_a_figure_resized_by_the_front_end_is_laid_out_again_at_its_next_draw():
    from matplotlib.backend_bases import ResizeEvent

    panel = decades_panel()
    panel.set(k=4.0)
    layout, canvas = panel._blitter.layout, panel.fig.canvas
    before = layout.layouts
    panel.fig.set_size_inches(4.0, 2.5)  # as ipympl's handle_resize does, then the event
    canvas.callbacks.process("resize_event", ResizeEvent("resize_event", canvas))
    canvas.draw()  # drawn by the canvas itself, not by the panel
    assert layout.layouts == before + 1
    assert tick_label_problems(panel.fig) == []


def test_a_rescaled_3d_axes_is_laid_out_again():
    # only the x and y axes of plain axes are measured; a 3D axes has a z axis too
    def setup(fig):
        ax = fig.add_subplot(projection="3d")
        return ax.plot([0, 1], [0, 1], [0, 1])[0]

    panel = Panel({"k": (0.0, 0.0, 5.0, 1.0)}, setup, lambda v, line: None, backend="image")
    layout, ax = panel._blitter.layout, panel.fig.axes[0]
    assert layout.prepare() is False  # nothing changed: the layout is kept
    ax.set_zlim(0, 1e4)
    assert layout.prepare() is True


def growing_panel(**kwargs):
    """One line that grows with the slider on one side only, like a drifting estimate."""

    def setup(fig):
        return fig.add_subplot().plot(T, T)[0]

    def update(values, line):
        line.set_ydata(values["a"] * T)

    return Panel({"a": (1.0, 0.5, 3.0, 0.1)}, setup, update, backend="image", **kwargs)


def test_headroom_saves_full_redraws_and_the_panel_opens_fitting_the_data():
    counts, openings = {}, {}
    for headroom in (0.0, 0.25):
        panel = growing_panel(headroom=headroom)
        openings[headroom] = panel.fig.axes[0].get_ylim()
        start = panel.full_draws
        for a in np.arange(1.1, 2.05, 0.1):  # a slider dragged up, step by step
            panel.set(a=float(a))
            low, high = panel.fig.axes[0].get_ylim()
            assert low <= 0 and 2 * a <= high  # the data stay in view
            assert high < 2 * a * 1.7  # and fill most of it
        counts[headroom] = panel.full_draws - start
        panel.close()
    # without headroom each step leaves matplotlib's 5 % margin: a full redraw every time
    assert counts[0.0] == 10
    assert counts[0.25] <= 4
    # at the defaults no headroom: the panel opens with the limits that fit its data
    np.testing.assert_allclose(openings[0.25], openings[0.0])
    with pytest.raises(ValueError, match="headroom"):
        growing_panel(headroom=-0.1)
