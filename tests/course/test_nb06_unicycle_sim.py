import numpy as np
import pytest

from nlctrl_helpers.core.simulation import simulate_sampled
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle import (
    cartesian_model,
    to_cartesian,
    to_polar,
    wrap_angle,
)
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_sim import (
    arc_step,
    cartesian_closed_loop,
    lyapunov_along,
    path_gap,
    pose_error,
    simulate_polar,
    simulate_robot,
    simulate_sampled_robot,
)
from nlctrl_helpers.course.nb06_wheeled_robot.unicycle_steering import (
    limit_inputs,
    steering_control,
)

# behind the goal (x < 0, facing it), beside it, in front facing away, and random
POSES = [(-1.0, 0.0, 0.0), (-2.0, 0.2, 0.3), (0.0, 2.0, 0.0), (0.0, -1.5, np.pi / 2),
         (1.5, 0.0, 0.0), (2.0, 1.0, np.pi), (-0.5, -2.5, -2.0)]  # fmt: skip


@pytest.mark.parametrize("pose", POSES)
def test_converges_and_v_and_distance_never_grow(pose):
    tr = simulate_robot(pose, 30.0)
    assert tr.ok
    dist, head = pose_error(tr.x[:, -1])
    assert dist < 1.01e-6 and head < 1e-4
    z1 = np.hypot(tr.x[0], tr.x[1])
    driving = z1 > 1e-6  # before parking
    V = lyapunov_along(tr.x[:, driving])
    assert np.all(np.diff(V) <= 1e-9 * V[0])
    assert np.all(np.diff(z1[driving]) <= 1e-12)


def test_cartesian_run_equals_polar_run_before_parking():
    pose0 = np.array([-2.0, 0.5, 0.4])
    t = np.linspace(0.0, 8.0, 161)
    gains = {"gamma": 1.3, "k": 2.0, "h": 0.6}
    cart = simulate_robot(pose0, t, gains, solver_options={"rtol": 1e-10, "atol": 1e-13})
    polar = simulate_polar(to_polar(pose0), t, gains)
    back = to_cartesian(polar.x)
    assert np.allclose(back[:2], cart.x[:2], atol=1e-6)
    assert np.allclose(wrap_angle(back[2] - cart.x[2]), 0.0, atol=1e-6)


def test_paths_scale_with_the_start_distance():
    a = simulate_robot([-1.0, 0.5, 0.3], 10.0)
    b = simulate_robot([-3.0, 1.5, 0.3], 10.0)
    assert np.allclose(3 * a.x[:2], b.x[:2], atol=1e-6)
    assert np.allclose(a.x[2], b.x[2], atol=1e-6)


def test_final_approach_is_in_reverse_along_positive_x():
    tr = simulate_robot([-1.0, 1.0, 0.0], 12.0)
    late = tr.t > 8
    assert np.all(tr["u1"][late] < 0) and np.all(tr["x"][late] > 0)


@pytest.mark.parametrize("mode", ["none", "clip", "scale"])
def test_symbolic_closed_loop_matches_the_numeric_law(mode):
    sysm = cartesian_closed_loop(mode)
    p = {"gamma": 1.2, "k": 0.8, "h": 1.7, "r_park": 0.05}
    if mode != "none":
        p.update(v_max=0.4, w_max=0.9)
    rng = np.random.default_rng(2)
    pose = np.vstack([rng.uniform(-3, 3, (2, 40)), rng.uniform(-7, 7, (1, 40))])
    pose[:, 0] = [0.01, -0.02, 2.0]  # parked
    rhs = sysm.numeric_rhs()(0.0, pose, p=p)
    u = steering_control(pose, 1.2, 0.8, 1.7, park_radius=0.05)
    if mode != "none":
        u = limit_inputs(u, 0.4, 0.9, mode)
    expect = np.vstack([u[0] * np.cos(pose[2]), u[0] * np.sin(pose[2]), u[1]])
    assert np.allclose(rhs, expect, rtol=1e-12, atol=1e-14)
    single = sysm.numeric_rhs()(0.0, pose[:, 3], p=p)  # math-module path
    assert np.allclose(single, expect[:, 3], rtol=1e-12)


def _resample_by_arc_length(xy, n=200):
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=1)))])
    grid = np.linspace(0, s[-1], n)
    return np.vstack([np.interp(grid, s, xy[0]), np.interp(grid, s, xy[1])]), s[-1]


def test_scaled_limits_keep_the_path_clipped_limits_do_not():
    pose0 = [-3.0, 1.0, 0.0]
    kw = dict(solver_options={"rtol": 1e-10}, n_points=8001)  # fine output: chords follow arcs
    free = simulate_robot(pose0, 40.0, **kw)
    scaled = simulate_robot(pose0, 40.0, saturation="scale", v_max=0.3, w_max=0.5, **kw)
    clipped = simulate_robot(pose0, 40.0, saturation="clip", v_max=0.3, w_max=0.5, **kw)
    assert np.abs(scaled["u1"]).max() <= 0.3 + 1e-9 and np.abs(clipped["ut"]).max() <= 0.5 + 1e-9
    pf, lf = _resample_by_arc_length(free.x[:2])
    ps, ls = _resample_by_arc_length(scaled.x[:2])
    pc, lc = _resample_by_arc_length(clipped.x[:2])
    assert np.isclose(lf, ls, rtol=1e-4) and np.abs(pf - ps).max() < 1e-3
    assert np.abs(pf - pc).max() > 0.1

    # V keeps decreasing with scaling, not with clipping
    def worst_increase(tr):
        keep = np.hypot(tr.x[0], tr.x[1]) > 1e-5
        V = lyapunov_along(tr.x[:, keep])
        return (V - np.minimum.accumulate(V)).max()  # rise above the earlier minimum

    assert worst_increase(scaled) <= 1e-9
    assert worst_increase(clipped) > 0.1


def test_arc_step_matches_the_core_sampled_simulation():
    def controller(t, x):
        return steering_control(x, 1.0, 1.5, 0.8)

    ref = simulate_sampled(cartesian_model(), controller, [-2.0, 1.0, 0.3], 6.0, 0.2)
    run = simulate_sampled_robot([-2.0, 1.0, 0.3], 6.0, 0.2, {"k": 1.5, "h": 0.8})
    at_samples = ref.x[:, ::4]  # 5 points per period, shared end points
    assert at_samples.shape[1] == run.t.size
    assert np.allclose(at_samples, run.pose[:, 0, :], atol=1e-8)


def test_arc_step_exact_circle_and_line():
    end = arc_step([0.0, -1.0, 0.0], [1.0, 1.0], 2 * np.pi)
    assert np.allclose(end, [0.0, -1.0, 2 * np.pi], atol=1e-12)
    assert np.allclose(
        arc_step([0.0, 0.0, np.pi / 4], [2.0, 0.0], 1.0), [np.sqrt(2)] * 2 + [np.pi / 4]
    )


def test_sampling_without_noise_tracks_the_continuous_loop():
    cont = simulate_robot([-2.0, 1.0, 0.0], np.arange(0, 10.01, 0.01))
    run = simulate_sampled_robot([-2.0, 1.0, 0.0], 10.0, 0.01)
    assert np.abs(run.pose[:2, 0] - cont.x[:2]).max() < 0.02


def test_noise_leaves_an_error_of_the_noise_size_and_parking_fixes_the_heading():
    common = dict(position_noise=0.02, n_runs=40, seed=3)
    loose = simulate_sampled_robot([-2.0, 1.5, 0.0], 20.0, 0.05, **common)
    dist, head = pose_error(loose.pose[:, :, -1])
    assert 0.002 < np.median(dist) < 0.1  # stalls at about the noise level
    assert np.median(head) > 0.3  # the heading is essentially random there
    parked = simulate_sampled_robot([-2.0, 1.5, 0.0], 20.0, 0.05, park_radius=0.1, **common)
    dist_p, head_p = pose_error(parked.pose[:, :, -1])
    assert np.all(dist_p < 0.2) and np.median(head_p) < 0.1


def test_noise_is_reproducible():
    a = simulate_sampled_robot([-1.0, 1.0, 0.0], 2.0, 0.1, position_noise=0.05, seed=7)
    b = simulate_sampled_robot([-1.0, 1.0, 0.0], 2.0, 0.1, position_noise=0.05, seed=7)
    assert np.array_equal(a.pose, b.pose)


def test_bad_arguments():
    with pytest.raises(ValueError, match="saturation must be one of"):
        cartesian_closed_loop("soft")
    with pytest.raises(ValueError, match=r"k must be in \(0, inf\)"):
        simulate_robot([1.0, 0.0, 0.0], 1.0, {"k": 0.0})
    with pytest.raises(ValueError, match="gains must be among"):
        simulate_robot([1.0, 0.0, 0.0], 1.0, {"kappa": 1.0})
    with pytest.raises(ValueError, match="period"):
        simulate_sampled_robot([1.0, 0.0, 0.0], 1.0, 2.0)
    with pytest.raises(ValueError, match="position_noise"):
        simulate_sampled_robot([1.0, 0.0, 0.0], 1.0, 0.1, position_noise=-0.1)


def test_path_gap():
    line = np.array([[0.0, 1.0, 2.0], [0.0, 0.0, 0.0]])
    assert np.isclose(path_gap(np.array([[0.5, 1.5, 2.5], [0.1, -0.2, 0.0]]), line), 0.5)
    assert path_gap(line, line) == 0.0
    with pytest.raises(ValueError, match="at least two finite points"):
        path_gap(line, np.array([[0.0], [0.0]]))


def test_solver_options_are_forwarded_and_checked():
    loose = simulate_robot([-1.0, 0.5, 0.0], 5.0, solver_options={"method": "RK45", "rtol": 1e-5})
    assert loose.method == "RK45" and loose.ok
    with pytest.raises(ValueError, match="unknown key 'tolerance'; allowed: method"):
        simulate_robot([-1.0, 0.5, 0.0], 5.0, solver_options={"tolerance": 1e-5})
