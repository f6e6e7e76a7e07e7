"""Root finders and zero counts on functions known by their logarithm (aeroflut.numerics.
roots), on synthetic entire functions whose zeros are known exactly.

Each f is real on the real axis: real zeros, conjugate pairs, and an exponential factor
``exp(k z^2)`` as the static determinant of a stiff operator has."""

import numpy as np
import pytest

from aeroflut.numerics.roots import (
    bracketed_real_root,
    bracketed_real_roots,
    count_zeros,
    count_zeros_deflated,
    count_zeros_even_deflated,
    count_zeros_real,
    first_real_root,
    real_sign,
    real_value,
    secant_log,
    secant_log_batch,
)

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


def log_f(real=(), pairs=(), growth=0.0):
    """log of ``exp(growth z^2) prod (z - r) prod (z - p)(z - conj p)`` [-]."""

    def logf(z):
        z = np.asarray(z, dtype=complex)
        out = growth * z * z
        with np.errstate(divide="ignore"):  # log 0 = -inf: a point exactly on a zero
            for r in real:
                out = out + np.log(z - r)
            for p in pairs:
                out = out + np.log(z - p) + np.log(z - np.conj(p))
        return out

    return logf


def test_real_sign_is_exact_at_any_magnitude():
    L = np.array([1e5 + 0j, -1e5 + np.pi * 1j, 3 + 2 * np.pi * 1j, -np.inf + 0j])
    assert list(real_sign(L)) == [1.0, -1.0, 1.0, 0.0]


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


@pytest.mark.parametrize(("real", "pairs"), [
    ((1.0, 1.0005, 3.0), ()),
    ((3.0,), (1.0 + 1e-4j, 2.0 + 0.05j)),
    ((), (0.5 + 0.01j, 1.5 + 0.2j, 2.5 + 1j)),
])
def test_count_on_the_upper_half_equals_the_closed_contour(real, pairs):
    f = log_f(real, pairs, growth=2.0)
    inside = lambda z, aspect: ((z.real - 2) / 2) ** 2 + (z.imag / (2 * aspect)) ** 2 < 1  # noqa: E731
    for aspect in (0.5, 0.1):
        expected = sum(inside(np.complex128(r), aspect) for r in real) + 2 * sum(
            inside(np.complex128(p), aspect) for p in pairs)
        assert count_zeros_real(f, 0.0, 4.0, aspect=aspect) == expected
        assert count_zeros(f, 0.0, 4.0, aspect=aspect, n=256) == expected


def _sine_log(z):
    """log of ``sin(z)``, entire with the zeros k pi and an exponential growth off the axis
    (the phase along the top of a long ellipse turns as ``-Re z``) [-]."""
    z = np.asarray(z, dtype=complex)
    return np.log(np.sin(z))


@pytest.mark.parametrize(("zeros", "left"), [
    ((0, 1, 2, 3, 4, 5, 6), 0),            # every zero divided out: none left
    ((0, 1, 2, 4, 5, 6), 1),               # one left out
    ((0, 1, 2, 3, 3 + 1e-6, 4, 5, 6), -1),  # one taken twice
    ((0, 1, 2, 3, 3.5, 4, 5, 6), -1),       # a point that is no zero
    ((0, 1, 2, 3, 4, 5, 6, 7, 8), 0),       # points beyond the contour change nothing
])
def test_the_deflated_count_sees_what_is_left_out_or_taken_twice(zeros, left):
    """The zeros of sin z in (-0.1, 6 pi + 1e-6 pi) but for given points (multiples of
    pi, to 1e-12, as a secant leaves them): a few evaluations, the plain count of the
    7 zeros with their exponential phase more."""
    points = np.array(zeros, dtype=float) * np.pi * (1 + 1e-12)
    a, b = -0.1, 6 * np.pi * (1 + 1e-6)
    la, lb = _sine_log(np.array([a, b]))
    calls = []

    def logf(z):
        calls.append(np.size(z))
        return _sine_log(z)

    assert count_zeros_deflated(logf, points, a, b, la, lb) == left
    if left == 0:
        assert sum(calls) <= 16
        assert count_zeros_real(_sine_log, a, b, la=la, lb=lb) == 7  # 0 and 1..6 pi


@pytest.mark.parametrize(("zeros", "double_zero_at_0", "left"), [
    ((0, 1, 2, 3, 4, 5), False, 0),     # every positive zero divided out: none left
    ((0, 1, 3, 4, 5), False, 2),        # one left out (and its mirror image)
    ((0, 1, 2, 2, 3, 4, 5), False, -2),  # one taken twice
    ((0, 1, 2, 3, 4, 5, 6, 7), False, 0),  # points beyond the contour change nothing
    ((0, 1, 2, 3, 4, 5), True, 2),      # a double zero at 0 (a rigid-body mode) is left
])
def test_the_even_deflated_count_sees_what_is_left(zeros, double_zero_at_0, left):
    """The zeros of the even ``z^2k cos z`` (zeros at (j + 1/2) pi) in the ellipse around
    (-b, b), b just above the sixth positive zero, less the given points and their
    mirror images, from a quarter of the contour: a few evaluations."""
    points = (np.array(zeros, dtype=float) + 0.5) * np.pi * (1 + 1e-12)
    b = 5.5 * np.pi * (1 + 1e-6)
    calls = []

    def logf(z):
        calls.append(np.size(z))
        z = np.asarray(z, dtype=complex)
        return np.log(np.cos(z)) + (2 * np.log(z) if double_zero_at_0 else 0)

    assert count_zeros_even_deflated(logf, points, b) == left
    if left == 0:
        assert sum(calls) <= 16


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


def test_count_zeros_of_a_polynomial():
    roots = np.array([1.0, 1.001, 2.5, 7.0])

    def logf(z):
        return np.sum(np.log(z[..., None] - roots), axis=-1)

    assert count_zeros(logf, 0.5, 3.0) == 3
    assert count_zeros(logf, 0.5, 1.0005) == 1
    assert count_zeros(logf, 3.0, 10.0) == 1


def test_count_zeros_says_unknown_rather_than_zero():
    """A factor exp(lambda z) winding faster than n_max points resolve: None, not 0."""
    def logf(z):
        return 1e5j * z

    assert count_zeros(logf, 0.0, 1.0, n_max=256) is None


def test_batched_counts_equal_one_by_one():
    """`count_zeros_real_many` counts each interval as `count_zeros_real` alone does (a
    close pair, a complex pair, an exponential factor, a zero on a contour's end), the
    first points of all of them in one call of the function."""
    from aeroflut.numerics.roots import count_zeros_real_many

    real, pairs = (1.0, 1.0005, 3.0), (2.0 + 0.05j,)
    f = log_f(real, pairs, growth=2.0)
    a, b = np.array([0.0, 0.5, 1.5, 2.5, 0.2]), np.array([1.2, 2.5, 3.5, 4.0, 1.0])
    la, lb = f(a.astype(complex)), f(b.astype(complex))
    calls = []

    def counted(z):
        calls.append(np.size(z))
        return f(z)

    many = count_zeros_real_many(counted, a, b, la, lb)
    assert calls[0] == 7 * a.size
    assert many == [count_zeros_real(f, x, y) for x, y in zip(a, b, strict=True)]
    assert many == [2, 4, 3, 1, None]  # the last ends on the zero at 1
    assert count_zeros_real_many(f, [], [], [], []) == []
