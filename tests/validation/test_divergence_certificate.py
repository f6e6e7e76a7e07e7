"""Divergence is the FIRST real root of the static determinant, certified.

The search scans lambda_div in steps of 4 % and certifies the first sign change by the
argument principle (solvers/divergence.py). The reference here is independent of that
search: the same determinant on a grid 20 to 80 times finer, its first sign change
refined by Brent's method. Cases: the close pair of roots just below the fold where
back-swept divergence disappears (Goland wing, sweep ~15.98 deg), a wash-out composite
wing whose first roots come in close pairs (large lambda_div_max), and random wings
with sweeps around the fold.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

import aeroflut
from aeroflut.numerics.counts import real_sign
from aeroflut.numerics.determinant import Determinant
from aeroflut.solvers.divergence import _first_sign_change, _qn_from_lambda, static_operator
from tests.helpers import CONFIGS

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


def goland(**overrides):
    return aeroflut.load_config(CONFIGS / "goland.yaml", overrides)


def determinant(wing):
    """log det D(q_n(lambda_div)) of the wing, lambda_div [-] -> log values."""
    det = Determinant(static_operator(wing), direct=True)
    return lambda lam: det(_qn_from_lambda(wing.wing, np.asarray(lam, dtype=float)))


def sign_changes(wing, lam):
    """Every sign change of det D on the grid lam, each refined by Brent's method."""
    F = determinant(wing)
    s = real_sign(F(lam))
    sign = lambda x: float(real_sign(F(np.array([x])))[0])  # noqa: E731
    return [brentq(sign, lam[i], lam[i + 1], xtol=1e-14)
            for i in np.flatnonzero(s[:-1] * s[1:] < 0)]


def test_the_close_pair_below_the_fold_is_not_stepped_over():
    """Sweep 15.977 deg: det D changes sign at lambda_div 2.4486 and 2.4957 (2 % apart,
    inside one scan step); the wing diverges at the first, 480.4 m/s. The scan alone
    reported no divergence up to lambda_div = 30."""
    wing = goland(**{"geometry.sweep": 15.977})
    pair = sign_changes(wing, np.linspace(2.3, 2.6, 3001))
    assert len(pair) == 2 and pair[1] / pair[0] - 1 < 0.04
    d = aeroflut.divergence(wing)
    assert d.verified, d.message
    assert d.lambda_div == pytest.approx(pair[0], rel=1e-10)
    assert d.lambda_div == pytest.approx(2.4485, abs=2e-4)
    assert d.speed == pytest.approx(480.44, abs=0.01)


def test_divergence_speed_rises_continuously_to_the_fold_then_vanishes():
    """Below the fold (~15.979 deg) the divergence speed rises smoothly (15.975 deg:
    479.0 m/s); past it the pair is complex and no real root is left."""
    sweeps = (15.96, 15.97, 15.975, 15.977, 15.978)
    res = [aeroflut.divergence(goland(**{"geometry.sweep": s})) for s in sweeps]
    assert all(r.verified and r.speed is not None for r in res)
    speeds = np.array([r.speed for r in res])
    assert np.all(np.diff(speeds) > 0) and np.all(np.diff(speeds) < 5.0), speeds
    assert speeds[2] == pytest.approx(479.0, abs=0.05)
    for sweep in (15.98, 15.99):
        wing = goland(**{"geometry.sweep": sweep})
        d = aeroflut.divergence(wing)
        assert d.speed is None and d.verified, d.message
        assert sign_changes(wing, np.linspace(2.3, 2.7, 4001)) == []


def test_the_first_root_for_a_large_lambda_div_max():
    """A [11.5_2/0]s wash-out plate wing, unswept: its roots come in close pairs from
    lambda_div = 59.1 (59.12, 59.60, 62.82, 63.57, ...); with lambda_div_max = 1000 the
    scan used to return the fifth (66.6)."""
    plies = {f"structure.laminate.plies.{i}.angle": 11.5 for i in (0, 1, 4, 5)}
    wing = aeroflut.load_config(CONFIGS / "composite_fsw.yaml",
                                {**plies, "geometry.sweep": 0.0,
                                 "analysis.lambda_div_max": 1000.0})
    first = sign_changes(wing, np.geomspace(0.01, 60.0, 12000))[0]
    d = aeroflut.divergence(wing)
    assert d.verified, d.message
    assert d.lambda_div == pytest.approx(first, rel=1e-10)
    assert d.lambda_div == pytest.approx(59.13, abs=0.01)


@pytest.mark.parametrize("seed", range(12))
def test_no_real_root_below_the_reported_one_near_the_fold(seed):
    """Random Goland wings around the fold (sweep 15.85-16.05 deg, pitch axis and shear
    perturbed): about half diverge, some at a pair 0.3 % apart, the others just past
    the fold (a complex pair near the axis). The reported root is a sign change of
    det D, and none lies below it on a grid of 0.1 % steps (when no divergence is
    reported, none up to lambda_div = 10: the folds lie below 5, and above 10 the
    operator is stiff and such a grid costly)."""
    rng = np.random.default_rng(seed)
    wing = goland(**{"geometry.sweep": float(rng.uniform(15.85, 16.05)),
                     "structure.shear.R": float(rng.choice([0.0, rng.uniform(0, 2)])),
                     "geometry.elastic_axis": float(rng.uniform(-0.342, -0.338))})
    d = aeroflut.divergence(wing)
    assert d.verified, d.message
    top = 10.0 if d.lambda_div is None else d.lambda_div * (1 - 1e-9)
    assert sign_changes(wing, np.geomspace(0.01, top, int(np.log(top / 0.01) / 1e-3))) == []
    if d.lambda_div is not None:
        F = determinant(wing)
        s = real_sign(F(d.lambda_div * np.array([1 - 1e-9, 1 + 1e-9])))
        assert s[0] * s[1] < 0


def test_a_sign_change_is_seen_whatever_the_magnitudes():
    """Consecutive values e^1000, e^1900, -e^2800: taken relative to the larger, the
    first two underflow to a false zero (the back-swept Goland wing reported a root at
    lambda_div = 364, where the 4 % step changes log |det D| by more than 745)."""
    L = np.array([1000.0, 1900.0, 2800.0 + np.pi * 1j, 2900 + np.pi * 1j])
    i, _ = _first_sign_change(lambda lam: L[np.round(lam).astype(int)], np.arange(4.0))
    assert i == 1


@pytest.mark.parametrize(("config", "budget"), [("goland.yaml", 70),
                                                ("goland_forward15.yaml", 70),
                                                ("composite_fsw.yaml", 70),
                                                ("goland_swept30.yaml", 140)])
def test_the_certificate_is_cheap(config, budget):
    """Determinant evaluations: scan, refinement and one count over [0, root]."""
    d = aeroflut.divergence(aeroflut.load_config(CONFIGS / config))
    assert d.verified and d.n_det <= budget, d.n_det
