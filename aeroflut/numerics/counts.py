"""Zero counts by the argument principle for functions known by their logarithm ``L(p) =
log f(p)`` (docs/theory.md sections 6.1-6.4, docs/numerics.md "Root finders"): the
winding of f along an ellipse from the phase of L, its contour refined
until no step of the phase (or of log |f|) reaches pi/4; for an f real on the real axis
from the upper half (`count_zeros_real`), for one also even from a quarter, and with
known zeros divided out (`count_zeros_deflated`, `count_zeros_even_deflated`)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def real_sign(logf_values: np.ndarray) -> np.ndarray:
    """The sign of a real f from its log values: +1, -1, or 0 at an exact zero
    (``log f = -inf``). Exact whatever the magnitude: nothing under- or overflows."""
    L = np.asarray(logf_values)
    return np.where(np.isneginf(L.real), 0.0, np.sign(np.cos(L.imag)))


def count_zeros(
    logf: Callable[[np.ndarray], np.ndarray],
    a: float,
    b: float,
    *,
    n: int = 48,
    n_max: int = 4096,
    aspect: float = 0.5,
) -> int | None:
    """Zeros of an analytic f (known by its log) inside the ellipse around [a, b].

    The argument principle: the winding of f along the ellipse ``c + r cos t +
    i (aspect r) sin t`` is counted from the phase of ``log f``; the contour is refined
    locally (midpoints inserted) until no phase step exceeds pi/4, so no turn is missed.
    For a self-adjoint problem all zeros are real: this is the number in (a, b).
    None when the phase cannot be resolved with ``n_max`` points (e.g. a huge analytic
    factor exp(lambda l) winding fast): the count is then unknown, not zero.
    """
    c, r = np.array([(a + b) / 2], dtype=complex), np.array([(b - a) / 2], dtype=complex)
    t = np.linspace(0, 2 * np.pi, n + 1)
    L = logf(_ellipse(c, r, aspect, t[:-1]))
    turn = _phase_changes(logf, c, r, aspect, t, np.append(L, L[0])[None], n_max, None)[0]
    return None if turn is None else int(round(turn / (2 * np.pi)))


def _ellipse(c, r, aspect: float, t):
    """The points ``c + r cos t + i (aspect r) sin t`` of an ellipse (units of c, r)."""
    return c + r * np.cos(t) + 1j * aspect * r * np.sin(t)


def count_zeros_real(
    logf: Callable[[np.ndarray], np.ndarray],
    a: float,
    b: float,
    *,
    la: complex | None = None,
    lb: complex | None = None,
    n: int = 16,
    n_max: int = 4096,
    aspect: float = 0.5,
    log_step: float = np.pi / 4,
) -> int | None:
    """`count_zeros` for an f real on the real axis (``f(conj z) = conj f(z)``, e.g. a
    real determinant, not necessarily self-adjoint), from the upper half of the ellipse.

    The lower half is the mirror image with the opposite phase, so the winding is twice
    the phase change from b to a over the upper half: ``N = (arg f(a) - arg f(b)) / pi``
    along it, half the evaluations of the closed contour. Besides the phase, the contour
    is refined where ``log |f|`` changes by more than ``log_step`` between two points: a
    step of ``log f`` (analytic) that is small in both parts cannot hide a turn of 2 pi
    of an exponential factor. ``la``, ``lb``: known log values at a and b. None when
    the phase is not resolved with ``n_max`` points, or when the parity of the count
    disagrees with the signs of f(a), f(b) (real zeros in (a, b) are odd in number if
    and only if f changes sign; non-real ones come in conjugate pairs).
    """
    if la is None or lb is None:
        lb, la = np.asarray(logf(np.array([b, a], dtype=complex)), dtype=complex)
    return count_zeros_real_many(logf, [a], [b], [la], [lb], n=n, n_max=n_max,
                                 aspect=aspect, log_step=log_step)[0]


def count_zeros_real_many(
    logf: Callable[[np.ndarray], np.ndarray],
    a,
    b,
    la,
    lb,
    *,
    n: int = 16,
    n_max: int = 4096,
    aspect: float = 0.5,
    log_step: float = np.pi / 4,
) -> list[int | None]:
    """`count_zeros_real` on the intervals (a[i], b[i]) at once, ``la``, ``lb`` the log
    values at their ends: each contour is counted and refined exactly as alone, but the
    first points of all of them are one batched ``logf`` call, and each round of
    refinement one more (on the contours not yet resolved)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    la, lb = np.asarray(la, dtype=complex), np.asarray(lb, dtype=complex)
    if a.size == 0:
        return []
    c, r = (a + b) / 2, (b - a) / 2
    t = np.linspace(0, np.pi, n // 2 + 1)  # the upper halves of the ellipses
    inner = np.asarray(logf(_ellipse(c[:, None], r[:, None], aspect, t[1:-1]).ravel()),
                       dtype=complex).reshape(a.size, t.size - 2)
    ok = np.isfinite(la) & np.isfinite(lb)  # a zero at an end: on the contour
    L = np.column_stack([lb, inner, la])[ok]
    turns = iter(_phase_changes(logf, c[ok], r[ok], aspect, t, L, n_max, log_step))
    parity = real_sign(la) * real_sign(lb) < 0  # an odd number of real zeros
    return [_half_turns(next(turns) if ok[i] else None, bool(parity[i]))
            for i in range(a.size)]


def _half_turns(turn: float | None, sign_change: bool) -> int | None:
    """The half turns of an f real at both ends of a path from its phase change ``turn``
    along it: an integer, odd if and only if f changes sign between the ends (its real
    zeros there are odd in number, non-real ones come in conjugate pairs); None where
    the phase is not resolved, or is not within a quarter of such a count."""
    if turn is None:
        return None
    count = int(round(turn / np.pi))
    ok = count % 2 == sign_change and abs(turn / np.pi - count) < 0.25
    return count if ok else None


def count_zeros_deflated(
    logf: Callable[[np.ndarray], np.ndarray],
    zeros,
    a: float,
    b: float,
    la: complex,
    lb: complex,
    *,
    n: int = 8,
    aspect: float = 0.25,
) -> int | None:
    """The zeros of an f real on the real axis inside the ellipse around (a, b) less the
    real points ``zeros`` inside it: the winding of the deflated ``f(z) / prod_i (z -
    zeros_i)`` (`count_zeros_real`; points outside the ellipse add none), ``la``, ``lb``
    the log values of f at a and b. A zero of f left out counts +1, a point taken twice
    -1; None where the count is not resolved.

    Where the points are f's zeros to a few digits, the deflated function has no zero
    near the real axis, and its phase turns slowly along one contour over all of them
    (a flat ellipse, aspect 0.25): on the Goland wings 12-14 evaluations over six natural
    frequencies and 21-23 over ten (n = 8 first points), where the determinant's own
    count, in pieces between its roots, took 35-39 over six."""
    deflated, factors = _deflated(logf, zeros, even=False)
    shift = factors(np.array([a, b]))
    return count_zeros_real_many(deflated, [a], [b], [la - shift[0]], [lb - shift[1]], n=n,
                                 aspect=aspect)[0]


def count_zeros_even_deflated(
    logf: Callable[[np.ndarray], np.ndarray],
    zeros,
    b: float,
    *,
    steps: int = 3,
    aspect: float = 0.25,
    n_max: int = 4096,
) -> int | None:
    """`count_zeros_deflated` for an f that is also even (``f(-z) = f(z)``, so real on the
    imaginary axis too), around (-b, b), the real points ``zeros`` divided out with their
    mirror images: the winding of ``f(z) / prod_i (z^2 - zeros_i^2)`` around the ellipse
    ``b cos t + i (aspect b) sin t``, four times the phase change along its quarter from
    b to ``i aspect b`` (t from 0 to pi/2, ``steps`` first intervals: the other three
    quarters are its mirror images). Both ends of the quarter are f's own evaluations.
    The zeros of f inside less twice the points inside: even (a zero left out counts +2,
    a point taken twice -2, a double zero at 0 +2); None where it is not resolved. On the
    natural frequencies of the Goland wings (nine points, b above the sixth) 4-5
    evaluations, where the half ellipse of `count_zeros_deflated` over (0, b) takes 15."""
    deflated, _ = _deflated(logf, zeros, even=True)
    t = np.linspace(0.0, np.pi / 2, steps + 1)
    c, r = np.array([0.0]), np.array([float(b)])
    L = deflated(_ellipse(c[0], r[0], aspect, t))
    if not np.all(np.isfinite(L.real)):  # a zero at an end: on the contour
        return None
    turn = _phase_changes(deflated, c, r, aspect, t, L[None], n_max, np.pi / 4)[0]
    count = _half_turns(turn, bool(real_sign(L[0]) * real_sign(L[-1]) < 0))
    return None if count is None else 2 * count


def deflation_log(z, zeros, *, even: bool = False) -> np.ndarray:
    """``log prod_i (z - zeros_i)`` at the points z (``even``: ``log prod_i (z^2 -
    zeros_i^2)``, the mirror images too): what a deflated count divides out of log f."""
    z = np.asarray(z, dtype=complex)[..., None]
    zeros = np.asarray(zeros, dtype=float)
    return np.sum(np.log(z * z - zeros * zeros if even else z - zeros), axis=-1)


def _deflated(logf, zeros, *, even: bool):
    """(deflated, factors): the log of ``f(z) / prod_i (z - zeros_i)`` (``even``:
    ``prod_i (z^2 - zeros_i^2)``, the mirror images too) and the log of the product
    alone, at points z."""
    def factors(z):
        return deflation_log(z, zeros, even=even)

    def deflated(z):
        return np.asarray(logf(z), dtype=complex) - factors(z)

    return deflated, factors


def _phase_changes(logf, c: np.ndarray, r: np.ndarray, aspect: float, t: np.ndarray,
                   L: np.ndarray, n_max: int, log_step: float | None) -> list[float | None]:
    """The total change of arg f along each path ``_ellipse(c[k], r[k], aspect, t)``
    through the samples t (log values ``L[k]``), refining between two samples until no
    phase step reaches pi/4 (and, with ``log_step``, no step of log |f| exceeds it);
    None for a path beyond ``n_max`` points. Each path is refined as if alone, the new
    points of every path of a round in one ``logf`` call."""
    n = len(L)
    if n == 0:
        return []
    c, r = np.asarray(c, dtype=complex), np.asarray(r, dtype=complex)
    owner = np.repeat(np.arange(n), t.size)  # the path of each sample
    t = np.tile(np.asarray(t, dtype=float), n)
    L = np.asarray(L, dtype=complex).ravel()
    out: list[float | None] = [None] * n
    active = np.ones(n, bool)
    while True:
        step = L[1:] - L[:-1]
        d = (step.imag + np.pi) % (2 * np.pi) - np.pi  # the phase step, in [-pi, pi)
        coarse = np.abs(d) >= np.pi / 4
        if log_step is not None:
            with np.errstate(invalid="ignore"):  # inf - inf at a zero on the path
                coarse |= ~(np.abs(step.real) <= log_step)
        within = owner[1:] == owner[:-1]  # a step between two samples of one path
        d[~within] = 0.0
        coarse &= within
        unresolved = np.zeros(n, bool)
        unresolved[owner[1:][coarse]] = True
        done = np.flatnonzero(active & ~unresolved)
        if done.size:
            turn = np.bincount(owner[1:], weights=d, minlength=n)
            for k in done:
                out[k] = float(turn[k])
        # a path still coarse at n_max points is not resolved: None
        active &= unresolved & (np.bincount(owner, minlength=n) < n_max)
        big = np.flatnonzero(coarse & active[owner[1:]])
        if big.size == 0:
            return out
        k, tm = owner[big], (t[big] + t[big + 1]) / 2
        Lm = np.asarray(logf(_ellipse(c[k], r[k], aspect, tm)), dtype=complex)
        # the midpoints go after the samples `big` (np.insert, once for three arrays)
        new = big + 1 + np.arange(big.size)
        old = np.arange(t.size) + np.cumsum(np.bincount(big + 1, minlength=t.size))
        t, L, owner = (_merged(x, old, v, new) for x, v in ((t, tm), (L, Lm), (owner, k)))


def _merged(x: np.ndarray, old: np.ndarray, v: np.ndarray, new: np.ndarray) -> np.ndarray:
    """x at the positions ``old`` and v at ``new`` of one array."""
    y = np.empty(x.size + v.size, dtype=x.dtype)
    y[old], y[new] = x, v
    return y
