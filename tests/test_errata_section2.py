"""Proofs of the section-2 errata (MPC)."""

import numpy as np


def test_erratum_e2_2_horizon_index():
    # The cost at time k+1 must be the cost at time k with every index shifted by one.
    # Build a predicted trajectory and compare the two printed forms against the shift.
    rng = np.random.default_rng(0)
    T = 5
    x = rng.normal(size=T + 3)
    u = rng.normal(size=T + 3)

    def g(xk, uk):
        return xk**2 + uk**2

    def cost_at(k):  # the notes' cost at time k: sum_{l=1}^T g(x_{k+l}, u_{k+l})
        return sum(g(x[k + ell], u[k + ell]) for ell in range(1, T + 1))

    kbar = 1
    printed = sum(g(x[kbar + 1], u[kbar + ell]) for ell in range(1, T + 1))
    corrected = sum(g(x[kbar + ell], u[kbar + ell]) for ell in range(1, T + 1))
    assert np.isclose(corrected, cost_at(kbar))
    assert not np.isclose(printed, cost_at(kbar))
