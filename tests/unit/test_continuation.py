"""Sweep points continued within fixed chunks of the grid: the chunks, their batches,
the per-thread state, and a continued divergence root equal to the scan's, bit for bit."""

import threading

import numpy as np
import pandas as pd
import pytest

import aeroflut
from aeroflut.caches import NEIGHBOUR, ThreadStore, clear_caches
from aeroflut.solvers.divergence import divergence
from aeroflut.studies.study import (
    crossing_keys,
    extrapolated,
    predicted_crossings,
    sweep_point,
)
from aeroflut.studies.sweep import run_sweep
from aeroflut.studies.sweep.evaluation import (
    CHUNK_POINTS,
    batches,
    chunk_length,
    chunks,
    continues,
)
from tests.helpers import CONFIGS
from tests.unit import _sweep_evaluators as ev

BASE = {"geometry": {"sweep": 0.0, "semispan": 1.0}, "structure": {"shear": {"R": 0.0}}}
GOLAND = CONFIGS / "goland.yaml"


def test_chunks_are_fixed_by_the_grid():
    lengths = {n: chunk_length(n) for n in (1, 2, 4, 5, 20, 64, 65, 100, 129, 500, 10**5)}
    assert lengths == {1: 1, 2: 1, 4: 2, 5: 3, 20: 10, 64: 32, 65: 33, 100: 50, 129: 43,
                       500: 63, 10**5: 64}
    for n, c in lengths.items():  # equal chunks, the last shorter by less than one a chunk
        assert c <= CHUNK_POINTS and 0 <= -n % c < -(-n // c)
    c = CHUNK_POINTS
    assert continues(0, 1) and not continues(None, 0) and not continues(c - 1, c)
    assert not continues(3, 5)  # a gap (a resumed point): cold
    tasks = [(i, None) for i in [0, 1, 2, c - 1, c, c + 1, c + 3]]
    assert [[i for i, _ in r] for r in chunks(tasks, c)] == [[0, 1, 2], [c - 1], [c, c + 1],
                                                         [c + 3]]
    sizes = [[i for i, _ in b] for b in batches(tasks, 2, c)]
    assert sizes == [[0, 1, 2], [c - 1, c, c + 1], [c + 3]]  # whole chunks, at least 2


def test_the_path_of_a_sweep_depends_on_the_grid_only(tmp_path):
    """Each point continues the one before it in the grid, within its chunk, whatever
    the jobs: the files of jobs=1 and jobs=2 are the same, and in each a chunk starts
    cold (prev = -1) at its first point only."""
    n = 2 * CHUNK_POINTS + 5
    c = chunk_length(n)
    grid = [("geometry.sweep", [float(i) for i in range(n)])]
    a = run_sweep(BASE, grid, ev.predecessor, tmp_path / "a.csv", jobs=1, progress=False,
                  columns=["prev"])
    b = run_sweep(BASE, grid, ev.predecessor, tmp_path / "b.csv", jobs=2, progress=False,
                  executor="process", columns=["prev"])
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    expected = [-1.0 if i % c == 0 else i - 1.0 for i in range(n)]
    assert list(a["prev"]) == expected and list(b["prev"]) == expected


def test_thread_store_is_per_thread():
    store = NEIGHBOUR  # a ThreadStore
    assert isinstance(store, ThreadStore)
    store.put("k", 1)
    seen = []
    t = threading.Thread(target=lambda: (seen.append(store.get("k")), store.put("k", 2)))
    t.start()
    t.join()
    assert seen == [None] and store.get("k") == 1
    store.reset()
    assert store.get("k") is None and len(store) == 0


def test_extrapolated():
    assert extrapolated(()) is None and extrapolated([2.0]) == 2.0
    assert extrapolated([1.0, 1.5]) == 2.0
    assert np.array_equal(extrapolated([(1.0, 2.0), (2.0, 4.0)]), [3.0, 6.0])
    assert np.array_equal(extrapolated([(1.0,), (2.0, 4.0)]), [2.0, 4.0])  # unlike: last
    # three: the quadratic through them; one before them unlike: the last two linearly
    assert extrapolated([1.0, 4.0, 9.0]) == 16.0
    assert np.array_equal(extrapolated([(1.0,), (1.0, 2.0), (2.0, 4.0)]), [3.0, 6.0])


@pytest.mark.parametrize("offset", [0.0, 0.01, -0.03, 0.5, -0.6])
def test_a_continued_divergence_root_has_the_bits_of_the_scan(offset):
    """From a prediction near the root (one scan step is 4 %) the continued search
    costs a fraction of the scan and gives the same result; from a poor one it falls
    back to the scan, with the same result again. Near: the bracket (2 determinants, 4
    where it is the next scan interval), its refinement (~5), F(0) and the certificate's
    first points (3) suffice, its growth being fitted without the bracket's root."""
    wing = aeroflut.load_config(GOLAND)
    clear_caches()
    cold = divergence(wing)
    clear_caches()  # not the root of the same determinant, from the cache
    warm = divergence(wing, guess=cold.lambda_div * (1 + offset))
    assert (warm.speed, warm.lambda_div, warm.verified, warm.message) \
        == (cold.speed, cold.lambda_div, cold.verified, cold.message)
    if abs(offset) <= 0.03:
        assert warm.n_det <= 13 < cold.n_det


def test_no_divergence_is_scanned_whatever_the_guess():
    wing = aeroflut.load_config(GOLAND, {"geometry.sweep": 30.0})  # back-swept
    clear_caches()
    cold = divergence(wing)
    clear_caches()
    warm = divergence(wing, guess=1.0)
    assert cold.speed is None and warm.speed is None
    assert (warm.verified, warm.message) == (cold.verified, cold.message)


@pytest.mark.parametrize("sweep", [0.0, 30.0])
def test_a_point_of_the_same_static_determinant_takes_its_root(sweep):
    """Points whose static determinant is bit for bit one solved (their x_alpha, density,
    damping differ) take its root and certificate from the cache at no determinant: every
    field equals the point's own solution from empty caches (its speed, Mach number and
    EAS at its own density; no divergence, with its message, back-swept); a stiffness
    that differs solves its own."""
    over = {"geometry.sweep": sweep}
    base = aeroflut.load_config(GOLAND, over)
    others = [aeroflut.load_config(GOLAND, {**over, **o}) for o in (
        {"inertia.cg_offset": 0.25}, {"flow.density": 0.9}, {"structure.damping": 0.02})]
    clear_caches()
    first = divergence(base)
    assert first.n_det > 0
    for wing in others:
        hit = divergence(wing)
        clear_caches()
        cold = divergence(wing)
        divergence(base)  # the cache again holds the base's root
        assert hit.n_det == 0 and cold.n_det > 0
        assert hit.to_dict() == {**cold.to_dict(), "n_det": 0}
    stiffer = divergence(aeroflut.load_config(GOLAND, {**over, "structure.beam.GJ": 1.1e6}))
    assert stiffer.n_det > 0


def test_continued_points_equal_cold_ones():
    """Three close points continued (frequencies and divergence extrapolated) equal the
    same points each solved cold, bit for bit."""
    wings = [aeroflut.load_config(GOLAND, {"inertia.cg_offset": x, "analysis.n_modes": 3})
             for x in (0.2, 0.21, 0.22)]
    clear_caches()
    warm = [sweep_point(w) for w in wings]
    for w, (fr, dr) in zip(wings, warm, strict=True):
        NEIGHBOUR.reset()
        fc, dc = sweep_point(w)
        assert (fr.flutter.speed, fr.flutter.frequency, fr.verified) \
            == (fc.flutter.speed, fc.flutter.frequency, fc.verified)
        assert (dr.speed, dr.verified) == (dc.speed, dc.verified)
    assert warm[2][1].n_det < 40  # the last continues two points


def test_a_hump_that_appears_between_two_points_is_found(tmp_path):
    """A structural damping swept down from 0.01 to 0: mode 2's hump reaches g_s
    between two points and mode 2 becomes the flutter mode mid-sweep, in a continued
    chunk as in the cold solution of each point."""
    from aeroflut.io.config import read_yaml
    from aeroflut.studies.study import wing_sweep
    from aeroflut.studies.sweep import apply_point

    base = read_yaml(GOLAND)
    # the wing of tests/validation/test_structural_damping.py
    flat = {"geometry.sweep": -37.3, "geometry.elastic_axis": -0.1,
            "inertia.cg_offset": 0.055, "structure.warping": "restrained",
            "flow.density": 1.35}
    base = apply_point(base, flat)
    values = [0.01, 0.0075, 0.005, 0.0025, 0.0]
    df = wing_sweep(base, [("structure.damping", values)], tmp_path / "h.csv", jobs=1,
                    progress=False)
    modes = list(df["flutter_mode"])
    assert modes[0] == 4 and modes[-1] == 2  # mode 2 appears mid-sweep
    for g, row in zip(values, df.itertuples(), strict=True):
        clear_caches()
        cold = aeroflut.flutter(aeroflut.load_config(GOLAND, {**flat,
                                                              "structure.damping": g}),
                                search="modal").flutter
        assert (row.flutter_mode, row.flutter_speed) == (cold.mode, cold.speed)


def test_resumed_and_reversed_sweeps_write_the_bytes_of_a_fresh_one(tmp_path):
    """A sweep resumed from some of its rows (gaps: those chunks restart cold where a
    point is missing), and one whose points run backwards (each then cold), write the
    file of the fresh run."""
    from aeroflut.io.config import read_yaml
    from aeroflut.studies.study import wing_sweep
    from aeroflut.studies.sweep.evaluation import evaluate_point

    base = read_yaml(GOLAND)
    base["analysis"] = {**base.get("analysis", {}), "n_modes": 3}
    grid = [("inertia.cg_offset", [0.18, 0.19, 0.2, 0.21, 0.22])]
    fresh = tmp_path / "fresh.csv"
    wing_sweep(base, grid, fresh, jobs=1, progress=False)
    resumed = tmp_path / "resumed.csv"
    wing_sweep(base, grid, resumed, jobs=1, progress=False)
    lines = resumed.read_text().splitlines(keepends=True)
    resumed.write_text("".join(lines[:2] + lines[4:5]))  # points 0 and 3 kept
    wing_sweep(base, grid, resumed, jobs=1, progress=False, resume=True)
    assert resumed.read_bytes() == fresh.read_bytes()

    def backwards(evaluate, tasks, jobs):
        for index, config in reversed(list(tasks)):
            yield evaluate_point(evaluate, index, config)

    rev = tmp_path / "reversed.csv"
    wing_sweep(base, grid, rev, jobs=1, progress=False, executor=backwards)
    assert rev.read_bytes() == fresh.read_bytes()
    assert pd.read_csv(fresh)["verified"].all()


def test_crossings_are_predicted_per_branch_and_direction():
    """`predicted_crossings` extrapolates each crossing of the last point from the points
    before it that have it; a branch with two crossings of one direction is not keyed."""
    history = [{(1, True): (0.30, 70.0)},
               {(1, True): (0.29, 71.0), (2, False): (0.5, 100.0)},
               {(1, True): (0.27, 72.0), (2, False): (0.6, 101.0)}]
    pred = predicted_crossings(history)
    assert pred[(1, True)] == pytest.approx((0.24, 73.0), rel=1e-12)  # quadratic
    assert pred[(2, False)] == pytest.approx((0.7, 102.0), rel=1e-12)  # linear
    assert predicted_crossings([]) == {}

    class Point:
        def __init__(self, mode, onset, k):
            self.mode, self.onset, self.reduced_frequency, self.frequency = mode, onset, k, 1.0

    class Result:
        crossings = [Point(1, True, 0.1), Point(1, False, 0.2), Point(1, True, 0.3),
                     Point(2, True, 0.4)]

    assert crossing_keys(Result()) == {(1, False): (0.2, 1.0), (2, True): (0.4, 1.0)}


@pytest.mark.parametrize("where", ["exact", "off the interval"])
def test_a_predicted_crossing_starts_the_newton_of_its_branch(where):
    """The modal search's Newton starts from a predicted crossing of the same branch and
    direction: from the exact one it takes fewer evaluations; one outside the modal
    crossing's k interval is ignored; the crossing's bits are the same either way."""
    problem = aeroflut.load_config(CONFIGS / "goland.yaml")
    clear_caches()
    cold = aeroflut.flutter(problem, search="modal")
    f = cold.flutter
    k = f.reduced_frequency * (1 if where == "exact" else 3)
    clear_caches()
    warm = aeroflut.flutter(problem, search="modal", starts={(f.mode, True): (k, f.frequency)})
    assert warm.flutter == f and warm.crossings == cold.crossings
    assert (warm.n_det < cold.n_det) == (where == "exact")
