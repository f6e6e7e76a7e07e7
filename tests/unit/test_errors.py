"""One exception family: every exception class the package defines derives from
`AeroflutError` (those a caller catches as ValueError also from ValueError). The one
exception is `cli_errors.Terminated`, SIGTERM as a KeyboardInterrupt: not an Exception,
so that ``except Exception`` never swallows it."""

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest

import aeroflut
from aeroflut import errors
from aeroflut.studies import sweep

ROOT = Path(aeroflut.__file__).parent


def _exception_classes(tree: ast.Module, module: str) -> list[type]:
    """The classes defined at the top of ``module`` (parsed as ``tree``) that are
    exceptions."""
    mod = importlib.import_module(module)
    found = []
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            cls = getattr(mod, node.name)
            if isinstance(cls, type) and issubclass(cls, BaseException):
                found.append(cls)
    return found


def package_exceptions() -> list[type]:
    names = ["aeroflut"] + [m.name for m in pkgutil.walk_packages([str(ROOT)], "aeroflut.")
                            if m.name != "aeroflut.__main__"]  # importing it runs the CLI
    out = []
    for name in names:
        path = ROOT.joinpath(*name.split(".")[1:])
        path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
        out += _exception_classes(ast.parse(path.read_text()), name)
    return out


def outside_the_family(classes) -> list[str]:
    """The exceptions (Exception subclasses) of ``classes`` that are not AeroflutErrors."""
    return [c.__qualname__ for c in classes
            if issubclass(c, Exception) and not issubclass(c, errors.AeroflutError)]


def test_every_exception_of_the_package_is_an_aeroflut_error():
    found = package_exceptions()
    names = {c.__name__ for c in found}
    assert {"ConfigError", "YamlLimitError", "Unverified", "_OtherSide", "_Failed",
            "ModelError", "BracketError", "PlotError"} <= names
    assert outside_the_family(found) == []
    signals = [c for c in found if not issubclass(c, Exception)]
    assert [c.__name__ for c in signals] == ["Terminated"]
    assert issubclass(signals[0], KeyboardInterrupt)


def test_the_check_fails_on_a_stray_exception():
    class Stray(ValueError):
        pass

    assert [n.split(".")[-1] for n in outside_the_family([errors.ConfigError, Stray])] \
        == ["Stray"]


@pytest.mark.parametrize("name", ["ConfigError", "YamlLimitError", "ModelError",
                                  "BracketError", "PlotError"])
def test_what_callers_catch_as_value_error_still_is_one(name):
    assert issubclass(getattr(errors, name), ValueError)


def test_the_raisers_raise_the_family():
    from aeroflut.aero.lattice import Planform

    with pytest.raises(errors.ModelError):
        Planform.uniform(1.0, 0.1, 0.0, 2.0)  # sweep beyond pi/2
    from aeroflut.numerics.roots import bracketed_real_root

    with pytest.raises(errors.BracketError):  # log f = 0: f = 1 at both ends
        bracketed_real_root(lambda x: 0j, 0.0, 1.0)


def test_a_point_failure_is_not_an_exception():
    assert not issubclass(sweep.PointFailure, BaseException)


def test_a_dead_worker_process_is_one_line_that_says_how_to_resume(capsys):
    from concurrent.futures.process import BrokenProcessPool

    import typer

    from aeroflut.cli.errors import EXIT_FAILURE, command

    @command
    def sweep(resume: bool = False):
        raise BrokenProcessPool("killed by a signal")

    @command
    def other():
        raise RuntimeError("not ours")

    with pytest.raises(typer.Exit) as exit:
        sweep()
    assert exit.value.exit_code == EXIT_FAILURE
    err = capsys.readouterr().err
    assert err.startswith("Error: a worker process died (killed by a signal)")
    assert "--resume" in err and len(err.splitlines()) == 1
    with pytest.raises(RuntimeError, match="not ours"):  # anything else is not mapped
        other()
