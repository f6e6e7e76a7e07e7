"""The first-order ODE operator ``Y' = A(p) Y`` of the uniform wing (docs/theory.md
sections 5.3-5.5).

State, in the order used everywhere (WR, 8 entries; FW drops phi and B_w, 6 entries)::

    Y = [h, theta, psi, phi | N, T, M_b, B_w]
         displacements        conjugate forces (T = M_tau - M_w + e N, the total torque)

Root (y = 0): the displacements vanish; tip (y = l): the forces vanish.

The constitutive relations are written in *mixed* form: bending block as stiffness,
transverse shear as compliance (``gamma = F [N, M_w]``). The classical section (R = 0,
F = 0) is then not a singular limit but the same equations with ``gamma = gamma_w = 0``,
which is the constrained classical system exactly; ``R -> 0+`` approaches it continuously.

The operator is affine in one scalar parameter ``p`` (the eigenvalue of each problem):
``A(p) = A0 + p A1``, where ``A1`` holds the inertia and aerodynamic terms of the two
equilibrium rows (N' and T'):

* natural modes: ``p = omega^2`` and A1 from the mass operator alone;
* flutter at fixed reduced frequency k: ``p = omega^2 / (1 + i g)`` and A1 from mass plus
  the aerodynamic mass operator ``A(k)`` (docs/theory.md section 4.2);
* divergence: ``p = q_n`` and A1 from the static aerodynamic rows.

Everything is nondimensional inside: ``eta = y/l`` and ``Y = S Y~`` with
``S = diag(l, 1, 1, 1/l | C_kk/l^2, C_kk/l, C_kk/l, C_kk)``, so that results do not
depend on the units the wing was given in.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..caches import OPERATOR_FACTORY, SECTION_FACTORY
from ..numerics.piecewise import POINT, along_span
from ..numerics.stiff import is_stiff
from .wing import Wing

#: state indices of the warping pair (phi, B_w) of the WR state: ``phi' = B_w / EGamma +
#: ...``, ``B_w' = GJ phi + ...`` (`derivative_map`), the boundary layer of a small EGamma
WARPING_PAIR = (3, 7)


@dataclass(frozen=True, eq=False)
class Operator:
    """``dY~/d eta = (A0 + p A1) Y~`` on eta in [0, 1] (docs/theory.md sections 5.4-5.5).

    A0, A1 : (n, n) nondimensional matrices (A1 per unit of the physical parameter p)
    n_disp : n/2, the number of displacements (4 WR, 3 FW)
    scale : the diagonal S with Y = S Y~ [SI units of each entry]
    observe : (4, n) map Y~ -> [h, theta, h_y, theta_y] in SI ([m, rad, -, rad/m])
    layout : None for the uniform clamped cantilever; for a span-varying wing the chain of
        pieces (`aeroflut.numerics.piecewise.Layout`, built by `aeroflut.model.span`):
        then A0, A1 (M, n, n) are the node matrices of the pieces and observe (M, 4, n)
        maps each node's state
    stiff : the warping pair (phi, B_w) of WR, `WARPING_PAIR`, where it is stiff, else None
        (FW, or a warping stiffness that is not small): its block has eigenvalues
        ``+-l (GJ/EGamma)^(1/2)``, a boundary layer that the determinant splits off exactly
        (`numerics.stiff`). A1 never acts on the pair (only on the N' and T' rows), so one
        test on A0 decides for every p.
    """

    A0: np.ndarray
    A1: np.ndarray
    n_disp: int
    scale: np.ndarray
    observe: np.ndarray
    layout: Any = None
    stiff: tuple[int, int] | None = None

    def matrix(self, p: complex | np.ndarray) -> np.ndarray:
        """A(p) for a scalar or an array of parameters (stacked on the leading axes)."""
        p = np.asarray(p)
        if self.layout is not None:
            return self.A0 + p[..., None, None, None] * self.A1
        return self.A0 + p[..., None, None] * self.A1


def derivative_map(wing: Wing) -> np.ndarray:
    """The structural relations solved for the unknown derivatives (docs/theory.md sections 2.4
    and 5.3).

    Returns G (6, n) in SI with ``X = G Y`` where, for WR,
    ``X = [h', theta', psi', phi', M_tau, M_w]`` and ``Y = [h, theta, psi, phi, N, T, M_b, B_w]``,
    and for FW ``X = [h', theta', psi', phi, M_tau, M_w]``, ``Y = [h, theta, psi, N, T, M_b]``
    (phi is algebraic in FW: its equation is ``M_tau + M_w = 0``).

    Equations: ``gamma = psi + h' + e theta' = F00 N + F01 M_w``,
    ``gamma_w = phi - theta' = F10 N + F11 M_w``, ``[M_b, M_tau, B_w] = Cb [psi', theta' + phi,
    delta_1 phi']``, ``T = M_tau - M_w + e N``.
    """
    st = wing.stiffness
    cb, f, e = st.bending, st.shear_compliance, st.offset
    P = np.zeros((6, 6))
    if st.restrained:
        n = 8
        Q = np.zeros((6, n))
        _, _, ip, ipf, iN, iT, iM, iB = range(8)  # h, theta, psi, phi | N, T, M_b, B_w
        # unknowns: 0 h', 1 th', 2 psi', 3 phi', 4 Mtau, 5 Mw
        P[0, [0, 1, 5]] = [1, e, -f[0, 1]]
        Q[0, ip], Q[0, iN] = -1, f[0, 0]
        P[1, [1, 5]] = [-1, -f[1, 1]]
        Q[1, ipf], Q[1, iN] = -1, f[1, 0]
        for row, force in ((2, iM), (3, None), (4, iB)):
            r = row - 2
            P[row, [2, 1, 3]] = [cb[r, 0], cb[r, 1], cb[r, 2]]
            Q[row, ipf] = -cb[r, 1]
            if force is not None:
                Q[row, force] = 1
        P[3, 4] = -1
        P[5, [4, 5]] = [1, -1]
        Q[5, iT], Q[5, iN] = 1, -e
    else:
        n = 6
        Q = np.zeros((6, n))
        _, _, ip, iN, iT, iM = range(6)  # the state: h, theta, psi | N, T, M_b
        # unknowns: 0 h', 1 th', 2 psi', 3 phi, 4 Mtau, 5 Mw
        P[0, [0, 1, 5]] = [1, e, -f[0, 1]]
        Q[0, ip], Q[0, iN] = -1, f[0, 0]
        P[1, [1, 3, 5]] = [-1, 1, -f[1, 1]]
        Q[1, iN] = f[1, 0]
        P[2, [2, 1, 3]] = [cb[0, 0], cb[0, 1], cb[0, 1]]
        Q[2, iM] = 1
        P[3, [2, 1, 3, 4]] = [cb[1, 0], cb[1, 1], cb[1, 1], -1]
        P[4, [4, 5]] = [1, 1]
        P[5, [4, 5]] = [1, -1]
        Q[5, iT], Q[5, iN] = 1, -e
    return np.linalg.solve(P, Q)


def state_scale(wing: Wing) -> np.ndarray:
    """The diagonal S of ``Y = S Y~`` [SI units of each state entry]."""
    l, ckk = wing.semispan, wing.stiffness.bending_stiffness
    disp, force = [l, 1.0, 1.0], [ckk / l**2, ckk / l, ckk / l]
    if wing.restrained:  # phi [rad/m] and B_w [N m^2]
        disp, force = disp + [1 / l], force + [ckk]
    return np.array(disp + force)


def mass_rows(wing: Wing) -> np.ndarray:
    """Inertia operator: ``[inertia force, inertia torque] = -omega^2 Ms @ [h, theta, h_y,
    theta_y]`` with ``Ms = [[m, -S_alpha, 0, 0], [-S_alpha, I_alpha, 0, 0]]`` (docs/theory.md
    sections 3 and 5.5)."""
    return inertia_rows(wing.mass, wing.static_moment, wing.pitch_inertia)


def inertia_rows(mass: float, static_moment: float, pitch_inertia: float) -> np.ndarray:
    """``Ms = [[m, -S, 0, 0], [-S, I, 0, 0]]`` of a mass m with static moment S (centre of
    mass aft of the pitch axis positive) and pitch inertia I about the axis: per unit span
    for the wing [kg/m, kg, kg m], or of a concentrated store [kg, kg m, kg m^2], whose
    inertia forces jump the shear force and the torque at its station by
    ``-omega^2 Ms @ [h, theta, h_y, theta_y]``."""
    s = static_moment
    return np.array([[mass, -s, 0, 0], [-s, pitch_inertia, 0, 0]], dtype=float)


def root_states(wing: Wing, scale: np.ndarray) -> np.ndarray:
    """The admissible root states ``Y~(0) = R P`` (n, n_disp), unit columns (docs/theory.md
    sections 5.2 and 5.7).

    Clamped (``wing.root`` None, or a rigid spring): the displacement of a pair vanishes
    and its force is free. A rotational spring k on the twist (``T(0) = k_t theta(0)``) or
    on the bending rotation (``M_b(0) = k_b psi(0)``), the boundary terms of Hamilton's
    principle with the spring energy ``k theta(0)^2 / 2``: the displacement is free and
    the force follows, column ``(e_d / S_d + k e_f / S_f)`` normalised; k = 0 is the free
    rotation. The plunge h and the warping phi (WR) stay clamped.
    """
    n = len(scale)
    nd = n // 2
    R = np.zeros((n, nd))
    R[np.arange(nd, n), np.arange(nd)] = 1.0
    root = wing.root
    for i, k in ((1, None if root is None else root.torsion),
                 (2, None if root is None else root.bending)):
        if k is not None:
            col = np.zeros(n)
            col[i], col[nd + i] = 1 / scale[i], k / scale[nd + i]
            R[:, i] = col / np.linalg.norm(col)
    return R


class OperatorFactory:
    """``A(p) = A0 + p A1`` of one wing for any load operator (docs/theory.md section 5.5).

    The structure (A0, the observation of ``w = [h, theta, h_y, theta_y]``) is built once;
    the load rows enter A1 linearly, ``A1 = E @ load_rows @ observe`` (E places them in
    the N' and T' rows), so a new k costs one small product.

    ``scale`` overrides the wing's own S: the sections of a span-varying wing share the
    wing's S, so that continuity of Y at their junctions is continuity of Y~.
    """

    #: the uniform clamped cantilever (`Operator.layout`)
    layout = None

    def __init__(self, wing: Wing, scale: np.ndarray | None = None):
        G = derivative_map(wing)
        n = G.shape[1]
        nd = n // 2
        A0 = np.zeros((n, n))
        # displacement rows: h', theta', psi' (and phi' for WR) from the structural relations
        A0[:nd] = G[:nd]
        # equilibrium: M_b' = N; B_w' = M_tau + M_w (WR); N', T' carry only p-terms
        A0[nd + 2, nd] = 1.0
        if wing.restrained:
            A0[nd + 3] = G[4] + G[5]
        observe = np.zeros((4, n))
        observe[0, 0], observe[1, 1] = 1.0, 1.0
        observe[2], observe[3] = G[0], G[1]
        S = state_scale(wing) if scale is None else scale
        l = wing.semispan
        # nondimensionalise: dY~/d eta = l S^-1 A S Y~
        self.A0 = l * (A0 * S[None, :]) / S[:, None]
        self.observe = observe * S[None, :]
        self.E = np.zeros((n, 2))
        self.E[nd, 0], self.E[nd + 1, 1] = -l / S[nd], -l / S[nd + 1]
        self.n_disp, self.scale = nd, S
        stiff = wing.restrained and is_stiff(self.A0, WARPING_PAIR)
        self.stiff = WARPING_PAIR if stiff else None

    def __call__(self, load_rows: np.ndarray) -> Operator:
        """The operator whose p-term is ``N' = -p load_rows[0] @ w``, ``T' = -p load_rows[1]
        @ w``: `mass_rows` (+ `aero.harmonic_load_rows`) for dynamics,
        `aero.static_load_rows` for divergence."""
        return Operator(A0=self.A0, A1=self.p_term(load_rows), n_disp=self.n_disp,
                        scale=self.scale, observe=self.observe, stiff=self.stiff)

    def p_term(self, load_rows: np.ndarray) -> np.ndarray:
        """``A1`` of `__call__` for load rows (..., 2, 4) (stacked: several k at once)."""
        return self.E @ load_rows @ self.observe


def uniform_factory(wing: Wing) -> OperatorFactory:
    """`OperatorFactory` of the wing, reused while the same wing object is asked again
    (`caches.OPERATOR_FACTORY`: a sweep point builds the in-vacuo, the flutter and the
    static operators of one wing; wings are frozen, the factory's arrays read-only)."""
    factory = OPERATOR_FACTORY.get(wing)
    if factory is None:
        factory = OperatorFactory(wing)
        for a in (factory.A0, factory.observe, factory.E, factory.scale):
            a.setflags(write=False)
        OPERATOR_FACTORY.put(wing, factory)
    return factory


def structure_key(wing: Wing, scale: np.ndarray) -> tuple:
    """Everything `OperatorFactory` reads of a wing on the state scale ``scale``: the
    sectional stiffness (`derivative_map`), the semispan and the scale (a cache key: two
    sections with equal keys have the same factory, whatever their inertia and chord)."""
    st = wing.stiffness
    return (st.bending.tobytes(), st.shear_compliance.tobytes(), float(st.offset),
            bool(st.restrained), float(wing.semispan), np.asarray(scale).tobytes())


def section_factory(wing: Wing, scale: np.ndarray) -> OperatorFactory:
    """`OperatorFactory` of a section of a span-varying wing on the wing's state scale,
    shared by every section with the same structure (`structure_key`,
    `caches.SECTION_FACTORY`: the sections at the same stations of the wings of a sweep
    that does not change their stiffness; the factory's arrays read-only)."""
    key = structure_key(wing, scale)
    factory = SECTION_FACTORY.get(key)
    if factory is None:
        factory = OperatorFactory(wing, scale=scale)
        for a in (factory.A0, factory.observe, factory.E, factory.scale):
            a.setflags(write=False)
        SECTION_FACTORY.put(key, factory)
    return factory


def build_operator(wing: Wing, load_rows: np.ndarray) -> Operator:
    """Assemble ``A(p) = A0 + p A1`` (docs/theory.md section 5.5); see `OperatorFactory`."""
    return uniform_factory(wing)(load_rows)


def operator_change(a: Operator, b: Operator) -> float:
    """Relative change from operator a to b [-]: the larger Frobenius-norm change of A0
    and of A1 (inf for different state layouts, FW and WR). Two chains of different
    pieces (a varying segment cut into another number of Magnus steps, as a taper's
    chain is where the sweep moves its n-th frequency) are compared on their operators
    along the span (`_chain_change`)."""
    if a.A0.shape != b.A0.shape:
        return _chain_change(a, b)
    return max(np.linalg.norm(b.A0 - a.A0) / np.linalg.norm(a.A0),
               np.linalg.norm(b.A1 - a.A1) / np.linalg.norm(a.A1))


def _chain_change(a: Operator, b: Operator) -> float:
    """`operator_change` of two chains of different pieces [-]: the Frobenius-norm change
    of ``A0(eta)`` and of ``A1(eta)`` over the nodes of both chains (each chain's operator
    at a point: its piece's, constant on a uniform piece, the quadratic through the three
    Gauss nodes on a Magnus step), the stores' transfers included; inf unless both are
    chains of the same state, root and tip, with their stores (POINT pieces) at the same
    stations."""
    la, lb = a.layout, b.layout
    if (la is None or lb is None or a.A0.shape[1:] != b.A0.shape[1:]
            or not (np.array_equal(la.root, lb.root) and np.array_equal(la.tip, lb.tip))):
        return np.inf
    pa, pb = la.kinds == POINT, lb.kinds == POINT
    if np.count_nonzero(pa) != np.count_nonzero(pb) or not np.array_equal(
            la.ends[:-1][pa], lb.ends[:-1][pb]):
        return np.inf
    eta = np.union1d(la.node_positions(), lb.node_positions())
    change = 0.0
    for pair in ((a.A0, b.A0), (a.A1, b.A1)):
        xa, xb = (np.concatenate([along_span(A, op.layout, eta),
                                  A[op.layout.first_node[op.layout.kinds == POINT]]])
                  for A, op in zip(pair, (a, b), strict=True))
        change = max(change, np.linalg.norm(xb - xa) / np.linalg.norm(xa))
    return float(change)
