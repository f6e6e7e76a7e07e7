"""The wing reduced to its exact in-vacuo modes: generalized M, K and Q(k).

Used by the p-k baseline (`aeroflut.solvers.pk`) and by the modal search of
`aeroflut.solvers.flutter` (``analysis.search: modal``), which locates crossings on the
modal V-g branches and then solves each one on the exact determinant. The modes are the
exact null solutions of the cantilever determinant (no assumed shapes); the aerodynamic
matrices project the same strip loads as the exact solver (docs/theory.md section 4.2) on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..aero.theory import AerodynamicTheory
from ..caches import MODAL_MODELS, QUADRATURES, memoized
from ..errors import SolverError
from ..io.problem import Problem
from ..model.planform import Planform, wing_planform
from ..model.span import span_factory
from ..model.wing import Wing
from ..numerics.determinant import null_solutions
from ..numerics.kernels import eig
from ..numerics.piecewise import MAGNUS, MAGNUS_NODES, MAGNUS_WEIGHTS, POINT
from .modes import ModesResult, modal_operator, natural_frequencies, refuse_rigid_body

#: Gauss-Legendre points along the span for the generalized matrices (exact modes are smooth)
N_QUAD = 64


@dataclass(frozen=True, eq=False)
class ModalModel:
    """The wing reduced to its first N exact in-vacuo modes (generalized matrices).

    frequencies : natural frequencies omega_i [rad/s] (N,)
    mass : generalized mass M (N, N); modes are scaled to ``M_ii = 1`` [kg m^2 / q^2]
    stiffness : generalized stiffness ``K = diag(omega_i^2 M_ii)`` (N, N)
    y, weights : quadrature nodes and weights along the span [m]
    shapes : (N, 4, n_quad) ``[h, theta, h_y, theta_y]`` of each mode at the nodes (SI)
    orthogonality : ``max |M_ij| / sqrt(M_ii M_jj)``, i != j [-] (0 for exact modes)
    n_det : determinant evaluations spent on the natural frequencies [-]
    verified : the natural frequencies are certified (`ModesResult.verified`)
    """

    frequencies: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    y: np.ndarray
    weights: np.ndarray
    shapes: np.ndarray
    orthogonality: float
    n_det: int
    semichord: float
    elastic_axis: float
    sweep: float
    density: float
    verified: bool
    theory: AerodynamicTheory
    #: the shape integrals projection[r, c, i, j] = int u_r,i w_c,j dy with the virtual
    #: displacements u = [h, theta] (the virtual work of local loads)
    projection: np.ndarray = field(repr=False)
    #: a span-varying wing: (semichords (G,) [m], elastic axes (G,) [-], lift-curve slopes
    #: c_l_alpha (G,) [1/rad], aerodynamic centres a_c (G,) [-]) of its strip sections (the
    #: last two NaN where a section has none of its own: the theory's), and projection
    #: (G, 2, 4, N, N) the integrals over each (complex: Q is one complex product;
    #: semichord is the reference b)
    groups: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    #: the wing's planform (`model.planform.Planform`), for a lifting-surface theory's mesh
    planform: Planform | None = None

    @property
    def n_modes(self) -> int:
        return len(self.frequencies)

    def aero_mass(self, k: float | np.ndarray) -> np.ndarray:
        """Generalized aerodynamic mass Q(k) (..., N, N) [kg m^2 / q^2]: the modal harmonic
        force is ``omega^2 Q(k) q`` (the theory's generalised forces on these modes,
        docs/theory.md sections 4.6 and 6.3)."""
        return self.theory.generalized_forces(self, k, self.sweep, self.density)

    def aero_stiffness(self) -> np.ndarray:
        """Generalized static aerodynamic stiffness Q_s (N, N) per unit q_n [N m / q^2 /
        Pa]: the modal static force is ``q_n Q_s q`` (the theory's static generalised
        forces, the modal divergence's ``K q = q_n Q_s q``)."""
        return self.theory.static_generalized_forces(self, self.sweep)

    def harmonic_eigenvalues(self, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The modal V-g (k-method) problem ``K q = p (M + Q(k)) q`` at each k (n_k,).

        ``p = omega^2 / (1 + i g)`` [rad^2/s^2] as in the exact harmonic problem (docs/theory.md
        section 6.2) projected on the modes (section 6.3). Returns p (n_k, N) and the eigenvectors
        (n_k, N, N) (columns, unit norm), in no particular order.
        """
        B = self.mass + self.aero_mass(np.asarray(k, dtype=float))
        # K is diagonal: with D = K^(-1/2), B q = (1/p) K q is the standard problem
        # (D B D) r = (1/p) r, r = q / D, without a solve and nearly symmetric (M = I)
        d = 1 / np.sqrt(np.diag(self.stiffness))
        mu, R = eig(B * d[:, None] * d[None, :])
        X = R * d[:, None]
        return 1 / mu, X / np.linalg.norm(X, axis=-2, keepdims=True)


@memoized(maxsize=8)
def _gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


def modal_model(problem: Problem, n_modes: int = 8, *, n_quad: int = N_QUAD,
                modes: ModesResult | None = None) -> ModalModel:
    """The first ``n_modes`` exact in-vacuo modes of the problem's wing and the
    generalized M, K, Q(k) (Q of the problem's theory in its flight condition).

    Mode shapes are the exact null solutions of the cantilever determinant at the natural
    frequencies (`modes.natural_frequencies`, or ``modes`` if given), evaluated at
    ``n_quad`` Gauss-Legendre points; each is made real (its phase is arbitrary) and scaled
    to unit generalized mass.
    """
    wing = problem.wing
    refuse_rigid_body(wing, "the modal model")  # a spring of 0, before any work
    modes = natural_frequencies(problem, n_modes) if modes is None else modes
    refuse_rigid_body(wing, "the modal model", modes)
    if not modes.success:
        raise SolverError(f"modal model: natural frequencies failed: {modes.message}")
    omega = np.array(modes.frequencies[:n_modes])
    op = modal_operator(wing, problem.analysis.n_modes)
    l, b = wing.semispan, wing.semichord
    m, sa, ia = wing.mass, wing.static_moment, wing.pitch_inertia
    # the shapes and matrices depend on the structure only: a sweep over aerodynamic data
    # (sweep angle, density, pitch axis) reuses them
    own = np.array(wing.strip_aero)  # a uniform wing's own c_l_alpha and a_c (Python)
    key = (op.A0.tobytes(), op.A1.tobytes(), omega.tobytes(), n_quad, l, b, m, sa, ia,
           own.tobytes())
    aero = {"n_det": modes.n_det, "verified": modes.verified,
            "elastic_axis": wing.elastic_axis, "sweep": wing.sweep,
            "density": problem.flight.density, "theory": problem.theory,
            "planform": wing_planform(wing)}
    if op.layout is not None:  # a chain of pieces: quadrature piece by piece
        return _span_model(wing, op, omega, n_quad, aero, problem.analysis.n_modes)
    hit = MODAL_MODELS.get(key)
    if hit is not None:
        return replace(hit, **aero)
    x, wq = _gauss_legendre(n_quad)
    eta = (x + 1) / 2
    y, weights = l * eta, l * wq / 2
    S = np.einsum("rs,mse->mre", op.observe, null_solutions(op.matrix(omega**2), op.n_disp,
                                                            eta, stiff=op.stiff))
    shapes = _real_shapes(S, b)
    nm, nq = len(omega), len(weights)
    # every shape integral at once: proj[r, c, i, j] = int u_r,i w_c,j dy with the
    # virtual displacements u = [h, theta] (one matrix product over the nodes)
    u = shapes[:, :2] * weights  # (N, 2, nq)
    proj = (u.reshape(2 * nm, nq) @ shapes.reshape(4 * nm, nq).T).reshape(nm, 2, nm, 4)
    proj = proj.transpose(1, 3, 0, 2)
    M = m * proj[0, 0] - sa * (proj[0, 1] + proj[1, 0]) + ia * proj[1, 1]
    groups = None
    if not np.isnan(own).all():  # one strip group of its own aerodynamics
        groups = tuple(np.array([v]) for v in (b, wing.elastic_axis, *own))
        proj = proj[None]
    model = _model(omega, M, shapes, proj, y, weights, b, aero, groups=groups)
    MODAL_MODELS.put(key, model)
    return model


def _real_shapes(S: np.ndarray, b: float) -> np.ndarray:
    """The mode shapes S (N, 4, nq) made real: each is real up to a complex factor, so it
    is divided by its largest displacement entry (h or b theta)."""
    disp = np.concatenate([S[:, 0], S[:, 1] * b], axis=1)
    S = S / np.take_along_axis(disp, np.argmax(np.abs(disp), axis=1)[:, None], axis=1)[..., None]
    imag = np.maximum(np.abs(S[:, 0].imag).max(axis=1), b * np.abs(S[:, 1].imag).max(axis=1))
    if np.any(imag > 1e-6):
        i = int(np.argmax(imag > 1e-6))
        raise SolverError(f"modal model: in-vacuo mode {i + 1} is not real (not a mode?)")
    return S.real


def _model(omega, M, shapes, proj, y, weights, b, aero, groups=None) -> ModalModel:
    """The `ModalModel` with modes scaled to unit generalized mass."""
    nm = len(omega)
    scale = 1 / np.sqrt(np.diag(M))
    shapes = shapes * scale[:, None, None]
    proj = np.ascontiguousarray(proj * np.outer(scale, scale))
    if groups is not None:  # its Q(k) is one complex product (a mixed one is slow)
        proj = proj.astype(complex)
    M = M * np.outer(scale, scale)
    d = np.sqrt(np.diag(M))
    off = np.abs(M / np.outer(d, d) - np.eye(nm))
    K = np.diag(omega**2 * np.diag(M))
    for a in (omega, M, K, y, weights, shapes, proj):
        a.setflags(write=False)  # shared by every model taken from the cache
    return ModalModel(
        frequencies=omega, mass=M, stiffness=K, y=y, weights=weights, shapes=shapes,
        orthogonality=float(off.max()), semichord=b, projection=proj, groups=groups, **aero)


#: Gauss-Legendre points per unit eta on a uniform piece of a span-varying wing, and the
#: fewest per piece (a MAGNUS step uses its own three Gauss nodes) [-]
N_QUAD_MIN = 8
#: Chebyshev points of the strip loads along a run of Magnus steps (a varying segment) [-]
AERO_POINTS = 12


def _strip_groups(layout, piece_of: np.ndarray, eta: np.ndarray, strips: np.ndarray,
                  breaks: np.ndarray = ()):
    """The strip sections of the aerodynamic projection and each quadrature point's share
    of them: (groups (G, 4) of `model.span.strip_data`, [semichord, elastic axis,
    c_l_alpha, a_c] with NaN for the theory's own, share (nq, G)).

    A uniform piece loads its points with its own strip (equal strips are one group).
    Along a run of Magnus steps the strips vary smoothly: the loads are interpolated
    between AERO_POINTS Chebyshev-Lobatto points of the run (their data from a quadratic
    fit of the nodes', exact for the linear ones of a segment), so that Q(k) costs as many
    strip evaluations per run, not three per step. A run also ends at the stations
    ``breaks`` (eta, the segment ends where some section has its own aerodynamics: the
    strip data may step there).
    """
    magnus = layout.kinds[piece_of] == MAGNUS
    # NaN (the theory's own) as +inf, so that equal strips compare equal
    filled = np.where(np.isnan(strips), np.inf, strips)
    constant, where = np.unique(filled[~magnus], axis=0, return_inverse=True)
    groups = [np.where(np.isinf(constant), np.nan, constant)]
    share = np.zeros((len(eta), len(constant)))
    share[np.flatnonzero(~magnus), where.ravel()] = 1.0
    starts = magnus & ~np.concatenate([[False], magnus[:-1]])
    new_piece = np.concatenate([[False], piece_of[1:] != piece_of[:-1]])
    starts |= magnus & new_piece & np.isin(layout.ends[piece_of], breaks)
    run = np.cumsum(starts) * magnus
    for r in range(1, run.max(initial=0) + 1):
        q = np.flatnonzero(run == r)
        j0, j1 = piece_of[q[0]], piece_of[q[-1]]
        e0, e1 = layout.ends[j0], layout.ends[j1 + 1]
        c = np.arange(AERO_POINTS)
        x = e0 + (1 - np.cos(np.pi * c / (AERO_POINTS - 1))) / 2 * (e1 - e0)
        fit = [np.polynomial.polynomial.polyfit(eta[q], strips[q, i], 2)
               if np.isfinite(strips[q, i]).all() else None for i in range(strips.shape[1])]
        groups.append(np.stack([np.full(len(x), np.nan) if f is None
                                else np.polynomial.polynomial.polyval(x, f) for f in fit],
                               axis=1))
        # barycentric Lagrange weights of the Chebyshev-Lobatto points at the nodes
        w = (-1.0) ** c
        w[[0, -1]] /= 2
        d = eta[q][:, None] - x[None, :]
        basis = w / d
        part = np.zeros((len(eta), AERO_POINTS))
        part[q] = basis / basis.sum(axis=1, keepdims=True)
        share = np.concatenate([share, part], axis=1)
    return np.concatenate(groups), share


def _span_quadrature(layout, n_quad: int, l: float, strips: np.ndarray, breaks: np.ndarray):
    """The quadrature of `_span_model` along a chain and its strips: (eta, weights [m],
    node of each point, stores (eta, node), strip groups and shares, `_strip_groups`),
    kept by the layout, the strips' data and the runs' ``breaks`` (`caches.QUADRATURES`:
    the points of a sweep that keep a chain's cuts and strips, over its inertia say,
    share it)."""
    key = (layout.key(), n_quad, l, strips.tobytes(), breaks.tobytes())
    hit = QUADRATURES.get(key)
    if hit is not None:
        return hit
    eta, weights, node_of, piece_of = [], [], [], []  # quadrature points, weights [m]
    stores = []  # (eta, node) of each store
    for j, kind in enumerate(layout.kinds):
        i0, e0, e1 = layout.first_node[j], layout.ends[j], layout.ends[j + 1]
        if kind == POINT:
            stores.append((e0, i0))
            continue
        if kind == MAGNUS:
            x, wq, at = 2 * MAGNUS_NODES - 1, MAGNUS_WEIGHTS, i0 + np.arange(3)
        else:
            x, wq = _gauss_legendre(max(N_QUAD_MIN, int(np.ceil(n_quad * (e1 - e0)))))
            at = np.full(len(x), i0)
        eta += list(e0 + (x + 1) / 2 * (e1 - e0))
        weights += list(l * (e1 - e0) * wq / 2)
        node_of += list(at)
        piece_of += [j] * len(x)
    eta, weights, node_of = np.array(eta), np.array(weights), np.array(node_of, dtype=int)
    groups, share = _strip_groups(layout, np.array(piece_of), eta, strips[node_of], breaks)
    for a in (eta, weights, node_of, groups, share):
        a.setflags(write=False)
    found = (eta, weights, node_of, tuple(stores), groups, share)
    QUADRATURES.put(key, found)
    return found


def _span_model(wing: Wing, op, omega: np.ndarray, n_quad: int, aero: dict,
                n_chain: int) -> ModalModel:
    """`modal_model` of a span-varying wing: Gauss quadrature over every piece (the three
    Gauss nodes of each Magnus step, where the sections are known), every node with its
    own section's inertia (`operator.mass_rows`) and strips, the stores' inertia
    (`operator.inertia_rows`, and ``J_b psi^2`` of their rotary inertia in bending) at
    their stations in the generalized mass; n_chain: the
    modes its chain resolves (`model.span.span_factory`)."""
    factory = span_factory(wing, n_chain)
    layout, nodes, l = op.layout, factory.nodes, wing.semispan
    strips = factory.strips
    key = (op.A0.tobytes(), op.A1.tobytes(), layout.key(), omega.tobytes(), n_quad,
           strips.tobytes())
    hit = MODAL_MODELS.get(key)
    if hit is not None:
        return replace(hit, **aero)
    own = not np.isnan(strips[:, 2:]).all()  # some section has its own aerodynamics
    breaks = np.cumsum([s.length for s in wing.segments])[:-1] / l if own else np.empty(0)
    eta, weights, node_of, stores, groups, share = _span_quadrature(layout, n_quad, l,
                                                                    strips, breaks)
    at_stores = np.array([e for e, _ in stores])
    Y = null_solutions(op.matrix(omega**2), op.n_disp, np.concatenate([eta, at_stores]),
                       layout)
    observe = factory.observe[np.concatenate([node_of, [i for _, i in stores]]).astype(int)]
    S = np.einsum("qrs,msq->mrq", observe, Y)
    # the bending slope psi rides along (row 4), for the stores' rotary inertia
    S = np.concatenate([S, Y[:, 2:3] * op.scale[2]], axis=1)
    shapes_all = _real_shapes(S, wing.semichord)
    psi_store = shapes_all[:, 4, len(eta):]
    shapes_all = shapes_all[:, :4]
    shapes, at_store = shapes_all[..., :len(eta)], shapes_all[..., len(eta):]
    rows = factory.mass_rows()
    u = shapes[:, :2]  # virtual displacements [h, theta] (N, 2, nq)
    # M_ij = sum_q w_q u_i(q) . R_q u_j(q) and the projections below as matrix products:
    # an einsum of three or four operands sums over all their indices in one loop
    nm, nq = u.shape[0], u.shape[2]
    Ru = np.einsum("qrc,jcq->jrq", rows[node_of][:, :, :2], u)
    M = (u * weights).reshape(nm, 2 * nq) @ Ru.reshape(nm, 2 * nq).T
    for k, (_, i) in enumerate(stores):
        us = at_store[:, :2, k]
        M = M + us @ rows[i][:, :2] @ us.T
        j_b = nodes[i].section.bending_inertia  # 1/2 J_b psi_dot^2
        if j_b:
            M = M + j_b * np.outer(psi_store[:, k], psi_store[:, k])
    uw = u[None] * (share * weights[:, None]).T[:, None, None, :]  # (groups, N, 2, nq)
    proj = (uw.reshape(-1, 2 * nm, nq) @ shapes.reshape(4 * nm, nq).T)
    proj = proj.reshape(-1, nm, 2, nm, 4).transpose(0, 2, 4, 1, 3)
    model = _model(omega, M, shapes, proj, l * eta, weights, wing.semichord, aero,
                   groups=tuple(groups[:, i].copy() for i in range(4)))
    MODAL_MODELS.put(key, model)
    return model
