"""aeroflut.caches: every process-wide cache in one place, emptied by `clear_caches`."""

import threading

import aeroflut
from aeroflut import caches
from aeroflut.caches import BoundedCache, LastItem
from aeroflut.studies.study import sweep_point
from tests.helpers import CONFIGS


def _sizes() -> list[int]:
    return [c.cache_info().currsize if hasattr(c, "cache_info") else len(c)
            for c in caches._ALL]


def test_clear_caches_empties_every_cache_and_the_results_do_not_change():
    """Loading two wings, a sweep point and a modal search fill every cache (section
    stiffnesses, operator factories of a uniform and of a span-varying wing and of its
    sections, modes, modal models, sweep neighbour, grids); `clear_caches` empties them
    all, and the same point computed cold gives the same result at a higher cost."""
    aeroflut.clear_caches()
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", {"structure.shear.R": 20.0})
    stored = aeroflut.load_config(CONFIGS / "goland.yaml", ["stores=[{at: 6.096, mass: 9.0}]"])
    cold = sweep_point(wing)[0]
    sweep_point(stored)
    sweep_point(aeroflut.load_config(CONFIGS / "goland.yaml", [  # a lifting surface
        "aero.theory=dlm", "aero.mach=0", "aero.panels_chordwise=2",
        "aero.panels_spanwise=4"]))
    sweep_point(aeroflut.load_config(CONFIGS / "goland.yaml", [  # corrected strips
        "aero.theory=corrected-strip", "aero.mach=0", "aero.panels_chordwise=2",
        "aero.panels_spanwise=4", "aero.pieces=2"]))
    assert all(n > 0 for n in _sizes()), _sizes()
    warm = sweep_point(wing)[0]
    assert warm.n_det < cold.n_det
    aeroflut.clear_caches()
    assert _sizes() == [0] * len(caches._ALL)
    again = sweep_point(wing)[0]
    assert again.n_det == cold.n_det and again.flutter == cold.flutter


def test_every_cache_is_registered():
    named = (caches.OPERATOR_FACTORY, caches.SPAN_FACTORY, caches.SECTION_FACTORY,
             caches.STRUCTURES, caches.MODES, caches.DIVERGENCE, caches.MODAL_MODELS,
             caches.QUADRATURES,
             caches.NEIGHBOUR,
             caches.DLM_AICS, caches.DLM_STEADY, caches.DLM_TABLES, caches.DLM_LAST_TABLE,
             caches.STRIP_WINGS, caches.STRIP_VALUES)
    assert {id(c) for c in named} <= {id(c) for c in caches._ALL}
    assert aeroflut.clear_caches is caches.clear_caches


def test_last_item_is_found_by_identity_only():
    last = LastItem()
    caches._ALL.remove(last)  # a private instance: not one of aeroflut's caches
    key, twin = [1.0], [1.0]
    last.put(key, "value")
    assert last.get(key) == "value" and last.get(twin) is None and last.get(None) is None
    assert len(last) == 1
    last.clear()
    assert last.get(key) is None and len(last) == 0


def test_bounded_cache_is_fifo_and_safe_for_threads():
    size = 3
    cache = BoundedCache(size)
    caches._ALL.remove(cache)
    for i in range(5):
        cache.put(i, str(i))
    assert [cache.get(i) for i in range(5)] == [None, None, "2", "3", "4"]
    cache.put(3, "again")  # a present key does not evict
    assert cache.get(2) == "2" and cache.get(3) == "again"

    def hammer(offset):
        for i in range(2000):
            cache.put((offset, i % 7), i)
            cache.get((offset, (i + 3) % 7))

    threads = [threading.Thread(target=hammer, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(cache) == size
