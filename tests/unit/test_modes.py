"""Natural-frequency search: no root missed, close pairs and double roots included."""

from dataclasses import replace

import numpy as np
import pytest

import aeroflut
from aeroflut.roots import count_zeros
from tests.helpers import GOLAND, with_section


def test_count_zeros_of_a_polynomial():
    roots = np.array([1.0, 1.001, 2.5, 7.0])
    logf = lambda z: np.sum(np.log(z[..., None] - roots), axis=-1)  # noqa: E731
    assert count_zeros(logf, 0.5, 3.0) == 3
    assert count_zeros(logf, 0.5, 1.0005) == 1
    assert count_zeros(logf, 3.0, 10.0) == 1


def test_exact_double_root_is_found_twice(goland):
    """Uncoupled wing tuned so that torsion 1 equals bending 2: a double root with no
    sign change of det D; both frequencies are reported."""
    beta2 = 4.694091132974175**2
    w_b2 = beta2 * goland.omega_h
    gj = (2 * w_b2 * GOLAND["semispan"] / np.pi) ** 2 * GOLAND["pitch_inertia"]
    wing = with_section(replace(goland, cg_offset=0.0), GJ=gj)
    w = aeroflut.natural_frequencies(wing, 4).frequencies
    assert w[1] == pytest.approx(w_b2, rel=1e-6) and w[2] == pytest.approx(w_b2, rel=1e-6)
    assert w[0] == pytest.approx(1.8751040687**2 * goland.omega_h, rel=1e-9)


def test_bound_mode_reports_everything_below(goland):
    res = aeroflut.natural_frequencies(goland, omega_max=300.0)
    assert res.frequencies == pytest.approx((48.1523, 95.7026, 243.7345), rel=1e-5)
