"""Compiled kernels (numba): expm and det of small stacks, eigen-decompositions.

The hot loops of the solvers, one module per kernel family:

    jit      how every kernel is compiled (numba's disk cache, or plain Python)
    dense    products, Gaussian elimination, log det of a block, Higham's Pade-13 expm
             and its balanced form (`expm_balanced`: the factors of a chain)
    pair     Chang's split of a stiff pair and the pair's modes (`numerics.stiff`)
    direct   `log_det_expm`: the direct determinant of a stack of uniform operators
    chain    `log_det_chain`, `chain_transfer`: chains of pieces (`numerics.piecewise`);
             `chain_polynomial`, `log_det_poly`: their exponents as polynomials in p
    secant   `secant_expm`: the batched secant of `determinant.secant_det` on them
    eigen    `eig`: Hessenberg + shifted QR of stacks of small complex matrices

This package is their entry point: `determinant`, `piecewise`, `stiff` and the modal
solvers import the kernels from here, and `warm_up` compiles every one of them.

numba is a dependency, and the NumPy/SciPy twins stay on purpose: where numba cannot be
imported (`jit.njit` is None) `log_det_expm`, `log_det_chain`, `chain_transfer` and
`secant_expm` are None here, and `determinant` and `piecewise` use scipy's ``expm`` and
the Python secant (the same values, tested with the kernels switched off); `eig` is
numpy's.

numba caches each compiled kernel on disk beside its own module (`jit`) and invalidates
that cache when the module's file changes, but not when a kernel it calls in another
module does (a numba limitation): after editing `dense`, say, delete the ``*.nbi`` and
``*.nbc`` files under ``aeroflut/numerics/kernels/__pycache__`` (or ``NUMBA_CACHE_DIR``).
"""

from __future__ import annotations

import numpy as np

from . import chain, direct, eigen, secant
from .chain import CONSTANT, MAGNUS, POINT
from .direct import NO_PAIR
from .jit import njit
from .pair import stack_rates, stack_split

__all__ = ["CONSTANT", "MAGNUS", "NO_PAIR", "POINT", "WARM_UP_PAIR", "chain_polynomial",
           "chain_transfer", "eig", "log_det_chain", "log_det_expm", "log_det_poly",
           "poly_args", "secant_expm", "stack_rates", "stack_split", "warm_up"]

#: a pair (0, 2) of a 4x4 operator and the split's constants, of the types
#: `stiff.kernel_args` gives (numba compiles per type: only the types must match)
WARM_UP_PAIR = (0, 2, 50.0, 60, 1e-14)

if njit is not None:
    log_det_expm = direct.log_det_expm
    log_det_chain = chain.log_det_chain
    chain_transfer = chain.chain_transfer
    chain_polynomial = chain.chain_polynomial
    log_det_poly = chain.log_det_poly
    poly_args = chain.poly_args
    secant_expm = secant.secant_expm
    eig = eigen.eig
else:  # pragma: no cover - numba is a dependency; the callers take the NumPy/SciPy twins
    log_det_expm = None
    log_det_chain = None
    chain_transfer = None
    chain_polynomial = None
    log_det_poly = None
    poly_args = None
    secant_expm = None
    eig = np.linalg.eig


def warm_up() -> None:
    """Compile (or load from numba's cache) every kernel in the signatures the solvers
    use, so that the first analysis does not wait for it (`make install` calls this;
    tests/unit/test_kernels.py checks that the solvers then compile nothing more)."""
    if njit is None:  # pragma: no cover - nothing to compile without numba
        return
    A = np.eye(4)[None] * 0.1
    i, j, _, maxiter, rtol = WARM_UP_PAIR
    for dtype in (float, complex):
        log_det_expm(A.astype(dtype), 2, WARM_UP_PAIR)
        stack_split(A.astype(dtype), i, j, maxiter, rtol)
        stack_rates(A.astype(dtype), i, j)
    eig(A.astype(complex))
    piece = (np.array([CONSTANT, MAGNUS]), np.eye(4)[:, 2:], np.arange(2, 4))
    for dtype in (float, complex):
        log_det_chain(np.stack([A] * 4, axis=1).astype(dtype), *piece)
        chain_transfer(np.stack([A] * 4, axis=1).astype(dtype), piece[0])
        C, degree = chain_polynomial(A[0][None].repeat(4, 0).astype(dtype),
                                     np.stack([A] * 4, axis=1)[:1].astype(dtype), piece[0])
        for p in (np.ones(1), np.ones(1, dtype=complex)):
            log_det_poly(C[0], degree, p, *piece[1:])
    p = np.array([1.0 + 0j])
    for squared in (False, True):
        for kw in ({}, {"chain": piece}):
            A0 = A[0] if not kw else np.stack([A[0]] * 4)
            A1 = A if not kw else np.stack([A] * 4, axis=1)
            secant_expm(A0, A1, np.zeros(1, dtype=np.int64), p, 1.1 * p, 2, 1e-8, 3,
                        1e10, squared, stiff=WARM_UP_PAIR, **kw)
