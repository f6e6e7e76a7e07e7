"""The batched secant of the direct determinant, compiled: one call per batch of roots.

`secant_expm` runs `roots.secant_log_batch` (the secant of `determinant.secant_det`) on
``log det D(A0 + p A1)`` of the direct kernels, of a uniform cantilever
(`direct.direct_logdet`, a stiff pair split off) or of a chain of pieces
(`chain.chain_logdet`), with the same iterates as the Python secant on
`determinant.log_det_direct` and no Python per iteration. A root whose evaluation grows
beyond ``growth_max`` is handed back to the caller (status 2) for the scaled basis.
"""

from __future__ import annotations

import numpy as np

from .chain import chain_args, chain_logdet, poly_logdet
from .dense import PADE13, THETA13
from .direct import NO_PAIR, direct_logdet
from .jit import compiled


@compiled()
def _secant_expm(A0, A1, index, p0, p1, nd, kinds, root, tip, B, theta, rtol, maxiter,
                 growth_max, squared, chain, i, j, stiff_min, split_iter, split_rtol, C,
                 degree):
    """`roots.secant_log_batch` on the direct ``log det D(A0 + p A1[index[q]])`` for each
    root q, from p0[q], p1[q], to its tolerance rtol[q], with the same iterates: of the
    uniform cantilever
    (``Phi_ff`` of the one matrix A0[0] + p A1[., 0]) or, with ``chain``, of the chain of
    node matrices (M, n, n) of `chain_logdet`. ``squared``: the operator is real and its
    parameter is ``Re(x^2)`` of the iterate x (natural frequencies omega: real
    arithmetic). Status per root: 1 converged, 0 not, 2 an evaluation where Phi grew
    beyond growth_max (the caller redoes that root on the scaled basis); and the number
    of evaluations. A stiff pair (i, j) of the uniform cantilever is split off as in
    `direct_logdet`. With ``squared`` and a chain, C (K, m, DEGREE + 1, n, n) may hold
    the polynomial exponents of each A1 (`chain.chain_polynomial`, real; an empty stack
    otherwise): the chain is then evaluated on them (`chain.poly_logdet`)."""
    m, M, n = p0.shape[0], A0.shape[0], A0.shape[1]
    out = np.empty(m, dtype=np.complex128)
    status = np.zeros(m, dtype=np.int8)
    W = np.empty((12, n, n), dtype=np.complex128)
    Wr = np.empty((12, n, n))
    X = np.empty((M, n, n), dtype=np.complex128)
    Xr = np.empty((M, n, n))
    n_eval = 0

    def logdet(P, a1, c):
        if squared:
            if chain and C.shape[0] > 0:
                return poly_logdet(C[c], degree, (P * P).real, root, tip, B, theta, Wr)
            Xr[:, :, :] = (A0 + (P * P).real * a1).real
            if chain:
                return chain_logdet(Xr, kinds, root, tip, B, theta, Wr)
            return direct_logdet(Xr[0], nd, B, theta, Wr, i, j, stiff_min, split_iter,
                                 split_rtol)
        X[:, :, :] = A0 + P * a1
        if chain:
            return chain_logdet(X, kinds, root, tip, B, theta, W)
        return direct_logdet(X[0], nd, B, theta, W, i, j, stiff_min, split_iter, split_rtol)

    for q in range(m):
        c = index[q]
        a1 = A1[c]
        P0, P1 = p0[q], p1[q]
        L0, b0 = logdet(P0, a1, c)
        L1, b1 = logdet(P1, a1, c)
        n_eval += 2
        if not (b0 < growth_max and b1 < growth_max):
            out[q], status[q] = P1, 2
            continue
        res, st = P1, 0
        for _ in range(maxiter):
            d = L0 - L1
            r = np.exp(min(d.real, 700.0) + 1j * np.angle(np.exp(1j * d.imag)))
            P2 = P1 - (P1 - P0) / (1 - r)
            if not (np.isfinite(P2.real) and np.isfinite(P2.imag)):
                res = P1
                break
            res = P2
            if abs(P2 - P1) <= rtol[q] * abs(P2):
                st = 1
                break
            P0, L0, P1 = P1, L1, P2
            L1, b1 = logdet(P1, a1, c)
            n_eval += 1
            if not b1 < growth_max:
                st = 2
                break
            if L1.real == -np.inf:  # landed exactly on the root
                st = 1
                break
        out[q], status[q] = res, st
    return out, status, n_eval


def secant_expm(A0, A1, index, p0, p1, n_disp: int, rtol, maxiter: int,
                growth_max: float, squared: bool = False, chain=None,
                stiff: tuple = NO_PAIR, polynomial=None):
    """Compiled `roots.secant_log_batch` on the direct determinant of ``A0 + p
    A1[index]``: (roots, status, evaluations), see `_secant_expm`; ``rtol``: one relative
    tolerance, or one per root. ``chain``: None for
    the uniform cantilever (A0 (n, n), A1 (K, n, n)), or (kinds, root, tip) of a chain
    of node matrices (A0 (M, n, n), A1 (K, M, n, n)); ``stiff``: as `log_det_expm`;
    ``polynomial``: with ``squared`` and a chain, (C, degree) of
    `chain.chain_polynomial` for the K stacks A1 (real), evaluated instead of the node
    matrices."""
    dtype = float if squared else np.complex128
    if chain is None:
        A0, A1 = A0[None], A1[:, None]
        args = (np.zeros(1, dtype=np.int64), np.zeros((A0.shape[1], 0)),
                np.zeros(0, dtype=np.int64))
    else:
        args = chain_args(*chain)
    # writable C arrays: a read-only one (the cached operators) is another numba type
    A0 = np.require(A0, dtype=dtype, requirements="CW")
    A1 = np.require(A1, dtype=dtype, requirements="CW")
    index = np.ascontiguousarray(index, dtype=np.int64)
    p0 = np.ascontiguousarray(p0, dtype=np.complex128)
    p1 = np.ascontiguousarray(p1, dtype=np.complex128)
    rtol = np.ascontiguousarray(np.broadcast_to(np.asarray(rtol, dtype=float), p0.shape))
    n = A0.shape[-1]
    if polynomial is None:
        C, degree = np.zeros((0, 1, 1, n, n)), np.zeros(1, dtype=np.int64)
    else:
        C = np.require(polynomial[0], dtype=float, requirements="CW")
        degree = np.require(polynomial[1], dtype=np.int64, requirements="CW")
    return _secant_expm(A0, A1, index, p0, p1, n_disp, *args, PADE13, THETA13, rtol,
                        maxiter, growth_max, squared, chain is not None, *stiff, C, degree)
