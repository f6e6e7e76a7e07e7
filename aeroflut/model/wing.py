"""The airframe: geometry, structure, inertia, segments, stores and root of a wing, frozen,
validated, SI (docs/theory.md sections 1 and 3). Nothing of the flow: where it flies is a
`flight.FlightCondition`, how the air is modelled an `aeroflut.aero` theory, and the
four together with the solver options are an `aeroflut.io.problem.Problem`.

`aeroflut.load_config` builds the problem (its ``.wing``) from YAML; a `Wing` can also be
built in Python. Angles are radians here; degrees exist only in the YAML file.

A wing whose properties vary along the span is a `Wing` with `Segment`s (root to tip,
uniform or varying linearly), concentrated `Store`s and a flexible root (`RootSprings`);
the wing's own section is then the default of its segments and the reference of the
nondimensional results (b, omega_h). Without them it is the uniform cantilever.

The reference scales reported (omega_h, b, and so lambda_F, Omega_F) are those of the
wing's own section; the scales the searches use inside (the frequency grid and its start,
the probe of the Magnus steps) are the whole wing's: its sections' stiffness and its
whole mass, distributed and in the stores (`Wing.totals`, `Wing.scale_sections`), so that
a wing whose mass is mostly or wholly in its stores is a normal wing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..errors import ConfigError, ModelError
from .section import SectionStiffness

#: the default number of modes a chain is built accurate for: its varying segments' steps
#: are checked at the frequency of the n-th uncoupled mode (`model.span`; the solvers pass
#: ``analysis.n_modes``, whose default this is) [-]
PROBE_MODES = 6
#: the attribute of a wing cut into a theory's strip pieces that holds the wing it was cut
#: from (`Wing.airframe`)
CUT_FROM = "_cut_from"

@dataclass(frozen=True, eq=False)
class Wing:
    """A swept cantilever wing (docs/theory.md sections 1-3).

    semispan l [m] along the reference axis; chord c [m] normal to it; sweep Lambda [rad],
    positive aft; elastic_axis a = x0/b [-]; stiffness: the sectional C; mass m [kg/m];
    cg_offset x_alpha [-] (centre of mass aft of the pitch axis, semichords);
    pitch_inertia I_alpha [kg m] per unit span about the pitch axis.

    Structural damping g_s [-]: the stiffness is K (1 + i g_s); one value, or one per
    in-vacuo mode (flutter of branch i where its required damping reaches g_s[i]).
    Span variation: segments, root to tip, their lengths summing to l (empty: the section
    above over the whole span); stores: concentrated masses; root: root springs (None:
    clamped).

    The section's own strip aerodynamics (a segment's ``aero``, Yates' modified strip
    analysis, docs/theory.md section 4.4): lift_slope c_l_alpha [1/rad] (at M = 0 with
    Prandtl-Glauert) and aerodynamic_center a_c [-] (semichords aft of midchord); None:
    the strip theory's own (`aeroflut.aero.strip.StripTheory`, the config's top-level
    ``aero``). The airfoil's, not the flow's: the theory evaluates them. A wing cut to
    carry a theory's spanwise values knows the wing it was cut from (`airframe`).

    Compared and hashed by identity (``eq=False``: the section holds arrays), so a wing
    may key a dict; two wings of the same data are different objects.
    """

    semispan: float
    chord: float
    sweep: float
    elastic_axis: float
    stiffness: SectionStiffness
    mass: float
    cg_offset: float
    pitch_inertia: float
    name: str = "wing"
    structural_damping: float | tuple[float, ...] = 0.0
    segments: tuple[Segment, ...] = ()
    stores: tuple[Store, ...] = ()
    root: RootSprings | None = None
    lift_slope: float | None = None
    aerodynamic_center: float | None = None

    @property
    def airframe(self) -> Wing:
        """The wing as built, before a theory's spanwise strip aerodynamics were given to
        its sections (`model.pieces.with_strip_pieces` keeps the wing it cut on the cut
        one, not as a field: a wing made from it by `dataclasses.replace` is a wing as
        built, its changes kept): itself if it has none."""
        return self.__dict__.get(CUT_FROM, self)

    @property
    def strip_aero(self) -> tuple[float, float]:
        """(c_l_alpha [1/rad], a_c [-]) of the section's own strip aerodynamics, NaN
        where it has none (the theory's own value is used there)."""
        return (np.nan if self.lift_slope is None else self.lift_slope,
                np.nan if self.aerodynamic_center is None else self.aerodynamic_center)

    @property
    def uniform(self) -> bool:
        """True for the uniform clamped cantilever (no segments, stores or root springs)."""
        return not self.segments and not self.stores and (self.root is None
                                                          or self.root.clamped)

    @property
    def semichord(self) -> float:
        """b = c/2 [m]."""
        return self.chord / 2

    @property
    def aspect_ratio(self) -> float:
        """AR = 2 l / c [-]."""
        return 2 * self.semispan / self.chord

    @property
    def static_moment(self) -> float:
        """S_alpha = m x_alpha b [kg] (docs/theory.md section 3)."""
        return self.mass * self.cg_offset * self.semichord

    @property
    def omega_h(self) -> float:
        """Reference frequency omega_h = (C_kk / (m l^4))^(1/2) [rad/s] (docs/theory.md
        section 1)."""
        return bending_scale(self.stiffness.bending_stiffness, self.mass, self.semispan)

    @property
    def restrained(self) -> bool:
        """True for warping restraint (WR)."""
        return self.stiffness.restrained

    @cached_property
    def totals(self) -> SpanTotals:
        """The whole wing's inertia and mean stiffness (`SpanTotals`): its sections
        integrated along the span, its stores added."""
        return span_totals(self)

    @cached_property
    def scale_sections(self) -> tuple[Wing, ...]:
        """The sections on the span (the wing's own without segments; else both ends of
        each segment, not the top-level reference section), each carrying the stores'
        mass and pitch inertia spread over the span: ``m + sum M / l``,
        ``I_alpha + sum (I_s + M d^2) / l``. Their stiffness and the whole wing's mass
        give the internal frequency scales (`bending_frequency`, `torsion_frequency`);
        without stores they are the sections themselves."""
        stations = [s for seg in self.segments for s in (seg.inboard, seg.outboard)
                    if s is not None] or [self]
        if not self.stores:
            return tuple(stations)
        l = self.semispan
        dm = sum(s.mass for s in self.stores) / l
        di = sum(s.axis_inertia for s in self.stores) / l
        return tuple(replace(s, mass=s.mass + dm, pitch_inertia=s.pitch_inertia + di,
                             segments=(), stores=(), root=None) for s in stations)

    def damping_of(self, mode: int) -> float:
        """Structural damping g_s [-] available to in-vacuo mode number ``mode`` (1 =
        lowest, as everywhere in aeroflut)."""
        g = self.structural_damping
        if isinstance(g, tuple):
            if mode > len(g):
                raise ConfigError("structure.damping", list(g),
                                  f"a list gives g_s per in-vacuo mode: mode {mode} "
                                  f"has none ({len(g)} values)")
            return g[mode - 1]
        return g


def bending_scale(stiffness: float, mass: float, semispan: float) -> float:
    """``(C_kk / (m l^4))^(1/2)`` [rad/s] of a bending stiffness C_kk [N m^2], a mass per
    unit span m [kg/m] and a semispan l [m] (omega_h, docs/theory.md section 1): the
    uncoupled bending modes of the uniform cantilever are ``(beta_n l)^2`` times it; inf
    without mass (a segment whose mass is all in the stores)."""
    return math.inf if mass == 0 else math.sqrt(stiffness / (mass * semispan**4))


def torsion_scale(stiffness: float, inertia: float, semispan: float) -> float:
    """``omega_t = (GJ_eff / (I_alpha l^2))^(1/2)`` [rad/s] of a torsional stiffness GJ_eff
    [N m^2], a pitch inertia per unit span I_alpha [kg m] and a semispan l [m]: the
    uncoupled torsion modes of the uniform wing are ``(2n - 1) (pi/2) omega_t`` (free
    warping, classical); inf without pitch inertia."""
    return math.inf if inertia == 0 else math.sqrt(stiffness / (inertia * semispan**2))


def bending_frequency(section: Wing) -> float:
    """`bending_scale` of a section (its omega_h) [rad/s]."""
    return bending_scale(section.stiffness.bending_stiffness, section.mass, section.semispan)


def torsion_frequency(section: Wing) -> float:
    """`torsion_scale` of a section [rad/s]."""
    return torsion_scale(section.stiffness.GJ_eff, section.pitch_inertia, section.semispan)


@dataclass(frozen=True)
class SpanTotals:
    """The whole wing's inertia and mean stiffness: the sections integrated along the
    span (a varying segment by 3-point Gauss-Legendre, exact for a mass linear along it
    times y^2) and the stores added.

    semispan l [m]
    mass : ``int m dy + sum M`` [kg]
    first_moment : ``int m y dy + sum M y_s``, about the root [kg m]
    static_moment : ``int S_alpha dy + sum M d``, about the elastic axis (centre of mass
        aft positive, as S_alpha) [kg m]
    flap_inertia : ``int m y^2 dy + sum (M y_s^2 + J_b)``, about the chordwise axis
        through the root [kg m^2]
    pitch_inertia : ``int I_alpha dy + sum (I_s + M d^2)``, about the elastic axis [kg m^2]
    bending_stiffness, torsion_stiffness : the span means ``int C_kk dy / l`` and
        ``int GJ_eff dy / l`` [N m^2]
    """

    semispan: float
    mass: float
    first_moment: float
    static_moment: float
    flap_inertia: float
    pitch_inertia: float
    bending_stiffness: float
    torsion_stiffness: float

    @property
    def omega_h(self) -> float:
        """``(EI_mean / (m_mean l^4))^(1/2)`` [rad/s], m_mean = mass / l: the bending
        scale of the whole wing (`bending_scale`)."""
        return bending_scale(self.bending_stiffness, self.mass / self.semispan, self.semispan)

    @property
    def omega_t(self) -> float:
        """``(GJ_mean / (I_mean l^2))^(1/2)`` [rad/s], I_mean = pitch_inertia / l: the
        torsion scale of the whole wing (`torsion_scale`)."""
        return torsion_scale(self.torsion_stiffness, self.pitch_inertia / self.semispan,
                             self.semispan)


#: 3-point Gauss-Legendre stations and weights on [0, 1] (`span_totals`)
_GAUSS_T = (0.5 - math.sqrt(15) / 10, 0.5, 0.5 + math.sqrt(15) / 10)
_GAUSS_W = (5 / 18, 8 / 18, 5 / 18)


def span_totals(wing: Wing) -> SpanTotals:
    """`SpanTotals` of a wing (`Wing.totals`)."""
    pieces = [(s.length, s) for s in wing.segments] or [(wing.semispan, None)]
    y0, acc = 0.0, np.zeros(7)
    for length, seg in pieces:
        if seg is None or not seg.varying:
            sec = wing if seg is None else seg.inboard
            # a uniform piece: int f dy exactly for f = 1, y, y^2 from its own moments
            m, s_a, i_a = sec.mass, sec.static_moment, sec.pitch_inertia
            y1 = y0 + length
            acc += [m * length, m * (y1**2 - y0**2) / 2, s_a * length,
                    m * (y1**3 - y0**3) / 3, i_a * length,
                    sec.stiffness.bending_stiffness * length, sec.stiffness.GJ_eff * length]
        else:
            stations = [(y0 + t * length, w * length, seg.section(t))
                        for t, w in zip(_GAUSS_T, _GAUSS_W, strict=True)]
            for y, w, sec in stations:
                acc += w * np.array([sec.mass, sec.mass * y, sec.static_moment,
                                     sec.mass * y * y, sec.pitch_inertia,
                                     sec.stiffness.bending_stiffness, sec.stiffness.GJ_eff])
        y0 += length
    mass, first, static, flap, pitch, ei, gj = acc
    for s in wing.stores:
        mass += s.mass
        first += s.mass * s.at
        static += s.static_moment
        flap += s.mass * s.at**2 + s.bending_inertia
        pitch += s.axis_inertia
    l = wing.semispan
    return SpanTotals(semispan=l, mass=float(mass), first_moment=float(first),
                      static_moment=float(static), flap_inertia=float(flap),
                      pitch_inertia=float(pitch), bending_stiffness=float(ei / l),
                      torsion_stiffness=float(gj / l))


@dataclass(frozen=True)
class Store:
    """A rigid concentrated mass with no aerodynamic load (an engine, a tank, a tip store).

    at : station from the root along the reference axis [m]; mass M [kg];
    offset : its centre of mass aft of the elastic axis [m] (negative: forward);
    pitch_inertia : about its own centre of mass, the spanwise axis through it [kg m^2]
    bending_inertia : its rotary inertia about the chordwise axis through it, turned by
        the bending slope psi (a CONM2's), kinetic energy ``1/2 J_b psi_dot^2`` [kg m^2]
        (the wing's own rotary inertia is neglected, docs/theory.md section 3)
    """

    at: float
    mass: float
    offset: float = 0.0
    pitch_inertia: float = 0.0
    bending_inertia: float = 0.0

    @property
    def static_moment(self) -> float:
        """S = M offset [kg m] (the store's S_alpha, sign as the wing's)."""
        return self.mass * self.offset

    @property
    def axis_inertia(self) -> float:
        """Pitch inertia about the elastic axis, I + M offset^2 [kg m^2]."""
        return self.pitch_inertia + self.mass * self.offset**2


@dataclass(frozen=True)
class RootSprings:
    """A flexible root: rotational springs at y = 0 (None: rigid, i.e. clamped).

    bending : on the bending rotation psi (the root slope), M_b(0) = k_b psi(0) [N m/rad]
    torsion : on the twist theta, T(0) = k_t theta(0) [N m/rad]
    (0 leaves that rotation free.) The plunge h and, with warping restraint, the warping
    phi stay fixed at the root.
    """

    bending: float | None = None
    torsion: float | None = None

    @property
    def clamped(self) -> bool:
        """True when both rotations are rigid."""
        return self.bending is None and self.torsion is None

    @property
    def free(self) -> str | None:
        """The config key of a spring of 0 (a rotation left free: a rigid-body mode at
        omega = 0), or None."""
        for key, k in (("root.torsion_spring", self.torsion),
                       ("root.bending_spring", self.bending)):
            if k == 0:
                return key
        return None


@dataclass(frozen=True)
class Segment:
    """A piece of the span between two stations, root to tip.

    length : along the reference axis [m]
    inboard : the section at its inboard end (a uniform `Wing` carrying the local chord,
        elastic axis, stiffness and inertia; sweep, density and semispan the wing's)
    outboard : the section at its outboard end, None for a uniform segment
    builder : the section at a fraction t in [0, 1] of the length, for a varying segment
        (its inputs vary linearly; `aeroflut.io.config` builds it through the same section
        functions as every other section)
    """

    length: float
    inboard: Wing
    outboard: Wing | None = None
    builder: Callable[[float], Wing] | None = field(default=None, compare=False, repr=False)

    @property
    def varying(self) -> bool:
        """True when the properties vary along the segment."""
        return self.outboard is not None

    def section(self, t: float) -> Wing:
        """The section at the fraction t of the segment's length [-] (within [0, 1]: a
        fraction from rounded lengths, a strip piece's end, may pass its end by an ulp,
        and a linear input would be extrapolated)."""
        if not self.varying:
            return self.inboard
        if self.builder is None:
            raise ModelError("a varying segment needs a builder of its sections")
        return self.builder(min(max(float(t), 0.0), 1.0))
