"""Root finders on functions known by their logarithm (aeroflut.numerics.roots), on
synthetic entire functions whose zeros are known exactly.

Each f is real on the real axis: real zeros, conjugate pairs, and an exponential factor
``exp(k z^2)`` as the static determinant of a stiff operator has."""

import numpy as np
import pytest

from aeroflut.numerics.roots import (
    bracketed_real_root,
    bracketed_real_roots,
    first_real_root,
    real_value,
    secant_log,
    secant_log_batch,
)
from tests.helpers import log_f

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


def test_a_bracket_spanning_thousands_of_decades_finds_its_root():
    """f = (x - 0.3) exp(3000 x) on [0, 1]: |f(0)| / |f(1)| = e^-3000. Taken relative to
    the large end, f(0) underflows to zero, which used to be returned as the root."""
    logf = lambda x: log_f((0.3,))(x) + 3000 * np.asarray(x)  # noqa: E731
    root = bracketed_real_roots(logf, [0.0], [1.0])[0]
    assert root == pytest.approx(0.3, rel=1e-14)
    assert bracketed_real_root(lambda x: complex(logf(x)), 0.0, 1.0) == pytest.approx(0.3,
                                                                                   rel=1e-14)
    with pytest.raises(ValueError, match="no sign change"):
        bracketed_real_roots(logf, [0.5], [1.0])


def test_a_hump_between_the_ends_neither_overflows_nor_misleads():
    """f = (x - 0.3) exp(-3000 (x - 0.5)^2): e^750 above both ends inside the bracket;
    the product of two such values overflowed (a RuntimeWarning on stderr)."""
    logf = lambda x: log_f((0.3,))(x) - 3000 * (np.asarray(x) - 0.5) ** 2  # noqa: E731
    assert bracketed_real_roots(logf, [0.0], [1.0])[0] == pytest.approx(0.3, rel=1e-14)


@pytest.mark.parametrize(("real", "pairs", "first"), [
    ((1.0, 1.0005, 3.0), (), 1.0),  # a close pair, one scan step would hold both
    ((3.0,), (1.0 + 1e-4j,), 3.0),  # just past a fold: the pair left the axis
    ((2.0, 2.0 + 1e-7, 0.4), (2.0 + 0.3j,), 0.4),
    ((), (0.5 + 0.01j, 1.5 + 0.2j), None),  # complex pairs only: no real zero
])
@pytest.mark.parametrize("growth", [0.0, 30.0])
def test_first_real_root_is_certified(real, pairs, first, growth):
    res = first_real_root(log_f(real, pairs, growth), 0.0, 3.5, aspect=0.1)
    assert res.verified, res.reason
    if first is None:
        assert res.root is None
    else:
        assert res.root == pytest.approx(first, rel=1e-12)


def test_a_known_root_is_returned_as_given_once_certified():
    res = first_real_root(log_f((1.3, 2.5)), 0.0, 1.35, known=1.3 + 1e-15)
    assert res.verified and res.root == 1.3 + 1e-15 and res.contours == 1


def test_a_double_root_is_reported_but_not_verified():
    """(z - 1)^2: a fold exactly; a double root cannot be told from a close pair."""
    res = first_real_root(log_f((1.0, 1.0, 3.0)), 0.0, 3.5, aspect=0.1)
    assert not res.verified and "double root" in res.reason
    assert res.root == pytest.approx(1.0, rel=1e-6)


def test_an_unresolved_count_says_so():
    res = first_real_root(log_f((), (1.0 + 0.01j,), growth=5e4), 0.0, 3.5, aspect=0.1,
                          max_evaluations=50, known=3.0)
    assert not res.verified and res.root == 3.0 and "not counted" in res.reason


def _log_poly(roots):
    """log of prod (z - r_i): a function with known zeros, known by its log."""
    roots = np.asarray(roots, dtype=complex)

    def logf(z):
        with np.errstate(divide="ignore"):  # a secant may land on a root exactly
            return np.sum(np.log(np.asarray(z, dtype=complex)[..., None] - roots), axis=-1)

    return logf


def test_secant_finds_complex_roots_from_nearby_starts():
    r = np.array([2.0 + 1.0j, -1.0 + 0.5j, 3.0 - 2.0j])
    logf = _log_poly(r)
    for root in r:
        p, it, ok = secant_log(lambda z: complex(logf(z)), root * 1.05, root * 1.06)
        assert ok and abs(p - root) < 1e-12 * abs(root) and it < 20
    p, ok = secant_log_batch(logf, r * 1.05, r * 1.06, rtol=1e-13)
    assert ok.all() and np.abs(p - r).max() < 1e-12 * np.abs(r).max()


def test_secant_survives_a_huge_magnitude():
    """f = e^1000 exp(2 z) (z - 1): f itself overflows, its log does not."""
    def logf(z):
        with np.errstate(divide="ignore"):
            return 1000 + 2 * z + np.log(np.asarray(z, dtype=complex) - 1)

    p, _, ok = secant_log(lambda z: complex(logf(z)), 1.2, 1.19)
    assert ok and p == pytest.approx(1.0, abs=1e-12)


def test_real_value_keeps_the_sign():
    L = np.log(np.array([-3.0, 2.0, -1e-300], dtype=complex)) + 500
    v = real_value(L, 500.0)
    assert np.array_equal(np.sign(v), [-1, 1, -1]) and v[0] == pytest.approx(-3.0)


def test_bracketed_real_root_is_brent_accurate():
    logf = _log_poly([0.3, 2.0])
    x = bracketed_real_root(lambda z: complex(logf(z)), 0.0, 1.0)
    assert x == pytest.approx(0.3, abs=4e-16)
    with pytest.raises(ValueError, match="no sign change"):
        bracketed_real_root(lambda z: complex(logf(z)), 0.5, 1.5)


def test_batched_real_roots_equal_brent():
    from scipy.optimize import brentq

    # a real f of huge magnitude known by its log: f = exp(50 x) cos(x)
    def logf(x):
        return 50 * np.asarray(x) + np.log(np.cos(np.asarray(x)).astype(complex))

    a = np.array([1.0, 4.0, 7.5])
    b = np.array([2.0, 5.0, 8.0])
    roots = bracketed_real_roots(logf, a, b)
    ref = [brentq(np.cos, lo, hi, xtol=1e-15) for lo, hi in zip(a, b, strict=True)]
    assert np.allclose(roots, ref, rtol=1e-15, atol=0)
    assert np.allclose(roots, np.pi * np.array([0.5, 1.5, 2.5]), rtol=1e-15, atol=0)
    with pytest.raises(ValueError, match="no sign change"):
        bracketed_real_roots(logf, np.array([2.0]), np.array([3.0]))




def test_a_secant_step_that_rounds_onto_the_last_iterate_closes_the_bracket():
    """f(x) = (x - 1) - d, its root 1 + d between two doubles: the first secant lands on
    the double next to it, where f is a rounding error, and the next step rounds onto
    that iterate. The point half the tolerance beyond it closes the bracket: the root to
    the tolerance in 4 evaluations (the midpoint took 5 here; on the Goland wing with
    warping restraint its bracket's far end was then halved towards the root, 40
    evaluations for one frequency, tests/validation/test_limits.py)."""
    from aeroflut.numerics.roots import bracketed_real_roots

    d = 3e-16
    calls = []

    def logf(x):
        x = np.asarray(x, dtype=float)
        calls.append(x.size)
        return np.log(((x - 1.0) - d).astype(complex))

    (root,) = bracketed_real_roots(logf, [0.0], [2.0])
    assert abs(root - (1.0 + d)) <= 4 * np.finfo(float).eps
    assert sum(calls) <= 4
