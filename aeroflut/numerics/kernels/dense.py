"""Dense building blocks of the kernels: products, Gaussian elimination and the log det
of a block, the largest entry, and ``expm`` of one small matrix.

`expm` is Higham's scaling and squaring with the degree-13 Pade approximant (Higham,
SIAM J. Matrix Anal. Appl. 26, 2005), one scaling per matrix; `expm_logdet` gives
``log det Phi_ff`` of ``Phi = expm(A)`` and the largest ``|Phi|`` entry, so that a
caller can fall back to the scaled basis where Phi grows. Real stacks stay real (a
quarter of the flops of complex ones). Each function acts on one matrix; the stacked
entry points are in the other kernel modules.
"""

from __future__ import annotations

import numpy as np

from .jit import compiled

#: the coefficients of the degree-13 Pade approximant of `expm` (Higham 2005)
PADE13 = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                   1187353796428800.0, 129060195264000.0, 10559470521600.0, 670442572800.0,
                   33522128640.0, 1323241920.0, 40840800.0, 960960.0, 16380.0, 182.0, 1.0])
#: the 1-norm up to which the Pade(13) approximant needs no scaling (Higham 2005) [-]
THETA13 = 5.371920351148152
#: `expm_balanced`: the 1-norms up to which the Pade approximants of degree 3, 5, 7 and 9
#: are accurate to the unit roundoff (Higham 2005, table 2.3) [-]
THETA_LOW = np.array([1.495585217958292e-2, 2.539398330063230e-1, 9.504178996162932e-1,
                      2.097847961257068])
#: `expm_balanced`: the coefficients of those approximants (Higham 2005), one row each,
#: zero-padded
PADE_LOW = np.array([
    [120.0, 60.0, 12.0, 1.0, 0, 0, 0, 0, 0, 0],
    [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0, 0, 0, 0, 0],
    [17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0, 0, 0],
    [17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
     110880.0, 3960.0, 90.0, 1.0]])
#: `balance`: sweeps at most (EISPACK's balanc converges in two or three here)
BALANCE_SWEEPS = 8


@compiled()
def matmul(a, b, out):
    """out = a b of a square matrix a (n, n) and b (n, m) (out none of them).

    Row by row, each row of b scaled into the row of out (i-k-j): the inner loop has no
    dependency between its iterations (vectorised, not bound by the latency of one sum),
    and every entry is still summed over k in ascending order, ``((a_i0 b_0j + a_i1 b_1j)
    + a_i2 b_2j) + ...``, so the products have the bits of the dot-product loop."""
    n, m = a.shape[0], b.shape[1]
    for i in range(n):
        a0 = a[i, 0]
        for j in range(m):
            out[i, j] = a0 * b[0, j]  # of a's type: real stacks stay real (4x fewer flops)
        for k in range(1, n):
            aik = a[i, k]
            for j in range(m):
                out[i, j] += aik * b[k, j]


@compiled()
def eliminate(M, R):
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


@compiled()
def solve_inplace(M, R):
    """M X = R; X overwrites R (M is destroyed)."""
    eliminate(M, R)
    n = M.shape[0]
    for c in range(n - 1, -1, -1):  # R[c] -= M[c, k] R[k] over k ascending (`matmul`)
        for k in range(c + 1, n):
            mck = M[c, k]
            for j in range(R.shape[1]):
                R[c, j] -= mck * R[k, j]
        d = M[c, c]
        for j in range(R.shape[1]):
            R[c, j] = R[c, j] / d


@compiled()
def logdet_block(P, nd):
    """log det of the trailing (n - nd) block of P (LU with partial pivoting)."""
    M = P[nd:, nd:].copy()
    logd = eliminate(M, np.empty((M.shape[0], 0), dtype=M.dtype))
    for c in range(M.shape[0]):
        if M[c, c] == 0:
            return complex(-np.inf, 0.0)
        logd += np.log(complex(M[c, c]))
    return logd


@compiled()
def norm1(A):
    """The 1-norm of A (n, n), its largest column sum of moduli (summed down each column)."""
    n = A.shape[0]
    norm = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(A[i, j])
        norm = max(norm, s)
    return norm


@compiled()
def expm(A, B, theta, W):
    """expm(A) of one matrix A (n, n) (a new array): Higham's scaling and squaring with the
    degree-13 Pade approximant; W: the workspace (6, n, n) of A's type."""
    n = A.shape[0]
    A2, A4, A6, T, U, V = W[0], W[1], W[2], W[3], W[4], W[5]
    norm = norm1(A)
    sq = 0
    X = A  # unscaled: A / 2^0 has A's bits
    if norm > theta:
        sq = int(np.ceil(np.log2(norm / theta)))
        X = A / 2.0**sq
    matmul(X, X, A2)
    matmul(A2, A2, A4)
    matmul(A4, A2, A6)
    for i in range(n):
        for j in range(n):
            T[i, j] = B[13] * A6[i, j] + B[11] * A4[i, j] + B[9] * A2[i, j]
    matmul(A6, T, U)
    for i in range(n):
        for j in range(n):
            U[i, j] += B[7] * A6[i, j] + B[5] * A4[i, j] + B[3] * A2[i, j]
        U[i, i] += B[1]
    matmul(X, U, T)  # T = U of the approximant
    for i in range(n):
        for j in range(n):
            U[i, j] = B[12] * A6[i, j] + B[10] * A4[i, j] + B[8] * A2[i, j]
    matmul(A6, U, V)
    for i in range(n):
        for j in range(n):
            V[i, j] += B[6] * A6[i, j] + B[4] * A4[i, j] + B[2] * A2[i, j]
        V[i, i] += B[0]
    Mm = A2  # V - T into A2's slot (the powers are no longer needed)
    R = V + T
    for i in range(n):
        for j in range(n):
            Mm[i, j] = V[i, j] - T[i, j]
    solve_inplace(Mm, R)
    for _ in range(sq):
        matmul(R, R, U)
        R[:, :] = U
    return R


@compiled()
def _abs1(z):
    """|Re z| + |Im z| (LAPACK's cheap modulus, as zgebal balances with)."""
    return abs(z.real) + abs(z.imag)


@compiled()
def balance(A, d):
    """``A <- D^-1 A D`` in place with D = diag(d) of powers of two (exact: no rounding),
    d (n,) set: EISPACK's balanc without permutations (radix 2, the 1-norms of each row
    and column off the diagonal made comparable, at most BALANCE_SWEEPS sweeps)."""
    n = A.shape[0]
    for i in range(n):
        d[i] = 1.0
    for _ in range(BALANCE_SWEEPS):
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += _abs1(A[j, i])
                    r += _abs1(A[i, j])
            if c == 0.0 or r == 0.0:
                continue
            g = r / 2.0
            f = 1.0
            total = c + r
            while c < g and f < 2.0**60:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c >= g and f > 2.0**-60:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * total:
                done = False
                d[i] *= f
                for j in range(n):
                    A[j, i] *= f
                    A[i, j] /= f
        if done:
            break
    return d


@compiled()
def _pade_low(A, A2, m, index, W):
    """The degree m (3, 5, 7 or 9) Pade approximant of expm(A) (a new array), A2 = A^2
    given; W: workspace (6, n, n) (A2 in W[0])."""
    n = A.shape[0]
    b = PADE_LOW[index]
    A4, A6, A8, T, U = W[1], W[2], W[3], W[4], W[5]
    if m >= 5:
        matmul(A2, A2, A4)
    if m >= 7:
        matmul(A4, A2, A6)
    if m >= 9:
        matmul(A4, A4, A8)
    for i in range(n):
        for j in range(n):
            u = b[3] * A2[i, j]
            v = b[2] * A2[i, j]
            if m >= 5:
                u += b[5] * A4[i, j]
                v += b[4] * A4[i, j]
            if m >= 7:
                u += b[7] * A6[i, j]
                v += b[6] * A6[i, j]
            if m >= 9:
                u += b[9] * A8[i, j]
                v += b[8] * A8[i, j]
            T[i, j] = u
            A2[i, j] = v  # V, in A2's slot (each entry read before)
        T[i, i] += b[1]
        A2[i, i] += b[0]
    matmul(A, T, U)
    R = np.empty_like(A)
    for i in range(n):
        for j in range(n):
            R[i, j] = A2[i, j] + U[i, j]
            T[i, j] = A2[i, j] - U[i, j]
    solve_inplace(T, R)
    return R


@compiled()
def expm_balanced(A, B, theta, W):
    """expm(A) of one matrix A (n, n) (a new array), balanced first: ``expm(A) = D
    expm(D^-1 A D) D^-1`` with D of powers of two (`balance`: both products exact), then
    Higham's algorithm in full on the balanced matrix (Higham 2005: the Pade approximant
    of degree 3, 5, 7, 9 or 13 that its 1-norm allows, scaling and squaring beyond).

    For the short pieces of a chain, whose 1-norm is ~10 times their spectral radius
    (their rows and columns scaled very differently) and ~100 times at high frequency,
    the balanced 1-norm is near the spectral radius: a degree 5 to 9 approximant without
    squarings where `expm` takes degree 13 and up to 6 squarings, at the same backward
    error (that of the balanced matrix, entrywise that of A scaled by D). W: the
    workspace (6, n, n) of A's type; B, theta: as `expm`."""
    n = A.shape[0]
    X = A.copy()
    d = np.empty(n)
    balance(X, d)
    norm = norm1(X)
    if norm <= THETA_LOW[3]:
        m, index = 9, 3
        for q in range(3):
            if norm <= THETA_LOW[q]:
                m, index = 2 * q + 3, q
                break
        matmul(X, X, W[0])
        R = _pade_low(X, W[0], m, index, W)
    else:
        R = expm(X, B, theta, W)
    for i in range(n):
        for j in range(n):
            R[i, j] = R[i, j] * (d[i] / d[j])
    return R


@compiled()
def max_abs(R, mx):
    """max(mx, the largest |R_ij|); nan/inf count as largest, so an overflow is never
    "small"."""
    for i in range(R.shape[0]):
        for j in range(R.shape[1]):
            v = abs(R[i, j])
            if not v <= mx:
                mx = v
    return mx


@compiled()
def expm_logdet(A, nd, B, theta, W):
    """(log det Phi_ff, max |Phi|) of one operator A (n, n), Phi = expm(A); W: the
    workspace (6, n, n) of A's type."""
    R = expm(A, B, theta, W)
    mx = max_abs(R, 0.0)
    L = logdet_block(R, nd) if np.isfinite(mx) else complex(np.nan, 0.0)
    return L, mx
