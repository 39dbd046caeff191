import control
import numpy as np
import pytest

from nlctrl_helpers.course.nb01_beyond_nominal.cascade import (
    CascadeGains,
    PIDGains,
    bandwidths,
    critical_outer_gain,
    pid_for_bandwidth,
    vehicle_loop,
)

T = np.linspace(0.0, 20.0, 2001)
Z = np.zeros_like(T)


def _run(loop, r=Z, w=Z):
    return control.forced_response(loop, T, np.vstack([r, w, Z, Z, Z])).outputs


def test_pid_design_places_a_triple_pole():
    g = pid_for_bandwidth(3.0, mass=2.0, drag=0.5)
    # without lag and derivative filter: m s^3 + (c + kd) s^2 + kp s + ki = m (s + 3)^3
    assert np.allclose(np.roots([2.0, 0.5 + g.kd, g.kp, g.ki]), -3.0, atol=1e-4)


def test_cascade_poles_match_hand_derived_polynomial():
    # no lag: F = (kv + kiv/s)(kp (r - p) - v), m p'' + c p' = F
    # => s (m s^2 + c s) + (kv s + kiv)(kp + s) = 0
    m, c, kv, kiv, kp = 2.0, 0.5, 20.0, 40.0, 2.0
    poly = np.polyadd([m, c, 0.0, 0.0], np.polymul([kv, kiv], [1.0, kp]))
    loop = vehicle_loop("cascade", CascadeGains(kv, kiv, kp), actuator_lag=0.0)
    assert np.allclose(
        np.sort_complex(np.linalg.eigvals(loop.A)), np.sort_complex(np.roots(poly)), atol=1e-8
    )


@pytest.mark.parametrize("structure", ["single", "cascade"])
def test_both_loops_track_steps_and_reject_constant_force(structure):
    gains = pid_for_bandwidth(5.0) if structure == "single" else CascadeGains(50.0, 100.0, 2.0)
    loop = vehicle_loop(structure, gains)
    p = _run(loop, r=np.ones_like(T))[0]
    assert np.isclose(p[-1], 1.0, atol=1e-4)
    p_w = _run(loop, w=np.ones_like(T))[0]
    assert abs(p_w[-1]) < 1e-4  # integral action removes a constant wind force


def test_cascade_rejects_a_force_disturbance_better_at_equal_reference_speed():
    single = vehicle_loop("single", pid_for_bandwidth(5.0))
    cascade = vehicle_loop("cascade", CascadeGains(50.0, 100.0, 2.0))
    rise = [T[np.argmax(_run(loop, r=np.ones_like(T))[0] > 0.9)] for loop in (single, cascade)]
    assert abs(rise[0] - rise[1]) < 0.15
    w = np.where((T > 2) & (T < 4), 1.0, 0.0)
    peaks = [np.abs(_run(loop, w=w)[0]).max() for loop in (single, cascade)]
    assert peaks[1] < peaks[0]
    # the single loop differentiates the noisy position: much larger noise in the force
    rng = np.random.default_rng(0)
    n_p = 0.002 * rng.standard_normal(T.size)
    U = np.vstack([Z, Z, Z, n_p, Z])
    u_rms = [np.std(control.forced_response(L, T, U).outputs[2]) for L in (single, cascade)]
    assert u_rms[0] > 3 * u_rms[1]


def test_feedforward_with_exact_lag_inverse_cancels_the_wind():
    loop = vehicle_loop("cascade", CascadeGains(50.0, 100.0, 2.0), feedforward_tau=1e-3)
    w = np.where(T > 1, 1.0 - np.cos(T - 1), 0.0)  # smooth start
    U = np.vstack([Z, w, w, Z, Z])
    p = control.forced_response(loop, T, U).outputs[0]
    p0 = _run(vehicle_loop("cascade", CascadeGains(50.0, 100.0, 2.0)), w=w)[0]
    assert np.abs(p).max() < 0.01 * np.abs(p0).max()


def test_separation_and_critical_gain():
    b = bandwidths(CascadeGains(50.0, 100.0, 2.0))
    assert b["ratio"] > 5
    kc = critical_outer_gain(50.0, 100.0)
    poles = [
        np.max(np.linalg.eigvals(vehicle_loop("cascade", CascadeGains(50.0, 100.0, k)).A).real)
        for k in (0.99 * kc, 1.01 * kc)
    ]
    assert poles[0] < 0 < poles[1]
    # outer loop faster than inner: separation lost before instability
    assert bandwidths(CascadeGains(50.0, 100.0, 0.8 * kc))["ratio"] < 2


def test_without_lag_no_outer_gain_destabilises_a_p_inner_loop():
    assert critical_outer_gain(20.0, 0.0, actuator_lag=0.0) == float("inf")


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: vehicle_loop("double", CascadeGains(1, 1, 1)), "structure"),
        (lambda: vehicle_loop("single", CascadeGains(1, 1, 1)), "PIDGains"),
        (lambda: vehicle_loop("single", PIDGains(1, 0, 1)), "ki > 0"),
        (lambda: CascadeGains(0.0, 1.0, 1.0), "kv"),
        (lambda: PIDGains(1.0, 1.0, 1.0, tf=0.0), "tf"),
        (lambda: pid_for_bandwidth(0.01), "omega"),
    ],
)
def test_bad_arguments_raise(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def _reference_loop(structure, gains, feedforward_tau=None, lag=0.05):
    """The same loop assembled by python-control's interconnect (independent of the hand build)."""
    from nlctrl_helpers.course.nb01_beyond_nominal.disturbances import vehicle_plant

    plant = vehicle_plant(2.0, 0.5, lag)
    blocks = [
        plant,
        control.summing_junction(inputs=["p", "n_p"], output="p_m", name="ps"),
        control.summing_junction(inputs=["v", "n_v"], output="v_m", name="vs"),
        control.summing_junction(inputs=["r", "-p_m"], output="e_p", name="err"),
    ]
    if structure == "single":
        s = control.tf("s")
        pd = gains.kp + gains.kd * s / (gains.tf * s + 1)
        blocks += [
            control.tf2ss(control.tf([gains.ki], [1.0, 0.0]), inputs="e_p", outputs="u_i"),
            control.tf2ss(control.tf(pd), inputs="p_m", outputs="u_pd"),
            control.summing_junction(inputs=["u_i", "-u_pd"], output="u_fb"),
        ]
    else:
        blocks += [
            control.ss([], [], [], [[gains.kp]], inputs="e_p", outputs="v_ref"),
            control.summing_junction(inputs=["v_ref", "-v_m"], output="e_v"),
            control.tf2ss(
                control.tf([gains.kv, gains.kiv], [1.0, 0.0]), inputs="e_v", outputs="u_fb"
            ),
        ]
    Q = control.tf([lag, 1.0], [feedforward_tau, 1.0]) if feedforward_tau else control.tf(0, 1)
    blocks += [
        control.tf2ss(-Q, inputs="w_m", outputs="u_ff"),
        control.summing_junction(inputs=["u_fb", "u_ff"], output="F_cmd"),
    ]
    return control.interconnect(
        blocks,
        inplist=["r", "w", "w_m", "n_p", "n_v"],
        outlist=["p", "v", "F_cmd"],
        ignore_outputs=["v_m"] if structure == "single" else [],
    )


@pytest.mark.parametrize(
    "structure, gains, tau",
    [
        ("single", pid_for_bandwidth(5.0), None),
        ("single", pid_for_bandwidth(3.0), 0.02),
        ("cascade", CascadeGains(50.0, 100.0, 2.0), None),
        ("cascade", CascadeGains(20.0, 40.0, 6.0), 0.05),
    ],
)
def test_hand_built_loop_matches_interconnect(structure, gains, tau):
    mine = vehicle_loop(structure, gains, feedforward_tau=tau)
    ref = _reference_loop(structure, gains, tau)
    for w in (0.3, 2.0, 15.0):
        assert np.allclose(mine(1j * w), ref(1j * w), rtol=1e-9, atol=1e-12)
    assert np.allclose(
        np.sort_complex(np.linalg.eigvals(mine.A)),
        np.sort_complex(np.linalg.eigvals(ref.A)),
        atol=1e-8,
    )
