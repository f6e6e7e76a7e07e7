"""The divergence search's parts (`solvers.divergence`): the growth divided out of the
static determinant before its certificate."""

import numpy as np

from aeroflut.solvers.divergence import _without_growth


def test_growth_fitted_without_a_known_zero_is_exact():
    """``F = (x - r) exp(Q)``, Q a real quadratic: with r left out of the fit, the fitted
    growth is Q itself (three points fix it), so ``G / (z - r)`` is 1 everywhere, also off
    the real axis and next to r; fitted with the zero in, it is not."""
    r = 1.3
    q = np.array([0.7, -2.0, 5.0])  # Q(x) = q0 + q1 x + q2 x^2

    def F(z):
        z = np.asarray(z, dtype=complex)
        return np.log(z - r) + q[0] + q[1] * z + q[2] * z * z

    pts = np.array([0.0, 1.28, 1.33])  # 0 and a bracket's ends around r
    G, LG = _without_growth(F, pts, F(pts), zeros=[r])
    z = np.array([0.3 + 0.05j, 1.3 + 0.01j, 1.31, 1.0 - 0.1j])
    np.testing.assert_allclose(G(z) - np.log(z - r), 0.0, atol=1e-12)
    np.testing.assert_allclose(LG - np.log((pts - r).astype(complex)), 0.0, atol=1e-12)
    G0, _ = _without_growth(F, pts, F(pts))
    assert np.max(np.abs((G0(z) - np.log(z - r)).real)) > 0.5
