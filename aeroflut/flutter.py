"""Flutter by V-g-f branch tracking and exact refinement (MODEL.md section 6).

At fixed reduced frequency k the harmonic problem is linear in
``p = omega^2 / (1 + i g)``: structural damping g is the damping the wing needs for
harmonic motion, so ``g > 0`` means unstable. Each in-vacuo mode is followed as a branch
``p(k)`` from ``k_max`` down to ``k_min`` (V grows as k falls) by continuation with an
adaptive step; every sign change of g is then refined by Newton's method on the two
real unknowns ``(k, omega)`` of ``det D(k, omega^2) = 0``, to machine precision.

``analysis.search: modal`` finds the critical onset (the flutter point) faster, and is
what sweeps use (``auto``, the default: tracking for one analysis, modal in sweeps): the
branches come from the modal V-g problem on the exact in-vacuo modes (`aeroflut.modal`,
a few more modes than branches), and only the crossings up to the first onset are solved
on the exact determinant, each checked against the modal one (same branch, same k
interval, same direction of g), as are the branches themselves where g nears zero and
at their fastest point below the onset. A branch that does not check out is tracked
exactly instead, so the answer is always an exact root of the same branches.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from .aero import harmonic_load_rows, reduced_frequency
from .determinant import Determinant, log_det, log_det_direct, null_solution
from .errors import ConfigError, SolverError
from .modal import modal_model
from .modes import ModesResult, natural_frequencies
from .operator import Operator, mass_rows, operator_factory
from .roots import secant_det, secant_log
from .wing import SEARCHES, Wing


@dataclass(frozen=True)
class FlutterPoint:
    """A neutrally stable (g = 0) point of one branch.

    speed [m/s] free stream; normal_speed V cos(Lambda) [m/s]; frequency omega [rad/s];
    reduced_frequency k = omega b / V_n [-]; lambda_F = V/(b omega_h) [-];
    Omega_F = omega/omega_h [-]; mode: branch index (0 = lowest in-vacuo mode);
    onset: True where g goes from negative to positive as V grows.
    """

    speed: float
    normal_speed: float
    frequency: float
    reduced_frequency: float
    lambda_F: float
    Omega_F: float
    mode: int
    onset: bool = True

    @classmethod
    def at(cls, wing: Wing, speed: float, frequency: float, mode: int, onset: bool):
        """The point of ``wing`` at free-stream speed [m/s] and frequency [rad/s]."""
        b, cosl, wh = wing.semichord, np.cos(wing.sweep), wing.omega_h
        return cls(speed=float(speed), normal_speed=float(speed * cosl),
                   frequency=float(frequency),
                   reduced_frequency=reduced_frequency(frequency, b, speed * cosl),
                   lambda_F=float(speed / (b * wh)), Omega_F=float(frequency / wh),
                   mode=int(mode), onset=bool(onset))

    @property
    def frequency_hz(self) -> float:
        """omega / 2 pi [Hz]."""
        return self.frequency / (2 * np.pi)

    def to_dict(self) -> dict:
        return {
            "speed": self.speed,
            "normal_speed": self.normal_speed,
            "frequency": self.frequency,
            "frequency_hz": self.frequency_hz,
            "reduced_frequency": self.reduced_frequency,
            "lambda_F": self.lambda_F,
            "Omega_F": self.Omega_F,
            "mode": self.mode,
            "onset": self.onset,
        }


@dataclass(frozen=True)
class Branch:
    """One tracked V-g-f branch: arrays along decreasing k.

    k [-], speed [m/s], frequency [rad/s], damping g [-], eigenvalue
    p = omega^2/(1 + i g) [rad^2/s^2].
    """

    mode: int
    k: np.ndarray
    speed: np.ndarray
    frequency: np.ndarray
    damping: np.ndarray
    eigenvalue: np.ndarray
    complete: bool = True
    message: str = ""


@dataclass(frozen=True)
class FlutterResult:
    """Result of `flutter`.

    flutter : the critical (lowest-speed) onset, or None when no branch becomes unstable
    crossings : every g = 0 crossing found, by speed (the modal search stops at the
    critical onset: crossings above it only on branches that were tracked exactly)
    branches : the tracked V-g-f branches
    omega_h [rad/s]; natural_frequencies [rad/s]; n_det: determinant evaluations [-];
    worst_step : largest relative predictor-corrector gap of the tracking (a doubtful
    branch switch shows as a value near the step limit 0.1); for the modal search,
    1 - the worst eigenvector correlation between neighbouring k
    search : "tracking" (branches of the exact determinant) or "modal" (modal V-g
    branches, exact crossings)
    basis : every in-vacuo frequency computed [rad/s] (the modal basis; a ``guess`` for
    a neighbouring wing)
    """

    flutter: FlutterPoint | None
    crossings: tuple[FlutterPoint, ...]
    branches: tuple[Branch, ...]
    omega_h: float
    natural_frequencies: tuple[float, ...]
    n_det: int
    worst_step: float
    message: str = ""
    wing: Wing | None = field(default=None, repr=False, compare=False)
    search: str = "tracking"
    basis: tuple[float, ...] = field(default=(), repr=False, compare=False)

    @property
    def success(self) -> bool:
        return all(b.complete for b in self.branches)

    @property
    def status(self) -> str:
        return "ok" if self.flutter is not None else "no_flutter"

    def to_dict(self) -> dict:
        return {
            "flutter": None if self.flutter is None else self.flutter.to_dict(),
            "crossings": [c.to_dict() for c in self.crossings],
            "omega_h": self.omega_h,
            "natural_frequencies": list(self.natural_frequencies),
            "n_det": self.n_det,
            "worst_step": self.worst_step,
            "message": self.message,
            "search": self.search,
        }


class _FlutterProblem:
    """det D(k, p) with one evaluation counter across all k."""

    def __init__(self, wing: Wing):
        self.wing = wing
        self.n_det = 0
        self._ms = mass_rows(wing)
        self._build = operator_factory(wing)

    def load_rows(self, ks, density_factor: float = 1.0) -> np.ndarray:
        """Inertia plus aerodynamic mass rows (len(ks), 2, 4) at the reduced frequencies
        ``ks`` (`mass_rows` + `aero.harmonic_load_rows`, one batched call) [kg/m, kg m/m]."""
        ks = np.asarray(ks, dtype=float)
        if not np.all(np.isfinite(ks) & (ks > 0)):
            k = ks[~(np.isfinite(ks) & (ks > 0))][0]
            raise SolverError(f"reduced frequency k = {k!r} left the range k > 0")
        w = self.wing
        rows = harmonic_load_rows(ks, w.semichord, w.elastic_axis, w.sweep,
                                  w.density * density_factor)
        return self._ms + np.moveaxis(rows, -1, 0)

    def operator(self, k: float, density_factor: float = 1.0) -> Operator:
        return self._build(self.load_rows([k], density_factor)[0])

    def logdet(self, k: float, density_factor: float = 1.0):
        det = Determinant(self.operator(k, density_factor))

        def f(p):
            self.n_det += 1
            return complex(det(p))

        return f

    def p_terms(self, ks) -> np.ndarray:
        """``A1`` (len(ks), n, n) of the operators at the reduced frequencies ``ks`` (``A0``
        is the structure's, `operator.OperatorFactory`)."""
        return self._build.p_term(self.load_rows(ks))

    def logdet_points(self, ks, ps, *, precise: bool = True) -> np.ndarray:
        """log det D at the pairs (k_i, p_i) in one batched call: the scaled basis (full
        accuracy) if ``precise``, else the direct kernel where it applies."""
        k_unique, where = np.unique(ks, return_inverse=True)
        A = self._build.A0 + np.asarray(ps)[:, None, None] * self.p_terms(k_unique)[where]
        self.n_det += len(ps)
        return (log_det if precise else log_det_direct)(A, self._build.n_disp)

    def solve(self, k: float, guess: complex, density_factor: float = 1.0):
        f = self.logdet(k, density_factor)
        return secant_log(f, guess, guess * (1 + 1e-4 + 1e-4j))

    def solve_batch(self, k: float, guesses: np.ndarray, density_factor: float = 1.0,
                    rtol: float = 1e-4):
        """Eigenvalues p near ``guesses`` at one k, all branches in one batched call.

        ``rtol`` bounds the last secant step; the superlinear convergence leaves the root
        ~1e-6 accurate (the V-g tables), and every crossing is refined exactly afterwards.
        """
        op = self.operator(k, density_factor)
        g = np.asarray(guesses, dtype=complex)
        p, conv, n = secant_det(op.A0, op.A1, g, g * (1 + 1e-6 + 1e-6j), op.n_disp, rtol=rtol)
        self.n_det += n
        return p, conv

    def solve_points(self, ks, guesses: np.ndarray, rtol: float = 1e-4):
        """`solve_batch` for one eigenvalue near each guess, each at its own k (one batched
        call per secant iteration over all of them)."""
        g = np.asarray(guesses, dtype=complex)
        p, conv, n = secant_det(self._build.A0, self.p_terms(ks), g, g * (1 + 1e-6 + 1e-6j),
                                self._build.n_disp, rtol=rtol, index=np.arange(g.size))
        self.n_det += n
        return p, conv


def _omega_g(p: complex) -> tuple[float, float]:
    inv = 1 / p
    return float(inv.real**-0.5) if inv.real > 0 else np.nan, float(inv.imag / inv.real)


def _predict(ks: list[float], ps: np.ndarray, k_new: float) -> np.ndarray:
    """Polynomial extrapolation of 1/p in log k through the last (up to) three points.

    ``ps`` (m, n_branches) are the branch values at the common ``ks``. ``1/p = (1 + i g) /
    omega^2``: the aerodynamic terms grow like powers of 1/k, and 1/p (the V-g quantities
    themselves) varies far more gently in log k than p does.
    """
    x = np.log(ks[-3:])
    xn = np.log(k_new)
    w = np.array([np.prod([(xn - x[j]) / (x[i] - x[j]) for j in range(len(x)) if j != i])
                  for i in range(len(x))])
    return 1 / (w @ (1 / np.asarray(ps)[-len(x):]))


def _track_branches(prob: _FlutterProblem, omegas, opts,
                    labels=None) -> list[tuple[Branch, float]]:
    """Follow every in-vacuo mode as a V-g-f branch p(k), k_max -> k_min (MODEL.md 6).

    All branches advance together on one adaptive k sequence (one batched determinant
    call per corrector iteration); a step is halved when any branch's corrector strays
    more than 5 % from its predictor, which also guards against branch switching.
    ``labels``: the mode index of each of ``omegas`` (default 0, 1, ...).
    """
    wing = prob.wing
    b, cosl = wing.semichord, np.cos(wing.sweep)
    k_max, k_min = opts.k_max, opts.k_min
    n = len(omegas)
    label = list(range(n)) if labels is None else list(labels)
    ks = [[k_max] for _ in range(n)]
    messages = [""] * n
    # homotopy on air density at k_max: from the in-vacuo roots to the aeroelastic ones
    p = np.asarray(omegas, dtype=complex) ** 2
    ok = np.ones(n, bool)
    for s in (0.25, 0.5, 0.75, 1.0):
        p_new, conv = prob.solve_batch(k_max, p, s)
        p = np.where(conv, p_new, p)
        ok &= conv
    ps = [[complex(p[i])] for i in range(n)]
    active = [i for i in range(n) if ok[i]]
    for i in range(n):
        if not ok[i]:
            messages[i] = f"mode {label[i] + 1}: no aeroelastic root at k = {k_max}"
    worst = np.zeros(n)
    dlog = np.log(10) / opts.steps_per_decade
    h = dlog / 2
    k_now = k_max
    while active and k_now > k_min * (1 + 1e-12):
        k_new = float(np.exp(max(np.log(k_now) - h, np.log(k_min))))
        # the active branches share their k history (they advance together)
        hist = np.array([ps[i][-3:] for i in active]).T
        pred = _predict(ks[active[0]], hist, k_new)
        last = np.array([ps[i][-1] for i in active])
        p_new, conv = prob.solve_batch(k_new, pred)
        gap = np.abs(p_new - pred) / np.abs(pred)
        bad = ~conv | (gap > 0.05) | (np.abs(p_new - last) > 0.3 * np.abs(last))
        if np.any(bad):
            h /= 2
            if h < dlog / 256:
                for j in np.flatnonzero(bad):
                    i = active[j]
                    v = _omega_g(ps[i][-1])[0] * b / (k_now * cosl)
                    messages[i] = (f"mode {label[i] + 1}: tracking stalled at k = {k_now:.4g} "
                                   f"(V = {v:.4g} m/s)")
                active = [i for j, i in enumerate(active) if not bad[j]]
                h = dlog / 64
            continue
        k_now = k_new
        still = []
        for j, i in enumerate(active):
            if (1 / p_new[j]).real <= 0:
                continue  # omega^2 -> 0: the branch turns static and V is undefined
            ks[i].append(k_new)
            ps[i].append(complex(p_new[j]))
            worst[i] = max(worst[i], gap[j])
            omega = _omega_g(p_new[j])[0]
            if opts.speed_max is not None and omega * b / (k_new * cosl) > 1.2 * opts.speed_max:
                continue
            still.append(i)
        active = still
        # aim at a 1.5 % predictor gap (third-order predictor: gap ~ h^3)
        grow = (1.5e-2 / max(float(np.max(gap)), 1e-12)) ** (1 / 3)
        h = min(dlog, h * float(np.clip(grow, 0.5, 2.0)))
    out = []
    for i in range(n):
        k = np.array(ks[i])
        og = np.array([_omega_g(q) for q in ps[i]])
        speed = og[:, 0] * b / (k * cosl)
        out.append((Branch(label[i], k, speed, og[:, 0], og[:, 1], np.array(ps[i]),
                           complete=not messages[i], message=messages[i]), float(worst[i])))
    return out


def _newton_crossing(prob: _FlutterProblem, k0: float, omega0: float, bounds,
                     xtol: float = 1e-13):
    """Newton on the real pair (k, omega) of det D(k, omega^2) = 0 (MODEL.md section 6).

    Returns ``(x, dg_dk)``: the root ``x = [k, omega]`` and the exact slope of the branch
    damping there, ``dg/dk = (2/omega) Im(J_k / J_omega)`` with ``J = grad f / f`` (implicit
    function theorem on ``f(k, p) = 0``, ``p = omega^2 / (1 + i g)``): ``dg/dk < 0`` is an
    onset (g grows as k falls, i.e. as V grows). None if an iterate leaves ``bounds``
    (k range) or stalls. ``xtol``: relative step at convergence (from 1e-9 up the direct
    kernel is accurate enough; a `_polish` then reaches machine precision).
    """
    x = np.array([k0, omega0])
    step = np.full(2, np.inf)
    for _ in range(25):
        k, w = x
        dk, dw = 1e-7 * k, 1e-7 * w
        # the direct kernel while far from the root, the scaled basis for the last steps
        precise = xtol < 1e-9 and bool(np.all(np.abs(step) <= 1e-6 * np.abs(x)))
        L0, Lw, Lk = prob.logdet_points([k, k, k + dk], [w * w, (w + dw) ** 2, w * w],
                                        precise=precise)
        # secant derivatives of f divided by f, (f(x + dx) - f(x)) / (dx f(x)): exact
        # ratios, so a step comparable to the distance to the root stays a plain secant
        J = np.array([np.expm1(Lk - L0) / dk, np.expm1(Lw - L0) / dw])
        step = _newton_step(J)
        if step is None:
            return None
        # damp wild steps: at most 20 % of the current point
        x = x + step / max(1.0, np.max(np.abs(step / x)) / 0.2)
        if not (bounds[0] <= x[0] <= bounds[1] and x[1] > 0):
            return None
        slope = float(2 / x[1] * (J[0] / J[1]).imag)
        if (precise or xtol >= 1e-9) and np.all(np.abs(step) <= xtol * np.abs(x)):
            return x, slope
    return (x, slope) if np.all(np.abs(step) <= 1e-10 * np.abs(x)) else None


def _polish(prob: _FlutterProblem, x: np.ndarray) -> np.ndarray:
    """One precise Newton step on det D(k, omega^2) = 0 from the converged root ``x``
    rounded to 9 significant digits: machine precision again (the start is within 5e-10),
    and a function of the rounded root only, so the digits do not depend on the path that
    found it (a warm or a cold start): sweeps give the same bytes in any order."""
    x0 = np.array([float(f"{v:.9g}") for v in x])
    k, w = x0
    dk, dw = 1e-7 * k, 1e-7 * w
    L0, Lw, Lk = prob.logdet_points([k, k, k + dk], [w * w, (w + dw) ** 2, w * w])
    J = np.array([np.expm1(Lk - L0) / dk, np.expm1(Lw - L0) / dw])
    step = _newton_step(J)
    return x0 + step if step is not None and np.all(np.abs(step) <= 1e-8 * np.abs(x0)) else x


def _newton_step(J: np.ndarray) -> np.ndarray | None:
    """The real step dx with ``J . dx = -1`` (J = grad f / f, complex (2,)): the Newton
    step of f = 0 in the real pair (k, omega), by Cramer's rule. None if singular."""
    (a, b), (c, d) = J.real, J.imag
    det = a * d - b * c
    if not (np.isfinite(det) and det != 0):
        return None
    return np.array([-d / det, c / det])


def _refine_crossing(prob: _FlutterProblem, br: Branch, j: int):
    """The g = 0 point between tracked points j and j + 1 of a branch, to machine precision.

    Newton on (k, omega) from the linear interpolation; if it strays, Brent's method on
    g(k) (each g from the continued eigenvalue), then Newton again from there.
    """
    g = br.damping
    t = g[j] / (g[j] - g[j + 1])
    k_hi, k_lo = br.k[j], br.k[j + 1]
    bounds = (0.5 * k_lo, 2.0 * k_hi)
    k0 = k_hi + t * (k_lo - k_hi)
    w0 = br.frequency[j] + t * (br.frequency[j + 1] - br.frequency[j])
    root = _newton_crossing(prob, k0, w0, bounds)
    if root is not None:
        return root[0]
    p_hi, p_lo = br.eigenvalue[j], br.eigenvalue[j + 1]

    def damping(k):
        s = np.log(k / k_hi) / np.log(k_lo / k_hi)
        p, _, ok = prob.solve(k, p_hi + s * (p_lo - p_hi))
        if not ok:
            raise SolverError(f"no eigenvalue at k = {k:.6g} while refining a crossing")
        return _omega_g(p)[1]

    from scipy.optimize import brentq

    try:
        k = brentq(damping, k_lo, k_hi, xtol=1e-14 * k_hi, rtol=1e-14)
    except (ValueError, SolverError):
        return None
    s = np.log(k / k_hi) / np.log(k_lo / k_hi)
    p, _, _ = prob.solve(k, p_hi + s * (p_lo - p_hi))
    w = _omega_g(p)[0]
    polished = _newton_crossing(prob, k, w, bounds)
    return polished[0] if polished is not None else np.array([k, w])


#: in-vacuo modes in the basis of the modal search beyond the branches reported [-]
MODAL_EXTRA = 3
#: reduced frequencies per decade of the modal V-g grid (subdivided where needed) [-]
MODAL_PER_DECADE = 12
#: a modal V-g step is subdivided while an eigenvector correlation is below this [-]
MODAL_MAC_MIN = 0.9
#: a modal g extremum (or end value) closer to zero than this is checked exactly [-]
MODAL_HUMP = 0.02
#: a checked modal eigenvalue must be within this relative distance of the exact one [-]
MODAL_CLOSE = 0.02


class _Unverified(Exception):
    """The modal search could not confirm its branches on the exact determinant."""


def _tracked_crossings(prob: _FlutterProblem, omegas, opts, labels=None):
    """Exact tracking: the branches, their refined crossings, notes and the worst step."""
    wing = prob.wing
    b, cosl = wing.semichord, np.cos(wing.sweep)
    branches, crossings, notes = [], [], []
    worst = 0.0
    for br, wst in _track_branches(prob, omegas, opts, labels):
        i = br.mode
        branches.append(br)
        worst = max(worst, wst)
        g = br.damping
        for j in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
            x = _refine_crossing(prob, br, j)
            if x is None:
                notes.append(f"mode {i + 1}: a g = 0 crossing near V = "
                             f"{br.speed[j]:.4g} m/s could not be refined")
                continue
            k, w = _polish(prob, x)
            v = w * b / (k * cosl)
            if opts.speed_max is not None and v > opts.speed_max:
                continue
            crossings.append(FlutterPoint.at(wing, v, w, i, g[j] < 0))
    return branches, crossings, notes, worst


@lru_cache(maxsize=16)
def _modal_grid(k_max: float, k_min: float, per_decade: int) -> np.ndarray:
    """``per_decade`` reduced frequencies per decade from k_max down to k_min."""
    m = max(int(np.ceil(per_decade * np.log10(k_max / k_min))), 1)
    ks = np.geomspace(k_max, k_min, m + 1)
    ks.setflags(write=False)
    return ks


def _modal_branches(model, opts) -> tuple[np.ndarray, np.ndarray, float]:
    """The first ``n_modes`` modal V-g branches p(k) on a grid of decreasing k.

    Eigenvalues are assigned to branches by eigenvector correlation between neighbouring
    k (branch i starts on the eigenvector closest to in-vacuo mode i); a step whose worst
    correlation is below MODAL_MAC_MIN is halved (in log k). Returns k (n_k,), p (n_k, n)
    and the worst correlation.
    """
    from scipy.optimize import linear_sum_assignment

    n = opts.n_modes
    ks = _modal_grid(opts.k_max, opts.k_min, MODAL_PER_DECADE)
    p, X = model.harmonic_eigenvalues(ks)
    for _ in range(8):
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
        bad = np.flatnonzero(mac < MODAL_MAC_MIN)
        if bad.size == 0:
            return ks, np.take_along_axis(p, idx[:, :n], axis=1), float(mac.min())
        # halve the doubtful steps: solve only at the new k, keep k decreasing
        k_new = np.sqrt(ks[bad] * ks[bad + 1])
        p_new, X_new = model.harmonic_eigenvalues(k_new)
        order = np.argsort(-np.concatenate([ks, k_new]), kind="stable")
        ks = np.concatenate([ks, k_new])[order]
        p = np.concatenate([p, p_new])[order]
        X = np.concatenate([X, X_new])[order]
    raise _Unverified(f"modal branches correlate poorly near k = {ks[bad[0]]:.3g}")


def _modal_search(prob: _FlutterProblem, modes: ModesResult, opts):
    """Branches from the modal V-g problem, crossings solved exactly (module docstring).

    Every modal sign change of g is solved by `_newton_crossing` from its interpolated
    (k, omega) and accepted only if the exact root lies in the same k interval (one grid
    step of margin), within 5 % in frequency, with the same direction (exact dg/dk) and
    is not the root of another modal crossing. Where a modal g comes within MODAL_HUMP of
    zero without crossing (a hump, or the ends of the k range), and at the last point of
    every branch below the stop speed, the exact eigenvalue found from the modal one must
    be within MODAL_CLOSE of it, with the same sign of g.

    The checks and crossings are taken in order of speed, and none that cannot lie below
    the first confirmed onset (or ``speed_max``): the search ends at the critical onset.
    Returns the branches (None for one that did not check out), the crossings of the
    others, a reason per failed branch and the worst step measure. Raises `_Unverified`
    when the modal branches themselves cannot be followed.
    """
    wing = prob.wing
    b, cosl = wing.semichord, np.cos(wing.sweep)
    model = modal_model(wing, len(modes.frequencies), modes=modes)
    ks, P, mac = _modal_branches(model, opts)
    inv = 1 / P
    with np.errstate(invalid="ignore", divide="ignore"):
        omega = np.where(inv.real > 0, inv.real, np.nan) ** -0.5
        damping = inv.imag / inv.real
    speed = omega * b / (ks[:, None] * cosl)
    step = ks[0] / ks[1] if len(ks) > 1 else 1.0
    branches: list[Branch | None] = []
    tasks = []  # (lowest exact speed it can concern [m/s], kind, branch, index)
    for i in range(opts.n_modes):
        # a branch ends where it turns static (omega^2 -> 0) or beyond 1.2 speed_max
        alive = np.isfinite(omega[:, i])
        m = len(ks) if alive.all() else int(np.argmin(alive))
        if opts.speed_max is not None:
            over = np.flatnonzero(speed[:m, i] > 1.2 * opts.speed_max)
            m = m if over.size == 0 else int(over[0]) + 1  # the tracking keeps that point
        br = Branch(i, ks[:m], speed[:m, i], omega[:m, i], damping[:m, i], P[:m, i])
        branches.append(br)
        if m == 0:  # static already at k_max: nothing to follow
            continue
        g = br.damping
        near = np.abs(g) < MODAL_HUMP
        extremum = np.zeros(m, bool)
        extremum[[0, m - 1]] = True  # the ends of the k range
        if m > 2:
            sg, ag = np.sign(g), np.abs(g)
            extremum[1:-1] = (sg[:-2] == sg[1:-1]) & (sg[2:] == sg[1:-1]) \
                & (ag[1:-1] <= ag[:-2]) & (ag[1:-1] <= ag[2:])
        # at the ends, keep only the checks that could reveal a missed onset
        extremum[0] &= g[0] > 0  # exact g < 0 there: an onset just above V(k_max)
        extremum[m - 1] &= g[m - 1] < 0  # exact g > 0 there: an onset before k_min
        for j in np.flatnonzero(near & extremum):
            tasks.append((br.speed[j] / step, "check", i, int(j)))
        for j in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0):
            # an accepted root has k <= k_j step and omega >= 0.95 omega_0
            w_low = 0.95 * min(br.frequency[j], br.frequency[j + 1])
            tasks.append((w_low * b / (ks[j] * step * cosl), "crossing", i, int(j)))
    tasks.sort(key=lambda t: t[0])
    crossings, roots, failed = [], [], {}
    done, checked = set(), set()

    def fail(i: int, reason: str) -> None:  # the branch is then tracked exactly instead
        nonlocal crossings
        failed[i] = reason
        branches[i] = None
        crossings = [c for c in crossings if c.mode != i]

    v_max = np.inf if opts.speed_max is None else opts.speed_max
    while True:
        v_stop = min((c.speed for c in crossings if c.onset), default=v_max)
        live = [t for t in tasks if t[0] <= v_stop and t[2] not in failed and t not in done]
        cross = [t for t in live if t[1] == "crossing"]
        if cross:  # one at a time, in order of speed: each may lower the stop speed
            done.add(cross[0])
            _, _, i, j = cross[0]
            try:
                point = _modal_crossing(prob, branches[i], j, step, roots)
            except _Unverified as exc:
                fail(i, str(exc))
                continue
            if opts.speed_max is None or point.speed <= opts.speed_max:
                crossings.append(point)
            continue
        # then, in one batch, the checks below the stop speed and every branch at its
        # fastest point below it (the modal model is least accurate at high speed, and
        # there a wrong branch identity shows)
        todo = {(i, j) for _, _, i, j in live}
        for i, br in enumerate(branches):
            reach = np.flatnonzero(br.speed <= v_stop) if br is not None else []
            if len(reach):
                todo.add((i, int(reach[-1])))
        todo -= checked
        if not todo:
            break
        checked |= todo
        done.update(live)
        for i, reason in _modal_checks(prob, branches, sorted(todo)).items():
            fail(i, reason)
    return branches, crossings, failed, 1.0 - mac


def _modal_flutter(prob: _FlutterProblem, modes: ModesResult, opts):
    """`_modal_search`, with every branch that did not check out tracked exactly instead.

    Returns the branches, crossings, notes and worst step measure as `_tracked_crossings`.
    """
    branches, crossings, failed, worst = _modal_search(prob, modes, opts)
    if not failed:
        return branches, crossings, [], worst
    redo = sorted(failed)
    exact, more, notes, w_t = _tracked_crossings(
        prob, [modes.frequencies[i] for i in redo], opts, labels=redo)
    for br in exact:
        branches[br.mode] = br
    # a modal crossing at the root of an exactly tracked branch carried the wrong branch
    # identity: the tracked one is kept
    crossings = [c for c in crossings if not any(
        abs(c.speed - t.speed) <= 1e-9 * t.speed
        and abs(c.frequency - t.frequency) <= 1e-9 * t.frequency for t in more)]
    notes = [f"{failed[i]}: mode {i + 1} tracked exactly" for i in redo] + notes
    return branches, crossings + more, notes, max(worst, w_t)


def _modal_checks(prob: _FlutterProblem, branches, points) -> dict[int, str]:
    """Each point (i, j) of a modal branch must be within MODAL_CLOSE of an exact
    eigenvalue with the same sign of g. Returns the reason per branch that fails."""
    P = np.array([branches[i].eigenvalue[j] for i, j in points])
    p_exact, conv = prob.solve_points([branches[i].k[j] for i, j in points], P)
    failed: dict[int, str] = {}
    for (i, j), p_m, p_e, ok in zip(points, P, p_exact, conv, strict=True):
        where = f"mode {i + 1} at k = {branches[i].k[j]:.4g}"
        if not ok or abs(p_e - p_m) > MODAL_CLOSE * abs(p_m):
            failed.setdefault(i, f"{where}: the modal eigenvalue is off the exact one")
        elif np.sign(_omega_g(p_e)[1]) != np.sign(branches[i].damping[j]):
            failed.setdefault(i, f"{where}: the exact damping has the other sign")
    return failed


def _modal_crossing(prob: _FlutterProblem, br: Branch, j: int, step: float,
                    roots: list) -> FlutterPoint:
    """The exact crossing of a modal branch between its points j and j + 1, checked
    (`_modal_search`; `_Unverified` if not); ``roots`` collects the exact (k, omega)."""
    wing = prob.wing
    ks, g = br.k, br.damping
    t = g[j] / (g[j] - g[j + 1])
    k0 = float(ks[j] * (ks[j + 1] / ks[j]) ** t)
    w0 = float(br.frequency[j] + t * (br.frequency[j + 1] - br.frequency[j]))
    root = _newton_crossing(prob, k0, w0, (0.5 * ks[j + 1], 2.0 * ks[j]), xtol=1e-9)
    where = f"mode {br.mode + 1}: the modal crossing near V = {br.speed[j]:.4g} m/s"
    if root is None:
        raise _Unverified(f"{where} has no exact root")
    x, slope = root
    k, w = x
    if not (ks[j + 1] / step <= k <= ks[j] * step and abs(w - w0) <= 0.05 * w0):
        raise _Unverified(f"{where} has its exact root elsewhere")
    if (slope < 0) != (g[j] < 0):
        raise _Unverified(f"{where} has the other direction")
    if any(abs(k - k1) <= 1e-9 * k and abs(w - w1) <= 1e-9 * w for k1, w1 in roots):
        raise _Unverified(f"{where} shares its exact root with another")
    roots.append((k, w))
    k, w = _polish(prob, x)
    v = w * wing.semichord / (k * np.cos(wing.sweep))
    return FlutterPoint.at(wing, v, w, br.mode, g[j] < 0)


def flutter(wing: Wing, *, n_modes: int | None = None, speed_max: float | None = None,
            k_min: float | None = None, k_max: float | None = None,
            search: str | None = None, guess=None) -> FlutterResult:
    """Flutter speed and frequency of the wing: every g = 0 crossing of the first modes.

    Parameters override ``wing.analysis``: n_modes [-], speed_max [m/s], k_min, k_max [-],
    search ("tracking", "modal" or "auto" = "tracking", see the module docstring).
    ``guess``: in-vacuo frequencies of a neighbouring wing [rad/s], e.g.
    `FlutterResult.basis`, continued instead of scanned (`modes.natural_frequencies`).
    """
    from dataclasses import replace

    opts = wing.analysis
    kw = {"n_modes": n_modes, "speed_max": speed_max, "k_min": k_min, "k_max": k_max,
          "search": search}
    opts = replace(opts, **{key: v for key, v in kw.items() if v is not None})
    if opts.search not in SEARCHES:
        raise ConfigError("search", opts.search, f"one of {', '.join(SEARCHES)}")
    prob = _FlutterProblem(wing)
    notes: list[str] = []
    n = opts.n_modes
    used = "tracking" if opts.search == "auto" else opts.search
    if used == "modal":
        modes = natural_frequencies(wing, n + MODAL_EXTRA, guess=guess)
        prob.n_det = modes.n_det
        try:
            branches, crossings, notes, worst = _modal_flutter(prob, modes, opts)
        except (_Unverified, SolverError) as exc:
            notes.append(f"modal search not possible ({exc}): exact tracking used")
            used = "tracking"
    else:
        modes = natural_frequencies(wing, n, guess=guess)
        prob.n_det = modes.n_det
    basis = modes.frequencies
    if used == "tracking":
        branches, crossings, notes_t, worst = _tracked_crossings(prob, basis[:n], opts)
        notes += notes_t
    crossings.sort(key=lambda c: c.speed)
    # flutter is where a mode becomes unstable (g from - to +); a recovery crossing
    # (+ to -) is listed but never reported as the flutter point
    onsets = [c for c in crossings if c.onset]
    critical = onsets[0] if onsets else None
    msgs = [br.message for br in branches if br.message] + notes
    for br in branches:
        if br.damping.size and br.damping[0] > 0:
            # e.g. Barmby's sweep terms at high k on a forward-swept wing: a tiny g > 0
            msgs.append(f"mode {br.mode + 1} needs g = {br.damping[0]:+.2g} already at the "
                        f"lowest tracked speed {br.speed[0]:.3g} m/s (k = {br.k[0]:g})")
    if critical is None:
        msgs.insert(0, f"no flutter onset for k in [{opts.k_min}, {opts.k_max}]"
                    + (f" below {opts.speed_max} m/s" if opts.speed_max else ""))
    return FlutterResult(
        flutter=critical, crossings=tuple(crossings), branches=tuple(branches),
        omega_h=wing.omega_h, natural_frequencies=basis[:n], n_det=prob.n_det,
        worst_step=worst, message="; ".join(msgs), wing=wing, search=used, basis=basis)


def flutter_mode_shape(wing: Wing, point: FlutterPoint, eta: np.ndarray | None = None):
    """Complex flutter mode along eta = y/l: h [m], theta [rad], normalised so that the
    largest |h| or |theta| b is one and its phase is zero there."""
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta)
    prob = _FlutterProblem(wing)
    op = prob.operator(point.reduced_frequency)
    Y = null_solution(op.matrix(point.frequency**2), op.n_disp, eta) * op.scale[:, None]
    h, th = Y[0], Y[1]
    ref = h[np.argmax(np.abs(h))] if np.max(np.abs(h)) >= np.max(np.abs(th * wing.semichord)) \
        else th[np.argmax(np.abs(th))] * wing.semichord
    return {"eta": eta, "h": h / ref, "theta": th / ref}
