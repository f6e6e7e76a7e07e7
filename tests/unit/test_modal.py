"""The modal model: cached by structure, its aerodynamic data always the wing's own."""

import numpy as np
import pytest

import aeroflut
from aeroflut import modal
from tests.helpers import CONFIGS


def test_aerodynamic_changes_reuse_the_structure_and_nothing_else():
    base = aeroflut.load_config(CONFIGS / "goland.yaml")
    swept = aeroflut.load_config(CONFIGS / "goland.yaml", {"geometry.sweep": 20,
                                                           "flow.density": 0.9})
    modal.clear_cache()
    a = modal.modal_model(base, 4)
    b = modal.modal_model(swept, 4)  # from the cache: same shapes, its own aerodynamics
    assert b.shapes is a.shapes and not b.shapes.flags.writeable
    assert (b.sweep, b.density) == (swept.sweep, swept.density)
    modal.clear_cache()
    fresh = modal.modal_model(swept, 4)
    k = np.array([0.1, 0.5, 2.0])
    assert np.array_equal(b.aero_mass(k), fresh.aero_mass(k))
    assert not np.allclose(a.aero_mass(k), fresh.aero_mass(k))
    # a structural change is not served from the cache
    stiffer = aeroflut.load_config(CONFIGS / "goland.yaml", {"structure.beam.GJ": 1.2e6})
    c = modal.modal_model(stiffer, 4)
    assert c.frequencies[1] != pytest.approx(fresh.frequencies[1], rel=1e-3)
