"""The span-varying parts of a config: segments (each inheriting the top level's keys,
any number linear along it as [inboard, outboard]), stores and the root springs."""

from __future__ import annotations

import copy
from dataclasses import fields, replace
from typing import Any

from ..aero.theory import AerodynamicTheory, taking
from ..caches import STRUCTURES
from ..errors import ConfigError
from ..limits import (
    MAX_SEGMENTS,
    MAX_STORES,
)
from ..model.wing import RootSprings, Segment, Store, Wing
from .fields import checked_mapping, checked_number
from .sections import check_definite_mass, section_from, section_structure

#: the keys a segment may set (the rest is one value for the whole wing)
_SEGMENT_KEYS = {"length": None, "geometry": {"chord", "elastic_axis"},
                 "structure": {"beam", "shear", "laminate"},
                 "inertia": {"mass", "cg_offset", "pitch_inertia"},
                 "aero": {"lift_slope", "aerodynamic_center"}}


#: the sections a segment may give (each a mapping)
_SEGMENT_SECTIONS = ("geometry", "structure", "inertia", "aero")


#: relative tolerance of the segment lengths' sum against geometry.semispan
LENGTH_RTOL = 1e-9


def segments_from(raw: dict, wing: Wing) -> tuple[Segment, ...]:
    """The segments of the ``segments:`` list, root to tip (`Segment`; module docstring)."""
    items = raw.get("segments")
    if items is None:
        return ()
    if not isinstance(items, list) or not items or len(items) > MAX_SEGMENTS:
        raise ConfigError("segments", items, f"must be a list of 1 to {MAX_SEGMENTS} "
                          "segments, root to tip")
    # a segment's aero is its own; absent keys are the theory's (the top-level aero)
    base = {"geometry": {k: raw["geometry"][k] for k in ("chord", "elastic_axis")},
            "structure": raw["structure"], "inertia": raw.get("inertia") or {}, "aero": {}}
    out, total = [], 0.0
    for i, seg in enumerate(items):
        p = f"segments.{i}"
        checked_mapping(seg, p, set(_SEGMENT_KEYS), {"length"})
        length = checked_number(seg, "length", p, lo=0, unit="m")
        for key in _SEGMENT_SECTIONS:
            if seg.get(key) is not None:
                checked_mapping(seg[key], f"{p}.{key}",
                                _SEGMENT_KEYS[key] | WING_LEVEL.get(key, set()))
                for k in WING_LEVEL.get(key, set()) & set(seg[key]):
                    raise ConfigError(f"{p}.{key}.{k}", seg[key][k],
                                      f"one value for the whole wing: set {key}.{k}")
        merged = _inherit(base, seg)
        _check_pairs(merged, p)
        ends = [_section_of(wing, _at(merged, t), p) for t in (0.0, 1.0)]
        varying = _has_pairs(merged) and _at(merged, 0.0) != _at(merged, 1.0)
        out.append(Segment(length=length, inboard=ends[0],
                           outboard=ends[1] if varying else None,
                           builder=_Stations(wing, merged, p) if varying else None))
        total += length
    if abs(total - wing.semispan) > LENGTH_RTOL * wing.semispan:
        raise ConfigError("segments", [s.length for s in out],
                          f"the lengths sum to {total:.12g} m, not geometry.semispan = "
                          f"{wing.semispan:.12g} m (within {LENGTH_RTOL:g} relative)")
    return tuple(out)


#: keys of the top-level sections that no segment may set
WING_LEVEL = {"geometry": {"semispan", "sweep"}, "structure": {"warping", "damping"}}


def _inherit(base: dict, seg: dict) -> dict:
    """The segment's geometry, structure, inertia and aero over the top level's (aero: over
    none, its keys absent are the theory's): mappings merge
    key by key, anything else (a value, a list of plies) replaces; a segment's beam or
    laminate replaces the inherited one of the other kind (and its shear data)."""
    def merge(a, b):
        if isinstance(a, dict) and isinstance(b, dict):
            out = dict(a)
            for k, v in b.items():
                out[k] = merge(a[k], v) if k in a else copy.deepcopy(v)
            return out
        return copy.deepcopy(b)

    merged = copy.deepcopy(base)
    own = seg.get("structure") or {}
    if own.get("laminate") is not None:
        merged["structure"] = {k: v for k, v in merged["structure"].items()
                               if k not in ("beam", "shear")}
    elif own.get("beam") is not None:
        merged["structure"] = {k: v for k, v in merged["structure"].items() if k != "laminate"}
    for key in _SEGMENT_SECTIONS:
        if seg.get(key) is not None:
            merged[key] = merge(merged[key], seg[key])
    return merged


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_pair(v: Any) -> bool:
    return isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v)


def _check_pairs(d: Any, path: str) -> None:
    """Every list of values is an [inboard, outboard] pair of two numbers."""
    items = d.items() if isinstance(d, dict) else enumerate(d) if isinstance(d, list) else ()
    for k, v in items:
        key = f"{path}.{k}"
        if isinstance(v, list) and not any(isinstance(x, (dict, list)) for x in v):
            if not _is_pair(v):
                raise ConfigError(key, v, "must be a number or [inboard, outboard]: a list "
                                  "of two numbers (linear along the segment)")
        else:
            _check_pairs(v, key)


def _has_pairs(d: Any) -> bool:
    if _is_pair(d):
        return True
    if isinstance(d, dict):
        return any(_has_pairs(v) for v in d.values())
    return isinstance(d, list) and any(_has_pairs(v) for v in d)


def _lerp(a: float, b: float, t: float) -> float:
    """The value of an [inboard, outboard] pair at the fraction t of the segment."""
    return a if t == 0 else b if t == 1 else (1 - t) * a + t * b


def _at(d: Any, t: float) -> Any:
    """The mapping with every [inboard, outboard] pair at the fraction t of the segment."""
    return _Interpolation(d)(t)


_PAIR, _DICT, _LIST, _LEAF = range(4)


class _Interpolation:
    """``t -> _at(d, t)`` with the walk through d done once (a varying segment's builder
    is asked for ~100 stations): new dicts and lists at every t, the other leaves as they
    are. A plain object, so that a wing with a varying segment pickles (process pools)."""

    def __init__(self, d: Any):
        self.plan = self._plan(d)

    @classmethod
    def _plan(cls, d: Any) -> tuple:
        if _is_pair(d):
            return (_PAIR, *d)
        if isinstance(d, dict):
            return (_DICT, [(k, cls._plan(v)) for k, v in d.items()])
        if isinstance(d, list):
            return (_LIST, [cls._plan(v) for v in d])
        return (_LEAF, d)

    def __call__(self, t: float) -> Any:
        return self._value(self.plan, t)

    @classmethod
    def _value(cls, plan: tuple, t: float) -> Any:
        kind = plan[0]
        if kind == _PAIR:
            a, b = plan[1:]
            return a if t == 0 else b if t == 1 else (1 - t) * a + t * b
        if kind == _DICT:
            return {k: cls._value(v, t) for k, v in plan[1]}
        if kind == _LIST:
            return [cls._value(v, t) for v in plan[1]]
        return plan[1]


#: the fields of a beam section (`Wing`) that are its inputs as read: (field, section,
#: key) of the merged inputs (`_Stations`)
_INPUT_FIELDS = (("chord", "geometry", "chord"), ("elastic_axis", "geometry", "elastic_axis"),
                 ("mass", "inertia", "mass"), ("cg_offset", "inertia", "cg_offset"),
                 ("pitch_inertia", "inertia", "pitch_inertia"),
                 ("lift_slope", "aero", "lift_slope"),
                 ("aerodynamic_center", "aero", "aerodynamic_center"))


class _Stations:
    """The section at a fraction t of a varying segment (`Segment.builder`): that of its
    merged inputs at t (`_Interpolation`), the same bits as `_section_of` gives them.

    A tapered wing's chain asks for about a hundred stations a solve, so a beam
    segment's stations skip what its ends (its inboard and outboard sections, read by
    `_section_of`) have checked: every config number's range is an interval, which
    holds all along a segment where it holds at both ends (but the gap of magnitudes
    below `limits.MIN_POSITIVE`, which a linear input from a zero end crosses only in
    a fraction ~1e-30 of the segment), and the keys are the same all along. The fields
    that are inputs as read (`_INPUT_FIELDS`) are taken at t; what the ends do not
    imply is checked at every station: the stiffness of the structure at t
    (`sections.section_structure`: a positive definite beam) and a positive definite
    section mass (`sections.check_definite_mass`). A laminate's inertia comes from its
    plies: its stations take `_section_of`. A plain object, so that a wing with a
    varying segment pickles (process pools)."""

    def __init__(self, wing: Wing, merged: dict, path: str):
        self.wing, self.path = wing, path
        self.at = _Interpolation(merged)
        self.beam = merged["structure"].get("laminate") is None
        self.structure = _Interpolation(merged["structure"])
        self.structure_inputs = repr(merged["structure"])
        given = [(name, merged[part][key]) for name, part, key in _INPUT_FIELDS
                 if key in merged[part]]
        self.pairs = [(name, *v) for name, v in given if _is_pair(v)]
        # the Wing's fields but those of the pairs: the wing's, the section's constants
        self.fields = {f.name: getattr(wing, f.name) for f in fields(wing)}
        self.fields.update(lift_slope=None, aerodynamic_center=None)
        self.fields.update((name, float(v)) for name, v in given if not _is_pair(v))

    def __call__(self, t: float) -> Wing:
        if not self.beam:
            return _section_of(self.wing, self.at(t), self.path)
        own = {**self.fields, **{name: float(_lerp(a, b, t)) for name, a, b in self.pairs}}
        chord, a, mass = own["chord"], own["elastic_axis"], own["mass"]
        if mass == 0:  # 0.0, not -0.0, as `sections.section_from` gives it
            own["mass"] = 0.0
        b = chord / 2
        # the stiffness by a key cheaper than the mapping's at t: its inputs and t
        key = (self.structure_inputs, t, chord, self.wing.semispan, a * b)
        structure = STRUCTURES.get(key)  # (stiffness, None), as `section_structure`'s
        if structure is None:
            structure = section_structure(self.structure(t), chord, self.wing.semispan,
                                          a * b, f"{self.path}.structure")
            STRUCTURES.put(key, structure)
        own["stiffness"] = structure[0]
        if mass != 0:
            check_definite_mass(mass, own["cg_offset"], own["pitch_inertia"], b,
                                f"{self.path}.inertia")
        return Wing(**own)


def _section_of(wing: Wing, d: dict, path: str) -> Wing:
    """The section of one station of a segment: the wing with the local properties."""
    section = section_from(d["geometry"], d["structure"], d["inertia"], wing.semispan, f"{path}.",
                           massless=True)
    return replace(wing, **section, **_strip_aero(d["aero"], f"{path}.aero"))


def _strip_aero(d: dict, p: str) -> dict[str, float | None]:
    """A segment's own strip aerodynamics (`Wing.lift_slope`, `Wing.aerodynamic_center`;
    None where absent: the theory's), checked as the top-level ``aero`` keys."""
    return {"lift_slope": checked_number(d, "lift_slope", p, lo=0, default=None, unit="1/rad"),
            "aerodynamic_center": checked_number(d, "aerodynamic_center", p, lo=-1, hi=1,
                                                 default=None)}


def refuse_segment_aero(raw: dict, theory: AerodynamicTheory) -> None:
    """``segments.N.aero`` only with a strip theory (one that takes ``lift_slope``): a
    lifting surface gives its own lift and centre of pressure."""
    if "lift_slope" in theory.options:
        return
    strips = ", ".join(taking("lift_slope"))
    for i, seg in enumerate(raw.get("segments") or []):
        if isinstance(seg, dict) and seg.get("aero") is not None:
            raise ConfigError(f"segments.{i}.aero", seg["aero"],
                              f"only with the strip theories (aero.theory {strips}), not "
                              f"{theory.name}: it gives its own lift and centre of pressure")


def stores_from(items: Any, semispan: float) -> tuple[Store, ...]:
    """The ``stores:`` list (`Store`); every store on the span, root and tip included
    (at the root of a clamped wing a store does not move: `root_store_note`)."""
    if items is None:
        return ()
    if not isinstance(items, list) or len(items) > MAX_STORES:
        raise ConfigError("stores", items, f"must be a list of at most {MAX_STORES} stores")
    out = []
    for i, st in enumerate(items):
        p = f"stores.{i}"
        checked_mapping(st, p, {"at", "mass", "offset", "pitch_inertia", "bending_inertia"},
                        {"at", "mass"})
        out.append(Store(
            at=checked_number(st, "at", p, lo=0, hi=semispan, lo_open=False, hi_open=False,
                              unit="m from the root (on the span)"),
            mass=checked_number(st, "mass", p, lo=0, lo_open=False, unit="kg"),
            offset=checked_number(st, "offset", p, default=0.0, unit="m"),
            pitch_inertia=checked_number(st, "pitch_inertia", p, lo=0, lo_open=False, default=0.0,
                                         unit="kg m^2"),
            bending_inertia=checked_number(st, "bending_inertia", p, lo=0, lo_open=False,
                                           default=0.0, unit="kg m^2")))
    return tuple(out)


def root_store_note(wing: Wing) -> str | None:
    """A note on the stores at the root, or None: on a clamped root (h, theta, psi = 0)
    they do not move and add nothing to the dynamics; on root springs their pitch (and
    bending) inertia turns with the root rotation."""
    at_root = [i for i, s in enumerate(wing.stores) if s.at == 0]
    if not at_root:
        return None
    names = ", ".join(f"stores.{i}" for i in at_root)
    root = wing.root
    if root is None or root.clamped:
        return f"{names} at the clamped root: it does not move, and adds nothing to the dynamics"
    return (f"{names} at the root: its inertia turns with the root springs' rotations "
            "(the plunge h(0) stays 0)")


def root_from(d: Any) -> RootSprings | None:
    """The ``root:`` springs (`RootSprings`); absent, null or both null: clamped."""
    if d is None:
        return None
    checked_mapping(d, "root", {"bending_spring", "torsion_spring"})
    kb, kt = (checked_number(d, k, "root", lo=0, lo_open=False, default=None, null_ok=True,
                             unit="N m/rad") for k in ("bending_spring", "torsion_spring"))
    return None if kb is None and kt is None else RootSprings(bending=kb, torsion=kt)


def _section_row(sec: Wing) -> dict[str, float]:
    """What `describe_span` shows of one section (SI): EI = C_kk, GJ = 4 C_tt and
    K = -2 C_kt [N m^2] (a laminate's in beam terms), m [kg/m], x_alpha [-] (semichords
    aft of the elastic axis), I_alpha [kg m]."""
    st = sec.stiffness
    return {"EI": st.bending_stiffness, "GJ": 4 * st.twist_stiffness,
            "K": st.coupling_stiffness, "mass": sec.mass, "cg_offset": sec.cg_offset,
            "pitch_inertia": sec.pitch_inertia}


def describe_span(wing: Wing) -> dict[str, Any]:
    """The whole model as read, for `aeroflut check` (SI): every segment (its span range
    [m] and its sections, both ends of a varying one), every store, the root, the totals
    (`Wing.totals`) and notes (`root_store_note`)."""
    y, segments = 0.0, []
    for i, seg in enumerate(wing.segments or (None,)):
        length = wing.semispan if seg is None else seg.length
        ends = [wing] if seg is None else [seg.inboard] + ([seg.outboard] if seg.varying
                                                           else [])
        segments.append({"segment": i, "y0": y, "y1": y + length,
                         "sections": [_section_row(s) for s in ends]})
        y += length
    root = wing.root
    t = wing.totals
    note = root_store_note(wing)
    stores = {key: [getattr(s, key) for s in wing.stores] for key in _STORE_UNITS}
    return {
        "segments": segments,
        "stores": {**stores, "units": dict(_STORE_UNITS)},
        "root": {"bending_spring": None if root is None else root.bending,
                 "torsion_spring": None if root is None else root.torsion},
        "totals": {"mass": t.mass, "first_moment": t.first_moment,
                   "static_moment": t.static_moment, "flap_inertia": t.flap_inertia,
                   "pitch_inertia": t.pitch_inertia, "units": dict(_TOTAL_UNITS)},
        "notes": [] if note is None else [note],
        "units": dict(_SPAN_UNITS),
    }


#: the units of `describe_span`'s segments (and their sections) and root
_SPAN_UNITS = {"segment": "-", "y0": "m", "y1": "m", "EI": "N m^2", "GJ": "N m^2",
               "K": "N m^2", "mass": "kg/m", "cg_offset": "- (semichords aft of the axis)",
               "pitch_inertia": "kg m", "bending_spring": "N m/rad",
               "torsion_spring": "N m/rad"}
#: of its stores (columns, one entry per store)
_STORE_UNITS = {"at": "m", "mass": "kg", "offset": "m", "pitch_inertia": "kg m^2",
                "bending_inertia": "kg m^2"}
#: of its totals
_TOTAL_UNITS = {"mass": "kg", "first_moment": "kg m", "static_moment": "kg m",
                "flap_inertia": "kg m^2", "pitch_inertia": "kg m^2"}
