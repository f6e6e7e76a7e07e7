"""The aerodynamic theory protocol and registry (docs/theory.md section 4.6): ``strip`` is
the strip loads of section 4.2 bit for bit, ``quasi-steady`` the same with C(k) = 1, an
unknown name is one line listing the registered ones, and a theory that is not local
along the span is refused by every solver built on the exact determinant, before any
work, while the modal p-k solver and the modal divergence take it."""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

import numpy as np
import pytest
from typer.testing import CliRunner

import aeroflut
from aeroflut.aero import theory as theories
from aeroflut.aero.corrected_strip import CorrectedStripTheory
from aeroflut.aero.dlm import DoubletLatticeTheory
from aeroflut.aero.quasi_steady import QuasiSteadyTheory
from aeroflut.aero.strip import StripTheory
from aeroflut.aero.theory import THEORIES, theory_class
from aeroflut.cli import app
from aeroflut.errors import ConfigError
from aeroflut.model.aero import harmonic_load_rows, static_load_rows
from tests.helpers import CONFIGS

B, A, RHO, SWEEP = 0.9144, -0.34, 1.225, 0.3
GOLAND = CONFIGS / "goland.yaml"


class FakeLiftingSurface(StripTheory):
    """A stand-in for a lifting-surface theory (the test's own: it is not shipped): the
    strip theory's forces, declared not local along the span."""

    name: ClassVar[str] = "fake-lifting-surface"
    title: ClassVar[str] = "fake-lifting-surface"
    local: ClassVar[bool] = False
    #: no mesh: its convergence check in the mesh compares it with itself
    mesh: ClassVar[str] = "no"
    coarsening: ClassVar[float] = 0.75

    def fixed(self) -> FakeLiftingSurface:
        return self

    def coarser(self) -> FakeLiftingSurface:
        return self


@pytest.fixture
def nonlocal_theory(monkeypatch):
    monkeypatch.setitem(THEORIES, FakeLiftingSurface.name, (__name__, "FakeLiftingSurface"))
    return aeroflut.load_config(GOLAND, {"aero.theory": FakeLiftingSurface.name})


def test_the_registry_names_both_theories_and_strip_is_the_default(goland):
    classes = {name: theory_class(name) for name in THEORIES}
    assert classes == {"strip": StripTheory, "quasi-steady": QuasiSteadyTheory,
                       "dlm": DoubletLatticeTheory, "corrected-strip": CorrectedStripTheory}
    assert all(cls.name == name for name, cls in classes.items())
    assert theories.DEFAULT_THEORY == "strip"
    assert isinstance(goland.theory, StripTheory)
    assert type(aeroflut.load_config(GOLAND, {"aero.theory": "quasi-steady"}).theory) \
        is QuasiSteadyTheory


def test_a_config_imports_only_the_theory_it_names():
    """The lattice theories' modules (panelaero's kernel, the vortex lattice) are imported
    only by a config that names one of them (a fresh process)."""
    import subprocess
    import sys

    lattice = ("aeroflut.aero.dlm", "aeroflut.aero.lattice", "aeroflut.aero.corrected_strip")
    script = ("import sys, aeroflut; aeroflut.load_config(sys.argv[1], sys.argv[2:]); "
              f"print(*[m in sys.modules for m in {lattice!r}])")
    for overrides, loaded in (((), "False False False"),
                              (("aero.theory=corrected-strip",), "True True True")):
        run = subprocess.run([sys.executable, "-c", script, str(GOLAND), *overrides],
                             capture_output=True, text=True, check=True)
        assert run.stdout.split() == loaded.split(), overrides


def test_an_unknown_theory_is_one_line_listing_the_registered_ones():
    with pytest.raises(ConfigError) as exc:
        aeroflut.load_config(GOLAND, {"aero.theory": "panel"})
    listed = "must be one of strip, quasi-steady, dlm, corrected-strip"
    assert str(exc.value) == f"aero.theory = 'panel': {listed}"
    with pytest.raises(ConfigError, match=listed):
        theory_class(3)
    res = CliRunner().invoke(app, ["flutter", str(GOLAND), "--set", "aero.theory=panel"])
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == [
        f"Error: aero.theory = 'panel': {listed}"]


@pytest.mark.parametrize("cla, ac", [(2 * np.pi, -0.5), (5.1, -0.31)])
def test_strip_rows_are_the_strip_loads_bit_for_bit(cla, ac):
    theory = StripTheory(lift_slope=cla, aerodynamic_center=ac)
    k = np.geomspace(0.01, 10, 7)
    assert np.array_equal(theory.harmonic_rows(k, B, A, SWEEP, RHO),
                          harmonic_load_rows(k, B, A, SWEEP, RHO, cla, ac))
    assert np.array_equal(theory.static_rows(B, A, SWEEP), static_load_rows(B, A, SWEEP, cla, ac))


@pytest.mark.parametrize("sweep", [SWEEP, -0.0])
def test_static_rows_of_strips_are_each_strips_rows(sweep):
    """Static rows of a stack of strips (any of the four inputs an array, the others
    numbers) are (2, 4, m): each strip's own (2, 4) rows, bit for bit, signs of zero
    included."""
    b, a = np.array([0.6, 0.9, 1.2]), np.array([-0.4, -0.34, -0.2])
    cla, ac = np.array([5.0, 2 * np.pi, 6.5]), np.array([-0.5, -0.45, -0.3])
    for args in ((b, a, cla, ac), (B, a, 2 * np.pi, -0.5), (b, A, 5.1, -0.31),
                 (B, A, cla, -0.5), (B, A, 2 * np.pi, ac)):
        rows = static_load_rows(args[0], args[1], sweep, args[2], args[3])
        assert rows.shape == (2, 4, 3) and rows.dtype == float
        for i in range(3):
            one = static_load_rows(*(np.atleast_1d(x)[min(i, np.size(x) - 1)]
                                     for x in args[:2]), sweep,
                                   *(np.atleast_1d(x)[min(i, np.size(x) - 1)]
                                     for x in args[2:]))
            assert one.shape == (2, 4)
            assert np.array_equal(rows[..., i], one)
            assert np.array_equal(np.signbit(rows[..., i]), np.signbit(one))


def test_quasi_steady_tends_to_strip_as_k_goes_to_zero():
    """The loads at a fixed normal speed, omega^2 rows = (V_n/b)^2 k^2 rows, differ by
    the lag 1 - C(k) = O(k ln(1/k)) of the circulatory lift (Theodorsen's small-k
    expansion): within 2 k ln(1/k) of the largest entry, and equal at rest."""
    strip, quasi = StripTheory(), QuasiSteadyTheory()
    errors = []
    for k in np.geomspace(1e-1, 1e-6, 6):
        a = k**2 * strip.harmonic_rows(k, B, A, SWEEP, RHO)
        b = k**2 * quasi.harmonic_rows(k, B, A, SWEEP, RHO)
        errors.append(np.abs(a - b).max() / np.abs(a).max())
        assert errors[-1] <= 2 * k * np.log(1 / k), k
    assert errors == sorted(errors, reverse=True) and errors[-1] < 2e-5
    assert np.array_equal(quasi.static_rows(B, A, SWEEP), strip.static_rows(B, A, SWEEP))
    assert np.all(quasi.lift_deficiency(np.array([0.1, 1.0])) == 1)


def test_the_theory_rides_along_a_matched_point():
    theory = StripTheory(compressibility="prandtl-glauert")
    assert theory.at_mach(0.0) is theory
    assert theory.at_mach(0.5).section_lift_slope(0.0) == pytest.approx(
        2 * np.pi / np.sqrt(0.75), rel=1e-15)
    assert type(QuasiSteadyTheory().at_mach(0.3)) is QuasiSteadyTheory


@pytest.mark.parametrize("solve", [
    lambda w: aeroflut.flutter(w),
    lambda w: aeroflut.flutter(w, search="modal"),
    lambda w: aeroflut.divergence(w),
    lambda w: aeroflut.static_response(w, speed=100.0, alpha=0.01),
], ids=["tracking", "modal", "divergence", "static"])
def test_a_nonlocal_theory_is_refused_before_any_work(nonlocal_theory, monkeypatch, solve):
    def no_work(*args, **kw):
        raise AssertionError("work was done")

    from aeroflut.solvers import divergence, flutter, static
    monkeypatch.setattr(flutter, "FlutterProblem", no_work)
    monkeypatch.setattr(divergence, "static_operator", no_work)
    monkeypatch.setattr(static, "static_operator", no_work)
    with pytest.raises(ConfigError) as exc:
        solve(nonlocal_theory)
    text = str(exc.value)
    assert text.startswith("aero.theory = 'fake-lifting-surface': not local along the span")
    assert "aeroflut.pk_flutter" in text and "\n" not in text


def test_the_modal_solvers_take_a_nonlocal_theory(nonlocal_theory, goland):
    """p-k needs only the generalised forces; the fake's are the strip theory's."""
    pk = aeroflut.pk_flutter(nonlocal_theory, n_modes=6).flutter
    assert pk.speed == aeroflut.pk_flutter(goland, n_modes=6).flutter.speed
    assert aeroflut.natural_frequencies(nonlocal_theory).success
    assert aeroflut.modal_divergence(nonlocal_theory, 6).speed == \
        aeroflut.modal_divergence(goland, 6).speed


def test_the_cli_refuses_a_nonlocal_theory_in_one_line_and_takes_it_with_pk(nonlocal_theory):
    """The exact solvers refuse it in one line; the modal ones are its default."""
    runner = CliRunner()
    over = ["--set", f"aero.theory={FakeLiftingSurface.name}"]
    for command in (["flutter", "--method", "exact"], ["divergence", "--method", "exact"],
                    ["static", "--speed", "100", "--alpha", "1"]):
        res = runner.invoke(app, [command[0], str(GOLAND), *command[1:], *over])
        assert res.exit_code == 2, res.output
        assert len(res.output.strip().splitlines()) == 1 and "pk_flutter" in res.output
    for method in ([], ["--method", "pk"]):
        res = runner.invoke(app, ["flutter", str(GOLAND), *method, *over])
        assert res.exit_code == 0, res.output
        assert "fake-lifting-surface aerodynamics" in res.output and "p-k" in res.output
    for method in ([], ["--method", "modal"]):
        res = runner.invoke(app, ["divergence", str(GOLAND), *method, *over])
        assert res.exit_code == 0, res.output
        assert "divergence speed V_D" in res.output


def test_generalized_forces_project_the_theory_rows(goland):
    """Q(k) of the modal model is the theory's: a quasi-steady wing's differs from the
    strip wing's on the same (cached) modes, and its static forces are the same."""
    from aeroflut.solvers.modal import modal_model

    quasi = replace(goland, theory=QuasiSteadyTheory())
    a, b = modal_model(goland, 4), modal_model(quasi, 4)
    assert a.shapes is b.shapes
    assert not np.allclose(a.aero_mass(0.5), b.aero_mass(0.5))
    assert np.allclose(a.aero_mass(1e-7) * 1e-14, b.aero_mass(1e-7) * 1e-14, rtol=1e-5)
    assert np.array_equal(a.aero_stiffness(), b.aero_stiffness())
