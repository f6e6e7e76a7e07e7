"""Corrected strip theory (``aero.theory: corrected-strip``, docs/theory.md section 4.8):
the steady vortex lattice's strips converted to the model's normal sections (2 pi and the
quarter chord on a very long swept wing), the pieces that keep their lift and moment, the
wing cut into them by the problem (its structure untouched, the wing as built recovered
under another theory), its keys and its place among the theories."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import aeroflut
from aeroflut.aero.corrected_strip import (
    DEFAULT_PIECES,
    CorrectedStripTheory,
    piece_values,
    strip_values,
)
from aeroflut.aero.strip import StripTheory
from aeroflut.aero.theory import theory_class
from aeroflut.errors import ConfigError, ModelError
from aeroflut.io.config import read_yaml
from aeroflut.model.pieces import StripPieces, with_strip_pieces
from aeroflut.model.planform import Planform, wing_planform
from tests.helpers import CONFIGS, rel

GOLAND = read_yaml(CONFIGS / "goland.yaml")
#: a quick lattice for the tests of the machinery (not of its numbers)
QUICK = {"theory": "corrected-strip", "mach": 0.0, "panels_chordwise": 4,
         "panels_spanwise": 12, "pieces": 4}


def _problem(aero: dict, raw: dict | None = None) -> aeroflut.Problem:
    return aeroflut.problem_from_dict(dict(raw or GOLAND, aero=aero))


@pytest.mark.parametrize("sweep", [0.0, 30.0, -20.0])
def test_a_very_long_swept_wing_gives_two_pi_and_the_quarter_chord(sweep):
    """The conversion of the streamwise strips to the normal sections (docs/theory.md
    section 4.8): at the middle of a wing of constant chord 1 m, 200 m and 400 m long
    (aspect ratios 400 and 800), swept 0, 30 and -20 deg, c_l_alpha per normal incidence
    and normal dynamic pressure is 2 pi less a deficit that halves with the length
    (lifting-line theory's 1/AR): extrapolated to an infinite wing it is 2 pi within
    2e-4, and each within 4e-3; the centre of pressure is the quarter chord within 2e-6
    semichords, whatever the sweep and the axis (a = -0.34)."""
    deficit = []
    for semispan in (200.0, 400.0):
        planform = Planform.uniform(semispan, 0.5, -0.34, np.radians(sweep))
        y, cla, ac = strip_values(planform, 4, 60, 0.0)
        mid = np.argmin(abs(y - semispan / 2))
        assert abs(y[mid] / semispan - 0.5) < 0.02
        assert rel(cla[mid], 2 * np.pi) < 4e-3
        assert abs(ac[mid] + 0.5) < 2e-6
        assert cla[-1] < 0.4 * cla[mid]  # the tip loss is there
        deficit.append(cla[mid] / (2 * np.pi) - 1)
    assert deficit[0] < deficit[1] < 0
    assert abs(2 * deficit[1] - deficit[0]) < 2e-4  # Richardson in 1/AR


def test_the_lift_is_positive_and_falls_toward_the_tip():
    """The Goland planform: every strip lifts (the sign of dlm's pressures), less toward
    the tip; the centre of pressure moves forward there (the tip's induced wash)."""
    wing = _problem({}).wing
    y, cla, ac = strip_values(wing_planform(wing), 8, 24, 0.0)
    assert np.all(cla > 0) and np.all(np.diff(cla) < 0) and cla[0] < 2 * np.pi
    assert np.all(np.diff(y) > 0) and 0 < y[0] and y[-1] < wing.semispan
    assert ac[-1] < ac[0] < -0.49


def test_the_pieces_keep_the_lift_and_the_moment():
    """c_l_alpha chord-weighted and a_c weighted by the moment arm's weight per piece: on
    a uniform planform the mean of each piece; one piece is the mean of four, its a_c
    their mean weighted by their c_l_alpha."""
    planform = Planform.uniform(1.0, 0.25, -0.2, 0.0)
    y = np.linspace(0.05, 0.95, 19)
    cla, ac = 6 - 3 * y**2, -0.5 + 0.1 * y
    c, a = piece_values(y, cla, ac, planform, 4)
    assert np.all(np.diff(c) < 0) and np.all(np.diff(a) > 0)
    c1, a1 = piece_values(y, cla, ac, planform, 1)
    # the midpoint rule on 64 and 4 x 64 points
    assert rel(c1[0], c.mean()) < 1e-4 and rel(a1[0], (c * a).sum() / c.sum()) < 1e-4


def test_a_tapered_piece_keeps_the_lift_of_its_chords():
    """On a tapered planform a piece's c_l_alpha keeps int c c_l_alpha dy: the lift of
    the cut wing's sections (their chords with the piece's value) is the strips'."""
    planform = Planform(2.0, 0.0, (0.0, 2.0), (0.6, 0.2), (-0.3, -0.3))
    y = np.linspace(0.02, 1.98, 50)
    cla = 6 - y
    (c,), _ = piece_values(y, cla, np.full_like(y, -0.5), planform, 1)
    yy = np.linspace(0, 2, 200001)
    chord = 2 * np.interp(yy, planform.stations, planform.semichords)
    exact = np.trapezoid(chord * np.interp(yy, y, cla), yy) / np.trapezoid(chord, yy)
    assert rel(c, exact) < 1e-4
    assert c > np.mean(cla) + 0.1  # the wide root, where c_l_alpha is higher, weighs more


def test_the_problem_cuts_the_wing_and_keeps_its_structure():
    """The problem's wing is the wing as built cut into the pieces, each section with its
    piece's values; the frequencies are the uniform wing's (the structure untouched);
    under another theory the wing as built comes back, and a new Mach number cuts it
    again (one lattice solve per planform and Mach)."""
    p = _problem(QUICK)
    base = _problem({})
    assert len(p.wing.segments) == 4 and p.wing.airframe is base.wing
    cla = [s.inboard.lift_slope for s in p.wing.segments]
    assert np.all(np.diff(cla) < 0) and all(0 < v < 2 * np.pi for v in cla)
    assert {s.inboard.aerodynamic_center is not None for s in p.wing.segments} == {True}
    w0 = aeroflut.natural_frequencies(p, 4).frequencies[:4]
    w1 = aeroflut.natural_frequencies(base, 4).frequencies[:4]
    assert np.allclose(w0, w1, rtol=1e-10)
    strip = replace(p, theory=StripTheory())
    assert strip.wing is base.wing  # no corrected values under strip theory
    faster = p.at_mach(0.5)
    assert faster.wing.airframe is base.wing and faster.wing is not p.wing
    assert faster.wing.segments[0].inboard.lift_slope > cla[0]  # compressibility
    assert _problem(QUICK).wing is p.wing  # the cut wing is shared (caches.STRIP_WINGS)
    assert p.with_wing(chord=2.0).wing.airframe.chord == 2.0


def test_a_varying_segment_is_cut_into_parts_of_its_variation():
    """A tapered two-segment wing cut at the pieces' edges as well as at its junction:
    each part's section is the segment's at that station, with its piece's values."""
    raw = read_yaml(CONFIGS / "goland_tapered.yaml")
    built = aeroflut.problem_from_dict(raw).wing
    cut = aeroflut.problem_from_dict(dict(raw, aero=QUICK)).wing
    ends = np.cumsum([s.length for s in cut.segments])
    assert rel(ends[-1], built.semispan) < 1e-12
    own = np.cumsum([s.length for s in built.segments])
    assert all(np.min(abs(ends - e)) < 1e-9 * built.semispan for e in own)
    assert all(np.min(abs(ends - e)) < 1e-9 * built.semispan
               for e in np.linspace(0, built.semispan, 5)[1:])
    for seg, start in zip(cut.segments, np.r_[0.0, ends[:-1]], strict=True):
        mid = start + seg.length / 2
        from aeroflut.model.pieces import section_at

        assert rel(seg.section(0.5).chord, section_at(built, mid).chord) < 1e-12
        assert seg.section(0.5).lift_slope == seg.inboard.lift_slope
    w0 = aeroflut.natural_frequencies(aeroflut.problem_from_dict(dict(raw, aero=QUICK)),
                                      3).frequencies[:3]
    w1 = aeroflut.natural_frequencies(aeroflut.problem_from_dict(raw), 3).frequencies[:3]
    assert np.allclose(w0, w1, rtol=1e-7)


def test_strip_pieces_are_checked():
    wing = _problem({}).wing
    with pytest.raises(ModelError):
        StripPieces((0.0, 1.0), (6.0, 5.0), (-0.5,))
    with pytest.raises(ModelError):
        with_strip_pieces(wing, StripPieces((0.0, 1.0), (6.0,), (-0.5,)))


def test_it_is_a_registered_local_theory_that_names_itself():
    assert theory_class("corrected-strip") is CorrectedStripTheory
    assert CorrectedStripTheory.local and CorrectedStripTheory.title == "corrected strip"
    theory = _problem({"theory": "corrected-strip"}).theory
    assert theory.matched and theory.pieces == DEFAULT_PIECES == 24
    assert theory.mesh == "12 x 48"
    c = _problem(QUICK).conditions()
    assert c["aero_theory"] == "corrected-strip" and c["pieces"] == 4
    assert c["mach"] == 0 and c["mach_matched"] is False


@pytest.mark.parametrize(("aero", "key"), [
    ({"pieces": 0}, "aero.pieces"),
    ({"pieces": 2.5}, "aero.pieces"),
    ({"mach": 1.2}, "aero.mach"),
    ({"panels_spanwise": 1000}, "aero.panels_spanwise"),
    ({"lift_slope": 5.0}, "aero.lift_slope"),
    ({"compressibility": "prandtl-glauert"}, "aero.compressibility"),
])
def test_a_bad_key_is_one_line(aero, key):
    with pytest.raises(ConfigError) as exc:
        _problem({"theory": "corrected-strip", **aero})
    assert exc.value.key == key and "\n" not in str(exc.value)


def test_a_segments_own_aero_is_refused():
    raw = dict(GOLAND, aero={"theory": "corrected-strip"},
               segments=[{"length": 6.096, "aero": {"lift_slope": 5.0}}])
    with pytest.raises(ConfigError, match="segments.0.aero"):
        aeroflut.problem_from_dict(raw)


def test_a_cut_wing_changed_by_replace_keeps_its_change():
    """`dataclasses.replace` of a cut wing is a wing as built: a problem of it recomputes
    the strip pieces on it, the change kept (not the wing it was cut from)."""
    from dataclasses import replace

    p = _problem(QUICK)
    heavier = replace(p, wing=replace(p.wing, mass=2 * p.wing.mass))
    assert heavier.wing.mass == 2 * p.wing.mass
    assert heavier.wing.airframe.mass == 2 * p.wing.mass
    # the same pieces (to the lattice's box edges, which follow the segment ends)
    assert [s.inboard.lift_slope for s in heavier.wing.segments] == pytest.approx(
        [s.inboard.lift_slope for s in p.wing.segments], rel=5e-3)  # 4 x 12 boxes
