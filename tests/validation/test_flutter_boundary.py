"""The flutter boundary against altitude and its clearance: `aeroflut boundary`
against flutter and divergence computed altitude by altitude, the dive line V_D/M_D and
the 15 % margin of 14 CFR / CS 25.629(b)(1)."""

import json

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

import aeroflut
from aeroflut.cli import app
from aeroflut.errors import ConfigError
from aeroflut.model.atmosphere import standard_atmosphere
from aeroflut.studies.boundary import (
    BOUNDARY_COLUMNS,
    CERTIFICATION_MARGIN,
    DiveLine,
    flutter_boundary,
)
from tests.helpers import CONFIGS, rel

GOLAND = CONFIGS / "goland.yaml"
ALTITUDES = [float(h) for h in range(0, 15001, 1000)]
#: a dive speed [m/s EAS] the Goland wing clears up to 7 km only: its flutter EAS falls
#: from 137 m/s at sea level to 118 m/s at 15 km
V_D = 110.0


@pytest.fixture(scope="module")
def boundary(tmp_path_factory, goland_raw):
    out = tmp_path_factory.mktemp("boundary") / "b.csv"
    return flutter_boundary(goland_raw, ALTITUDES, out, DiveLine(eas=V_D), jobs=2,
                            progress=False)


@pytest.fixture(scope="module")
def by_altitude():
    """Flutter and divergence at each altitude, one wing at a time (the API)."""
    out = {}
    for h in ALTITUDES:
        wing = aeroflut.load_config(GOLAND, {"flow.density": None, "flow.altitude": h})
        out[h] = (aeroflut.flutter(wing, search="modal").flutter, aeroflut.divergence(wing))
    return out


def test_boundary_is_flutter_and_divergence_altitude_by_altitude(boundary, by_altitude):
    t = boundary.table
    assert list(t.columns) == ["point", "altitude", *(c for c in BOUNDARY_COLUMNS
                                                      if c != "altitude")]
    for _, row in t.iterrows():
        f, d = by_altitude[row.altitude]
        atm = standard_atmosphere(row.altitude)
        assert row.density == atm.density and row.speed_of_sound == atm.speed_of_sound
        assert rel(row.flutter_speed, f.speed) < 1e-12 and rel(row.flutter_eas, f.eas) < 1e-12
        assert rel(row.flutter_mach, f.speed / atm.speed_of_sound) < 1e-12
        assert rel(row.divergence_speed, d.speed) < 1e-12
    # incompressible divergence is a dynamic pressure: one EAS; flutter EAS falls with H
    assert np.ptp(t.divergence_eas) <= 1e-9 * t.divergence_eas.iloc[0]
    assert np.all(np.diff(t.flutter_eas) < 0)


def test_dive_line_margin_and_verdict(boundary, by_altitude):
    t = boundary.table
    rho = np.array([standard_atmosphere(h).density for h in t.altitude])
    assert np.allclose(t.dive_eas, V_D, rtol=1e-14)
    assert np.allclose(t.dive_speed, V_D * np.sqrt(1.225 / rho), rtol=1e-14)
    # the dive Mach number stays below 1: the margin line may stop at Mach 1 (15 km)
    a = np.array([standard_atmosphere(h).speed_of_sound for h in t.altitude])
    margin = np.minimum(CERTIFICATION_MARGIN * t.dive_speed, a)
    assert np.allclose(t.margin_speed, margin, rtol=1e-14) and t.margin_mach.iloc[-1] == 1
    fails = [h for h, v in zip(ALTITUDES, margin, strict=True)
             if by_altitude[h][0].speed < v]  # divergence is far above
    assert fails[0] == 8000.0 and fails[-1] == 14000.0
    assert list(t.altitude[~t.cleared]) == fails
    assert boundary.cleared is False
    assert boundary.verdict.startswith("NOT CLEARED: at 8000 m")
    f = by_altitude[8000.0][0]
    assert f"{f.eas / V_D:.3f} x the dive speed" in boundary.verdict
    assert "\n" not in boundary.verdict


def test_cleared_below_a_lower_dive_line(tmp_path, goland_raw, by_altitude):
    """V_D = 110 m/s EAS up to M_D = 0.5 (the V_D/M_D line): cleared, the lowest margin
    where the line turns from V_D to M_D."""
    res = flutter_boundary(goland_raw, ALTITUDES, tmp_path / "c.csv",
                           DiveLine(eas=V_D, mach=0.5), jobs=1, progress=False)
    t = res.table
    a = np.array([standard_atmosphere(h).speed_of_sound for h in t.altitude])
    tas_d = V_D * np.sqrt(1.225 / t.density.to_numpy())
    assert np.allclose(t.dive_speed, np.minimum(tas_d, 0.5 * a), rtol=1e-14)
    assert res.cleared is True and res.verdict.startswith("CLEARED")
    margins = [by_altitude[h][0].speed / v for h, v in zip(ALTITUDES, t.dive_speed,
                                                            strict=True)]
    i = int(np.argmin(margins))
    assert f"lowest margin {margins[i]:.3f} (flutter) at {ALTITUDES[i]:g} m" in res.verdict
    assert "Mach 0.5" in res.warning  # Goland divergence is at Mach 0.74 and more


def test_not_cleared_when_a_point_is_not_certified(tmp_path, goland_raw, monkeypatch):
    """The same grid as the cleared one, but its divergence roots not certified by their
    contour: the verdict may not say CLEARED (a missed root could lie below the line)."""
    import aeroflut.solvers.divergence as divergence_module
    from aeroflut.caches import clear_caches
    from aeroflut.numerics.roots import FirstRealRoot

    real = divergence_module.first_real_root
    clear_caches()  # no root certified before the patch is taken from the cache
    monkeypatch.setattr(divergence_module, "first_real_root", lambda *a, **kw: FirstRealRoot(
        real(*a, **kw).root, False, "contour unresolved (test)"))
    # a continued root's contour unresolved too: it falls back to the scan's
    monkeypatch.setattr(divergence_module, "count_zeros_deflated", lambda *a, **kw: None)
    res = flutter_boundary(goland_raw, ALTITUDES[:3], tmp_path / "c.csv",
                           DiveLine(eas=V_D, mach=0.5), jobs=1, progress=False)
    assert res.cleared is None and res.verdict.startswith("NOT CERTIFIED")
    assert "3 altitude(s) are not verified" in res.verdict and "contour unresolved" in \
        res.verdict
    assert not res.table.verified.any()


def test_margin_line_is_limited_to_mach_one_only_below_mach_one(tmp_path, goland_raw):
    """25.629(b)(1): the enlarged envelope may stop at Mach 1 when M_D < 1 everywhere."""
    capped = flutter_boundary(goland_raw, [0.0, 11000.0], tmp_path / "a.csv",
                              DiveLine(mach=0.95), jobs=1, progress=False).table
    assert np.allclose(capped.margin_mach, 1.0, rtol=1e-14)
    free = flutter_boundary(goland_raw, [0.0, 11000.0], tmp_path / "b.csv",
                            DiveLine(mach=1.02), jobs=1, progress=False).table
    assert np.allclose(free.margin_mach, CERTIFICATION_MARGIN * 1.02, rtol=1e-14)


def test_bad_dive_line_and_altitudes():
    with pytest.raises(ConfigError, match="--margin"):
        DiveLine(eas=100.0, margin=0.9)
    with pytest.raises(ConfigError, match="--dive-mach"):
        DiveLine(mach=0.0)
    with pytest.raises(ConfigError, match="--altitude"):
        flutter_boundary({}, [0.0, 21000.0], "x.csv")


def test_boundary_command(tmp_path):
    out, png = tmp_path / "b.csv", tmp_path / "b.png"
    res = CliRunner().invoke(app, ["boundary", str(GOLAND), "--altitude", "0:15000:4",
                                   "--dive-speed", "110", "--out", str(out), "--plot",
                                   str(png), "--quiet", "--jobs", "1"])
    assert res.exit_code == 0, res.output
    lines = res.stdout.strip().splitlines()
    assert lines[0].startswith("NOT CLEARED: at 10000 m") and lines[1].startswith("WARNING")
    assert len(pd.read_csv(out)) == 4 and png.stat().st_size > 30_000
    doc = json.loads(CliRunner().invoke(app, [
        "boundary", str(GOLAND), "--altitude", "0,12000", "--dive-mach", "0.3", "--json",
        "--out", str(tmp_path / "j.csv"), "--quiet", "--jobs", "1"]).stdout)
    assert doc["cleared"] is True and len(doc["boundary"]) == 2
    for args, key in ((["--altitude", "0,30000"], "--altitude"),
                      (["--altitude", "0", "--dive-speed", "-1"], "--dive-speed"),
                      (["--altitude", "a:b:c"], "--altitude")):
        bad = CliRunner().invoke(app, ["boundary", str(GOLAND), *args, "--out",
                                       str(tmp_path / "x.csv")])
        assert bad.exit_code == 2 and key in bad.stderr
        assert len(bad.stderr.strip().splitlines()) == 1


def test_committed_goland_boundary_is_current(goland_raw):
    """results/goland_boundary.csv (`make figures`): a few altitudes recomputed."""
    from aeroflut.studies.boundary import _mach_cap, evaluate_boundary_point
    from aeroflut.studies.sweep import apply_point, format_value
    from tests.helpers import ROOT, assert_same_table, read_table

    committed = read_table(ROOT / "results" / "goland_boundary.csv")
    dive = DiveLine(eas=100.0, mach=0.45)
    over = {"aero.compressibility": "prandtl-glauert", "structure.damping": 0.02}
    cap = _mach_cap(dive, [float(h) for h in committed.altitude])
    cols = ["point", "flutter_speed", "flutter_mach", "divergence_eas", "dive_speed",
            "margin_speed", "flutter_margin", "cleared"]
    rows = committed.iloc[[0, 7, 15]]
    fresh = [evaluate_boundary_point(
        apply_point(goland_raw, {**over, "altitude": float(h)}), dive, cap)
        for h in rows.altitude]
    new = pd.DataFrame([[p, *(format_value(f[c]) for c in cols[1:])]
                        for p, f in zip(rows.point, fresh, strict=True)], columns=cols)
    assert_same_table(new, rows[cols].reset_index(drop=True))
