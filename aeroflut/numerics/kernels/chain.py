"""Chains of pieces, compiled: the direct determinant and the transfer of a span-varying
wing (`numerics.piecewise`).

A chain is a sequence of pieces given by node matrices (M, n, n): a CONSTANT piece and a
POINT transfer take one (its exponent), a MAGNUS step three (the operator at its Gauss
nodes, `_magnus6`). `log_det_chain` gives ``log det`` of the tip rows of the product of
the pieces' ``expm`` applied to the root basis, with the growth of every factor and
partial product (`piecewise.log_det_direct` falls back to the scaled basis where it is
large); `chain_transfer` gives the product itself. The determinants take each factor
balanced (`dense.expm_balanced`: a short piece's 1-norm is far above its spectral
radius), the transfers `dense.expm` (the step doubling of `model.span` probes them).
"""

from __future__ import annotations

import numpy as np

from .dense import PADE13, THETA13, eliminate, expm, expm_balanced, matmul, max_abs
from .jit import compiled

#: piece kinds of a chain (`aeroflut.numerics.piecewise`): a CONSTANT piece and a POINT
#: transfer take one node matrix (their exponent), a MAGNUS step three (its Gauss nodes)
CONSTANT, POINT, MAGNUS = 0, 1, 2
#: the coefficients of the sixth-order Magnus exponent (`_magnus6`)
_SQ15_3 = 15.0**0.5 / 3.0
#: the degree in p of a MAGNUS step's exponent for ``A(p) = A0 + p A1`` (`_magnus6`:
#: nested commutators, the outer one of factors of degree 2 and 3)
DEGREE = 5

@compiled()
def _commutator(a, b, out, tmp):
    """out = a b - b a (tmp: workspace)."""
    matmul(a, b, out)
    matmul(b, a, tmp)
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] -= tmp[i, j]


@compiled()
def _magnus6(A1, A2, A3, out, W):
    """The sixth-order Magnus exponent of one step from the operator at its three Gauss
    nodes (each already times the step length; Blanes, Casas & Ros, BIT 40 (2000) 434,
    eq. 3.7): ``a1 = A2``, ``a2 = (15^(1/2)/3)(A3 - A1)``, ``a3 = (10/3)(A3 - 2 A2 + A1)``,
    ``C1 = [a1, a2]``, ``C2 = -[a1, 2 a3 + C1] / 60``,
    ``Omega = a1 + a3/12 + [-20 a1 - a3 + C1, a2 + C2] / 240``. W: workspace (5, n, n)."""
    a2, a3, C1, C2, T = W[0], W[1], W[2], W[3], W[4]
    n = A1.shape[0]
    for i in range(n):
        for j in range(n):
            a2[i, j] = _SQ15_3 * (A3[i, j] - A1[i, j])
            a3[i, j] = (10.0 / 3.0) * (A3[i, j] - 2.0 * A2[i, j] + A1[i, j])
    _commutator(A2, a2, C1, T)
    for i in range(n):
        for j in range(n):
            out[i, j] = 2.0 * a3[i, j] + C1[i, j]
    _commutator(A2, out, C2, T)
    for i in range(n):
        for j in range(n):
            C2[i, j] = a2[i, j] - C2[i, j] / 60.0
            out[i, j] = -20.0 * A2[i, j] - a3[i, j] + C1[i, j]
    _commutator(out, C2, C1, T)
    for i in range(n):
        for j in range(n):
            out[i, j] = A2[i, j] + a3[i, j] / 12.0 + C1[i, j] / 240.0


@compiled()
def _pcomm(P, dp, Q, dq, out, T):
    """The commutator of two matrix polynomials in p, ``out_k = sum_{i+j=k} [P_i, Q_j]``
    (P (., n, n) of degree dp, Q of degree dq; out (., n, n), its first dp + dq + 1
    coefficients set); T: workspace (2, n, n)."""
    n = out.shape[1]
    for k in range(dp + dq + 1):
        for i in range(n):
            for j in range(n):
                out[k, i, j] = 0.0
    for a in range(dp + 1):
        for b in range(dq + 1):
            _commutator(P[a], Q[b], T[0], T[1])
            for i in range(n):
                for j in range(n):
                    out[a + b, i, j] += T[0, i, j]


@compiled()
def magnus_polynomial(B1, C1, B2, C2, B3, C3, out, W):
    """The sixth-order Magnus exponent of `_magnus6` as a polynomial in p of degree
    `DEGREE`, ``Omega(p) = sum_k p^k out[k]``, for the operator ``B_g + p C_g`` at the
    three Gauss nodes g (each times the step length): the same formula with every sum
    and commutator taken on the coefficients. out: (DEGREE + 1, n, n); W: workspace
    (8, DEGREE + 1, n, n)."""
    n = out.shape[1]
    A2, a2, a3, K1, K2, L, R, T = W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7]
    for i in range(n):
        for j in range(n):
            A2[0, i, j], A2[1, i, j] = B2[i, j], C2[i, j]
            a2[0, i, j] = _SQ15_3 * (B3[i, j] - B1[i, j])
            a2[1, i, j] = _SQ15_3 * (C3[i, j] - C1[i, j])
            a3[0, i, j] = (10.0 / 3.0) * (B3[i, j] - 2.0 * B2[i, j] + B1[i, j])
            a3[1, i, j] = (10.0 / 3.0) * (C3[i, j] - 2.0 * C2[i, j] + C1[i, j])
    _pcomm(A2, 1, a2, 1, K1, T)  # C1 = [a1, a2], degree 2
    for k in range(3):
        for i in range(n):
            for j in range(n):
                L[k, i, j] = K1[k, i, j] + (2.0 * a3[k, i, j] if k < 2 else 0.0)
    _pcomm(A2, 1, L, 2, K2, T)  # -60 C2, degree 3
    for k in range(4):
        for i in range(n):
            for j in range(n):
                R[k, i, j] = (a2[k, i, j] if k < 2 else 0.0) - K2[k, i, j] / 60.0
    for k in range(3):
        for i in range(n):
            for j in range(n):
                L[k, i, j] = K1[k, i, j] - (20.0 * A2[k, i, j] + a3[k, i, j] if k < 2
                                            else 0.0)
    _pcomm(L, 2, R, 3, out, T)
    for k in range(DEGREE + 1):
        for i in range(n):
            for j in range(n):
                out[k, i, j] = out[k, i, j] / 240.0 + (A2[k, i, j] + a3[k, i, j] / 12.0
                                                       if k < 2 else 0.0)


@compiled()
def _horner(C, d, p, out):
    """out = sum_{k <= d} p^k C[k] (Horner's scheme from the highest power: for d = 1
    the operations of ``C[0] + p C[1]``, so a CONSTANT piece's exponent has the bits of
    the assembled node matrix). One power at a time over all entries: each entry takes
    the operations of its own scalar Horner loop, in the same order (the same bits), and
    the loop over the entries has no dependency between iterations."""
    n = out.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = C[d, i, j] + 0.0 * p  # of p's type: a real C takes a complex p
    for k in range(d - 1, -1, -1):
        for i in range(n):
            for j in range(n):
                out[i, j] = out[i, j] * p + C[k, i, j]


@compiled()
def _apply_factor(Om, X, Y, B, theta, W, big, balanced):
    """``X <- expm(Om) X`` in place (Y: workspace of X's shape); returns the growth so far
    (the largest entry of ``big``, the factor and the product). ``balanced``: the factor
    by `dense.expm_balanced` (the determinants, the mode shapes' transfers), else by
    `dense.expm` (the step doubling's probe transfer)."""
    R = expm_balanced(Om, B, theta, W) if balanced else expm(Om, B, theta, W)
    big = max_abs(R, big)
    matmul(R, X, Y)
    X[:, :] = Y
    return max_abs(X, big)


@compiled()
def poly_logdet(C, degree, p, root, tip, B, theta, W):
    """`chain_logdet` of the chain whose piece exponents are the polynomials
    ``Omega_j(p) = sum_k p^k C[j, k]`` (`magnus_polynomial`; degree (m,) per piece): one
    Horner evaluation per piece instead of the node matrices and `_magnus6`. C and W
    (12, n, n) of the type of p (real, or complex)."""
    n, r = root.shape[0], root.shape[1]
    X = np.empty((n, r), dtype=W.dtype)
    Y = np.empty((n, r), dtype=W.dtype)
    for i in range(n):
        for c in range(r):
            X[i, c] = root[i, c]
    big = 0.0
    for j in range(C.shape[0]):
        _horner(C[j], degree[j], p, W[6])
        big = _apply_factor(W[6], X, Y, B, theta, W[:6], big, True)
    return _tip_logdet(X, tip, big)


@compiled()
def _tip_logdet(X, tip, big):
    """(log det of the rows ``tip`` of X (n, r), big); (nan, big) where big is not
    finite."""
    r = X.shape[1]
    if not np.isfinite(big):
        return complex(np.nan, 0.0), big
    D = np.empty((r, r), dtype=X.dtype)
    for i in range(r):
        for c in range(r):
            D[i, c] = X[tip[i], c]
    logd = eliminate(D, np.empty((r, 0), dtype=D.dtype))
    for c in range(r):
        if D[c, c] == 0:
            return complex(-np.inf, 0.0), big
        logd += np.log(complex(D[c, c]))
    return logd, big


@compiled()
def _log_det_poly(C, degree, ps, root, tip, B, theta):
    """`poly_logdet` at every p of ps (s,): (log det, growth), (s,)."""
    n = C.shape[2]
    out = np.empty(ps.shape[0], dtype=np.complex128)
    big = np.empty(ps.shape[0])
    W = np.empty((12, n, n), dtype=C.dtype)
    for q in range(ps.shape[0]):
        out[q], big[q] = poly_logdet(C, degree, ps[q], root, tip, B, theta, W)
    return out, big


@compiled()
def _chain_polynomial(A0, A1, kinds, out, degree):
    """`magnus_polynomial` of every piece of the chains of node matrices A0 + p A1[q]
    (A0 (M, n, n), A1 (s, M, n, n)) into out (s, m, DEGREE + 1, n, n); degree (m,): 5
    for a MAGNUS step, 1 for a CONSTANT piece or POINT transfer (``A0 + p A1``)."""
    n = A0.shape[1]
    W = np.empty((8, DEGREE + 1, n, n), dtype=A0.dtype)
    for q in range(A1.shape[0]):
        node = 0
        for j in range(kinds.shape[0]):
            if kinds[j] == MAGNUS:
                magnus_polynomial(A0[node], A1[q, node], A0[node + 1], A1[q, node + 1],
                                  A0[node + 2], A1[q, node + 2], out[q, j], W)
                degree[j] = DEGREE
                node += 3
            else:
                for i in range(n):
                    for k in range(n):
                        out[q, j, 0, i, k] = A0[node, i, k]
                        out[q, j, 1, i, k] = A1[q, node, i, k]
                degree[j] = 1
                node += 1


@compiled()
def _chain_apply(N, kinds, X, B, theta, W, balanced):
    """``X <- expm(Omega_m) ... expm(Omega_1) X`` in place for the node matrices N (M, n, n)
    of one chain: ``Omega_j`` is the node matrix of a CONSTANT or POINT piece, `_magnus6`
    of the three of a MAGNUS step. Returns the growth: the largest entry of any factor or
    partial product. W: workspace (12, n, n) of N's type; ``balanced``: as
    `_apply_factor`."""
    Om = W[6]
    Y = np.empty(X.shape, dtype=N.dtype)
    node = 0
    big = 0.0
    for j in range(kinds.shape[0]):
        if kinds[j] == MAGNUS:
            _magnus6(N[node], N[node + 1], N[node + 2], Om, W[7:12])
            node += 3
        else:
            Om[:, :] = N[node]
            node += 1
        big = _apply_factor(Om, X, Y, B, theta, W[:6], big, balanced)
    return big


@compiled()
def chain_logdet(N, kinds, root, tip, B, theta, W):
    """(log det of the rows ``tip`` of ``expm(Omega_m) ... expm(Omega_1) root``, growth)
    of one chain of node matrices N (M, n, n) (`_chain_apply`; the columns of root have
    unit norm, so the growth measures the loss of digits of the determinant)."""
    n, r = root.shape[0], root.shape[1]
    X = np.empty((n, r), dtype=N.dtype)
    for i in range(n):
        for c in range(r):
            X[i, c] = root[i, c]
    big = _chain_apply(N, kinds, X, B, theta, W, True)
    return _tip_logdet(X, tip, big)


@compiled()
def _log_det_chain(A, kinds, root, tip, B, theta):
    """`chain_logdet` of every chain of a stack (s, M, n, n): (log det, growth), (s,)."""
    s, n = A.shape[0], A.shape[2]
    out = np.empty(s, dtype=np.complex128)
    big = np.empty(s)
    W = np.empty((12, n, n), dtype=A.dtype)
    for q in range(s):
        out[q], big[q] = chain_logdet(A[q], kinds, root, tip, B, theta, W)
    return out, big


@compiled()
def _chain_transfer(A, kinds, B, theta, balanced):
    """The transfers ``expm(Omega_m) ... expm(Omega_1)`` of a stack of chains (s, M, n, n);
    ``balanced``: as `_apply_factor`."""
    s, n = A.shape[0], A.shape[2]
    out = np.empty((s, n, n), dtype=A.dtype)
    W = np.empty((12, n, n), dtype=A.dtype)
    for q in range(s):
        for i in range(n):
            for j in range(n):
                out[q, i, j] = 1.0 if i == j else 0.0
        _chain_apply(A[q], kinds, out[q], B, theta, W, balanced)
    return out


def log_det_chain(A: np.ndarray, kinds: np.ndarray, root: np.ndarray,
                  tip: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(log det D, growth) of a stack of chains of node matrices (..., M, n, n), see
    `chain_logdet`: real ones in real arithmetic, others in complex."""
    A = np.require(A, dtype=np.complex128 if np.iscomplexobj(A) else float,
                   requirements="CW")
    shape = A.shape[:-3]
    flat = A.reshape(-1, *A.shape[-3:])
    L, big = _log_det_chain(flat, *chain_args(kinds, root, tip), PADE13, THETA13)
    return L.reshape(shape), big.reshape(shape)


def chain_transfer(A: np.ndarray, kinds: np.ndarray, balanced: bool = False) -> np.ndarray:
    """The transfer matrices (..., n, n) of a stack of chains of node matrices
    (..., M, n, n) (`_chain_apply`); of single matrices, their expm, with all kinds
    CONSTANT. ``balanced``: every factor by `dense.expm_balanced` (the factors of a
    determinant's chain, the marches of its mode shapes), else by `dense.expm` (the step
    doubling's probe, whose steps do not change)."""
    A = np.require(A, dtype=np.complex128 if np.iscomplexobj(A) else float,
                   requirements="CW")
    flat = A.reshape(-1, *A.shape[-3:])
    kinds = np.require(kinds, dtype=np.int64, requirements="CW")
    return _chain_transfer(flat, kinds, PADE13, THETA13, balanced).reshape(
        *A.shape[:-3], *A.shape[-2:])


def chain_args(kinds, root, tip):
    """The chain's arrays as the kernels are compiled for (writable C arrays: a
    read-only `piecewise.Layout` array is another numba type)."""
    return (np.require(kinds, dtype=np.int64, requirements="CW"),
            np.require(root, dtype=float, requirements="CW"),
            np.require(tip, dtype=np.int64, requirements="CW"))


def chain_polynomial(A0: np.ndarray, A1: np.ndarray,
                     kinds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The exponents of the pieces of the chains of node matrices ``A0 + p A1[q]`` as
    polynomials in p: (C (s, m, DEGREE + 1, n, n), degree (m,)), ``Omega_j(p) =
    sum_{k <= degree_j} p^k C[q, j, k]`` (`_chain_polynomial`); A0 (M, n, n), A1
    (s, M, n, n), real or complex."""
    dtype = np.complex128 if np.iscomplexobj(A0) or np.iscomplexobj(A1) else float
    A0 = np.require(A0, dtype=dtype, requirements="CW")
    A1 = np.require(A1, dtype=dtype, requirements="CW")
    kinds = np.require(kinds, dtype=np.int64, requirements="CW")
    n = A0.shape[-1]
    out = np.zeros((A1.shape[0], len(kinds), DEGREE + 1, n, n), dtype=dtype)
    degree = np.empty(len(kinds), dtype=np.int64)
    _chain_polynomial(A0, A1, kinds, out, degree)
    return out, degree


def poly_args(degree: np.ndarray, root: np.ndarray, tip: np.ndarray) -> tuple:
    """(degree, root, tip) as `_log_det_poly` is compiled for (`chain_args`): required
    once by a caller that evaluates one chain many times (`piecewise.Polynomial`)."""
    _, root, tip = chain_args(degree, root, tip)
    return np.require(degree, dtype=np.int64, requirements="CW"), root, tip


def log_det_poly(C: np.ndarray, degree: np.ndarray, p: np.ndarray, root: np.ndarray,
                 tip: np.ndarray, args: tuple | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(log det D, growth) of one chain of polynomial exponents C (m, DEGREE + 1, n, n)
    (`chain_polynomial`) at every p of an array (`poly_logdet`): real p and C in real
    arithmetic, others in complex. ``args``: `poly_args` of (degree, root, tip), formed
    already."""
    p = np.asarray(p)
    dtype = np.complex128 if np.iscomplexobj(p) or np.iscomplexobj(C) else float
    C = np.require(C, dtype=dtype, requirements="CW")
    flat = np.require(p.reshape(-1), dtype=dtype, requirements="CW")
    degree, root, tip = poly_args(degree, root, tip) if args is None else args
    L, big = _log_det_poly(C, degree, flat, root, tip, PADE13, THETA13)
    return L.reshape(p.shape), big.reshape(p.shape)
