"""Root finders for functions known by their logarithm ``L(p) = log f(p)`` (MODEL.md 5-6).

The cantilever determinant spans hundreds of decades, so solvers never form f: a secant
step needs only the ratio ``f(p0)/f(p1) = exp(L0 - L1)``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq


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


def real_value(logf_values: np.ndarray, reference: float) -> np.ndarray:
    """``Re f / exp(reference)`` from log values: a real function with f's sign."""
    d = np.asarray(logf_values) - reference
    # clip the magnitude only: the sign (and a root's location) is unchanged
    return np.real(np.exp(np.minimum(d.real, 700.0) + 1j * d.imag))


def bracketed_real_root(
    logf: Callable[[float], complex], a: float, b: float, *, xtol: float = 0.0
) -> float:
    """Root of a real f (known by its log) in a bracket [a, b] with a sign change (Brent)."""
    la, lb = logf(a), logf(b)
    ref = max(la.real, lb.real)
    g = lambda x: float(real_value(logf(x), ref))  # noqa: E731
    ga, gb = float(real_value(la, ref)), float(real_value(lb, ref))
    if ga == 0:
        return a
    if gb == 0:
        return b
    if ga * gb > 0:
        raise ValueError(f"no sign change in [{a}, {b}]: f(a)={ga:g}, f(b)={gb:g}")
    tol = xtol if xtol > 0 else 4 * np.finfo(float).eps * max(abs(a), abs(b))
    return brentq(g, a, b, xtol=tol, rtol=4 * np.finfo(float).eps, maxiter=200)
