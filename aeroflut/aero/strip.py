"""Strip theory: Theodorsen's loads with Barmby's sweep terms, generalised by Yates'
modified strip analysis (docs/theory.md sections 4.2-4.5); the default ``aero.theory``.

Every strip of the span carries the loads of its own two-dimensional section, moving as
the wing moves there (`model.aero`): the theory is local along the span, so the exact
solvers take its sectional rows, and the generalised forces on a set of modes are those
rows integrated against the shapes (the virtual work of the loads, docs/theory.md
section 6.6).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

import numpy as np

from ..model.aero import (
    QUARTER_CHORD,
    THIN_AIRFOIL_LIFT_SLOPE,
    compressibility_warning,
    harmonic_load_rows,
    section_lift_slope,
    static_load_rows,
    theodorsen,
)


@dataclass(frozen=True)
class StripTheory:
    """Theodorsen + Barmby strip theory with Yates' lift slope and aerodynamic centre.

    lift_slope : section c_l_alpha [1/rad] (at M = 0 with compressibility
        "prandtl-glauert"); aerodynamic_center : a_c [-], semichords aft of midchord;
    compressibility : `model.aero.COMPRESSIBILITY`; mach : the free-stream Mach number
        [-] at which the compressible lift-curve slope is evaluated (set by the
        matched-point solvers, `at_mach`; unused with compressibility "none")
    """

    lift_slope: float = THIN_AIRFOIL_LIFT_SLOPE
    aerodynamic_center: float = QUARTER_CHORD
    compressibility: str = "none"
    mach: float = 0.0

    name: ClassVar[str] = "strip"
    title: ClassVar[str] = "strip"
    local: ClassVar[bool] = True
    on_lattice: ClassVar[bool] = False
    #: no integer options (`AerodynamicTheory.counts`)
    counts: ClassVar[dict[str, tuple[int, int]]] = {}
    #: the ``aero`` keys this theory takes (besides ``theory``), and why another theory's
    #: keys are not its own (none said: the config names the theories that take them)
    options: ClassVar[tuple[str, ...]] = ("lift_slope", "aerodynamic_center",
                                          "compressibility")
    refused: ClassVar[dict[str, str]] = {}
    #: its matched points' |V/a - M| (`solvers.matched`): a solve costs milliseconds [-]
    match_tol: ClassVar[float] = 1e-10

    @property
    def matched(self) -> bool:
        """Critical speeds are matched points: the compressible lift-curve slope depends
        on the Mach number of the speed found (`solvers.matched`)."""
        return self.compressibility != "none"

    def mach_warning(self, mach: float, sweep: float) -> str:
        """One line if a critical speed at free-stream Mach ``mach`` [-] lies outside the
        range of this strip theory (`model.aero.compressibility_warning`), else ""."""
        return compressibility_warning(mach, mach * np.cos(sweep), self.compressibility)

    def matched_note(self, sweep: float) -> str:
        """The lift-curve slope at this Mach number, for a matched point's message."""
        return f"c_l_alpha = {self.section_lift_slope(sweep):.5g}/rad"

    @staticmethod
    def lift_deficiency(k):
        """The circulatory lift's lag C(k) [-]: Theodorsen's function
        (`model.aero.theodorsen`)."""
        return theodorsen(k)

    def section_lift_slope(self, sweep: float, lift_slope=None):
        """The lift-curve slope the strip loads use [1/rad]: `aero.section_lift_slope` at
        the normal Mach number ``mach cos(Lambda)`` (sweep Lambda [rad]) of this theory's
        c_l_alpha, or of the strips' own ``lift_slope`` [1/rad] (an array; NaN: this
        theory's, `own`)."""
        cla, _ = self.own(lift_slope, None)
        return section_lift_slope(cla, self.mach * np.cos(sweep), self.compressibility)

    def own(self, lift_slope=None, aerodynamic_center=None):
        """(c_l_alpha [1/rad], a_c [-]) of strips with their own values (a section's,
        `model.wing.Wing.strip_aero`; arrays or numbers), this theory's where they are
        None or NaN (Yates' values per strip, docs/theory.md section 4.4)."""
        return (self._fill(lift_slope, self.lift_slope),
                self._fill(aerodynamic_center, self.aerodynamic_center))

    @staticmethod
    def _fill(value, default: float):
        if value is None:
            return default
        value = np.asarray(value, dtype=float)
        return np.where(np.isnan(value), default, value) if value.ndim \
            else default if np.isnan(value) else float(value)

    def at_mach(self, mach: float) -> StripTheory:
        """The same theory with its lift-curve slope at free-stream Mach ``mach`` [-]."""
        return self if mach == self.mach else replace(self, mach=mach)

    def harmonic_rows(self, k, semichord, elastic_axis, sweep: float, density: float,
                      lift_slope=None, aerodynamic_center=None) -> np.ndarray:
        """`model.aero.harmonic_load_rows` with this theory's c_l_alpha, a_c and C(k), or
        the strips' own c_l_alpha [1/rad] and a_c [-] (`own`): (2, 4, ...) [kg/m,
        kg m/m]; k [-], semichord b [m], elastic_axis a [-] (arrays broadcast), sweep
        [rad], density [kg/m^3]."""
        _, ac = self.own(None, aerodynamic_center)
        return harmonic_load_rows(k, semichord, elastic_axis, sweep, density,
                                  self.section_lift_slope(sweep, lift_slope), ac,
                                  self.lift_deficiency)

    def static_rows(self, semichord, elastic_axis, sweep: float, lift_slope=None,
                    aerodynamic_center=None) -> np.ndarray:
        """`model.aero.static_load_rows` with this theory's c_l_alpha and a_c, or the
        strips' own (`own`): (2, 4, ...) per unit q_n; semichord [m], elastic_axis [-]
        (arrays broadcast), sweep [rad]."""
        _, ac = self.own(None, aerodynamic_center)
        return static_load_rows(semichord, elastic_axis, sweep,
                                self.section_lift_slope(sweep, lift_slope), ac)

    def strip_pieces(self, planform: Any) -> None:
        """None: this theory's strips take the values of the wing's own sections (a
        segment's ``aero``) and its own; it sets none along the span."""
        return None

    def generalized_forces(self, modes: Any, k, sweep: float, density: float) -> np.ndarray:
        """Q(k) (..., N, N) [kg m^2 / q^2]: ``Q_ij = int [h_i, theta_i] . (rows(k) @ w_j)
        dy`` (docs/theory.md section 6.6), the rows contracted with the virtual-work
        integrals ``modes.projection`` (2, 4, N, N) of the shapes; on a span-varying wing
        each strip group (its semichord, axis, c_l_alpha and a_c) at its own reduced
        frequency ``k b_g / b``."""
        k = np.asarray(k, dtype=float)
        n = modes.n_modes
        if modes.groups is None:
            rows = self.harmonic_rows(k.ravel(), modes.semichord, modes.elastic_axis, sweep,
                                      density)  # (2, 4, n_k)
            rows = np.broadcast_to(rows.reshape(2, 4, -1), (2, 4, k.size))
            Q = rows.reshape(8, -1).T @ modes.projection.reshape(8, n * n)  # sum r, c
            return Q.reshape(*k.shape, n, n)
        b, a, cla, ac = modes.groups
        G, nk = len(b), k.size
        k_local = (k.reshape(-1, 1) * (b / modes.semichord)[None, :]).ravel()
        rows = self.harmonic_rows(k_local, np.tile(b, nk), np.tile(a, nk), sweep,
                                  density, np.tile(cla, nk), np.tile(ac, nk))  # (2, 4, n_k G)
        rows = rows.reshape(8, nk, G)
        P = modes.projection.reshape(G, 8, n * n)
        # one small product per group, as the uniform wing's: a single large one is handed
        # to BLAS threads, which cost far more than the product on a loaded machine
        Q = sum(rows[:, :, g].T @ P[g] for g in range(G))
        return Q.reshape(*k.shape, n, n)

    def static_generalized_forces(self, modes: Any, sweep: float) -> np.ndarray:
        """The static aerodynamic stiffness (N, N) per unit q_n: ``int [h_i, theta_i] .
        (static_rows @ w_j) dy``, the modal divergence's ``K q = q_n Q_s q``."""
        n = modes.n_modes
        if modes.groups is None:
            rows = self.static_rows(modes.semichord, modes.elastic_axis, sweep)
            return (rows.reshape(8) @ modes.projection.reshape(8, n * n)).reshape(n, n)
        b, a, cla, ac = modes.groups
        P = modes.projection.reshape(len(b), 8, n * n)
        Q = sum(self.static_rows(float(b[g]), float(a[g]), sweep, float(cla[g]),
                                 float(ac[g])).reshape(8) @ P[g] for g in range(len(b)))
        return Q.real.reshape(n, n)

    def conditions(self, sweep: float) -> dict[str, Any]:
        """The theory and its options as results report them (JSON): aero_theory, the
        lift-curve slope as used [1/rad], aerodynamic_center [-], compressibility."""
        return {"aero_theory": self.name, "lift_slope": self.section_lift_slope(sweep),
                "aerodynamic_center": self.aerodynamic_center,
                "compressibility": self.compressibility}
