import numpy as np
import pytest
from matplotlib._pylab_helpers import Gcf
from matplotlib.figure import Figure
from matplotlib.quiver import Quiver
from matplotlib.streamplot import StreamplotSet

from nlctrl_helpers.widgets.plots import (
    ESCAPED_COLOR,
    TRAJECTORY_COLOR,
    autoscale_if_needed,
    plot_phase_portrait,
    plot_time_response,
    update_line,
)


def _pendulum(X):
    return np.vstack([X[1], -np.sin(X[0]) - 0.5 * X[1]])


# ---------------------------------------------------------------- time response
def test_time_response_labels_units_and_data():
    t = np.linspace(0, 5, 51)
    x = np.vstack([np.cos(t), -np.sin(t)])
    n_before = Gcf.get_num_fig_managers()
    fig, ax, lines = plot_time_response(None, t, x, ["angle", "rate"], ["rad", "rad/s"])
    assert isinstance(fig, Figure)
    assert Gcf.get_num_fig_managers() == n_before  # not registered with pyplot
    assert ax.get_xlabel() == "t [s]"
    assert [line.get_label() for line in lines] == ["angle [rad]", "rate [rad/s]"]
    np.testing.assert_array_equal(lines[1].get_ydata(), x[1])
    np.testing.assert_array_equal(lines[0].get_xdata(), t)
    legend_texts = [txt.get_text() for txt in ax.get_legend().get_texts()]
    assert legend_texts == ["angle [rad]", "rate [rad/s]"]


def test_time_response_common_unit_and_single_row():
    t = np.arange(4.0)
    _, ax, lines = plot_time_response(None, t, np.ones((2, 4)), units="m", time_unit="ms")
    assert ax.get_ylabel() == "states [m]"
    assert ax.get_xlabel() == "t [ms]"
    assert [line.get_label() for line in lines] == ["x1 [m]", "x2 [m]"]
    _, ax1, (line,) = plot_time_response(None, t, t, labels=["u"], units="N")
    assert ax1.get_ylabel() == "u [N]"
    assert ax1.get_legend() is None


def test_time_response_on_given_axes_keeps_nan_gaps():
    fig = Figure()
    ax = fig.add_subplot()
    t = np.arange(5.0)
    x = np.array([0.0, 1.0, np.nan, np.nan, np.nan])
    fig2, ax2, (line,) = plot_time_response(ax, t, x)
    assert fig2 is fig and ax2 is ax
    assert np.isnan(line.get_ydata()[-1])


@pytest.mark.parametrize(
    ("x", "kwargs", "match"),
    [
        (np.ones((2, 3)), {}, r"x must have shape \(n, 4\)"),
        (np.ones((2, 4)), {"labels": ["a"]}, "labels must have 2 entries"),
        (np.ones((2, 4)), {"units": ["a", "b", "c"]}, "units must be one string or 2"),
    ],
)
def test_time_response_rejects_bad_shapes(x, kwargs, match):
    with pytest.raises(ValueError, match=match):
        plot_time_response(None, np.arange(4.0), x, **kwargs)


def test_time_response_labels_time_once_per_shared_column():
    t = np.linspace(0, 1, 11)
    top, middle, bottom = Figure().subplots(3, 1, sharex=True)
    for ax in (top, middle, bottom):
        plot_time_response(ax, t, t, labels=["x"])
    assert [ax.get_xlabel() for ax in (top, middle, bottom)] == ["", "", "t [s]"]
    left, right = Figure().subplots(1, 2)  # not shared: each keeps its own label
    for ax in (left, right):
        plot_time_response(ax, t, t, labels=["x"])
    assert left.get_xlabel() == right.get_xlabel() == "t [s]"


def test_time_response_rejects_non_finite_time_and_bad_axes():
    with pytest.raises(ValueError, match="t must be finite"):
        plot_time_response(None, [0.0, np.inf], [1.0, 2.0])
    with pytest.raises(ValueError, match="ax must be a matplotlib Axes"):
        plot_time_response("ax", [0.0, 1.0], [1.0, 2.0])


# ---------------------------------------------------------------- helpers
def test_update_line_sets_data_in_place():
    _, _, (line,) = plot_time_response(None, np.arange(3.0), np.zeros(3))
    assert update_line(line, [1.0, 2.0, 3.0]) is line
    np.testing.assert_array_equal(line.get_ydata(), [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(line.get_xdata(), [0.0, 1.0, 2.0])
    update_line(line, [5.0, 6.0], [7.0, 8.0])
    np.testing.assert_array_equal(line.get_xdata(), [5.0, 6.0])
    with pytest.raises(ValueError, match="equal length"):
        update_line(line, [1.0, 2.0], [1.0])


def _axes_with_line(y):
    fig = Figure()
    ax = fig.add_subplot()
    (line,) = ax.plot(np.arange(len(y), dtype=float), y)
    fig.canvas.draw()
    return ax, line


def test_autoscale_only_when_data_leave_or_shrink():
    ax, line = _axes_with_line(np.linspace(-1, 1, 11))
    ylim = ax.get_ylim()
    line.set_ydata(np.linspace(-0.8, 0.9, 11))  # still inside, fills most of the view
    assert autoscale_if_needed(ax) is False
    assert ax.get_ylim() == ylim

    line.set_ydata(np.linspace(-1, 5, 11))  # leaves the view
    assert autoscale_if_needed(ax) is True
    assert ax.get_ylim()[1] >= 5 > ylim[1]

    line.set_ydata(np.linspace(0, 0.1, 11))  # fills < 25 % of the view
    assert autoscale_if_needed(ax) is True
    assert ax.get_ylim()[1] < 1


def test_autoscale_constant_data_settles_and_fixed_limits_are_respected():
    ax, line = _axes_with_line(np.zeros(5))
    autoscale_if_needed(ax)
    assert autoscale_if_needed(ax) is False  # limits already what autoscale gives

    ax.set_ylim(-1, 1)  # turns y autoscaling off
    line.set_ydata(np.full(5, 10.0))
    assert autoscale_if_needed(ax) is False
    assert ax.get_ylim() == (-1.0, 1.0)
    with pytest.raises(ValueError, match=r"shrink must be in \(0, 1\)"):
        autoscale_if_needed(ax, shrink=1.5)


def test_headroom_keeps_a_growing_response_inside_for_the_next_steps():
    # a response that grows step by step (a slider moving on): without headroom every
    # step leaves the new limits again (a full redraw each); with it, the next ones fit
    def steps(headroom):
        ax, line = _axes_with_line(np.linspace(0, 1, 11))
        rescales = []
        for top in (1.5, 1.6, 1.7, 1.8, 1.9):
            line.set_ydata(np.linspace(0, top, 11))
            rescales.append(autoscale_if_needed(ax, headroom=headroom))
            assert ax.get_ylim()[0] <= 0 and top <= ax.get_ylim()[1]  # the data in view
        return rescales, ax

    assert steps(0.0)[0] == [True] * 5
    rescales, ax = steps(0.25)
    assert rescales == [True, False, False, False, False]
    low, high = ax.get_ylim()
    # only the side the data left got the room: 25 % of the fitted view (data 0..1.5 and
    # matplotlib's 5 % margins) above; below, the data stayed inside: the old limit kept
    assert low == pytest.approx(-0.05 * 1.0)
    assert high == pytest.approx(1.5 * 1.05 + 0.25 * 1.5 * 1.1)
    assert ax.get_autoscaley_on()


def test_headroom_leaves_the_fit_when_the_data_fill_little_of_the_view():
    ax, line = _axes_with_line(np.linspace(0, 10, 11))
    line.set_ydata(np.linspace(0, 1, 11))  # inside, but under 25 % of the view: fit again
    assert autoscale_if_needed(ax, headroom=0.25) is True
    assert ax.get_ylim() == pytest.approx((-0.05, 1.05))


def test_headroom_on_a_log_axis_is_a_factor_and_stays_positive():
    ax, line = _axes_with_line(np.logspace(0, 1, 11))
    ax.set_yscale("log")
    ax.autoscale_view()
    line.set_ydata(np.logspace(-3, 1, 11))  # leaves below: three decades lower
    assert autoscale_if_needed(ax, headroom=0.25) is True
    low, high = ax.get_ylim()
    fitted = np.log10(ax.dataLim.y1) - np.log10(ax.dataLim.y0)
    assert 0 < low < 1e-3 and high < 100
    # below the data: matplotlib's 5 % margin, then a quarter of the fitted view (data
    # and margins), in decades
    assert np.log10(1e-3 / low) == pytest.approx(0.05 * fitted + 0.25 * fitted * 1.1)


def test_headroom_must_be_a_fraction():
    ax, _ = _axes_with_line(np.zeros(3))
    with pytest.raises(ValueError, match=r"headroom must be in \[0, 1\)"):
        autoscale_if_needed(ax, headroom=1.0)
    with pytest.raises(ValueError, match="headroom"):
        autoscale_if_needed(ax, headroom=float("nan"))


# ---------------------------------------------------------------- phase portrait
def test_quiver_field_points_along_f():
    pp = plot_phase_portrait(_pendulum, (-2, 2), (-1, 1), density=5, labels=("q", "p"),
                             units=("rad", "rad/s"))  # fmt: skip
    assert isinstance(pp.field, Quiver)
    X = pp.field.get_offsets().T
    F = _pendulum(X)
    with np.errstate(invalid="ignore", divide="ignore"):
        direction = F / np.hypot(F[0], F[1])
    U, V = np.asarray(pp.field.U).ravel(), np.asarray(pp.field.V).ravel()
    moving = np.hypot(F[0], F[1]) > 0
    np.testing.assert_allclose(U[moving], direction[0][moving])
    np.testing.assert_allclose(V[moving], direction[1][moving])
    assert pp.ax.get_xlabel() == "q [rad]" and pp.ax.get_ylabel() == "p [rad/s]"
    assert tuple(pp.ax.get_xlim()) == (-2.0, 2.0)


def test_streamplot_kind():
    pp = plot_phase_portrait(_pendulum, (-2, 2), (-1, 1), kind="stream")
    assert isinstance(pp.field, StreamplotSet)
    assert len(pp.field.lines.get_segments()) > 0


def test_trajectories_from_batch_array_mark_escaped():
    t = np.linspace(0, 1, 20)
    x = np.empty((2, 3, t.size))
    for i, r in enumerate([0.5, 1.0, 1.5]):
        x[:, i, :] = [r * np.cos(t), r * np.sin(t)]
    x[:, 2, 12:] = np.nan  # third one escaped after sample 11
    pp = plot_phase_portrait(_pendulum, (-2, 2), (-2, 2), trajectories=x)
    assert len(pp.trajectories) == 3
    np.testing.assert_array_equal(pp.trajectories[1].get_xdata(), x[0, 1])
    assert pp.trajectories[2].get_color() == ESCAPED_COLOR
    assert pp.trajectories[0].get_color() == TRAJECTORY_COLOR
    np.testing.assert_allclose(pp.escaped_marker.get_xdata(), [x[0, 2, 11]])
    np.testing.assert_allclose(pp.escaped_marker.get_ydata(), [x[1, 2, 11]])
    np.testing.assert_allclose(pp.starts.get_xdata(), x[0, :, 0])
    labels = [txt.get_text() for txt in pp.legend.get_texts()]
    assert "escaped (diverged)" in labels and "trajectory" in labels


def test_trajectory_list_with_gap_and_explicit_flags():
    gap = np.array([[0.0, 0.5, np.nan, 0.7], [0.0, 0.5, np.nan, 0.7]])  # gap, ends finite
    short = np.array([[1.0, 1.2], [1.0, 1.1]])
    pp = plot_phase_portrait(_pendulum, (-2, 2), (-2, 2), trajectories=[gap, short])
    assert pp.escaped_marker.get_xdata().size == 0  # a NaN gap alone is not an escape
    pp = plot_phase_portrait(
        _pendulum, (-2, 2), (-2, 2), trajectories=[gap, short], escaped=[False, True]
    )
    np.testing.assert_allclose(pp.escaped_marker.get_xdata(), [1.2])
    with pytest.raises(
        ValueError, match=r"escaped must have one entry per trajectory \(1\), got 2"
    ):
        plot_phase_portrait(_pendulum, (-2, 2), (-2, 2), trajectories=[gap], escaped=[1, 0])


def test_lyapunov_level_sets():
    pp = plot_phase_portrait(
        _pendulum, (-2, 2), (-2, 2), V=lambda a, b: a**2 + b**2, levels=[0.5, 1.0, 2.0]
    )
    np.testing.assert_allclose(pp.contours.levels, [0.5, 1.0, 2.0])
    assert "V level sets" in [txt.get_text() for txt in pp.legend.get_texts()]
    with pytest.raises(ValueError, match="V\\(X1, X2\\) must return"):
        plot_phase_portrait(_pendulum, (-2, 2), (-2, 2), V=lambda a, b: 1.0)


def test_phase_portrait_rejects_bad_input():
    with pytest.raises(ValueError, match="f must be vectorised"):
        plot_phase_portrait(lambda X: np.zeros(2), (-1, 1), (-1, 1))
    with pytest.raises(ValueError, match="xlim must be"):
        plot_phase_portrait(_pendulum, (1, -1), (-1, 1))
    with pytest.raises(ValueError, match="kind must be"):
        plot_phase_portrait(_pendulum, (-1, 1), (-1, 1), kind="arrows")
    with pytest.raises(ValueError, match=r"density must be in \[3, 200\]"):
        plot_phase_portrait(_pendulum, (-1, 1), (-1, 1), density=1)
    with pytest.raises(ValueError, match=r"trajectories must have shape \(2, m, N\)"):
        plot_phase_portrait(_pendulum, (-1, 1), (-1, 1), trajectories=np.ones((3, 4)))


def test_non_finite_field_values_are_masked():
    def f(X):
        F = _pendulum(X)
        F[:, 0] = np.nan
        return F

    pp = plot_phase_portrait(f, (-1, 1), (-1, 1), density=4)
    assert pp.field.Umask[0] and not np.any(pp.field.Umask[1:])


def test_set_trajectories_updates_in_place():
    start = np.zeros((2, 2, 5))
    pp = plot_phase_portrait(_pendulum, (-2, 2), (-2, 2), trajectories=start)
    lines = list(pp.trajectories)
    new = np.ones((2, 1, 5))
    new[:, 0, 3:] = np.nan
    pp.set_trajectories(new)
    assert pp.trajectories == lines  # same artists
    np.testing.assert_array_equal(lines[0].get_xdata(), new[0, 0])
    assert lines[0].get_color() == ESCAPED_COLOR
    assert lines[1].get_xdata().size == 0
    np.testing.assert_allclose(pp.escaped_marker.get_xdata(), [1.0])
    assert set(pp.dynamic_artists) == {*lines, pp.starts, pp.escaped_marker}
    with pytest.raises(ValueError, match="created with 2 trajectories, got 3"):
        pp.set_trajectories(np.ones((2, 3, 5)))
