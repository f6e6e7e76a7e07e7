"""Every process-wide cache of aeroflut, in one place, and `clear_caches` to empty them.

A cache never changes a result, only its cost: a hit gives what the computation would
give (a sweep's CSV does not depend on the order of its points, nor on which points ran
in the same process). `clear_caches` returns a process to its cold state (benchmarks of
cold runs, tests of the cold path).

The caches, and whether they are safe for threads (a Dask worker may run several points
at once in one process):

    OPERATOR_FACTORY  the `OperatorFactory` of the last wing asked for: a sweep point
                      builds the in-vacuo, flutter and static operators of one wing
                      (`model.operator.uniform_factory`). Safe: one tuple replaced at once.
    SPAN_FACTORY      the same for a span-varying wing (`model.span.span_factory`: its
                      pieces, sections and node matrices). Safe: as OPERATOR_FACTORY.
    SECTION_FACTORY   the `OperatorFactory` of a section of a span-varying wing by its
                      structure (`model.operator.section_factory`: the Magnus steps of a
                      varying segment build ~100 sections a wing). Safe: a lock.
    STRUCTURES        the sectional stiffness of a ``structure`` mapping by its inputs
                      (`io.sections`: the same stations of the wings of a sweep).
                      Safe: a lock.
    WINGS             the `Wing` of a config's airframe sections by their inputs
                      (`config.problem_from_dict`: the points of a sweep over the flow,
                      the theory or the analysis share one wing, and with it every cache
                      keyed by the wing). Safe: a lock.
    STRIP_WINGS       the wing cut into a theory's spanwise strip pieces by (airframe,
                      pieces) (`model.pieces.with_strip_pieces`: the problems of a sweep over
                      the flow share it, and with it every cache keyed by the wing).
                      Safe: a lock.
    STRIP_VALUES      the spanwise c_l_alpha and a_c of a corrected strip theory by
                      (planform, boxes, Mach) (`aero.corrected_strip.strip_values`: one
                      steady vortex-lattice solve per planform and Mach). Safe: a lock.
    MODES             `ModesResult` by in-vacuo operator (`solvers.modes`). Safe: a lock.
    DIVERGENCE        the first real root of the static determinant, certified, by
                      the determinant's function: static operator, lambda_div -> q_n
                      map and scan points (`solvers.divergence`: a sweep over the
                      inertia, the density or the damping solves it once). Safe: a lock.
    MODAL_MODELS      `ModalModel` by structure and frequencies (`solvers.modal`). Safe:
                      a lock.
    QUADRATURES       the quadrature points and strip groups of a chain's modal model by
                      its layout and strips (`solvers.modal`: the points of a sweep over
                      a span-varying wing's inertia keep them). Safe: a lock.
    NEIGHBOUR         the in-vacuo operator, the frequencies, the flutter crossings and
                      the divergence roots of the last sweep points of each kind of wing,
                      continued by the next
                      (`studies.study`), emptied at the start of each chunk of a sweep's
                      grid (`studies.sweep.evaluation`). Safe: one store per thread
                      (`ThreadStore`: each thread continues its own chunk).
    `memoized` grids  pure functions of numbers (the reduced-frequency and lambda_div
                      grids, Gauss-Legendre nodes). Safe: `functools.lru_cache` (two
                      threads may compute one entry once each, with the same value).

This module imports nothing from aeroflut, so that every layer may keep its state here.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from functools import lru_cache
from typing import Any

#: the cached callables and stores, emptied by `clear_caches`
_ALL: list[Any] = []


class BoundedCache:
    """A small first-in-first-out cache of ``size`` entries, safe for threads (a lock)."""

    def __init__(self, size: int):
        self.size = size
        self._items: dict = {}
        self._lock = threading.Lock()
        _ALL.append(self)

    def get(self, key):
        """The value stored under ``key``, or None."""
        with self._lock:
            return self._items.get(key)

    def put(self, key, value) -> None:
        """Store ``value`` under ``key``, dropping the oldest entry when full."""
        with self._lock:
            if key not in self._items and len(self._items) >= self.size:
                self._items.pop(next(iter(self._items)))
            self._items[key] = value

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)


class LastItem:
    """The value of the last key stored, found again by identity (``key is``): for frozen
    objects asked for several times in a row. Safe for threads: the (key, value) pair is
    one tuple, replaced at once."""

    def __init__(self):
        self._item: tuple = (None, None)
        _ALL.append(self)

    def get(self, key):
        """The value stored with this very object ``key``, or None."""
        item = self._item
        return item[1] if item[0] is key and key is not None else None

    def put(self, key, value) -> None:
        self._item = (key, value)

    def clear(self) -> None:
        self._item = (None, None)

    def __len__(self) -> int:
        return int(self._item[0] is not None)


class ThreadStore:
    """A store of its own for each thread (`threading.local`): the state a thread carries
    from one point of a chunk to the next, which another thread's points must not see.
    `clear` empties it for every thread, `reset` for the calling thread only."""

    def __init__(self):
        self._local = threading.local()
        _ALL.append(self)

    def _items(self) -> dict:
        items = getattr(self._local, "items", None)
        if items is None:
            items = self._local.items = {}
        return items

    def get(self, key):
        """The value this thread stored under ``key``, or None."""
        return self._items().get(key)

    def put(self, key, value) -> None:
        self._items()[key] = value

    def reset(self) -> None:
        """Empty this thread's store (a chunk of a sweep starts cold)."""
        self._items().clear()

    def clear(self) -> None:
        self._local = threading.local()

    def __len__(self) -> int:
        return len(self._items())


def memoized(maxsize: int) -> Callable[[Callable], Callable]:
    """`functools.lru_cache` for pure functions of numbers, emptied by `clear_caches`."""

    def decorate(fn: Callable) -> Callable:
        cached = lru_cache(maxsize=maxsize)(fn)
        _ALL.append(cached)
        return cached

    return decorate


#: section factories kept (a varying segment's step doubling asks for ~100 sections)
SECTION_FACTORY_SIZE = 512
#: section stiffnesses kept (as SECTION_FACTORY_SIZE)
STRUCTURES_SIZE = 512
#: wings kept by `config.problem_from_dict` (keyed by their airframe sections' inputs)
WINGS_SIZE = 8
#: results kept by `solvers.modes.natural_frequencies` (keyed by the in-vacuo operator)
MODES_SIZE = 16
#: roots kept by `solvers.divergence.divergence` (keyed by the static determinant)
DIVERGENCE_SIZE = 16
#: models kept by `solvers.modal.modal_model` (keyed by the structure and frequencies)
MODAL_SIZE = 8
#: chains' quadratures kept by `solvers.modal` (keyed by layout and strips)
QUADRATURES_SIZE = 8
#: the doublet lattice's factored influence matrices kept (by lattice, Mach, k: a table of
#: generalised forces asks for one per reduced frequency)
DLM_AIC_SIZE = 48
#: its steady (VLM) influence matrices (by lattice and Mach) and tables of generalised
#: forces (by lattice, Mach and modes) kept
DLM_STEADY_SIZE = 8
DLM_TABLE_SIZE = 8
#: wings cut into strip pieces kept (`model.pieces.with_strip_pieces`), and the corrected
#: strips' spanwise values kept (`aero.corrected_strip.strip_values`)
STRIP_WINGS_SIZE = 8
STRIP_VALUES_SIZE = 16

OPERATOR_FACTORY = LastItem()
SPAN_FACTORY = LastItem()
#: the doublet lattice's table of generalised forces of the last modes asked for
DLM_LAST_TABLE = LastItem()
SECTION_FACTORY = BoundedCache(SECTION_FACTORY_SIZE)
STRUCTURES = BoundedCache(STRUCTURES_SIZE)
WINGS = BoundedCache(WINGS_SIZE)
MODES = BoundedCache(MODES_SIZE)
DIVERGENCE = BoundedCache(DIVERGENCE_SIZE)
MODAL_MODELS = BoundedCache(MODAL_SIZE)
QUADRATURES = BoundedCache(QUADRATURES_SIZE)
NEIGHBOUR = ThreadStore()
DLM_AICS = BoundedCache(DLM_AIC_SIZE)
DLM_STEADY = BoundedCache(DLM_STEADY_SIZE)
DLM_TABLES = BoundedCache(DLM_TABLE_SIZE)
STRIP_WINGS = BoundedCache(STRIP_WINGS_SIZE)
STRIP_VALUES = BoundedCache(STRIP_VALUES_SIZE)


def clear_caches() -> None:
    """Empty every cache of this process: the next analysis runs cold, as in a fresh
    process (the results are the same)."""
    for cache in _ALL:
        (cache.cache_clear if hasattr(cache, "cache_clear") else cache.clear)()
