"""The command line (`aeroflut`): a thin layer of typer commands over the API.

`app` holds the commands: those of one analysis (`analyses`) and those of many
(`studies`), registered on import; `errors` maps every failure to one stderr line and an
exit code."""

import os
import sys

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
    app()


__all__ = ["app", "main"]
