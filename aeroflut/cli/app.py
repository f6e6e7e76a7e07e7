"""The `aeroflut` command line's core: the typer application, the options every command
shares and the helpers of its commands (aeroflut.cli.analyses, aeroflut.cli.studies:
load the config, make one API call, render with `aeroflut.report`).

Exit codes: 0 a computed result ("none found" included); 2 bad input or usage (one line on
stderr); 1 a numerical failure or a result that could not be written; 3 an `optimize`
result that is infeasible (printed and written all the same); 130 on Ctrl-C, 143 on
SIGTERM (`aeroflut.cli.errors`). ``--debug`` shows tracebacks.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from ..errors import ConfigError
from ..io import outputs
from .errors import FlagCommand, OneLineGroup, command

# Everything heavier (NumPy, the config, the solvers: numba, SciPy; pandas, matplotlib)
# is imported inside the command that needs it, so that `aeroflut --version` and
# `aeroflut check` start fast (`make bench` times them).

app = typer.Typer(cls=OneLineGroup, no_args_is_help=True,
                  help="Exact flutter and divergence of swept anisotropic wings (SI units).")


def _print_version(value: bool) -> None:
    if value:
        from ..version import __version__

        typer.echo(f"aeroflut {__version__}")
        raise typer.Exit()


def register(fn):
    """Register ``fn`` as a command of `app`, its errors mapped to one stderr line and an
    exit code (`errors.command`); typer reads ``fn``'s own signature through
    `functools.wraps`, so each command is one function."""
    return app.command(cls=FlagCommand)(command(fn))


@app.callback()
def _options(version: Annotated[bool, typer.Option(
        "--version", callback=_print_version, is_eager=True,
        help="Print the version and exit.")] = False) -> None:
    """Exact flutter and divergence of swept anisotropic wings (SI units)."""

# shared options, defined once
#: how a figure option's help says which files it writes
FIGURE_FORMATS = "(PNG, PDF, SVG, ... by the file extension)."
ConfigArg = Annotated[Path, typer.Argument(help="Wing configuration (YAML, SI units).")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print a JSON document on stdout.")]
SetOpt = Annotated[list[str] | None, typer.Option(
    "--set", metavar="KEY=VALUE",
    help="Override a config value: KEY=VALUE (dotted key), repeatable.")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show tracebacks.")]
OverwriteOpt = Annotated[bool, typer.Option(
    "--overwrite", help="Replace an existing data file (refused otherwise; plots are always "
                        "overwritten).")]
SensitivityOpt = Annotated[list[str] | None, typer.Option(
    "--sensitivity", metavar="KEY", help="Derivative of the speed with respect to a numeric "
    "config key (dotted, a shortcut or a tie like structure.laminate.plies.{0,5}.angle), "
    "repeatable.")]


def emit_json(doc: dict) -> None:
    """Print ``doc`` as JSON, with the unit of every number under ``"units"``
    (`quantities.units_for`) unless it has them already."""
    from ..io.documents import jsonable
    from ..io.quantities import with_units

    typer.echo(json.dumps(jsonable(doc if "units" in doc else with_units(doc)), indent=2))


def warn_unverified(res) -> None:
    """One stderr line when a result is not certified: it is never printed as certain."""
    if not res.verified:
        typer.echo(f"Warning: not verified: {res.reason or res.message}", err=True)


def all_verified(table) -> bool:
    """Every computed row of a sweep table is certified (its ``verified`` column)."""
    done = table[table["status"] != "error"]
    return bool(done["verified"].astype(bool).all())


def write(path: Path, what: str, write) -> None:
    """Write one output file; an OSError (a full disk) is one OutputError line."""
    with outputs.write_guard(path, what):
        write()


def source(command: str, config: Path, overrides: list[str] | None, **options) -> dict:
    """What made a table, for its sidecar: the command, the config file as given, its
    ``--set`` overrides and the command's options (those given)."""
    return {"command": command, "config": str(config), "overrides": list(overrides or []),
            "options": {k: v for k, v in options.items() if v is not None}}


def load(config: Path, overrides: list[str] | None):
    """The problem of a config file with the ``--set`` overrides; where the console entry
    point left the kernels' choice to the wing (``AEROFLUT_KERNELS=auto``), the NumPy/SciPy
    twins for a uniform wing under a strip theory, numba's kernels for a chain or a
    lifting surface (`numerics.backend`)."""
    from ..io.config import load_config
    from ..numerics import backend

    problem = load_config(config, overrides or [])
    backend.resolve_auto(problem.wing.uniform and problem.theory.local)
    return problem


def limits(text: str | None, option: str) -> tuple[float, float] | None:
    """``LOW:HIGH`` -> (low, high), finite with low < high; None for None."""
    if text is None:
        return None
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise ConfigError(option, text, "must be LOW:HIGH, e.g. -0.5:0.5") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ConfigError(option, text, "must be LOW:HIGH with finite LOW < HIGH")
    return lo, hi


def method_for(method: str | None, problem, modal: str, what: str) -> str:
    """The ``--method`` of a command: ``exact`` for a theory local along the span, else
    ``modal`` (the default), refused when exact is asked of a non-local theory."""
    from ..aero.theory import require_local

    if method is None:
        return "exact" if problem.theory.local else modal
    if method == "exact":
        require_local(problem.theory, f"{what} --method exact")
    return method


# the options of sweeps and studies
JobsOpt = Annotated[int | None, typer.Option(
    "--jobs", help="Worker processes (default: auto, in this process unless a pool of "
                   "the free cores pays for its start-up; never more than the cores or the "
                   "points; 1 = in-process).")]
ResumeOpt = Annotated[bool, typer.Option("--resume", help="Compute only missing points.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress bar.")]


ExecutorOpt = Annotated[str, typer.Option(
    help="process (local pool, default) or dask (an existing Dask cluster).")]
SchedulerOpt = Annotated[str | None, typer.Option(
    help="Dask scheduler address for --executor dask, e.g. tcp://10.0.0.5:8786.")]


