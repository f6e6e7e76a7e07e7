"""Cost growth of `aeroflut sweep`: its wall time against the number of points and the jobs.

``python -m benchmarks.growth [--short] [--json] [--markdown] [--repeats N]`` times whole ``aeroflut
sweep`` commands, each in a fresh process as a user runs them (the console script, the CSV
written to a temporary directory, ``--quiet``): the Goland wing (configs/goland.yaml) over
x_alpha (``--param inertia.cg_offset --values 0.1:0.3:N``, the structural sweep of the
bench's x_alpha cases), for

* one point with ``--jobs 1``: the fixed cost of a process (imports, config, the first,
  cold point: the "start-up" of every other row);
* N = `COUNTS` points with ``--jobs 1`` and ``--jobs 2``;
* `BIG` points with ``--jobs 2`` and on a local Dask cluster of 2 single-threaded worker
  processes (``distributed.LocalCluster``, started here; its address passed to ``--executor
  dask --scheduler``), once with its workers restarted before the run (they import aeroflut
  and load the kernels, as the pool's spawned workers do) and once right after, warm (a
  cluster already running). Without ``dask.distributed`` these rows are skipped with a note.

Each row is the median wall time of `REPEATS` runs (``--short``: one run of 2 and 3 points
and of a 4-point "big" sweep: the machinery only, for the tests). The runs are interleaved
(every command once, then again), so that a change of the machine's load falls on every
row alike. Columns (`COLUMNS`):

* wall [s] : median wall time of the command (``time.perf_counter`` around the process)
* ms/point : wall time over the points [ms]
* reference, ratio : the reference row's wall time over this row's (above 1: this row is
  faster); a ``--jobs 2`` row against ``--jobs 1`` at the same N, a Dask row against
  ``--jobs 2`` at the same N; the ``--jobs 1`` rows are the references
* exponent : the local growth exponent d ln(wall) / d ln(N) from the previous N of the
  same jobs (1: proportional to N, 0: a fixed cost)
* start-up : the share of the wall time that is the one-point run's (the fixed cost of a
  process) [%]

Below the table: the growth exponents fitted over every N (of the wall time, and of the
wall time less the start-up), the cores and the load average before and after the runs
(the wall times of a loaded machine are longer, its ratios noisier).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from aeroflut.io.config import CONFIG_DIR

#: the swept wing and parameter, and the range of its values
CONFIG = CONFIG_DIR / "goland.yaml"
PARAM = "inertia.cg_offset"
RANGE = (0.1, 0.3)
#: the numbers of points of the growth rows, and of the --jobs 2 against Dask rows
COUNTS = (25, 50, 100, 200, 400)
BIG = 1000
#: the same for --short (the machinery only)
SHORT_COUNTS = (2, 3)
SHORT_BIG = 4
#: runs of each command; the median is reported
REPEATS = 5
#: the local Dask cluster: workers, threads per worker
DASK_WORKERS = 2
#: a run taking longer than this plus a second a point is stopped (an error) [s]
TIMEOUT = 300
COLUMNS = ("points", "jobs/executor", "wall [s]", "ms/point", "reference", "ratio",
           "exponent", "start-up [%]")


@dataclass(frozen=True)
class Run:
    """One timed command: ``points`` points on ``label`` (``--jobs J``, or a Dask row:
    ``dask`` with ``restart`` of its workers before each run)."""

    points: int
    label: str
    jobs: int = 1
    dask: bool = False
    restart: bool = False

    def args(self, out: Path, scheduler: str | None = None) -> list[str]:
        """The ``aeroflut sweep`` arguments of this run, its CSV ``out``."""
        lo, hi = RANGE
        args = ["sweep", str(CONFIG), "--param", PARAM, "--values", f"{lo}:{hi}:{self.points}",
                "--out", str(out), "--quiet"]
        if self.dask:
            return [*args, "--executor", "dask", "--scheduler", scheduler]
        return [*args, "--jobs", str(self.jobs)]


def plan(counts=COUNTS, big: int = BIG, dask: bool = True) -> list[Run]:
    """The runs of a table, in its row order: the one-point run, each N with --jobs 1
    and 2, and ``big`` points with --jobs 2 and (``dask``) on the Dask cluster."""
    runs = [Run(1, "--jobs 1")]
    for n in counts:
        runs += [Run(n, "--jobs 1", 1), Run(n, "--jobs 2", 2)]
    if big not in counts:
        runs.append(Run(big, "--jobs 2", 2))
    if dask:
        runs += [Run(big, f"dask, {DASK_WORKERS} workers restarted", dask=True, restart=True),
                 Run(big, f"dask, {DASK_WORKERS} workers warm", dask=True)]
    return runs


def command() -> list[str]:
    """The `aeroflut` console script of this interpreter (``python -m aeroflut`` if none)."""
    exe = Path(sys.executable).with_name("aeroflut")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "aeroflut"]


def environment() -> dict[str, str]:
    """The environment of a timed command: this one, with the directory this process
    imported aeroflut from first on PYTHONPATH, so that the command, its pool's workers
    and the Dask workers (started from this process) all run the same aeroflut (the
    checkout's, not another installed copy)."""
    import aeroflut

    root = str(Path(aeroflut.__file__).resolve().parents[1])
    path = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": root + (os.pathsep + path if path else "")}


def time_run(run: Run, directory: Path, scheduler: str | None = None) -> float:
    """Wall time [s] of ``run`` in a fresh process, its CSV in ``directory``.

    Raises:
        RuntimeError: the command failed, or its CSV does not have a row per point.
    """
    out = directory / f"sweep_{run.points}_{len(os.listdir(directory))}.csv"
    t0 = time.perf_counter()
    proc = subprocess.run([*command(), *run.args(out, scheduler)], cwd=directory,
                          env=environment(), stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True, timeout=TIMEOUT + run.points)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{run.label}, {run.points} points: exit {proc.returncode}: "
                           f"{proc.stderr.strip()[-2000:]}")
    with out.open() as f:
        rows = sum(1 for _ in f) - 1
    if rows != run.points:
        raise RuntimeError(f"{run.label}: {rows} rows in {out}, expected {run.points}")
    return wall


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported (the ``cluster`` extra)."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


class LocalDask:
    """A local Dask cluster of DASK_WORKERS single-threaded worker processes, for the
    Dask rows (``address``; `restart` gives it fresh workers)."""

    def __init__(self):
        from distributed import Client, LocalCluster

        self.cluster = LocalCluster(n_workers=DASK_WORKERS, threads_per_worker=1,
                                    processes=True, dashboard_address=None,
                                    silence_logs=40)  # logging.ERROR
        self.client = Client(self.cluster)
        self.address = self.cluster.scheduler_address

    def restart(self) -> None:
        """New worker processes (nothing imported, nothing cached)."""
        self.client.restart(wait_for_workers=True)
        self.client.wait_for_workers(DASK_WORKERS)

    def close(self) -> None:
        self.client.close()
        self.cluster.close()


def load() -> tuple[float, float, float] | None:
    """The 1, 5 and 15-minute load averages (None where the system has none)."""
    try:
        return tuple(round(x, 2) for x in os.getloadavg())
    except (AttributeError, OSError):  # pragma: no cover - no load average
        return None


def measure(counts=COUNTS, big: int = BIG, repeats: int = REPEATS,
            dask: bool | None = None, progress=None) -> dict:
    """Time the runs of `plan`, every command once per round, ``repeats`` rounds.

    ``dask``: the Dask rows (None: where ``dask.distributed`` is importable).
    ``progress``: called with a line after each run and each round. Returns ``{"rows": the table
    (`table`), "first": the wall times of the first round, "runs": every run's wall
    times, "note": why the Dask rows are missing or None, "cores", "load": before and
    after}``.
    """
    note = None
    if dask is None:
        dask = dask_available()
        if not dask:
            note = ("Dask rows skipped: dask.distributed is not importable "
                    "(pip install 'aeroflut[cluster]')")
    runs = plan(counts, big, dask)
    # the numba kernels of this aeroflut compiled and cached first, once (a fresh checkout
    # has none): else the first command, or each restarted Dask worker, would compile
    # them (minutes) inside its timed run
    from aeroflut.numerics import kernels

    kernels.warm_up()
    before = load()
    times: dict[Run, list[float]] = {r: [] for r in runs}
    cluster = LocalDask() if dask else None
    try:
        with tempfile.TemporaryDirectory(prefix="aeroflut-growth-") as tmp:
            for i in range(repeats):
                for run in runs:
                    if run.restart:
                        cluster.restart()
                    directory = Path(tmp) / str(len(os.listdir(tmp)))
                    directory.mkdir()
                    times[run].append(time_run(run, directory, cluster and cluster.address))
                    if progress:
                        progress(f"{run.points} points, {run.label}: {times[run][-1]:.2f} s")
                if progress:
                    progress(f"round {i + 1}/{repeats} done, load {load()}")
    finally:
        if cluster:
            cluster.close()
    walls = {r: statistics.median(t) for r, t in times.items()}
    return {"rows": table(runs, walls), "first": [times[r][0] for r in runs],
            "runs": [times[r] for r in runs], "note": note,
            "cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
            else os.cpu_count(), "load": {"before": before, "after": load()},
            "exponents": exponents(runs, walls, counts)}


def table(runs: list[Run], walls: dict[Run, float]) -> list[dict]:
    """The rows (dicts keyed by `COLUMNS`) of the runs and their wall times [s]."""
    start = walls[runs[0]]
    rows, last = [], {}
    for run in runs:
        wall = walls[run]
        ref = None
        if run.dask:
            ref = next((r for r in runs if r.points == run.points and r.jobs == 2
                        and not r.dask), None)
        elif run.jobs == 2:
            ref = next((r for r in runs if r.points == run.points and r.jobs == 1
                        and not r.dask and r is not runs[0]), None)
        exponent = math.nan
        prev = last.get(run.label)
        if prev is not None and run.points != prev.points and run is not runs[0]:
            exponent = math.log(wall / walls[prev]) / math.log(run.points / prev.points)
        if run is not runs[0]:
            last[run.label] = run
        rows.append({"points": run.points, "jobs/executor": run.label, "wall [s]": wall,
                     "ms/point": 1e3 * wall / run.points,
                     "reference": f"{ref.points}, {ref.label}" if ref else "",
                     "ratio": walls[ref] / wall if ref else math.nan,
                     "exponent": exponent, "start-up [%]": 100 * start / wall})
    return rows


def fit(points: list[int], walls: list[float]) -> float:
    """The least-squares slope of ln(wall) against ln(points) (nan for fewer than two)."""
    if len(points) < 2:
        return math.nan
    xs, ys = [math.log(n) for n in points], [math.log(w) for w in walls]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx


def exponents(runs: list[Run], walls: dict[Run, float], counts) -> dict:
    """For --jobs 1 and 2: the growth exponent of the wall time over the N of the growth
    rows (`fit`), and of the wall time less the one-point run's (the part that grows)."""
    start = walls[runs[0]]
    out = {}
    for jobs in (1, 2):
        rows = [r for r in runs[1:] if r.jobs == jobs and not r.dask and r.points in counts]
        points = [r.points for r in rows]
        extra = [(r.points, walls[r] - start) for r in rows if walls[r] > start]
        out[f"--jobs {jobs}"] = {
            "wall": fit(points, [walls[r] for r in rows]),
            "wall less start-up": fit([n for n, _ in extra], [w for _, w in extra]),
            "points": f"{min(points)}-{max(points)}" if points else ""}
    return out


#: the format of each numeric column
FORMATS = {"points": "{:d}", "wall [s]": "{:.2f}", "ms/point": "{:.1f}", "ratio": "{:.2f}",
           "exponent": "{:.2f}", "start-up [%]": "{:.0f}"}


def _cell(row: dict, col: str) -> str:
    """A cell's text ("" for a missing value: nan, None, "")."""
    value = row[col]
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return FORMATS.get(col, "{}").format(value)


def format_table(rows: list[dict]) -> str:
    """The rows as an aligned text table."""

    cells = [[_cell(r, c) or "-" for c in COLUMNS] for r in rows]
    widths = [max(len(c), *(len(x[i]) for x in cells)) for i, c in enumerate(COLUMNS)]
    left = {1, 4}

    def line(xs):
        return "  ".join(x.ljust(w) if i in left else x.rjust(w)
                         for i, (x, w) in enumerate(zip(xs, widths, strict=True)))

    return "\n".join([line(COLUMNS), line(["-" * w for w in widths]), *map(line, cells)])


def format_markdown(rows: list[dict]) -> str:
    """The rows as a Markdown table (docs/performance.md's)."""
    head = "| " + " | ".join(COLUMNS) + " |"
    rule = "|" + "---|" * len(COLUMNS)
    body = ["| " + " | ".join(_cell(row, c) or "–" for c in COLUMNS) + " |" for row in rows]
    return "\n".join([head, rule, *body])


def summary(result: dict) -> str:
    """The lines under the table: the exponents, the cores and load, the note."""
    lines = []
    for label, e in result["exponents"].items():
        lines.append(f"growth exponent, {label}, {e['points']} points: wall {e['wall']:.2f}, "
                     f"wall less start-up {e['wall less start-up']:.2f}")
    load_ = result["load"]
    lines.append(f"{result['cores']} cores; load average (1, 5, 15 min) before "
                 f"{load_['before']}, after {load_['after']}")
    if result["note"]:
        lines.append(result["note"])
    return "\n".join(lines)


def _finite(value):
    """``value`` with every nan float as None (JSON has no nan)."""
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return None if isinstance(value, float) and math.isnan(value) else value


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.growth",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--short", action="store_true",
                        help=f"one run of {SHORT_COUNTS} and {SHORT_BIG} points (the "
                        f"machinery only)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--markdown", action="store_true",
                        help="print the table as Markdown (docs/performance.md's)")
    parser.add_argument("--repeats", type=int, default=None,
                        help=f"runs of each command (default {REPEATS}, --short: 1)")
    args = parser.parse_args(argv)
    repeats = args.repeats or (1 if args.short else REPEATS)
    counts, big = (SHORT_COUNTS, SHORT_BIG) if args.short else (COUNTS, BIG)
    t0 = time.perf_counter()
    result = measure(counts, big, repeats, progress=lambda line: print(line, file=sys.stderr))
    result["seconds"] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(_finite(result), indent=2))
    else:
        rows = result["rows"]
        print(format_markdown(rows) if args.markdown else format_table(rows))
        print(summary(result))
        print(f"(medians of {repeats} runs of each command; {result['seconds']:.0f} s in all)")
    sys.stdout.flush()
    return result


if __name__ == "__main__":
    main()
