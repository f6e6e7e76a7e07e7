"""The exact characteristic determinant of the cantilever, computed stably (docs/theory.md
section 5.6).

For ``Y' = A Y`` on eta in [0, 1] with ``Y(0) = [0; P0]`` and tip forces zero, the
determinant is ``det D = det Phi_ff`` with ``Phi = expm(A)``: the paper's [D] (eq. 30).
``expm(A)`` overflows when A is stiff (a small warping stiffness gives a boundary layer with
eigenvalues ~ l (GJ/EGamma)^(1/2); high frequencies do too), so the answers never depend on
forming D. Instead the solution is written with *scaled
exponentials*: each growing mode is referred to the tip, each decaying one to the root,

    Y(eta) = sum_j c_j v_j exp(lambda_j (eta - eta_j)),  eta_j = 1 if Re lambda_j > 0 else 0,

so every factor is bounded by one. The boundary-condition matrix M of this basis is well
conditioned, and ``log det D = log det M - log det V + sum_{Re lambda > 0} lambda`` holds
exactly (whatever the split), so `log_det` returns the analytic ``log det D`` without
overflow. Root finders use ratios ``exp(L1 - L2)``.

Two paths compute it: a batched eigen-decomposition (fast) and, where the eigenvectors are
ill-conditioned (a defective A, e.g. omega = 0 for divergence), an ordered Schur form
split into growing / moderate / decaying invariant blocks with `expm` on each (the
pieces of both, shared with the chains of `piecewise`, are in `basis`).

A *stiff pair* (``stiff``: the indices of a displacement and its force whose 2x2 block has
eigenvalues ``+-lambda`` far above the rest, the warping boundary layer of a wing with a
small warping stiffness) is split off first, exactly (`stiff.split`: ``D^-1 A D =
T blockdiag(As, Af) T^-1``, det T = +-1, D a power-of-two balancing that leaves det D
unchanged). Either path then decomposes only the slow operator As, whose entries stay
O(1) whatever ``lambda``, and the pair's two modes are exact 1x1 blocks (referred to the
tip and to the root as above); the basis is ``T blockdiag(V_s, V_f)``. Without the split a
decomposition of the whole A perturbs the slow spectrum by ``eps ||A||`` (up to
``eps lambda^2`` unbalanced), so det D was wrong below ~1e-4 N m^4 on the Goland wing. For
such an operator every function here returns ``log det D - N``, N the pair's exponent
(`numerics.stiff`: a constant of the operator family, kept out so that ratios stay exact).

Every evaluation of a solver is counted here and only here: `log_det`, `log_det_direct`,
`secant_det` and `Determinant` add to the `Evaluations` passed down to them (scipy's
``nfev``), so a result's ``n_det`` is the number of determinants actually evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from . import chain_solutions, piecewise
from .basis import GROWTH_MAX, blocks_solution, eigen_basis, logdet, schur_blocks
from .kernels import chain_polynomial, log_det_expm, secant_expm
from .roots import secant_log_batch
from .stiff import is_stiff, kernel_args, split


class Evaluations:
    """The number of determinants evaluated in one solve (scipy's ``nfev``): passed down
    to the functions of this module, the only ones that add to it."""

    __slots__ = ("n",)

    def __init__(self, n: int = 0):
        self.n = n

    def __repr__(self) -> str:
        return f"Evaluations({self.n})"


def _count(count: Evaluations | None, n: int) -> None:
    if count is not None:
        count.n += int(n)


def _scaled_basis(w: np.ndarray, V: np.ndarray, logdet_v: np.ndarray, nd: int, grow=None,
                  gain=None):
    """(log det D, M) of the eigenvector basis (w, V) (module docstring).

    grow : the modes referred to the tip (default Re w > 0)
    gain : each mode's term of ``sum_{grow} lambda`` (default w where it grows, else 0)
    """
    grow = w.real > 0 if grow is None else grow
    root = np.where(grow, np.exp(-w), 1.0)  # |.| <= 1
    tip = np.where(grow, 1.0, np.exp(w))
    M = np.concatenate([V[..., :nd, :] * root[..., None, :], V[..., nd:, :] * tip[..., None, :]],
                       axis=-2)
    gain = np.where(grow, w, 0.0) if gain is None else gain
    L = logdet(M) - logdet_v + np.sum(gain, axis=-1)
    return L, M


def _eig_path(A: np.ndarray, nd: int, stiff: tuple[int, int] | None = None):
    """(log det D, trusted, (w, V, M, scale, grow)) of a stack A on its eigenvector basis;
    the members with a stiff pair on the split basis ``T blockdiag(V_s, V_f)`` of the
    balanced ``D^-1 A D`` (``scale`` = D, ones elsewhere), their log det D less the pair's
    exponent (`stiff`). ``scale`` and ``grow`` (the modes referred to the tip) are None
    without a split (ones and Re w > 0)."""
    A = np.asarray(A)
    with np.errstate(all="ignore"):  # a defective A gives inf - inf here: Schur takes over
        mask = None if stiff is None else is_stiff(A, stiff)
        if mask is None or not mask.any():
            return _eig_basis(A, nd)
        n = A.shape[-1]
        flat, mask = A.reshape(-1, n, n), mask.reshape(-1)
        at = np.flatnonzero(mask)
        sp = split(flat[at], stiff)
        done = at[sp.converged]
        parts = [(done, _split_eig_basis(sp, sp.converged, nd))]
        rest = np.setdiff1d(np.arange(flat.shape[0]), done)  # not stiff, or not separated
        if rest.size:
            parts.append((rest, _eig_basis(flat[rest], nd)))
        L = np.empty(flat.shape[0], dtype=complex)
        trusted = np.empty(flat.shape[0], dtype=bool)
        w = np.empty((flat.shape[0], n), dtype=complex)
        V, M = np.empty(flat.shape, dtype=complex), np.empty(flat.shape, dtype=complex)
        scale, grow = np.empty((flat.shape[0], n)), np.empty((flat.shape[0], n), dtype=bool)
        for i, (Li, ti, (wi, Vi, Mi, si, gi)) in parts:
            L[i], trusted[i], w[i], V[i], M[i] = Li, ti, wi, Vi, Mi
            scale[i] = 1.0 if si is None else si
            grow[i] = wi.real > 0 if gi is None else gi
        L[at[~sp.converged]] -= sp.exponent[~sp.converged]  # stiff, on the ordinary basis
        shape = A.shape[:-2]
        return (L.reshape(shape), trusted.reshape(shape),
                (w.reshape(*shape, n), V.reshape(A.shape), M.reshape(A.shape),
                 scale.reshape(*shape, n), grow.reshape(*shape, n)))


def _eig_basis(A: np.ndarray, nd: int):
    """`_eig_path` without a split: the eigenvectors of A itself."""
    w, V, logdet_v, trusted = eigen_basis(A)
    L, M = _scaled_basis(w, V, logdet_v, nd)
    return L, trusted & np.isfinite(L), (w, V, M, None, None)


def _split_eig_basis(sp, keep: np.ndarray, nd: int):
    """`_eig_path` on the members ``keep`` of a split: eigenvectors of the slow operator
    and the pair's modes, trusted as the slow ones are (the pair is far from the rest)."""
    As, T = sp.slow[keep], sp.transform[keep]
    ws, Vs, _, trusted = eigen_basis(As)
    ns = ws.shape[-1]
    block = np.zeros(T.shape, dtype=complex)
    block[..., :ns, :ns], block[..., ns:, ns:] = Vs, sp.vectors[keep]
    w, V = np.concatenate([ws, sp.modes[keep]], axis=-1), T @ block
    grow = np.concatenate([ws.real > 0, sp.grow[keep]], axis=-1)
    gain = np.concatenate([np.where(ws.real > 0, ws, 0.0), sp.gain[keep]], axis=-1)
    L, M = _scaled_basis(w, V, logdet(V), nd, grow, gain)
    return L, trusted & np.isfinite(L), (w, V, M, sp.scale[keep], grow)


@dataclass(frozen=True, eq=False)
class BlockBasis:
    """The scaled-exponential basis of one operator in invariant blocks (the Schur path),

        Y(eta) = scale * sum_k W_k expm(T_k (eta - eta_k)) c_k,

    eta_k = 1 for the blocks referred to the tip (growing), 0 for the others, so that every
    factor is bounded; ``log det D = log det M - log det W + sum_{eta_k = 1} tr T_k``.

    W : (n, n) columns of the basis;  T : (n, n) block diagonal
    blocks : ((start, stop, eta_k), ...) the diagonal blocks of T (and columns of W)
    M : (n, n) boundary matrix (root displacements, tip forces) acting on c
    log_det : log det D [-];  scale : (n,) the balancing of a stiff split (else ones)
    """

    W: np.ndarray
    T: np.ndarray
    blocks: tuple[tuple[int, int, int], ...]
    M: np.ndarray
    log_det: complex
    scale: np.ndarray

    def solution(self, c: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Y(eta) (n, len(eta)) for the coefficients c (every factor <= 1)."""
        return blocks_solution(self.W, self.T, self.blocks, c, eta) * self.scale[:, None]


def _block_basis(W, T, blocks, nd: int, scale: np.ndarray, gains=None,
                 exponent: complex = 0) -> BlockBasis:
    """The `BlockBasis` of (W, T, blocks); ``gains``: per block, its term of the sum over
    the tip-referred blocks (None: tr T_k); ``exponent`` is subtracted from log det D."""
    from scipy.linalg import expm

    n = W.shape[0]
    root = np.eye(n, dtype=complex)
    tip = np.eye(n, dtype=complex)
    trace = 0
    for (a, b, end), gain in zip(blocks, gains or (None,) * len(blocks), strict=True):
        k = slice(a, b)
        if end:
            root[k, k] = expm(-T[k, k])
            trace = trace + (np.trace(T[k, k]) if gain is None else gain)
        else:
            tip[k, k] = expm(T[k, k])
    M = np.concatenate([W[:nd] @ root, W[nd:] @ tip], axis=0)
    L = logdet(M) - logdet(W) + trace
    if exponent:
        L = L - exponent
    return BlockBasis(W=W, T=T, blocks=tuple(blocks), M=M, log_det=complex(L), scale=scale)


def schur_path(A: np.ndarray, nd: int, stiff: tuple[int, int] | None = None) -> BlockBasis:
    """The scaled-exponential basis of one operator A (n, n) in invariant blocks (the Schur
    path, also for a defective A): growing, moderate and decaying blocks (`schur_blocks`);
    with a stiff pair, those of the slow operator of its split and the pair's two modes as
    1x1 blocks (log det D less the pair's exponent, `stiff`). Also for a solution with
    other boundary data (the forced static problem) than the homogeneous one of `log_det`.
    """
    A = np.asarray(A)
    n = A.shape[0]
    exponent = 0
    if is_stiff(A, stiff):
        sp = split(A[None], stiff)
        exponent = sp.exponent[0]
        if sp.converged[0]:
            Ws, Ts, n1, n2 = schur_blocks(sp.slow[0])
            ns = n - 2
            W, T = np.zeros((n, n), dtype=complex), np.zeros((n, n), dtype=complex)
            W[:ns, :ns], W[ns:, ns:], T[:ns, :ns] = Ws, sp.vectors[0], Ts
            T[ns, ns], T[ns + 1, ns + 1] = sp.modes[0]
            grow, gain = sp.grow[0], sp.gain[0]
            blocks = ((0, n1, 1), (n1, n2, 0), (n2, ns, 0),
                      (ns, ns + 1, int(grow[0])), (ns + 1, n, int(grow[1])))
            return _block_basis(sp.transform[0] @ W, T, blocks, nd, sp.scale[0],
                                (None, None, None, gain[0], gain[1]))
    W, T, n1, n2 = schur_blocks(A)
    return _block_basis(W, T, ((0, n1, 1), (n1, n2, 0), (n2, n, 0)), nd, np.ones(n),
                        exponent=exponent)


def log_det_of(A: np.ndarray, n_disp: int, layout=None, *, direct: bool = False,
               stiff: tuple[int, int] | None = None,
               count: Evaluations | None = None) -> np.ndarray:
    """``log det D`` of a stack of operators A (..., n, n) of a uniform cantilever, or with
    a ``layout`` (a `piecewise.Layout`) of the node matrices (..., M, n, n) of chains: the
    scaled basis (`log_det`, `piecewise.log_det`), or with ``direct`` the direct kernel
    where it applies (`log_det_direct`, `piecewise.log_det_direct`). ``stiff``: a uniform
    operator's pair that may be stiff (`log_det`). ``count``: the `Evaluations` of the
    solve, one per determinant."""
    A = np.asarray(A)
    _count(count, int(np.prod(A.shape[:A.ndim - (2 if layout is None else 3)])))
    if layout is None:
        return (_log_det_direct if direct else _log_det)(A, n_disp, stiff)
    return (piecewise.log_det_direct if direct else piecewise.log_det)(A, layout)


def log_det(A: np.ndarray, n_disp: int, stiff: tuple[int, int] | None = None, *,
            count: Evaluations | None = None) -> np.ndarray:
    """``log det D`` of the cantilever for a stack of operators A (..., n, n) [-].

    Exact up to a multiple of 2 pi i; zeros of det D are poles of ``-log``. ``stiff``: the
    (displacement, force) indices of a pair that may be stiff; where it is split off, the
    value is ``log det D - N`` (module docstring). ``count``: the `Evaluations` of the
    solve, one per operator.
    """
    return log_det_of(A, n_disp, stiff=stiff, count=count)


def _log_det(A: np.ndarray, n_disp: int, stiff: tuple[int, int] | None) -> np.ndarray:
    if not np.all(np.isfinite(A)):
        raise SolverError("the ODE operator has non-finite entries")
    L, trusted, _ = _eig_path(A, n_disp, stiff)
    bad = ~trusted
    if np.any(bad):
        flat_A = A.reshape(-1, *A.shape[-2:])
        flat_L = L.reshape(-1).copy()
        for i in np.flatnonzero(bad.reshape(-1)):
            flat_L[i] = schur_path(flat_A[i], n_disp, stiff).log_det
        L = flat_L.reshape(L.shape)
    return L


def null_solution(A: np.ndarray, n_disp: int, eta: np.ndarray, layout=None,
                  stiff: tuple[int, int] | None = None) -> np.ndarray:
    """The nontrivial solution Y~(eta) (n, len(eta)) at a root of det D (mode shape).

    The null vector of the same scaled basis as `log_det` (smallest singular vector of M),
    evaluated at every eta at once on the eigenvector path; with ill-conditioned
    eigenvectors the Schur blocks are used. Defined up to a constant factor. With a
    ``layout``, A holds the node matrices of a chain (`chain_solutions.null_solutions`).
    """
    return null_solutions(np.asarray(A)[None], n_disp, eta, layout, stiff)[0]


def null_solutions(A: np.ndarray, n_disp: int, eta: np.ndarray, layout=None,
                   stiff: tuple[int, int] | None = None) -> np.ndarray:
    """`null_solution` for a stack of operators A (m, n, n) at once: (m, n, len(eta))."""
    if layout is not None:
        return chain_solutions.null_solutions(A, layout, eta)
    A = np.asarray(A)  # a real A (in vacuo) keeps LAPACK's faster real eigensolver
    eta = np.asarray(eta, dtype=float)
    _, trusted, (w, V, M, scale, grow) = _eig_path(A, n_disp, stiff)
    eye = np.eye(A.shape[-1])
    c = np.linalg.svd(np.where(trusted[:, None, None], M, eye))[2][..., -1, :].conj()
    end = np.where(w.real > 0 if grow is None else grow, 1.0, 0.0)
    with np.errstate(all="ignore"):  # the untrusted ones are replaced below
        E = np.exp(w[:, None, :] * (eta[None, :, None] - end[:, None, :]))  # (m, n_eta, n)
        Y = np.einsum("mij,mej->mie", V, c[:, None, :] * E).astype(complex, copy=False)
    if scale is not None:
        Y *= scale[:, :, None]
    for i in np.flatnonzero(~trusted):
        basis = schur_path(A[i], n_disp, stiff)
        Y[i] = basis.solution(np.linalg.svd(basis.M)[2][-1].conj(), eta)
    return Y


def log_det_direct(A: np.ndarray, n_disp: int, stiff: tuple[int, int] | None = None, *,
                   count: Evaluations | None = None) -> np.ndarray:
    """``log det D`` from ``Phi = expm(A)`` itself where A is not stiff (batched Pade).

    About twice as fast as `log_det` on small stacks. Where ``Phi`` grows beyond
    GROWTH_MAX (a stiff A, where D would lose digits or overflow) the scaled basis of
    `log_det` is used instead, so the value is always accurate to ~1e-10 relative; the
    final refinements of the solvers use `log_det` throughout. Where the ``stiff`` pair is
    split off (`numerics.stiff`), only the slow operator is exponentiated and its growth
    decides (`kernels`, compiled only). ``count`` as `log_det`.
    """
    return log_det_of(A, n_disp, direct=True, stiff=stiff, count=count)


def _log_det_direct(A: np.ndarray, n_disp: int, stiff: tuple[int, int] | None) -> np.ndarray:
    if log_det_expm is not None:  # the compiled kernel (aeroflut.numerics.kernels)
        # a non-finite A gives a non-finite Phi: `log_det` then raises SolverError
        L, big = log_det_expm(A, n_disp, kernel_args(stiff))
        direct = big < GROWTH_MAX  # False for nan
    else:
        from scipy.linalg import expm  # here: the kernels path runs without SciPy's linalg

        if not np.isfinite(A).all():
            raise SolverError("the ODE operator has non-finite entries")
        with np.errstate(all="ignore"):
            Phi = expm(A)
            big = np.max(np.abs(Phi), axis=(-2, -1))
        # a stiff pair goes to `log_det`, which splits it off
        direct = np.isfinite(big) & (big < GROWTH_MAX) & ~is_stiff(A, stiff)
        L = np.empty(A.shape[:-2], dtype=complex)
        if np.any(direct):
            sign, logabs = np.linalg.slogdet(Phi[direct][..., n_disp:, n_disp:])
            with np.errstate(divide="ignore"):
                L[direct] = np.log(sign.astype(complex)) + logabs
    if not direct.all():
        L[~direct] = _log_det(A[~direct], n_disp, stiff)
    return L


def secant_det(A0: np.ndarray, A1: np.ndarray, p0: np.ndarray, p1: np.ndarray, n_disp: int,
               *, rtol: float | np.ndarray, index: np.ndarray | None = None, maxiter: int = 30,
               squared: bool = False, layout=None, stiff: tuple[int, int] | None = None,
               count: Evaluations | None = None):
    """Roots p of ``det D(A0 + p A1[index]) = 0`` from the starting pairs (p0, p1): the
    iterates of `roots.secant_log_batch` on `log_det_direct`, in one compiled call
    (`kernels.secant_expm`: no Python per iteration). A root for which Phi grows beyond
    GROWTH_MAX (a stiff A) is redone here on the scaled basis, as `log_det_direct` does;
    a ``stiff`` pair is split off in the kernel (`numerics.stiff`).

    A1 : (n, n), or a stack (m, n, n) picked by ``index`` (one per root; default 0).
    squared : the unknown is omega with ``p = Re(omega^2)`` (real A0, A1: in vacuo)
    layout : a `piecewise.Layout`: A0 (M, n, n) and A1 (M, n, n) or (m, M, n, n) are the
        node matrices of a chain (`piecewise.log_det_direct`)
    stiff : the (displacement, force) indices of a pair that may be stiff, or None (a
        uniform operator only)
    count : the `Evaluations` of the solve (every evaluation, compiled or not)
    rtol : the secant's relative tolerance (its last step), one or one per root
    Returns (roots, converged).
    """
    A1 = np.asarray(A1)
    A1 = A1[None] if A1.ndim == A0.ndim else A1
    p0, p1 = np.asarray(p0, dtype=complex), np.asarray(p1, dtype=complex)
    index = np.zeros(p0.size, dtype=int) if index is None else np.asarray(index)
    axes = (slice(None),) + (None,) * A0.ndim

    def logf(p, i):
        p = (p * p).real if squared else p
        return log_det_of(A0 + p[axes] * A1[index[i]], n_disp, layout, direct=True,
                          stiff=stiff, count=count)

    if secant_expm is None:  # numba missing (tested with the kernel switched off)
        return secant_log_batch(logf, p0, p1, rtol=rtol, maxiter=maxiter, indexed=True)
    chain = None if layout is None else (layout.kinds, layout.root, layout.tip)
    polynomial = None
    if chain is not None and squared and len(A1) < p0.size:  # roots share an operator
        polynomial = chain_polynomial(A0, A1, layout.kinds)
    p, status, n = secant_expm(A0, A1, index, p0, p1, n_disp, rtol, maxiter, GROWTH_MAX,
                               squared, chain=chain, stiff=kernel_args(stiff),
                               polynomial=polynomial)
    _count(count, n)
    conv = status == 1
    redo = np.flatnonzero(status == 2)
    if redo.size:
        def grown(p, i):
            return logf(p, redo[i])

        tol = np.broadcast_to(np.asarray(rtol, dtype=float), p0.shape)[redo]
        p[redo], conv[redo] = secant_log_batch(grown, p0[redo], p1[redo], rtol=tol,
                                               maxiter=maxiter, indexed=True)
    return p, conv


class Determinant:
    """``log det D(p)`` of one operator ``A(p) = A0 + p A1`` (`model.operator.Operator`).

    Counts its evaluations in ``count`` (its own `Evaluations` by default; ``n_det``).
    ``direct=True`` allows `log_det_direct` (continuation steps that need ~1e-9 only).
    An operator with a ``layout`` (not None) is a chain of pieces: `piecewise` evaluates it;
    a uniform one's ``stiff`` pair, if any, is split off (module docstring).
    """

    def __init__(self, op, *, direct: bool = False, count: Evaluations | None = None):
        self.op = op
        self.count = Evaluations() if count is None else count
        self.direct = direct
        self.layout = getattr(op, "layout", None)
        self.stiff = getattr(op, "stiff", None) if self.layout is None else None
        self._polynomial = None

    @property
    def n_det(self) -> int:
        return self.count.n

    def __call__(self, p: complex | np.ndarray) -> np.ndarray:
        if self.direct and self.layout is not None and secant_expm is not None:
            # a chain evaluated at many p: its exponents expanded in p once
            if self._polynomial is None:
                self._polynomial = piecewise.Polynomial(self.op.A0, self.op.A1, self.layout)
            _count(self.count, np.size(p))
            return self._polynomial.log_det(p)
        return log_det_of(self.op.matrix(p), self.op.n_disp, self.layout, direct=self.direct,
                          stiff=self.stiff, count=self.count)
