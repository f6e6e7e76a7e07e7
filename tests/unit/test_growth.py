"""The cost-growth benchmark's machinery (benchmarks/growth.py): its plan, its table from
given times, and a tiny real run (no timing asserts)."""

import math

import pytest

from benchmarks import growth


def _walls(runs, per_point=0.01, start=3.0):
    """Made-up wall times: a start-up plus a cost per point, halved by two jobs."""
    return {r: start + r.points * per_point / (2 if r.jobs == 2 or r.dask else 1)
            for r in runs}


def test_plan_and_arguments():
    runs = growth.plan()
    assert runs[0] == growth.Run(1, "--jobs 1")  # the start-up row first
    for n in growth.COUNTS:
        assert [r.jobs for r in runs if r.points == n and not r.dask] == [1, 2]
    big = [r for r in runs if r.points == growth.BIG]
    assert [(r.jobs, r.dask, r.restart) for r in big] == [(2, False, False), (1, True, True),
                                                           (1, True, False)]
    assert not any(r.dask for r in growth.plan(dask=False))
    args = growth.Run(25, "--jobs 2", 2).args("out.csv")
    assert args[:2] == ["sweep", str(growth.CONFIG)] and growth.CONFIG.is_file()
    assert args[args.index("--param") + 1] == growth.PARAM
    assert args[args.index("--values") + 1] == "0.1:0.3:25"
    assert args[-2:] == ["--jobs", "2"] and "--quiet" in args
    dask = growth.Run(9, "dask", dask=True).args("out.csv", "tcp://127.0.0.1:8786")
    assert dask[-4:] == ["--executor", "dask", "--scheduler", "tcp://127.0.0.1:8786"]


def test_table_from_given_times():
    runs = growth.plan((2, 4), 8)
    walls = _walls(runs)
    rows = growth.table(runs, walls)
    assert len(rows) == len(runs) and all(set(r) == set(growth.COLUMNS) for r in rows)
    by = {(r["points"], r["jobs/executor"]): r for r in rows}
    start = by[1, "--jobs 1"]
    assert start["start-up [%]"] == 100 and math.isnan(start["ratio"])
    two = by[4, "--jobs 2"]
    assert two["reference"] == "4, --jobs 1"
    assert two["ratio"] == pytest.approx(walls[runs[3]] / walls[runs[4]])
    assert two["ms/point"] == pytest.approx(1e3 * two["wall [s]"] / 4)
    assert two["start-up [%]"] == pytest.approx(100 * walls[runs[0]] / two["wall [s]"])
    assert two["exponent"] == pytest.approx(math.log(3.02 / 3.01) / math.log(2))
    assert math.isnan(by[2, "--jobs 1"]["exponent"])  # no previous N
    assert by[8, "--jobs 2"]["reference"] == ""  # no --jobs 1 row of 8 points
    for label in ("dask, 2 workers restarted", "dask, 2 workers warm"):
        assert by[8, label]["reference"] == "8, --jobs 2"
        assert by[8, label]["ratio"] == pytest.approx(1.0)
    for text in (growth.format_table(rows), growth.format_markdown(rows)):
        lines = text.splitlines()
        assert all(c in lines[0] for c in growth.COLUMNS) and len(lines) == len(rows) + 2
    assert growth.format_markdown(rows).splitlines()[2].startswith("| 1 | --jobs 1 | ")
    # the growth exponents: a power law's, and that of the time above the start-up
    e = growth.exponents(runs, walls, (2, 4))
    assert set(e) == {"--jobs 1", "--jobs 2"} and e["--jobs 1"]["points"] == "2-4"
    # above the one-point run: the cost of N - 1 points (1 and 3)
    assert e["--jobs 1"]["wall less start-up"] == pytest.approx(math.log(3) / math.log(2))
    assert 0 < e["--jobs 1"]["wall"] < 0.1
    assert growth.fit([10, 20, 40], [3 * n**1.5 for n in (10, 20, 40)]) == pytest.approx(1.5)
    assert math.isnan(growth.fit([10], [1.0]))


def test_without_dask_the_rows_are_skipped_with_a_note(monkeypatch, capsys):
    monkeypatch.setattr(growth, "dask_available", lambda: False)
    monkeypatch.setattr(growth, "time_run", lambda run, directory, scheduler=None:
                        3.0 + 0.01 * run.points)
    result = growth.main(["--short"])
    assert "dask.distributed is not importable" in result["note"]
    assert not any("dask" in r["jobs/executor"] for r in result["rows"])
    out = capsys.readouterr().out
    assert result["note"] in out and "load average" in out and "growth exponent" in out
    assert [r["points"] for r in result["rows"]] == [1, 2, 2, 3, 3, growth.SHORT_BIG]


def test_a_sweep_command_is_timed(tmp_path):
    """One real `aeroflut sweep` of 2 points: the command line the benchmark builds runs."""
    assert growth.time_run(growth.Run(2, "--jobs 1"), tmp_path) > 0
    assert len(list(tmp_path.glob("*.csv"))) == 1


@pytest.mark.slow
def test_tiny_run_gives_a_complete_table():
    """Every row on 2-3 points, one run each, the Dask rows where dask is installed."""
    result = growth.measure((2,), 3, repeats=1)
    rows = result["rows"]
    dask = growth.dask_available()
    assert len(rows) == len(growth.plan((2,), 3, dask))
    assert (result["note"] is None) == dask
    for r in rows:
        assert r["wall [s]"] > 0 and r["ms/point"] > 0 and r["start-up [%]"] > 0
    assert result["cores"] >= 1 and len(result["load"]["before"]) == 3
