"""The solutions of a chain along the span (`numerics.piecewise`): the nontrivial ones at
roots of det D (mode shapes, `null_solutions`) and the one with given tip rows (`solve`,
on the scaled basis).

The null solutions take two paths, as the determinant does, chain by chain:

* **direct**, where the chain's transfer grows little (every factor ``expm(Omega_j)`` and
  every partial product ``expm(Omega_j) ... expm(Omega_1) R`` has entries of at most
  `SHAPES_GROWTH_MAX`): the root coefficients P are the null vector of the tip rows
  ``D = Y(1)[tip]`` (its smallest right singular vector), and the state at the inboard
  end of every piece is the partial product times P; inside a piece the state is
  ``expm(s Omega) Y(start)`` (CONSTANT) or a partial Magnus step marched from its
  inboard end (MAGNUS, `_march`). No eigen-decomposition: one ``expm`` per piece and per
  point.
* **scaled** elsewhere (a stiff chain: a warping boundary layer, stiff shear): the null vector of
  the scaled basis's banded matrix G (`piecewise.scaled_systems`), evaluated in each
  piece's own basis (`_evaluated`).

The two give the same solution to the digits the direct product keeps (at most
``log10 SHAPES_GROWTH_MAX`` lost: within 1e-10 on the bench's stepped and tapered wings
and on random chains of every kind of piece, tested). A station at a junction takes the
outboard piece, one at the tip the last finite piece (`Layout.locate`: a tip store's
inboard side), on both paths.
"""

from __future__ import annotations

import numpy as np

from .piecewise import (
    MAGNUS,
    MAGNUS_NODES,
    Layout,
    carried,
    expm_stack,
    exponents,
    magnus_interpolation,
    magnus_transfers,
    scaled_systems,
)

#: a MAGNUS piece is evaluated inside by a partial step marched from its inboard end when
#: no eigenvalue of its exponent has a real part above this (growth e^7 ~ 1e3 at most)
MARCH_MAX = 7.0
#: the largest entry of a chain's factors and partial products (its root columns of unit
#: norm) for which its solutions are formed directly: the digits it can lose, 6, leave a
#: mode shape to ~1e-10, far below what a modal basis needs (its crossings are solved on
#: the exact determinant) [-]
SHAPES_GROWTH_MAX = 1e6


def null_solutions(A: np.ndarray, layout: Layout, eta: np.ndarray) -> np.ndarray:
    """The nontrivial solutions Y (m, n, len(eta)) at roots of det D, for a stack of chains
    A (m, n_nodes, n, n), evaluated at every eta (each up to a factor): directly for the
    chains whose transfers grow little, on the scaled basis for the others (module
    docstring)."""
    A = np.asarray(A)
    eta = np.asarray(eta, dtype=float)
    Y, direct = _direct_null(A, layout, eta)
    if not direct.all():
        rest = np.flatnonzero(~direct)
        systems = scaled_systems(A[rest], layout)
        Y[rest] = _evaluated(systems, [s.null_vector() for s in systems], eta)
    return Y


def _direct_null(A: np.ndarray, layout: Layout, eta: np.ndarray):
    """(Y, direct): `null_solutions` from the products of the pieces' ``expm`` (module
    docstring) for the chains whose factors and partial products stay within
    SHAPES_GROWTH_MAX (``direct``, (m,)), Y of the others left unset."""
    m, n = A.shape[0], A.shape[-1]
    Om = exponents(A, layout)
    Y = np.empty((m, n, len(eta)), dtype=complex)
    with np.errstate(all="ignore"):  # a growing chain's products overflow: not used
        Phi = expm_stack(Om.reshape(-1, n, n), balanced=True).reshape(Om.shape)
        inboard, X, big = carried(Phi, layout.root)
    direct = big <= SHAPES_GROWTH_MAX  # False for nan
    q = np.flatnonzero(direct)
    if q.size == 0:
        return Y, direct
    P = np.linalg.svd(X[q][:, layout.tip, :])[2][..., -1, :].conj()  # (m, r)
    y0 = (inboard[q] @ P[:, None, :, None])[..., 0]  # (m, pieces, n) at each inboard end
    which, s = layout.locate(eta)
    piece = layout.finite[which]
    magnus = layout.kinds[piece] == MAGNUS
    at = np.flatnonzero(magnus)
    if at.size:
        nodes = A[q][:, layout.first_node[piece[at]][:, None] + np.arange(3)]
        ys = _march(nodes.reshape(-1, 3, n, n), y0[:, piece[at]].reshape(-1, n),
                    np.tile(s[at], q.size))
        Y[q[:, None], :, at[None, :]] = ys.reshape(q.size, at.size, n)
    at = np.flatnonzero(~magnus)
    if at.size:
        E = expm_stack((s[at][None, :, None, None] * Om[q][:, piece[at]]).reshape(-1, n, n),
                       balanced=True)
        ys = E.reshape(q.size, at.size, n, n) @ y0[:, piece[at], :, None]
        Y[q[:, None], :, at[None, :]] = ys[..., 0]
    return Y, direct


def solve(A: np.ndarray, layout: Layout, rhs: np.ndarray, eta: np.ndarray):
    """The solution of one chain A (n_nodes, n, n) with ``Y(1)[tip] = rhs`` (r,), evaluated
    at eta: (Y (n, len(eta)), 1-norm condition number estimate of G)."""
    (system,) = scaled_systems(np.asarray(A)[None], layout)
    b = np.zeros(system.ab.shape[1], dtype=complex)
    b[system.n * system.M:] = rhs
    x = system.solve(b)
    G = _dense(system)
    cond = float(np.linalg.cond(G, 1)) if system.info == 0 else np.inf
    return _evaluated([system], [x], np.asarray(eta, dtype=float))[0], cond


def _dense(system) -> np.ndarray:
    """G of a scaled-basis system as a dense matrix (from its band storage)."""
    size = system.ab.shape[1]
    G = np.zeros((size, size), dtype=complex)
    i, j = np.indices((size, size))
    band = (i - j <= system.kl) & (j - i <= system.ku)
    G[band] = system.ab[system.kl + system.ku + i[band] - j[band], j[band]]
    return G


def _evaluated(systems: list, xs: list[np.ndarray], eta: np.ndarray) -> list:
    """The solutions of scaled-basis systems of one layout (`piecewise.scaled_systems`),
    each at its solution x of G: Y (n, len(eta)) each.

    A MAGNUS step whose exponent grows by at most MARCH_MAX is marched from its inboard
    end (`_march`, the steps of all systems in one call); every other piece is its scaled
    basis (`piecewise.PieceBases.at`), the pieces of all systems with as many points together (each
    product the same as alone)."""
    first = systems[0]
    layout, n, r, M = first.layout, first.n, first.r, first.M
    which, s = layout.locate(eta)
    C = np.stack([x[r:].reshape(M, n) for x in xs])  # the coefficients c_k of every piece
    Y = np.empty((len(systems), n, len(eta)), dtype=complex)
    magnus = layout.kinds[first.finite] == MAGNUS
    marched = np.array([magnus & (system.basis.growth() <= MARCH_MAX) for system in systems])
    schur = np.zeros_like(marched)
    for q, system in enumerate(systems):
        schur[q, list(system.basis.schur)] = True
    w = np.stack([system.basis.w for system in systems])
    V = np.stack([system.basis.V for system in systems])
    order = np.argsort(which, kind="stable")  # piece by piece, in the order of eta
    pieces, start, counts = np.unique(which[order], return_index=True, return_counts=True)
    for p in np.unique(counts):
        ks = pieces[counts == p]
        at = order[start[counts == p][:, None] + np.arange(p)]  # (K, p) points of each
        q, i = np.nonzero(~marched[:, ks] & ~schur[:, ks])  # the pieces (q, ks[i])
        k = ks[i]
        wk = w[q, k]
        ref = np.where(wk.real > 0, 1.0, 0.0)
        E = C[q, k][:, :, None] * np.exp(wk[:, :, None] * (s[at[i]][:, None, :]
                                                           - ref[:, :, None]))
        Y[q[:, None], :, at[i]] = np.swapaxes(V[q, k] @ E, 1, 2)  # (K, p, n)
    for q, system in enumerate(systems):
        for k in system.basis.schur:
            if not marched[q, k]:
                at = np.flatnonzero(which == k)
                Y[q][:, at] = system.basis.at(k, C[q, k], s[at])
    jobs = []  # (system, points, node matrices, inboard states) of the marched steps
    for q, system in enumerate(systems):
        at = order[marched[q, which[order]]]
        if at.size:
            ks = which[at]
            steps, where = np.unique(ks, return_inverse=True)
            nodes = system.A[layout.first_node[first.finite[ks]][:, None] + np.arange(3)]
            y0 = (system.basis.inboard[steps] @ C[q, steps][:, :, None])[:, :, 0]
            jobs.append((q, at, nodes, y0[where.ravel()]))
    if jobs:
        marched_y = _march(np.concatenate([job[2] for job in jobs]),
                           np.concatenate([job[3] for job in jobs]),
                           np.concatenate([s[job[1]] for job in jobs]))
        done = 0
        for q, at, _, _ in jobs:
            Y[q][:, at] = marched_y[done:done + len(at)].T
            done += len(at)
    return list(Y)


def _march(nodes: np.ndarray, y0: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Y (m, n) at the fractions s (m,) of MAGNUS steps, each from its node matrices
    (m, 3, n, n) and inboard state y0 (m, n): the Magnus step over [0, s], with A at its
    Gauss nodes from the quadratic through the step's three (all points at once)."""
    # the weights L[m, g, a] of the step's node a at the sub-step's Gauss node g
    L = magnus_interpolation(s[:, None] * MAGNUS_NODES[None, :])
    sub = s[:, None, None, None] * np.einsum("mga,maij->mgij", L, nodes)
    return np.einsum("mij,mj->mi", magnus_transfers(sub), y0)
