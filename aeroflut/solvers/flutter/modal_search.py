"""The modal search (``analysis.search: modal``): modal V-g branches, exact crossings.

The branches come from the modal V-g problem on the exact in-vacuo modes
(`aeroflut.solvers.modal`, MODAL_EXTRA more modes than branches), and only the crossings
up to the first onset are solved on the exact determinant, each checked against the modal
one (same branch, same k interval, same direction of g), as are the branches themselves
where g nears zero (at a hump, its exact extremum) and at their fastest point below the
onset. A branch that does not check out is tracked exactly instead (`modal_flutter`), so
the answer is always an exact root of the same branches.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...caches import memoized
from ...errors import Unverified
from ...model.flight import free_stream_speed
from ..modal import modal_model
from ..modes import ModesResult
from .crossings import interpolated_crossing, newton_crossing, polish
from .humps import HUMP, hump_extremum, humps
from .problem import FlutterProblem, omega_g
from .results import Branch, FlutterPoint
from .tracking import SPEED_MARGIN, tracked_crossings

#: in-vacuo modes in the basis of the modal search beyond the branches reported [-]
MODAL_EXTRA = 3
#: reduced frequencies per decade of the modal V-g grid (subdivided where needed) [-]
MODAL_PER_DECADE = 12
#: a modal V-g step is subdivided while an eigenvector correlation is below this [-], at
#: most MODAL_HALVINGS times
MODAL_MAC_MIN = 0.9
MODAL_HALVINGS = 8
#: a checked modal eigenvalue must be within this relative distance of the exact one [-]
MODAL_CLOSE = 0.02
#: an exact crossing is accepted within this relative distance of the modal frequency [-]
MODAL_FREQUENCY = 0.05
#: Newton tolerance of a modal crossing (the direct kernel; `polish` follows) [-]
MODAL_XTOL = 1e-9
#: two exact roots closer than this (relative, in k and omega) are the same root [-]
SAME_ROOT = 1e-9


@memoized(maxsize=16)
def _modal_grid(k_max: float, k_min: float, per_decade: int) -> np.ndarray:
    """``per_decade`` reduced frequencies per decade from k_max down to k_min."""
    m = max(int(np.ceil(per_decade * np.log10(k_max / k_min))), 1)
    ks = np.geomspace(k_max, k_min, m + 1)
    ks.setflags(write=False)
    return ks


def _modal_branches(model, opts) -> tuple[np.ndarray, np.ndarray, float, dict[int, float]]:
    """The first ``n_modes`` modal V-g branches p(k) on a grid of decreasing k.

    Eigenvalues are assigned to branches by eigenvector correlation between neighbouring
    k (branch i starts on the eigenvector closest to in-vacuo mode i); a step whose worst
    correlation is below MODAL_MAC_MIN, or whose assignment the eigenvalues do not
    confirm (`_unconfirmed`), is halved (in log k), at most MODAL_HALVINGS times. Returns
    k (n_k,), p (n_k, n), the worst correlation and the branches whose assignment stayed
    unconfirmed (two eigenvalues too close to be told apart: the first such k of each).
    """
    from scipy.optimize import linear_sum_assignment

    n = opts.n_modes
    ks = _modal_grid(opts.k_max, opts.k_min, MODAL_PER_DECADE)
    p, X = model.harmonic_eigenvalues(ks)
    for halvings in range(MODAL_HALVINGS + 1):
        C = np.abs(np.swapaxes(X[:-1].conj(), 1, 2) @ X[1:]) ** 2  # correlations
        best = np.argmax(C, axis=2)
        # where the best matches are not one-to-one, the best one-to-one assignment
        for j in np.flatnonzero(np.any(np.sort(best, axis=1) != np.arange(p.shape[1]),
                                       axis=1)):
            best[j] = linear_sum_assignment(C[j], maximize=True)[1]
        idx = np.empty(p.shape, dtype=int)
        idx[0] = linear_sum_assignment(np.abs(X[0]) ** 2, maximize=True)[1]
        for j in range(len(ks) - 1):
            idx[j + 1] = best[j, idx[j]]
        steps = np.arange(len(ks) - 1)[:, None]
        mac = C[steps, idx[:-1, :n], idx[1:, :n]].min(axis=1)
        weak = mac < MODAL_MAC_MIN
        # the eigenvalues are asked only once the correlations are good everywhere
        doubt = np.zeros((len(weak), n), bool) if weak.any() else _unconfirmed(ks, p, idx[:, :n])
        bad = np.flatnonzero(weak | doubt.any(axis=1))
        if bad.size == 0 or (halvings == MODAL_HALVINGS and not weak.any()):
            unresolved: dict[int, float] = {}
            for j, i in zip(*np.nonzero(doubt), strict=True):
                unresolved.setdefault(int(i), float(ks[j]))
            return ks, np.take_along_axis(p, idx[:, :n], axis=1), float(mac.min()), unresolved
        if halvings == MODAL_HALVINGS:
            break
        # halve the doubtful steps: solve only at the new k, keep k decreasing
        k_new = np.sqrt(ks[bad] * ks[bad + 1])
        p_new, X_new = model.harmonic_eigenvalues(k_new)
        order = np.argsort(-np.concatenate([ks, k_new]), kind="stable")
        ks = np.concatenate([ks, k_new])[order]
        p = np.concatenate([p, p_new])[order]
        X = np.concatenate([X, X_new])[order]
    raise Unverified(f"modal branches correlate poorly near k = {ks[bad[0]]:.3g}")


def _unconfirmed(ks: np.ndarray, p: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """The steps j -> j + 1 of the grid ``ks`` and branches (bool, (n_k - 1, n)) whose
    assignment ``idx`` (n_k, n: the column of ``p`` on each branch) the eigenvalues do
    not confirm: the eigenvalue assigned at j + 1 is not the nearest to the branch's
    prediction (1/p extrapolated in ln k through three points, as the tracking predicts,
    whose corrector converges to the root nearest its predictor). Near a close approach
    of two branches (a coalescence, where flutter starts) the eigenvectors of the
    non-normal modal problem become nearly parallel and their correlation cannot tell
    the branches apart; the eigenvalues, on a fine enough step, can."""
    steps, cols = np.arange(len(ks))[:, None], np.arange(idx.shape[1])
    q = 1 / p[steps, idx]  # (n_k, n)
    pred = q[:-1].copy()  # constant for the first two steps (k_max: hardly any change)
    if len(ks) > 3:  # then quadratic (Lagrange in ln k through the last three points)
        x = np.log(ks)
        x0, x1, x2, xn = x[:-3], x[1:-2], x[2:-1], x[3:]
        w0 = (xn - x1) * (xn - x2) / ((x0 - x1) * (x0 - x2))
        w1 = (xn - x0) * (xn - x2) / ((x1 - x0) * (x1 - x2))
        w2 = 1 - w0 - w1
        pred[2:] = w0[:, None] * q[:-3] + w1[:, None] * q[1:-2] + w2[:, None] * q[2:-1]
    dist = np.abs(1 / p[1:, None, :] - pred[:, :, None])  # (n_k - 1, n, N)
    at = (steps[:-1], cols, idx[1:])
    gap = dist[at]
    dist[at] = np.inf
    return gap > dist.min(axis=2)


@dataclass(frozen=True)
class _Task:
    """One exact evaluation the modal search may need: ``speed`` is the lowest exact speed
    it can concern [m/s] (none above the stop speed is needed)."""

    speed: float
    kind: str  # "crossing": solve the sign change after point j; "check": point j;
    # "hump": point j and the exact extremum of g around it
    branch: int  # its position in the branch list (mode number - 1)
    index: int  # the point j


@dataclass
class _Search:
    """The state of one modal search: branches (None once failed), accepted crossings,
    the reason per failed branch and the exact roots found (k, omega)."""

    branches: list[Branch | None]
    v_max: float
    crossings: list[FlutterPoint] = field(default_factory=list)
    failed: dict[int, str] = field(default_factory=dict)
    roots: list[tuple[float, float]] = field(default_factory=list)

    def stop_speed(self) -> float:
        """The lowest confirmed onset (or speed_max): nothing above it is needed."""
        return min((c.speed for c in self.crossings if c.onset), default=self.v_max)

    def fail(self, i: int, reason: str) -> None:
        """Branch i did not check out: it is then tracked exactly instead."""
        self.failed[i] = reason
        self.branches[i] = None
        self.crossings = [c for c in self.crossings if c.mode != i + 1]

    def open(self, task: _Task) -> bool:
        """The task is still needed: its branch stands and it may lie below the stop."""
        return task.branch not in self.failed and task.speed <= self.stop_speed()

    def next_open(self, tasks: list[_Task], done: set[_Task]) -> _Task | None:
        """The slowest task of ``tasks`` (sorted by speed) still open and not done."""
        return next((t for t in tasks if t not in done and self.open(t)), None)


def _tasks(br: Branch, step: float, wing) -> list[_Task]:
    """The crossings of a modal branch and its points to check (`_modal_search`)."""
    g, m = br.excess, len(br.k)  # against the line g = g_s of its mode
    i = br.mode - 1  # its position in the branch list
    tasks = [_Task(br.speed[j] / step, "hump", i, int(j)) for j in humps(br.k, g)]
    # at the ends, only the checks that could reveal a missed onset: exact g < g_s at
    # k_max (an onset just above V(k_max)), exact g > g_s at k_min (an onset before it)
    tasks += [_Task(br.speed[j] / step, "check", i, j) for j in sorted({0, m - 1})
              if abs(g[j]) < HUMP and (g[j] > 0) == (j == 0)]
    for j in br.sign_changes():
        # an accepted root has k <= k_j step and omega >= (1 - MODAL_FREQUENCY) omega_0
        w_low = (1 - MODAL_FREQUENCY) * min(br.frequency[j], br.frequency[j + 1])
        k_high = br.k[j] * step
        tasks.append(_Task(free_stream_speed(w_low, k_high, wing.semichord, wing.sweep), "crossing",
                           i, int(j)))
    return tasks


def _modal_search(prob: FlutterProblem, modes: ModesResult, opts, starts=None):
    """Branches from the modal V-g problem, crossings solved exactly (module docstring).

    Every modal sign change of g is solved by `newton_crossing` from its interpolated
    (k, omega), or from the predicted crossing of its branch and direction (``starts``,
    `flutter`) where that lies in the same k interval (one grid step of margin) and
    within MODAL_FREQUENCY of the interpolated frequency (`_start`), and accepted only if
    the exact root lies in the same k interval (one grid step of margin), within
    MODAL_FREQUENCY of the interpolated frequency, with the same direction (exact dg/dk)
    and is not the root of another modal crossing. Where a modal g may come
    within HUMP of g_s without crossing (a hump, `humps.humps`, or the ends of the k
    range), and at the last point of every branch below the stop speed, the exact
    eigenvalue found from the modal one must be within MODAL_CLOSE of it, on the same
    side of g_s; at a hump, so must the exact extremum of g (`_modal_checks`). A branch
    whose modal identity stays unconfirmed (`_modal_branches`) fails at once.

    The checks and crossings are taken in order of speed, and none that cannot lie below
    the first confirmed onset (or ``speed_max``): the search ends at the critical onset.
    Returns the branches (None for one that did not check out), the crossings of the
    others, a reason per failed branch and the worst step measure. Raises `Unverified`
    when the modal branches themselves cannot be followed.
    """
    wing = prob.wing
    model = modal_model(prob.problem, len(modes.frequencies), modes=modes)
    ks, P, mac, unresolved = _modal_branches(model, opts)
    inv = 1 / P
    with np.errstate(invalid="ignore", divide="ignore"):
        omega = np.where(inv.real > 0, inv.real, np.nan) ** -0.5
        damping = inv.imag / inv.real
    speed = free_stream_speed(omega, ks[:, None], wing.semichord, wing.sweep)
    step = ks[0] / ks[1] if len(ks) > 1 else 1.0
    branches: list[Branch | None] = []
    tasks: list[_Task] = []
    for i in range(opts.n_modes):
        # a branch ends where it turns static (omega^2 -> 0) or beyond SPEED_MARGIN speed_max
        alive = np.isfinite(omega[:, i])
        m = len(ks) if alive.all() else int(np.argmin(alive))
        if opts.speed_max is not None:
            over = np.flatnonzero(speed[:m, i] > SPEED_MARGIN * opts.speed_max)
            m = m if over.size == 0 else int(over[0]) + 1  # the tracking keeps that point
        br = Branch(i + 1, ks[:m], speed[:m, i], omega[:m, i], damping[:m, i], P[:m, i],
                    structural_damping=wing.damping_of(i + 1))
        branches.append(br)
        if m > 0:  # static already at k_max: nothing to follow
            tasks += _tasks(br, step, wing)
    tasks.sort(key=lambda t: t.speed)
    crossings = [t for t in tasks if t.kind == "crossing"]
    state = _Search(branches, np.inf if opts.speed_max is None else opts.speed_max)
    for i, k in unresolved.items():
        state.fail(i, f"mode {i + 1}: its modal branch cannot be told from another near "
                      f"k = {k:.3g}")
    solved: set[_Task] = set()
    checked: set[tuple[int, int]] = set()
    while True:
        # the crossings one at a time, slowest first: each may lower the stop speed, and
        # a failed one raise it again
        while (task := state.next_open(crossings, solved)) is not None:
            solved.add(task)
            try:
                point = _modal_crossing(prob, branches[task.branch], task.index, step,
                                        state.roots, starts)
            except Unverified as exc:
                state.fail(task.branch, str(exc))
                continue
            if opts.speed_max is None or point.speed <= opts.speed_max:
                state.crossings.append(point)
        # then, in one batch, the checks below the stop speed and every branch at its
        # fastest point below it (the modal model is least accurate at high speed, and
        # there a wrong branch identity shows); a failure may raise the stop speed again
        v_stop = state.stop_speed()
        open_checks = [t for t in tasks if t.kind != "crossing" and state.open(t)]
        points = {(t.branch, t.index) for t in open_checks}
        at_humps = {(t.branch, t.index) for t in open_checks if t.kind == "hump"}
        for i, br in enumerate(state.branches):
            reach = np.flatnonzero(br.speed <= v_stop) if br is not None else []
            if len(reach):
                points.add((i, int(reach[-1])))
        points -= checked
        if not points:
            return state.branches, state.crossings, state.failed, 1.0 - mac
        checked |= points
        for i, reason in _modal_checks(prob, state.branches, sorted(points), at_humps).items():
            state.fail(i, reason)


def modal_flutter(prob: FlutterProblem, modes: ModesResult, opts, starts=None):
    """`_modal_search`, with every branch that did not check out tracked exactly instead.

    Returns the branches, crossings, notes and worst step measure as `tracked_crossings`,
    and the fallbacks: which branch was tracked exactly and why (no result depends on
    it, `FlutterResult.notes`).
    """
    branches, crossings, failed, worst = _modal_search(prob, modes, opts, starts)
    if not failed:
        return branches, crossings, [], worst, []
    redo = sorted(failed)
    exact, more, notes, w_t = tracked_crossings(
        prob, [modes.frequencies[i] for i in redo], opts, labels=[i + 1 for i in redo])
    for br in exact:
        branches[br.mode - 1] = br
    # a modal crossing at the root of an exactly tracked branch carried the wrong branch
    # identity: the tracked one is kept
    crossings = [c for c in crossings if not any(
        abs(c.speed - t.speed) <= SAME_ROOT * t.speed
        and abs(c.frequency - t.frequency) <= SAME_ROOT * t.frequency for t in more)]
    fallbacks = [f"{failed[i]}: mode {i + 1} tracked exactly" for i in redo]
    return branches, crossings + more, notes, max(worst, w_t), fallbacks


def _modal_checks(prob: FlutterProblem, branches, points, humps_at=frozenset()
                  ) -> dict[int, str]:
    """Each point (i, j) of a modal branch must be within MODAL_CLOSE of an exact
    eigenvalue with g on the same side of g_s; at those of ``humps_at``, so must the exact
    extremum of g (`humps.hump_extremum`, guided by the modal points j - 1 .. j + 1): a
    hump can cross g_s between the modal points, or the exact one where the modal one
    does not. Returns the reason per branch that fails."""
    P = np.array([branches[i].eigenvalue[j] for i, j in points])
    p_exact, conv = prob.solve_points([branches[i].k[j] for i, j in points], P)
    failed: dict[int, str] = {}
    for (i, j), p_m, p_e, ok in zip(points, P, p_exact, conv, strict=True):
        br = branches[i]
        where = f"mode {i + 1} at k = {br.k[j]:.4g}"
        if not ok or abs(p_e - p_m) > MODAL_CLOSE * abs(p_m):
            failed.setdefault(i, f"{where}: the modal eigenvalue is off the exact one")
        elif np.sign(omega_g(p_e)[1] - br.structural_damping) != np.sign(br.excess[j]):
            failed.setdefault(i, f"{where}: the exact damping lies on the other side of g_s")
        elif (i, j) in humps_at and i not in failed:
            point = hump_extremum(prob, br.k[j - 1:j + 2], br.eigenvalue[j - 1:j + 2],
                                  br.structural_damping)
            if point is None or (np.sign(omega_g(point[1])[1] - br.structural_damping)
                                 != np.sign(br.excess[j])):
                failed[i] = f"{where}: the exact hump of the damping reaches g_s"
    return failed


def _modal_crossing(prob: FlutterProblem, br: Branch, j: int, step: float,
                    roots: list, starts=None) -> FlutterPoint:
    """The exact crossing of a modal branch between its points j and j + 1, checked
    (`_modal_search`; `Unverified` if not); ``roots`` collects the exact (k, omega);
    ``starts``: predicted crossings (`_modal_search`)."""
    wing = prob.wing
    ks, g, gs = br.k, br.excess, br.structural_damping
    k0, w0 = interpolated_crossing(br, j, log_k=True)
    root = newton_crossing(prob, *_start(starts, br, j, step, k0, w0),
                           (0.5 * ks[j + 1], 2.0 * ks[j]), xtol=MODAL_XTOL, damping=gs,
                           chord=True)
    where = f"mode {br.mode}: the modal crossing near V = {br.speed[j]:.4g} m/s"
    if root is None:
        raise Unverified(f"{where} has no exact root")
    x, slope = root
    k, w = x
    if not (ks[j + 1] / step <= k <= ks[j] * step and abs(w - w0) <= MODAL_FREQUENCY * w0):
        raise Unverified(f"{where} has its exact root elsewhere")
    if (slope < 0) != (g[j] < 0):
        raise Unverified(f"{where} has the other direction")
    if any(abs(k - k1) <= SAME_ROOT * k and abs(w - w1) <= SAME_ROOT * w for k1, w1 in roots):
        raise Unverified(f"{where} shares its exact root with another")
    roots.append((k, w))
    k, w = polish(prob, x, gs)
    v = free_stream_speed(w, k, wing.semichord, wing.sweep)
    return FlutterPoint.at(prob.problem, v, w, br.mode, g[j] < 0)


def _start(starts, br: Branch, j: int, step: float, k0: float, w0: float):
    """The Newton start (k [-], omega [rad/s]) of a modal branch's crossing between its
    points j and j + 1: the predicted crossing of its branch and direction (``starts``,
    `flutter`) where that lies in the k interval of the accepted roots and within
    MODAL_FREQUENCY of the interpolated (k0, w0), else (k0, w0)."""
    start = (starts or {}).get((br.mode, bool(br.excess[j] < 0)))
    if start is None:
        return k0, w0
    k, w = start
    ok = br.k[j + 1] / step <= k <= br.k[j] * step and abs(w - w0) <= MODAL_FREQUENCY * w0
    return (k, w) if ok else (k0, w0)
