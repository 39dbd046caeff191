import numpy as np
import pytest

from nlctrl_helpers.course.nb04_lyapunov.discrete_stability import check_norm_argument, power_norms


@pytest.mark.parametrize(
    ("A", "normal", "holds"),
    [
        (np.diag([0.5, -0.9]), True, True),
        (0.8 * np.array([[np.cos(1.0), -np.sin(1.0)], [np.sin(1.0), np.cos(1.0)]]), True, True),
        (np.array([[0.3, 0.2], [0.2, 0.6]]), True, True),  # symmetric
        (np.array([[0.5, 4.0], [0.0, 0.5]]), False, False),
        (np.array([[0.0, 1.0], [-0.24, 1.0]]), False, False),  # companion, eig 0.4, 0.6
        (np.array([[0.9, 0.5, 0.0], [0.0, 0.9, 0.5], [0.0, 0.0, 0.9]]), False, False),
    ],
)
def test_norm_argument_holds_exactly_for_normal_matrices(A, normal, holds):
    res = check_norm_argument(A)
    assert res.normal is normal and res.argument_holds is holds
    assert np.isclose(res.spectral_radius, max(abs(np.linalg.eigvals(A))))
    assert res.max_step_ratio <= res.induced_norm * (1 + 1e-12)
    assert res.quadratic_decreases  # V = x'Px always decreases when lambda_A < 1
    assert np.allclose(A.T @ res.P @ A - res.P, -np.eye(A.shape[0]))


def test_unstable_matrix_has_no_P():
    res = check_norm_argument(np.array([[1.1, 0.0], [0.0, 0.5]]))
    assert res.P is None and res.quadratic_decreases is None


def test_power_norms_and_peak_growth():
    A = np.array([[0.5, 4.0], [0.0, 0.5]])
    pn = power_norms(A, 10)
    assert np.allclose(pn, [np.linalg.norm(np.linalg.matrix_power(A, k), 2) for k in range(11)])
    assert check_norm_argument(A, n_steps=10).peak_growth == pytest.approx(pn.max())
    with pytest.raises(ValueError, match="A must be a square matrix"):
        power_norms(np.ones((2, 3)))
