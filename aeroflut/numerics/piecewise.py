"""The exact determinant of a piecewise boundary-value problem, computed stably.

The problem (no physics here: matrices in, numbers out) is a chain of pieces on
``eta in [0, 1]``, each with its own constant exponent::

    Y(end of piece j) = expm(Omega_j) Y(start of piece j),   j = 1..m
    Y(0) = R P                 (root: the admissible states, R (n, r), unit columns)
    Y(1)[tip] = 0              (tip: r rows of the state)

``det D(p)`` with ``D = Y(1)[tip]`` as a linear map of P (r x r) vanishes where the
problem has a nontrivial solution. Each piece is given by *node matrices* (the operator
of the ODE ``Y' = A(eta) Y`` at points of the piece, times the piece length), of one of
three kinds (`Layout.kinds`):

* CONSTANT: one node matrix, ``Omega = A`` (a uniform segment: exact);
* POINT: one node matrix of a zero-length transfer ``expm(A)`` (a concentrated mass,
  ``A`` nilpotent: ``expm(A) = I + A``), always bounded: applied as it is;
* MAGNUS: a step of a smoothly varying A, with A at the step's three Gauss nodes
  (`MAGNUS_NODES`); Omega is the sixth-order Magnus exponent (`magnus6`): the error of
  the transfer over a segment of N steps falls as ``N^-6``.

Two evaluations, as for the uniform cantilever (`aeroflut.numerics.determinant`):

* **direct** (`log_det_direct`): the product of the ``expm(Omega_j)`` applied to R (the
  compiled `kernels.log_det_chain`), where no factor or partial product grows beyond
  `basis.GROWTH_MAX`;
* **scaled** (`log_det`), stable for any stiffness: in every finite piece the solution is
  written in the piece's eigenbasis (or Schur blocks where the eigenvectors are not
  trusted), growing modes referred to the piece's outboard end and decaying ones to its
  inboard end, ``Y = W E(s) c`` with every factor of E bounded by one. Continuity at the
  junctions (through any POINT transfers between them), the root and the tip conditions
  form one block-banded matrix G over ``[P, c_1, ..., c_M]`` (banded LU, LAPACK gbtrf:
  cost linear in the number of pieces). Eliminating the coefficients shows (the pieces'
  inboard states are ``d_j = W_j E_j^- c_j``, and ``[P, d]`` gives a block-triangular
  system whose Schur complement is D)

      log det D = log det G - sum_j log det W_j + sum_j tr(T_j growing)
                  - i pi (r n M mod 2),

  exactly (``E_j^-`` has determinant ``exp(-tr T_j growing)``; M finite pieces), so the
  scaled value is the analytic ``log det D`` again: root finders and the argument
  principle see the same function on both paths.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from ..errors import SolverError
from .basis import GROWTH_MAX, block_solution, eigen_basis, logdet, schur_blocks
from .kernels import (
    CONSTANT,
    MAGNUS,
    POINT,
    chain_polynomial,
    chain_transfer,
    log_det_chain,
    log_det_poly,
    poly_args,
)

__all__ = ["CONSTANT", "MAGNUS", "MAGNUS_NODES", "MAGNUS_WEIGHTS", "POINT", "Layout",
           "PieceBases", "Polynomial", "ScaledSystem", "along_span", "carried", "exponents",
           "log_det", "log_det_direct", "magnus6", "magnus_interpolation", "scaled_systems",
           "transfer"]

#: the Gauss-Legendre nodes of a MAGNUS step, as fractions of the step, and their weights
#: on [-1, 1]
MAGNUS_NODES = 0.5 + np.array([-1.0, 0.0, 1.0]) * np.sqrt(15.0) / 10
MAGNUS_WEIGHTS = np.array([5.0, 8.0, 5.0]) / 9


@dataclass(frozen=True, eq=False)
class Layout:
    """The pieces and the boundary conditions of a chain (module docstring).

    kinds : (m,) CONSTANT, POINT or MAGNUS per piece, root to tip
    ends : (m + 1,) eta at the piece ends (a POINT piece has zero length)
    root : (n, r) admissible root states (unit columns)
    tip : (r,) the state rows that vanish at the tip
    """

    kinds: np.ndarray
    ends: np.ndarray
    root: np.ndarray
    tip: np.ndarray

    def __post_init__(self):
        for name in ("kinds", "ends", "root", "tip"):
            a = np.array(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    # the derived indices are computed once per layout (a chain's layout is asked for
    # them at every evaluation); cached_property bypasses the frozen __setattr__
    @cached_property
    def first_node(self) -> np.ndarray:
        """(m,) index of each piece's first node matrix."""
        counts = np.where(self.kinds == MAGNUS, 3, 1)
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        first.setflags(write=False)
        return first

    @property
    def n_nodes(self) -> int:
        """Node matrices of the chain (3 per MAGNUS step, 1 per other piece)."""
        return int(np.sum(np.where(self.kinds == MAGNUS, 3, 1)))

    @cached_property
    def finite(self) -> np.ndarray:
        """Indices of the finite (CONSTANT and MAGNUS) pieces, root to tip."""
        finite = np.flatnonzero(self.kinds != POINT)
        finite.setflags(write=False)
        return finite

    @property
    def band(self) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) in LAPACK band storage of every entry of the scaled basis's
        matrix G (`ScaledSystem`), in the order `_banded` lists its blocks (`_band`)."""
        n, r = self.root.shape
        return _band(n, r, len(self.finite), len(self.tip))

    def locate(self, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(which, s) of points eta: the finite piece of each (an index into `finite`;
        at a junction the outboard one, at the tip the last finite piece, so a station
        at a tip store has its inboard side) and the fraction s of it."""
        finite = self.finite
        starts, stops = self.ends[finite], self.ends[finite + 1]
        which = np.clip(np.searchsorted(starts, eta, side="right") - 1, 0, len(finite) - 1)
        return which, (eta - starts[which]) / (stops[which] - starts[which])

    def node_positions(self) -> np.ndarray:
        """The eta of the finite nodes: a CONSTANT piece's middle, a MAGNUS step's Gauss
        nodes."""
        out = []
        for j in self.finite:
            e0, e1 = self.ends[j], self.ends[j + 1]
            at = MAGNUS_NODES if self.kinds[j] == MAGNUS else np.array([0.5])
            out += list(e0 + (e1 - e0) * at)
        return np.array(out)

    def key(self) -> bytes:
        """The layout as bytes (a cache key)."""
        return b"".join(a.tobytes() for a in (self.kinds, self.ends, self.root, self.tip))


@lru_cache(maxsize=64)
def _band(n: int, r: int, M: int, n_tip: int) -> tuple[np.ndarray, np.ndarray]:
    """`Layout.band` of n states, r root states, M finite pieces and n_tip tip rows: the
    root block, then per finite piece its inboard block and (but the last) the next
    junction's outboard block, then the tip rows. Shared by every layout of that size
    (the chains of a sweep's wings); read-only."""
    kl, ku = _bandwidths(n, r)
    blocks = [(0, 0, n, r)]
    for j in range(M):
        col = r + n * j
        blocks.append((n * j, col, n, n))
        if j + 1 < M:
            blocks.append((n * (j + 1), col, n, n))
    blocks.append((n * M, r + n * (M - 1), n_tip, n))
    rows, cols = [], []
    for i0, j0, h, w in blocks:
        i, j = np.meshgrid(i0 + np.arange(h), j0 + np.arange(w), indexing="ij")
        rows.append((kl + ku + i - j).ravel())
        cols.append(j.ravel())
    out = np.concatenate(rows), np.concatenate(cols)
    for x in out:
        x.setflags(write=False)
    return out


def magnus_interpolation(s: np.ndarray) -> np.ndarray:
    """Weights L (..., 3) of a MAGNUS step's three node matrices in the quadratic through
    its Gauss nodes, at the fractions s (...) of the step: ``A(s) = sum_a L[..., a] A_a``
    (Lagrange's basis on `MAGNUS_NODES`)."""
    s = np.asarray(s, dtype=float)
    c = MAGNUS_NODES
    L = np.ones((*s.shape, 3))
    for a in range(3):
        for b in range(3):
            if b != a:
                L[..., a] *= (s - c[b]) / (c[a] - c[b])
    return L


def along_span(A: np.ndarray, layout: Layout, eta: np.ndarray) -> np.ndarray:
    """The operator (len(eta), n, n) of a chain of node matrices A (n_nodes, n, n), each a
    piece's operator times its length, at the points eta of its finite pieces: constant
    on a CONSTANT piece, the quadratic through the Gauss nodes on a MAGNUS step."""
    which, s = layout.locate(np.asarray(eta, dtype=float))
    j = layout.finite[which]
    h = layout.ends[j + 1] - layout.ends[j]
    first = layout.first_node[j]
    out = A[first] / h[:, None, None]
    magnus = layout.kinds[j] == MAGNUS
    if magnus.any():
        L = magnus_interpolation(s[magnus])
        nodes = A[first[magnus][:, None] + np.arange(3)]
        out[magnus] = np.einsum("ma,maij->mij", L, nodes) / h[magnus][:, None, None]
    return out


def magnus6(A1: np.ndarray, A2: np.ndarray, A3: np.ndarray) -> np.ndarray:
    """The sixth-order Magnus exponent of one step from the operator at its three Gauss
    nodes, each times the step length (stacks (..., n, n)); `kernels.chain._magnus6` documents
    the formula (Blanes, Casas & Ros, BIT 40 (2000) 434)."""
    def comm(a, b):
        return a @ b - b @ a

    a2 = np.sqrt(15.0) / 3.0 * (A3 - A1)
    a3 = (10.0 / 3.0) * (A3 - 2.0 * A2 + A1)
    C1 = comm(A2, a2)
    C2 = -comm(A2, 2.0 * a3 + C1) / 60.0
    return A2 + a3 / 12.0 + comm(-20.0 * A2 - a3 + C1, a2 + C2) / 240.0


def exponents(A: np.ndarray, layout: Layout) -> np.ndarray:
    """The exponents Omega (..., m, n, n) of the pieces from the node matrices A
    (..., n_nodes, n, n)."""
    first = layout.first_node
    Om = A[..., first, :, :].copy()
    magnus = np.flatnonzero(layout.kinds == MAGNUS)
    if magnus.size:
        j = first[magnus]
        Om[..., magnus, :, :] = magnus6(A[..., j, :, :], A[..., j + 1, :, :],
                                        A[..., j + 2, :, :])
    return Om


def transfer(A: np.ndarray, layout: Layout) -> np.ndarray:
    """The transfer matrices ``expm(Omega_m) ... expm(Omega_1)`` (..., n, n) of a stack of
    chains of node matrices A (..., n_nodes, n, n) (for moderate exponents only: it is
    the direct product)."""
    if chain_transfer is not None:
        return chain_transfer(A, layout.kinds)
    from scipy.linalg import expm

    out = np.broadcast_to(np.eye(A.shape[-1]), (*A.shape[:-3], A.shape[-1], A.shape[-1]))
    for Om in np.moveaxis(exponents(A, layout), -3, 0):
        out = expm(Om) @ out
    return out


def _expm(M: np.ndarray) -> np.ndarray:
    """expm of one matrix: the compiled kernel (LAPACK's per-call cost dominates here)."""
    if M.size == 0:
        from scipy.linalg import expm

        return expm(M)
    return expm_stack(M[None])[0]


def expm_stack(M: np.ndarray, balanced: bool = False) -> np.ndarray:
    """expm of a stack of matrices (m, n, n), compiled where numba is there (``balanced``:
    `kernels.chain_transfer`'s)."""
    if chain_transfer is None:
        from scipy.linalg import expm

        return expm(M)
    return chain_transfer(M[:, None], np.array([CONSTANT]), balanced)


def magnus_transfers(nodes: np.ndarray) -> np.ndarray:
    """``expm(Omega)`` (m, n, n) of a stack of single MAGNUS steps from their node matrices
    (m, 3, n, n) (`magnus6`), compiled where numba is there (the exponent and its balanced
    expm in one kernel call)."""
    if chain_transfer is None:
        return expm_stack(magnus6(nodes[:, 0], nodes[:, 1], nodes[:, 2]))
    return chain_transfer(nodes, np.array([MAGNUS]), True)


def carried(Phi: np.ndarray, root: np.ndarray):
    """(inboard (..., m, n, r), X (..., n, r), growth (...)): the root states (n, r)
    carried through the factors Phi (..., m, n, n) of chains, root to tip: the states
    before every factor, after the last, and the largest entry of any factor or partial
    product (nan or inf where they overflow)."""
    X = np.broadcast_to(root, (*Phi.shape[:-3], *root.shape)).astype(Phi.dtype)
    inboard = np.empty((*Phi.shape[:-1], root.shape[1]), dtype=Phi.dtype)
    big = np.max(np.abs(Phi), axis=(-3, -2, -1))
    for j in range(Phi.shape[-3]):
        inboard[..., j, :, :] = X
        X = Phi[..., j, :, :] @ X
        big = np.maximum(big, np.max(np.abs(X), axis=(-2, -1)))
    return inboard, X, big


def _chain_numpy(A: np.ndarray, layout: Layout):
    """(log det D, growth) of `log_det_chain` without numba (scipy's expm)."""
    from scipy.linalg import expm

    with np.errstate(all="ignore"):
        _, X, big = carried(expm(exponents(A, layout)), layout.root)
        big = np.where(np.isfinite(big), big, np.inf)
        return logdet(X[..., layout.tip, :]), big


def log_det_direct(A: np.ndarray, layout: Layout) -> np.ndarray:
    """``log det D`` of a stack of chains of node matrices A (..., n_nodes, n, n) from the
    product of the ``expm(Omega_j)``, where nothing grows beyond GROWTH_MAX; the scaled
    basis (`log_det`) elsewhere, so the value is always accurate (module docstring)."""
    A = np.asarray(A)
    if log_det_chain is not None:
        L, big = log_det_chain(A, layout.kinds, layout.root, layout.tip)
    else:
        L, big = _chain_numpy(A, layout)
    direct = big < GROWTH_MAX  # False for nan
    if not direct.all():
        L = np.array(L, dtype=complex)
        L[~direct] = log_det(A[~direct], layout)
    return L


class Polynomial:
    """The direct determinant of one chain operator ``A(p) = A0 + p A1`` (node matrices
    A0, A1 (n_nodes, n, n)) at many p, its piece exponents expanded once in p.

    A MAGNUS step's exponent (`magnus6` of ``A0_g + p A1_g`` at its three nodes) is a
    matrix polynomial of degree 5 in p, ``Omega_j(p) = sum_k p^k C_jk`` (nested
    commutators: the outer one of factors of degree 2 and 3), a CONSTANT piece's or POINT
    transfer's ``A0 + p A1`` one of degree 1; `kernels.chain_polynomial` forms the
    coefficients once (about 44 products of n x n matrices per step, the cost of four
    or five evaluations), and each evaluation then takes Horner's scheme (five scaled
    sums) per step instead of assembling the node matrices and `magnus6` (six products
    and three commutators). The exponents are the same up to rounding (the same
    polynomial, summed in another order: ~1e-14 relative in log det D; a real chain of
    CONSTANT and POINT pieces only has the bits of `log_det_direct`, Horner's scheme of
    degree 1 being ``A0 + p A1``), so the secants and counts on it see the same function.
    Used where one operator is evaluated at many p: the natural frequencies (scan,
    secant, argument principle) and the divergence scan and certificate
    (`determinant.Determinant`, `determinant.secant_det`).
    """

    def __init__(self, A0: np.ndarray, A1: np.ndarray, layout: Layout):
        self.A0, self.A1, self.layout = A0, A1, layout
        C, self.degree = chain_polynomial(A0, np.asarray(A1)[None], layout.kinds)
        self.coefficients = C[0]
        self._complex = None
        # the kernel's arrays, required once (an evaluation is a few tens of us: the
        # checks of every call would be a third of it)
        self._args = poly_args(self.degree, layout.root, layout.tip)

    def _of(self, p: np.ndarray) -> np.ndarray:
        """The coefficients in p's arithmetic (complex ones formed once)."""
        if np.iscomplexobj(p) and not np.iscomplexobj(self.coefficients):
            if self._complex is None:
                self._complex = self.coefficients.astype(complex)
            return self._complex
        return self.coefficients

    def log_det(self, p: np.ndarray) -> np.ndarray:
        """``log det D`` at the parameters p (any shape): `log_det_direct`'s value, from
        the polynomial exponents where nothing grows beyond GROWTH_MAX, else from the
        scaled basis of the assembled node matrices (`log_det`)."""
        p = np.asarray(p)
        L, big = log_det_poly(self._of(p), self.degree, p, self.layout.root, self.layout.tip,
                              args=self._args)
        direct = big < GROWTH_MAX  # False for nan
        if not direct.all():
            L = np.array(L, dtype=complex)
            A = self.A0 + p[~direct][:, None, None, None] * self.A1
            L[~direct] = log_det(A, self.layout)
        return L


# ------------------------------------------------------------------ the scaled basis


def _bandwidths(n: int, r: int) -> tuple[int, int]:
    """(kl, ku) of G for n states and r root states: its blocks reach 2n - 1 - r below
    and r + n - 1 above the diagonal."""
    return max(2 * n - 1 - r, n - 1), r + n - 1


@dataclass
class PieceBases:
    """The finite pieces of one chain in their scaled bases: ``Y(s) = W E(s) c`` on piece
    k, s in [0, 1], every factor of E at most one.

    inboard, outboard : (M, n, n) ``W E(0)``, ``W E(1)``
    logdet_w, trace_growing : (M,) log det W, the trace of the growing block (the
        analytic factor of the module docstring)
    w, V : (M, n), (M, n, n) the eigenvalues and eigenvectors, the basis of every piece
        not in ``schur``
    schur : {k: (W, T, n1, n2)} the Schur blocks of the pieces whose eigenvectors are not
        trusted (`basis.eigen_basis`)
    """

    inboard: np.ndarray
    outboard: np.ndarray
    logdet_w: np.ndarray
    trace_growing: np.ndarray
    w: np.ndarray
    V: np.ndarray
    schur: dict

    def growth(self) -> np.ndarray:
        """(M,) the largest real part of each piece's exponent's eigenvalues."""
        w = self.w.real.max(axis=-1)
        for k, (_, T, _, _) in self.schur.items():
            w[k] = np.max(np.diag(T).real)
        return w

    def at(self, k: int, c: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Y (n, len(s)) at the fractions s of piece k for its coefficients c."""
        if k in self.schur:
            return block_solution(*self.schur[k], c, s)
        w = self.w[k]
        ref = np.where(w.real > 0, 1.0, 0.0)
        return self.V[k] @ (c[:, None] * np.exp(w[:, None] * (s[None, :] - ref[:, None])))


def _scaled_pieces(Om: np.ndarray) -> list[PieceBases]:
    """The scaled basis of every exponent of a stack (s, M, n, n): eigenvectors where
    trusted (one batched LAPACK call), Schur blocks elsewhere."""
    with np.errstate(all="ignore"):  # exp of the other sign is computed, not used
        w, V, logdet_v, trusted = eigen_basis(Om)
        grow = w.real > 0
        e_in = np.where(grow, np.exp(-w), 1.0)
        e_out = np.where(grow, 1.0, np.exp(w))
    # complex (a real stack has real eigenvectors), so that Schur pieces fit in
    inboard = (V * e_in[..., None, :]).astype(complex)
    outboard = (V * e_out[..., None, :]).astype(complex)
    trace_growing = np.sum(np.where(grow, w, 0.0), axis=-1)
    logdet_w = logdet_v.astype(complex)
    out = []
    for q in range(Om.shape[0]):
        schur = {}
        for j in np.flatnonzero(~trusted[q]):
            W, T, n1, n2 = schur_blocks(Om[q, j])
            inboard[q, j], outboard[q, j], logdet_w[q, j], trace_growing[q, j] = (
                _schur_ends(W, T, n1, n2))
            schur[int(j)] = (W, T, n1, n2)
        out.append(PieceBases(inboard[q], outboard[q], logdet_w[q], trace_growing[q], w[q],
                              V[q], schur))
    return out


def _schur_ends(W: np.ndarray, T: np.ndarray, n1: int, n2: int):
    """(W E(0), W E(1), log det W, tr T_growing) of a piece on its Schur blocks."""
    n = W.shape[0]
    G, S, D = slice(0, n1), slice(n1, n2), slice(n2, n)
    e_in = np.eye(n, dtype=complex)
    e_out = np.eye(n, dtype=complex)
    e_in[G, G] = _expm(-T[G, G])
    e_out[S, S] = _expm(T[S, S])
    e_out[D, D] = _expm(T[D, D])
    return W @ e_in, W @ e_out, complex(logdet(W)), complex(np.trace(T[G, G]))


class ScaledSystem:
    """The banded matrix G of one chain (module docstring) and its LU factors.

    n, r, M : states, root states, finite pieces;  A : the chain's node matrices;
    basis : the pieces' `PieceBases` (the unknowns of G are ``[P, c_1, ..., c_M]``);
    ab, kl, ku : G in LAPACK band storage and its bandwidths;  lu, piv, info : its
    factors (zgbtrf)
    """

    def __init__(self, A: np.ndarray, ab: np.ndarray, basis: PieceBases, layout: Layout):
        """A: the node matrices; ab: G in LAPACK band storage (`_banded`)."""
        n, r = layout.root.shape
        self.n, self.r, self.M = n, r, len(layout.finite)
        self.kl, self.ku = _bandwidths(n, r)
        self.ab, self.basis, self.finite, self.A, self.layout = (
            ab, basis, layout.finite, A, layout)
        from scipy.linalg.lapack import zgbtrf

        self.lu, self.piv, self.info = zgbtrf(self.ab, self.kl, self.ku)

    def log_det(self) -> complex:
        """The analytic ``log det D`` (module docstring)."""
        if self.info > 0:
            return complex(-np.inf, 0.0)
        diag = self.lu[self.kl + self.ku]
        swaps = int(np.sum(self.piv != np.arange(len(self.piv))))
        logdet_g = np.sum(np.log(diag.astype(complex))) + 1j * np.pi * swaps
        # summed in order, piece by piece
        correction = sum((self.basis.trace_growing - self.basis.logdet_w).tolist())
        parity = (self.r * self.n * self.M) % 2
        return complex(logdet_g + correction - 1j * np.pi * parity)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """G x = b (LU); an exactly zero pivot is replaced by a tiny one (inverse iteration
        on a singular G then gives its null vector)."""
        lu = self.lu
        if self.info > 0:
            lu = lu.copy()
            d = lu[self.kl + self.ku]
            tiny = np.finfo(float).eps * max(np.abs(d).max(), 1.0)
            lu[self.kl + self.ku] = np.where(d == 0, tiny, d)
        from scipy.linalg.lapack import zgbtrs

        x, _ = zgbtrs(lu, self.kl, self.ku, b.astype(complex)[:, None], self.piv)
        return x[:, 0]

    def null_vector(self) -> np.ndarray:
        """Unit null vector of G at a root of det D: two steps of inverse iteration."""
        x = np.ones(self.ab.shape[1], dtype=complex)
        for _ in range(2):
            x = self.solve(x)
            x = x / np.linalg.norm(x)
        return x


def scaled_systems(A: np.ndarray, layout: Layout) -> list[ScaledSystem]:
    """The scaled basis's system `ScaledSystem` of every chain of a stack of node matrices
    A (..., n_nodes, n, n) (module docstring), flattened."""
    A = np.asarray(A)
    flat = A.reshape(-1, *A.shape[-3:])
    Om = exponents(flat, layout)
    bases = _scaled_pieces(Om[:, layout.finite])
    ab = _banded(Om, bases, layout)
    return [ScaledSystem(flat[q], ab[q], bases[q], layout) for q in range(flat.shape[0])]


def _banded(Om: np.ndarray, bases: list[PieceBases], layout: Layout) -> np.ndarray:
    """The matrices G (s, 2 kl + ku + 1, r + n M) in LAPACK band storage of a stack of
    chains of exponents Om (s, m, n, n) with their scaled bases: continuity at every
    junction through the POINT transfers between the finite pieces, the root states and
    the tip rows (module docstring), in the order of `Layout.band`."""
    q, n = Om.shape[0], Om.shape[-1]
    r = layout.root.shape[1]
    M = len(layout.finite)
    kl, ku = _bandwidths(n, r)
    inboard = np.stack([b.inboard for b in bases])
    outboard = np.stack([b.outboard for b in bases])
    # the POINT transfers before the first finite piece, between them and after the last
    transfers = np.broadcast_to(np.eye(n, dtype=complex), (q, M + 1, n, n)).copy()
    slot = 0
    for j, kind in enumerate(layout.kinds):
        if kind == POINT:
            transfers[:, slot] = expm_stack(Om[:, j]) @ transfers[:, slot]
        else:
            slot += 1
    coupling = -transfers[:, 1:M] @ outboard[:, :M - 1]
    blocks = [-transfers[:, 0] @ layout.root]
    for j in range(M):
        blocks.append(inboard[:, j])
        if j + 1 < M:
            blocks.append(coupling[:, j])
    blocks.append((transfers[:, M] @ outboard[:, M - 1])[:, layout.tip])
    ab = np.zeros((q, 2 * kl + ku + 1, r + n * M), dtype=complex)
    rows, cols = layout.band
    ab[:, rows, cols] = np.concatenate([b.reshape(q, -1) for b in blocks], axis=1)
    return ab


def log_det(A: np.ndarray, layout: Layout) -> np.ndarray:
    """``log det D`` of a stack of chains of node matrices A (..., n_nodes, n, n) on the
    scaled basis: stable for any stiffness, exact up to a multiple of 2 pi i."""
    A = np.asarray(A)
    if not np.all(np.isfinite(A)):
        raise SolverError("the ODE operator has non-finite entries")
    L = np.array([s.log_det() for s in scaled_systems(A, layout)], dtype=complex)
    return L.reshape(A.shape[:-3])
