"""Natural-frequency search: no root missed, close pairs and double roots included."""


import numpy as np
import pytest

import aeroflut
from tests.helpers import GOLAND, ROOT, cold_and_continued, rel, with_section


def test_exact_double_root_is_found_twice(goland):
    """Uncoupled wing tuned so that torsion 1 equals bending 2: a double root with no
    sign change of det D; both frequencies are reported."""
    beta2 = 4.694091132974175**2
    w_b2 = beta2 * goland.wing.omega_h
    gj = (2 * w_b2 * GOLAND["semispan"] / np.pi) ** 2 * GOLAND["pitch_inertia"]
    wing = with_section(goland.with_wing(cg_offset=0.0), GJ=gj)
    w = aeroflut.natural_frequencies(wing, 4).frequencies
    assert w[1] == pytest.approx(w_b2, rel=1e-6) and w[2] == pytest.approx(w_b2, rel=1e-6)
    assert w[0] == pytest.approx(1.8751040687**2 * goland.wing.omega_h, rel=1e-9)


def test_bound_mode_reports_everything_below(goland):
    res = aeroflut.natural_frequencies(goland, omega_max=300.0)
    assert res.frequencies == pytest.approx((48.1523, 95.7026, 243.7345), rel=1e-5)


def test_continued_frequencies_equal_the_scan():
    """A guess from a neighbouring wing (R 100 -> 101) gives the scanned roots to 1e-10 at
    a fraction of the cost, its count certified as the scan's is (the count is about half
    of the continuation's cost); a result from the cache costs no determinant at all."""

    wing, guess, cold, warm = cold_and_continued(ROOT / "configs" / "goland_wr_shear.yaml",
                                                 "structure.shear.R", 100.0, 101.0, 10)
    assert cold.verified and warm.verified  # certified by the count
    assert np.allclose(warm.frequencies, cold.frequencies, rtol=1e-10, atol=0)
    assert warm.n_det < cold.n_det / 2.5
    again = aeroflut.natural_frequencies(wing, 10, guess=guess)
    assert again.n_det == 0 and again.frequencies == warm.frequencies
    assert aeroflut.natural_frequencies(wing, 10).verified


@pytest.mark.parametrize("certified", [9, 6])
def test_the_count_of_a_continuation_ends_just_above_its_last_certified_root(certified):
    """The count of a continuation (the determinant with the continued roots divided out)
    ends DISTINCT above its last certified root, the extra roots of a modal basis beyond
    it: the scan's roots to 1e-10, certified, at a fraction of its cost."""
    from aeroflut.solvers import modes

    config = ROOT / "configs" / "goland.yaml"
    wing, guess, cold, _ = cold_and_continued(config, "inertia.cg_offset", 0.2, 0.201, 9)
    aeroflut.clear_caches()
    warm = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=certified)
    assert warm.verified and warm.certified == certified
    assert np.allclose(warm.frequencies, cold.frequencies, rtol=1e-10, atol=0)
    assert warm.n_det < cold.n_det / 3
    top = warm.frequencies[certified - 1]
    assert warm.omega_max == pytest.approx(top * (1 + modes.DISTINCT), rel=1e-12)


@pytest.mark.parametrize("bad", ["far", "merged", "skipped pair"])
def test_a_doubtful_guess_falls_back_to_the_scan(goland, bad):

    aeroflut.clear_caches()
    six = np.array(aeroflut.natural_frequencies(goland, 6).frequencies)
    ref = six[:4]
    # 'far': every guess 30 % off; 'merged': two guesses on the same root; 'skipped
    # pair': the guesses of modes 1, 2, 5, 6 (two roots left in the count's contour)
    guess = {"far": ref * 1.3, "merged": np.array([ref[0], ref[1], ref[1] * 1.001, ref[3]]),
             "skipped pair": six[[0, 1, 4, 5]]}[bad]
    aeroflut.clear_caches()
    res = aeroflut.natural_frequencies(goland, 4, guess=guess)
    assert res.verified and res.frequencies == pytest.approx(tuple(ref), rel=1e-12)


def _fig04_wing(ar: float, r: float):
    from aeroflut.io.config import wing_from_dict
    from aeroflut.studies.study import load_study
    from aeroflut.studies.sweep import apply_point

    study = load_study(ROOT / "configs" / "figures" / "fig04.yaml")
    return wing_from_dict(apply_point(study.base, {"AR": ar, "R": r}))


@pytest.mark.parametrize(("source", "target"), [((4.0, 50.0), (13.0, 100.0)),
                                                ((12.0, 0.0), (12.0, 50.0))])
def test_a_guess_that_skips_roots_is_refused(source, target):
    """Continued from a distant wing, the secants can converge to higher roots: the AR = 4
    frequencies reach modes 4-12 of the AR = 13 wing, and from R = 0 the 9th guess lands
    on the 10th root at R = 50. The count of the continuation finds the skipped ones
    left in its contour, and the scan runs instead."""

    aeroflut.clear_caches()
    guess = aeroflut.natural_frequencies(_fig04_wing(*source), 9).frequencies
    wing = _fig04_wing(*target)
    aeroflut.clear_caches()
    cold = aeroflut.natural_frequencies(wing, 9)
    aeroflut.clear_caches()
    res = aeroflut.natural_frequencies(wing, 9, guess=guess)
    assert res.verified and res.frequencies == cold.frequencies


def test_sweeps_continue_only_from_a_near_operator():
    """`study.sweep_point` continues a neighbour only within CONTINUE_CHANGE of its
    in-vacuo operator: after a distant wing a point is computed cold (the bytes of a cold
    point), after a near one it is continued."""
    from aeroflut.model.operator import operator_change
    from aeroflut.solvers.modes import CONTINUE_CHANGE, modal_operator
    from aeroflut.studies.study import sweep_point

    far, wing = _fig04_wing(4.0, 50.0), _fig04_wing(13.0, 100.0)
    near = _fig04_wing(13.0, 101.0)
    assert operator_change(modal_operator(far.wing), modal_operator(wing.wing)) > CONTINUE_CHANGE
    assert operator_change(modal_operator(near.wing), modal_operator(wing.wing)) < CONTINUE_CHANGE
    assert operator_change(modal_operator(wing.wing), modal_operator(wing.wing)) == 0.0
    fw = aeroflut.load_config(ROOT / "configs" / "goland.yaml")
    wr = aeroflut.load_config(ROOT / "configs" / "goland.yaml",
                              {"structure.warping": "restrained"})
    assert operator_change(modal_operator(fw.wing), modal_operator(wr.wing)) == np.inf
    aeroflut.clear_caches()
    cold = sweep_point(wing)[0]
    for before, continued in ((far, False), (near, True)):
        aeroflut.clear_caches()
        sweep_point(before)
        fr = sweep_point(wing)[0]
        assert fr.flutter == cold.flutter and fr.basis[:6] == pytest.approx(cold.basis[:6])
        assert (fr.n_det < cold.n_det / 2) == continued


def test_chains_of_other_steps_continue_along_the_span():
    """The tapered wing's chain takes one more Magnus step as x_alpha grows (36 -> 39 node
    matrices): its operators are compared along the span, which gives the change of two
    chains of equal steps, so the sweep continues across the step, with the cold result;
    other states, or stores elsewhere, are not compared (inf)."""
    from aeroflut.model.operator import operator_change
    from aeroflut.solvers.modes import CONTINUE_CHANGE, modal_operator
    from aeroflut.studies.study import sweep_point

    tapered = ROOT / "configs" / "goland_tapered.yaml"
    a, b, c = (aeroflut.load_config(tapered, {"inertia.cg_offset": x})
               for x in (0.121, 0.1316, 0.1421))
    ops = [modal_operator(w.wing) for w in (a, b, c)]
    assert ops[0].A0.shape == ops[1].A0.shape != ops[2].A0.shape
    same, other = operator_change(ops[0], ops[1]), operator_change(ops[1], ops[2])
    assert 0 < other < CONTINUE_CHANGE and other == pytest.approx(same, rel=0.01)
    assert operator_change(ops[2], ops[2]) == 0.0
    uniform = modal_operator(aeroflut.load_config(ROOT / "configs" / "goland.yaml").wing)
    stepped = modal_operator(aeroflut.load_config(
        ROOT / "configs" / "goland_stepped_store.yaml").wing)
    assert operator_change(uniform, ops[0]) == np.inf
    assert operator_change(stepped, ops[0]) == np.inf  # a store the taper does not have
    aeroflut.clear_caches()
    cold = sweep_point(c)[0]
    aeroflut.clear_caches()
    sweep_point(b)
    fr = sweep_point(c)[0]
    assert fr.n_det < cold.n_det / 2 and fr.verified
    assert fr.flutter.speed == pytest.approx(cold.flutter.speed, rel=1e-12)
    assert fr.flutter.frequency == pytest.approx(cold.flutter.frequency, rel=1e-12)


def _sprung(key: str, k: float):
    return aeroflut.load_config(ROOT / "configs" / "goland.yaml", {key: k})


@pytest.mark.parametrize(("key", "k", "first"), [
    ("root.torsion_spring", 1e4, 13.5909822), ("root.bending_spring", 1e6, 17.92252481)])
def test_a_stiffer_root_spring_against_the_ritz_reference(key, k, first):
    """Where the rigid rotation on the spring (which the scan starts below) is only an
    estimate of the first mode (1.4 % and 7 % above it here), the modes equal the
    independent Rayleigh-Ritz reference (tests/reference) to 1e-9."""
    from aeroflut.solvers.modes import _spring_frequencies
    from tests.reference import assumed_modes as am
    from tests.reference import cases

    raw = cases.goland()
    raw["root"] = {key.split(".")[1]: k}
    ref = am.reference_frequencies(raw, 3)
    wing = aeroflut.wing_from_dict(raw)
    res = aeroflut.natural_frequencies(wing, 3)
    assert res.verified and np.all(rel(res.frequencies, ref) < 1e-9)
    assert ref[0] == pytest.approx(first, rel=1e-8)
    assert 1e-2 < rel(_spring_frequencies(wing.wing)[key][1], ref[0]) < 0.1


def test_the_count_starts_from_zero(monkeypatch):
    """Whatever the scan's start, nothing below it is missed: with the springs left out
    of the start (it then lies above the rigid pitch on k_t = 1e-2), the count from zero
    finds that mode and isolates it; a count from zero that is not resolved leaves the
    result unverified, with the reason."""
    from aeroflut.solvers import modes

    wing = _sprung("root.torsion_spring", 1e-2)
    monkeypatch.setattr(modes, "_spring_frequencies", lambda wing: {})
    pitch = np.sqrt(1e-2 / (GOLAND["pitch_inertia"] * GOLAND["semispan"]))
    assert modes._scan_start(wing.wing) > pitch
    aeroflut.clear_caches()
    res = aeroflut.natural_frequencies(wing, 3)
    assert res.verified and rel(res.frequencies[0], pitch) < 1e-6
    monkeypatch.setattr(modes, "_zeros_below", lambda *args: None)
    aeroflut.clear_caches()
    res = aeroflut.natural_frequencies(wing, 3)
    assert not res.verified and "below the scan's start" in res.reason


def test_a_wide_interval_is_counted_in_parts(goland):
    """An interval wider than COUNT_STEPS grid steps (the continuation's probes may be) is
    counted in equal parts, each no wider: they hold the Goland wing's six modes."""
    from aeroflut.numerics.determinant import Determinant
    from aeroflut.solvers.modes import (
        COUNT_STEPS,
        _frequency_step,
        _pieces,
        _scan_start,
        modal_operator,
    )

    det = Determinant(modal_operator(goland.wing), direct=True)

    def f(w):
        return det(w * w)

    wing = goland.wing
    x = np.array([_scan_start(wing), 650.0])
    pieces = _pieces(wing, f, x, f(x))
    assert len(pieces) > 3 and pieces[0][0] == x[0] and pieces[-1][1] == x[1]
    assert all(b - a <= COUNT_STEPS * _frequency_step(wing, a) for a, b, _ in pieces)
    assert sum(n for _, _, n in pieces) == 6


def test_the_count_costs_no_more_than_one_ellipse(goland):
    """Scanned and counted along one flat ellipse with the sign changes divided out, the
    six modes of the Goland wing cost 119 determinants (148 counted in pieces; 196 and 224
    on the grid twice as fine, each sign change of its last block refined and counted)."""
    aeroflut.clear_caches()
    assert aeroflut.natural_frequencies(goland, 6).n_det <= 130


@pytest.mark.parametrize("config", ["goland.yaml", "goland_wr_shear.yaml"])
def test_a_modal_basis_counts_only_its_branches_modes(config):
    """``certified=6`` of 9 modes (the modal search's basis: MODAL_EXTRA more modes than
    branches) gives the frequencies of the count over all nine, scanned or continued
    (the continued extra three to `modes.BASIS_RTOL`'s accuracy), each certified for the
    lowest six, for fewer evaluations; a guess that skips two roots below the sixth is
    still refused."""
    wing, guess, cold, warm = cold_and_continued(ROOT / "configs" / config,
                                                 "inertia.cg_offset", 0.2, 0.202, 9)
    aeroflut.clear_caches()
    cold6 = aeroflut.natural_frequencies(wing, 9, certified=6)
    aeroflut.clear_caches()
    warm6 = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=6)
    assert cold.certified == warm.certified == 9
    for full, part in ((cold, cold6), (warm, warm6)):
        assert part.verified and part.certified == 6
        assert part.frequencies[:6] == full.frequencies[:6]
        assert np.allclose(part.frequencies, full.frequencies, rtol=1e-7, atol=0)
        assert part.n_det < full.n_det
    # a scan's sign changes, refined alike, the extra ones from the coarser grid's
    # brackets (`modes.EXTRA_STRIDE`): the same roots to a few eps, for fewer points
    assert cold6.frequencies[:6] == cold.frequencies[:6]
    assert np.allclose(cold6.frequencies, cold.frequencies, rtol=1e-13, atol=0)
    aeroflut.clear_caches()
    skipped = np.array(guess)[[0, 1, 4, 5, 6, 7, 8]]  # modes 3 and 4 left out
    res = aeroflut.natural_frequencies(wing, 7, guess=skipped, certified=6)
    assert res.verified and res.frequencies == cold.frequencies[:7]


@pytest.mark.parametrize("config", ["goland.yaml", "goland_wr_shear.yaml"])
def test_a_modal_basis_continues_its_roots_to_basis_rtol(config):
    """A modal basis continued to `modes.BASIS_RTOL` (the modal search's ``rtol``) is
    certified by the same count, within 1e-8 of the scan's roots (about its last secant
    step times the one before), for at least one evaluation less per certified root.
    The cache keeps it apart: a scan or a continuation to SECANT_RTOL asked for the same
    wing does not get it, and a scan's roots serve any continuation."""
    from aeroflut.solvers import modes

    wing, guess, cold, _ = cold_and_continued(ROOT / "configs" / config,
                                              "inertia.cg_offset", 0.2, 0.201, 9)
    aeroflut.clear_caches()
    tight = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=6)
    aeroflut.clear_caches()
    loose = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=6,
                                         rtol=modes.BASIS_RTOL)
    assert loose.verified and loose.certified == 6
    assert np.allclose(loose.frequencies, cold.frequencies, rtol=1e-8, atol=0)
    assert not np.array_equal(loose.frequencies[:6], tight.frequencies[:6])
    assert loose.n_det <= tight.n_det - 6
    again = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=6)
    assert again.n_det > 0 and again.frequencies == tight.frequencies
    scanned = aeroflut.natural_frequencies(wing, 9, certified=6)
    assert scanned.n_det > 0 and scanned.frequencies[:6] == cold.frequencies[:6]
    served = aeroflut.natural_frequencies(wing, 9, guess=guess, certified=6,
                                          rtol=modes.BASIS_RTOL)
    assert served.n_det == 0 and served.frequencies == scanned.frequencies


def test_an_unverified_scan_does_not_hide_a_cached_continuation(monkeypatch):
    """A continuation cached to its tolerance is served to the next continuation of the
    same wing even after a cold request left an unverified scan there."""
    from dataclasses import replace

    from aeroflut.solvers import modes

    wing, guess, _, _ = cold_and_continued(ROOT / "configs" / "goland.yaml",
                                           "inertia.cg_offset", 0.2, 0.201, 6)
    aeroflut.clear_caches()
    continued = aeroflut.natural_frequencies(wing, 6, guess=guess, rtol=modes.BASIS_RTOL)
    assert continued.verified and continued.n_det > 0
    scan = modes._scanned
    monkeypatch.setattr(modes, "_scanned",
                        lambda *a: replace(scan(*a), verified=False, reason="a test"))
    assert not aeroflut.natural_frequencies(wing, 6).verified
    again = aeroflut.natural_frequencies(wing, 6, guess=guess, rtol=modes.BASIS_RTOL)
    assert again.verified and again.n_det == 0
    assert again.frequencies == continued.frequencies


@pytest.mark.parametrize("config", ["goland.yaml", "goland_wr_shear.yaml"])
def test_a_scan_stops_near_its_last_root(monkeypatch, config):
    """The scan's blocks shortened to the roots still wanted (`modes._block_points`) and
    its grid twice as coarse past the certified roots (`modes.EXTRA_STRIDE`) find the same nine
    modes as full blocks on the fine grid throughout: the six certified the same bits, the
    extra three to a few eps (other brackets of the same roots), for fewer
    determinants."""
    from aeroflut.solvers import modes

    wing = aeroflut.load_config(ROOT / "configs" / config)
    aeroflut.clear_caches()
    short = aeroflut.natural_frequencies(wing, 9, certified=6)
    monkeypatch.setattr(modes, "EXTRA_STRIDE", 1)
    monkeypatch.setattr(modes, "BLOCK_MARGIN", np.inf)
    aeroflut.clear_caches()
    full = aeroflut.natural_frequencies(wing, 9, certified=6)
    assert short.verified and full.verified
    assert short.frequencies[:6] == full.frequencies[:6]
    assert np.allclose(short.frequencies, full.frequencies, rtol=1e-13, atol=0)
    assert short.n_det < 0.9 * full.n_det


def test_block_points():
    from aeroflut.solvers.modes import BLOCK_MIN, SCAN_BLOCK, _block_points

    assert _block_points(100, 0, 9) == SCAN_BLOCK  # nothing found yet: a full block
    assert _block_points(100, 9, 9) == SCAN_BLOCK
    assert _block_points(100, 5, 9) == SCAN_BLOCK  # 1.5 * 20 * 4 = 120 > the block
    assert _block_points(100, 5, 6) == 30  # 1.5 * 20 points for the one root left
    assert _block_points(100, 5, 6, stride=4) == 8  # on a grid four times coarser
    assert _block_points(100, 50, 51) == BLOCK_MIN
