import numpy as np
import pytest

from nlctrl_helpers.core.simulation import iterate_map
from nlctrl_helpers.course.nb07_visual_servoing.camera_pose import Pose
from nlctrl_helpers.course.nb07_visual_servoing.servoing import (
    check_gamma,
    decrease_term,
    linear_feature_model,
    noise_floor,
    notes_best_gamma,
    pinv_control,
    range_projector,
    simulate_servo,
    stable_gamma_limit,
    target_points,
)
from nlctrl_helpers.course.nb07_visual_servoing.spherical_camera import image_jacobian, project

DIRECTION = (np.array([0.3, -0.2, -0.4]), np.array([0.2, -0.3, 0.8]))


def start(scale):
    return Pose.identity().moved(scale * DIRECTION[0], scale * DIRECTION[1])


def test_decrease_term_identity_for_the_pinv_law():
    rng = np.random.default_rng(0)
    for n, gamma in [(3, 0.3), (4, 1.0), (7, 1.8)]:
        L = rng.normal(size=(2 * n, 6))
        e = rng.normal(size=2 * n)
        u = pinv_control(L, e, gamma, 0.05)
        Pi = range_projector(L)
        expected = -gamma * (2 - gamma) * np.linalg.norm(Pi @ e) ** 2
        assert np.isclose(decrease_term(L, u, e, 0.05), expected)
        # and it is the true one-step change of V for the linear model
        e_next = e + L @ u * 0.05
        assert np.isclose(e_next @ e_next - e @ e, expected)


def test_notes_best_gamma_is_one_and_the_general_minimiser():
    rng = np.random.default_rng(1)
    L = rng.normal(size=(10, 6))
    e = rng.normal(size=10)
    assert np.isclose(notes_best_gamma(L, e), 1.0)
    L_true = L * np.r_[np.full(3, 0.6), np.ones(3)]  # ranges misestimated
    g_star = notes_best_gamma(L, e, L_true)
    grid = np.linspace(0.01, 3, 3001)
    d = -L_true @ np.linalg.pinv(L) @ e
    values = [(g * d) @ (g * d + 2 * e) for g in grid]
    assert abs(grid[int(np.argmin(values))] - g_star) < 2e-3
    e_null = (np.eye(10) - range_projector(L)) @ e
    assert np.isnan(notes_best_gamma(L, e_null))


def test_linear_model_contracts_the_range_part_only():
    L = image_jacobian(*project(target_points(4)))
    Pi = range_projector(L)
    system = linear_feature_model(L)
    e0 = np.linspace(-0.3, 0.4, 8)
    tr = iterate_map(system, e0, 40, {"gamma": 0.5})
    assert tr.ok
    M = np.eye(8) - 0.5 * Pi
    assert np.allclose(tr.x[:, 5], np.linalg.matrix_power(M, 5) @ e0)
    assert np.allclose(tr.x[:, -1], (np.eye(8) - Pi) @ e0, atol=1e-10)  # what is left
    assert np.linalg.norm(tr.x[:, -1]) > 1e-3
    # square invertible L: e_k = (1 - gamma)^k e0; gamma = 1 is dead-beat, past 2 diverges
    L3 = image_jacobian(*project(target_points(3)))
    sys3 = linear_feature_model(L3)
    e3 = np.linspace(0.1, 0.6, 6)
    for gamma in (0.5, 1.0, 1.9, 2.2):
        x = iterate_map(sys3, e3, 10, {"gamma": gamma}).x
        assert np.allclose(x[:, 10], (1 - gamma) ** 10 * e3, atol=1e-10)
    assert iterate_map(sys3, e3, 500, {"gamma": 2.2}).status == "escaped"


def test_stable_gamma_limit_with_misestimated_ranges():
    s, r = project(target_points(4))
    L = image_jacobian(s, r)
    for kappa in (0.5, 1.0, 1.6, 3.0):
        L_hat = image_jacobian(s, kappa * r)
        M = L @ np.linalg.pinv(L_hat)
        # on range(L) the loop acts like I - gamma L_hat^+ L (6 x 6); outside it, M = 0
        assert np.allclose(M @ (np.eye(8) - range_projector(L)), 0, atol=1e-10)
        limit = stable_gamma_limit(kappa)
        for gamma, stable in ((0.98 * limit, True), (1.02 * limit, False)):
            eig = np.linalg.eigvals(np.eye(6) - gamma * np.linalg.pinv(L_hat) @ L)
            assert (np.max(np.abs(eig)) < 1) == stable


def test_small_error_converges_to_the_reference_pose():
    run = simulate_servo(target_points(4), start(0.3), gamma=0.5, n_steps=60)
    assert run.ok, run.message
    assert run.final_error < 1e-10
    assert run.position_error[-1] < 1e-9 and run.rotation_error[-1] < 1e-9
    assert np.all(run.dV < 1e-15)  # V decreases at every step
    # asymptotic rate |1 - gamma| of the linear model
    ratio = run.error_norm[16:31] / run.error_norm[15:30]
    assert run.error_norm[30] > 1e-12 and np.allclose(ratio, 0.5, atol=1e-3)


def test_gamma_one_converges_quadratically():
    run = simulate_servo(target_points(4), start(0.5), gamma=1.0, n_steps=8)
    e = run.error_norm
    k = np.flatnonzero((e[:-1] > 1e-7) & (e[:-1] < 0.2))
    assert k.size >= 2
    assert np.all(e[k + 1] <= 5.0 * e[k] ** 2)


def test_pose_errors_match_the_pose_distance_and_resolve_tiny_angles():
    P = target_points(4)
    run = simulate_servo(P, start(0.5), gamma=0.5, n_steps=60)
    for k in (0, 3, 10):
        pose = Pose(run.R[k], run.c[:, k])
        distance, angle = Pose.identity().distance(pose)
        assert np.isclose(run.position_error[k], distance, rtol=1e-12)
        assert np.isclose(run.rotation_error[k], angle, rtol=1e-9)
    # the arccos form cannot go below ~1.5e-8 rad; the chordal form follows the convergence
    assert run.rotation_error[-1] < 1e-13


def test_lookahead_grids_and_noise_blocks_reproduce_the_per_step_computation():
    from nlctrl_helpers.course.nb07_visual_servoing.servoing import _lookahead_grids

    h = 1.999 / 24
    coarse, fine = _lookahead_grids(1.999)
    assert np.array_equal(coarse, np.linspace(h, 1.999, 24))
    for i in (0, 11, 23):
        expected = np.clip(np.linspace(coarse[i] - h, coarse[i] + h, 21), 1.999 / 240, 1.999)
        assert np.array_equal(fine[i], expected)
    # noise drawn in blocks: the same numbers as one standard_normal(2N) per step
    rng = np.random.default_rng(5)
    per_step = np.concatenate([rng.standard_normal(8) for _ in range(300)])
    rng = np.random.default_rng(5)
    blocks = np.concatenate([rng.standard_normal((256, 8)).ravel(), rng.standard_normal(44 * 8)])
    assert np.array_equal(per_step, blocks)


def test_dT_only_scales_time_without_limits_but_not_with_them():
    a = simulate_servo(target_points(4), start(0.6), gamma=0.7, dT=0.1, n_steps=30)
    b = simulate_servo(target_points(4), start(0.6), gamma=0.7, dT=0.02, n_steps=30)
    assert np.allclose(a.s, b.s) and np.allclose(a.u[:, :-1] * 0.1, b.u[:, :-1] * 0.02)
    c = simulate_servo(
        target_points(4), start(0.6), gamma=0.7, dT=0.02, n_steps=30, max_speed=0.5, max_rate=0.5
    )
    speed = np.linalg.norm(c.u[:3, :-1], axis=0)
    assert speed.max() <= 0.5 + 1e-12
    assert not np.allclose(c.s, b.s)
    assert np.all(c.gamma[:-1] <= 0.7 + 1e-12) and c.gamma[0] < 0.7


def test_past_two_diverges_and_ends_honestly():
    run = simulate_servo(target_points(4), start(0.2), gamma=2.3, n_steps=200, allow_unstable=True)
    assert run.status == "escaped"
    assert "running away" in run.message or "valid region" in run.message
    assert np.isnan(run.V[-1]) and np.isfinite(run.V[0])
    assert run.error_norm[run.last] > run.error_norm[0]


def test_large_error_breaks_fixed_gain_but_lookahead_copes():
    P = target_points(4)
    fixed = simulate_servo(P, start(1.25), gamma=1.0, n_steps=60)
    assert fixed.status == "escaped"
    assert np.nanmax(fixed.dV) > 0  # V increased: the local guarantee no longer holds
    look = simulate_servo(P, start(1.25), gamma=1.0, n_steps=60, gamma_rule="lookahead")
    assert look.ok and look.final_error < 1e-9 and look.position_error[-1] < 1e-8
    assert np.all(look.gamma[:-1] > 0) and np.all(look.gamma[:-1] <= 1.0)
    assert look.gamma[0] < 0.5  # it starts cautiously
    notes = simulate_servo(P, start(0.3), gamma=1.5, n_steps=5, gamma_rule="notes")
    assert np.allclose(notes.gamma[:-1], 1.0)


def test_three_points_can_converge_to_a_wrong_pose():
    run = simulate_servo(
        target_points(3), start(0.75), gamma=0.5, n_steps=120, gamma_rule="lookahead"
    )
    assert run.ok and run.final_error < 1e-9  # the features match ...
    assert run.position_error[-1] > 0.05  # ... but the camera is elsewhere (P3P ambiguity)


def test_unwrapped_longitude_error_is_a_pitfall():
    P = target_points(4)
    turn = Pose.identity().moved([0.0, 0.0, 0.0], [0.0, 0.0, 0.5])
    good = simulate_servo(P, turn, gamma=0.5, n_steps=60)
    assert good.ok and good.final_error < 1e-10
    bad = simulate_servo(P, turn, gamma=0.5, n_steps=60, wrap=False)
    assert bad.error_norm[0] > 5.0 > good.error_norm[0]  # a 2 pi jump in one longitude
    assert not (bad.ok and bad.final_error < 1e-6)


def test_noise_floor_matches_the_linear_prediction():
    sigma, gamma = 1e-3, 0.5
    run = simulate_servo(
        target_points(4), Pose.identity(), gamma=gamma, n_steps=4000, noise_std=sigma, seed=3
    )
    assert run.ok
    measured = np.mean(run.V[200:])
    assert np.isclose(measured, noise_floor(gamma, sigma), rtol=0.15)
    assert noise_floor(1.5, sigma) / noise_floor(0.5, sigma) == pytest.approx(9.0)


def test_wrong_range_estimate_shrinks_the_stable_gains():
    P = target_points(4)
    ok = simulate_servo(P, start(0.1), gamma=1.2, n_steps=80, range_scale=1.5)
    assert ok.ok and ok.final_error < 1e-8
    bad = simulate_servo(P, start(0.1), gamma=1.5, n_steps=80, range_scale=1.5)
    assert bad.status == "escaped" or bad.final_error > bad.error_norm[0]


def test_statuses_for_each_way_of_failing():
    P = target_points(4)
    near_pole = simulate_servo(
        P, Pose.identity().moved([0.45, 0.2, 0.0], [0, 0, 0]), n_steps=5, pole_margin=0.2
    )
    assert near_pole.status == "escaped" and "pole" in near_pole.message
    fov = simulate_servo(P, start(0.3), n_steps=5, max_colatitude=0.3)
    assert fov.status == "escaped" and "field of view" in fov.message
    close = simulate_servo(P, Pose.identity().moved([0, 0, 0.3], [0, 0, 0]), min_range=0.95)
    assert close.status == "escaped" and "reached the camera" in close.message
    singular = simulate_servo(P, start(0.3), n_steps=5, max_cond=2.0)
    assert singular.status == "escaped" and "singular" in singular.message
    budget = simulate_servo(P, start(0.3), n_steps=100_000, max_wall=0.02)
    assert budget.status == "budget" and 0 < budget.n_steps < 100_000
    two = simulate_servo(target_points(2), start(0.1), n_steps=3)  # 4 x 6: rank 4 at most
    assert two.status in ("ok", "escaped")


def test_bad_input_raises_clear_errors():
    P = target_points(4)
    with pytest.raises(ValueError, match=r"gamma must be in \(0, 2\), got 2 .*allow_unstable"):
        check_gamma(2.0)
    with pytest.raises(ValueError, match=r"gamma must be in \(0, 4\]"):
        check_gamma(4.5, allow_unstable=True)
    with pytest.raises(ValueError, match=r"gamma must be in \(0, 2\)"):
        simulate_servo(P, Pose.identity(), gamma=0.0)
    with pytest.raises(ValueError, match=r"dT must be in \(0, inf\)"):
        simulate_servo(P, Pose.identity(), dT=-1.0)
    with pytest.raises(ValueError, match=r"points_world must have shape \(3, N\)"):
        simulate_servo(P.T, Pose.identity())
    with pytest.raises(ValueError, match="pose0 must be a Pose"):
        simulate_servo(P, np.eye(4))
    with pytest.raises(ValueError, match="gamma_rule must be one of"):
        simulate_servo(P, Pose.identity(), gamma_rule="best")
    with pytest.raises(ValueError, match="pose_star: points_cam"):
        simulate_servo(P, Pose.identity(), pose_star=Pose(np.eye(3), P[:, 0]))
    with pytest.raises(ValueError, match=r"L must have shape \(2N, 6\)"):
        pinv_control(np.eye(4), np.ones(4), 0.5, 0.1)
    with pytest.raises(ValueError, match=r"e must have shape \(8,\)"):
        pinv_control(np.ones((8, 6)), np.ones(6), 0.5, 0.1)
    with pytest.raises(ValueError, match=r"n_points must be an integer in \[1, 12\]"):
        target_points(2.5)
    with pytest.raises(ValueError, match=r"range_scale must be in \(0, inf\)"):
        stable_gamma_limit(0.0)
    with pytest.raises(ValueError, match=r"noise_std must be in \[0, 0.5\]"):
        simulate_servo(P, Pose.identity(), noise_std=-0.1)
