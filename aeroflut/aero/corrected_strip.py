"""Corrected strip theory: Yates' modified strip analysis with c_l_alpha(y) and a_c(y)
from the steady vortex lattice of the same planform (docs/theory.md section 4.8).

The steady part of the doublet lattice (`dlm.steady_aic` on the boxes of
`lattice.box_lattice`, the mirror half included) is solved once for a uniform unit
streamwise incidence of the wing at the lattice's Mach number. Each streamwise strip's
lift and centre of pressure give, in the model's normal sections,

    c_l_alpha(y) = (sum_strip dc_p A) / (dY c(y)),     a_c(y) = a(y) + d_cp / b(y)

(`strip_values`: dY the strip's width across the stream [m], c = 2b the normal chord
[m], d_cp the centre of pressure's normal distance aft of the reference axis [m], both
at the centre of pressure's station y; on a very long swept wing 2 pi and the quarter
chord). These are averaged over `pieces` equal pieces of the span (`piece_values`:
c_l_alpha weighted by the chord, a_c by the chord, c_l_alpha and the semichord, so that
each piece keeps its strips' lift and, at a constant axis, their moment) and given to
the wing's sections as their own (`strip_pieces`, `model.pieces.with_strip_pieces`): the
problem's wing carries them (`problem.Problem`), and every solver takes it through the
per-segment strip aerodynamics it already has. The theory stays local along the span, so
the exact solvers take it; its unsteady terms are Theodorsen's and Barmby's with these
values (Yates).

The theory is given the planform (`model.planform.Planform`), never the wing.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from ..caches import STRIP_VALUES
from ..errors import ConfigError, ModelError
from ..model.pieces import StripPieces
from ..model.planform import Planform
from .dlm import (
    DEFAULT_PANELS_CHORDWISE,
    DEFAULT_PANELS_SPANWISE,
    MACH_MISMATCH,
    MAX_PANELS,
    steady_aic,
)
from .lattice import box_lattice
from .strip import StripTheory

#: pieces of the span with their own c_l_alpha and a_c by default: flutter speeds within
#: 0.01 % (Goland) and 0.05 % (swept 30 deg aft) of 48 pieces' (docs/validation.md) [-]
DEFAULT_PIECES = 24
#: the most pieces [-]
MAX_PIECES = 200
#: points per piece of the averages of the strip values (the midpoint rule) [-]
POINTS_PER_PIECE = 64


@dataclass(frozen=True)
class CorrectedStripTheory(StripTheory):
    """`StripTheory` with each piece's c_l_alpha and a_c from the steady vortex lattice
    (module docstring).

    mach : the free-stream Mach number [-] of the steady lattice, in [0, 1) (set per point
        by the matched-point solvers, `at_mach`); matched : critical speeds are matched
        points, the lattice at the Mach number of the speed found (``aero.mach:
        matched``), else at ``mach`` for every speed; panels_chordwise, panels_spanwise :
        its boxes per strip and strips on the half wing [-] (as `dlm`'s); pieces : the
        pieces of the span with their own values [-] (``aero.pieces``). The inherited
        lift_slope and aerodynamic_center are never used (every section has its own);
        compressibility is "none" (the lattice has the Mach number in it).
    """

    matched: bool = True
    panels_chordwise: int = DEFAULT_PANELS_CHORDWISE
    panels_spanwise: int = DEFAULT_PANELS_SPANWISE
    pieces: int = DEFAULT_PIECES

    name: ClassVar[str] = "corrected-strip"
    title: ClassVar[str] = "corrected strip"
    on_lattice: ClassVar[bool] = True
    #: its integer options: (default, most) [-]
    counts: ClassVar[dict[str, tuple[int, int]]] = {
        "panels_chordwise": (DEFAULT_PANELS_CHORDWISE, MAX_PANELS),
        "panels_spanwise": (DEFAULT_PANELS_SPANWISE, MAX_PANELS),
        "pieces": (DEFAULT_PIECES, MAX_PIECES)}
    options: ClassVar[tuple[str, ...]] = ("mach", *counts)
    refused: ClassVar[dict[str, str]] = {
        "lift_slope": "the vortex lattice gives each piece's",
        "aerodynamic_center": "the vortex lattice gives each piece's",
        "compressibility": "its lattice has the Mach number in it (aero.mach)"}
    #: its matched points' |V/a - M|: every solve is a new lattice solve and wing [-]
    match_tol: ClassVar[float] = 1e-6

    def __post_init__(self):
        if isinstance(self.mach, bool) or not isinstance(self.mach, (int, float)) \
                or not 0 <= self.mach < 1:
            raise ConfigError("aero.mach", self.mach, "must be matched or a free-stream "
                              "Mach number in [0, 1) with aero.theory corrected-strip")
        if self.compressibility != "none":
            raise ConfigError("aero.compressibility", self.compressibility,
                              self.refused["compressibility"])
        for key, hi in (("panels_chordwise", MAX_PANELS), ("panels_spanwise", MAX_PANELS),
                        ("pieces", MAX_PIECES)):
            n = getattr(self, key)
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= hi:
                raise ConfigError(f"aero.{key}", n, f"must be an integer in [1, {hi}]")

    @property
    def mesh(self) -> str:
        """The lattice's boxes, chordwise x spanwise, e.g. ``12 x 48``."""
        return f"{self.panels_chordwise} x {self.panels_spanwise}"

    def mach_warning(self, mach: float, sweep: float) -> str:
        """One line if a critical speed at free-stream Mach ``mach`` [-] was found with the
        lattice of another Mach number (a fixed ``aero.mach`` more than
        `dlm.MACH_MISMATCH` away), else ""."""
        if self.matched or abs(mach - self.mach) <= MACH_MISMATCH:
            return ""
        return (f"the point is at M = {mach:.3g}, its corrected strips' lattice at "
                f"aero.mach {self.mach:g} (aero.mach: matched solves it at the point's own)")

    def matched_note(self, sweep: float) -> str:
        """The lattice at this Mach number, for a matched point's message."""
        return f"corrected strips of the steady vortex lattice at M = {self.mach:.6f}"

    def fixed(self) -> CorrectedStripTheory:
        """The same theory with its lattice at its Mach number for every speed."""
        return replace(self, matched=False)

    def at_mach(self, mach: float) -> CorrectedStripTheory:
        """The same theory with its lattice at free-stream Mach ``mach`` [-]."""
        return self if mach == self.mach else replace(self, mach=mach)

    def section_lift_slope(self, sweep: float, lift_slope=None):
        """The strips' own c_l_alpha [1/rad] as given (no correction: the lattice has the
        Mach number in it), this theory's 2 pi where they have none."""
        cla, _ = self.own(lift_slope, None)
        return cla

    def strip_pieces(self, planform: Planform) -> StripPieces:
        """The spanwise c_l_alpha [1/rad] and a_c [-] of `pieces` equal pieces of the
        planform's span (`piece_values` of `strip_values` at this theory's Mach number and
        boxes)."""
        y, cla, ac = strip_values(planform, self.panels_chordwise, self.panels_spanwise,
                                  float(self.mach))
        c, a = piece_values(y, cla, ac, planform, self.pieces)
        edges = np.linspace(0.0, planform.semispan, self.pieces + 1)
        edges[-1] = planform.semispan
        return StripPieces(tuple(edges.tolist()), tuple(c.tolist()), tuple(a.tolist()))

    def conditions(self, sweep: float) -> dict[str, Any]:
        """The theory and its options as results report them (JSON): aero_theory, the
        lattice's Mach number and whether it is matched, its boxes, the pieces."""
        return {"aero_theory": self.name, "mach": self.mach, "mach_matched": self.matched,
                "panels_chordwise": self.panels_chordwise,
                "panels_spanwise": self.panels_spanwise, "pieces": self.pieces}


def strip_values(planform: Planform, n_chordwise: int, n_spanwise: int,
                 mach: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(y [m], c_l_alpha [1/rad], a_c [-]) of the lattice's streamwise strips, at their
    centres of pressure (module docstring; docs/theory.md section 4.8), root to tip.

    A uniform unit streamwise incidence is a normal wash w/U = 1 at every control point:
    the box pressures are ``dc_p = -A_sym^-1 (1)`` (`dlm.pressures`' convention, up
    positive); per unit free-stream dynamic pressure q a strip carries the lift
    ``sum dc_p A`` [m^2] at the lift-weighted mean of its boxes' load points. Cached by
    the arguments (`caches.STRIP_VALUES`; the influence matrix by `caches.DLM_STEADY`)."""
    key = (planform, n_chordwise, n_spanwise, mach)
    hit = STRIP_VALUES.get(key)
    if hit is not None:
        return hit
    lattice = box_lattice(planform, n_chordwise, n_spanwise)
    dcp = -np.linalg.solve(steady_aic(lattice, mach), np.ones(lattice.n))
    grid = lattice.aerogrid
    force = (dcp * grid["A"]).reshape(lattice.n_spanwise, n_chordwise)  # per q [m^2]
    lift = force.sum(axis=1)
    points = grid["offset_l"].reshape(lattice.n_spanwise, n_chordwise, 3)
    centre = (force[..., None] * points).sum(axis=1) / lift[:, None]  # flow frame [m]
    y, d = lattice.axis_coordinates(centre)
    edges = lattice.corners[::n_chordwise][:, [0, 3], 1]  # Y of each strip's sides [m]
    width = edges[:, 1] - edges[:, 0]
    b = np.interp(y, planform.stations, planform.semichords)
    a = np.interp(y, planform.stations, planform.elastic_axes)
    out = (y, lift / (width * 2 * b), a + d / b)
    for v in out:
        v.setflags(write=False)
    STRIP_VALUES.put(key, out)
    return out


def piece_values(y: np.ndarray, cla: np.ndarray, ac: np.ndarray, planform: Planform,
                 pieces: int) -> tuple[np.ndarray, np.ndarray]:
    """(c_l_alpha (P,) [1/rad], a_c (P,) [-]) of P equal pieces of the span [0, l] from the
    strip values at stations y [m] (linear between them, the end ones held beyond):

        c_l_alpha,i = int c c_l_alpha dy / int c dy,
        a_c,i = int c b c_l_alpha a_c dy / int c b c_l_alpha dy     (over piece i),

    the piece's lift per unit incidence and normal dynamic pressure ``int c c_l_alpha dy``
    kept, and its moment about the midchord ``int c c_l_alpha a_c b dy`` (so its moment
    about the axis where the axis is constant); the midpoint rule on `POINTS_PER_PIECE`
    points each, chord c = 2b [m] and semichord b of the planform."""
    t = (np.arange(POINTS_PER_PIECE) + 0.5) / POINTS_PER_PIECE
    at = (np.arange(pieces)[:, None] + t[None, :]) * (planform.semispan / pieces)
    if not np.all(np.diff(y) > 0):  # np.interp needs increasing stations
        raise ModelError("corrected strips: the lattice's strip centres must increase "
                         "along the span")
    b = np.interp(at, planform.stations, planform.semichords)
    c = np.interp(at, y, cla)
    lift = 2 * b * c
    moment_weight = lift * b
    return (lift.sum(axis=1) / (2 * b).sum(axis=1),
            (moment_weight * np.interp(at, y, ac)).sum(axis=1) / moment_weight.sum(axis=1))
