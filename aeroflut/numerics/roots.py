"""Root finders for functions known by their logarithm ``L(p) = log f(p)`` (docs/theory.md
sections 5.6 and 6.1-6.4), certified by the zero counts of `numerics.counts`.

The cantilever determinant spans hundreds of decades, so solvers never form f: a secant
step needs only the ratio ``f(p0)/f(p1) = exp(L0 - L1)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import BracketError
from .counts import count_zeros, count_zeros_real, real_sign

#: a bracket whose ends differ by more than this many e-folds of |f| is bisected before
#: the secant: from the small end the secant would crawl, and f taken relative to the
#: large end would underflow to a false zero [-]
BRACKET_LOG_RANGE = 30.0
#: the smallest |f| relative to a bracket's reference that is kept: an underflow keeps
#: its sign (only an exact zero, log f = -inf, is a root) [-]
_TINY = np.finfo(float).tiny
#: a zero whose imaginary part is below this fraction of its modulus is taken as real
#: (`first_real_root`: a converged secant leaves rounding-level imaginary parts) [-]
REAL_ZERO_IMAG = 1e-9
#: points on the circle that confirms a complex zero (`_two_zeros`) [-]
CIRCLE_POINTS = 16
#: most points on one contour of `first_real_root` [-]
COUNT_POINTS_MAX = 1024
#: off-centre split of an interval on counts, so a symmetric pair is not cut [-]
SPLIT = 0.4142135623730951


def _ratio(l0: complex, l1: complex) -> complex:
    d = l0 - l1
    return np.exp(complex(min(d.real, 700.0), np.angle(np.exp(1j * d.imag))))


def secant_log(
    logf: Callable[[complex], complex],
    p0: complex,
    p1: complex,
    *,
    rtol: float = 1e-13,
    maxiter: int = 30,
) -> tuple[complex, int, bool]:
    """Complex secant on f via its log: ``p2 = p1 - (p1 - p0) / (1 - f0/f1)``.

    Returns (root, iterations, converged). Converges superlinearly at simple roots.
    """
    l0, l1 = logf(p0), logf(p1)
    for it in range(1, maxiter + 1):
        r = _ratio(l0, l1)
        if not np.isfinite(r) or r == 1:
            return p1, it, False
        p2 = p1 - (p1 - p0) / (1 - r)
        if not np.isfinite(p2):
            return p1, it, False
        if abs(p2 - p1) <= rtol * max(abs(p2), 1e-300):
            return p2, it, True
        p0, l0 = p1, l1
        p1, l1 = p2, logf(p2)
        if not np.isfinite(l1.real) and l1.real < 0:  # landed exactly on the root
            return p1, it, True
    return p1, maxiter, False


def secant_log_batch(
    logf: Callable[[np.ndarray], np.ndarray],
    p0: np.ndarray,
    p1: np.ndarray,
    *,
    rtol: float | np.ndarray = 1e-13,
    maxiter: int = 30,
    indexed: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """`secant_log` on many independent roots at once (one batched ``logf`` call per
    iteration, on the unconverged ones only; ``rtol`` one tolerance or one per root).
    Returns (roots, converged).

    ``indexed``: call ``logf(p, index)`` with the position of each value in ``p0`` (for
    roots of different functions, one per position).
    """
    p0 = np.array(p0, dtype=complex)
    p1 = np.array(p1, dtype=complex)
    rtol = np.broadcast_to(np.asarray(rtol, dtype=float), p0.shape)

    def call(p, index):
        return logf(p, index) if indexed else logf(p)

    every = np.arange(p0.size)
    # both starting points in one batched call
    l0, l1 = np.split(call(np.concatenate([p0, p1]), np.concatenate([every, every])), 2)
    done = np.zeros(p0.shape, bool)
    out = p1.copy()
    # the unconverged ones only: positions, the last two iterates and their log values
    idx, a0, a1, m0, m1 = every, p0, p1, l0, l1
    for _ in range(maxiter):
        d = m0 - m1
        with np.errstate(all="ignore"):
            r = np.exp(np.minimum(d.real, 700.0) + 1j * np.angle(np.exp(1j * d.imag)))
            p2 = a1 - (a1 - a0) / (1 - r)
        bad = ~np.isfinite(p2)
        conv = ~bad & (np.abs(p2 - a1) <= rtol[idx] * np.abs(p2))
        out[idx] = np.where(bad, a1, p2)
        done[idx[conv]] = True
        keep = ~bad & ~conv
        if not keep.any():
            break
        idx, a0, m0, a1 = idx[keep], a1[keep], m1[keep], p2[keep]
        m1 = call(a1, idx)
        exact = ~np.isfinite(m1.real) & (m1.real < 0)  # landed exactly on a root
        if exact.any():
            done[idx[exact]] = True
            idx, a0, m0, a1, m1 = (x[~exact] for x in (idx, a0, m0, a1, m1))
            if idx.size == 0:
                break
    return out, done


def real_value(logf_values: np.ndarray, reference: float) -> np.ndarray:
    """``Re f / exp(reference)`` from log values: a real function with f's sign."""
    d = np.asarray(logf_values) - reference
    # clip the magnitude only: the sign (and a root's location) is unchanged
    return np.real(np.exp(np.minimum(d.real, 700.0) + 1j * d.imag))


def _signed_value(logf_values: np.ndarray, reference) -> np.ndarray:
    """`real_value`, with an underflow kept at the smallest normal number of f's sign:
    only an exact zero is a zero (a bracket's far end may be 1e-400 of the other)."""
    v = real_value(logf_values, reference)
    zero = v == 0
    if zero.any():  # real_sign is 0 at an exact zero: it stays one
        v = np.where(zero, real_sign(logf_values) * _TINY, v)
    return v


def bracketed_real_root(
    logf: Callable[[float], complex], a: float, b: float, *, xtol: float = 0.0
) -> float:
    """Root of a real f (known by its log) in a bracket [a, b] with a sign change (Brent)."""
    from scipy.optimize import brentq

    la, lb = logf(a), logf(b)
    ref = max(la.real, lb.real)

    def g(x):
        return float(_signed_value(logf(x), ref))

    ga, gb = float(_signed_value(la, ref)), float(_signed_value(lb, ref))
    if ga == 0:
        return a
    if gb == 0:
        return b
    if ga * gb > 0:
        raise BracketError(f"no sign change in [{a}, {b}]: f(a)={ga:g}, f(b)={gb:g}")
    tol = xtol if xtol > 0 else 4 * np.finfo(float).eps * max(abs(a), abs(b))
    return brentq(g, a, b, xtol=tol, rtol=4 * np.finfo(float).eps, maxiter=200)


def bracketed_real_roots(
    logf: Callable[[np.ndarray], np.ndarray],
    a: np.ndarray,
    b: np.ndarray,
    la: np.ndarray | None = None,
    lb: np.ndarray | None = None,
    *,
    maxiter: int = 100,
) -> np.ndarray:
    """`bracketed_real_root` on many brackets at once: the Anderson-Bjorck bracketing
    secant (superlinear, never leaves its bracket), one batched ``logf`` call per
    iteration on the unconverged brackets. ``la``, ``lb``: known log values at a, b.

    Each bracket must hold a sign change of f (a BracketError, a ValueError, otherwise).
    Converges to 4 eps relative, as Brent's method. A bracket whose ends differ by more than
    `BRACKET_LOG_RANGE` e-folds is first bisected on signs (`_narrowed`).
    """
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    if la is None or lb is None:
        la, lb = np.split(logf(np.concatenate([a, b])), 2)
    la, lb = np.array(la, dtype=complex), np.array(lb, dtype=complex)
    if np.any(real_sign(la) * real_sign(lb) > 0):
        bad = np.flatnonzero(real_sign(la) * real_sign(lb) > 0)
        raise BracketError(f"no sign change in [{a[bad[0]]}, {b[bad[0]]}]")
    _narrowed(logf, a, b, la, lb)
    ref = np.maximum(la.real, lb.real)
    fa, fb = _signed_value(la, ref), _signed_value(lb, ref)
    out = np.where(fa == 0, a, b)
    active = np.flatnonzero((fa != 0) & (fb != 0))
    tol = 4 * np.finfo(float).eps
    for _ in range(maxiter):
        if active.size == 0:
            break
        A, B, FA, FB = a[active], b[active], fa[active], fb[active]
        c = (A * FB - B * FA) / (FB - FA)
        inside = (c > np.minimum(A, B)) & (c < np.maximum(A, B))
        # a secant step from the last iterate b that rounds onto it: the point half the
        # tolerance from b towards a, whose sign closes the bracket to the tolerance or
        # moves it on (the midpoint would throw the bracket's progress away, and the
        # retained end, far off, would then be halved towards b, one evaluation a halving)
        onto_b = ~inside & (np.abs(c - B) <= tol * np.abs(B))
        c = np.where(inside, c, np.where(onto_b, B + np.sign(A - B) * (tol / 2) * np.abs(B),
                                         (A + B) / 2))
        fc = _signed_value(logf(c), ref[active])
        side = (fc < 0) != (FB < 0)  # the root is between c and b: b is the retained end
        with np.errstate(over="ignore"):  # fc/FB = inf: m = -inf, so the halving applies
            m = 1 - fc / FB
        # Anderson-Bjorck: the retained end scaled by m (0 < m < 1), else halved
        fa_new = FA * np.where(~side & (m > 0), m, 0.5)
        fa[active] = np.where(side, FB, np.where(fa_new == 0, np.sign(FA) * _TINY, fa_new))
        a[active] = np.where(side, B, A)
        b[active], fb[active] = c, fc
        out[active] = c
        done = (fc == 0) | (np.abs(c - B) <= tol * np.abs(c)) \
            | (np.abs(a[active] - c) <= tol * np.abs(c))
        active = active[~done]
    return out


def _narrowed(logf, a: np.ndarray, b: np.ndarray, la: np.ndarray, lb: np.ndarray) -> None:
    """Bisect, on the signs of f only, every bracket whose ends differ by more than
    `BRACKET_LOG_RANGE` e-folds, until they do not (a, b, la, lb updated in place)."""
    tol = 4 * np.finfo(float).eps
    while True:
        wide = np.abs(la.real - lb.real) > BRACKET_LOG_RANGE
        if not wide.any():
            return
        i = np.flatnonzero(wide & (real_sign(la) * real_sign(lb) < 0)
                           & (np.abs(b - a) > tol * np.abs(b)))
        if i.size == 0:
            return
        m = (a[i] + b[i]) / 2
        lm = np.asarray(logf(m), dtype=complex)
        left = real_sign(lm) * real_sign(la[i]) <= 0  # the root is in [a, m]
        b[i[left]], lb[i[left]] = m[left], lm[left]
        a[i[~left]], la[i[~left]] = m[~left], lm[~left]


@dataclass(frozen=True)
class FirstRealRoot:
    """Result of `first_real_root`.

    root : the smallest real zero found in (a, b) (None: none)
    verified : the argument principle shows that f has no real zero in (a, root) (in
        (a, b) when root is None)
    reason : why it is not verified ("" when it is)
    contours : zero counts used [-]
    """

    root: float | None
    verified: bool
    reason: str = ""
    contours: int = 0


def first_real_root(
    logf: Callable[[np.ndarray], np.ndarray],
    a: float,
    b: float,
    *,
    count: int | None = None,
    known: float | None = None,
    samples: tuple[np.ndarray, np.ndarray] | None = None,
    aspect: float = 0.5,
    n: int = 16,
    max_contours: int = 32,
    max_evaluations: int = 2000,
    resolution: float = 1e-9,
) -> FirstRealRoot:
    """The smallest real zero in (a, b) of an f that is analytic around [a, b] and real
    on the real axis but not self-adjoint (non-real zeros in conjugate pairs), certified
    by the argument principle (`count_zeros_real`).

    The interval is bisected on counts, left part first: a real zero stays inside the
    ellipse of the part that holds it, while a conjugate pair at height y leaves the
    ellipses once they are thinner than y, so bisection separates real zeros and sheds
    complex pairs. A count of one is a real zero, refined on its sign change; a count of
    two is first tried as one conjugate pair or two real zeros (`_two_zeros`).

    count : zeros inside the ellipse of [a, b], when already counted
    known : a real zero in (a, b) already refined (a scan's): returned when a part
        that holds it alone is reached
    samples : (x, log f(x)) at real points already evaluated (a scan's): reused at
        the ends of the parts, and a pair is looked for from the smallest |f| among them
    max_contours, max_evaluations : the counts and evaluations of f allowed [-]
    resolution : the shortest part, relative to b [-]
    Where the counts cannot be resolved the result is not verified and says where;
    its root is then ``known`` (or the lowest zero located), never a guess.
    """
    stack: list[tuple[float, float, int | None]] = [(a, b, count)]
    contours = 0
    ends: dict[float, complex] = {} if samples is None else dict(zip(*samples, strict=True))
    used = [0]

    def counted(z):
        used[0] += np.size(z)
        return logf(z)

    def at(x: float) -> complex:  # f on the real axis, each point once
        if x not in ends:
            ends[x] = complex(np.asarray(counted(np.array([x], dtype=complex)))[0])
        return ends[x]

    def unverified(reason: str, root: float | None = known) -> FirstRealRoot:
        return FirstRealRoot(root, False, reason, contours)

    while stack:
        lo, hi, N = stack.pop()
        if N is None:
            left = max_evaluations - used[0]
            if contours >= max_contours or left < n:
                return unverified(f"zeros in [{lo:.6g}, {hi:.6g}] not counted within "
                                  f"{contours} contours and {used[0]} evaluations")
            contours += 1
            N = count_zeros_real(counted, lo, hi, la=at(lo), lb=at(hi), n=n, aspect=aspect,
                                 n_max=min(left, COUNT_POINTS_MAX))
        if N == 0:
            continue
        if N == 1:  # odd: a real zero, and the only one
            if known is not None and lo < known < hi:
                return FirstRealRoot(known, True, "", contours)
            root = bracketed_real_roots(counted, [lo], [hi], [at(lo)], [at(hi)])[0]
            return FirstRealRoot(float(root), True, "", contours)
        if N == 2:
            kind, x = _two_zeros(counted, lo, hi, at(lo), at(hi), aspect,
                                 _dip(samples, lo, hi))
            if kind == "complex":
                continue
            if kind == "real":
                return FirstRealRoot(x, True, "", contours)
            if kind == "double":  # two real zeros or a pair closer than can be told
                return unverified(f"a double root (fold) near {x:.9g}", x)
        if hi - lo <= resolution * abs(hi):
            where = f"near {(lo + hi) / 2:.9g}"
            if N is None:
                return unverified(f"the phase of f {where} not resolved")
            # the lowest place a real zero may be: reported, never passed over
            return unverified(f"{N} zeros {where} not resolved", (lo + hi) / 2)
        m = lo + SPLIT * (hi - lo)
        stack += [(m, hi, None), (lo, m, None)]
    return FirstRealRoot(None, True, "", contours)


def _dip(samples, lo: float, hi: float) -> float:
    """The sample point in (lo, hi) of smallest |f| (the middle when there is none)."""
    if samples is not None:
        x, L = samples
        inside = (x > lo) & (x < hi)
        if inside.any():
            return float(x[inside][np.argmin(np.asarray(L)[inside].real)])
    return (lo + hi) / 2


def _two_zeros(logf, lo: float, hi: float, la: complex, lb: complex, aspect: float,
               x0: float) -> tuple[str | None, float | None]:
    """The two zeros inside the ellipse of [lo, hi], f of one sign at both ends:
    ("complex", None) for a conjugate pair, ("real", x) for two real zeros (x the
    smaller, refined to 4 eps on its sign change), ("double", x) for a double real zero,
    (None, None) when undecided (the caller bisects).

    A complex secant from inside the ellipse, above x0 (where |f| dips), finds one zero
    z. A non-real z is confirmed by a circle around it that holds exactly one zero; a
    real one, x1, by the sign change of the deflated ``f / (x - x1)`` over (lo, hi),
    whose root is the other real zero."""
    undecided = (None, None)
    if real_sign(la) * real_sign(lb) <= 0:
        return undecided
    c, r = (lo + hi) / 2, (hi - lo) / 2
    h = aspect * r

    def scalar(x):
        return complex(np.asarray(logf(np.array([x], dtype=complex)))[0])

    y0 = h * np.sqrt(max(1 - ((x0 - c) / r) ** 2, 0.0))  # the ellipse's height above x0
    z, _, ok = secant_log(scalar, complex(x0, 0.5 * y0), complex(x0 + 0.05 * r, 0.4 * y0))
    if not ok or ((z.real - c) / r) ** 2 + (z.imag / h) ** 2 >= 1:
        return undecided
    if abs(z.imag) > REAL_ZERO_IMAG * abs(z):
        # the circle is clear of the real axis and inside the ellipse: with one zero in
        # it, z and its conjugate are the two
        rho = abs(z.imag) / 2
        while ((abs(z.real - c) + rho) / r) ** 2 + ((abs(z.imag) + rho) / h) ** 2 > 1:
            rho /= 2
        one = count_zeros(logf, z - rho, z + rho, n=CIRCLE_POINTS, aspect=1.0,
                          n_max=COUNT_POINTS_MAX)
        return ("complex", None) if one == 1 else undecided
    x1 = z.real

    def deflated(x):
        x = np.asarray(x, dtype=complex)
        return np.asarray(logf(x), dtype=complex) - np.log(x - x1)

    lo2, hi2 = deflated(np.array([lo, hi]))
    if real_sign(lo2) * real_sign(hi2) >= 0:
        return undecided
    x2 = float(bracketed_real_roots(deflated, [lo], [hi], [lo2], [hi2])[0])
    if abs(x2 - x1) <= REAL_ZERO_IMAG * abs(x1):
        return "double", x1
    # f changes sign between the two: the smaller is alone in [lo, mid]
    mid = (x1 + x2) / 2
    lm = scalar(mid)
    if real_sign(lm) * real_sign(la) >= 0:
        return undecided
    return "real", float(bracketed_real_roots(logf, [lo], [mid], [la], [lm])[0])
