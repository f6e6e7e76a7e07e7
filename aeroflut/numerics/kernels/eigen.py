"""Eigen-decompositions of stacks of small complex matrices, compiled: the modal V-g
problems of the modal search (`aeroflut.solvers.modal`) and the scaled bases of complex
operators (`aeroflut.numerics.basis`: the precise determinants, a chain's pieces).

`eig(A)` is a textbook Hessenberg + shifted QR after a balancing (`dense.balance`, as
LAPACK's geev: the eigenvectors of a badly scaled operator, a stiff warping pair's, keep
their accuracy), about twice as fast as LAPACK at n ~ 10 (where LAPACK's per-call cost
dominates), checked by its residual (that of the balanced matrix, whose eigenvalues
are A's): a matrix whose residual is not at rounding level (EIG_RESIDUAL) is handed to
LAPACK. One matrix is
decomposed in four named steps (`_eig_one`): the Householder reduction to Hessenberg
form (`_hessenberg`), implicit single-shift QR with Wilkinson shifts to the triangular
Schur form (`_schur`: `_shift` and one bulge chase `_qr_sweep` per iteration; Golub &
Van Loan, Matrix Computations, algorithms 7.4.2 and 7.5.1), the eigenvectors of the
Schur form by back substitution (`_eigenvectors`) and the residual (`_residual`). numba
inlines the steps into `_eig_one` (``inline="always"``), so naming them costs no call per
QR iteration: the compiled code and its timing are those of one function.
"""

from __future__ import annotations

import numpy as np

from .dense import balance
from .jit import compiled

#: largest residual |B v - w v| / max|B_ij| of `eig` (B the balanced A) before LAPACK
#: takes over [-]
EIG_RESIDUAL = 1e-12
#: the unit roundoff of float64 (the deflation test, the floor of the back substitution)
EPS = 2.220446049250313e-16
#: QR iterations on one eigenvalue at most before `_schur` gives up (LAPACK takes over)
QR_ITERATIONS = 60
#: every this many iterations on one eigenvalue the shift is exceptional (LAPACK zlahqr)
EXCEPTIONAL_SHIFT = 10


@compiled(inline="always")
def _abs1(z):
    """|Re z| + |Im z|: the cheap modulus of LAPACK's deflation tests."""
    return abs(z.real) + abs(z.imag)


@compiled(inline="always")
def _hessenberg(H, Z):
    """H <- Q^H H Q upper Hessenberg and Z <- Z Q, in place, by Householder reflections
    (Golub & Van Loan, algorithm 7.4.2)."""
    n = H.shape[0]
    v = np.empty(n, dtype=np.complex128)
    for k in range(n - 2):
        alpha = 0.0
        for i in range(k + 1, n):
            alpha += H[i, k].real ** 2 + H[i, k].imag ** 2
        alpha = np.sqrt(alpha)
        if alpha == 0.0:
            continue
        x0 = H[k + 1, k]
        phase = x0 / abs(x0) if x0 != 0 else 1.0 + 0j
        m = n - k - 1
        for i in range(m):
            v[i] = H[k + 1 + i, k]
        v[0] += phase * alpha
        vv = 0.0
        for i in range(m):
            vv += v[i].real ** 2 + v[i].imag ** 2
        for j in range(n):  # H <- P H, P = I - 2 v v^H / v^H v on rows k+1..
            s = 0j
            for i in range(m):
                s += v[i].conjugate() * H[k + 1 + i, j]
            s *= 2.0 / vv
            for i in range(m):
                H[k + 1 + i, j] -= s * v[i]
        for i in range(n):  # H <- H P and Z <- Z P
            s = 0j
            t = 0j
            for j in range(m):
                s += H[i, k + 1 + j] * v[j]
                t += Z[i, k + 1 + j] * v[j]
            s *= 2.0 / vv
            t *= 2.0 / vv
            for j in range(m):
                H[i, k + 1 + j] -= s * v[j].conjugate()
                Z[i, k + 1 + j] -= t * v[j].conjugate()
        for i in range(k + 2, n):
            H[i, k] = 0.0


@compiled(inline="always")
def _shift(H, hi, its):
    """The shift of the QR iteration ``its`` on the active block ending at ``hi``: the
    eigenvalue of the trailing 2x2 closer to its last diagonal entry (Wilkinson), or an
    exceptional shift every EXCEPTIONAL_SHIFT iterations (LAPACK zlahqr)."""
    a, b = H[hi - 1, hi - 1], H[hi - 1, hi]
    c, d = H[hi, hi - 1], H[hi, hi]
    if its % EXCEPTIONAL_SHIFT == 0:
        return d + 0.75 * abs(c)
    half = 0.5 * (a - d)
    disc = np.sqrt(half * half + b * c)
    mu1, mu2 = d + half + disc, d + half - disc
    return mu1 if abs(mu1 - d) < abs(mu2 - d) else mu2


@compiled(inline="always")
def _qr_sweep(H, Z, lo, hi, mu):
    """One implicit single-shift QR step with the shift mu on the active block lo..hi of
    the Hessenberg H: the bulge chased down with Givens rotations, applied to H and to
    the accumulated Z in place."""
    n = H.shape[0]
    x = H[lo, lo] - mu
    y = H[lo + 1, lo]
    for k in range(lo, hi):
        if k > lo:
            x = H[k, k - 1]
            y = H[k + 1, k - 1]
        ax = abs(x)
        r = np.sqrt(ax * ax + y.real ** 2 + y.imag ** 2)
        if r == 0.0:
            continue
        if x == 0:
            cs, sn = 0.0, 1.0 + 0j
        else:
            cs, sn = ax / r, (x / ax) * y.conjugate() / r
        for j in range(max(k - 1, 0), n):
            h1, h2 = H[k, j], H[k + 1, j]
            H[k, j] = cs * h1 + sn * h2
            H[k + 1, j] = -sn.conjugate() * h1 + cs * h2
        if k > lo:
            H[k + 1, k - 1] = 0.0
        for i in range(min(k + 3, hi + 1)):
            h1, h2 = H[i, k], H[i, k + 1]
            H[i, k] = cs * h1 + sn.conjugate() * h2
            H[i, k + 1] = -sn * h1 + cs * h2
        for i in range(n):
            z1, z2 = Z[i, k], Z[i, k + 1]
            Z[i, k] = cs * z1 + sn.conjugate() * z2
            Z[i, k + 1] = -sn * z1 + cs * z2


@compiled(inline="always")
def _schur(H, Z) -> bool:
    """The Hessenberg H to its triangular Schur form in place (Z accumulates the
    rotations): QR steps on the active block, which ends at a negligible subdiagonal
    entry, until every eigenvalue has deflated (Golub & Van Loan, algorithm 7.5.1).
    False if one took more than QR_ITERATIONS iterations."""
    hi = H.shape[0] - 1
    its = 0
    while hi > 0:
        lo = hi
        while lo > 0:  # the active block ends at a negligible subdiagonal entry
            if _abs1(H[lo, lo - 1]) <= EPS * (_abs1(H[lo - 1, lo - 1]) + _abs1(H[lo, lo])):
                H[lo, lo - 1] = 0.0
                break
            lo -= 1
        if lo == hi:  # one eigenvalue converged
            hi -= 1
            its = 0
            continue
        its += 1
        if its > QR_ITERATIONS:
            return False
        _qr_sweep(H, Z, lo, hi, _shift(H, hi, its))
    return True


@compiled(inline="always")
def _eigenvectors(T, Z, w, V, anorm):
    """The eigenvalues w (the diagonal of the triangular Schur form T) and the unit
    eigenvectors V (columns) of ``A = Z T Z^H``: ``(T - w_i) y = 0`` with ``y_i = 1`` by
    back substitution (a diagonal difference below ``EPS |A|`` raised to it), then
    ``v_i = Z y``, in place."""
    n = T.shape[0]
    for i in range(n):
        w[i] = T[i, i]
    y = np.empty(n, dtype=np.complex128)
    small = EPS * anorm
    for i in range(n):
        for j in range(n):
            y[j] = 0.0
        y[i] = 1.0
        for j in range(i - 1, -1, -1):
            s = 0j
            for m in range(j + 1, i + 1):
                s += T[j, m] * y[m]
            den = T[j, j] - w[i]
            if abs(den) < small:
                den = small
            y[j] = -s / den
        nrm = 0.0
        for r in range(n):
            s = 0j
            for j in range(i + 1):
                s += Z[r, j] * y[j]
            V[r, i] = s
            nrm += s.real ** 2 + s.imag ** 2
        nrm = np.sqrt(nrm)
        for r in range(n):
            V[r, i] /= nrm


@compiled(inline="always")
def _residual(A, w, V, anorm):
    """The largest relative residual ``|A v_i - w_i v_i| / |A|`` over the eigenpairs (the
    modulus `_abs1`, |A| its largest entry)."""
    n = A.shape[0]
    worst = 0.0
    for i in range(n):
        res = 0.0
        for r in range(n):
            s = -w[i] * V[r, i]
            for j in range(n):
                s += A[r, j] * V[j, i]
            res = max(res, _abs1(s))
        worst = max(worst, res / anorm)
    return worst


@compiled()
def _eig_one(A, w, V):
    """Eigen-decomposition of one complex matrix (n, n) in place of w (n,) and V (n, n):
    `_hessenberg`, `_schur`, `_eigenvectors` (columns of unit norm). Returns the largest
    relative residual ``|A v - w v| / |A|`` (`_residual`; inf if the QR iteration did
    not converge, w and V then unset)."""
    n = A.shape[0]
    H = A.copy()
    Z = np.zeros((n, n), dtype=np.complex128)
    for i in range(n):
        Z[i, i] = 1.0
    anorm = 0.0
    for i in range(n):
        for j in range(n):
            anorm = max(anorm, _abs1(A[i, j]))
    if anorm == 0.0:
        for i in range(n):
            w[i] = 0.0
        V[:, :] = Z
        return 0.0
    _hessenberg(H, Z)
    if not _schur(H, Z):
        return np.inf
    _eigenvectors(H, Z, w, V, anorm)
    return _residual(A, w, V, anorm)


@compiled()
def _eig_stack(A):
    """`_eig_one` of every matrix of a stack (m, n, n), each balanced first
    (`dense.balance`, ``B = D^-1 A D``, as LAPACK's geev balances), its eigenvectors
    ``D v_B`` scaled back to unit norm: (w, V, residuals of the balanced matrices; inf
    where the QR did not converge, w and V of that matrix then unset)."""
    m, n = A.shape[0], A.shape[1]
    w = np.empty((m, n), dtype=np.complex128)
    V = np.empty((m, n, n), dtype=np.complex128)
    res = np.empty(m)
    d = np.empty(n)
    for q in range(m):
        B = A[q].copy()
        balance(B, d)
        res[q] = _eig_one(B, w[q], V[q])
        if not np.isfinite(res[q]):  # the QR gave up, V unset: LAPACK takes it (`eig`)
            continue
        for j in range(n):
            norm = 0.0
            for i in range(n):
                V[q, i, j] *= d[i]
                norm += V[q, i, j].real ** 2 + V[q, i, j].imag ** 2
            norm = np.sqrt(norm)
            for i in range(n):
                V[q, i, j] /= norm
    return w, V, res


def eig(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (..., n) and unit eigenvectors (columns, (..., n, n)) of a stack of
    small complex matrices, as `numpy.linalg.eig` (in another order) but ~2x faster
    for n ~ 10: LAPACK's per-call cost dominates there. A matrix whose residual (of its
    balanced form) is not at rounding level (EIG_RESIDUAL) is handed to LAPACK."""
    A = np.require(A, dtype=np.complex128, requirements="CW")
    if not np.isfinite(A).all():
        return np.linalg.eig(A)  # raises LinAlgError, as numpy does
    flat = A.reshape(-1, A.shape[-2], A.shape[-1])
    w, V, res = _eig_stack(flat)
    bad = ~(res <= EIG_RESIDUAL)
    if np.any(bad):
        w[bad], V[bad] = np.linalg.eig(flat[bad])
    return w.reshape(A.shape[:-1]), V.reshape(A.shape)
