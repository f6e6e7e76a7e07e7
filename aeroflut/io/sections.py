"""The cross-section of a config: its structure (a beam, or a laminate by classical
lamination theory, with transverse shear), the section stiffness matrix and the
inertia (totals, the plies' own, or non-structural mass added to them)."""

from __future__ import annotations

import math
from typing import Any

from ..caches import STRUCTURES
from ..errors import ConfigError
from ..limits import (
    MAX_MATERIALS,
    MAX_PLIES,
)
from ..model import laminate as clt
from ..model.section import beam_section, matrix_section
from .fields import checked_choice, checked_mapping, checked_number, with_key


def _laminate(d: dict, path: str) -> clt.Laminate:
    checked_mapping(d, path, {"shear_correction", "materials", "plies"}, {"materials", "plies"})
    k2 = checked_number(d, "shear_correction", path, lo=0, default=1.0)
    mats = d["materials"]
    if not isinstance(mats, dict) or not mats or len(mats) > MAX_MATERIALS:
        raise ConfigError(f"{path}.materials", mats, f"must map 1 to {MAX_MATERIALS} "
                          "material names to their properties")
    materials: dict[str, clt.Material] = {}
    for name, spec in mats.items():
        mp = f"{path}.materials.{name}"
        if isinstance(spec, dict) and "E" in spec:
            checked_mapping(spec, mp, {"E", "nu", "R", "density"}, {"E", "nu", "R", "density"})
            materials[name] = with_key(
                mp, clt.Material.transversely_isotropic,
                checked_number(spec, "E", mp, lo=0, unit="Pa"),
                checked_number(spec, "nu", mp, lo=-1, hi=0.5, hi_open=False),
                checked_number(spec, "R", mp, lo=0),
                checked_number(spec, "density", mp, lo=0, unit="kg/m^3"))
        else:
            keys = {"E1", "E2", "G12", "nu12", "G13", "G23", "density"}
            checked_mapping(spec, mp, keys, keys)
            vals = {k: checked_number(spec, k, mp, lo=None if k == "nu12" else 0) for k in keys}
            materials[name] = with_key(mp, lambda v: clt.Material(**v), vals)
    plies = d["plies"]
    if not isinstance(plies, list) or not plies or len(plies) > MAX_PLIES:
        raise ConfigError(f"{path}.plies", plies, f"must be a list of 1 to {MAX_PLIES} plies")
    out = []
    for i, ply in enumerate(plies):
        pp = f"{path}.plies.{i}"
        ply_keys = {"material", "angle", "thickness"}
        checked_mapping(ply, pp, ply_keys, ply_keys)
        if not isinstance(ply["material"], str) or ply["material"] not in materials:
            raise ConfigError(f"{pp}.material", ply["material"],
                              f"must be one of {', '.join(materials)}")
        angle = checked_number(ply, "angle", pp, lo=-90, hi=90, lo_open=False, hi_open=False,
                               unit="deg")
        out.append(clt.Ply(materials[ply["material"]], math.radians(angle),
                           checked_number(ply, "thickness", pp, lo=0, unit="m")))
    return clt.Laminate(tuple(out), shear_correction=k2)


#: the section kinds of a structure mapping, one of beam / laminate (and beam's shear)
_KINDS = ("beam", "laminate", "shear")


def section_structure(d: dict, chord: float, semispan: float, x0: float, p: str = "structure"):
    """(SectionStiffness, Laminate or None) of a ``structure`` mapping, shared by the
    sections with equal inputs (`caches.STRUCTURES`: the stations of a varying segment
    are the same in every wing of a sweep that changes no structure input)."""
    if isinstance(d, dict):  # a null section kind counts as absent (`keys.ALTERNATIVES`)
        d = {k: v for k, v in d.items() if v is not None or k not in _KINDS}
    key = (repr(d), chord, semispan, x0)
    hit = STRUCTURES.get(key)
    if hit is None:
        hit = _new_structure(d, chord, semispan, x0, p)
        STRUCTURES.put(key, hit)
    return hit


def _new_structure(d: dict, chord: float, semispan: float, x0: float, p: str):
    checked_mapping(d, p, {"warping", "beam", "shear", "laminate", "damping"}, {"warping"})
    restrained = checked_choice(d, "warping", p, ("free", "restrained")) == "restrained"
    if ("beam" in d) == ("laminate" in d):
        raise ConfigError(p, sorted(k for k in d if k in ("beam", "laminate")),
                          f"give exactly one of {p}.beam or {p}.laminate")
    if "laminate" in d:
        if "shear" in d:
            raise ConfigError(f"{p}.shear", d["shear"],
                              "not used with a laminate (shear comes from G13, G23)")
        lam = _laminate(d["laminate"], f"{p}.laminate")
        C5 = clt.condense_axial(clt.section_stiffness_matrix(lam, chord))
        A, B, D = clt.abd(lam)
        st = matrix_section(C5, offset=x0, restrained=restrained, A=A, B=B, D=D)
        return st, lam
    bp = f"{p}.beam"
    beam = checked_mapping(d["beam"], bp, {"EI", "GJ", "EGamma", "K"}, {"EI", "GJ"})
    EI = checked_number(beam, "EI", bp, lo=0, unit="N m^2")
    GJ = checked_number(beam, "GJ", bp, lo=0, unit="N m^2")
    eg = checked_number(beam, "EGamma", bp, lo=0, default=None, null_ok=True, unit="N m^4")
    K = checked_number(beam, "K", bp, default=0.0, unit="N m^2")
    shear = {"R": 0.0, "thickness_ratio": 0.2, "poisson": 0.3, "kappa2": 1.0}
    if d.get("shear") is not None:
        sp = f"{p}.shear"
        s = checked_mapping(d["shear"], sp, set(shear))
        shear = {
            "R": checked_number(s, "R", sp, lo=0, lo_open=False, default=0.0),
            "thickness_ratio": checked_number(s, "thickness_ratio", sp, lo=0, default=0.2),
            "poisson": checked_number(s, "poisson", sp, lo=-1, hi=0.5, hi_open=False, default=0.3),
            "kappa2": checked_number(s, "kappa2", sp, lo=0, default=1.0),
        }
    st = with_key(bp, lambda: beam_section(EI, GJ, chord, semispan, EGamma=eg, K=K,
                                           restrained=restrained, **shear))
    return st, None


def section_from(g: dict, structure: dict, inertia: Any, semispan: float,
                 prefix: str = "", massless: bool = False) -> dict[str, Any]:
    """The section properties of `Wing` (chord, elastic axis, stiffness, inertia) from the
    geometry, structure and inertia mappings; error keys start with ``prefix``;
    ``massless``: the beam's ``mass`` may be 0 (a segment whose mass the stores carry;
    the top-level section is the reference of omega_h and needs its own)."""
    gp = f"{prefix}geometry"
    chord = checked_number(g, "chord", gp, lo=0, unit="m")
    a = checked_number(g, "elastic_axis", gp, lo=-1, hi=1)
    b = chord / 2
    stiffness, lam = section_structure(structure, chord, semispan, a * b, f"{prefix}structure")
    mass, x_alpha, i_alpha = _inertia(inertia or {}, lam, b, a * b, f"{prefix}inertia",
                                      massless)
    return {"chord": chord, "elastic_axis": a, "stiffness": stiffness, "mass": mass,
            "cg_offset": x_alpha, "pitch_inertia": i_alpha}


_TOTALS = ("mass", "cg_offset", "pitch_inertia")


#: relative slack of the check that a laminate's total mass is at least its plies': a
#: total copied from `aeroflut check` (6 significant digits) passes [-]
INERTIA_RTOL = 1e-5


_ADDED = ("added_mass", "added_cg_offset", "added_pitch_inertia")


def _inertia(d: dict, lam: clt.Laminate | None, b: float, x0: float, p: str = "inertia",
             massless: bool = False):
    """(m [kg/m], x_alpha [-], I_alpha [kg m]) of the section (module docstring).

    Beam data: the three totals, required. A laminate: the plies' own values
    (`laminate.mass_properties`), plus the non-structural mass ``added_mass`` [kg/m] at
    ``added_cg_offset`` [semichords aft of the pitch axis] with ``added_pitch_inertia``
    [kg m] about its own centre of mass (parallel axes: I_alpha = I_plies + m_ns
    (x_ns b)^2 + I_ns); or the section's totals, all three, which replace the plies'
    values (a laminate that models the stiffness of a section whose inertia is known
    apart), m at least the plies' own. ``p``: the key of the inertia mapping;
    ``massless``: beam data may give m = 0 (then S_alpha = 0 and I_alpha >= 0).
    """
    if lam is None:
        checked_mapping(d, p, set(_TOTALS) | set(_ADDED), set(_TOTALS))
        for key in _ADDED:
            if key in d:
                raise ConfigError(f"{p}.{key}", d[key], "only with structure.laminate (with "
                                  "beam data inertia.mass etc. are the section's totals)")
    else:
        checked_mapping(d, p, set(_TOTALS) | set(_ADDED))
    if lam is not None:
        m0, s0, i0 = clt.mass_properties(lam, 2 * b, x0)
        totals = [k for k in _TOTALS if k in d]
        if totals and any(k in d for k in _ADDED):
            raise ConfigError(p, sorted(d), "give either the section's totals (mass, "
                              "cg_offset, pitch_inertia) or the non-structural mass "
                              "added to the plies' (added_mass, added_cg_offset, "
                              "added_pitch_inertia), not both")
        total = checked_number(d, "mass", p, lo=0, unit="kg/m") if "mass" in d else None
        if total is not None and total < m0 * (1 - INERTIA_RTOL):
            raise ConfigError(f"{p}.mass", d["mass"], f"is below the plies' own mass "
                              f"{m0:.6g} kg/m: inertia.mass is the section's total (plies "
                              "included); non-structural mass is inertia.added_mass")
        if totals and len(totals) < len(_TOTALS):
            missing = next(k for k in _TOTALS if k not in d)
            raise ConfigError(f"{p}.{missing}", None, "with a laminate give all three "
                              "totals (plies included) or none; inertia.added_mass adds "
                              "non-structural mass to the plies' own")
        if not totals:
            ma = checked_number(d, "added_mass", p, lo=0, lo_open=False, default=0.0, unit="kg/m")
            xa = checked_number(d, "added_cg_offset", p, default=0.0)
            ia = checked_number(d, "added_pitch_inertia", p, lo=0, lo_open=False, default=0.0,
                                unit="kg m")
            mass, s_alpha = m0 + ma, s0 + ma * xa * b
            return mass, s_alpha / (mass * b), i0 + ma * (xa * b) ** 2 + ia
    mass = checked_number(d, "mass", p, lo=0, lo_open=not massless, unit="kg/m")
    x_alpha = checked_number(d, "cg_offset", p)
    if mass == 0:  # all of it in the stores: no static moment, a pitch inertia >= 0
        return 0.0, x_alpha, checked_number(d, "pitch_inertia", p, lo=0, lo_open=False,
                                            unit="kg m")
    i_alpha = checked_number(d, "pitch_inertia", p, lo=0, unit="kg m")
    check_definite_mass(mass, x_alpha, i_alpha, b, p)
    return mass, x_alpha, i_alpha


def check_definite_mass(mass: float, x_alpha: float, i_alpha: float, b: float, p: str) -> None:
    """A ConfigError on ``{p}.pitch_inertia`` unless the section mass [[m, S_alpha],
    [S_alpha, I_alpha]] is positive definite: I_alpha > S_alpha^2 / m = m (x_alpha b)^2
    (m [kg/m] > 0, x_alpha [-], I_alpha [kg m], b [m])."""
    s_alpha = mass * x_alpha * b
    if i_alpha <= s_alpha**2 / mass:
        raise ConfigError(f"{p}.pitch_inertia", i_alpha,
                          f"must exceed m (x_alpha b)^2 = {s_alpha**2 / mass:g} kg m "
                          "(positive definite section mass)")
