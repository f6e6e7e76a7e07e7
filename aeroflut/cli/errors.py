"""How the `aeroflut` command reports failure: one stderr line and an exit code.

Exit codes: 0 a computed result; 2 bad input or usage (`ConfigError`, Click's usage
errors); 1 a numerical failure, a result that could not be written (`OutputError`) or
worker processes that died; 3 a computed result that does not meet its constraints
(`optimize`: no design meets every constraint; the least-violating one is printed and
its files written, `exit_for_result`); 130 Ctrl-C (SIGINT) and 143 SIGTERM, handled
alike: the finished rows of a sweep are kept and the command to resume it is printed.
``--debug`` shows tracebacks instead.
"""

from __future__ import annotations

import inspect
import re
import shlex
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import wraps

import typer
from typer.core import TyperCommand, TyperGroup

from ..errors import AeroflutError, ConfigError, OutputError, one_line

#: exit codes of the module docstring
EXIT_INPUT, EXIT_FAILURE, EXIT_SIGINT, EXIT_SIGTERM = 2, 1, 130, 128 + signal.SIGTERM
EXIT_INFEASIBLE = 3
PROG = "aeroflut"


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be, so that every cleanup path of an interrupt
    (the rows of a sweep flushed, its workers stopped) runs for it too."""


def echo_error(message: str) -> None:
    typer.echo(f"Error: {one_line(message)}", err=True)


def exit_for_result(feasible: bool, message: str) -> None:
    """End a command whose result is printed and written: nothing where it is
    ``feasible``, else ``message`` on one stderr line and exit EXIT_INFEASIBLE (a
    computed result, not an error: not an ``Error:`` line)."""
    if not feasible:
        typer.echo(one_line(message), err=True)
        raise typer.Exit(EXIT_INFEASIBLE)


#: the raw arguments of the running command (its resume command), set by `OneLineGroup`
_ARGV: ContextVar[list[str] | None] = ContextVar("aeroflut_argv", default=None)


def _no_value_hint(params: list) -> list:
    """Click's parameters with no value hint on a flag: typer >= 0.2x shows a type
    (``--json <bool>``) as if the flag took a value; an empty metavar shows none."""
    for p in params:
        if getattr(p, "is_flag", False) and getattr(p, "metavar", None) is None:
            p.metavar = ""
    return params


class FlagCommand(TyperCommand):
    """A command whose help shows no value after a flag (`_no_value_hint`)."""

    def get_params(self, ctx):
        return _no_value_hint(super().get_params(ctx))


class OneLineGroup(TyperGroup):
    """The command group: Click's usage errors (unknown command or option, a bad or missing
    value) as one ``Error:`` line with exit 2 instead of a framed box; the raw arguments
    kept for `resume_command`; no value hint after a flag (`_no_value_hint`)."""

    def get_params(self, ctx):
        return _no_value_hint(super().get_params(ctx))

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        args = list(sys.argv[1:] if args is None else args)
        token = _ARGV.set(args)
        try:
            if not standalone_mode:
                return super().main(args, prog_name, complete_var, standalone_mode, **extra)
            sys.exit(_exit_code(lambda: super(OneLineGroup, self).main(
                args, prog_name, complete_var, standalone_mode=False, **extra)))
        finally:
            _ARGV.reset(token)


def _exit_code(run: Callable[[], object]) -> int:
    """Run Click non-standalone and report its exceptions on one line; the exit code.

    Click's exceptions are recognised by their interface (``format_message``, an integer
    ``exit_code``): typer >= 0.2x vendors its own Click, older ones use the click package.
    """
    try:
        rv = run()
    except typer.Abort:
        typer.echo("Interrupted.", err=True)
        return EXIT_SIGINT
    except Exception as exc:
        code = getattr(exc, "exit_code", None)
        if not hasattr(exc, "format_message") or not isinstance(code, int):
            raise
        if type(exc).__name__ == "NoArgsIsHelpError":  # the help, as Click shows it
            exc.show()
            return code
        ctx = getattr(exc, "ctx", None)
        hint = f" (see {ctx.command_path} --help)" if ctx is not None and code == 2 else ""
        echo_error((_not_a_number(exc) or _expanded_braces(_ARGV.get() or [])
                    or exc.format_message()) + hint)
        return code
    # non-standalone Click returns the code of an Exit, else the command's return value
    # (None for every aeroflut command)
    return rv if isinstance(rv, int) else 0


#: the unit an option's help gives its number in ("..., in deg.", "V in m/s.", "(m/s EAS)")
_HELP_UNIT = re.compile(r"(?:\bin|\()\s*(deg|m/s|rad/s|Pa|kg/m\^3|m)\b")
#: the number a value such as "2deg" or "120m/s" starts with
_LEADING_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _not_a_number(exc) -> str | None:
    """The message for a numeric option given a word, e.g. ``--alpha 2deg``: the option,
    the value as typed, and the unit the number is in (from its help), or None."""
    param = getattr(exc, "param", None)
    if param is None or not _numeric(param):
        return None
    args, opts = _ARGV.get() or [], set(getattr(param, "opts", ()))
    given = None  # the last occurrence wins, as for Click
    for i, a in enumerate(args):
        name, eq, value = a.partition("=")
        if a in opts and i + 1 < len(args):
            given = args[i + 1]
        elif eq and name in opts:
            given = value
    if given is None:
        return None
    option = max(opts, key=len)
    unit = _HELP_UNIT.search(getattr(param, "help", None) or "")
    what = f"a plain number in {unit.group(1)}, without the unit" if unit else "a number"
    number = _LEADING_NUMBER.match(given)
    example = f" (e.g. {option} {number.group(0)})" if number and unit else ""
    return f"{option} {given!r}: must be {what}{example}"


def _expanded_braces(args: list[str]) -> str | None:
    """The message for a brace group the shell expanded: ``--sensitivity a.{0,1}.b``
    unquoted reaches the command as ``--sensitivity a.0.b a.1.b``, the second word an
    extra argument. Recognised as an option's value followed by words of as many dotted
    parts, all differing from it in the same one part; None otherwise."""
    for i, opt in enumerate(args[:-2]):
        if not opt.startswith("--"):
            continue
        first = args[i + 1].split(".")
        words = [first]
        for a in args[i + 2:]:
            parts = a.split(".")
            if a.startswith("-") or len(parts) != len(first):
                break
            words.append(parts)
        differ = {j for w in words[1:] for j, (x, y) in enumerate(zip(first, w, strict=True))
                  if x != y}
        if len(words) < 2 or len(differ) != 1:
            continue
        j = differ.pop()
        group = "{" + ",".join(dict.fromkeys(w[j] for w in words)) + "}"
        key = ".".join([*first[:j], group, *first[j + 1:]])
        return (f"{opt} {' '.join(args[i + 1:i + 1 + len(words)])}: the shell expanded a "
                f"brace group; quote the key: {opt} '{key}'")
    return None


def _numeric(param) -> bool:
    """Whether a Click/Typer option takes a number: Click's ``type.name`` (typer < 0.2x)
    or the annotation of typer's type descriptor."""
    name = getattr(getattr(param, "type", None), "name", None)
    if name is not None:
        return name in ("float", "integer")
    annotation = getattr(getattr(param, "type_descriptor", None), "annotation", None)
    return annotation in (float, int)


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block SIGTERM raises `Terminated` in the main thread (elsewhere, where no
    handler can be installed, nothing changes); the previous handler is restored after."""
    try:
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _raise_terminated(signum, frame):
    raise Terminated()


def resume_command(resume_option: str = "--resume") -> str:
    """The command line that resumes the running one: its arguments, ``--overwrite``
    dropped and ``--resume`` added ("" outside `OneLineGroup`)."""
    argv = _ARGV.get()
    if argv is None:
        return ""
    argv = [a for a in argv if a != "--overwrite"]
    if resume_option not in argv:
        argv.append(resume_option)
    return shlex.join([PROG, *argv])


def _how_to_resume(resumable: bool, kept: str = "; the finished points are kept") -> str:
    """The end of a failure's line: that the rows are kept (unless ``kept`` is "", the
    message said so) and the command that resumes."""
    if not resumable:
        return ""
    cmd = resume_command()
    return f"{kept}, resume with: {cmd}" if cmd else f"{kept}: resume with --resume"


def command(fn: Callable) -> Callable:
    """Run a command body, mapping aeroflut's errors to one stderr line and an exit code
    (module docstring). A body with a ``resume`` parameter is a sweep: an interrupt or a
    failure says how to resume it."""
    resumable = "resume" in inspect.signature(fn).parameters

    @wraps(fn)
    def wrapper(*args, debug: bool = False, **kwargs):
        try:
            with sigterm_as_interrupt():
                return fn(*args, **kwargs)
        except typer.Exit:
            raise
        except ConfigError as exc:
            if debug:
                raise
            echo_error(str(exc))
            raise typer.Exit(EXIT_INPUT) from None
        except OutputError as exc:
            if debug:
                raise
            echo_error(str(exc) + _how_to_resume(resumable, kept=""))  # it says what is kept
            raise typer.Exit(EXIT_FAILURE) from None
        except AeroflutError as exc:
            if debug:
                raise
            echo_error(str(exc))
            raise typer.Exit(EXIT_FAILURE) from None
        except KeyboardInterrupt as exc:
            term = isinstance(exc, Terminated)
            typer.echo(f"Interrupted ({'SIGTERM' if term else 'Ctrl-C'})"
                       f"{_how_to_resume(resumable)}", err=True)
            raise typer.Exit(EXIT_SIGTERM if term else EXIT_SIGINT) from None
        except Exception as exc:
            if debug or not _pool_broken(exc):
                raise
            echo_error(f"a worker process died ({exc or 'killed'})" + _how_to_resume(resumable))
            raise typer.Exit(EXIT_FAILURE) from None

    return wrapper


def _pool_broken(exc: Exception) -> bool:
    """A worker process of a pool died (``BrokenProcessPool``): its module is looked up,
    not imported, since only a pool imports it (and multiprocessing with it), so that a
    command without one starts faster."""
    module = sys.modules.get("concurrent.futures.process")
    return module is not None and isinstance(exc, module.BrokenProcessPool)
