"""The modal model: cached by structure, its aerodynamic data always the wing's own."""

import numpy as np
import pytest

import aeroflut
from aeroflut.solvers import modal
from tests.helpers import CONFIGS


def test_aerodynamic_changes_reuse_the_structure_and_nothing_else():
    base = aeroflut.load_config(CONFIGS / "goland.yaml")
    swept = aeroflut.load_config(CONFIGS / "goland.yaml", {"geometry.sweep": 20,
                                                           "flow.density": 0.9})
    aeroflut.clear_caches()
    a = modal.modal_model(base, 4)
    b = modal.modal_model(swept, 4)  # from the cache: same shapes, its own aerodynamics
    assert b.shapes is a.shapes and not b.shapes.flags.writeable
    assert (b.sweep, b.density) == (swept.wing.sweep, swept.flight.density)
    aeroflut.clear_caches()
    fresh = modal.modal_model(swept, 4)
    k = np.array([0.1, 0.5, 2.0])
    assert np.array_equal(b.aero_mass(k), fresh.aero_mass(k))
    assert not np.allclose(a.aero_mass(k), fresh.aero_mass(k))
    # a structural change is not served from the cache
    stiffer = aeroflut.load_config(CONFIGS / "goland.yaml", {"structure.beam.GJ": 1.2e6})
    c = modal.modal_model(stiffer, 4)
    assert c.frequencies[1] != pytest.approx(fresh.frequencies[1], rel=1e-3)


def test_a_chains_kept_quadrature_gives_the_cold_model():
    """Two tapered wings of one layout and strips, another inertia: the second's modal
    model on the first's quadrature and strip groups (`caches.QUADRATURES`) is the
    cold one's bit for bit; a wing cut otherwise gets its own quadrature."""
    from aeroflut import caches

    first = aeroflut.load_config(CONFIGS / "goland_tapered.yaml")
    second = aeroflut.load_config(CONFIGS / "goland_tapered.yaml", {"inertia.cg_offset": 0.21})
    aeroflut.clear_caches()
    modal.modal_model(first, 6)
    kept = modal.modal_model(second, 6)
    assert len(caches.QUADRATURES) == 1  # the second found the first's
    aeroflut.clear_caches()
    cold = modal.modal_model(second, 6)
    for name in ("frequencies", "mass", "y", "weights", "shapes"):
        assert np.array_equal(getattr(kept, name), getattr(cold, name)), name
    k = np.array([0.1, 0.5, 2.0])
    assert np.array_equal(kept.aero_mass(k), cold.aero_mass(k))
    stepped = aeroflut.load_config(CONFIGS / "goland_stepped_store.yaml")
    modal.modal_model(stepped, 6)
    assert len(caches.QUADRATURES) == 2


@pytest.mark.parametrize("config", ["goland.yaml", "goland_wr_shear.yaml", "composite_fsw.yaml"])
def test_harmonic_eigenvalues_solve_the_generalized_problem(config):
    """``K q = p (M + Q(k)) q``, solved as the standard problem D (M + Q) D r = r / p:
    the eigenpairs of the generalized problem (scipy), unit vectors, small residuals."""
    from scipy.linalg import eigvals

    model = modal.modal_model(aeroflut.load_config(CONFIGS / config), 9)
    k = np.geomspace(10, 0.01, 13)
    p, X = model.harmonic_eigenvalues(k)
    B = model.mass + model.aero_mass(k)
    for j in range(len(k)):
        ref = eigvals(model.stiffness, B[j])
        assert np.abs(p[j][:, None] - ref[None, :]).min(axis=1).max() < 1e-11 * np.abs(p[j]).max()
        residual = model.stiffness @ X[j] - B[j] @ X[j] * p[j]
        assert np.abs(residual).max() < 1e-11 * np.abs(model.stiffness).max()
    assert np.allclose(np.linalg.norm(X, axis=-2), 1.0, rtol=1e-14)
