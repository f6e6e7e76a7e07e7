"""The modal search (``analysis.search: modal``) against the exact tracking (a second method).

The modal search takes its branches from the modal V-g problem on the exact in-vacuo modes
and solves only the crossings on the exact determinant; the tracking follows every branch
on the exact determinant. Both must give the same critical onset to the last digits
(the crossings are polished from their rounded roots), and every modal crossing must be
one of the tracking's.

Humps of the damping that come near zero between samples (a flutter onset and its
recovery a few m/s apart) are the hard cases of both: a fixed set of them (HARD: four
wings the searches once missed, and wings found by tuning the density of random wings
until the exact peak of a hump was +-2e-4 or +-8e-4) and a batch
of 1000 random wings, compared by their critical onset in a cheap formulation
(`_onsets.ONSET`).
"""

import csv

import numpy as np
import pytest

import aeroflut
from aeroflut.io.config import read_yaml
from aeroflut.solvers.flutter import modal_search
from aeroflut.solvers.flutter.crossings import newton_crossing
from aeroflut.solvers.flutter.problem import FlutterProblem, omega_g
from aeroflut.studies.study import sweep_point
from aeroflut.studies.sweep import run_sweep
from tests.helpers import CONFIGS, ROOT, assert_same_table, random_wings
from tests.validation._onsets import ONSET, SEARCHES, onsets

RANDOM = random_wings(1212, 30)
WINGS = [("goland.yaml", {}), ("goland_swept30.yaml", {}), ("goland_forward15.yaml", {}),
         ("goland_wr_shear.yaml", {}), ("composite_fsw.yaml", {}), ("composite_plate.yaml", {})]
WINGS += [("goland.yaml", o) for o in RANDOM]
IDS = [f"{c.split('.')[0]}-{i}" for i, (c, _) in enumerate(WINGS)]


def key(c):
    return (c.mode, c.onset)


@pytest.mark.parametrize(("config", "overrides"), WINGS, ids=IDS)
def test_modal_search_equals_tracking(config, overrides):
    wing = aeroflut.load_config(CONFIGS / config, overrides)
    exact = aeroflut.flutter(wing, search="tracking")
    modal = aeroflut.flutter(wing, search="modal")
    assert modal.search == "modal" and exact.search == "tracking"
    assert aeroflut.flutter(wing).search == "tracking"  # auto, for one analysis
    # the critical onset: the same root, to the last digits
    assert (modal.flutter is None) == (exact.flutter is None)
    if exact.flutter is not None:
        assert key(modal.flutter) == key(exact.flutter)
        assert modal.flutter.speed == pytest.approx(exact.flutter.speed, rel=1e-13)
        assert modal.flutter.frequency == pytest.approx(exact.flutter.frequency, rel=1e-13)
    # every modal crossing is one of the exact ones (same branch, direction and root) ...
    for c in modal.crossings:
        same = [e for e in exact.crossings if key(e) == key(c)
                and e.speed == pytest.approx(c.speed, rel=1e-10)]
        assert same, (c, exact.crossings)
    # ... and every exact crossing up to the flutter speed is found (recoveries included)
    v_f = np.inf if exact.flutter is None else exact.flutter.speed
    for e in (e for e in exact.crossings if e.speed <= v_f):
        assert any(key(c) == key(e) and c.speed == pytest.approx(e.speed, rel=1e-10)
                   for c in modal.crossings), (e, modal.crossings)


def test_modal_search_costs_fewer_determinants(goland):
    aeroflut.clear_caches()
    exact = aeroflut.flutter(goland, search="tracking")
    aeroflut.clear_caches()
    onset = aeroflut.flutter(goland, search="modal")
    assert onset.n_det < 0.5 * exact.n_det
    # with the in-vacuo modes known (cached), the onset costs a few Newton steps
    again = aeroflut.flutter(goland, search="modal")
    assert again.n_det <= 40 and again.flutter == onset.flutter


def test_a_branch_that_does_not_check_out_is_tracked_exactly(goland, monkeypatch):
    """Force the modal crossing of the flutter branch to fail its checks: that branch is
    then tracked on the exact determinant and the answer is unchanged."""
    exact = aeroflut.flutter(goland, search="tracking")
    real = modal_search._modal_crossing

    def failing(prob, br, *args):
        if br.mode == exact.flutter.mode:
            raise modal_search.Unverified("forced")
        return real(prob, br, *args)

    monkeypatch.setattr(modal_search, "_modal_crossing", failing)
    res = aeroflut.flutter(goland, search="modal")
    assert res.search == "modal" and "tracked exactly" in " ".join(res.notes)
    assert "tracked exactly" not in res.message  # how it was found is not the user's
    assert res.flutter == exact.flutter
    # the branch is an exact one (its own steps): same end values as the full tracking
    i = exact.flutter.mode - 1  # branches in mode order, mode 1 first
    tracked, full = res.branches[i], exact.branches[i]
    assert tracked.k[-1] == pytest.approx(goland.analysis.k_min, rel=1e-12) == full.k[-1]
    assert tracked.eigenvalue[-1] == pytest.approx(full.eigenvalue[-1], rel=1e-6)
    assert sorted(map(key, res.crossings)) == sorted(map(key, exact.crossings))


def test_modal_branches_that_cannot_be_followed_fall_back(goland, monkeypatch):
    def fail(model, opts):
        raise modal_search.Unverified("forced")

    monkeypatch.setattr(modal_search, "_modal_branches", fail)
    res = aeroflut.flutter(goland, search="modal")
    assert res.search == "tracking" and "modal search not possible" in res.notes[0]
    assert res.flutter == aeroflut.flutter(goland, search="tracking").flutter


@pytest.mark.parametrize("config", ["goland.yaml", "goland_forward15.yaml",
                                    "composite_fsw.yaml"])
def test_exact_damping_slope_gives_the_direction(config):
    """dg/dk from the implicit function theorem at the exact root has the sign of the
    tracked crossing: negative at an onset, positive at a recovery."""
    wing = aeroflut.load_config(CONFIGS / config)
    res = aeroflut.flutter(wing, search="tracking")
    prob = FlutterProblem(wing)
    assert any(not c.onset for c in res.crossings) or config == "goland.yaml"
    for c in res.crossings:
        k = c.reduced_frequency
        x, slope = newton_crossing(prob, k, c.frequency, (0.5 * k, 2 * k))
        assert x[1] == pytest.approx(c.frequency, rel=1e-12)
        assert (slope < 0) == c.onset, c


def test_sweep_point_does_not_depend_on_its_start():
    """A point continued from a neighbour and the same point from a cold start give the
    same bits (polished crossings), although their natural frequencies were found by
    different paths."""
    base = CONFIGS / "goland_wr_shear.yaml"
    wings = [aeroflut.load_config(base, {"structure.shear.R": r}) for r in (100.0, 101.0)]
    aeroflut.clear_caches()
    sweep_point(wings[0])
    warm, _ = sweep_point(wings[1])
    assert warm.n_det < 200  # the continuation and its argument-principle count
    aeroflut.clear_caches()
    cold, _ = sweep_point(wings[1])
    assert cold.n_det > warm.n_det  # really a different path
    assert warm.flutter == cold.flutter
    assert warm.flutter == aeroflut.flutter(wings[1], search="tracking").flutter


def test_bad_search_is_a_config_error(goland):
    with pytest.raises(aeroflut.ConfigError, match="search"):
        aeroflut.flutter(goland, search="fast")
    with pytest.raises(aeroflut.ConfigError, match="analysis.search"):
        aeroflut.load_config(CONFIGS / "goland.yaml", {"analysis.search": "fast"})


@pytest.mark.parametrize("speed_max", [140.0, 150.0, 600.0])
def test_speed_max_is_honoured(speed_max):
    wing = aeroflut.load_config(CONFIGS / "goland_forward15.yaml")
    exact = aeroflut.flutter(wing, speed_max=speed_max, search="tracking")
    modal = aeroflut.flutter(wing, speed_max=speed_max, search="modal")
    assert (modal.flutter is None) == (exact.flutter is None)
    if exact.flutter is not None:
        assert modal.flutter.speed == pytest.approx(exact.flutter.speed, rel=1e-13)
    assert all(c.speed <= speed_max for c in modal.crossings)


def test_a_figure_by_the_tracking_is_the_committed_modal_one(tmp_path):
    """Fig. 12 (64 points: R, sweep +-15 deg, FW/WR) swept with the exact tracking instead
    of the modal search that made results/fig12.csv: the same table, every integer and
    text exactly and every number to the committed-result tolerance (both polish their
    crossings from the rounded roots)."""
    from dataclasses import replace

    from aeroflut.studies.study import load_study, wing_sweep
    from aeroflut.studies.sweep import apply_point

    study = load_study(CONFIGS / "figures" / "fig12.yaml")
    base = apply_point(study.base, {"analysis.search": "tracking"})
    study = replace(study, base=base)
    wing_sweep(study.base, study.params, tmp_path / "fig12.csv", jobs=2, progress=False)
    assert_same_table(tmp_path / "fig12.csv", ROOT / "results" / "fig12.csv")


def same_onset(a, b) -> bool:
    """The same critical onset (or none) to the last digits."""
    if a is None or b is None:
        return a is None and b is None
    return a.mode == b.mode and a.speed == pytest.approx(b.speed, rel=1e-13)


def test_a_hump_inside_one_modal_step_is_found_by_the_modal_search():
    """Branch 2 of the first hard wing needs g = +1.2e-3 at most, between an onset at
    228.8 m/s and its recovery at 244.1 m/s (k 0.189 .. 0.175, inside one modal step of
    21 %): the modal crossing's Newton start (interpolated over that step) reaches the
    recovery, and the exact tracking of branches 2 and 5 alone stepped over the whole
    hump."""
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", HARD[0][0])
    exact = aeroflut.flutter(wing, search="tracking")
    modal = aeroflut.flutter(wing, search="modal")
    assert exact.flutter is not None and exact.flutter.mode == 2
    assert same_onset(modal.flutter, exact.flutter)
    fine = aeroflut.flutter(replace_steps(wing, 64), search="tracking")  # 8x finer steps
    pair = [(c.speed, c.onset) for c in fine.crossings if c.mode == 2]
    assert pair[:2] == [(pytest.approx(exact.flutter.speed, rel=1e-12), True),
                        (pytest.approx(244.108, rel=1e-5), False)]


def test_the_branch_number_of_an_onset_at_a_coalescence():
    """Branches 2 and 3 of this wing come within 5 % of each other near k = 0.19, where
    their modal eigenvectors are nearly parallel: the correlation alone swapped them and
    reported the onset at 255.56 m/s on branch 3. The eigenvalue continuity (on a modal
    grid 50 times finer, the tracking's branch 2) decides it."""
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", {
        "geometry.sweep": 5.78819003907725, "structure.shear.R": 928.2413785465782,
        "geometry.elastic_axis": 0.0730740695886909,
        "inertia.cg_offset": -0.040994755111253514, "structure.warping": "restrained",
        "flow.density": 1.1204620236829972})
    exact = aeroflut.flutter(wing, search="tracking")
    modal = aeroflut.flutter(wing, search="modal")
    assert exact.flutter.mode == 2 and exact.flutter.speed == pytest.approx(255.5646, abs=1e-4)
    assert same_onset(modal.flutter, exact.flutter)


def replace_steps(wing, steps_per_decade: int):
    from dataclasses import replace

    return replace(wing, analysis=replace(wing.analysis, steps_per_decade=steps_per_decade))


def _hard_humps() -> list[tuple[dict, int, float, float]]:
    """(overrides, mode number of the branch, k at the peak [-], exact peak g [-]) of
    tests/validation/hard_humps.csv."""
    with open(ROOT / "tests" / "validation" / "hard_humps.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    def numeric(v):
        return v if v in ("free", "restrained") else float(v)
    return [({k: numeric(v) for k, v in r.items() if "." in k}, int(r["mode"]),
             float(r["k_peak"]), float(r["g_peak"])) for r in rows]


HARD = _hard_humps()
#: the pinned humps peak this close to zero (the four once missed up to 8e-3) [-]
HARD_PEAK = 1e-2


def exact_peak(wing, branch, k_peak: float) -> tuple[float, float]:
    """The largest exact g [-] of ``branch`` within 5 % of ``k_peak`` and its k (bounded
    Brent on the exact eigenvalue, each continued from 1/p interpolated linearly in ln k
    between the branch's samples): independent of the searches' own hump resolution."""
    from scipy.optimize import minimize_scalar

    prob = FlutterProblem(wing)
    x, inv = np.log(branch.k[::-1]), 1 / branch.eigenvalue[::-1]

    def minus_g(xk):
        guess = 1 / (np.interp(xk, x, inv.real) + 1j * np.interp(xk, x, inv.imag))
        p, _, ok = prob.solve(float(np.exp(xk)), guess)
        assert ok
        return -omega_g(p)[1]

    lo, hi = np.log(k_peak / 1.05), np.log(k_peak * 1.05)
    r = minimize_scalar(minus_g, bounds=(lo, hi), method="bounded", options={"xatol": 1e-7})
    assert lo + 1e-4 < r.x < hi - 1e-4  # an interior maximum: a hump
    return -r.fun, float(np.exp(r.x))


@pytest.mark.parametrize(("overrides", "mode", "k_peak", "g_peak"), HARD,
                         ids=[f"hump{i}-{g:+.0e}" for i, (_, _, _, g) in enumerate(HARD)])
def test_hard_humps(overrides, mode, k_peak, g_peak):
    """Both searches give the same critical onset, and the tracking's crossings put the
    damping at the hump on the side of zero of its exact peak (the peak itself still
    small, on the side pinned)."""
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", overrides)
    exact = aeroflut.flutter(wing, search="tracking", **ONSET)
    modal = aeroflut.flutter(wing, search="modal", **ONSET)
    assert same_onset(modal.flutter, exact.flutter), (modal.message, exact.flutter)
    branch = exact.branches[mode - 1]
    peak, _ = exact_peak(wing, branch, k_peak)
    assert 0 < np.sign(g_peak) * peak < HARD_PEAK
    before = sum(c.mode == mode and c.reduced_frequency > k_peak for c in exact.crossings)
    assert np.sign(branch.damping[0]) * (-1) ** before == np.sign(peak)


#: the random batch of the onset comparison: its family and size
BATCH_SEED, BATCH_SIZE = 11, 1000


@pytest.mark.slow
def test_modal_onset_equals_tracking_on_a_thousand_random_wings(tmp_path):
    """Every wing of the batch (`_onsets.onsets`, a sweep on two processes) has the same
    critical onset by both searches."""
    base = read_yaml(CONFIGS / "goland.yaml")
    base["test"] = {"seed": BATCH_SEED}
    df = run_sweep(base, [("test.wing", list(range(BATCH_SIZE)))], onsets,
                   tmp_path / "onsets.csv", jobs=2, progress=False)
    assert len(df) == BATCH_SIZE and (df.status != "error").all(), df.message.dropna()
    tracking, modal = (df[f"{s}_speed"].to_numpy() for s in SEARCHES)
    assert np.array_equal(np.isnan(tracking), np.isnan(modal))
    found = ~np.isnan(tracking)
    assert found.sum() > BATCH_SIZE // 2  # most wings flutter below ONSET's speed_max
    assert np.array_equal(df.tracking_mode[found], df.modal_mode[found])
    np.testing.assert_allclose(modal[found], tracking[found], rtol=1e-13)


@pytest.mark.parametrize("config", ["goland.yaml", "goland_stepped_store.yaml"])
def test_a_basis_that_misses_an_extra_mode_gives_the_same_onset(config, monkeypatch):
    """The count certifies the branches' own modes only (`MODAL_EXTRA` more enlarge the
    basis): a basis that skips one of its extra modes (the next root taken instead) is
    another basis, not a wrong answer; the onset is the tracking's, to its bits."""
    import dataclasses

    import aeroflut.solvers.flutter as flutter_package

    problem = aeroflut.load_config(CONFIGS / config)
    aeroflut.clear_caches()
    exact = aeroflut.flutter(problem, search="tracking")
    real = flutter_package.natural_frequencies

    def skipping(prob, n_modes, *, guess=None, certified=None, **kw):
        res = real(prob, n_modes + 1, certified=certified)
        f = res.frequencies
        return dataclasses.replace(res, frequencies=f[:n_modes - 2] + f[n_modes - 1:])

    monkeypatch.setattr(flutter_package, "natural_frequencies", skipping)
    aeroflut.clear_caches()
    res = aeroflut.flutter(problem, search="modal")
    full = real(problem, problem.analysis.n_modes + modal_search.MODAL_EXTRA + 1)
    # the second-last extra mode skipped (the extra roots, looked for on the scan's
    # coarser grid past the certified ones, are the same roots to a few eps)
    assert res.basis[-2:] == pytest.approx(full.frequencies[-2:], rel=1e-13)
    assert res.basis[-3] != pytest.approx(full.frequencies[-3], rel=1e-3)
    assert res.search == "modal" and res.verified and not res.notes  # no branch tracked
    assert res.flutter == exact.flutter
