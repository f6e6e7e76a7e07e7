"""The command line (`aeroflut`): a thin layer of typer commands over the API.

`app` holds the commands: those of one analysis (`analyses`) and those of many
(`studies`), registered on import; `errors` maps every failure to one stderr line and an
exit code."""

import copy
import os
import sys

import typer
from typer.main import get_command_name

from ..errors import ConfigError
from ..numerics import backend
from . import analyses, studies  # noqa: F401  (their commands register on `app`)
from .app import app
from .errors import EXIT_INPUT

#: the commands that compute one answer of one wing: numba's start-up would be most of
#: their time on a uniform wing, so they choose their kernels from the wing they read
#: (`app.load`; compare is not one: its corrected strips make a chain of any wing)
ONE_ANSWER = frozenset({"flutter", "divergence", "modes", "check", "point", "static"})


def main() -> None:
    """Console entry point: a one-answer command (`ONE_ANSWER`) takes
    ``AEROFLUT_KERNELS=auto`` unless the variable is set (`numerics.backend`), then the
    command runs."""
    command = next((a for a in sys.argv[1:] if not a.startswith("-")), None)
    if command in ONE_ANSWER:
        os.environ.setdefault(backend.KERNELS, backend.AUTO)
    try:
        backend.requested()
    except ConfigError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        sys.exit(EXIT_INPUT)
    _app_for(command)()


def _app_for(command: str | None) -> typer.Typer:
    """`app` with only ``command`` registered, when it is one of its commands (typer turns
    the signature of every registered command into Click's at each start: ~40 ms for all
    of them), else `app` itself (help, the version, a misspelt command)."""
    infos = [info for info in app.registered_commands
             if (info.name or get_command_name(info.callback.__name__)) == command]
    if not infos:
        return app
    one = copy.copy(app)
    one.registered_commands = infos
    return one


__all__ = ["app", "main"]
