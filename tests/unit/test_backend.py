"""The kernels' choice (`numerics.backend`): the variable, the command line's default, and
the NumPy/SciPy twins giving the compiled kernels' answers."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from aeroflut.errors import ConfigError
from aeroflut.numerics import backend
from aeroflut.numerics.kernels import jit
from tests.helpers import CONFIGS

#: the twins and the compiled kernels evaluate the same determinant in another order of
#: operations: their roots agree to this (relative) [-]
SAME_ANSWER = 1e-10


def test_the_variable_is_read_and_a_bad_value_is_one_line(monkeypatch):
    monkeypatch.delenv(backend.KERNELS, raising=False)
    assert backend.requested() == backend.COMPILED
    for value in backend.CHOICES:
        monkeypatch.setenv(backend.KERNELS, value)
        assert backend.requested() == value
    monkeypatch.setenv(backend.KERNELS, "fast")
    with pytest.raises(ConfigError, match="AEROFLUT_KERNELS = 'fast': must be one of "
                                          "compiled, numpy, auto"):
        backend.requested()


def test_auto_is_resolved_by_the_wing_and_nothing_else_is(monkeypatch):
    for name in backend.TWIN_BLAS:
        monkeypatch.delenv(name, raising=False)
    for one_operator, kernels in ((False, backend.COMPILED), (True, backend.NUMPY)):
        monkeypatch.setenv(backend.KERNELS, backend.AUTO)
        backend.resolve_auto(one_operator)
        assert os.environ[backend.KERNELS] == kernels
        assert all((os.environ.get(name) == value) == one_operator
                   for name, value in backend.TWIN_BLAS.items())
    monkeypatch.setenv(backend.KERNELS, backend.COMPILED)
    backend.resolve_auto(True)
    assert os.environ[backend.KERNELS] == backend.COMPILED
    monkeypatch.delenv(backend.KERNELS)
    backend.resolve_auto(True)
    assert backend.KERNELS not in os.environ


#: run in a fresh process: the console entry point of a command, then whether numba was
#: imported
_ENTRY = """
import sys
sys.argv = ["aeroflut", *sys.argv[1:]]
from aeroflut.cli import main
try:
    main()
except SystemExit as exit:
    print("numba imported:", "numba" in sys.modules, file=sys.stderr)
    raise
"""


def _entry(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if k != backend.KERNELS} | (env or {})
    return subprocess.run([sys.executable, "-c", _ENTRY, *args], capture_output=True,
                          text=True, env=environ, timeout=300)


@pytest.mark.skipif(jit.njit is None, reason="numba not installed")
def test_the_console_entry_loads_numba_only_where_it_pays(tmp_path):
    goland, stepped = str(CONFIGS / "goland.yaml"), str(CONFIGS / "goland_stepped_store.yaml")
    for args, env, numba in [
        *(((command, goland, *more), {}, False)  # one answer, one uniform operator
          for command, *more in (("modes",), ("flutter", "--search", "modal"),
                                 ("divergence",), ("point", "--speed", "100"),
                                 ("static", "--speed", "100", "--alpha", "2"))),
        (("modes", stepped), {}, True),  # a chain of pieces: compiled
        (("modes", goland), {backend.KERNELS: backend.COMPILED}, True),  # the user's say
        (("sweep", goland, "--param", "inertia.cg_offset", "--values", "0.2", "--out",
          str(tmp_path / "s.csv"), "--quiet"), {}, True),  # many answers: compiled
    ]:
        run = _entry(*args, env=env)
        assert run.returncode == 0, run.stderr
        assert f"numba imported: {numba}" in run.stderr, args
    run = _entry("modes", goland, env={backend.KERNELS: "fast"})
    assert run.returncode == 2
    assert run.stderr.splitlines()[0] == ("Error: AEROFLUT_KERNELS = 'fast': must be one "
                                          "of compiled, numpy, auto (an environment "
                                          "variable)")


#: the answers of one wing, computed in the process the script runs in
_ANSWERS = """
import json, sys
import aeroflut
from aeroflut.io.config import load_config
problem = load_config(sys.argv[1], sys.argv[2:])
fr = aeroflut.flutter(problem, search="modal")
dr = aeroflut.divergence(problem)
w = aeroflut.natural_frequencies(problem).frequencies
print(json.dumps({"V_F": fr.flutter.speed, "omega_F": fr.flutter.frequency,
                  "V_D": dr.speed, "omega": list(w),
                  "verified": bool(fr.verified and dr.verified)}))
"""


@pytest.mark.skipif(jit.njit is None, reason="numba not installed")
@pytest.mark.parametrize("config, overrides", [
    ("goland.yaml", ()),
    ("goland_wr_shear.yaml", ("geometry.sweep=30",)),  # the stiff warping pair split off
    # chains: the twins' Python loop over the pieces takes seconds (the command line gives
    # them numba's kernels), so these two run with the slow tests
    pytest.param("goland_stepped_store.yaml", (), marks=pytest.mark.slow),
    pytest.param("goland_tapered.yaml", (), marks=pytest.mark.slow),
])
def test_the_twins_give_the_compiled_answers(config, overrides):
    answers = {}
    for kernels in backend.CHOICES:
        env = {k: v for k, v in os.environ.items() if k != backend.KERNELS}
        run = subprocess.run(
            [sys.executable, "-c", _ANSWERS, str(CONFIGS / config), *overrides],
            capture_output=True, text=True, env=env | {backend.KERNELS: kernels},
            timeout=600)
        assert run.returncode == 0, run.stderr
        answers[kernels] = json.loads(run.stdout)
    twin, compiled = answers[backend.NUMPY], answers[backend.COMPILED]
    assert twin["verified"] and compiled["verified"]
    for key in ("V_F", "omega_F", "V_D"):
        assert (twin[key] is None) == (compiled[key] is None), key
        if compiled[key] is not None:  # no divergence of the aft-swept wing
            assert twin[key] == pytest.approx(compiled[key], rel=SAME_ANSWER), key
    assert twin["omega"] == pytest.approx(compiled["omega"], rel=SAME_ANSWER)
