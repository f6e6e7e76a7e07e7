"""Exact crossings g = g_s: Newton on the real pair (k, omega) of
det D(k, omega^2 / (1 + i g_s)) = 0.

A crossing of a branch is where its required damping g equals the structural damping
g_s of its mode (`Branch.structural_damping`; 0: neutral stability): harmonic motion at
``p = omega^2 / (1 + i g_s)`` solves the exact harmonic problem at reduced frequency k.
The two real unknowns (k, omega) are found by Newton's method on the complex ``det D``
(two real equations), then `polish`-ed to machine precision from a rounded start.
"""

from __future__ import annotations

import numpy as np

from ...errors import SolverError
from .problem import FlutterProblem, omega_g
from .results import Branch

#: Newton iterations before giving up [-]
NEWTON_MAXITER = 25
#: relative finite-difference step in k and in omega of the Jacobian [-]
DIFF_STEP = 1e-7
#: a Newton step is at most this fraction of the current point (damps wild steps) [-]
STEP_FRACTION = 0.2
#: down to this relative step the direct kernel is accurate enough [-]; below it, and once
#: the steps fall below PRECISE_NEAR, the scaled basis (`numerics.determinant.log_det`)
DIRECT_XTOL = 1e-9
PRECISE_NEAR = 1e-6
#: a Newton run that ran out of iterations is still accepted at this relative step [-]
STALL_XTOL = 1e-10
#: a chord step (`newton_crossing`'s ``chord``) is kept while it is at most this fraction
#: of the step before it (the error it leaves is about that fraction of its own size:
#: at convergence within 1e-3 xtol, below the direct kernel's own scatter); a slower one
#: is taken again with a new Jacobian [-]
CHORD_RATE = 1e-3
#: significant digits of the root `polish` starts from, and its largest accepted step [-]
POLISH_DIGITS = 9
POLISH_STEP_MAX = 1e-8
#: tolerances of the Brent fallback on g(k) in `refine_crossing` (relative to k) [-]
BRENT_RTOL = 1e-14


def p_factor(damping: float) -> complex | float:
    """``p / omega^2 = 1 / (1 + i g_s)`` on the line g = g_s [-] (exactly 1.0 for g_s = 0,
    so that the undamped crossings keep their bits)."""
    return 1.0 if damping == 0 else 1 / (1 + 1j * damping)


def _log_f(prob: FlutterProblem, ks, omegas, damping: float, precise: bool) -> np.ndarray:
    """``log f`` at the points (k_i, omega_i) [-, rad/s] in one batched call: ``f(k, omega)
    = det D(k, omega^2 / (1 + i g_s))``, g_s = ``damping``."""
    c = p_factor(damping)
    return prob.logdet_points(ks, [c * (w * w) for w in omegas], precise=precise)


def _jacobian(prob: FlutterProblem, x: np.ndarray, *, precise: bool = True,
              damping: float = 0.0, l0: complex | None = None) -> tuple[np.ndarray, complex]:
    """``(J, log f(x))``, ``J = grad f / f`` (complex (2,)) of ``f(k, omega) = det D(k,
    omega^2 / (1 + i g_s))`` at x (g_s = ``damping``) by forward differences of ``log f``:
    ``(f(x + dx) - f(x)) / (dx f(x)) = expm1(dL) / dx``, exact ratios, so a step
    comparable to the distance to the root stays a plain secant. ``l0``: log f(x), when
    already evaluated (with the same ``precise``)."""
    k, w = x
    dk, dw = DIFF_STEP * k, DIFF_STEP * w
    ks, ws = [k, k + dk], [w + dw, w]
    if l0 is None:
        ks, ws = [k, *ks], [w, *ws]
    L = _log_f(prob, ks, ws, damping, precise)
    L0, (Lw, Lk) = (L[0], L[1:]) if l0 is None else (l0, L)
    with np.errstate(invalid="ignore", divide="ignore"):  # k = 0: `_newton_step` refuses it
        return np.array([np.expm1(Lk - L0) / dk, np.expm1(Lw - L0) / dw]), L0


def _newton_step(J: np.ndarray) -> np.ndarray | None:
    """The real step dx with ``J . dx = -1`` (J = grad f / f, complex (2,)): the Newton
    step of f = 0 in the real pair (k, omega), by Cramer's rule. None if singular."""
    (a, b), (c, d) = J.real, J.imag
    det = a * d - b * c
    if not (np.isfinite(det) and det != 0):
        return None
    return np.array([-d / det, c / det])


def newton_crossing(prob: FlutterProblem, k0: float, omega0: float, bounds,
                    xtol: float = 1e-13, damping: float = 0.0, chord: bool = False):
    """Newton on the real pair (k, omega) of det D(k, omega^2 / (1 + i g_s)) = 0 (docs/theory.md
    section 6.2), g_s = ``damping`` [-]: where the branch's required damping is g_s.

    Returns ``(x, dg_dk)``: the root ``x = [k, omega]`` and the exact slope of the branch
    damping there, ``dg/dk = (2/omega) (1 + g_s^2) Im(J_k / J_omega)`` with ``J = grad f /
    f`` (implicit function theorem on ``f(k, p) = 0``, ``p = omega^2 / (1 + i g)``, at
    ``g = g_s``): ``dg/dk < 0`` is an onset (g grows as k falls, i.e. as V grows). None
    if an iterate leaves ``bounds`` (k range) or stalls. ``xtol``: relative step at
    convergence (from DIRECT_XTOL up the direct kernel is accurate enough; a `polish` then
    reaches machine precision).

    ``chord``: after the first step, keep the last Jacobian of f (``grad f``, the last
    computed ``J`` times ``f`` there) and evaluate f alone, one determinant instead of
    three a step, while each step is at most CHORD_RATE of the one before (else the
    Jacobian is taken again at the same point, its f reused): from a start within
    ``e`` of the root (relative), the error after a chord step is about ``e`` times the
    one before it, so a predicted start (a sweep's, within ~1e-6) converges in one
    Newton step and one chord step, four determinants instead of six.
    """
    x = np.array([k0, omega0])
    step = np.full(2, np.inf)
    kept = None  # (grad f / f at the last Jacobian, log f there) for the chord steps
    for _ in range(NEWTON_MAXITER):
        # the direct kernel while far from the root, the scaled basis for the last steps
        precise = xtol < DIRECT_XTOL and bool(np.all(np.abs(step) <= PRECISE_NEAR * np.abs(x)))
        J = l0 = None
        if kept is not None:  # a chord step: f alone at x, grad f kept
            l0 = complex(_log_f(prob, [x[0]], [x[1]], damping, precise)[0])
            J = kept[0] * np.exp(kept[1] - l0)
            new = _newton_step(J)
            if new is None or not np.all(np.abs(new) <= CHORD_RATE * np.abs(step)):
                J = None  # too slow: a new Jacobian at x
        if J is None:
            J, l0 = _jacobian(prob, x, precise=precise, damping=damping, l0=l0)
            new = _newton_step(J)
            if new is None:
                return None
            kept = (J, l0) if chord else None
        step = new
        x = x + step / max(1.0, np.max(np.abs(step / x)) / STEP_FRACTION)
        if not (bounds[0] <= x[0] <= bounds[1] and x[1] > 0):
            return None
        slope = float(2 / x[1] * (1 + damping**2) * (J[0] / J[1]).imag)
        if (precise or xtol >= DIRECT_XTOL) and np.all(np.abs(step) <= xtol * np.abs(x)):
            return x, slope
    return (x, slope) if np.all(np.abs(step) <= STALL_XTOL * np.abs(x)) else None


def polish(prob: FlutterProblem, x: np.ndarray, damping: float = 0.0) -> np.ndarray:
    """One precise Newton step on det D(k, omega^2 / (1 + i g_s)) = 0 (g_s = ``damping``)
    from the converged root ``x`` rounded to POLISH_DIGITS significant digits: machine
    precision again (the start is within 5e-10), and a function of the rounded root only,
    so the digits do not depend on the path that found it (a warm or a cold start): sweeps
    give the same bytes in any order."""
    x0 = np.array([float(f"{v:.{POLISH_DIGITS}g}") for v in x])
    step = _newton_step(_jacobian(prob, x0, damping=damping)[0])
    ok = step is not None and np.all(np.abs(step) <= POLISH_STEP_MAX * np.abs(x0))
    return x0 + step if ok else x


def interpolated_crossing(br: Branch, j: int, *, log_k: bool = False) -> tuple[float, float]:
    """(k, omega) where g - g_s vanishes on the chord between points j and j + 1 of a
    branch (linear in g and omega, in k or, with ``log_k``, in log k): the start of the
    Newton runs (a sign change of g - g_s lies between the points)."""
    g = br.excess
    t = g[j] / (g[j] - g[j + 1])
    k0, k1 = br.k[j], br.k[j + 1]
    k = k0 * (k1 / k0) ** t if log_k else k0 + t * (k1 - k0)
    return float(k), float(br.frequency[j] + t * (br.frequency[j + 1] - br.frequency[j]))


def refine_crossing(prob: FlutterProblem, br: Branch, j: int):
    """The g = g_s point between tracked points j and j + 1 of a branch, to machine
    precision.

    Newton on (k, omega) from the linear interpolation; if it strays (or leaves the
    bracket [k_{j+1}, k_j]), Brent's method on g(k) - g_s (each g from the continued
    eigenvalue), then Newton again from there.
    """
    gs = br.structural_damping
    k_hi, k_lo = br.k[j], br.k[j + 1]
    bounds = (0.5 * k_lo, 2.0 * k_hi)
    k0, w0 = interpolated_crossing(br, j)
    root = newton_crossing(prob, k0, w0, bounds, damping=gs)
    # a root outside the bracket is a neighbouring crossing's (the two of a narrow hump
    # are close): Brent's method in the bracket instead
    if root is not None and k_lo <= root[0][0] <= k_hi:
        return root[0]
    p_hi, p_lo = br.eigenvalue[j], br.eigenvalue[j + 1]

    def eigenvalue(k):  # continued along the branch, interpolated in log k
        s = np.log(k / k_hi) / np.log(k_lo / k_hi)
        return prob.solve(k, p_hi + s * (p_lo - p_hi))

    def excess(k):  # g - g_s
        p, _, ok = eigenvalue(k)
        if not ok:
            raise SolverError(f"no eigenvalue at k = {k:.6g} while refining a crossing")
        return omega_g(p)[1] - gs

    from scipy.optimize import brentq  # here: SciPy's optimizers load only when needed

    try:
        k = brentq(excess, k_lo, k_hi, xtol=BRENT_RTOL * k_hi, rtol=BRENT_RTOL)
    except (ValueError, SolverError):
        return None
    w = omega_g(eigenvalue(k)[0])[0]
    polished = newton_crossing(prob, k, w, bounds, damping=gs)
    if polished is not None and k_lo <= polished[0][0] <= k_hi:
        return polished[0]
    return np.array([k, w])
