"""The configuration contract of span-varying wings: segments, stores, root.

Keys inherit from the top level, ``[inboard, outboard]`` pairs vary linearly, every key
reachable by ``--set`` and sweeps, and bad input is one ConfigError naming the key (the
CLI: one line, exit 2).
"""

import copy

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import aeroflut
from aeroflut.cli import app
from aeroflut.io.config import load_config, read_yaml, yaml_value
from aeroflut.studies.sweep import apply_point
from tests.helpers import CONFIGS

#: a wing with every part of the contract (and a flow section): a tapered inboard segment
#: of [inboard, outboard] pairs, a laminate outboard segment, a tip store, a root spring
SPAN_YAML = """
geometry: {semispan: 6.096, chord: 1.8288, sweep: 0.0, elastic_axis: -0.34}
structure: {warping: free, beam: {EI: 9.77e6, GJ: 0.987e6}}
inertia:   {mass: 35.71, cg_offset: 0.2, pitch_inertia: 8.64}
flow: {density: 1.225}
segments:
  - length: 3.0
    geometry:  {chord: [1.8288, 1.4]}
    structure: {beam: {EI: [9.77e6, 6.0e6], GJ: [0.987e6, 0.6e6]}}
    inertia:   {mass: [35.71, 28.0]}
  - length: 3.096
    structure:
      laminate:
        materials: {cfrp: {E: 98.0e9, nu: 0.28, R: 10.0, density: 1520.0}}
        plies: [{material: cfrp, angle: 0.0, thickness: 0.004},
                {material: cfrp, angle: 0.0, thickness: 0.004}]
stores:
  - {at: 6.096, mass: 20.0, offset: 0.3, pitch_inertia: 2.0}
root:
  bending_spring: null
  torsion_spring: 2.0e6
"""


@pytest.fixture()
def span_raw() -> dict:
    return yaml_value(SPAN_YAML)


def test_every_part_of_the_contract_is_read_and_solved(span_raw):
    wing = aeroflut.wing_from_dict(span_raw)
    assert not wing.wing.uniform and len(wing.wing.segments) == 2
    inner, outer = wing.wing.segments
    assert inner.varying and not outer.varying
    # pairs at the ends, linear in between, the rest inherited from the top level
    assert inner.inboard.chord == 1.8288 and inner.outboard.chord == 1.4
    mid = inner.section(0.5)
    assert mid.chord == pytest.approx(1.6144) and mid.mass == pytest.approx(31.855)
    assert mid.stiffness.bending_stiffness == pytest.approx(7.885e6)
    assert mid.cg_offset == 0.2 and mid.pitch_inertia == 8.64 and mid.elastic_axis == -0.34
    # the outboard segment's own laminate replaces the beam; inertia still inherited
    assert outer.inboard.stiffness.offset == pytest.approx(-0.34 * 1.8288 / 2)
    assert outer.inboard.mass == 35.71
    (store,) = wing.wing.stores
    assert store.axis_inertia == pytest.approx(2.0 + 20.0 * 0.3**2)
    assert wing.wing.root.torsion == 2e6 and wing.wing.root.bending is None
    # and every solver takes it
    assert aeroflut.natural_frequencies(wing, 4).verified
    assert aeroflut.flutter(wing, search="modal").flutter is not None
    assert aeroflut.divergence(wing).speed is not None


def test_set_and_sweeps_reach_segments_and_stores():
    path = CONFIGS / "goland.yaml"
    raw = read_yaml(path)
    raw["segments"] = [{"length": 3.048}, {"length": 3.048}]
    raw["stores"] = [{"at": 6.096, "mass": 10.0}]
    point = apply_point(raw, {"segments.1.structure.beam.EI": 5.0e6, "stores.0.at": 4.0})
    wing = aeroflut.wing_from_dict(point)
    assert wing.wing.segments[1].inboard.stiffness.bending_stiffness == 5.0e6
    assert wing.wing.segments[0].inboard.stiffness.bending_stiffness == 9.77e6
    assert wing.wing.stores[0].at == 4.0
    w2 = load_config(path, ["segments=[{length: 6.096}]", "stores=[{at: 3.0, mass: 5.0}]",
                            "segments.0.inertia.mass=[35.71, 20.0]"])
    assert w2.wing.segments[0].varying and w2.wing.stores[0].mass == 5.0


def _error(raw: dict) -> aeroflut.ConfigError:
    with pytest.raises(aeroflut.ConfigError) as info:
        aeroflut.wing_from_dict(raw)
    assert "\n" not in str(info.value)
    return info.value


BAD = [
    ("segments", [{"length": 3.0}, {"length": 3.0}], "segments", "sum to"),
    ("segments", [{"length": 6.096, "structure": {"beam": {"EI": [1e6, 2e6, 3e6]}}}],
     "segments.0.structure.beam.EI", "two numbers"),
    ("segments", [{"length": 6.096, "structure": {"beam": {"EI": [1e6, "x"]}}}],
     "segments.0.structure.beam.EI", "two numbers"),
    ("segments", [{"length": 6.096, "inertia": {"mass": [35.0, -1.0]}}],
     "segments.0.inertia.mass", "in [0"),  # a segment may be massless
    ("segments", [{"length": 6.096, "inertia": {"mass": [35.0, float("nan")]}}],
     "segments.0.inertia.mass", "finite"),
    ("segments", [{"length": 6.096, "twist": 1.0}], "segments.0.twist", "unknown key"),
    ("segments", [{"length": 6.096, "geometry": {"sweep": 10.0}}],
     "segments.0.geometry.sweep", "whole wing"),
    ("segments", [{"length": 6.096, "structure": {"warping": "restrained"}}],
     "segments.0.structure.warping", "whole wing"),
    ("segments", [{"length": -1.0}, {"length": 7.096}], "segments.0.length", "in (0"),
    ("segments", [], "segments", "1 to"),
    ("segments", [{"length": 6.096e-4}] * 10_000, "segments", "1 to 1000"),
    ("stores", [{"at": 1.0, "mass": 1.0}] * 1001, "stores", "at most 1000"),
    ("stores", [{"at": 6.5, "mass": 1.0}], "stores.0.at", "on the span"),
    ("stores", [{"at": -0.1, "mass": 1.0}], "stores.0.at", "on the span"),
    ("stores", [{"at": 3.0, "mass": -1.0}], "stores.0.mass", "[0"),
    ("stores", [{"at": 3.0, "mass": 1.0, "pitch_inertia": float("inf")}],
     "stores.0.pitch_inertia", "finite"),
    ("stores", [{"at": 3.0}], "stores.0.mass", "missing"),
    ("stores", [{"at": 3.0, "mass": 1.0, "where": 2}], "stores.0.where", "unknown key"),
    ("root", {"torsion_spring": -1.0}, "root.torsion_spring", "[0"),
    ("root", {"pitch_spring": 1.0}, "root.pitch_spring", "unknown key"),
]


@pytest.mark.parametrize("section, value, key, words", BAD)
def test_bad_input_is_one_line_naming_the_key(goland_raw, section, value, key, words):
    raw = copy.deepcopy(goland_raw)
    raw[section] = value
    err = _error(raw)
    assert err.key == key and words in str(err), str(err)


def test_lengths_within_1e9_relative(goland_raw):
    raw = copy.deepcopy(goland_raw)
    raw["segments"] = [{"length": 3.048}, {"length": 3.048 * (1 + 1e-10)}]
    aeroflut.wing_from_dict(raw)
    raw["segments"][1]["length"] = 3.048 * (1 + 1e-8)
    assert _error(raw).key == "segments"


def test_cli_one_line_exit_2(tmp_path, goland_raw):
    raw = copy.deepcopy(goland_raw)
    raw["stores"] = [{"at": 9.0, "mass": 1.0}]
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(raw))
    res = CliRunner().invoke(app, ["modes", str(path)])
    assert res.exit_code == 2
    lines = [line for line in res.output.strip().splitlines() if line]
    assert len(lines) == 1 and "stores.0.at" in lines[0]


def test_uniform_wing_takes_todays_path(goland):
    """No segments, stores or root springs (or a clamped root): the uniform operator."""
    from aeroflut.solvers.modes import modal_operator

    assert goland.wing.uniform and modal_operator(goland.wing).layout is None
    raw = copy.deepcopy(goland.config)
    raw["root"] = {"bending_spring": None, "torsion_spring": None}
    clamped = aeroflut.wing_from_dict(raw).wing
    assert clamped.uniform and clamped.root is None
    assert np.array_equal(modal_operator(clamped).A0, modal_operator(goland.wing).A0)


#: a beam segment with every input it may vary as a pair (shear data, coupling K, warping
#: stiffness, strip aerodynamics), one pair of two equal values and a massless end
VARYING_BEAM = {
    "length": 6.096,
    "geometry": {"chord": [2.4, 1.2], "elastic_axis": [-0.34, -0.2]},
    "structure": {"warping": "restrained",
                  "beam": {"EI": [1.3e7, 6.5e6], "GJ": [1.3e6, 6.6e5], "K": [2e5, -1e5],
                           "EGamma": [1.1e6, 4e5]},
                  "shear": {"R": [100.0, 30], "thickness_ratio": [0.2, 0.15]}},
    "inertia": {"mass": [47.6, 0.0], "cg_offset": [0.2, 0.2], "pitch_inertia": [11.5, 5.8]},
    "aero": {"lift_slope": [6.0, 5.0], "aerodynamic_center": [-0.5, -0.45]},
}


@pytest.mark.parametrize("segment", [VARYING_BEAM, {
    "length": 6.096, "geometry": {"chord": [2.4384, 1.2192]},
    "structure": {"beam": {"EI": [1.302667e7, 6.513333e6], "GJ": [1.316e6, 6.58e5]}},
    "inertia": {"mass": [47.61333, 23.80667], "pitch_inertia": [11.52, 5.76]}}])
def test_the_stations_of_a_beam_segment_are_those_of_its_inputs(goland_raw, segment):
    """A beam segment's stations skip the checks its ends imply: every field the same
    bits as the section read from its inputs interpolated at t, as a config's."""
    from dataclasses import fields

    from aeroflut.io.segments import _section_of

    raw = copy.deepcopy(goland_raw)
    raw["structure"]["warping"] = segment["structure"].get("warping", "free")
    raw["segments"] = [{k: v for k, v in segment.items()} | {
        "structure": {k: v for k, v in segment["structure"].items() if k != "warping"}}]
    (seg,) = aeroflut.wing_from_dict(raw).wing.segments
    stations = seg.builder
    assert stations.beam
    for t in (0.0, 1e-3, 0.1127, 0.5, 0.8873, 1.0):
        fast, read = seg.section(t), _section_of(stations.wing, stations.at(t), stations.path)
        for f in fields(fast):
            a, b = getattr(fast, f.name), getattr(read, f.name)
            if f.name == "stiffness":
                assert np.array_equal(a.matrix(), b.matrix()) and a.restrained == b.restrained
            else:
                assert a == b or a is b, (t, f.name, a, b)


def test_a_station_that_is_not_positive_definite_is_refused(goland_raw):
    """Both ends positive definite, the section mass in between not (m x_alpha^2 b^2
    rises above I_alpha): the wing is refused as it is read (its totals integrate the
    stations), naming the key."""
    raw = copy.deepcopy(goland_raw)
    raw["segments"] = [{"length": 6.096, "geometry": {"chord": 2.0},
                        "inertia": {"mass": [10.0, 1.0], "cg_offset": [0.1, 1.0],
                                    "pitch_inertia": [0.2, 1.1]}}]
    err = _error(raw)
    assert err.key == "segments.0.inertia.pitch_inertia" and "positive definite" in str(err)
    raw["segments"][0]["inertia"]["pitch_inertia"] = [1.0, 3.0]  # definite all along
    assert aeroflut.wing_from_dict(raw).wing.segments[0].section(0.5).pitch_inertia == 2.0


def test_a_fraction_an_ulp_past_an_end_is_the_end(goland_raw):
    """A fraction from rounded lengths (a strip piece's end) may pass 1 by an ulp: the
    station is the end section, not an extrapolation (a mass falling to 0 at the tip
    would turn negative); a massless zero is +0.0, as the config's path gives it."""
    import math

    raw = copy.deepcopy(goland_raw)
    raw["segments"] = [{"length": 6.096, "geometry": {"chord": [2.4, 1.2]},
                        "inertia": {"mass": [47.6, 0.0], "pitch_inertia": [11.5, 5.8]}}]
    (seg,) = aeroflut.wing_from_dict(raw).wing.segments
    tip = seg.section(np.nextafter(1.0, 2.0))
    assert tip.mass == 0.0 and tip.chord == seg.outboard.chord
    assert seg.section(-1e-17).chord == seg.inboard.chord
    raw["segments"][0]["inertia"] = {"mass": [-0.0, 10.0], "pitch_inertia": [11.5, 5.8]}
    (seg,) = aeroflut.wing_from_dict(raw).wing.segments
    assert math.copysign(1.0, seg.section(0.0).mass) == 1.0 == math.copysign(
        1.0, seg.inboard.mass)


@pytest.mark.parametrize("theory", ["strip", "quasi-steady"])
def test_a_chains_static_rows_are_its_sections_strips(goland_raw, theory):
    """`SpanFactory.static_rows` (every section's strip in one batched call) gives the
    bits of the theory's rows of each section alone, with a segment's own c_l_alpha and
    a_c varying along it, a uniform segment on the theory's, a store and sweep."""
    from aeroflut.model.span import span_factory
    from aeroflut.model.wing import Store

    raw = copy.deepcopy(goland_raw)
    raw["geometry"]["sweep"] = 25.0
    raw["aero"] = {"theory": theory}
    raw["segments"] = [{"length": 3.048, "aero": VARYING_BEAM["aero"],
                        "geometry": {"chord": [2.4, 1.8]}},
                       {"length": 3.048}]
    raw["stores"] = [{"at": 4.0, "mass": 20.0}]
    problem = aeroflut.wing_from_dict(raw)
    factory = span_factory(problem.wing, problem.analysis.n_modes)
    rows = factory.static_rows(problem.theory)
    for node, row in zip(factory.nodes, rows, strict=True):
        own = (np.zeros((2, 4)) if isinstance(node.section, Store)
               else problem.theory.static_rows(
                   node.section.semichord, node.section.elastic_axis, problem.wing.sweep,
                   node.section.lift_slope, node.section.aerodynamic_center))
        assert np.array_equal(row, own) and np.array_equal(np.signbit(row), np.signbit(own))


@pytest.mark.parametrize("theory", ["strip", "quasi-steady"])
@pytest.mark.parametrize("aero", [{}, {"lift_slope": 5.5, "aerodynamic_center": -0.4}])
def test_a_uniform_wings_static_rows_are_its_strips(goland_raw, theory, aero):
    """`Cantilever.static_rows` (its one strip through the batched `static_strip_rows`)
    gives the bits of the theory's rows of the wing's section alone, on the theory's
    c_l_alpha and a_c or the wing's own, swept."""
    from aeroflut.model.span import operator_factory

    raw = copy.deepcopy(goland_raw)
    raw["geometry"]["sweep"] = 25.0
    raw["aero"] = {"theory": theory, **aero}
    problem = aeroflut.wing_from_dict(raw)
    w = problem.wing
    row = operator_factory(w).static_rows(problem.theory)
    own = problem.theory.static_rows(w.semichord, w.elastic_axis, w.sweep, w.lift_slope,
                                     w.aerodynamic_center)
    assert row.shape == (2, 4)
    assert np.array_equal(row, own) and np.array_equal(np.signbit(row), np.signbit(own))
