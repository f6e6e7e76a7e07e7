"""Determinant evaluations of a sweep point by phase (the bench's sweeps, short grids).

``python -m benchmarks.phases [--only TEXT] [--full]``: for each sweep case of
`bench.CASES`, the mean n_det per point of `study.sweep_point` over its points in order
from a cold start, split by phase (natural frequencies: continued / scanned / counted;
the modal search's crossings: Newton / polish; its checks; exact tracking fallbacks;
divergence: scan / solve / certificate). Instruments by wrapping the functions of each
phase; the counts are machine-independent.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib
from collections import Counter

from aeroflut.caches import NEIGHBOUR, clear_caches
from aeroflut.numerics import determinant

try:  # the chunks of a sweep's grid (a grid point index), each started cold
    from aeroflut.studies.sweep.evaluation import chunk_length
except ImportError:  # a version without chunks: one continued run
    def chunk_length(n_points: int) -> int:
        return 10**9

from .bench import CASES

#: (module, function, phase): the innermost wrapped call names the phase of a count
PHASES = [
    ("aeroflut.solvers.modes", "_continued", "modes: continued"),
    ("aeroflut.solvers.modes", "_scanned", "modes: scanned"),
    ("aeroflut.solvers.modes", "_pieces", "modes: counted"),
    ("aeroflut.solvers.modes", "count_zeros_deflated", "modes: counted"),
    ("aeroflut.solvers.modes", "count_zeros_even_deflated", "modes: counted"),
    ("aeroflut.solvers.flutter.modal_search", "newton_crossing", "flutter: crossing Newton"),
    ("aeroflut.solvers.flutter.modal_search", "polish", "flutter: polish"),
    ("aeroflut.solvers.flutter.modal_search", "_modal_checks", "flutter: checks"),
    ("aeroflut.solvers.flutter.modal_search", "hump_extremum", "flutter: hump checks"),
    ("aeroflut.solvers.flutter.modal_search", "tracked_crossings", "flutter: tracking fallback"),
    ("aeroflut.solvers.flutter", "tracked_crossings", "flutter: tracking fallback"),
    ("aeroflut.solvers.divergence", "_first_sign_change", "divergence: scan"),
    ("aeroflut.solvers.divergence", "bracketed_real_roots", "divergence: solve"),
    ("aeroflut.solvers.divergence", "first_real_root", "divergence: certificate"),
    ("aeroflut.solvers.divergence", "count_zeros_deflated", "divergence: certificate"),
]
PHASES += [(m, f, p) for m, f, p in [
    ("aeroflut.solvers.flutter.continuation", "continued_crossing", "flutter: continued"),
    ("aeroflut.solvers.divergence", "_continued_root", "divergence: continued"),
]]

STACK: list[str] = ["other"]
TALLY: Counter = Counter()


def _wrap(fn, phase):
    @functools.wraps(fn)
    def run(*a, **kw):
        STACK.append(phase)
        try:
            return fn(*a, **kw)
        finally:
            STACK.pop()
    return run


@contextlib.contextmanager
def instrumented():
    """Count every determinant evaluation under the phase of its innermost call."""
    undo = []
    original = determinant._count

    def counted(count, n):
        TALLY[STACK[-1]] += int(n)
        original(count, n)

    determinant._count = counted
    undo.append((determinant, "_count", original))
    for mod, name, phase in PHASES:
        try:
            m = importlib.import_module(mod)
        except ImportError:
            continue
        if hasattr(m, name):
            undo.append((m, name, getattr(m, name)))
            setattr(m, name, _wrap(getattr(m, name), phase))
    try:
        yield TALLY
    finally:
        for m, name, fn in reversed(undo):
            setattr(m, name, fn)


def breakdown(case, full: bool = False) -> tuple[Counter, int, float]:
    """(mean n_det per point by phase, points, mean n_det per point as reported)."""
    from aeroflut.studies.study import sweep_point

    key, many, few = case.sweep
    values = many if full else few
    n = len(values)
    clear_caches()
    TALLY.clear()
    total = 0
    with instrumented():
        for i, v in enumerate(values):
            if i % chunk_length(n) == 0 and hasattr(NEIGHBOUR, "reset"):  # a chunk starts cold
                NEIGHBOUR.reset()
            fr, dr = sweep_point(case.problem({key: v}))
            total += fr.n_det + dr.n_det
    return Counter({k: c / n for k, c in TALLY.items()}), n, total / n


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append")
    ap.add_argument("--full", action="store_true")
    args = ap.parse_args(argv)
    for case in CASES:
        if case.sweep is None or (args.only and not any(t in case.name for t in args.only)):
            continue
        tally, n, mean = breakdown(case, args.full)
        print(f"{case.name}, {n} pts: {mean:.1f} det/point")
        for phase, c in sorted(tally.items(), key=lambda kv: -kv[1]):
            print(f"    {phase:32s} {c:7.1f}")


if __name__ == "__main__":
    main()
