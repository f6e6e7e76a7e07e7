"""The `aeroflut` command line: load the config, make one API call, render.

Exit codes: 0 a computed result ("none found" included); 2 bad input (one line on stderr);
1 an unexpected numerical failure; 130 on Ctrl-C. ``--debug`` shows tracebacks.
"""

from __future__ import annotations

import json
import math
import sys
from functools import wraps
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from . import config as cfg
from .divergence import divergence as run_divergence
from .errors import AeroflutError, ConfigError
from .flutter import flutter as run_flutter
from .modes import natural_frequencies

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Exact flutter and divergence of swept anisotropic wings (SI units).")

# shared options, defined once
ConfigArg = Annotated[Path, typer.Argument(help="Wing configuration (YAML, SI units).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print a JSON document on stdout.")]
SetOpt = Annotated[list[str] | None, typer.Option(
    "--set", help="Override a config value: KEY=VALUE (dotted key), repeatable.")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks.")]


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def emit_json(doc: dict) -> None:
    typer.echo(json.dumps(_jsonable(doc), indent=2))


def command(fn):
    """Map aeroflut's errors to one stderr line and an exit code (2 input, 1 numerics)."""

    @wraps(fn)
    def wrapper(*args, debug: bool = False, **kwargs):
        try:
            return fn(*args, **kwargs)
        except typer.Exit:
            raise
        except ConfigError as exc:
            if debug:
                raise
            typer.echo(f"Error: {exc}", err=True)
            raise typer.Exit(2) from None
        except AeroflutError as exc:
            if debug:
                raise
            typer.echo(f"Error: {exc}", err=True)
            raise typer.Exit(1) from None
        except KeyboardInterrupt:
            typer.echo("Interrupted.", err=True)
            raise typer.Exit(130) from None

    return wrapper


def _load(config: Path, overrides: list[str] | None):
    return cfg.load_config(config, overrides or [])


def _table(rows: list[tuple[str, str, str]]) -> str:
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    return "\n".join(f"  {a:<{w0}}  {b:>{w1}}  {c}" for a, b, c in rows)


@app.command()
def flutter(
    config: ConfigArg,
    json_out: JsonOpt = False,
    set_: SetOpt = None,
    vg: Annotated[Path | None, typer.Option(help="Write the V-g-f branches to CSV.")] = None,
    plot: Annotated[Path | None, typer.Option(help="Draw the V-g/V-f diagram (PNG).")] = None,
    modes_plot: Annotated[Path | None, typer.Option(
        "--modes-plot", help="Draw the flutter mode shape (PNG).")] = None,
    debug: DebugOpt = False,
):
    """Flutter speed and frequency (exact V-g tracking and refinement)."""
    _flutter(config, json_out, set_, vg, plot, modes_plot, debug=debug)


@command
def _flutter(config, json_out, set_, vg, plot, modes_plot):
    wing = _load(config, set_)
    res = run_flutter(wing)
    if vg or plot or modes_plot:
        from . import plots

        if vg:
            plots.write_vg_csv(res, vg)
        if plot:
            plots.plot_vg(res, plot)
        if modes_plot and res.flutter is not None:
            plots.plot_flutter_mode(res, modes_plot)
    if json_out:
        emit_json(res.to_dict())
        return
    typer.echo(f"Flutter of {wing.name} (sweep {math.degrees(wing.sweep):g} deg, "
               f"rho = {wing.density:g} kg/m^3, omega_h = {res.omega_h:.4f} rad/s)")
    f = res.flutter
    if f is None:
        typer.echo(f"  no flutter: {res.message}")
    else:
        typer.echo(_table([
            ("flutter speed V_F", f"{f.speed:.4f}", "m/s (free stream)"),
            ("normal speed V_n", f"{f.normal_speed:.4f}", "m/s"),
            ("flutter frequency", f"{f.frequency:.4f}", f"rad/s ({f.frequency_hz:.4f} Hz)"),
            ("reduced frequency k", f"{f.reduced_frequency:.5f}", "-"),
            ("lambda_F = V_F/(b omega_h)", f"{f.lambda_F:.5f}", "-"),
            ("Omega_F = omega_F/omega_h", f"{f.Omega_F:.5f}", "-"),
            ("branch (mode)", f"{f.mode + 1}", ""),
        ]))
    if len(res.crossings) > 1 or (f is None and res.crossings):
        typer.echo("  all g = 0 crossings:")
        for c in res.crossings:
            typer.echo(f"    mode {c.mode + 1}: V = {c.speed:.3f} m/s, omega = "
                       f"{c.frequency:.3f} rad/s, k = {c.reduced_frequency:.4f}"
                       f" ({'onset' if c.onset else 'recovery'})")


@app.command()
def divergence(config: ConfigArg, json_out: JsonOpt = False, set_: SetOpt = None,
               debug: DebugOpt = False):
    """Divergence speed (static determinant)."""
    _divergence(config, json_out, set_, debug=debug)


@command
def _divergence(config, json_out, set_):
    wing = _load(config, set_)
    res = run_divergence(wing)
    if json_out:
        emit_json(res.to_dict())
        return
    typer.echo(f"Divergence of {wing.name} (sweep {math.degrees(wing.sweep):g} deg, "
               f"rho = {wing.density:g} kg/m^3)")
    if res.speed is None:
        typer.echo(f"  no divergence: {res.message}")
        return
    typer.echo(_table([
        ("divergence speed V_D", f"{res.speed:.4f}", "m/s (free stream)"),
        ("dynamic pressure q_D", f"{res.dynamic_pressure:.6g}", "Pa (free stream)"),
        ("normal dynamic pressure q_n", f"{res.normal_dynamic_pressure:.6g}", "Pa"),
        ("Qn = q_n c l^3 / C_kk", f"{res.Qn:.6g}", "-"),
        ("lambda_div = Qn^1/2 / cos(sweep)", f"{res.lambda_div:.6g}", "-"),
    ]))


@app.command()
def modes(config: ConfigArg, json_out: JsonOpt = False, set_: SetOpt = None,
          debug: DebugOpt = False):
    """Natural frequencies in vacuo."""
    _modes(config, json_out, set_, debug=debug)


@command
def _modes(config, json_out, set_):
    wing = _load(config, set_)
    res = natural_frequencies(wing)
    if json_out:
        emit_json({"frequencies": list(res.frequencies), "omega_h": res.omega_h,
                   "frequencies_hz": list(res.frequencies_hz), "n_det": res.n_det})
        return
    typer.echo(f"Natural frequencies of {wing.name} (omega_h = {res.omega_h:.4f} rad/s)")
    rows = [(f"mode {i + 1}", f"{w:.4f}", f"rad/s  {w / (2 * np.pi):9.4f} Hz  "
             f"{w / res.omega_h:8.4f} omega_h") for i, w in enumerate(res.frequencies)]
    typer.echo(_table(rows))


@app.command()
def check(config: ConfigArg, json_out: JsonOpt = False, set_: SetOpt = None,
          debug: DebugOpt = False):
    """Validate the config and print the derived section properties."""
    _check(config, json_out, set_, debug=debug)


@command
def _check(config, json_out, set_):
    wing = _load(config, set_)
    d = cfg.describe_section(wing)
    if json_out:
        emit_json(d)
        return
    typer.echo(f"{wing.name}: valid. Derived section properties (SI):")
    typer.echo(_table([
        ("omega_h", f"{d['omega_h']:.6g}", "rad/s"),
        ("aspect ratio AR", f"{d['aspect_ratio']:.6g}", "-"),
        ("warping", d["warping"], ""),
        ("GJ_eff", f"{d['GJ_eff']:.6g}", "N m^2"),
        ("E1 = C_kk/(l^2 C_gg)", f"{d['E1']:.6g}", "-"),
        ("E2 = C_tt/C_gwgw", f"{d['E2']:.6g}", "-"),
        ("shear-centre offset e", f"{d['shear_offset_e']:.6g}", "m"),
        ("mass m", f"{d['mass']:.6g}", "kg/m"),
        ("static moment S_alpha", f"{d['static_moment']:.6g}", "kg"),
        ("pitch inertia I_alpha", f"{d['pitch_inertia']:.6g}", "kg m"),
    ]))
    typer.echo("  C over [kappa, tau, kappa_w, gamma, gamma_w] "
               "(N m^2 | N m^2 | N m^4 | N | N m^2):")
    for row in d["C"]:
        typer.echo("    " + " ".join(f"{v:12.5g}" for v in row))
    for key, unit in (("A", "N/m"), ("B", "N"), ("D", "N m")):
        if key in d:
            typer.echo(f"  {key} [{unit}] (1 = chordwise, 2 = spanwise, 6 = shear):")
            for row in d[key]:
                typer.echo("    " + " ".join(f"{v:12.5g}" for v in row))


def main() -> None:
    """Console entry point."""
    try:
        app()
    except KeyboardInterrupt:
        sys.stderr.write("Interrupted.\n")
        sys.exit(130)
