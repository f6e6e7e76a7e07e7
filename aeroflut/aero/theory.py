"""An aerodynamic theory: what every theory provides, and the registry of them by name.

A theory is chosen by ``aero.theory`` (default ``strip``) and asked only for what a
solver needs (docs/theory.md section 4.6):

* the **sectional load coefficients** of a strip, the (2, 4) rows of
  ``[L, T] = omega^2 (rows @ [h, theta, h_y, theta_y])`` at reduced frequency k and
  ``[L, T] = q_n (rows @ w)`` at rest (`harmonic_rows`, `static_rows`): the exact (ODE)
  solvers hand them to the operator (`model.operator.OperatorFactory`), and the
  tracking and modal search built on the exact determinant use nothing else. Only a
  theory that is **local** along the span (the load at a station depends on the motion
  there alone, ``local = True``) has them;
* the **generalised aerodynamic forces** on a set of modes, ``Q(k)`` (N, N) with the
  modal harmonic force ``omega^2 Q(k) q`` (`generalized_forces`), and their static
  counterpart per unit q_n (`static_generalized_forces`): the modal p-k solver
  (`solvers.pk`) and the modal divergence take these, which every theory can give
  (a lifting-surface theory through its own mesh and splining);
* the **spanwise strip values** it gives the wing's sections (`strip_pieces`: c_l_alpha
  and a_c piecewise along the span, from the wing's planform; None for a theory that
  sets none): the problem's wing carries them (`problem.Problem`,
  `model.pieces.with_strip_pieces`), so the solvers see a wing with its own strip values
  per segment and nothing else (`aero.corrected_strip`).

A theory never reads the structure: a strip is its semichord b [m] and the place of its
pitch axis a [-], the wing its sweep Lambda [rad], the flow its density rho [kg/m^3].
A set of modes (`solvers.modal.ModalModel`) offers ``shapes`` (N, 4, n_q) ``[h, theta,
h_y, theta_y]`` at the span stations ``y`` [m] with quadrature ``weights`` [m], the
reference ``semichord`` and ``elastic_axis``, and, for a local theory, the virtual-work
integrals ``projection`` of the shapes (per strip ``groups`` on a span-varying wing).

The registry maps each ``aero.theory`` name to its module and class, imported on demand: a
new theory is one file and one line of `THEORIES`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any, ClassVar, Protocol

from ..errors import ConfigError

if TYPE_CHECKING:
    import numpy as np

    from ..model.pieces import StripPieces
    from ..model.planform import Planform

#: the aerodynamic theories by ``aero.theory`` name (each class's own ``name``): its module
#: and class, imported when first asked for (`theory_class`), so that a config loads only
#: the theory it names (a lattice's modules are the heavier)
THEORIES: dict[str, tuple[str, str]] = {
    # Theodorsen + Barmby, Yates' c_l_alpha and a_c
    "strip": ("aeroflut.aero.strip", "StripTheory"),
    # the same strips with C(k) = 1
    "quasi-steady": ("aeroflut.aero.quasi_steady", "QuasiSteadyTheory"),
    # panelaero's lifting surface
    "dlm": ("aeroflut.aero.dlm", "DoubletLatticeTheory"),
    # strips with the c_l_alpha and a_c of the steady vortex lattice
    "corrected-strip": ("aeroflut.aero.corrected_strip", "CorrectedStripTheory"),
}
#: the theory of a config without ``aero.theory``
DEFAULT_THEORY = "strip"
#: the commands that take a theory that is not local along the span (they need only the
#: generalised aerodynamic forces)
NONLOCAL_COMMANDS = ("the modal solvers on the exact modes do: aeroflut flutter and "
                     "divergence (their default method with it), point, sweep, boundary "
                     "and sample; aeroflut.pk_flutter, aeroflut.modal_divergence")


class AerodynamicTheory(Protocol):
    """What a solver may ask of an aerodynamic theory (module docstring).

    name : its ``aero.theory`` key;  title : the name in words (headings, figure titles);
    local : True when the load at a station depends on the motion there alone (strip
    theories), so that the exact solvers can take it; on_lattice : True when its loads come
    from lattice boxes (``mesh``, e.g. ``12 x 48``): it takes ``aero.mach`` (matched, or
    a fixed M) and the integer options ``counts`` ({key: (default, most)});
    compressibility : its correction of the lift-curve slope (`model.aero.COMPRESSIBILITY`:
    "none" or "prandtl-glauert", which makes the critical speeds matched points);
    mach : the free-stream Mach number [-] its loads are evaluated at (`at_mach`);
    matched : critical speeds are matched points, solved at the Mach number of their own
    aerodynamics (`solvers.matched`); match_tol : the |V/a - M| [-] that ends that
    search; options : the ``aero`` keys it takes; refused : why another theory's keys
    are not its own, by key (those it has a word for)
    """

    name: ClassVar[str]
    title: ClassVar[str]
    local: ClassVar[bool]
    on_lattice: ClassVar[bool]
    counts: ClassVar[dict[str, tuple[int, int]]]
    options: ClassVar[tuple[str, ...]]
    refused: ClassVar[dict[str, str]]
    match_tol: ClassVar[float]
    compressibility: str
    mach: float
    matched: bool

    def mach_warning(self, mach: float, sweep: float) -> str:
        """One line if a critical speed at free-stream Mach ``mach`` [-] (sweep Lambda
        [rad]) lies outside the range of the theory's loads, else ""."""
        ...

    def matched_note(self, sweep: float) -> str:
        """What the loads are at this theory's Mach number (a matched point's message)."""
        ...

    def at_mach(self, mach: float) -> AerodynamicTheory:
        """The same theory with its loads at free-stream Mach number ``mach`` [-]."""
        ...

    def harmonic_rows(self, k, semichord, elastic_axis, sweep: float, density: float,
                      lift_slope=None, aerodynamic_center=None) -> np.ndarray:
        """Aerodynamic mass rows (2, 4, ...) [kg/m, kg m/m per unit of h, theta, h_y,
        theta_y] of strips at reduced frequency k [-] (arrays broadcast); lift_slope
        [1/rad], aerodynamic_center [-]: the strips' own (a segment's ``aero``), None or
        NaN where the theory's."""
        ...

    def static_rows(self, semichord, elastic_axis, sweep: float, lift_slope=None,
                    aerodynamic_center=None) -> np.ndarray:
        """Static load rows (2, 4, ...) per unit normal dynamic pressure q_n [Pa] of
        strips (arrays broadcast; the strips' own c_l_alpha and a_c as in
        `harmonic_rows`)."""
        ...

    def generalized_forces(self, modes: Any, k, sweep: float, density: float) -> np.ndarray:
        """Generalised aerodynamic mass Q(k) (..., N, N) [kg m^2 / q^2] on ``modes``."""
        ...

    def static_generalized_forces(self, modes: Any, sweep: float) -> np.ndarray:
        """Generalised static aerodynamic stiffness (N, N) per unit q_n on ``modes``."""
        ...

    def strip_pieces(self, planform: Planform) -> StripPieces | None:
        """The c_l_alpha [1/rad] and a_c [-] it gives the strips piecewise along the span
        of a wing of this planform (`model.pieces.with_strip_pieces`), or None."""
        ...

    def conditions(self, sweep: float) -> dict[str, Any]:
        """Its name and options as results report them (JSON)."""
        ...


def theory_class(name: Any) -> type:
    """The class registered as ``aero.theory: name``; an unknown name is one ConfigError
    line listing the registered ones."""
    where = THEORIES.get(name) if isinstance(name, str) else None
    if where is None:
        raise ConfigError("aero.theory", name, f"must be one of {', '.join(THEORIES)}")
    module, cls = where
    return getattr(importlib.import_module(module), cls)


def taking(key: str) -> list[str]:
    """The names of the theories that take the ``aero`` option ``key`` (every theory's
    module imported: for the message that refuses it)."""
    return [name for name in THEORIES if key in theory_class(name).options]


def require_local(theory: AerodynamicTheory, solver: str) -> None:
    """Refuse, before any work, a theory that is not local along the span in a solver
    built on the exact determinant (``solver``: what it computes, e.g. "exact flutter")."""
    if not theory.local:
        raise ConfigError("aero.theory", theory.name,
                          f"not local along the span, so {solver} (on the exact "
                          f"determinant) cannot take it; {NONLOCAL_COMMANDS}")
