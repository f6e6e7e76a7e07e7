"""Parametric studies of wings: sweeps of flutter and divergence, study files (their plots
in `aeroflut.report.plots`).

The physics-aware layer over the generic `aeroflut.studies.sweep` machinery: `evaluate_wing` turns
one config into one CSV row, `wing_sweep` runs a grid, a *study* (YAML) names a base wing,
overrides, the sweep and the plot.

CSV columns of a wing sweep (units):

    flutter_speed [m/s] free stream   flutter_frequency [rad/s]   reduced_frequency [-]
    lambda_F = V_F/(b omega_h) [-]    Omega_F = omega_F/omega_h [-]   flutter_mode [-]
    flutter_mach [-]   flutter_eas [m/s] equivalent airspeed
    divergence_speed [m/s] free stream   lambda_div = Qn^(1/2)/cos(Lambda) [-]
    divergence_mach [-]   divergence_eas [m/s]
    critical_speed [m/s] free stream, the lower of flutter and divergence speed
    critical: flutter | divergence (which one; `critical.critical_speed`)
    altitude [m] (ISA, empty when the density was given)   structural_damping g_s [-]
    status: ok | no_flutter | no_divergence | error;  message: the reason

With sensitivities (``sweep --sensitivity KEY``), after lambda_div, per key:

    dVF_d<KEY>, dVD_d<KEY> [m/s per unit of KEY]: dV_F/dp and dV_D/dp (`solvers.sensitivity`;
    empty where undefined, e.g. one-sided at a mode switch: the message says so)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..aero.theory import require_local
from ..caches import NEIGHBOUR
from ..errors import ConfigError
from ..io.config import parse_override, problem_from_dict, read_yaml
from ..io.problem import Problem
from ..io.stations import read_tables
from ..model.operator import operator_change
from ..solvers.divergence import DivergenceResult, divergence
from ..solvers.flutter import FlutterResult, flutter
from ..solvers.instability import divergence_of, flutter_of
from ..solvers.modes import CONTINUE_CHANGE, modal_operator
from .critical import critical_speed
from .derived import Derived, parse_derived
from .parameters import config_parameters, sensitivities
from .sweep.executors import executor_named
from .sweep.points import apply_point, checked_names, param_name, parse_values
from .sweep.run import run_sweep

#: output columns of a wing sweep, in order (units in the module docstring)
WING_COLUMNS = (
    "flutter_speed", "flutter_frequency", "reduced_frequency", "lambda_F", "Omega_F",
    "flutter_mode", "flutter_mach", "flutter_eas", "divergence_speed", "lambda_div",
    "divergence_mach", "divergence_eas", "critical_speed", "critical", "altitude",
    "structural_damping", "verified", "status", "message",
)
#: the last points whose frequencies and divergence roots predict the next point's
#: (`extrapolated`) [-]
HISTORY = 3
#: the columns that close every row, after the sensitivities: whether the row's results
#: are certified, the status and the message (with the reason when not certified)
ROW_TAIL = ("verified", "status", "message")



def study_problem(config: dict, *, name: str = "wing") -> Problem:
    """The problem of a config mapping (`config.problem_from_dict`) for a study of
    flutter and divergence, validated before any point runs (every theory: a lifting
    surface's points take the modal solvers, `solvers.instability`)."""
    return problem_from_dict(config, name=name)


def exact_problem(config: dict, *, name: str = "wing") -> Problem:
    """`study_problem` for a study that needs the exact determinant (sensitivities, the
    optimiser): an aerodynamic theory that is not local along the span is refused here,
    before any point runs."""
    problem = study_problem(config, name=name)
    require_local(problem.theory, "a study with sensitivities")
    return problem


def sweep_point(problem: Problem) -> tuple[FlutterResult, DivergenceResult]:
    """The critical flutter onset and the divergence of one sweep point (``analysis.search:
    auto`` means the modal search here), continuing the last points of this thread's chunk.

    The in-vacuo operator, the frequencies, the flutter crossings and the divergence root
    of the last HISTORY points of each kind of wing are kept (`caches.NEIGHBOUR`, emptied
    at the start of each chunk of the grid, `sweep.evaluation.chunk_length`). The next
    point predicts its frequencies, its crossings (`predicted_crossings`: where the modal
    search's Newton starts, about one iteration less) and its lambda_div by
    extrapolating the last three quadratically (the
    last two linearly at the second point of a chunk; `extrapolated`: a polynomial in
    the point index, a step of the implicit function theorem's second order along a
    uniform sweep, which leaves the secant about one iteration less per root) and
    corrects them: the frequencies by the batched secant, continued
    instead of scanned (`modes.natural_frequencies`) if its operator is within
    `modes.CONTINUE_CHANGE`, the divergence root on the scan's bracket around the
    prediction (`divergence`'s ``guess``; a static determinant already solved and
    certified, e.g. along a sweep of the inertia, takes its root from
    `caches.DIVERGENCE`); each is certified as a scan's, and scanned
    where the certificate does not agree. Results do not depend on it: crossings are
    polished from their rounded roots (`solvers.flutter.crossings.polish`), a continued
    divergence root is refined from the scan's own bracket.
    """
    if not problem.theory.local:  # a lifting surface: the modal solvers, checked
        return flutter_of(problem), divergence_of(problem)
    analysis = problem.analysis
    search = "modal" if analysis.search == "auto" else analysis.search
    kind = (problem.wing.restrained, analysis.n_modes, search)
    op = modal_operator(problem.wing, analysis.n_modes)
    last = NEIGHBOUR.get(kind) or _Neighbours(None, (), (), ())
    near = last.operator is not None and operator_change(last.operator, op) <= CONTINUE_CHANGE
    bases, crossings = (last.bases, last.crossings) if near else ((), ())
    fr = flutter(problem, search=search, guess=extrapolated(bases) if near else None,
                 starts=predicted_crossings(crossings) if near else None)
    dr = divergence(problem, guess=extrapolated(last.roots))  # whatever the in-vacuo change
    roots = _appended(last.roots, dr.lambda_div) if dr.lambda_div is not None else ()
    NEIGHBOUR.put(kind, _Neighbours(op, _appended(bases, fr.basis),
                                    _appended(crossings, crossing_keys(fr)), roots))
    return fr, dr


class _Neighbours(NamedTuple):
    """What `sweep_point` keeps of the last HISTORY points of a kind of wing: the last
    in-vacuo operator, and the frequencies (`FlutterResult.basis`), the crossings
    (`crossing_keys`) and the lambda_div of each point, oldest first."""

    operator: Any
    bases: tuple
    crossings: tuple
    roots: tuple


def _appended(history: tuple, value: Any) -> tuple:
    """The last HISTORY - 1 values of ``history`` and ``value``."""
    return (*history[-HISTORY + 1:], value)


def crossing_keys(result: FlutterResult) -> dict[tuple[int, bool], tuple[float, float]]:
    """{(mode, onset): (k [-], omega [rad/s])} of the result's crossings, but those whose
    branch has two of that direction (the key would not tell them apart)."""
    seen: dict = {}
    for c in result.crossings:
        key = (c.mode, c.onset)
        seen[key] = None if key in seen else (c.reduced_frequency, c.frequency)
    return {key: x for key, x in seen.items() if x is not None}


def predicted_crossings(history: Sequence[dict]) -> dict[tuple[int, bool], Any]:
    """The next point's crossings (`flutter`'s ``starts``) from those of the last points
    (`crossing_keys`): each crossing of the last point `extrapolated` from its values
    at the points before it that have it too."""
    out = {}
    for key in history[-1] if history else ():
        values = []
        for point in reversed(history):
            if key not in point:
                break
            values.insert(0, point[key])
        out[key] = tuple(float(x) for x in extrapolated(values))
    return out


def extrapolated(history: Sequence) -> Any:
    """The next of a sequence of values (floats, or tuples of equal length) predicted
    from its last three by the quadratic through them, ``3 x_n - 3 x_(n-1) + x_(n-2)``,
    from its last two linearly, ``2 x_n - x_(n-1)``, where the one before is missing or
    unlike (the last alone if there is one; None for none): each a float or a numpy
    array."""
    if not history:
        return None
    x1 = np.asarray(history[-1], dtype=float)
    if len(history) < 2 or np.shape(history[-2]) != x1.shape:
        return x1 if x1.ndim else float(x1)
    x0 = np.asarray(history[-2], dtype=float)
    if len(history) < 3 or np.shape(history[-3]) != x1.shape:
        x = 2 * x1 - x0
    else:
        x = 3 * x1 - 3 * x0 + np.asarray(history[-3], dtype=float)
    return x if x.ndim else float(x)


#: the sensitivity columns of each key: (instability, column prefix)
SENSITIVITY_KINDS = (("flutter", "dVF_d"), ("divergence", "dVD_d"))


def sensitivity_columns(keys: Sequence[str]) -> list[str]:
    """The columns ``dVF_d<KEY>``, ``dVD_d<KEY>`` of each key, in order."""
    return [prefix + param_name(k) for k in keys for _, prefix in SENSITIVITY_KINDS]


def wing_columns(sensitivity: Sequence[str] = ()) -> list[str]:
    """The output columns of a wing sweep: `WING_COLUMNS`, the sensitivity columns before
    its `ROW_TAIL`."""
    n = len(ROW_TAIL)
    return [*WING_COLUMNS[:-n], *sensitivity_columns(sensitivity), *WING_COLUMNS[-n:]]


def evaluate_wing(config: dict, sensitivity: Sequence[str] = ()) -> dict[str, Any]:
    """One sweep point as a CSV row (`wing_columns`): `sweep_point` of ``config``, and the
    sensitivities of its speeds to each key of ``sensitivity``."""
    problem = problem_from_dict(config)
    fr, dr = sweep_point(problem)
    row: dict[str, Any] = dict.fromkeys(wing_columns(sensitivity)[:-len(ROW_TAIL)])
    messages = []
    if fr.flutter is not None:
        f = fr.flutter
        row.update(flutter_speed=f.speed, flutter_frequency=f.frequency,
                   reduced_frequency=f.reduced_frequency, lambda_F=f.lambda_F,
                   Omega_F=f.Omega_F, flutter_mode=f.mode, flutter_mach=f.mach,
                   flutter_eas=f.eas)
    else:
        messages.append(fr.message)
    if dr.speed is not None:
        row.update(divergence_speed=dr.speed, lambda_div=dr.lambda_div,
                   divergence_mach=dr.mach, divergence_eas=dr.eas)
    else:
        messages.append(dr.message)
    row["critical_speed"], row["critical"] = critical_speed(row["flutter_speed"],
                                                            row["divergence_speed"])
    g = problem.wing.structural_damping
    row.update(altitude=problem.flight.altitude,
               structural_damping=" ".join(map(repr, g)) if isinstance(g, tuple) else g)
    if sensitivity:
        sens = sensitivities(problem, sensitivity, flutter=fr, divergence=dr)
        for key in sensitivity:
            for kind, prefix in SENSITIVITY_KINDS:
                s = sens[kind][param_name(key)]
                row[prefix + s.key] = s.speed
                if s.base_speed is not None and s.message:  # e.g. one-sided
                    messages.append(f"{prefix}{s.key}: {s.message}")
    for what, res in (("flutter", fr), ("divergence", dr)):
        # a "no divergence" message already carries its reason: said once
        if not res.verified and res.reason not in " ".join(messages):
            messages.append(f"{what} not verified: {res.reason}")
    row["verified"] = fr.verified and dr.verified
    row["status"] = ("no_flutter" if fr.flutter is None
                     else "no_divergence" if dr.speed is None else "ok")
    row["message"] = "; ".join(m for m in messages if m)
    return row


def wing_sweep(base: dict, params: list[tuple[Any, list]], out: str | Path, *,
               sensitivity: Sequence[str] = (), **kw):
    """Flutter and divergence over the grid of ``params`` (see `aeroflut.studies.sweep.run_sweep`),
    with the sensitivities to the keys of ``sensitivity`` (`evaluate_wing`)."""
    evaluate = partial(evaluate_wing, sensitivity=tuple(sensitivity)) if sensitivity \
        else evaluate_wing
    return run_sweep(base, params, evaluate, out, columns=wing_columns(sensitivity),
                     check=exact_problem if sensitivity else study_problem, **kw)


def base_config(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> dict:
    """The raw wing config of ``path`` with ``KEY=VALUE`` overrides (``--set``) applied,
    validated, so that a bad base fails before any point of a sweep runs."""
    raw = apply_point(read_yaml(path), dict(map(parse_override, overrides)))
    raw = read_tables(raw, Path(path).parent)  # its tables, beside it: no point reads a file
    study_problem(raw)
    return raw


#: the default panels of a sweep plot: the critical speed, flutter and divergence speed
SPEED_PANELS = ("critical_speed", "flutter_speed", "divergence_speed")


def sweep_file(config: str | Path, param: list[str], values: list[str], out: str | Path, *,
               overrides: list[str] | tuple[str, ...] = (), sensitivity: Sequence[str] = (),
               executor: str = "process", scheduler: str | None = None, **kw):
    """`aeroflut sweep`: flutter and divergence of the wing file ``config`` (with
    ``overrides``, recorded with the sweep) over the grid of the keys ``param`` and their
    ``values`` (one SPEC per key, `sweep.parse_values`), written to ``out``, with the
    sensitivities to the keys of ``sensitivity`` (`wing_sweep`). ``executor``:
    `sweep.executor_named`; ``kw``: `run_sweep`'s jobs, resume, progress. The base, the
    grid and the sensitivity keys are checked before any point runs. Returns the table
    and the base wing (its name titles the sweep's plot)."""
    if len(param) != len(values):
        raise ConfigError("--values", len(values), f"give one --values per --param "
                          f"({len(param)} --param)")
    run = executor_named(executor, scheduler)
    raw = base_config(config, overrides)
    base = problem_from_dict(raw, name=Path(config).stem)
    config_parameters(base, sensitivity)
    params = [(p, parse_values(v, name=p)) for p, v in zip(param, values, strict=True)]
    df = wing_sweep(raw, params, out, executor=run, sensitivity=sensitivity,
                    notes={"overrides": list(overrides)}, **kw)
    return df, base


# --------------------------------------------------------------------------- studies


@dataclass(frozen=True)
class Study:
    """A study file: base wing + overrides + sweep + plot (every key is in
    docs/guide/studies-and-figures.md).

    title : caption-like title; base : path of the base wing config (relative to the
    study file); set : {dotted key: value} overrides; sweep : [(key, values), ...];
    plot : {x, y, curves, labels, xlabel, ylabel, legend_title}; derived : the derived
    parameters, swept by name, that set keys by formulas (`derived.parse_derived`).
    """

    name: str
    title: str
    base: dict
    params: list[tuple[Any, list]]
    plot: dict = field(default_factory=dict)
    notes: str = ""
    derived: dict[str, Derived] = field(default_factory=dict)


_PLOT_KEYS = {"x", "y", "curves", "labels", "xlabel", "ylabel", "legend_title"}


def _names(value: Any, key: str, what: str) -> list[str]:
    """One text or a non-empty list of texts (a study's param, plot.y, plot.curves)."""
    items = value if isinstance(value, list) else [value]
    if not items or not all(isinstance(v, str) and v for v in items):
        raise ConfigError(key, value, f"must be {what}: a name or a list of names")
    return items


def _study_plot(plot: Any, names: list[str]) -> dict:
    """The plot mapping of a study, every key checked (module docstring, `Study`)."""
    if plot is None:
        plot = {}
    if not isinstance(plot, dict):
        raise ConfigError("plot", plot, f"must be a mapping of {sorted(_PLOT_KEYS)}")
    for key in plot:
        if key not in _PLOT_KEYS:
            raise ConfigError(f"plot.{key}", plot[key], f"allowed: {sorted(_PLOT_KEYS)}")
    plot = {"x": names[0], "y": list(SPEED_PANELS),
            "curves": names[1] if len(names) > 1 else None, **plot}
    for key in ("x", "curves"):
        if key == "curves" and plot[key] is None:
            continue
        for c in _names(plot[key], f"plot.{key}", "a swept parameter"):
            if c not in names:
                raise ConfigError(f"plot.{key}", c, f"must be a swept parameter: {names}")
    if not isinstance(plot["x"], str):
        raise ConfigError("plot.x", plot["x"], "must be one swept parameter")
    numeric = [c for c in WING_COLUMNS[:-len(ROW_TAIL)] if c != "critical"]
    for y in _names(plot["y"], "plot.y", "an output column"):
        if y not in numeric:
            raise ConfigError("plot.y", y, f"must be one of {numeric}")
    for key in ("xlabel", "legend_title"):
        if plot.get(key) is not None and not isinstance(plot[key], str):
            raise ConfigError(f"plot.{key}", plot[key], "must be text")
    if plot.get("ylabel") is not None:
        _names(plot["ylabel"], "plot.ylabel", "text")
    labels = plot.get("labels")
    if labels is not None and not (isinstance(labels, dict)
                                   and all(isinstance(v, str) for v in labels.values())):
        raise ConfigError("plot.labels", labels, "must map values to their legend text")
    return plot


def load_study(path: str | Path) -> Study:
    """Read and check a study file (ConfigError on any bad key)."""
    path = Path(path)
    raw = read_yaml(path)
    allowed = {"title", "base", "set", "sweep", "plot", "notes", "derived"}
    for key in raw:
        if key not in allowed:
            raise ConfigError(key, raw[key], f"unknown study key; allowed: {sorted(allowed)}")
    if "base" not in raw or "sweep" not in raw:
        raise ConfigError("base" if "base" not in raw else "sweep", None, "missing study key")
    if not isinstance(raw["base"], str) or not raw["base"]:
        raise ConfigError("base", raw["base"], "must be the path of a wing config (text)")
    base_path = (path.parent / raw["base"]).resolve()
    base = read_tables(read_yaml(base_path), base_path.parent)
    overrides = raw.get("set") or {}
    if not isinstance(overrides, dict):
        raise ConfigError("set", overrides, "must map dotted keys to values, e.g. "
                          "{geometry.sweep: 30}")
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise ConfigError("set", key, "keys are dotted keys, e.g. geometry.sweep")
        base = apply_point(base, {key: value})
    if not isinstance(raw["sweep"], list) or not raw["sweep"]:
        raise ConfigError("sweep", raw["sweep"], "a list of {param, values}")
    params = []
    for i, item in enumerate(raw["sweep"]):
        if not isinstance(item, dict) or set(item) != {"param", "values"}:
            raise ConfigError(f"sweep.{i}", item, "must be {param: KEY, values: SPEC}")
        keys = _names(item["param"], f"sweep.{i}.param", "a dotted key")
        key = tuple(keys) if isinstance(item["param"], list) else keys[0]
        params.append((key, parse_values(item["values"], name=f"sweep.{i}.values")))
    derived = parse_derived(raw.get("derived"))
    names = checked_names([k for k, _ in params], derived)
    for name in derived:
        if name not in names:
            raise ConfigError(f"derived.{name}", name, f"is not swept: the sweep's "
                              f"parameters are {names}")
    for key in ("title", "notes"):
        if not isinstance(raw.get(key, ""), (str, int, float)):
            raise ConfigError(key, raw[key], "must be text")
    return Study(name=path.stem, title=str(raw.get("title", path.stem)), base=base,
                 params=params, plot=_study_plot(raw.get("plot"), names),
                 notes=str(raw.get("notes", "")), derived=derived)
