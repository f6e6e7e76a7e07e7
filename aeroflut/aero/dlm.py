"""The doublet-lattice theory: lifting-surface aerodynamics on the exact modes, the
kernel from DLR's panelaero (VLM and DLM, Rodden's parabolic kernel; docs/theory.md
section 4.7).

The wing's planform is cut into trapezoidal boxes with streamwise edges, the root a
reflection plane (`aero.lattice`: mesh, end triangles, chordwise rule, splining).
panelaero gives the box pressures ``dc_p = Q_jj w/U`` of the normal wash w/U at the
three-quarter-chord points, at its reduced frequency ``k_p = omega/U`` [1/m]; the
steady part is its vortex lattice, the oscillatory increment its doublet lattice.

**Symmetry.** The half wing's pressures are those of both halves, the mirror half's
influence added: ``A_sym = A_RR + A_RL``, ``Q_jj = -A_sym^-1``; ``A_RL`` is the influence
of the half wing at the mirror images of its control points (`_both_receivers`: the
normal wash of a planar wing is even in Y), equal to that of the explicitly mirrored
half (`Lattice.mirrored`, tests/unit/test_dlm.py). panelaero's own ``xz_symmetry``
option is right for the steady VLM but not for the DLM in release 2025.8 (the same test
measures it): its mirrored boxes have their normals flipped, and the DLM's
``gamma = arcsin(sin gamma)`` loses that flip, so the oscillatory increment of the
mirror influence has the wrong sign; its mirror also swaps the quarter- and mid-chord
points of the given half, moving the doublet lines there.

**Cost.** panelaero evaluates its kernel for every (control point, box) pair of one
aerogrid; it is fed square pieces of the pairs needed (`_pairs`), and on a wing of
constant chord only the first row and column of each pair of strips (`_influence`).

**Generalised forces** (the normalisation of `aero.strip`): the modal harmonic force is
``omega^2 Q(k) q``. With ``G_ij = sum_boxes z_i A dc_p,j`` [m^3 per unit q^2]
(`Splining`) and the free-stream dynamic pressure ``q = rho U^2 / 2``, ``omega^2 Q = q
G``, so

    Q(k) = rho G(k_p) / (2 k_p^2),     k_p = omega/U = k cos(Lambda) / b

(k = omega b / V_n the model's reduced frequency, `kernel_reduced_frequency`). G is
tabulated at a set of k, the steady k = 0 among them, once per lattice, Mach number and
modes, and interpolated between (cubic splines in k of G, smooth there: MSC Nastran's
MKAERO1 table). Above the table's highest k (2.0 by default, below the 3.0 the default
chordwise boxes resolve, `aero.lattice.reduced_frequency_resolved`) Q is held at its
value there: high k is low speed, where the forces are nearly those of the apparent
mass, constant in k (a spline would extrapolate there). The static
counterpart per unit ``q_n = q cos^2 Lambda`` is ``Q_s = G(0) / cos^2 Lambda``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from ..caches import DLM_AICS, DLM_LAST_TABLE, DLM_STEADY, DLM_TABLES
from ..errors import ConfigError
from ..model.flight import free_stream_speed, normal_speed
from .lattice import (
    MIRROR,
    Lattice,
    Planform,
    Splining,
    box_lattice,
    reduced_frequency_resolved,
    spline_modes,
)

#: boxes per strip along the streamwise chord, and strips over the half span [-]: the
#: fewest that bring the Goland flutter speed within 0.5 % of its mesh limit (0.45 %;
#: docs/validation.md)
DEFAULT_PANELS_CHORDWISE = 12
DEFAULT_PANELS_SPANWISE = 48
#: the ``aero.mach`` of forces at each critical point's own Mach number
MATCHED = "matched"
#: the most boxes per strip or strips [-] (the influence matrix grows as their square)
MAX_PANELS = 200
#: a fixed ``aero.mach`` this far from a critical point's own Mach number is noted [-]
MACH_MISMATCH = 0.05
#: the reduced frequencies k [-] of the table of generalised forces (MKAERO1): flutter
#: speeds within 0.002 % of a table of 23 (Goland); the default chordwise boxes resolve
#: k <= 3.0 (`aero.lattice.reduced_frequency_resolved`)
DEFAULT_REDUCED_FREQUENCIES = (0.0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.2, 2.0)


def kernel_reduced_frequency(k, semichord: float, sweep: float):
    """panelaero's reduced frequency ``k_p = omega/U = k cos(Lambda) / b`` [1/m] at the
    model's ``k = omega b / V_n`` [-] (`model.flight.free_stream_speed` at omega = 1);
    semichord b [m], sweep Lambda [rad]. Arrays broadcast; k = 0 gives 0."""
    k = np.asarray(k, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(k == 0, 0.0, 1 / free_stream_speed(1.0, k, semichord, sweep))


def _kernels():
    """panelaero's VLM and DLM modules (its import sets numpy's error state to "ignore"
    for the whole process: the state is restored, and each kernel call ignores the
    singular terms it expects in a context of its own)."""
    state = np.geterr()
    from panelaero import DLM, VLM

    np.seterr(**state)
    return VLM, DLM


#: panelaero's aerogrid keys of a sending box (the rest, ``offset_j``, is the receiving
#: control point)
SENDING = ("l", "A", "N", "offset_l", "offset_k", "offset_P1", "offset_P3")


def _pairs(calc, grid: dict[str, Any], receivers: np.ndarray,
           senders: np.ndarray) -> np.ndarray:
    """The influence (R, S) of the boxes ``senders`` (indices into ``grid``) at the points
    ``receivers`` (R, 3) [m] by ``calc`` (a panelaero ``calc_Ajj`` at its Mach number and
    frequency). panelaero pairs box i's control point with every box j of one aerogrid:
    it is called on square pieces whose i-th control point is a receiver and whose boxes
    are senders (so a receiver takes its sender's dihedral: zero, the lattice is planar)."""
    R, S = len(receivers), len(senders)
    m = min(R, S)
    out = np.empty((R, S), dtype=complex)
    for r0 in range(0, R, m):
        r = np.resize(np.arange(r0, min(r0 + m, R)), m)  # the last piece padded
        for s0 in range(0, S, m):
            s = np.resize(np.arange(s0, min(s0 + m, S)), m)
            piece = {key: grid[key][senders[s]] for key in SENDING}
            piece.update(offset_j=receivers[r].copy(), n=m)
            block = calc(piece)
            nr, ns = min(m, R - r0), min(m, S - s0)
            out[r0:r0 + nr, s0:s0 + ns] = block[:nr, :ns]
    return out


def _influence(calc, lattice: Lattice, receivers: np.ndarray) -> np.ndarray:
    """The influence (n, n) of every box at the points ``receivers`` (n, 3) [m] (the
    control points, or their mirror images), by ``calc`` (`_pairs`).

    When every box has the same streamwise length (a wing of constant chord: the rows
    of each strip are translates of one another), the influence of strip s on strip r
    depends on the row difference only (Toeplitz in the rows): the first row and the
    first column of each strip pair give it, ``2 n / n_chordwise`` of the n^2 kernel
    evaluations."""
    grid = lattice.aerogrid
    n, nc, ns = lattice.n, lattice.n_chordwise, lattice.n_spanwise
    if nc == 1 or not lattice.translated_rows:
        return _pairs(calc, grid, receivers, np.arange(n))
    first = np.arange(ns) * nc  # row 0 of each strip (boxes are numbered row fastest)
    column = _pairs(calc, grid, receivers, first).reshape(ns, nc, ns)  # [r, i, s]: j = 0
    row = _pairs(calc, grid, receivers[first], np.arange(n)).reshape(ns, ns, nc)  # i = 0
    d = np.arange(nc)[:, None] - np.arange(nc)[None, :]  # i - j
    below = column[:, np.maximum(d, 0), :].transpose(0, 1, 3, 2)  # [r, i, s, j]
    above = row[:, :, np.maximum(-d, 0)].transpose(0, 2, 1, 3)
    return np.where((d >= 0)[None, :, None, :], below, above).reshape(n, n)


def _both_receivers(lattice: Lattice) -> tuple[np.ndarray, np.ndarray]:
    """The control points and their mirror images in Y = 0: the influence of the half
    wing at the images is that of the mirror half at the points themselves (the normal
    wash of a planar wing is even in Y), so ``A_RL`` costs one half-wing matrix."""
    points = lattice.aerogrid["offset_j"]
    return points, points * MIRROR


def steady_aic(lattice: Lattice, mach: float) -> np.ndarray:
    """The VLM's steady part of `symmetric_aic` (n, n) [-], cached by (lattice, Mach)."""
    key = (lattice.key, mach)
    hit = DLM_STEADY.get(key)
    if hit is None:
        VLM, _ = _kernels()
        with np.errstate(all="ignore"):
            hit = sum(_influence(lambda g: VLM.calc_Ajj(g, mach)[0], lattice, points).real
                      for points in _both_receivers(lattice))
        DLM_STEADY.put(key, hit)
    return hit


def symmetric_aic(lattice: Lattice, mach: float, k_p: float) -> np.ndarray:
    """The influence matrix of the half wing with its mirror half, symmetric motion:
    ``A_sym = A_RR + A_RL`` (n, n) (normal wash at the control points per unit dc_p of
    the boxes and their images); the VLM's steady part plus, at k_p = omega/U > 0 [1/m],
    the DLM's oscillatory increment; free-stream Mach number ``mach`` [-]."""
    A = steady_aic(lattice, mach).astype(complex)
    if k_p > 0:
        _, DLM = _kernels()
        with np.errstate(all="ignore"):
            for points in _both_receivers(lattice):
                A += _influence(lambda g: DLM.calc_Ajj(g, mach, k_p), lattice, points)
    return A


def _factored_aic(lattice: Lattice, mach: float, k_p: float):
    """`symmetric_aic`, LU-factored and cached by (lattice, Mach, k_p)."""
    from scipy.linalg import lu_factor

    key = (lattice.key, mach, k_p)
    hit = DLM_AICS.get(key)
    if hit is None:
        hit = lu_factor(symmetric_aic(lattice, mach, k_p))
        DLM_AICS.put(key, hit)
    return hit


def pressures(lattice: Lattice, splining: Splining, mach: float, k_p: float) -> np.ndarray:
    """Box pressure coefficients ``dc_p = Q_jj w/U = -A_sym^-1 w/U`` (n, N) [-], up
    positive, of each mode's wash at k_p = omega/U [1/m], Mach ``mach`` [-]."""
    from scipy.linalg import lu_solve

    return -lu_solve(_factored_aic(lattice, mach, k_p), splining.wash(k_p).T)


@dataclass(frozen=True, eq=False)
class GafTable:
    """Generalised forces G(k) [m^3 per unit q^2] tabulated at reduced frequencies k [-]
    (module docstring): k (n_k,) increasing from 0, G (n_k, N, N) complex."""

    k: np.ndarray
    G: np.ndarray
    spline: Any = field(repr=False)

    @classmethod
    def of(cls, k: np.ndarray, G: np.ndarray) -> GafTable:
        from scipy.interpolate import CubicSpline

        return cls(k, G, CubicSpline(k, G, axis=0))

    def __call__(self, k) -> np.ndarray:
        """G at reduced frequencies k [-] in [0, k[-1]] (..., N, N): the cubic spline."""
        return self.spline(np.asarray(k, dtype=float))


@dataclass(frozen=True)
class DoubletLatticeTheory:
    """Lifting-surface aerodynamics by panelaero's doublet lattice (module docstring).

    mach : free-stream Mach number [-], 0 <= M < 1, of the generalised forces (set per
        point by the matched-point solvers, `at_mach`); matched : critical speeds are
        matched points, the forces at the Mach number of the speed found
        (``aero.mach: matched``), else at ``mach`` for every speed (``aero.mach: M``);
    panels_chordwise, panels_spanwise : boxes per strip and strips on the half wing [-];
    reduced_frequencies : the table's k [-] (0 first).
    """

    mach: float = 0.0
    matched: bool = True
    panels_chordwise: int = DEFAULT_PANELS_CHORDWISE
    panels_spanwise: int = DEFAULT_PANELS_SPANWISE
    reduced_frequencies: tuple[float, ...] = DEFAULT_REDUCED_FREQUENCIES

    name: ClassVar[str] = "dlm"
    title: ClassVar[str] = "doublet-lattice"
    local: ClassVar[bool] = False
    on_lattice: ClassVar[bool] = True
    #: its integer options: (default, most) [-]
    counts: ClassVar[dict[str, tuple[int, int]]] = {
        "panels_chordwise": (DEFAULT_PANELS_CHORDWISE, MAX_PANELS),
        "panels_spanwise": (DEFAULT_PANELS_SPANWISE, MAX_PANELS)}
    #: the kernel has the Mach number in it: no correction of a lift-curve slope
    compressibility: ClassVar[str] = "none"
    #: the ``aero`` keys this theory takes (besides ``theory``)
    options: ClassVar[tuple[str, ...]] = ("mach", *counts)
    #: why the strip theories' options are not its own
    refused: ClassVar[dict[str, str]] = {
        "compressibility": "its kernel has the Mach number in it (aero.mach)",
        "lift_slope": "the lifting surface gives its own lift",
        "aerodynamic_center": "the lifting surface gives its own centre of pressure"}
    #: its matched points' |V/a - M| (`solvers.matched`): far below its mesh error [-]
    match_tol: ClassVar[float] = 1e-6
    #: the box-size ratio of `coarser` [-]
    coarsening: ClassVar[float] = 0.75

    def __post_init__(self):
        if isinstance(self.mach, bool) or not isinstance(self.mach, (int, float)) \
                or not 0 <= self.mach < 1:
            raise ConfigError("aero.mach", self.mach, "must be matched or a number in "
                              "[0, 1) with aero.theory dlm (a subsonic kernel)")
        for key in ("panels_chordwise", "panels_spanwise"):
            n = getattr(self, key)
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) \
                    or not 1 <= n <= MAX_PANELS:
                raise ConfigError(f"aero.{key}", n, f"must be an integer in [1, {MAX_PANELS}]")
        k = np.asarray(self.reduced_frequencies, dtype=float)
        if not (k.size >= 4 and k[0] == 0 and np.all(np.diff(k) > 0)):
            raise ConfigError("aero.reduced_frequencies", self.reduced_frequencies,
                              "must increase from 0, at least 4 values")

    def mach_warning(self, mach: float, sweep: float) -> str:
        """One line if a critical speed at free-stream Mach ``mach`` [-] was found with
        the forces of another Mach number (a fixed ``aero.mach`` more than
        `MACH_MISMATCH` away), else ""."""
        if self.matched or abs(mach - self.mach) <= MACH_MISMATCH:
            return ""
        return (f"the point is at M = {mach:.3g}, its doublet-lattice forces at aero.mach "
                f"{self.mach:g} (aero.mach: matched computes them at the point's own)")

    def matched_note(self, sweep: float) -> str:
        """The aerodynamics at this Mach number, for a matched point's message."""
        return f"doublet-lattice forces at M = {self.mach:.6f}"

    def fixed(self) -> DoubletLatticeTheory:
        """The same theory with its forces at its Mach number for every speed."""
        return replace(self, matched=False)

    def coarser(self) -> DoubletLatticeTheory:
        """The same theory on about `coarsening` of the boxes each way (a mesh
        convergence check)."""
        c = self.coarsening
        return replace(self, panels_chordwise=max(1, round(c * self.panels_chordwise)),
                       panels_spanwise=max(1, round(c * self.panels_spanwise)))

    @property
    def mesh(self) -> str:
        """The boxes, chordwise x spanwise, e.g. ``8 x 40``."""
        return f"{self.panels_chordwise} x {self.panels_spanwise}"

    def at_mach(self, mach: float) -> DoubletLatticeTheory:
        """The same theory at free-stream Mach ``mach`` [-]."""
        return self if mach == self.mach else replace(self, mach=mach)

    def harmonic_rows(self, k, semichord, elastic_axis, sweep: float, density: float,
                      lift_slope=None, aerodynamic_center=None):
        """None: the theory is not local along the span (no sectional rows)."""
        raise ConfigError("aero.theory", self.name, "not local along the span: it has no "
                          "sectional rows (its generalised forces are its answer)")

    def static_rows(self, semichord, elastic_axis, sweep: float, lift_slope=None,
                    aerodynamic_center=None):
        """None: as `harmonic_rows`."""
        self.harmonic_rows(0.0, semichord, elastic_axis, sweep, 0.0)

    def strip_pieces(self, planform: Planform) -> None:
        """None: a lifting surface has no strips whose values it sets along the span."""
        return None

    def planform(self, modes: Any, sweep: float) -> Planform:
        """The planform of ``modes``: its own ``planform`` if it has one, else the
        uniform wing of its reference semichord and axis over the semispan (the sum of
        its quadrature weights), swept by ``sweep`` [rad]."""
        own = getattr(modes, "planform", None)
        if own is not None:
            return own
        return Planform.uniform(float(np.sum(modes.weights)), modes.semichord,
                                modes.elastic_axis, sweep)

    def lattice(self, modes: Any, sweep: float) -> Lattice:
        """The boxes of the planform of ``modes`` (`aero.lattice.box_lattice`)."""
        return box_lattice(self.planform(modes, sweep), self.panels_chordwise,
                           self.panels_spanwise)

    def table(self, modes: Any, sweep: float) -> GafTable:
        """The table of G(k) on ``modes`` at `reduced_frequencies`, cached by lattice,
        Mach number and modes."""
        last = DLM_LAST_TABLE.get(modes)  # a solver asks again and again for its modes'
        if last is not None and last[0] == (self, sweep):
            return last[1]
        lattice = self.lattice(modes, sweep)
        shapes = np.asarray(modes.shapes)
        key = (lattice.key, self.mach, self.reduced_frequencies, shapes.tobytes(),
               np.asarray(modes.y).tobytes())
        hit = DLM_TABLES.get(key)
        if hit is not None:
            DLM_LAST_TABLE.put(modes, ((self, sweep), hit))
            return hit
        k = np.array(self.reduced_frequencies, dtype=float)
        G = np.empty((len(k), len(shapes), len(shapes)), dtype=complex)
        splining = spline_modes(lattice, modes)
        b = modes.semichord
        for i in range(len(k)):
            k_p = float(kernel_reduced_frequency(k[i], b, sweep))
            G[i] = splining.generalized(pressures(lattice, splining, self.mach, k_p))
        table = GafTable.of(k, G)
        DLM_TABLES.put(key, table)
        DLM_LAST_TABLE.put(modes, ((self, sweep), table))
        return table

    def generalized_forces(self, modes: Any, k, sweep: float, density: float) -> np.ndarray:
        """Q(k) (..., N, N) [kg m^2 / q^2]: ``rho G(k) / (2 k_p^2)`` (module docstring) at
        reduced frequencies k > 0 [-], held at the table's highest k above it; sweep
        Lambda [rad], density rho [kg/m^3]."""
        table = self.table(modes, sweep)
        k = np.minimum(np.asarray(k, dtype=float), table.k[-1])
        G = table(k)
        k_p = kernel_reduced_frequency(k, modes.semichord, sweep)
        return density * G / (2 * k_p[..., None, None] ** 2)

    def static_generalized_forces(self, modes: Any, sweep: float) -> np.ndarray:
        """The static aerodynamic stiffness (N, N) per unit q_n: ``G(0) / cos^2 Lambda``
        (the VLM's steady pressures; the modal divergence's ``K q = q_n Q_s q``)."""
        G0 = self.table(modes, sweep).G[0].real
        return G0 / normal_speed(1.0, sweep) ** 2

    def conditions(self, sweep: float) -> dict[str, Any]:
        """The theory and its options as results report them (JSON): aero_theory, mach,
        the boxes, and the highest k their chordwise length resolves
        (`aero.lattice.reduced_frequency_resolved`)."""
        return {"aero_theory": self.name, "mach": self.mach, "mach_matched": self.matched,
                "panels_chordwise": self.panels_chordwise,
                "panels_spanwise": self.panels_spanwise,
                "reduced_frequency_max": reduced_frequency_resolved(self.panels_chordwise)}

