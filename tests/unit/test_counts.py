"""Zero counts by the argument principle (aeroflut.numerics.counts), on synthetic entire
functions whose zeros are known exactly: real zeros, conjugate pairs, an exponential
factor, known zeros divided out."""

import numpy as np
import pytest

from aeroflut.numerics.counts import (
    count_zeros,
    count_zeros_deflated,
    count_zeros_even_deflated,
    count_zeros_real,
    count_zeros_real_many,
    real_sign,
)
from tests.helpers import log_f

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


def test_real_sign_is_exact_at_any_magnitude():
    L = np.array([1e5 + 0j, -1e5 + np.pi * 1j, 3 + 2 * np.pi * 1j, -np.inf + 0j])
    assert list(real_sign(L)) == [1.0, -1.0, 1.0, 0.0]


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


def test_deflation_log_is_the_log_of_the_zeros_product():
    """`deflation_log`: log prod (z - z_i), and with ``even`` log prod (z^2 - z_i^2), up to
    multiples of 2 pi i (each factor's principal log); no zeros: 0."""
    from aeroflut.numerics.counts import deflation_log

    z = np.array([0.3 + 0.2j, -1.5, 2.0 + 1e-3j, 4.0j])
    zeros = [0.5, 1.25, 3.0]
    for even, product in ((False, np.prod(z[:, None] - np.array(zeros), axis=1)),
                          (True, np.prod(z[:, None] ** 2 - np.array(zeros) ** 2, axis=1))):
        L = deflation_log(z, zeros, even=even)
        assert np.allclose(np.exp(L), product, rtol=1e-14, atol=0)
    assert np.array_equal(deflation_log(z, ()), np.zeros(len(z), dtype=complex))
    # a real point's real part is log |x - r|: what the divergence fit divides out
    x = np.array([0.0, 0.7, 2.0])
    assert np.allclose(deflation_log(x, [1.0]).real, np.log(np.abs(x - 1.0)), rtol=1e-15,
                       atol=0)
