"""Cost benchmark of the exact flutter solver and of the modal p-k baseline.

``python -m benchmarks.bench [--short] [--json] [--only TEXT]`` prints one row per case and method:

    case | method | points | ms/point | det/point | ms/det | point/det | error [%] | vs exact

Methods: ``exact`` is `flutter` with the exact tracking (every branch and crossing, the
complete V-g-f diagram); ``modal (onset)`` is the critical onset by the modal search
(``flutter(..., search="modal")``, exact crossing); ``p-k N=`` the modal p-k
baseline. Each of these runs cold, as on a fresh process (no cached natural frequencies).
``sweep point`` is one point of a parametric sweep as `aeroflut sweep` computes it
(`study.sweep_point`: flutter onset and divergence, continued from the previous point
within chunks of `evaluation.chunk_length` points, each started cold), the points taken
in order; a case with a ``baseline`` (the
span-varying wings against the uniform Goland wing, the same sweep) labels its row with
its time per point over the baseline's, measured in the same run (the passes of all the
sweeps alternate), and the target of that ratio. ``sample`` is a Monte Carlo run as
`aeroflut sample` makes it (`sample.run_sample`: scrambled Sobol, the CSV written, on all
cores; the method label gives its wall time).

* ms/point : median wall time of one solution [ms] (one process: per point per core; for
  a sweep, the median over its points in the fastest of SWEEP_PASSES passes; for a
  sample, its wall time times the workers over the samples)
* det/point : determinant evaluations per solution (``n_det``; for p-k only the
  natural-frequency search evaluates determinants), mean over the points of a sweep
* ms/det : median time of one precise determinant evaluation (``determinant.log_det``;
  ``piecewise.log_det`` on the chain of a span-varying wing) on the case's operator at
  its flutter point, measured in the same run [ms]
* point/det : ms/point / ms/det, the cost of a point in determinant evaluations
  (compare with det/point: the rest is overhead)
* error [%] : flutter speed against the exact tracking (0 for the exact rows; for a sweep
  the largest over every tenth point)
* vs exact : time per point relative to the exact tracking on the same case, same run

The p-k rows use the smallest number of modes N for which the p-k flutter speed is
within `PK_TOLERANCE` of the exact one ("equal accuracy"). Timings use
``time.perf_counter`` after a warm-up run, medians of 5 repeats (``--short``: one run,
warmed up once, and a 20-point sweep instead of 500). The case table `CASES` is
shared with the tests (tests/unit/test_bench.py).

``--only TEXT`` (repeatable) measures only the cases whose name contains TEXT, with
their baselines, and skips the start-up table.

A second table times the command line from a fresh process (`STARTUP`): ``aeroflut
--version``, ``aeroflut check``, a Goland ``aeroflut flutter`` (a uniform wing: the
NumPy/SciPy twins, `numerics.backend`) and one of the 10-segment wing with a store
(numba's kernels from their cache), each the median wall time [s] of 5 runs
(``--short``: 2) and its CPU time [s] (the wall time of an idle machine; on a loaded one
the wall time grows, the CPU time does not), against its target wall time (`STARTUP`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from aeroflut.caches import NEIGHBOUR, clear_caches
from aeroflut.errors import ConfigError
from aeroflut.io.config import CONFIG_DIR, load_config, problem_from_dict
from aeroflut.io.problem import Problem
from aeroflut.numerics.determinant import log_det_of
from aeroflut.solvers.flutter import flutter
from aeroflut.solvers.flutter.problem import FlutterProblem
from aeroflut.solvers.pk import pk_flutter
from aeroflut.studies.sample import parse_distribution, run_sample, sample_points
from aeroflut.studies.study import sweep_point
from aeroflut.studies.sweep import apply_point
from aeroflut.studies.sweep.evaluation import chunk_length

#: relative flutter-speed error at which p-k counts as "as accurate as" the exact solver
PK_TOLERANCE = 1e-3
#: mode counts tried, in order, to reach PK_TOLERANCE
PK_MODES = (2, 3, 4, 5, 6, 8, 10, 12)
#: cold passes over a sweep; the least disturbed (fastest) median is reported
SWEEP_PASSES = 3
#: the commands timed from a fresh process and their target wall times [s]
STARTUP = (
    (("--version",), 0.3),
    (("check", "configs/goland.yaml"), 0.3),
    (("flutter", "configs/goland.yaml"), 0.8),  # a uniform wing: the NumPy/SciPy twins
    # a chain of pieces: numba's kernels, loaded from their cache (no target)
    (("flutter", "configs/goland_stepped_store.yaml"), None),
)
STARTUP_COLUMNS = ("command", "wall [s]", "cpu [s]", "target [s]")


@dataclass(frozen=True)
class Case:
    """One benchmark case.

    name : label; config : file in configs/; overrides : ``KEY=VALUE`` items (as ``--set``);
    sweep : for a parametric sweep, (dotted key, full-run values, short-run values);
    sample : for a Monte Carlo run, (``--dist`` texts, full-run samples, short-run samples);
    pk : also time the p-k method at equal accuracy;
    baseline : for a sweep, (name of the case it is compared with, target of the ratio of
    their times per point [-]): the baseline is measured in the same run, its passes
    alternating with the case's (`_sweeps`)
    """

    name: str
    config: str
    overrides: tuple[str, ...] = ()
    sweep: tuple[str, tuple[float, ...], tuple[float, ...]] | None = None
    sample: tuple[tuple[str, ...], int, int] | None = None
    pk: bool = False
    baseline: tuple[str, float] | None = None

    def problem(self, extra: dict | None = None) -> Problem:
        """The problem of the case (its config with the overrides and ``extra``)."""
        items = [*self.overrides, *(f"{k}={v!r}" for k, v in (extra or {}).items())]
        return load_config(CONFIG_DIR / self.config, items)


def _values(n: int) -> tuple[float, ...]:
    return tuple(float(x) for x in np.geomspace(0.1, 1000.0, n))


def _linear(lo: float, hi: float, n: int) -> tuple[float, ...]:
    return tuple(float(x) for x in np.linspace(lo, hi, n))


#: the sweep of the span-varying cases and of their uniform baseline: x_alpha (inherited
#: by every segment), which moves the natural frequencies as a structural sweep does
X_ALPHA = ("inertia.cg_offset", _linear(0.1, 0.3, 100), _linear(0.1, 0.3, 20))
#: the baseline of the span-varying cases
UNIFORM = "x_alpha sweep (Goland uniform)"
#: the lifting-surface case, and the densities of its sweep points [kg/m^3]
LIFTING = "Goland DLM 12 x 48, M = 0"
LIFTING_DENSITIES = (0.9, 1.0, 1.1, 1.2, 1.3)


#: 5 % scatter (normal, SD 5 % of the mean) in EI, GJ and x_alpha of the Goland wing
SCATTER = ("structure.beam.EI=normal(9.77e6,4.885e5)",
           "structure.beam.GJ=normal(0.987e6,4.935e4)", "inertia.cg_offset=normal(0.2,0.01)")
#: sampled configs whose determinant evaluations are counted in-process (the run's
#: workers do not report them)
SAMPLE_COUNTED = 20


#: the benchmark cases (shared with tests/unit/test_bench.py)
CASES: list[Case] = [
    Case("Goland FW", "goland.yaml", pk=True),
    Case("Goland WR", "goland.yaml", ("structure.warping=restrained",), pk=True),
    Case("WR shear R=100, sweep 30", "goland_wr_shear.yaml", ("geometry.sweep=30",), pk=True),
    Case("R sweep (WR shear)", "goland_wr_shear.yaml",
         sweep=("structure.shear.R", _values(500), _values(20))),
    Case("Monte Carlo, EI, GJ, x_alpha 5 %", "goland.yaml",
         sample=(SCATTER, 1000, 20)),
    # the targets of a span-varying sweep point: at most 2.5x (10 segments and a store)
    # and 3x (a linear taper) the time of the uniform one (their baselines)
    Case(UNIFORM, "goland.yaml", sweep=X_ALPHA),
    Case("x_alpha sweep (10 segments + tip store)", "goland_stepped_store.yaml",
         sweep=X_ALPHA, baseline=(UNIFORM, 2.5)),
    Case("x_alpha sweep (linear taper 0.5)", "goland_tapered.yaml", sweep=X_ALPHA,
         baseline=(UNIFORM, 3.0)),
    # the doublet lattice at its default boxes, a fixed Mach number (`_lifting`)
    Case(LIFTING, "goland.yaml", ("aero.theory=dlm", "aero.mach=0")),
]

#: the table's columns, in order
COLUMNS = ("case", "method", "points", "ms/point", "det/point", "ms/det", "point/det",
           "error [%]", "vs exact")


def _timed(fn, repeats: int, warm_up: bool = True):
    """(median wall time [s], last result) of ``fn()``, after one warm-up call."""
    if warm_up:
        fn()
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def det_time(wing: Problem, k: float, omega: float, *, calls: int = 20, repeats: int = 15) -> float:
    """Median time of one precise `determinant.log_det_of` (`determinant.log_det`, or
    `piecewise.log_det` on the chain of a span-varying wing) on the flutter operator at
    (k, omega) [s]."""
    op = FlutterProblem(wing).operator(k)
    A = op.matrix(omega**2)
    log_det_of(A, op.n_disp, op.layout, stiff=op.stiff)  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            log_det_of(A, op.n_disp, op.layout, stiff=op.stiff)
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def _row(case, method, points, t_point, n_det, t_det, error, t_exact) -> dict:
    return {
        "case": case, "method": method, "points": int(points), "ms/point": 1e3 * t_point,
        "det/point": float(n_det), "ms/det": 1e3 * t_det, "point/det": t_point / t_det,
        "error [%]": 100 * error, "vs exact": t_point / t_exact,
    }


def _cold(fn):
    """``fn`` run as on a fresh process: every cache empty (`clear_caches`)."""
    def run():
        clear_caches()
        return fn()

    return run


def _single(case: Case, repeats: int) -> list[dict]:
    wing = case.problem()
    warm = repeats > 1  # a short run is warmed up once, in `run`
    t_exact, res = _timed(_cold(lambda: flutter(wing)), repeats, warm)
    f = res.flutter
    t_det = det_time(wing, f.reduced_frequency, f.frequency, repeats=max(3, 3 * repeats))
    rows = [_row(case.name, "exact", 1, t_exact, res.n_det, t_det, 0.0, t_exact)]
    t_m, m = _timed(_cold(lambda: flutter(wing, search="modal")), repeats, warm)
    err = m.flutter.speed / f.speed - 1
    rows.append(_row(case.name, "modal (onset)", 1, t_m, m.n_det, t_det, err, t_exact))
    if case.pk:
        for n in PK_MODES:
            pk = pk_flutter(wing, n)
            err = abs(pk.flutter.speed / f.speed - 1) if pk.flutter else math.inf
            if err <= PK_TOLERANCE:
                break
        t_pk, pk = _timed(_cold(lambda n=n: pk_flutter(wing, n)), repeats, warm_up=False)
        err = pk.flutter.speed / f.speed - 1
        rows.append(_row(case.name, f"p-k N={n}", 1, t_pk, pk.n_det, t_det, err, t_exact))
    return rows


def _lifting(case: Case, repeats: int) -> list[dict]:
    """A lifting-surface theory (`solvers.instability`): flutter cold (the table of
    generalised forces, the p-k and its two convergence solves), the table alone, the
    p-k alone on a kept table, and the sweep points over density that reuse the table
    (flutter and divergence, both checked: `study.sweep_point`), each against the exact
    strip tracking of the same wing ("vs exact"); no error column (no exact answer)."""
    from aeroflut import caches
    from aeroflut.solvers.instability import flutter_of
    from aeroflut.solvers.modal import modal_model

    problem = case.problem()
    strip = load_config(CONFIG_DIR / case.config)
    warm = repeats > 1
    t_exact, _ = _timed(_cold(lambda: flutter(strip)), repeats, warm)
    t_det = det_time(strip, 0.5, 70.0, repeats=3)
    t_cold, res = _timed(_cold(lambda: flutter_of(problem)), repeats, warm_up=False)
    model = modal_model(problem, 8)

    def table():
        for store in (caches.DLM_AICS, caches.DLM_STEADY, caches.DLM_TABLES,
                      caches.DLM_LAST_TABLE):
            store.clear()
        return problem.theory.table(model, problem.wing.sweep)

    t_table, _ = _timed(table, repeats, warm_up=False)
    t_pk, pk = _timed(lambda: pk_flutter(problem, 8), repeats)
    wings = [problem.with_flight(replace(problem.flight, density=rho))
             for rho in LIFTING_DENSITIES]
    times = []
    for w in wings:
        t0 = time.perf_counter()
        sweep_point(w)
        times.append(time.perf_counter() - t0)
    nan = math.nan
    return [_row(case.name, "flutter, cold (table, p-k, checks)", 1, t_cold, res.n_det,
                 t_det, nan, t_exact),
            _row(case.name, "table of forces (9 k)", 1, t_table, 0, t_det, nan, t_exact),
            _row(case.name, "p-k, table kept", 1, t_pk, pk.n_det, t_det, nan, t_exact),
            _row(f"{case.name}, {len(wings)} densities", "sweep point, table kept",
                 len(wings), statistics.median(times), 0, t_det, nan, t_exact)]


def _sweep_pass(wings: list[Problem]) -> tuple[float, list[int], list]:
    """One cold pass over a sweep's points in order, each as `study.sweep_point` computes
    it (flutter onset and divergence, continued from the previous point within its
    chunk): (median time per point [s], n_det of each point, flutter point of each)."""
    clear_caches()
    times, dets, points = [], [], []
    for i, w in enumerate(wings):
        if i % chunk_length(len(wings)) == 0:  # a chunk starts cold, as in a sweep
            NEIGHBOUR.reset()
        t0 = time.perf_counter()
        fr, dr = sweep_point(w)
        times.append(time.perf_counter() - t0)
        dets.append(fr.n_det + dr.n_det)
        points.append(fr.flutter)
    return statistics.median(times), dets, points


def _sweeps(cases: list[Case], short: bool) -> dict[str, dict]:
    """The row of each sweep case (by name), from a cold start, in SWEEP_PASSES passes:
    the median time per point of the fastest pass (as `timeit`: the others were
    disturbed by the machine). The passes of all the cases alternate (a pass of each,
    then the next), so that a drift of the machine's speed reaches a case and its
    baseline alike. The error column is the largest flutter-speed difference to the
    exact tracking, checked on every tenth point."""
    wings = {}
    for case in cases:
        key, full, few = case.sweep
        wings[case.name] = [case.problem({key: v}) for v in (few if short else full)]
        if not short:
            sweep_point(wings[case.name][0])  # warm-up (compilation, imports)
    medians: dict[str, list[float]] = {case.name: [] for case in cases}
    last = {}
    for _ in range(1 if short else SWEEP_PASSES):
        for case in cases:
            t, dets, points = _sweep_pass(wings[case.name])
            medians[case.name].append(t)
            last[case.name] = dets, points
    return {case.name: _sweep_row(case, wings[case.name], min(medians[case.name]),
                                  *last[case.name]) for case in cases}


def _sweep_row(case: Case, wings: list[Problem], t_point: float, dets: list[int],
               points: list) -> dict:
    """The row of a sweep case from its fastest median per point [s] and a pass's
    evaluations and flutter points (`_sweeps`)."""
    err, t_exact = 0.0, []
    for w, p in list(zip(wings, points, strict=True))[::10]:
        t0 = time.perf_counter()
        ref = _cold(lambda w=w: flutter(w, search="tracking"))().flutter
        t_exact.append(time.perf_counter() - t0)
        if (ref is None) != (p is None):
            err = math.inf
        elif ref is not None:
            err = max(err, abs(p.speed / ref.speed - 1))
    w, f = next((w, p) for w, p in zip(wings, points, strict=True) if p is not None)
    t_det = det_time(w, f.reduced_frequency, f.frequency)
    return _row(f"{case.name}, {len(wings)} pts", "sweep point", len(wings), t_point,
                statistics.mean(dets), t_det, err, statistics.median(t_exact))


def _sample(case: Case, short: bool) -> list[dict]:
    """A Monte Carlo run as `aeroflut sample` makes it, cold, on every core (in-process for
    the short run); its wall time. det/point and the error (the CSV's flutter speeds
    against the exact tracking, at ten samples) are checked afterwards, in-process."""
    texts, full, few = case.sample
    n = few if short else full
    jobs = 1 if short else os.cpu_count() or 1
    dists = [parse_distribution(t) for t in texts]
    base = case.problem().config
    clear_caches()
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        df = run_sample(base, dists, n, Path(tmp) / "sample.csv", jobs=jobs, progress=False)
        wall = time.perf_counter() - t0
    configs = [apply_point(base, p) for p in sample_points(dists, n)]
    clear_caches()
    dets = []
    for c in configs[:SAMPLE_COUNTED]:
        fr, dr = sweep_point(problem_from_dict(c))
        dets.append(fr.n_det + dr.n_det)
    err, t_exact = 0.0, []
    for i in range(0, n, max(1, n // 10)):
        t0 = time.perf_counter()
        ref = _cold(lambda c=configs[i]: flutter(problem_from_dict(c), search="tracking"))()
        t_exact.append(time.perf_counter() - t0)
        err = max(err, abs(df["flutter_speed"][i] / ref.flutter.speed - 1))
    f = ref.flutter
    t_det = det_time(problem_from_dict(configs[i]), f.reduced_frequency, f.frequency)
    return [_row(f"{case.name}, {n} samples", f"sample ({jobs} jobs, {wall:.1f} s)", n,
                 wall * jobs / n, statistics.mean(dets), t_det, err,
                 statistics.median(t_exact))]


def with_baselines(cases: list[Case]) -> list[Case]:
    """``cases`` with the baseline of each (from `CASES`) inserted before it where it is
    not already measured earlier."""
    named = {c.name: c for c in CASES}
    out: list[Case] = []
    for case in cases:
        if case.baseline and case.baseline[0] not in {c.name for c in out}:
            out.append(named[case.baseline[0]])
        if case not in out:
            out.append(case)
    return out


def select(only: list[str] | None) -> list[Case]:
    """The cases whose name contains one of the texts ``only`` (case-insensitive; None:
    all), with their baselines (`with_baselines`).

    Raises:
        ConfigError: no case matches a text.
    """
    if not only:
        return list(CASES)
    picked = []
    for text in only:
        found = [c for c in CASES if text.lower() in c.name.lower()]
        if not found:
            raise ConfigError("--only", text, "matches no case; the cases: "
                              + "; ".join(c.name for c in CASES))
        picked += [c for c in found if c not in picked]
    return with_baselines(picked)


def run(short: bool = False, cases: list[Case] | None = None) -> list[dict]:
    """Measure every case (with its baseline, `with_baselines`); returns the table rows
    (dicts keyed by `COLUMNS`)."""
    repeats = 1 if short else 5
    cases = with_baselines(CASES if cases is None else cases)
    if short:  # one warm-up of both solvers (imports, caches) for the whole run
        wing = load_config(CONFIG_DIR / "goland.yaml")
        flutter(wing)
        pk_flutter(wing, 2)
    rows: list[dict] = []
    sweeps = _sweeps([case for case in cases if case.sweep], short)
    per_point: dict[str, float] = {}  # ms/point of each sweep case of this run
    for case in cases:
        new = ([sweeps[case.name]] if case.sweep else _sample(case, short) if case.sample
               else _lifting(case, repeats) if not case.problem().theory.local
               else _single(case, repeats))
        if case.sweep:
            per_point[case.name] = new[0]["ms/point"]
        if case.baseline:
            name, target = case.baseline
            ratio = new[0]["ms/point"] / per_point[name]
            new[0]["method"] += f", {ratio:.2f}x uniform (target {target:g}x)"
        rows += new
    return rows


def _command() -> list[str]:
    """The `aeroflut` console script of this interpreter (``python -m aeroflut`` if none)."""
    exe = Path(sys.executable).with_name("aeroflut")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "aeroflut"]


def startup(repeats: int = 5) -> list[dict]:
    """Wall and CPU time [s] of each `STARTUP` command in a fresh process: medians of
    ``repeats`` runs (rows keyed by `STARTUP_COLUMNS`)."""
    import resource
    import subprocess

    root = CONFIG_DIR.parent  # the package: its configs/ as in a checkout
    rows = []
    for args, target in STARTUP:
        walls, cpus = [], []
        for _ in range(repeats):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run([*_command(), *args], cwd=root, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            walls.append(time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpus.append(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime)
        rows.append({"command": "aeroflut " + " ".join(args), "wall [s]": statistics.median(walls),
                     "cpu [s]": statistics.median(cpus), "target [s]": target})
    return rows


def format_table(rows: list[dict], columns: tuple[str, ...] = COLUMNS) -> str:
    """The rows as an aligned text table."""
    fmt = {"points": "{:d}", "ms/point": "{:.1f}", "det/point": "{:.0f}", "ms/det": "{:.4f}",
           "point/det": "{:.0f}", "error [%]": "{:.2e}", "vs exact": "{:.3f}",
           "wall [s]": "{:.3f}", "cpu [s]": "{:.3f}", "target [s]": "{:.1f}"}
    cells = [["–" if r[c] is None else fmt.get(c, "{}").format(r[c]) for c in columns]
             for r in rows]
    widths = [max(len(c), *(len(x[i]) for x in cells)) for i, c in enumerate(columns)]
    def line(xs):
        pairs = enumerate(zip(xs, widths, strict=True))
        return "  ".join(x.ljust(w) if i < 2 else x.rjust(w) for i, (x, w) in pairs)

    return "\n".join([line(columns), line(["-" * w for w in widths]), *map(line, cells)])


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.bench", description=__doc__
                                     .split("\n")[0])
    parser.add_argument("--short", action="store_true", help="one repeat, a 20-point sweep")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    parser.add_argument("--only", action="append", metavar="TEXT",
                        help="only the cases whose name contains TEXT (repeatable), with "
                        "their baselines; no start-up table")
    args = parser.parse_args(argv)
    try:
        cases = select(args.only)
    except ConfigError as exc:
        parser.exit(2, f"Error: {exc}\n")
    rows = run(short=args.short, cases=cases)
    start = [] if args.only else startup(repeats=2 if args.short else 5)
    if args.json:
        print(json.dumps({"cases": rows, "startup": start}, indent=2))
    else:
        print(format_table(rows))
        if start:
            print()
            print(format_table(start, STARTUP_COLUMNS))
    sys.stdout.flush()
    return rows


if __name__ == "__main__":
    main()
