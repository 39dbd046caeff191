import numpy as np
import pytest

from nlctrl_helpers.course.nb02_optimisation_mpc.discrete_plants import (
    inverted_pendulum,
    spring_chain,
)


def test_pendulum_step_is_one_euler_step():
    pend = inverted_pendulum(dt=0.05)
    x = np.array([0.3, -0.2])
    got = pend.numeric_rhs()(0, x, u=[0.7], p={"a": 9.0, "c": 0.2, "b": 2.0})
    want = x + 0.05 * np.array([x[1], 9.0 * np.sin(x[0]) - 0.2 * x[1] + 2.0 * 0.7])
    assert np.allclose(got, want)
    A, B = pend.linearize([0.0, 0.0], params={"a": 9.0, "c": 0.2})
    assert np.allclose(A, [[1.0, 0.05], [0.45, 0.99]]) and np.allclose(B, [[0.0], [0.05]])
    # upright is unstable: an eigenvalue of the linearisation outside the unit circle
    assert np.max(np.abs(np.linalg.eigvals(A))) > 1


def test_chain_forces_by_hand():
    chain = spring_chain(2, dt=0.1)
    p1, p2, v1, v2, u = 0.1, 0.3, -0.2, 0.4, 0.5
    k, kap, d = 1.0, 0.5, 0.1
    f1 = -(k * p1 + kap * p1**3) - d * v1 + (k * (p2 - p1) + kap * (p2 - p1) ** 3)
    f2 = -(k * (p2 - p1) + kap * (p2 - p1) ** 3) - d * v2 + u
    got = chain.numeric_rhs()(0, [p1, p2, v1, v2], u=[u])
    assert np.allclose(got, [p1 + 0.1 * v1, p2 + 0.1 * v2, v1 + 0.1 * f1, v2 + 0.1 * f2])
    assert chain.n_states == 4 and chain.parameter("k_s").default == 1.0


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_chain_rejects_bad_size(bad):
    with pytest.raises(ValueError, match="n_masses must be an integer >= 1"):
        spring_chain(bad)


def test_bad_sampling_period():
    with pytest.raises(ValueError, match=r"dt must be in \(0, 0.5\]"):
        inverted_pendulum(dt=0.0)
    with pytest.raises(ValueError, match=r"dt must be in \(0, 0.5\]"):
        spring_chain(2, dt=1.0)
