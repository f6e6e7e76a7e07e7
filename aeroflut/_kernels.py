"""Compiled kernel of the continuation determinant (numba): expm and det of small stacks.

`log_det_expm(A, n_disp)` returns, for every matrix of a stack (m, n, n) of complex
operators, ``log det Phi_ff`` with ``Phi = expm(A)`` (Higham's scaling and squaring with
the degree-13 Pade approximant, one scaling per matrix) and the largest ``|Phi|`` entry,
so that the caller can fall back to the scaled basis where Phi grows. It is the hot loop
of the flutter tracking: LAPACK calls cost ~20 us each on 6x6 matrices, this ~3 us.
Without numba, `aeroflut.determinant` uses scipy's expm instead (same values).
"""

from __future__ import annotations

import numpy as np

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is a dependency; keep the library usable
    njit = None

# Pade(13) coefficients (Higham, SIAM J. Matrix Anal. Appl. 26, 2005)
_B = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
               1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
               33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0])
_THETA13 = 5.371920351148152


def _matmul(a, b, out):
    n = a.shape[0]
    for i in range(n):
        for j in range(n):
            s = 0j
            for k in range(n):
                s += a[i, k] * b[k, j]
            out[i, j] = s


def _eliminate(M, R):
    """Gaussian elimination with partial pivoting, in place on M and on the right-hand
    sides R (which may have no columns); returns the log of the row-swap sign."""
    n = M.shape[0]
    sign = 0j
    for c in range(n):
        piv = c
        best = abs(M[c, c])
        for r in range(c + 1, n):
            if abs(M[r, c]) > best:
                best, piv = abs(M[r, c]), r
        if piv != c:
            for j in range(n):
                M[c, j], M[piv, j] = M[piv, j], M[c, j]
            for j in range(R.shape[1]):
                R[c, j], R[piv, j] = R[piv, j], R[c, j]
            sign += 1j * np.pi
        d = M[c, c]
        if d == 0:
            continue
        for r in range(c + 1, n):
            f = M[r, c] / d
            if f != 0:
                for j in range(c, n):
                    M[r, j] -= f * M[c, j]
                for j in range(R.shape[1]):
                    R[r, j] -= f * R[c, j]
    return sign


def _solve_inplace(M, R):
    """M X = R; X overwrites R (M is destroyed)."""
    _eliminate(M, R)
    n = M.shape[0]
    for c in range(n - 1, -1, -1):
        for j in range(R.shape[1]):
            s = R[c, j]
            for k in range(c + 1, n):
                s -= M[c, k] * R[k, j]
            R[c, j] = s / M[c, c]


def _logdet_block(P, nd):
    """log det of the trailing (n - nd) block of P (LU with partial pivoting)."""
    M = P[nd:, nd:].copy()
    logd = _eliminate(M, np.empty((M.shape[0], 0), dtype=M.dtype))
    for c in range(M.shape[0]):
        if M[c, c] == 0:
            return complex(-np.inf, 0.0)
        logd += np.log(M[c, c])
    return logd


def _log_det_expm(A, nd, B, theta):
    m, n = A.shape[0], A.shape[1]
    out = np.empty(m, dtype=np.complex128)
    big = np.empty(m)
    A2 = np.empty((n, n), dtype=np.complex128)
    A4 = np.empty_like(A2)
    A6 = np.empty_like(A2)
    T = np.empty_like(A2)
    U = np.empty_like(A2)
    V = np.empty_like(A2)
    for q in range(m):
        norm = 0.0
        for j in range(n):
            s = 0.0
            for i in range(n):
                s += abs(A[q, i, j])
            norm = max(norm, s)
        sq = 0
        if norm > theta:
            sq = int(np.ceil(np.log2(norm / theta)))
        X = A[q] / 2.0**sq
        _matmul(X, X, A2)
        _matmul(A2, A2, A4)
        _matmul(A4, A2, A6)
        for i in range(n):
            for j in range(n):
                T[i, j] = B[13] * A6[i, j] + B[11] * A4[i, j] + B[9] * A2[i, j]
        _matmul(A6, T, U)
        for i in range(n):
            for j in range(n):
                U[i, j] += B[7] * A6[i, j] + B[5] * A4[i, j] + B[3] * A2[i, j]
            U[i, i] += B[1]
        _matmul(X, U, T)  # T = U of the approximant
        for i in range(n):
            for j in range(n):
                U[i, j] = B[12] * A6[i, j] + B[10] * A4[i, j] + B[8] * A2[i, j]
        _matmul(A6, U, V)
        for i in range(n):
            for j in range(n):
                V[i, j] += B[6] * A6[i, j] + B[4] * A4[i, j] + B[2] * A2[i, j]
            V[i, i] += B[0]
        Mm = V - T
        R = V + T
        _solve_inplace(Mm, R)
        for _ in range(sq):
            _matmul(R, R, U)
            R[:, :] = U
        mx = 0.0
        for i in range(n):
            for j in range(n):
                v = abs(R[i, j])
                if not v <= mx:  # also takes nan/inf, so an overflow is never "small"
                    mx = v
        big[q] = mx
        out[q] = _logdet_block(R, nd) if np.isfinite(mx) else complex(np.nan, 0.0)
    return out, big


if njit is not None:
    _matmul = njit(cache=True)(_matmul)
    _eliminate = njit(cache=True)(_eliminate)
    _solve_inplace = njit(cache=True)(_solve_inplace)
    _logdet_block = njit(cache=True)(_logdet_block)
    _log_det_expm_jit = njit(cache=True)(_log_det_expm)

    def log_det_expm(A: np.ndarray, n_disp: int) -> tuple[np.ndarray, np.ndarray]:
        """(log det Phi_ff, max |Phi|) for a stack of complex operators (..., n, n)."""
        A = np.ascontiguousarray(A, dtype=np.complex128)
        shape = A.shape[:-2]
        flat = A.reshape(-1, A.shape[-2], A.shape[-1])
        L, big = _log_det_expm_jit(flat, n_disp, _B, _THETA13)
        return L.reshape(shape), big.reshape(shape)
else:  # pragma: no cover
    log_det_expm = None
