"""Exact flutter against the modal p-k solution on random wings (a second method).

Random sweep, shear flexibility, pitch axis, centre of mass, warping and density around
the Goland wing; wherever the exact solver finds flutter below 500 m/s, the 10-mode p-k
solution (exact in-vacuo modes, same strip theory) finds the same onset within 0.1 %.
"""

import pytest

import aeroflut
from tests.helpers import CONFIGS, random_wings

CASES = random_wings(2026, 8)


@pytest.mark.parametrize("overrides", CASES, ids=[f"case{i}" for i in range(len(CASES))])
def test_exact_flutter_equals_pk(overrides):
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", overrides)
    exact = aeroflut.flutter(wing).flutter
    if exact is None or exact.speed > 500:
        pytest.skip("no flutter below 500 m/s for this draw")
    pk = aeroflut.pk_flutter(wing, 10)
    same = [c for c in pk.crossings if c.onset and c.mode == exact.mode]
    assert same, pk.crossings
    assert same[0].speed == pytest.approx(exact.speed, rel=1e-3)
    assert same[0].frequency == pytest.approx(exact.frequency, rel=1e-3)
