"""Stations along the span of a wing and its strip pieces: the segment ends, the section
at a station, and a wing cut into pieces with their own strip aerodynamics (a theory's
spanwise values). Geometry along the span only: no operator (`model.span` builds that).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from ..caches import STRIP_WINGS
from ..errors import ModelError
from .wing import CUT_FROM, Segment, Wing

#: stores closer than this fraction of the semispan to a segment end sit on that end [-]
STATION_RTOL = 1e-12


def stations(wing: Wing) -> np.ndarray:
    """The segment ends y (n_seg + 1,) [m] from the root."""
    lengths = [s.length for s in wing.segments] or [wing.semispan]
    y = np.concatenate([[0.0], np.cumsum(lengths)])
    y[-1] = wing.semispan  # the lengths sum to it within the config's tolerance
    return y


def section_at(wing: Wing, y: float) -> Wing:
    """The section of the wing at the station y [m] from the root (at a junction, the
    outboard segment's; the wing's own section if it has no segments)."""
    if not wing.segments:
        return wing
    ends = stations(wing)
    i = int(np.clip(np.searchsorted(ends, y, side="right") - 1, 0, len(wing.segments) - 1))
    seg = wing.segments[i]
    return seg.section((y - ends[i]) / seg.length)  # (clamped to the segment)


@dataclass(frozen=True)
class StripPieces:
    """Strip aerodynamics piecewise constant along the span (a theory's spanwise values,
    e.g. `aero.corrected_strip`): piece i covers ``edges[i] <= y <= edges[i + 1]`` [m]
    (from 0 to the semispan, increasing) with its own lift_slope c_l_alpha [1/rad] and
    aerodynamic_center a_c [-] (semichords aft of midchord), Yates' values of a normal
    section (docs/theory.md section 4.4)."""

    edges: tuple[float, ...]
    lift_slope: tuple[float, ...]
    aerodynamic_center: tuple[float, ...]

    def __post_init__(self):
        n = len(self.lift_slope)
        if not (n >= 1 and len(self.edges) == n + 1 == len(self.aerodynamic_center) + 1
                and self.edges[0] == 0 and np.all(np.diff(self.edges) > 0)):
            raise ModelError("strip pieces: edges from 0, increasing, one more than the "
                             "values")


def with_strip_pieces(wing: Wing, pieces: StripPieces) -> Wing:
    """The wing cut at the edges of ``pieces`` as well as at its own segment ends, every
    section of a piece carrying that piece's c_l_alpha and a_c (`Wing.lift_slope`,
    `Wing.aerodynamic_center`: the per-segment strip aerodynamics every solver takes);
    a varying segment is cut into parts of its linear variation. The structure, stores
    and root are the wing's: only the strips' aerodynamic data change. Its airframe
    (`Wing.airframe`) is ``wing.airframe``; cached by (airframe, pieces)
    (`caches.STRIP_WINGS`: the problems of one wing and theory share one cut wing)."""
    base = wing.airframe
    key = (base, pieces)
    hit = STRIP_WINGS.get(key)
    if hit is not None:
        return hit
    l = base.semispan
    if not math.isclose(pieces.edges[-1], l, rel_tol=1e-9):
        raise ModelError(f"strip pieces end at {pieces.edges[-1]!r} m, the semispan is "
                         f"{l!r} m")
    cuts = np.asarray(pieces.edges, dtype=float) * (l / pieces.edges[-1])
    ends = stations(base)
    segments = base.segments or (Segment(length=l, inboard=replace(base, stores=(),
                                                                    root=None)),)
    out = []
    for i, seg in enumerate(segments):
        inside = cuts[(cuts > ends[i] + STATION_RTOL * l) & (cuts < ends[i + 1]
                                                              - STATION_RTOL * l)]
        edges = np.concatenate([[ends[i]], inside, [ends[i + 1]]])
        for y0, y1 in zip(edges[:-1], edges[1:], strict=True):
            j = int(np.clip(np.searchsorted(cuts, (y0 + y1) / 2) - 1, 0,
                            len(pieces.lift_slope) - 1))
            own = {"lift_slope": float(pieces.lift_slope[j]),
                   "aerodynamic_center": float(pieces.aerodynamic_center[j])}
            if not seg.varying:
                out.append(Segment(length=float(y1 - y0),
                                   inboard=replace(seg.inboard, **own)))
                continue
            t0, t1 = (y0 - ends[i]) / seg.length, (y1 - ends[i]) / seg.length
            part = partial(_part_section, seg, t0, t1, own)
            out.append(Segment(length=float(y1 - y0), inboard=part(0.0),
                               outboard=part(1.0), builder=part))
    cut = replace(base, segments=tuple(out))
    object.__setattr__(cut, CUT_FROM, base)  # not a field: `replace` does not carry it
    STRIP_WINGS.put(key, cut)
    return cut


def _part_section(seg, t0: float, t1: float, own: dict[str, float], t: float) -> Wing:
    """The section at the fraction t [-] of the part [t0, t1] of a varying segment, with
    its piece's own c_l_alpha and a_c (`with_strip_pieces`)."""
    return replace(seg.section(t0 + (t1 - t0) * t), **own)
