"""A point's evaluation, the one step every executor runs: its task, its error row
instead of an exception, and the batches of points sent to a worker.

An executor is a function ``(evaluate, tasks, jobs) -> iterator of (index, result)``
yielding results as they complete, in any order; ``tasks`` is a sequence of
``(index, config)`` (`PointTasks`).  It must call :func:`evaluate_point` (or
:func:`evaluate_batch`) so that an exception in ``evaluate`` becomes an error result.

A sweep point continues the last ones (`studies.study.sweep_point`) only within its
*chunk*: `chunk_length` consecutive points of the grid (by index: at most CHUNK_POINTS,
chunks of equal length, at least CHUNKS_MIN of them), fixed by the grid alone.
`evaluate_point` starts a chunk cold (`caches.NEIGHBOUR` emptied for this thread) at
its first point, and wherever the point before it in the grid was not the last one this
thread evaluated; an executor sends whole chunks to a worker, in order (`batches`).
So each point's path, and the bytes of the sweep, depend on the grid only, not on the
jobs, the executor, nor on which chunks ran in the same process.
The executors themselves are in `executors` (this process, a process pool) and `dask`
(a Dask cluster).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

from ...caches import NEIGHBOUR
from ...errors import ConfigError, one_line
from .points import DerivedMap, apply_point

__all__ = [
    "BATCH_MAX",
    "BATCH_SECONDS",
    "CHUNKS_MIN",
    "CHUNK_POINTS",
    "Evaluate",
    "Executor",
    "PointFailure",
    "PointTasks",
    "Task",
    "batch_size",
    "batches",
    "chunk_length",
    "chunks",
    "continues",
    "evaluate_batch",
    "evaluate_point",
]

Evaluate = Callable[[dict], Mapping[str, Any]]
Task = tuple[int, dict]
Executor = Callable[[Evaluate, Sequence[Task], int], Iterator[tuple[int, dict]]]


class PointFailure:
    """The config of a point that could not be built (`apply_point` raised): evaluating
    it gives its error row."""

    def __init__(self, message: str):
        self.message = message



class PointTasks(Sequence):
    """The ``(index, config)`` tasks of the points ``todo`` of a grid, each config built
    when taken (`apply_point`): a grid of 10^5 laminate configs would hold gigabytes.
    A point whose config cannot be built is a `PointFailure`. ``chunk``: the points of a
    chunk of the grid (`chunk_length`)."""

    def __init__(self, base: Mapping[str, Any], points: Sequence[Mapping], todo: Sequence[int],
                 derived: DerivedMap = None):
        self.base, self.points, self.todo, self.derived = base, points, todo, derived
        self.chunk = chunk_length(len(points))  # the grid's, whatever is left to do

    def __len__(self) -> int:
        return len(self.todo)

    def __getitem__(self, i):
        if isinstance(i, slice):  # the same grid's tasks (and chunks), configs built when taken
            return PointTasks(self.base, self.points, self.todo[i], self.derived)
        index = self.todo[i]
        try:
            return index, apply_point(self.base, self.points[index], self.derived)
        except ConfigError as exc:
            return index, PointFailure(f"ConfigError: {exc}")


def _interrupt_behind(exc: BaseException) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt an exception was raised from, if any: a signal handled when
    a numba function returns surfaces as ``SystemError: ... returned a result with an
    exception set`` caused by it, which must stop the sweep, not become an error row."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


#: most consecutive grid points continued from one another (a chunk, module docstring);
#: the first of each is solved cold (a scan of the natural frequencies and of lambda_div,
#: about 300 evaluations more than a continued point) [-]
CHUNK_POINTS = 64
#: a grid has at least this many chunks where it has that many points, so that a small
#: sweep of dear points still runs on two workers [-]
CHUNKS_MIN = 2


def chunk_length(n_points: int) -> int:
    """The points of a chunk of a grid of ``n_points`` points [-]: the grid cut into
    chunks of equal length (the last shorter by less than one point a chunk, so that
    workers get equal shares), as few as keep them within CHUNK_POINTS, but at least
    CHUNKS_MIN where the grid has that many points (at least 1)."""
    n_chunks = max(CHUNKS_MIN, -(-n_points // CHUNK_POINTS))
    return max(1, -(-n_points // n_chunks))


def chunk_of(tasks) -> int:
    """The chunk length of a sequence of tasks: its ``chunk`` (`PointTasks`), else
    CHUNK_POINTS."""
    return getattr(tasks, "chunk", CHUNK_POINTS)

#: the index of the last point this thread evaluated
_LAST = threading.local()


def continues(previous: int | None, index: int, length: int = CHUNK_POINTS) -> bool:
    """Whether point ``index`` continues point ``previous`` (None: none): the next point
    of the grid, in the same chunk of ``length`` points."""
    return previous is not None and index == previous + 1 and index % length != 0


def chunks(tasks: Iterable[Task], length: int | None = None) -> Iterator[list[Task]]:
    """The tasks in runs of consecutive points of one chunk each (`continues`; chunks of
    ``length``, default `chunk_of` the tasks), in order; configs are built as the tasks
    are taken."""
    length = chunk_of(tasks) if length is None else length
    run: list[Task] = []
    for task in tasks:
        if run and not continues(run[-1][0], task[0], length):
            yield run
            run = []
        run.append(task)
    if run:
        yield run


def batches(tasks: Iterable[Task], size: int | Callable[[], int],
            length: int | None = None) -> Iterator[list[Task]]:
    """The tasks in batches of whole chunks (`chunks`, of ``length``), each as many as
    reach ``size`` points (a number, or a function giving the size of the next batch),
    at least one."""
    batch: list[Task] = []
    for run in chunks(tasks, length):
        batch += run
        if len(batch) >= (size() if callable(size) else size):
            yield batch
            batch = []
    if batch:
        yield batch


def evaluate_point(evaluate: Evaluate, index: int, config: dict,
                   length: int = CHUNK_POINTS) -> tuple[int, dict]:
    """Run ``evaluate(config)`` for grid point ``index``; never raises an ``Exception``.

    Returns ``(index, outputs)``.  If ``evaluate`` raises an ``Exception`` (or returns
    something else than a mapping) the outputs are ``{"status": "error", "message":
    "<ExceptionType>: <message>"}`` on one line; a `PointFailure` config gives its message.
    ``KeyboardInterrupt`` (also behind another exception, `_interrupt_behind`) and
    ``SystemExit`` propagate.  A missing ``status`` is set to
    ``"ok"``. A point that does not continue the last one of this thread (chunks of
    ``length`` points) starts its chunk cold (module docstring).
    """
    if not continues(getattr(_LAST, "index", None), index, length):
        NEIGHBOUR.reset()  # a chunk starts cold (module docstring)
    _LAST.index = index
    if isinstance(config, PointFailure):
        return index, {"status": "error", "message": one_line(config.message)}
    try:
        result = evaluate(config)
    except Exception as exc:
        interrupt = _interrupt_behind(exc)
        if interrupt is not None:  # Ctrl-C inside compiled code: not the point's error
            raise interrupt from None
        return index, {"status": "error", "message": one_line(f"{type(exc).__name__}: {exc}")}
    if not isinstance(result, Mapping):
        return index, {
            "status": "error",
            "message": "TypeError: evaluate returned "
            f"{type(result).__name__}, expected a dict of outputs",
        }
    out = {str(k): v for k, v in result.items()}
    out.setdefault("status", "ok")
    return index, out


#: wall time aimed at for one batch of points sent to a worker process [s]: long enough
#: to make the inter-process cost (~1 ms a message) negligible, short enough that an
#: interrupt loses little; batches hold 1 to BATCH_MAX points, sized from the last ones
BATCH_SECONDS = 0.05
BATCH_MAX = 32


def batch_size(seconds_per_point: float, n_tasks: int, workers: int) -> int:
    """Points in the next batch: about BATCH_SECONDS of work, between 1 and BATCH_MAX, and
    at most a quarter of the tasks per worker (so that the workers share the end)."""
    cap = max(1, min(BATCH_MAX, n_tasks // (4 * workers)))
    return int(min(cap, max(1.0, BATCH_SECONDS / max(seconds_per_point, 1e-9))))


def evaluate_batch(evaluate: Evaluate, batch: list[Task], length: int = CHUNK_POINTS
                   ) -> tuple[list[tuple[int, dict]], float]:
    """`evaluate_point` on each ``(index, config)`` of ``batch``, in order (one message to
    and from a worker; chunks of ``length`` points); returns the results and the mean
    wall time per point [s]."""
    t0 = time.perf_counter()
    out = [evaluate_point(evaluate, index, config, length) for index, config in batch]
    return out, (time.perf_counter() - t0) / max(len(batch), 1)
