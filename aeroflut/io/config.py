"""Wing configuration files: YAML in SI units, validated once, turned into a `Problem`.

Every key, its unit and what is allowed (the contract of the YAML file)::

    name: text                       # optional, defaults to the file name
    geometry:
      semispan: l        [m]   > 0, along the reference axis
      chord: c           [m]   > 0, normal to the reference axis
      sweep: Lambda      [deg] in (-90, 90), positive aft
      elastic_axis: a    [-]   in (-1, 1), x0/b, semichords aft of midchord
    structure:
      warping: free | restrained
      beam:                          # exactly one of beam / laminate
        EI: [N m^2] > 0;  GJ: [N m^2] > 0;  EGamma: [N m^4] > 0 or null (EI c^2/12)
        K: [N m^2] bending-torsion coupling of 1/2 (EI h''^2 + 2 K h'' theta' + GJ
           theta'^2), default 0; K > 0 is wash-out; EI GJ > K^2
      shear:                         # optional (beam only); absent or R: 0 = rigid in shear
        R: E/G' [-] >= 0;  thickness_ratio: H* = H/b [-] > 0;  poisson: nu [-] in (-1, 0.5];
        kappa2: K^2 [-] > 0
      damping: g_s [-] >= 0, structural damping, stiffness K (1 + i g_s) (default 0);
               or a list, one g_s per in-vacuo mode (at least analysis.n_modes values)
      laminate:
        shear_correction: K^2 [-] > 0 (default 1)
        materials: {NAME: {E1, E2, G12 [Pa], nu12 [-], G13, G23 [Pa], density [kg/m^3]}
                    or {E [Pa], nu [-], R [-], density [kg/m^3]} (transversely isotropic)}
        plies: [{material: NAME, angle: [deg] from the span axis toward the leading
                 edge, thickness: [m]}, ...]      # bottom to top
    inertia:                         # the section's totals, required with beam:
      mass: m [kg/m] > 0;  cg_offset: x_alpha [-] (semichords aft of the elastic axis);
      pitch_inertia: I_alpha [kg m] > m (x_alpha b)^2, about the elastic axis
      # with a laminate: absent = the plies' own values; or all three totals, which
      # replace the plies' (m >= the plies' mass); or non-structural mass added to them:
      added_mass: m_ns [kg/m] >= 0;  added_cg_offset: x_ns [-] (semichords aft of the
      elastic axis, default 0);  added_pitch_inertia: I_ns [kg m] >= 0 about its own
      centre of mass (default 0): I_alpha = I_plies + m_ns (x_ns b)^2 + I_ns
    flow:                            # exactly one of density / altitude
      density: rho [kg/m^3] > 0
      speed_of_sound: a [m/s] > 0 (only with density; default 340.294, ISA sea level)
      altitude: H [m] in [0, 20000], geopotential: rho and a of the 1976 standard
                atmosphere (aeroflut.model.atmosphere)
    aero:                            # optional: the aerodynamic theory and its options
      theory: strip | quasi-steady | dlm | corrected-strip (aeroflut.aero.theory.THEORIES;
              default strip: Theodorsen + Barmby; quasi-steady: the same with C(k) = 1;
              dlm: the doublet-lattice lifting surface of panelaero on the exact modes;
              corrected-strip: strip theory with each piece's c_l_alpha, a_c from the
              steady vortex lattice)
      # strip and quasi-steady:
      lift_slope: c_l_alpha [1/rad] > 0 (default 2 pi)
      aerodynamic_center: a_c [-] in (-1, 1), semichords aft of midchord (default -0.5)
      compressibility: none | prandtl-glauert (c_l_alpha / (1 - M_n^2)^(1/2) at the
                       normal Mach number of the flutter/divergence point, matched)
      # dlm:
      mach: matched | M [-] in [0, 1): the free-stream Mach number of the generalised
            forces (default matched: each critical point's own, recomputed per iterate;
            a fixed M reuses them across speeds)
      panels_chordwise: boxes per streamwise strip [-] in [1, 200] (default 12)
      panels_spanwise: strips on the half wing [-] in [1, 200] (default 48)
      # corrected-strip: mach (of its steady lattice), panels_chordwise, panels_spanwise
      # as dlm's; pieces: pieces of the span with their own c_l_alpha, a_c [-] in
      # [1, 200] (default 24)
    analysis:                        # optional; see aeroflut.model.wing.Analysis
      n_modes [-] in [1, 100]; k_min, k_max [-] > 0, k_max <= 1e8 k_min;
      speed_max [m/s] > 0 or null; steps_per_decade [-] in [2, 1000];
      lambda_div_max [-] in (0, 1000]; search: auto | tracking | modal
    segments:                        # optional: a span-varying wing, root to tip
      - length: [m] > 0 along the reference axis; the lengths sum to geometry.semispan
                (within LENGTH_RTOL relative)
        geometry:  {chord, elastic_axis}              # as above
        structure: {beam, shear, laminate}            # as above (one of beam / laminate)
        inertia:   {mass, cg_offset, pitch_inertia}   # as above (cg_offset in semichords
                                                      # of the local chord); here mass
                                                      # may be 0 (then pitch_inertia >= 0):
                                                      # the stores carry it
        aero:      {lift_slope [1/rad] > 0, aerodynamic_center [-] in (-1, 1)}
                   # strip theories only: the segment's own c_l_alpha and a_c (Yates);
                   # absent: the top-level aero's
        # every key not given is inherited from the top level (a segment's beam or
        # laminate replaces the other kind); any number may be [inboard, outboard]:
        # linear along the segment. sweep, semispan, warping and damping are one value
        # for the whole wing (the top level's).
    stations:                        # optional, instead of segments: a station table
      file: PATH.csv (relative to the YAML file; columns y [m], EI, GJ [N m^2], and
            optionally K [N m^2], EGamma [N m^4], mass [kg/m], cg_offset [-],
            pitch_inertia [kg m], chord [m], elastic_axis [-], lift_slope [1/rad],
            aerodynamic_center [-]: `aeroflut.io.stations`)
      interpolation: constant | linear
      sha256, columns, rows: written by the reader (the table as read), or inline
    stores:                          # optional rigid concentrated masses, no air load,
                                     # or a store table {file: PATH.csv} (as stations)
      - at: [m] in [0, semispan], from the root along the reference axis
        mass: M [kg] >= 0
        offset: [m], its centre of mass aft of the elastic axis (default 0)
        pitch_inertia: [kg m^2] >= 0 about its own centre of mass, the spanwise axis
                       through it (default 0)
        bending_inertia: [kg m^2] >= 0, its rotary inertia about the chordwise axis
                         through it, turned by the bending slope (a CONM2's; default 0)
        # at the root (0) a clamped root holds it still; at the tip (semispan) it loads
        # the tip conditions
    root:                            # optional; absent, null or both null: clamped
      bending_spring: k_b [N m/rad] >= 0 on the root slope psi, or null (rigid)
      torsion_spring: k_t [N m/rad] >= 0 on the root twist theta, or null (rigid)

Unknown keys are errors. All checks raise `ConfigError(key, value, allowed)`. Counts are
bounded (`aeroflut.limits`: 1 to 1000 plies, 1 to 100 materials, at most 100 damping
values); the file itself is read by `aeroflut.io.yamlio` (UTF-8, no duplicate keys, bounded
nesting and aliases).
"""

from __future__ import annotations

import copy
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..aero.theory import DEFAULT_THEORY, THEORIES, AerodynamicTheory, taking, theory_class
from ..caches import WINGS
from ..errors import NO_VALUE, ConfigError
from ..limits import (
    MAX_DAMPING_VALUES,
    MAX_K_DECADES,
    MAX_LAMBDA_DIV,
    MAX_MAGNITUDE,
    MAX_MODES,
    MAX_STEPS_PER_DECADE,
)
from ..model.aero import COMPRESSIBILITY, QUARTER_CHORD, THIN_AIRFOIL_LIFT_SLOPE
from ..model.atmosphere import A0, ALTITUDE_MAX, ALTITUDE_MIN
from ..model.flight import FlightCondition
from ..model.section import STRAINS, SectionStiffness
from ..model.wing import Wing
from .fields import checked_choice, checked_integer, checked_mapping, checked_number
from .keys import set_keys
from .problem import SEARCHES, Analysis, Problem
from .sections import section_from
from .segments import (
    describe_span,
    refuse_segment_aero,
    root_from,
    segments_from,
    stores_from,
)
from .stations import naming_rows, read_tables, with_tables
from .yamlio import YamlLimitError, read_yaml, yaml_value

_SECTIONS = {"name", "geometry", "structure", "inertia", "flow", "aero", "analysis",
             "segments", "stations", "stores", "root"}
#: the sections of the airframe (the `Wing`; the name apart)
_AIRFRAME = ("geometry", "structure", "inertia", "segments", "stations", "stores", "root")

#: the wing, figure (figures/) and study (studies/) configs shipped with aeroflut (package
#: data: the configs/ directory of the repository)
CONFIG_DIR = Path(__file__).parents[1] / "configs"


def problem_from_dict(raw: dict, *, name: str = "wing", base: str | Path | None = None
                      ) -> Problem:
    """Validate a configuration mapping and build the `Problem` (all SI, angles in rad):
    the `Wing` of its geometry, structure, inertia, segments (or station table), stores
    and root, the `FlightCondition` of its flow, the theory of its aero section and its
    `Analysis`. A table not yet read (`stations.read_tables`) is read relative to
    ``base`` (default: the working directory); the problem's config holds it read."""
    raw = read_tables(copy.deepcopy(raw), base)
    checked_mapping(raw, "", _SECTIONS, {"geometry", "structure", "flow"})
    g = raw["geometry"]
    if isinstance(g, dict) and "elastic_axis" not in g and isinstance(raw["structure"], dict) \
            and raw["structure"].get("laminate") is not None:
        raise ConfigError("geometry.elastic_axis", NO_VALUE, "missing required key; with a "
                          "laminate 0 (midchord, the plate's shear centre) is the natural "
                          "choice")
    nm = raw.get("name", name)
    # every problem of the same airframe shares its wing (`caches.WINGS`), whatever its
    # flow, theory and analysis: a sweep over those builds no wing
    key = repr((nm, *(raw.get(k) for k in _AIRFRAME)))
    wing = WINGS.get(key)
    built, rows = with_tables(raw, g.get("semispan") if isinstance(g, dict) else None)
    parts = _airframe(built) if wing is None else None
    flight = _flow(raw["flow"])
    theory = _aero(raw.get("aero") or {})
    naming_rows(lambda: refuse_segment_aero(built, theory), raw, rows)
    analysis = _analysis(raw.get("analysis") or {})
    damping = _damping(raw["structure"].get("damping", 0.0), analysis.n_modes)
    if wing is None:
        wing = naming_rows(lambda: _wing(built, parts, nm, damping), raw, rows)
        WINGS.put(key, wing)
    return Problem(wing=wing, flight=flight, theory=theory, analysis=analysis, config=raw)


def _airframe(raw: dict) -> dict[str, Any]:
    """The validated geometry and section of a config (`Wing` fields, SI)."""
    g = raw["geometry"]
    checked_mapping(g, "geometry", {"semispan", "chord", "sweep", "elastic_axis"},
                    {"semispan", "chord", "sweep", "elastic_axis"})
    semispan = checked_number(g, "semispan", "geometry", lo=0, unit="m")
    sweep = checked_number(g, "sweep", "geometry", lo=-90, hi=90, unit="deg")
    section = section_from(g, raw["structure"], raw.get("inertia"), semispan)
    return {"semispan": semispan, "sweep": math.radians(sweep), **section}


def _wing(raw: dict, parts: dict[str, Any], name: Any,
          damping: float | tuple[float, ...]) -> Wing:
    """The `Wing` of a config's airframe sections (`_AIRFRAME`): its geometry and section
    (`_airframe`), structural damping g_s [-], segments, stores and root, validated."""
    if not isinstance(name, str):
        raise ConfigError("name", name, "must be text")
    wing = Wing(name=name, structural_damping=damping, **parts)
    segments = segments_from(raw, wing)
    stores = stores_from(raw.get("stores"), wing.semispan)
    root = root_from(raw.get("root"))
    if segments or stores or root is not None:
        wing = replace(wing, segments=segments, stores=stores, root=root)
    if wing.totals.mass == 0:
        raise ConfigError("segments", [s.length for s in segments], "every segment has "
                          "inertia.mass 0 and no store carries any: the wing has no mass")
    return wing


#: an alias of `problem_from_dict` (it returns the `Problem`)
wing_from_dict = problem_from_dict


def _flow(d: dict) -> FlightCondition:
    """The `FlightCondition` of the flow section: density and speed of sound, or the
    standard atmosphere's at an altitude."""
    p = "flow"
    checked_mapping(d, p, {"density", "speed_of_sound", "altitude"})
    given = sorted(k for k in ("density", "altitude") if d.get(k) is not None)
    if len(given) != 1:
        raise ConfigError(p, given, "give exactly one of flow.density or flow.altitude "
                          "(null counts as absent)")
    if given == ["altitude"]:
        if d.get("speed_of_sound") is not None:
            raise ConfigError(f"{p}.speed_of_sound", d["speed_of_sound"],
                              "only with flow.density (flow.altitude sets it)")
        h = checked_number(d, "altitude", p, lo=ALTITUDE_MIN, hi=ALTITUDE_MAX, lo_open=False,
                           hi_open=False, unit="m")
        return FlightCondition.at_altitude(h)
    density = checked_number(d, "density", p, lo=0, unit="kg/m^3")
    a = A0 if d.get("speed_of_sound") is None else checked_number(d, "speed_of_sound", p, lo=0,
                                                                  unit="m/s")
    return FlightCondition(density=density, speed_of_sound=a, altitude=None)


def _aero(d: dict) -> AerodynamicTheory:
    """The aerodynamic theory of the aero section (`aero.theory.THEORIES`) with its
    options: a key of another theory is refused, naming the theories that take it."""
    p = "aero"
    own = theory_class(d.get("theory", DEFAULT_THEORY)) if isinstance(d, dict) else None
    foreign = own is None or any(k != "theory" and k not in own.options for k in d)
    # every theory's options (each theory's module imported) only for a key not its own
    options = ({k for name in THEORIES for k in theory_class(name).options} if foreign
               else set(own.options))
    checked_mapping(d, p, {"theory"} | options)
    cls = own
    for key in d:
        if key != "theory" and key not in cls.options:
            why = cls.refused.get(key)
            raise ConfigError(f"{p}.{key}", d[key], f"an option of aero.theory "
                              f"{', '.join(taking(key))}, not of {cls.name}"
                              + (f": {why}" if why else ""))
    if cls.on_lattice:
        return cls(**_lattice_options(d, cls.counts))
    return cls(
        lift_slope=checked_number(d, "lift_slope", p, lo=0, default=THIN_AIRFOIL_LIFT_SLOPE,
                                  unit="1/rad"),
        aerodynamic_center=checked_number(d, "aerodynamic_center", p, lo=-1, hi=1,
                                          default=QUARTER_CHORD),
        compressibility=checked_choice(d, "compressibility", p, COMPRESSIBILITY, "none"))


def _lattice_options(d: dict, counts: dict[str, tuple[int, int]]) -> dict[str, Any]:
    """The options of a theory on lattice boxes (`AerodynamicTheory.on_lattice`: dlm,
    corrected-strip): its Mach number (``matched``, the default, or a fixed M [-] in
    [0, 1)) and its integer options ``counts`` ({key: (default, most)}: the boxes, and
    corrected strip's pieces of the span)."""
    from ..aero.dlm import MATCHED

    p = "aero"
    mach = d.get("mach", MATCHED)
    matched = mach == MATCHED
    if not matched and (isinstance(mach, bool) or not isinstance(mach, (int, float))
                        or not 0 <= mach < 1):
        raise ConfigError(f"{p}.mach", mach, f"must be {MATCHED} or a free-stream Mach "
                          "number in [0, 1) (a subsonic kernel)")
    return {"mach": 0.0 if matched else float(mach), "matched": matched,
            **{key: checked_integer(d, key, p, 1, most, default)
               for key, (default, most) in counts.items()}}


def _damping(v: Any, n_modes: int) -> float | tuple[float, ...]:
    """structure.damping: g_s >= 0, or a list of at least n_modes such values."""
    key = "structure.damping"

    def one(x: Any) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not 0 <= x <= MAX_MAGNITUDE:
            raise ConfigError(key, v, "must be a number g_s >= 0 [-] or a list of them, "
                              "one per in-vacuo mode")
        return float(x)

    if isinstance(v, list):
        if not n_modes <= len(v) <= MAX_DAMPING_VALUES:
            raise ConfigError(key, v, f"a list gives g_s per in-vacuo mode: at least "
                              f"analysis.n_modes = {n_modes} values, at most "
                              f"{MAX_DAMPING_VALUES}")
        return tuple(one(x) for x in v)
    return one(v)


# ------------------------------------------------------------ span-varying wings


def _analysis(d: dict) -> Analysis:
    p = "analysis"
    fields = Analysis.__dataclass_fields__
    checked_mapping(d, p, set(fields))
    base = Analysis()
    k_min = checked_number(d, "k_min", p, lo=0, default=base.k_min)
    k_max = checked_number(d, "k_max", p, lo=k_min, hi=k_min * 10**MAX_K_DECADES, hi_open=False,
                           default=base.k_max)
    return Analysis(
        n_modes=checked_integer(d, "n_modes", p, 1, MAX_MODES, base.n_modes),
        k_min=k_min,
        k_max=k_max,
        speed_max=checked_number(d, "speed_max", p, lo=0, default=None, null_ok=True, unit="m/s"),
        steps_per_decade=checked_integer(d, "steps_per_decade", p, 2, MAX_STEPS_PER_DECADE,
                                         base.steps_per_decade),
        lambda_div_max=checked_number(d, "lambda_div_max", p, lo=0, hi=MAX_LAMBDA_DIV,
                                      hi_open=False, default=base.lambda_div_max),
        search=checked_choice(d, "search", p, SEARCHES, base.search),
    )


def parse_override(item: str) -> tuple[str, Any]:
    """``"structure.shear.R=50"`` -> ("structure.shear.R", 50); the value is read as YAML."""
    if "=" not in item:
        raise ConfigError("--set", item, "must be KEY=VALUE, e.g. geometry.sweep=-30")
    key, text = item.split("=", 1)
    try:
        value = yaml_value(text)
    except yaml.YAMLError:
        value = text
    except YamlLimitError as exc:
        raise ConfigError("--set", item, str(exc)) from None
    return key.strip(), value


def load_config(path: str | Path, overrides: dict[str, Any] | list[str] | None = None) -> Problem:
    """Read, override and validate a wing configuration file (YAML, SI units): the
    `Problem` (wing, flight condition, aerodynamic theory, analysis).

    overrides : {dotted key: value} or ["key=value", ...] applied before validation; a
    brace group sets several keys (``structure.laminate.plies.{0,1,4,5}.angle=-20``), a
    shortcut its key (``altitude=5000``), and a key replaces its alternatives
    (``flow.altitude`` the density: `keys.set_keys`).
    """
    raw = read_yaml(path)
    items = overrides.items() if isinstance(overrides, dict) else map(parse_override,
                                                                     overrides or [])
    set_keys(raw, items)
    # the tables after the overrides (one may name another file), beside the YAML file
    return problem_from_dict(read_tables(raw, Path(path).parent), name=Path(path).stem)


def describe_section(wing: Wing) -> dict[str, Any]:
    """Derived section properties for `aeroflut check` (SI units).

    ``C`` is over ``strains``: all five, or only [kappa, tau, kappa_w] when the section is
    rigid in transverse shear (``rigid_shear``: gamma = gamma_w = 0, the stiffnesses
    C_gg, C_gwgw infinite); ``shear_compliance`` is the inverse of the shear block
    (zero when rigid); ``K`` = -2 C_kt the bending-torsion coupling [N m^2]; ``span``
    the whole model (`segments.describe_span`: segments, stores, root, totals).
    """
    st: SectionStiffness = wing.stiffness
    rigid = not np.any(st.shear_compliance)
    n = 3 if rigid else len(STRAINS)
    out: dict[str, Any] = {
        "name": wing.name,
        "omega_h": wing.omega_h,
        "aspect_ratio": wing.aspect_ratio,
        "warping": "restrained" if st.restrained else "free",
        "rigid_shear": bool(rigid),
        "C": st.matrix()[:n, :n].tolist(),
        "strains": list(STRAINS[:n]),
        "shear_compliance": np.asarray(st.shear_compliance).tolist(),
        "GJ_eff": st.GJ_eff,
        "K": st.coupling_stiffness,
        "shear_offset_e": st.offset,
        "mass": wing.mass,
        "static_moment": wing.static_moment,
        "pitch_inertia": wing.pitch_inertia,
    }
    if "E1" in st.extras:
        out["E1"], out["E2"] = st.extras["E1"], st.extras["E2"]
    else:
        ckk = st.bending_stiffness
        cgg, cww = st.shear_stiffness
        out["E1"] = float(ckk / (wing.semispan**2 * cgg))
        out["E2"] = float(st.twist_stiffness / cww)
    for key in ("A", "B", "D"):
        if key in st.extras:
            out[key] = np.asarray(st.extras[key]).tolist()
    out["span"] = describe_span(wing)
    return out
