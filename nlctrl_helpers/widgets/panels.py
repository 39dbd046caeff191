"""Live-tuning panels: sliders that redraw a figure in place.

A :class:`Panel` joins sliders (one per parameter), optional dropdowns and
checkboxes, a figure and a status line. Moving a slider calls ``update`` with
the new values; the panel then redraws only the changed artists.

How it stays fast and robust:

* **Figure created once.** ``setup(fig)`` creates axes and artists once; the
  figure lives in ipympl's canvas widget (``backend="ipympl"``) or in an
  :class:`ipywidgets.Image` whose PNG is replaced (``backend="image"``, also
  for Colab and static exports). ``"auto"`` picks ipympl when importable.
* **Blitting.** The artists returned by ``setup`` are animated: the static
  parts (axes, ticks, labels) are cached once and only the changed artists are
  drawn over them. A full redraw happens only when the data leave the axis
  limits or fill much less of them (see :func:`~nlctrl_helpers.widgets.plots.autoscale_if_needed`).
  Such a redraw keeps the layout of the first draw while the new tick labels fit
  (:class:`~nlctrl_helpers.widgets._canvas.KeptLayout`): the layout engine, as costly as
  the draw itself, runs again only when they do not. With ipympl, each blit sends a diff
  frame (only the changed pixels).
* **Coalescing.** Changes go through a :class:`~nlctrl_helpers.widgets._coalesce.Coalescer`
  with a single pending slot: while a computation runs, or shortly after one
  (a pause as long as the computation took), new values only replace the
  waiting ones and a timer on the kernel's event loop computes the newest
  values once. Stale values are never computed.
* **Kernel and page agree.** ``set``/``reset`` send each changed control in one
  message (``hold_sync``) and re-send unchanged ones; a value the page sends back
  from before the ``set`` is dropped (see ``_EchoGuard``). Slider defaults must lie
  on the grid ``low + k * step`` (the page shows nothing else); ``set`` moves a
  value to the nearest grid point, stored exactly as the page shows it.
* **Failures keep the last good plot.** An exception in ``update``, infinite
  data, or a returned result whose ``.status`` is not ``"ok"`` (e.g. a
  :class:`~nlctrl_helpers.core.simulation.Trajectory` that escaped) restores the
  artists and shows the message in red in the status line. No exception
  escapes a widget callback.

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 2, 200)
>>> def setup(fig):
...     ax = fig.add_subplot()
...     ax.set_ylim(-1.1, 1.1)
...     return ax.plot(t, np.sin(t))[0]
>>> def update(values, line):
...     line.set_ydata(np.sin(values["w"] * t))
>>> panel = Panel({"w": (1.0, 0.1, 10.0, 0.1)}, setup, update, backend="image")
>>> panel.set(w=3.0)
>>> panel.values, panel.ok, panel.update_count
({'w': 3.0}, True, 2)
"""

from __future__ import annotations

import base64
import html
import math
import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass

import ipywidgets as widgets
from matplotlib.figure import Figure

from nlctrl_helpers.core._validate import finite_scalar, on_grid, parameter_range
from nlctrl_helpers.widgets._artist_state import data_problem, flatten_artists, restore, snapshot
from nlctrl_helpers.widgets._canvas import (
    FIGURE_CLASS,
    Blitter,
    fit_to_width_style,
    make_display,
    png_bytes,
    resolve_backend,
)
from nlctrl_helpers.widgets._coalesce import Coalescer
from nlctrl_helpers.widgets.plots import autoscale_if_needed

__all__ = ["Panel"]

PANEL_CLASS = "nlctrl-panel"
STATUS_CLASS = "nlctrl-status"
#: horizontal space after each control (with its note) in the row of controls
CONTROL_GAP = "3em"
#: the panel display's ``text/plain`` line for a saved notebook reopened without its kernel
RERUN_NOTE = "(run the cell to show the live panel)"

_STATUS_STYLE = {
    "ok": "color:#1b5e20",
    "info": "color:#0d47a1",
    "busy": "color:#555555",
    "error": "color:#b00020;font-weight:bold",
}


@dataclass(frozen=True)
class _Slider:
    name: str
    default: float
    low: float
    high: float
    step: float
    description: str = ""
    unit: str = ""


def _slider_spec(name, meta) -> _Slider:
    if hasattr(meta, "low") and hasattr(meta, "high"):
        default, low, high = meta.default, meta.low, meta.high
        step, description, unit = getattr(meta, "step", None), meta.description, meta.unit
        name = getattr(meta, "name", None) or name
    elif isinstance(meta, Sequence) and len(meta) in (3, 4) and not isinstance(meta, str):
        default, low, high, step = (*meta, None)[:4]
        description, unit = "", ""
    else:
        raise ValueError(
            f"parameter {name!r} must be a Parameter or a tuple (default, low, high[, step]), "
            f"got {meta!r}"
        )
    default, low, high, step = parameter_range(
        name, default, low, high, step, step_within_range=True
    )
    default = on_grid(default, f"default of parameter {name}", low, step)
    return _Slider(str(name), default, low, high, step, description or "", unit or "")


def _slider_specs(params) -> list[_Slider]:
    if params is None:
        return []
    if isinstance(params, Mapping):
        return [_slider_spec(str(name), meta) for name, meta in params.items()]
    if isinstance(params, Sequence) and not isinstance(params, str):
        return [_slider_spec(getattr(p, "name", repr(p)), p) for p in params]
    raise ValueError(
        "params must be a dict name -> (default, low, high[, step]) or Parameter, "
        f"or a list of Parameters; got {type(params).__name__}"
    )


def _decimals(step: float) -> int:
    for digits in range(7):
        if math.isclose(round(step, digits), step, rel_tol=1e-9, abs_tol=1e-12):
            return digits
    return 6


#: seconds during which the browser may still send a value it had before a ``set``
ECHO_WINDOW = 2.0


class _EchoGuard:
    """Drop values that the browser sends back from before a programmatic ``set``.

    When the kernel sets a control while the page still holds (or is sending) the
    previous value, that older value may arrive afterwards and would overwrite the
    newer one. After ``Panel.set`` changes a control, an incoming value equal to the
    replaced one is dropped for :data:`ECHO_WINDOW` seconds, or until the page sends
    the new value; the kernel's value is then sent again so the page shows it.
    """

    def __init__(self, clock=time.monotonic):
        self.clock = clock
        self._replaced: dict = {}  # control -> (old value, new value, deadline)
        self.dropped = 0

    def replaced(self, control, old, new) -> None:
        self._replaced[control] = (old, new, self.clock() + ECHO_WINDOW)

    def stale(self, control, incoming) -> bool:
        entry = self._replaced.get(control)
        if entry is None:
            return False
        old, new, deadline = entry
        if self.clock() > deadline or _same(control, incoming, new):
            del self._replaced[control]  # the page has the new value (or time is up)
            return False
        if _same(control, incoming, old):
            self.dropped += 1
            return True
        del self._replaced[control]  # a different value: the user moved it
        return False


def _same(control, a, b) -> bool:
    if isinstance(control, widgets.FloatSlider):
        try:
            return abs(float(a) - float(b)) <= control.step * 1e-9
        except (TypeError, ValueError):
            return False
    return a == b


class _Guarded:
    """Mixin: a control whose incoming (browser) values pass an :class:`_EchoGuard`."""

    echo_guard: _EchoGuard | None = None

    def set_state(self, sync_data):
        # ipywidgets calls set_state for every state message from the front end
        guard = self.echo_guard
        if guard is not None and "value" in sync_data and guard.stale(self, sync_data["value"]):
            sync_data = {k: v for k, v in sync_data.items() if k != "value"}
            super().set_state(sync_data)
            self.send_state("value")  # the page shows the kernel's newer value again
            return
        super().set_state(sync_data)


class _FloatSlider(_Guarded, widgets.FloatSlider):
    def set_state(self, sync_data):
        # The page computes its grid points in its own floating point (0.01 + 9 * 0.01 is
        # 0.09999999999999999 there) and may send such a value back unasked: it is the
        # grid point the kernel stores as 0.1, so it is taken as that, and no change.
        if "value" in sync_data:
            sync_data = {**sync_data, "value": _grid_point(self, sync_data["value"])}
        super().set_state(sync_data)


def _grid_point(slider, value):
    """Return the slider's grid point ``min + k * step`` nearest ``value``.

    As the kernel stores it (rounded to the decimals of ``min`` and ``step``); a value
    that is not a finite number is passed on unchanged.
    """
    try:
        value = float(value)
    except (TypeError, ValueError):
        return value
    if not math.isfinite(value):
        return value
    k = round((value - slider.min) / slider.step)
    try:
        return on_grid(slider.min + k * slider.step, slider.description, slider.min, slider.step)
    except ValueError:
        return value


class _Checkbox(_Guarded, widgets.Checkbox):
    pass


class _Dropdown(_Guarded, widgets.Dropdown):
    pass


def _make_choice(name, spec):
    if isinstance(spec, bool):
        return _Checkbox(value=spec, description=name, indent=False)
    if isinstance(spec, Mapping | list | tuple) and len(spec) > 0:
        options = dict(spec) if isinstance(spec, Mapping) else list(spec)
        # as wide as its longest option (the default box cuts long option names off)
        return _Dropdown(
            options=options,
            description=name,
            style={"description_width": "initial"},
            layout=widgets.Layout(width="max-content", max_width="100%"),
        )
    raise ValueError(
        f"choice {name!r} must be a bool (checkbox) or a non-empty list/dict of options "
        f"(dropdown), got {spec!r}"
    )


def _result_problem(result) -> str | None:
    status = getattr(result, "status", None)
    if status is None or status == "ok":
        return None
    message = getattr(result, "message", "") or ""
    return f"simulation status {status!r}" + (f": {message}" if message else "")


class Panel:
    """Sliders and a figure that redraws in place, for live parameter tuning.

    Parameters
    ----------
    params : dict or list
        Slider parameters: a list of :class:`~nlctrl_helpers.core.systems.Parameter`,
        or a dict ``name -> Parameter`` or ``name -> (default, low, high[, step])``.
    setup : callable
        ``setup(fig) -> artists``: create axes and artists once. Return the
        artists that ``update`` changes (an artist, list, dict or dataclass;
        of a :class:`~nlctrl_helpers.widgets.plots.PhasePortrait` only its
        ``dynamic_artists``); everything else is drawn once as background.
    update : callable
        ``update(values, artists)``: compute (e.g. simulate) and set the
        artists' data. ``values`` maps names to slider/choice values. Return
        ``None``, a short ``str`` shown as a note in the status line, or an
        object with ``.status``/``.message`` (a ``Trajectory``): a status other
        than ``"ok"`` is a failure. With ``live=False`` it is called as
        ``update(values, artists, progress=callback)``, ``callback(fraction)``.
    choices : dict, optional
        Discrete controls: ``name -> bool`` (checkbox) or ``name -> list/dict``
        of options (dropdown; the first is the default).
    title : str, optional
        Heading above the controls.
    prompt : str, optional
        A short "Try this" suggestion for students.
    live : bool, optional
        ``True``: every change updates (coalesced). ``False`` (slow updates,
        e.g. MPC): a Run button with a progress bar triggers the update.
    backend : {"auto", "ipympl", "image"}, optional
        How the figure is shown; see the module notes. ``"auto"`` picks
        ipympl when importable (not in Colab), unless the environment variable
        ``NLCTRL_PANEL_BACKEND`` says ``ipympl`` or ``image``.
    figsize : tuple of float, optional
        Figure size in inches.
    dpi : float, optional
        Figure resolution.
    layout : str or None, optional
        Figure layout engine (``"constrained"`` by default); it runs at the first draw
        and again only when tick labels outgrow their room (see the module notes).
    shrink : float, optional
        Rescale an axis when the data fill less than this fraction of it.
    headroom : float, optional
        When the data leave an axis, its new limits reach this fraction of the new span
        beyond them on that side (see
        :func:`~nlctrl_helpers.widgets.plots.autoscale_if_needed`), so that the next
        steps of a slider moving on stay on the fast redraw (blitting). None at the
        defaults: the panel opens with limits that fit its data, and a reset adds none.
    run_on_start : bool, optional
        Compute once with the defaults when the panel is created.
    call_later : callable, optional
        ``call_later(delay_s, callback) -> handle`` used for coalescing timers;
        default the running event loop (the kernel's), synchronous without one.
    min_gap : float, optional
        Minimal pause in seconds between two live updates.

    Attributes
    ----------
    fig : matplotlib.figure.Figure
    artists : object
        What ``setup`` returned.
    widget : ipywidgets.VBox
        The root widget (CSS class ``nlctrl-panel``).
    controls : dict
        Name -> slider, dropdown or checkbox.
    status_line : ipywidgets.HTML
        The status line (CSS class ``nlctrl-status``).
    run_button : ipywidgets.Button or None
        The Run button (``live=False`` only; CSS class ``nlctrl-run``).
    progress_bar : ipywidgets.IntProgress or None
        Progress of a run, 0-100 (``live=False`` only).
    backend : str
        ``"ipympl"`` or ``"image"``.
    update_count : int
        How many times ``update`` was called.
    last_error : BaseException or None
        The exception of the last failed update.
    last_timing : dict
        Seconds spent in the last good update: ``"update"``, ``"draw"``, and
        whether the draw was ``"full"``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0, 1, 50)
    >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
    ...               lambda fig: fig.add_subplot().plot(t, t)[0],
    ...               lambda v, line: line.set_ydata(v["a"] * t), backend="image")
    >>> panel.set(a=2.5)
    Traceback (most recent call last):
    ...
    ValueError: a must be in [0, 2], got 2.5
    >>> panel.ok, panel.values
    (False, {'a': 1.0})
    """

    def __init__(
        self,
        params,
        setup: Callable[[Figure], object],
        update: Callable[..., object],
        *,
        choices: Mapping | None = None,
        title: str = "",
        prompt: str = "",
        live: bool = True,
        backend: str = "auto",
        figsize=(8.0, 3.5),
        dpi: float = 100,
        layout: str | None = "constrained",
        shrink: float = 0.25,
        headroom: float = 0.25,
        run_on_start: bool = True,
        call_later: Callable | None = None,
        min_gap: float = 0.0,
    ):
        self._sliders = _slider_specs(params)
        choices = dict(choices or {})
        names = [s.name for s in self._sliders] + list(choices)
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"parameter names must be unique, repeated: {', '.join(duplicates)}")
        if not names:
            raise ValueError("a panel needs at least one parameter or choice")
        self._shrink = finite_scalar(
            shrink, "shrink", low=0.0, high=1.0, low_open=True, high_open=True
        )
        self._headroom = finite_scalar(headroom, "headroom", low=0.0, high=1.0, high_open=True)
        self.backend = resolve_backend(backend)
        self.live = bool(live)
        self._update = update
        self._muted = False
        self.closed = False
        self.update_count = 0
        self.last_error: BaseException | None = None
        self.last_timing: dict = {}

        self.fig = Figure(figsize=figsize, dpi=dpi, layout=layout)
        self._display = make_display(self.fig, self.backend)
        self.artists = setup(self.fig)
        self._flat = flatten_artists(self.artists)
        if not self._flat:
            raise ValueError(
                "setup(fig) must return the artists that update changes "
                "(e.g. the Line2D objects from ax.plot), got nothing"
            )
        self._axes = list(dict.fromkeys(a.axes for a in self._flat if a.axes is not None))
        self._blitter = Blitter(self.fig, self._flat)

        self._echo_guard = _EchoGuard()
        self.controls = self._build_controls(choices)
        self._values = self._read_controls()
        self._defaults = dict(self._values)
        self._good_values = dict(self._values)
        self._status = ("info", "not computed yet")
        self.status_line = widgets.HTML()
        self.status_line.add_class(STATUS_CLASS)
        self.widget = self._build_layout(title, prompt)
        self._coalescer = Coalescer(self._apply, call_later=call_later, min_gap=min_gap)

        if run_on_start:
            self._apply(dict(self._values), progress=None if self.live else self._progress)
        else:
            self._blitter.full()
            self._display.present(full=True)
            self._set_status("info", "press Run to compute" if not self.live else "ready")

    # ------------------------------------------------------------------ widgets
    def _build_controls(self, choices) -> dict:
        controls = {}
        for spec in self._sliders:
            slider = _FloatSlider(
                value=spec.default,
                min=spec.low,
                max=spec.high,
                step=spec.step,
                description=spec.name,
                tooltip=spec.description or None,
                continuous_update=True,
                readout_format=f".{_decimals(spec.step)}f",
                style={"description_width": "initial"},
                layout=widgets.Layout(width="300px"),
            )
            slider.add_class("nlctrl-slider")
            controls[spec.name] = slider
        self._options = {}
        for name, spec in choices.items():
            controls[name] = _make_choice(name, spec)
            if not isinstance(spec, bool):
                self._options[name] = list(spec.values() if isinstance(spec, Mapping) else spec)
        for control in controls.values():
            control.echo_guard = self._echo_guard
            control.observe(self._on_change, names="value")
        return controls

    def _build_layout(self, title: str, prompt: str) -> widgets.VBox:
        units = {s.name: s for s in self._sliders}
        rows = []
        for name, control in self.controls.items():
            spec = units.get(name)
            note = ""
            if spec is not None and (spec.unit or spec.description):
                unit = f"[{html.escape(spec.unit)}] " if spec.unit else ""
                note = f"{unit}<span style='color:#666'>{html.escape(spec.description)}</span>"
            # one control with its note is one unit; units side by side are CONTROL_GAP
            # apart, more than a note is from its own readout, so each note visibly
            # belongs to the slider before it and not to the name after it
            unit_layout = widgets.Layout(margin=f"1px {CONTROL_GAP} 1px 0")
            if note:
                rows.append(widgets.HBox([control, widgets.HTML(note)], layout=unit_layout))
            else:
                control.layout.margin = unit_layout.margin
                rows.append(control)
        children = []
        if title:
            children.append(widgets.HTML(f"<h4 style='margin:0.2em 0'>{title}</h4>"))
        if prompt:
            prompt_widget = widgets.HTML(f"<b>Try this:</b> {prompt}")
            prompt_widget.add_class("nlctrl-prompt")
            children.append(prompt_widget)
        children.append(widgets.Box(rows, layout=widgets.Layout(flex_flow="row wrap")))
        self.run_button = self.progress_bar = None
        if not self.live:
            self.run_button = widgets.Button(description="Run", icon="play", button_style="primary")
            self.run_button.add_class("nlctrl-run")
            self.run_button.on_click(self._on_run_click)
            self.progress_bar = widgets.IntProgress(value=0, min=0, max=100)
            children.append(widgets.HBox([self.run_button, self.progress_bar]))
        self._display.widget.add_class(FIGURE_CLASS)
        children += [fit_to_width_style(), self._display.widget, self.status_line]
        root = widgets.VBox(children)
        root.add_class(PANEL_CLASS)
        return root

    def _read_controls(self) -> dict:
        return {
            name: float(c.value) if isinstance(c, widgets.FloatSlider) else c.value
            for name, c in self.controls.items()
        }

    @contextmanager
    def _mute(self):
        self._muted = True
        try:
            yield
        finally:
            self._muted = False

    def _on_change(self, change) -> None:
        if self._muted or self.closed:
            return
        try:
            self._values = self._read_controls()
            if self.live:
                self._coalescer.submit(dict(self._values))
            else:
                self._set_status("info", "parameters changed: press Run to compute")
        except Exception as exc:  # a widget callback must never raise
            self._fail(exc)

    def _on_run_click(self, _button) -> None:
        try:
            self.run()
        except Exception as exc:  # a widget callback must never raise
            self._fail(exc)

    def _progress(self, fraction) -> None:
        try:
            value = float(fraction)
        except (TypeError, ValueError):
            return
        if self.progress_bar is not None and math.isfinite(value):
            self.progress_bar.value = int(round(100 * min(max(value, 0.0), 1.0)))

    # ------------------------------------------------------------------ status
    def _set_status(self, kind: str, text: str, detail: str = "") -> None:
        self._status = (kind, text)
        mark = {"ok": "&#10003; ", "error": "&#9888; "}.get(kind, "")
        extra = f" <span style='color:#777'>{html.escape(detail)}</span>" if detail else ""
        self.status_line.value = (
            f"<span class='nlctrl-status-{kind}' style='{_STATUS_STYLE[kind]}'>"
            f"{mark}{html.escape(text)}</span>{extra}"
        )

    def _fail(self, exc: BaseException, values: Mapping | None = None) -> None:
        self.last_error = exc
        what = str(exc) if isinstance(exc, _Rejected) else f"{type(exc).__name__}: {exc}"
        where = ""
        if values is not None:
            where = " (" + ", ".join(f"{k}={_fmt(v)}" for k, v in values.items()) + ")"
        self._set_status("error", f"update failed{where}: {what}", "showing the last good plot")

    # ------------------------------------------------------------------ updating
    def _apply(self, values: dict, progress: Callable | None = None) -> None:
        """Run ``update`` and redraw; on any failure restore the last good plot."""
        self.update_count += 1
        snap = snapshot(self._flat)
        limits = [(ax, ax.get_xlim(), ax.get_ylim()) for ax in self._axes]
        drawing = False
        start = time.perf_counter()
        try:
            kwargs = {} if progress is None else {"progress": progress}
            result = self._update(dict(values), self.artists, **kwargs)
            computed = time.perf_counter()
            problem = _result_problem(result) or data_problem(self._flat)
            if problem:
                raise _Rejected(problem)
            drawing = True
            # at the defaults (the opening view, a reset) the limits fit the data
            room = 0.0 if dict(values) == self._defaults else self._headroom
            full = any(
                [
                    autoscale_if_needed(ax, self._flat, shrink=self._shrink, headroom=room)
                    for ax in self._axes
                ]
            )
            before = self._blitter.full_draws
            if full:
                self._blitter.full()
            else:
                self._blitter.blit()  # falls back to a full draw if nothing is cached
            full = self._blitter.full_draws > before
            self._display.present(full=full)
        except Exception as exc:  # keep the last good plot, report in the status line
            self._recover(snap, limits, redraw=drawing)
            self._fail(exc, values)
            return
        end = time.perf_counter()
        self.last_timing = {"update": computed - start, "draw": end - computed, "full": full}
        self._good_values = dict(values)
        note = result if isinstance(result, str) and result else "ok"
        # no update time on the page: it is the machine's (``last_timing`` keeps it)
        self._set_status("info" if note != "ok" else "ok", note)

    def _recover(self, snap, limits, redraw: bool) -> None:
        try:
            restore(snap)
            for ax, xlim, ylim in limits:
                ax.set_xlim(xlim, auto=None)
                ax.set_ylim(ylim, auto=None)
            if redraw:
                self._blitter.full()
        except Exception:  # recovery is best effort; the status line reports the cause
            pass

    # ------------------------------------------------------------------ public API
    @property
    def values(self) -> dict:
        """Current control values, ``name -> value`` (a copy)."""
        return dict(self._values)

    @property
    def good_values(self) -> dict:
        """Values of the last successful update, i.e. of the plot on screen (a copy)."""
        return dict(self._good_values)

    @property
    def status(self) -> str:
        """Text of the status line: ``"ok"``, a note from ``update``, or the error."""
        return self._status[1]

    @property
    def ok(self) -> bool:
        """Whether the last update (or ``set``) succeeded."""
        return self._status[0] != "error"

    def set(self, **values) -> None:
        """Set controls by name and update at once (synchronously).

        With ``live=False`` the values are only set; :meth:`run` computes.

        Parameters
        ----------
        **values
            ``name=value``; slider values must lie in their range (they are
            moved to the nearest grid point ``low + k * step``, which the page
            shows), choices must be one of the options.

        Raises
        ------
        ValueError
            For an unknown name or a value out of range (the message is also
            shown in the status line and nothing changes).

        Examples
        --------
        >>> import numpy as np
        >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
        ...               lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],
        ...               lambda v, line: line.set_ydata([0, v["a"]]), backend="image")
        >>> panel.set(a=2.0)
        >>> list(panel.artists.get_ydata())
        [0, 2.0]
        """
        if not values:
            raise ValueError("set() needs at least one name=value, e.g. set(k1=2.0)")
        new = dict(self._values)
        try:
            for name, value in values.items():
                new[name] = self._check(name, value)
        except ValueError as exc:
            self._set_status("error", str(exc), "nothing changed")
            raise
        self._write_controls({name: new[name] for name in values})
        self._values = new
        if self.live:
            self._coalescer.submit(dict(new))
            self._coalescer.flush()
        else:
            self._set_status("info", "parameters changed: press Run to compute")

    def _write_controls(self, values: Mapping) -> None:
        """Send ``values`` to the controls as one batch, exactly as the kernel has them.

        Each control's state goes out in one message (``hold_sync``); a control whose
        value does not change is sent again anyway, so a page that missed an update
        ends on the kernel's value. Older values the page sends back afterwards are
        dropped (see :class:`_EchoGuard`).
        """
        changed = {
            n: v
            for n, v in values.items()
            if not _same(self.controls[n], self.controls[n].value, v)
        }
        unchanged = [self.controls[n] for n in values if n not in changed]
        with self._mute(), ExitStack() as batch:
            for name in changed:
                batch.enter_context(self.controls[name].hold_sync())
            for name, value in changed.items():
                control = self.controls[name]
                self._echo_guard.replaced(control, control.value, value)
                control.value = value
        for control in unchanged:
            control.send_state("value")

    def reset(self) -> None:
        """Put every control back to its default and update (like :meth:`set`).

        Examples
        --------
        >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
        ...               lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],
        ...               lambda v, line: line.set_ydata([0, v["a"]]), backend="image")
        >>> panel.set(a=2.0); panel.reset(); panel.values
        {'a': 1.0}
        """
        self.set(**self._defaults)

    def _check(self, name: str, value):
        if name not in self.controls:
            raise ValueError(
                f"unknown parameter {name!r}; this panel has: {', '.join(self.controls)}"
            )
        control = self.controls[name]
        if isinstance(control, widgets.FloatSlider):
            value = finite_scalar(value, name, low=control.min, high=control.max)
            # the page shows only grid points: send the nearest, exactly as stored here
            return _grid_point(control, value)
        if isinstance(control, widgets.Checkbox):
            if not isinstance(value, bool):
                raise ValueError(f"{name} must be True or False, got {value!r}")
            return value
        allowed = self._options[name]
        if value not in allowed:
            raise ValueError(f"{name} must be one of {allowed!r}, got {value!r}")
        return value

    def run(self) -> None:
        """Compute with the current values now (what the Run button does).

        Examples
        --------
        >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
        ...               lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],
        ...               lambda v, line, progress: progress(1.0), live=False,
        ...               run_on_start=False, backend="image")
        >>> panel.run(); panel.progress_bar.value
        100
        """
        if self.run_button is not None:
            self.run_button.disabled = True
            self._set_status("busy", "running...")
        try:
            self._apply(dict(self._values), progress=None if self.live else self._progress)
        finally:
            if self.run_button is not None:
                self.run_button.disabled = False

    @property
    def frames(self) -> int:
        """Number of frames sent to the display (full draws and blits)."""
        return self._display.frames

    @property
    def full_draws(self) -> int:
        """Number of full redraws so far (the rest were blits)."""
        return self._blitter.full_draws

    def png(self) -> bytes:
        r"""PNG bytes of the figure as currently shown.

        Examples
        --------
        >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
        ...               lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],
        ...               lambda v, line: None, backend="image")
        >>> panel.png()[:4]
        b'\x89PNG'
        """
        return png_bytes(self.fig.canvas)

    def close(self) -> None:
        """Close all widgets and release the figure (no figures pile up).

        Examples
        --------
        >>> panel = Panel({"a": (1.0, 0.0, 2.0)},
        ...               lambda fig: fig.add_subplot().plot([0, 1], [0, 1])[0],
        ...               lambda v, line: None, backend="image")
        >>> panel.close(); panel.closed
        True
        """
        if self.closed:
            return
        self.closed = True
        self._coalescer.cancel()
        self._blitter.disconnect()
        self._display.close()
        for w in _descendants(self.widget):
            w.close()

    def _repr_mimebundle_(self, **kwargs):
        bundle = {}
        if not self.closed:
            bundle = dict(self.widget._repr_mimebundle_(**kwargs) or {})
        bundle["image/png"] = base64.b64encode(self.png()).decode("ascii")
        # what a front end without the live widget (a reopened notebook) can show
        bundle["text/plain"] = f"{self!r}\n{RERUN_NOTE}"
        return bundle

    def __repr__(self) -> str:
        values = ", ".join(f"{k}={_fmt(v)}" for k, v in self._values.items())
        return f"<Panel {values} ({self.backend}, status: {self.status})>"


class _Rejected(Exception):
    """An update that ran but whose result must not be shown."""


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, float) else repr(value)


def _descendants(widget):
    for child in getattr(widget, "children", ()):
        yield from _descendants(child)
    yield widget
