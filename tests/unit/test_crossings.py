"""aeroflut.solvers.flutter.crossings: exact g = 0 crossings by Newton on (k, omega)."""

import numpy as np
import pytest

import aeroflut
from aeroflut.solvers.flutter.crossings import (
    _newton_step,
    interpolated_crossing,
    newton_crossing,
    polish,
)
from aeroflut.solvers.flutter.problem import FlutterProblem
from aeroflut.solvers.flutter.results import Branch


@pytest.fixture(scope="module")
def goland_onset(goland):
    res = aeroflut.flutter(goland, search="tracking")
    return FlutterProblem(goland), res.flutter


def test_the_newton_step_solves_the_real_pair():
    """J . dx = -1 (complex J, real dx): two real equations, as numpy solves them."""
    J = np.array([2.0 - 1.0j, 0.5 + 3.0j])
    dx = _newton_step(J)
    assert np.allclose(np.linalg.solve(np.array([J.real, J.imag]), [-1.0, 0.0]), dx,
                       rtol=1e-15)
    assert J @ dx == pytest.approx(-1.0, abs=1e-15)
    assert _newton_step(np.array([1.0 + 1.0j, 2.0 + 2.0j])) is None  # singular


def test_newton_converges_to_the_crossing_from_a_nearby_start(goland_onset):
    prob, f = goland_onset
    k, w = f.reduced_frequency, f.frequency
    root = newton_crossing(prob, 1.02 * k, 0.98 * w, (0.5 * k, 2 * k))
    assert root is not None
    (k1, w1), slope = root
    assert k1 == pytest.approx(k, rel=1e-11) and w1 == pytest.approx(w, rel=1e-11)
    assert slope < 0  # an onset: g grows as k falls
    assert newton_crossing(prob, 1.02 * k, 0.98 * w, (0.5 * k, 0.9 * k)) is None  # out


@pytest.mark.parametrize("offset, most", [(1e-6, 4), (1e-3, 7), (2e-2, 12)])
def test_chord_newton_finds_the_root_with_fewer_determinants(goland_onset, offset, most):
    """The chord variant (`newton_crossing`'s ``chord``) converges to the root of the full
    Newton (the modal search's tolerance, on the direct kernel) and is cheaper: from a
    predicted start (1e-6) one Newton step and one chord step, 4 determinants where the
    full Newton takes 6; from a poor one it takes the Jacobian again where the chord is
    slow."""
    prob, f = goland_onset
    k, w = f.reduced_frequency, f.frequency
    runs = {}
    for chord in (False, True):
        n0 = prob.n_det
        x, slope = newton_crossing(prob, k * (1 + offset), w * (1 - offset), (0.5 * k, 2 * k),
                                   xtol=1e-9, chord=chord)
        runs[chord] = (x, slope, prob.n_det - n0)
    (x0, s0, n0), (x1, s1, n1) = runs[False], runs[True]
    assert x1 == pytest.approx([k, w], rel=1e-11) and x0 == pytest.approx(x1, rel=1e-11)
    assert s1 < 0 and s0 < 0
    assert n1 <= most and n1 < n0


def test_polish_depends_on_the_rounded_root_only(goland_onset):
    """Starts that round to the same 9 digits give the same bits (sweeps are
    order-independent), at machine precision."""
    prob, f = goland_onset
    x = np.array([f.reduced_frequency, f.frequency])
    a = polish(prob, x * (1 + 1e-13))
    b = polish(prob, x * (1 - 1e-13))
    assert np.array_equal(a, b)
    assert a == pytest.approx(x, rel=1e-13)


def test_interpolated_crossing_is_exact_on_a_straight_branch():
    k = np.array([1.0, 0.5])
    br = Branch(1, k, 10 / k, np.array([20.0, 22.0]), np.array([-0.1, 0.3]),
                np.array([400.0, 484.0]) + 0j)
    assert interpolated_crossing(br, 0) == pytest.approx((0.875, 20.5), rel=1e-15)
    k_log, w = interpolated_crossing(br, 0, log_k=True)
    assert k_log == pytest.approx(0.5 ** 0.25, rel=1e-15) and w == pytest.approx(20.5)
