"""The scaled-exponential basis of one operator, the piece both determinants are built of.

The uniform cantilever (`determinant`: one operator over the span) and the chain of
pieces (`piecewise`: one per segment or Magnus step) write the solution in the same
basis, every factor bounded by one: the eigenvectors of an operator where they are
trusted, else its ordered Schur form split into growing, moderate and decaying invariant
blocks (`determinant` module docstring). This module holds what both use: the complex
``log det``, the eigenvector basis and the test whether it is trusted, the Schur blocks
and the solution over them, and the thresholds that choose a path. No boundary
conditions here: each determinant adds its own.
"""

from __future__ import annotations

import numpy as np

from .kernels import eig

#: the eigenvector basis is trusted unless two eigenvalues nearly coincide (relative
#: separation below SEP_MIN: a defective or nearly defective A) or, where |det V| of the
#: unit eigenvectors falls below DETV_MIN, cond V exceeds COND_MAX; else the Schur path
SEP_MIN = 1e-6
DETV_MIN = 1e-12
COND_MAX = 1e8
#: |Re lambda| (per unit nondimensional length) above which a block is referred to an end
SPLIT = 2.0
#: largest |Phi| entry for which det D is taken directly from expm(A) (or from the product
#: of a chain's factors) rather than from the scaled basis: `determinant.log_det_direct`,
#: `determinant.secant_det`, `piecewise.log_det_direct`
GROWTH_MAX = 1e10


def logdet(M: np.ndarray) -> np.ndarray:
    """log det of a stack of square matrices (..., n, n), complex: ``log|det| + i arg``."""
    sign, logabs = np.linalg.slogdet(M)
    with np.errstate(divide="ignore"):
        return np.log(sign.astype(complex)) + logabs


def eigen_basis(A: np.ndarray):
    """Eigenvalues w (..., n), eigenvectors V (..., n, n), ``log det V`` and whether the
    basis is trusted (SEP_MIN, DETV_MIN, COND_MAX) of a stack A: a complex A by
    `kernels.eig` (balanced, half of LAPACK's cost per matrix of a stack of small ones),
    a real one by LAPACK's real ``geev``, whose conjugate pairs are exact (a real
    determinant's phase stays 0 or pi)."""
    w, V = eig(A) if np.iscomplexobj(A) else np.linalg.eig(A)
    logdet_v = logdet(V)
    n = w.shape[-1]
    gaps = np.abs(w[..., :, None] - w[..., None, :]) + np.where(np.eye(n, dtype=bool),
                                                                   np.inf, 0.0)
    sep = np.min(gaps, axis=(-2, -1)) / (1 + np.max(np.abs(w), axis=-1))
    trusted = (sep > SEP_MIN) & np.isfinite(logdet_v)
    # a small |det V| may only be badly scaled eigenvectors: then ask the condition number
    doubt = trusted & ~(logdet_v.real > np.log(DETV_MIN))
    if np.any(doubt):
        cond = np.ones(np.shape(doubt))
        cond[doubt] = np.linalg.cond(V[doubt]) if V.ndim > 2 else np.linalg.cond(V)
        trusted = trusted & (cond < COND_MAX)
    return w, V, logdet_v, trusted


def schur_blocks(A: np.ndarray):
    """Block-diagonal form ``A = W blockdiag(TG, TS, TD) W^-1`` with groups growing,
    moderate and decaying (Re lambda > SPLIT, |Re| <= SPLIT, < -SPLIT)."""
    from scipy.linalg import schur, solve_sylvester

    n = A.shape[0]
    T, Z, n1 = schur(A.astype(complex), output="complex", sort=lambda x: x.real > SPLIT)
    if n1 < n:
        _, Z2, _ = schur(T[n1:, n1:], output="complex", sort=lambda x: x.real >= -SPLIT)
        Zb = np.eye(n, dtype=complex)
        Zb[n1:, n1:] = Z2
        Z = Z @ Zb
        T = Z.conj().T @ A @ Z
    ev = np.diag(T).real
    n2 = n1 + int(np.sum(ev[n1:] >= -SPLIT))
    T = np.triu(T)
    W = Z.copy()
    # decouple block 1 from blocks 2+3, then block 2 from block 3 (Sylvester equations)
    for lo, hi in ((slice(0, n1), slice(n1, n)), (slice(n1, n2), slice(n2, n))):
        if lo.start == lo.stop or hi.start == hi.stop:
            continue
        X = solve_sylvester(T[lo, lo], -T[hi, hi], -T[lo, hi])
        W[:, hi] = W[:, hi] + W[:, lo] @ X
        T[lo, hi] = 0.0
    return W, T, n1, n2


def blocks_solution(W, T, blocks, c: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """``Y(eta) = sum_k W_k expm(T_k (eta - eta_k)) c_k`` over the blocks (start, stop,
    eta_k) of T."""
    from scipy.linalg import expm

    n = W.shape[0]
    Y = np.empty((n, len(eta)), dtype=complex)
    for j, x in enumerate(np.asarray(eta, dtype=float)):
        y = np.zeros(n, dtype=complex)
        for a, b, end in blocks:
            if b > a:
                y += W[:, a:b] @ (expm(T[a:b, a:b] * (x - end)) @ c[a:b])
        Y[:, j] = y
    return Y


def block_solution(W, T, n1: int, n2: int, c: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """`blocks_solution` over the growing (eta_k = 1), moderate and decaying (eta_k =
    0) Schur blocks of `schur_blocks` (n1, n2: their bounds): every factor <= 1."""
    return blocks_solution(W, T, ((0, n1, 1), (n1, n2, 0), (n2, W.shape[0], 0)), c, eta)
