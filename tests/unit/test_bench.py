"""The benchmark's --short path runs and produces a complete table (no timing asserts)."""

import math

import pytest

from aeroflut.io.config import CONFIG_DIR
from benchmarks import bench


def test_case_table_is_shared_and_valid():
    names = [c.name for c in bench.CASES]
    assert len(names) == len(set(names)) >= 4
    assert any(c.sweep for c in bench.CASES) and any(c.pk for c in bench.CASES)
    for case in bench.CASES:
        assert (CONFIG_DIR / case.config).is_file()  # shipped with the package
        if case.sweep:
            key, full, short = case.sweep
            assert len(full) >= 100 and len(short) == 20
    # the Monte Carlo case: 1000 samples, 5 % scatter in EI, GJ and x_alpha
    mc = next(c for c in bench.CASES if c.sample)
    assert mc.sample[1] == 1000 and len(mc.sample[0]) == 3
    # the span-varying wings against the uniform one, on the same sweep
    named = {c.name: c for c in bench.CASES}
    compared = [c for c in bench.CASES if c.baseline]
    assert {c.config for c in compared} == {"goland_stepped_store.yaml", "goland_tapered.yaml"}
    for case in compared:
        base, target = case.baseline
        assert named[base].sweep == case.sweep and named[base].config == "goland.yaml"
        assert target in (2.5, 3.0)
        wing = case.problem()
        assert not wing.wing.uniform
    stepped = named["x_alpha sweep (10 segments + tip store)"].problem().wing
    assert len(stepped.segments) == 10 and stepped.stores[0].at == stepped.semispan
    tapered = named["x_alpha sweep (linear taper 0.5)"].problem().wing
    assert len(tapered.segments) == 1 and tapered.segments[0].varying


def test_only_selects_cases_with_their_baselines():
    picked = bench.select(["TAPER"])
    assert [c.name for c in picked] == [bench.UNIFORM, "x_alpha sweep (linear taper 0.5)"]
    assert bench.select(None) == bench.CASES
    both = bench.select(["x_alpha sweep (", "segments"])  # each case once
    assert [c.name for c in both] == [c.name for c in bench.CASES if "x_alpha sweep (" in c.name]
    with pytest.raises(SystemExit) as exc:  # before any work
        bench.main(["--only", "no such case"])
    assert exc.value.code == 2


@pytest.mark.slow
def test_short_run_prints_a_complete_table(capsys):
    rows = bench.main(["--short"])
    out, start = capsys.readouterr().out.split("\n\n")
    header = out.splitlines()[0]
    for col in bench.COLUMNS:
        assert col in header
    assert len(out.splitlines()) == len(rows) + 2
    # the start-up table: every command of bench.STARTUP, timed (no timing asserts)
    lines = start.strip().splitlines()
    assert all(col in lines[0] for col in bench.STARTUP_COLUMNS)
    assert len(lines) == len(bench.STARTUP) + 2
    for line, (args, target) in zip(lines[2:], bench.STARTUP, strict=True):
        assert line.startswith("aeroflut " + " ".join(args))
        *_, wall, cpu, goal = line.split()
        assert float(wall) > 0 and float(cpu) > 0
        assert goal == ("–" if target is None else f"{target:.1f}")
    methods = [r["method"] for r in rows]
    assert "exact" in methods and any(m.startswith("p-k N=") for m in methods)
    # the lifting surface's rows: timed against the strip tracking, no exact answer
    lifting = [r for r in rows if r["case"].startswith(bench.LIFTING)]
    assert len(lifting) == 4
    for r in lifting:
        assert math.isnan(r["error [%]"]) and r["ms/point"] > 0 and r["vs exact"] > 0
        assert math.isfinite(r["point/det"]) and r["det/point"] >= 0
    for r in rows:
        assert set(r) == set(bench.COLUMNS)
        if r in lifting:
            continue
        for col in bench.COLUMNS[2:]:
            assert math.isfinite(r[col]), (r, col)
            assert r[col] >= 0 or col == "error [%]", (r, col)
        assert r["points"] >= 1 and r["det/point"] > 0 and r["ms/det"] > 0
        if r["method"] != "exact":  # equal accuracy: within the p-k tolerance
            assert abs(r["error [%]"]) <= 100 * bench.PK_TOLERANCE
    sweep = [r for r in rows if r["points"] > 1]
    assert sweep and sweep[0]["points"] == 20
    # the span-varying rows give their time per point over the uniform one's, same run
    uniform = next(r for r in rows if r["case"].startswith(bench.UNIFORM))
    compared = [r for r in rows if "x uniform (target" in r["method"]]
    assert len(compared) == 2
    for r in compared:
        ratio = float(r["method"].split(", ")[1].split("x")[0])
        assert ratio == pytest.approx(r["ms/point"] / uniform["ms/point"], abs=0.006)
