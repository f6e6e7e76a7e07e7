"""The certificate reaches the user: every result's ``verified`` and, when it is
false, its reason, in the text output (one warning line on stderr), the JSON (top-level
``verified`` and ``reason``) and the sweep CSV (a ``verified`` column)."""

import json
from dataclasses import replace

import pandas as pd
import pytest
from typer.testing import CliRunner

import aeroflut
import aeroflut.solvers.divergence as divergence_module
import aeroflut.solvers.flutter as flutter_module
import aeroflut.solvers.modes as modes_module
from aeroflut.cli import app
from aeroflut.numerics.roots import FirstRealRoot
from tests.helpers import CONFIGS

GOLAND = str(CONFIGS / "goland.yaml")
WARNING = "Warning: not verified:"


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("command", ["modes", "flutter", "divergence"])
def test_a_certified_result_says_so(command):
    res = run(command, GOLAND, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["verified"] is True and doc["reason"] is None
    assert WARNING not in res.stderr


def test_a_certified_static_response_says_so():
    res = run("static", GOLAND, "--speed", 100, "--alpha", 2, "--json")
    doc = json.loads(res.stdout)
    assert doc["verified"] is True and WARNING not in res.stderr


@pytest.fixture
def uncertified_modes(monkeypatch):
    """Natural frequencies as computed, but without their certificate."""
    real = modes_module.natural_frequencies

    def uncertified(*a, **kw):
        return replace(real(*a, **kw), verified=False, reason="count unresolved (test)")

    aeroflut.clear_caches()
    monkeypatch.setattr(modes_module, "natural_frequencies", uncertified)
    monkeypatch.setattr(flutter_module, "natural_frequencies", uncertified)
    yield
    aeroflut.clear_caches()


@pytest.fixture
def uncertified_divergence(monkeypatch):
    """The divergence root as found, but not certified by its contour."""
    real = divergence_module.first_real_root

    def uncertified(*a, **kw):
        return FirstRealRoot(real(*a, **kw).root, False, "contour unresolved (test)")

    aeroflut.clear_caches()  # no root certified before the patch is taken from the cache
    monkeypatch.setattr(divergence_module, "first_real_root", uncertified)
    # a continued root's contour unresolved too: it falls back to the scan's
    monkeypatch.setattr(divergence_module, "count_zeros_deflated", lambda *a, **kw: None)
    yield
    aeroflut.clear_caches()


def test_uncertified_modes_warn_in_text_and_json(uncertified_modes):
    text = run("modes", GOLAND)
    assert text.exit_code == 0
    assert f"{WARNING} count unresolved (test)" in text.stderr
    assert "rad/s" in text.stdout  # the frequencies are still printed
    doc = json.loads(run("modes", GOLAND, "--json").stdout)
    assert doc["verified"] is False and doc["reason"] == "count unresolved (test)"


def test_flutter_on_an_uncertified_basis_is_not_certified(uncertified_modes):
    res = run("flutter", GOLAND, "--json", "--search", "modal")
    doc = json.loads(res.stdout)
    assert doc["flutter"]["speed"] == pytest.approx(136.95, abs=0.01)
    assert doc["verified"] is False and "in-vacuo natural frequencies" in doc["reason"]
    assert res.stderr.count(WARNING) == 1


def test_uncertified_divergence_warns_and_static_inherits_it(uncertified_divergence):
    res = run("divergence", GOLAND)
    assert res.exit_code == 0 and f"{WARNING} contour unresolved (test)" in res.stderr
    assert "252.2" in res.stdout
    doc = json.loads(run("divergence", GOLAND, "--json").stdout)
    assert doc["verified"] is False and doc["reason"] == "contour unresolved (test)"
    static = json.loads(run("static", GOLAND, "--speed", 100, "--alpha", 2, "--json").stdout)
    assert static["verified"] is False and "contour unresolved (test)" in static["reason"]


def test_sweep_rows_carry_verified(tmp_path, uncertified_divergence):
    out = tmp_path / "s.csv"
    res = run("sweep", GOLAND, "--param", "geometry.sweep", "--values", "0,5", "--out", out,
              "--quiet", "--jobs", 1)
    assert res.exit_code == 0, res.output
    df = pd.read_csv(out)
    assert list(df.columns[-3:]) == ["verified", "status", "message"]
    assert not df["verified"].any()
    assert df["message"].str.contains("divergence not verified: contour unresolved").all()


def test_certified_sweep_rows(tmp_path):
    out = tmp_path / "s.csv"
    assert run("sweep", GOLAND, "--param", "geometry.sweep", "--values", "0,5", "--out", out,
               "--quiet", "--jobs", 1).exit_code == 0
    assert pd.read_csv(out)["verified"].all()
