"""Shared test helpers: the Goland wing data and small builders."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from aeroflut.section import beam_section

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
#: Goland wing data (SI), as in configs/goland.yaml
GOLAND = dict(EI=9.77e6, GJ=0.987e6, chord=1.8288, semispan=6.096, mass=35.71,
              cg_offset=0.2, pitch_inertia=8.64, elastic_axis=-0.34, density=1.225)


def with_section(wing, **kw):
    """The same wing with a beam section built from GOLAND data and keyword overrides."""
    args = dict(EI=GOLAND["EI"], GJ=GOLAND["GJ"], chord=wing.chord, semispan=wing.semispan)
    args.update(kw)
    return replace(wing, stiffness=beam_section(**args))


def rel(a, b):
    return abs(np.asarray(a) - np.asarray(b)) / abs(np.asarray(b))
