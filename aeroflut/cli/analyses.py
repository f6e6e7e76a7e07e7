"""The commands of one analysis of one wing: flutter, divergence, modes, check, point,
compare, static. Each loads the config, makes one API call and prints what
`aeroflut.report.text` renders (or the JSON document)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from ..errors import ConfigError
from ..io import outputs
from ..report import text
from .app import (
    FIGURE_FORMATS,
    ConfigArg,
    DebugOpt,
    JsonOpt,
    OverwriteOpt,
    SensitivityOpt,
    SetOpt,
    emit_json,
    limits,
    load,
    method_for,
    register,
    source,
    warn_unverified,
    write,
)


def _exact(wing, modes: int | None, search: str | None, plot: bool):
    from ..solvers.flutter import flutter as run_flutter

    return run_flutter(wing, n_modes=modes, search=search)


def _pk(problem, modes: int | None, search: str | None, plot: bool):
    from ..report.plots import PK_PLOT_PER_DECADE
    from ..solvers.instability import flutter_of
    from ..solvers.pk import POINTS_PER_DECADE, pk_flutter

    per_decade = PK_PLOT_PER_DECADE if plot else POINTS_PER_DECADE
    if not problem.theory.local:  # the p-k is its flutter solver: convergence checked
        return flutter_of(problem, n_modes=modes, points_per_decade=per_decade)
    return pk_flutter(problem, **({} if modes is None else {"n_modes": modes}),
                      points_per_decade=per_decade)


#: ``--method``: the exact solver (``--modes`` tracked, ``--search``) or the modal p-k
#: baseline (``--modes`` in-vacuo modes of its basis, its default without; drawn finer
#: with ``--plot``); the default: exact for a theory local along the span, else pk
FLUTTER_METHODS = {"exact": _exact, "pk": _pk}


@register
def flutter(
    config: ConfigArg,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    vg: Annotated[Path | None, typer.Option(help="Write the V-g-f branches to CSV.")] = None,
    plot: Annotated[Path | None, typer.Option(
        help="Draw the V-g/V-f diagram " + FIGURE_FORMATS)] = None,
    modes_plot: Annotated[Path | None, typer.Option(
        "--modes-plot", help="Draw the flutter mode shape " + FIGURE_FORMATS)] = None,
    method: Annotated[str | None, typer.Option(
        help="exact (V-g tracking of the exact determinant) or pk (modal p-k); default "
             "exact, pk with aero.theory dlm.")] = None,
    modes: Annotated[int | None, typer.Option(
        "--modes", help="Modes tracked (exact) or exact in-vacuo modes of the p-k basis "
                          "(pk, default 8).")] = None,
    search: Annotated[str | None, typer.Option(
        help="exact method: tracking (every branch and crossing), modal (the critical "
             "onset, faster) or auto (tracking here, modal in sweeps); default "
             "analysis.search")] = None,
    sensitivity: SensitivityOpt = None,
    overwrite: OverwriteOpt = False,
    g_limits: Annotated[str | None, typer.Option(
        "--g-limits", help="Damping axis of --plot: LOW:HIGH, e.g. -0.5:0.5 (the "
                           "default) or -1:0.2.")] = None,
    debug: DebugOpt = False,
):
    """Flutter speed and frequency (exact V-g tracking and refinement, or modal p-k)."""
    from ..aero.theory import require_local
    from ..io.problem import SEARCHES
    from ..limits import MAX_MODES
    from ..solvers.instability import convergence_note
    from ..studies.provenance import check_table_file

    if method is not None and method not in FLUTTER_METHODS:
        raise ConfigError("--method", method, f"must be one of {', '.join(FLUTTER_METHODS)}")
    if search is not None and search not in SEARCHES:
        raise ConfigError("--search", search, f"must be one of {', '.join(SEARCHES)}")
    if modes is not None and not 1 <= modes <= MAX_MODES:
        raise ConfigError("--modes", modes, f"must be an integer in [1, {MAX_MODES}]")
    if sensitivity and method not in (None, "exact"):
        raise ConfigError("--sensitivity", sensitivity[0], "needs --method exact")
    if g_limits is not None and plot is None:
        raise ConfigError("--g-limits", g_limits, "applies to --plot only")
    g_range = limits(g_limits, "--g-limits")
    if search is not None and method not in (None, "exact"):
        raise ConfigError("--search", search, "applies to --method exact only (p-k "
                          "follows every mode in speed)")
    if vg:
        check_table_file(vg, "--vg", overwrite=overwrite)
    for option, path in (("--plot", plot), ("--modes-plot", modes_plot)):
        if path:
            outputs.check_plot_file(path, option)
    outputs.check_distinct([("--vg", vg), ("--plot", plot), ("--modes-plot", modes_plot)])
    problem = load(config, set_)
    if not problem.theory.local:
        for option, value in (("--search", search), ("--sensitivity", sensitivity)):
            if value:
                require_local(problem.theory, f"aeroflut flutter {option}")
    method = method_for(method, problem, "pk", "aeroflut flutter")
    params = _parameters(problem, sensitivity)
    res = FLUTTER_METHODS[method](problem, modes, search, plot is not None)
    _print_result(res, params, "flutter", json_out,
                  lambda sens: text.flutter_text(res, method, sens, convergence_note(res)))
    # after the result is printed: a failed write never loses it
    _write_flutter_files(res, vg, plot, modes_plot, g_range,
                         source("flutter", config, set_, method=method, modes=modes,
                                search=search))


def _write_flutter_files(res, vg: Path | None, plot: Path | None, modes_plot: Path | None,
                         g_range: tuple[float, float] | None, made_by: dict) -> None:
    """The files of `flutter`: the V-g table (``made_by``: its sidecar's source), the V-g
    plot (damping axis ``g_range``, default `plots.G_LIMITS`) and the flutter mode's."""
    if not (vg or plot or modes_plot):
        return  # plots imports pandas and matplotlib: ~0.25 s of a run's start-up
    from ..report import plots, tables
    from ..solvers.flutter import flutter_mode_shape
    from ..solvers.instability import divergence_of

    if vg:
        write(vg, "the V-g table", lambda: tables.write_vg_csv(res, vg, made_by))
    if plot:
        write(plot, "the V-g plot", lambda: plots.plot_vg(
            res, plot, g_limits=g_range or plots.G_LIMITS,
            divergence_speed=divergence_of(res.problem).speed))
    if modes_plot and res.flutter is not None:
        write(modes_plot, "the mode plot", lambda: plots.plot_flutter_mode(
            res, flutter_mode_shape(res.problem, res.flutter), modes_plot))
    if modes_plot and res.flutter is None:
        typer.echo(f"no flutter point: --modes-plot wrote nothing ({modes_plot} not "
                   "written)", err=True)


def _parameters(problem, sensitivity: list[str] | None) -> list:
    """The config parameters of ``--sensitivity`` (none without it: then the
    sensitivities' modules are not even imported)."""
    if not sensitivity:
        return []
    from ..studies.parameters import config_parameters

    return config_parameters(problem, sensitivity)


def _print_result(res, params: list, kind: str, json_out: bool, render) -> None:
    """Print a flutter or divergence result (``kind``) after its warning if unverified:
    its JSON document, or ``render(sens)``; ``sens``, the exact sensitivities to the
    ``params`` of `_parameters` (`solvers.sensitivity`), None without any."""
    sens = None
    if params:
        from ..solvers import sensitivity

        solve = {"flutter": sensitivity.flutter_sensitivities,
                 "divergence": sensitivity.divergence_sensitivities}[kind]
        sens = solve(res, params)
    warn_unverified(res)
    if not json_out:
        typer.echo(render(sens))
    elif sens is None:
        emit_json(res.to_dict())
    else:
        from ..io.quantities import with_units

        emit_json(with_units({**res.to_dict(), "sensitivities": sens.to_dict(),
                              "sensitivity_n_det": sens.n_det}))


#: ``divergence --method``: the exact static determinant, or the modal divergence on
#: ``--modes`` exact in-vacuo modes (any theory)
DIVERGENCE_METHODS = ("exact", "modal")


@register
def divergence(
    config: ConfigArg,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    method: Annotated[str | None, typer.Option(
        help="exact (static determinant, certified) or modal (on the exact in-vacuo "
             "modes: any aerodynamic theory); default exact, modal with aero.theory "
             "dlm.")] = None,
    modes: Annotated[int | None, typer.Option(
        "--modes", help="Exact in-vacuo modes of --method modal (default 8).")] = None,
    sensitivity: SensitivityOpt = None,
    debug: DebugOpt = False,
):
    """Divergence speed (static determinant, or modal)."""
    from ..aero.theory import require_local
    from ..limits import MAX_MODES

    if method is not None and method not in DIVERGENCE_METHODS:
        raise ConfigError("--method", method, f"must be one of {', '.join(DIVERGENCE_METHODS)}")
    if modes is not None and (method == "exact" or not 1 <= modes <= MAX_MODES):
        raise ConfigError("--modes", modes, f"an integer in [1, {MAX_MODES}] with --method "
                          "modal")
    if sensitivity and method not in (None, "exact"):
        raise ConfigError("--sensitivity", sensitivity[0], "needs --method exact")
    problem = load(config, set_)
    if sensitivity and not problem.theory.local:
        require_local(problem.theory, "aeroflut divergence --sensitivity")
    method = method_for(method, problem, "modal", "aeroflut divergence")
    if modes is not None and method == "exact":
        raise ConfigError("--modes", modes, "applies to --method modal only")
    params = _parameters(problem, sensitivity)
    # the solvers after the problem: `load` chooses the kernels
    from ..solvers.divergence import divergence as run_divergence
    from ..solvers.instability import convergence_note, divergence_of
    from ..solvers.modal_divergence import modal_divergence

    if method == "exact":
        res = run_divergence(problem)
    elif problem.theory.local:
        res = modal_divergence(problem, **({} if modes is None else {"n_modes": modes}))
    else:  # the modal divergence is its divergence solver: convergence checked
        res = divergence_of(problem, n_modes=modes)
    _print_result(res, params, "divergence", json_out,
                  lambda sens: text.divergence_text(res, sens, convergence_note(res)))


@register
def modes(
    config: ConfigArg,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    shapes: Annotated[Path | None, typer.Option(
        "--shapes", help="Write the mass-normalised mode shapes (h, theta and their "
                         "slopes per mode) to CSV.")] = None,
    points: Annotated[int | None, typer.Option(
        "--points", help="Stations of --shapes, uniform along the span (default 41).")] = None,
    overwrite: OverwriteOpt = False,
    debug: DebugOpt = False,
):
    """Natural frequencies in vacuo (and, with --shapes, the mode shapes)."""
    from ..limits import MAX_STATIONS
    from ..studies.provenance import check_table_file

    if points is not None and shapes is None:
        raise ConfigError("--points", points, "applies to --shapes only")
    if points is not None and not 2 <= points <= MAX_STATIONS:
        raise ConfigError("--points", points, f"must be an integer in [2, {MAX_STATIONS}]")
    if shapes:
        check_table_file(shapes, "--shapes", overwrite=overwrite)
    problem = load(config, set_)  # before the solvers: it chooses the kernels
    from ..solvers.modes import natural_frequencies

    res = natural_frequencies(problem)
    warn_unverified(res)
    mode_shapes = None
    if shapes:  # before anything is printed: a wing without them fails as a whole
        from ..solvers.shapes import SHAPE_POINTS
        from ..solvers.shapes import mode_shapes as shapes_of

        mode_shapes = shapes_of(problem, SHAPE_POINTS if points is None else points)
    if json_out:
        emit_json(res.to_dict())
    else:
        typer.echo(text.modes_text(res, problem.name))
    if shapes:
        from ..report import tables

        made_by = source("modes", config, set_, points=points)
        write(shapes, "the mode shapes", lambda: tables.write_shapes_csv(mode_shapes, shapes,
                                                                       made_by))
        if not json_out:
            typer.echo(f"  mode shapes (mass-normalised) -> {shapes}", err=True)


@register
def check(
    config: ConfigArg,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    stations: Annotated[Path | None, typer.Option(
        "--stations", help="Write the station table the wing is built from to CSV (the "
                           "format of stations: {file: ...}).")] = None,
    overwrite: OverwriteOpt = False,
    debug: DebugOpt = False,
):
    """Validate the config and print the derived section properties."""
    from ..io.config import describe_section
    from ..io.stations import station_table
    from ..studies.provenance import check_table_file

    if stations:
        check_table_file(stations, "--stations", overwrite=overwrite)
    problem = load(config, set_)
    table = station_table(problem.config) if stations else None
    d = describe_section(problem.wing)
    if json_out:
        emit_json(d)
    else:
        typer.echo(text.check_text(d, problem.name))
    if stations:
        from ..report import tables

        made_by = source("check", config, set_)
        write(stations, "the station table",
              lambda: tables.write_station_csv(table, stations, made_by))
        typer.echo(f"  station table (interpolation: {table[0]}) -> {stations}", err=True)


@register
def point(
    config: ConfigArg,
    speed: Annotated[float, typer.Option("--speed", help="Free-stream speed V in m/s.")],
    modes: Annotated[int, typer.Option(
        "--modes", help="Exact in-vacuo modes of the p-k basis.")] = 8,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    debug: DebugOpt = False,
):
    """The flight condition at a speed and every branch's frequency and damping (p-k)."""
    if not (math.isfinite(speed) and speed > 0):
        raise ConfigError("--speed", speed, "must be > 0 m/s")
    problem = load(config, set_)  # before the solvers: it chooses the kernels
    from ..solvers.pk import pk_point

    res = pk_point(problem, speed, modes)
    warn_unverified(res)
    if json_out:
        emit_json(res.to_dict())
    else:
        typer.echo(text.point_text(res, problem))


@register
def compare(
    config: ConfigArg,
    theory: Annotated[list[str] | None, typer.Option(
        "--theory", help="A theory to compare (repeatable; default every registered "
                         "one: strip, quasi-steady, dlm, corrected-strip).")] = None,
    out: Annotated[Path | None, typer.Option(help="Write the table to CSV.")] = None,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    overwrite: OverwriteOpt = False,
    debug: DebugOpt = False,
):
    """Flutter and divergence of one wing under every aerodynamic theory, against strip."""
    from ..aero.theory import theory_class
    from ..studies.compare import compare_theories, theory_problem

    for name in theory or []:
        theory_class(name)
    if out:
        outputs.check_data_file(out, "--out", overwrite=overwrite)
    problem = load(config, set_)
    res = compare_theories(problem, tuple(theory) if theory else None)
    if out:
        from ..report import tables

        made_by = source("compare", config, set_, theory=theory or None)
        write(out, "the table", lambda: tables.write_compare_csv(res, out, made_by))
    if json_out:
        emit_json(res.to_dict())
    else:
        typer.echo(text.compare_text(res, theory_problem(problem, res.reference)))


@register
def static(
    config: ConfigArg,
    speed: Annotated[float, typer.Option("--speed", help="Free-stream speed V in m/s.")],
    alpha: Annotated[float, typer.Option(
        "--alpha", help="Rigid angle of attack in the streamwise plane, in deg.")],
    out: Annotated[Path | None, typer.Option(
        "--out", help="Write the spanwise distributions to CSV.")] = None,
    plot: Annotated[Path | None, typer.Option(
        help="Draw deflection, twist and lift along the span " + FIGURE_FORMATS)] = None,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    overwrite: OverwriteOpt = False,
    debug: DebugOpt = False,
):
    """Static aeroelastic response to a rigid angle of attack (exact, subcritical)."""
    from ..studies.provenance import check_table_file

    if not (math.isfinite(speed) and speed > 0):
        raise ConfigError("--speed", speed, "must be > 0 m/s")
    if not (math.isfinite(alpha) and abs(alpha) < 90):
        raise ConfigError("--alpha", alpha, "must be in (-90, 90) deg")
    if out:
        check_table_file(out, "--out", overwrite=overwrite)
    if plot:
        outputs.check_plot_file(plot, "--plot")
    outputs.check_distinct([("--out", out), ("--plot", plot)])
    problem = load(config, set_)  # before the solvers: it chooses the kernels
    from ..solvers.static import static_response

    res = static_response(problem, speed, math.radians(alpha))
    if res.status == "ok":  # above divergence: the WARNING line of the output says it
        warn_unverified(res)

    def write_files():  # after the result is printed: a failed write never loses it
        if not (out or plot):
            return
        from ..report import plots, tables

        if out:
            made_by = source("static", config, set_, speed=speed, alpha=alpha)
            write(out, "the spanwise table", lambda: tables.write_static_csv(res, out,
                                                                            made_by))
        if plot:
            write(plot, "the plot", lambda: plots.plot_static(
                res, plot, title=f"Static response of {problem.name}: V = {speed:g} m/s, "
                f"alpha = {alpha:g} deg"))

    if json_out:
        emit_json(res.to_dict())
    else:
        typer.echo(text.static_text(res, problem.name, problem.wing.sweep, speed, alpha))
    write_files()
    if out and not json_out:
        typer.echo(f"  spanwise table -> {out}", err=True)
