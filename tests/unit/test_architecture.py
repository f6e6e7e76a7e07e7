"""The package's layering, checked on its imports (a small AST reading, no import-linter):

* numerics knows no physics: it imports nothing of aeroflut but errors and itself;
* the model imports only errors, caches, numerics (the layer below it: mathematics, no
  physics, e.g. the stiff-pair test of an operator) and itself: it knows no theory;
* an aerodynamic theory (aero) imports only the model, errors, caches and itself: it
  knows no solver;
* io (the problem, the config reader, the quantities and the file writers) imports no
  solver, study, report or command line;
* solvers never import studies, the report or the command line; studies never import the
  report or the command line;
* the report and the command line compute nothing: no numerics (but the choice of the
  kernels a process runs, `numerics.backend`), no operator or aerodynamics; the figures
  import only result types (and constants, and the labels of `aeroflut.io.quantities`)
  and never pyplot or ``matplotlib.use``;
* no module imports another module's private names;
* no two modules import each other, directly or through a chain (every import counts:
  top-level, inside functions, under ``TYPE_CHECKING``);
* no module is over MAX_MODULE_LINES lines and no function over MAX_FUNCTION_LINES.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "aeroflut"
MODULES = sorted(PACKAGE.rglob("*.py"))


def _name(path: Path, root: Path = PACKAGE) -> str:
    """The dotted name of the module at ``path`` of the package directory ``root``."""
    parts = path.relative_to(root.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, root: Path = PACKAGE) -> list[tuple[str, list[str]]]:
    """(absolute module, imported names) of every import of ``path`` (relative ones
    resolved; ``import x`` gives x with no names), wherever it stands in the module."""
    me = _name(path, root)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            out.append((module, [a.name for a in node.names]))
    return out


def _aeroflut_imports(path: Path) -> set[str]:
    return {m for m, _ in _imports(path) if m == "aeroflut" or m.startswith("aeroflut.")}


def _in(module: str, *packages: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def _layer(prefix: str) -> list[Path]:
    return [p for p in MODULES if _in(_name(p), prefix)]


def test_every_module_is_read():
    assert len(MODULES) > 30 and {_name(p) for p in MODULES} >= {
        "aeroflut.numerics.determinant", "aeroflut.solvers.flutter.tracking",
        "aeroflut.studies.study", "aeroflut.report.plots", "aeroflut.cli.app",
        "aeroflut.io.config", "aeroflut.caches"}


@pytest.mark.parametrize("path", _layer("aeroflut.numerics"), ids=_name)
def test_numerics_knows_no_physics(path):
    bad = {m for m in _aeroflut_imports(path)
           if not _in(m, "aeroflut.numerics", "aeroflut.errors")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.model"), ids=_name)
def test_the_model_stands_on_its_own(path):
    bad = {m for m in _aeroflut_imports(path)
           if not _in(m, "aeroflut.model", "aeroflut.errors", "aeroflut.caches",
                      "aeroflut.numerics")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.aero"), ids=_name)
def test_a_theory_knows_no_solver(path):
    bad = {m for m in _aeroflut_imports(path)
           if not _in(m, "aeroflut.aero", "aeroflut.model", "aeroflut.errors",
                      "aeroflut.caches")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.io"), ids=_name)
def test_io_knows_no_solver(path):
    bad = {m for m in _aeroflut_imports(path)
           if _in(m, "aeroflut.solvers", "aeroflut.studies", "aeroflut.report", "aeroflut.cli")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.solvers"), ids=_name)
def test_solvers_never_import_studies(path):
    bad = {m for m in _aeroflut_imports(path)
           if _in(m, "aeroflut.studies", "aeroflut.report", "aeroflut.cli")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.studies"), ids=_name)
def test_studies_never_import_the_report(path):
    bad = {m for m in _aeroflut_imports(path) if _in(m, "aeroflut.report", "aeroflut.cli")}
    assert not bad, bad


@pytest.mark.parametrize("path", _layer("aeroflut.report") + _layer("aeroflut.cli"), ids=_name)
def test_report_and_cli_compute_nothing(path):
    bad = {(m, n) for m, names in _imports(path) for n in names or [""]
           if _in(m, "aeroflut.numerics", "aeroflut.model.operator")
           # which kernels a process runs may be chosen (the console entry point)
           and (m, n) != ("aeroflut.numerics", "backend")
           or _in(m, "aeroflut.model.aero") and not n.isupper()}  # its constants may be read
    assert not bad, bad
    assert not any(m.startswith("scipy") for m, _ in _imports(path))


@pytest.mark.parametrize("path", _layer("aeroflut.report.plots"), ids=_name)
def test_plots_import_only_result_types_and_never_pyplot(path):
    for module, names in _imports(path):
        assert not module.startswith("matplotlib.pyplot") and "pyplot" not in names
        if module.startswith("aeroflut") and not _in(module, "aeroflut.io.quantities",
                                                            "aeroflut.errors",
                                                            "aeroflut.report.plots"):
            assert all(n.endswith("Result") or n.isupper() for n in names), (module, names)
    for path in MODULES:
        source = path.read_text()
        assert "matplotlib.use(" not in source and "import matplotlib.pyplot" not in source, path


@pytest.mark.parametrize("path", MODULES, ids=_name)
def test_no_module_imports_private_names_of_another(path):
    me = _name(path)
    bad = [(m, n) for m, names in _imports(path) for n in names
           if n.startswith("_") and m != me and not n.startswith("__")]
    assert not bad, bad


@pytest.mark.parametrize("path", [p for p in MODULES if not _in(_name(p), "aeroflut.model")
                                  # to choose the kernels, not to solve (`numerics.backend`)
                                  and _name(p) != "aeroflut.cli.app"], ids=_name)
def test_no_solver_asks_what_kind_of_wing_it_has(path):
    """One operator entry point (`model.span.operator_factory`) decides uniform cantilever
    or chain: ``Wing.uniform`` is read in the model only (and by the command line, which
    chooses the kernels by it)."""
    tree = ast.parse(path.read_text())
    called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    uses = [n for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and n.attr == "uniform" and id(n) not in called]  # Planform.uniform(...) builds
    assert not uses, [n.lineno for n in uses]


@pytest.mark.parametrize("path", _layer("aeroflut.aero"), ids=_name)
def test_a_theory_reads_no_structure(path):
    """A theory is given strips (semichord, pitch axis), the sweep, the density and
    modes: it reads no stiffness, inertia or damping of a wing."""
    structural = {"stiffness", "mass", "cg_offset", "pitch_inertia", "static_moment",
                  "structural_damping", "segments", "stores", "root"}
    uses = [n.attr for n in ast.walk(ast.parse(path.read_text()))
            if isinstance(n, ast.Attribute) and n.attr in structural]
    assert not uses, uses


# ------------------------------------------------------------------------ import cycles


def _graph(root: Path) -> dict[str, set[str]]:
    """The import graph of the package directory ``root``: each module's name to the
    names of the package's modules it imports, by every import statement wherever it
    stands (top level, in a function, under ``TYPE_CHECKING``), relative ones resolved.
    ``from X import a`` is an edge to the module ``X.a`` where that is a module, else to
    ``X`` (``import X``: to ``X``); the packages Python initialises on the way (``X``'s
    parents) are not edges."""
    paths = sorted(root.rglob("*.py"))
    modules = {_name(p, root) for p in paths}
    graph: dict[str, set[str]] = {}
    for path in paths:
        me = _name(path, root)
        targets: set[str] = set()
        for module, names in _imports(path, root):
            subs = {f"{module}.{n}" for n in names} & modules
            plain = len(subs) < len(names) or not names  # a name that is no module
            targets |= subs | ({module} & modules if plain else set())
        graph[me] = targets - {me}
    return graph


def _find_cycle(graph: Mapping[str, Iterable[str]]) -> list[str] | None:
    """A cycle of ``graph`` as the path [a, b, ..., a], or None where there is none: a
    depth-first search (iterative, nodes and edges in sorted order) whose first edge back
    into the current path closes the cycle."""
    on_path: dict[str, bool] = {}  # True while on the current path, False when done
    for start in sorted(graph):
        if start in on_path:
            continue
        path, todo = [start], [iter(sorted(graph[start]))]
        on_path[start] = True
        while todo:
            for node in todo[-1]:
                if on_path.get(node):
                    return path[path.index(node):] + [node]
                if node not in on_path:
                    on_path[node] = True
                    path.append(node)
                    todo.append(iter(sorted(graph.get(node, ()))))
                    break
            else:
                on_path[path.pop()] = False
                todo.pop()
    return None


@pytest.mark.parametrize(("graph", "cycle"), [
    ({"a": {"b"}, "b": {"c"}, "c": {"a"}}, ["a", "b", "c", "a"]),
    ({"a": {"b"}, "b": {"a", "c"}, "c": set()}, ["a", "b", "a"]),
    ({"a": {"a"}}, ["a", "a"]),
    ({"a": {"b", "c"}, "b": {"d"}, "c": {"d"}, "d": set()}, None),  # a diamond: no cycle
    ({"x": {"a"}, "a": {"b", "y"}, "b": {"c"}, "c": {"b"}}, ["b", "c", "b"]),  # below the start
    ({"a": {"numpy"}}, None),  # an edge out of the graph
])
def test_the_cycle_finder_finds_a_cycle_where_there_is_one(graph, cycle):
    assert _find_cycle(graph) == cycle


def _write(root: Path, files: Mapping[str, str]) -> None:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_the_import_graph_counts_every_kind_of_import(tmp_path):
    """A chain through a relative import, an import inside a function, one under
    ``TYPE_CHECKING`` and an absolute one, each resolved to the module it names, is a
    cycle; a package's own names are an edge to it, outside packages none."""
    pkg = tmp_path / "pkg"
    _write(pkg, {
        "__init__.py": "helper = 1\n",
        "a.py": "import numpy\nfrom .b import thing\n",
        "b.py": "def f():\n    from pkg import c\n    return c\n",
        "c.py": "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n"
                "    from .sub.d import D\n",
        "sub/__init__.py": "",
        "sub/d.py": "import pkg.a\nfrom .. import e, helper\nfrom ..e import VALUE\n",
        "e.py": "VALUE = 1\n",
    })
    graph = _graph(pkg)
    assert graph == {"pkg": set(), "pkg.a": {"pkg.b"}, "pkg.b": {"pkg.c"},
                     "pkg.c": {"pkg.sub.d"}, "pkg.sub": set(),
                     "pkg.sub.d": {"pkg", "pkg.a", "pkg.e"}, "pkg.e": set()}
    assert _find_cycle(graph) == ["pkg.a", "pkg.b", "pkg.c", "pkg.sub.d", "pkg.a"]
    (pkg / "b.py").write_text("def f():\n    return 1\n")  # the chain broken
    assert _find_cycle(_graph(pkg)) is None


def test_no_two_modules_import_each_other():
    """Not directly and not through a chain: a cycle means the two modules are one
    concept split in two, or a shared piece that belongs in a module of its own."""
    graph = _graph(PACKAGE)
    assert {"aeroflut.numerics.kernels", "aeroflut.numerics.stiff"} <= set(graph)
    assert "aeroflut.numerics.stiff" in graph["aeroflut.numerics.determinant"]
    cycle = _find_cycle(graph)
    assert cycle is None, " -> ".join(cycle)


# ------------------------------------------------------------------------------- sizes

#: the largest a module may be [lines] and a function [lines, ``def`` to its last line]
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 100


def _functions(tree: ast.AST, prefix: str = "") -> Iterator[tuple[str, int]]:
    """(qualified name, lines) of every function and method of ``tree``, nested ones too."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            name = prefix + node.name
            if not isinstance(node, ast.ClassDef):
                yield name, node.end_lineno - node.lineno + 1
            yield from _functions(node, name + ".")
        else:
            yield from _functions(node, prefix)


def _oversize(paths: Iterable[Path], root: Path = PACKAGE) -> dict[str, int]:
    """The modules over MAX_MODULE_LINES and the functions (``module:qualname``) over
    MAX_FUNCTION_LINES among ``paths``, with their lengths [lines]."""
    out = {}
    for path in paths:
        text, module = path.read_text(), _name(path, root)
        if len(text.splitlines()) > MAX_MODULE_LINES:
            out[module] = len(text.splitlines())
        out |= {f"{module}:{name}": n for name, n in _functions(ast.parse(text))
                if n > MAX_FUNCTION_LINES}
    return out


def _statements(n: int, indent: int) -> str:
    return "".join(f"{' ' * indent}x{i} = {i}\n" for i in range(n))


def test_the_size_check_finds_long_modules_and_functions(tmp_path):
    """A module one line over, a function at the limit (not over), a method and the
    function nested in it over: found by name (``module:qualname``) and length."""
    _write(tmp_path / "pkg", {
        "__init__.py": "",
        "long.py": _statements(MAX_MODULE_LINES + 1, 0),
        "short.py": _statements(MAX_MODULE_LINES, 0),
        "funcs.py": ("def at_limit():\n" + _statements(MAX_FUNCTION_LINES - 1, 4)
                     + "class C:\n    def method(self):\n        def inner():\n"
                     + _statements(MAX_FUNCTION_LINES, 12) + "        return inner\n"),
    })
    assert _oversize(sorted((tmp_path / "pkg").rglob("*.py")), tmp_path / "pkg") == {
        "pkg.long": MAX_MODULE_LINES + 1,
        "pkg.funcs:C.method": MAX_FUNCTION_LINES + 3,
        "pkg.funcs:C.method.inner": MAX_FUNCTION_LINES + 1}


def test_no_module_or_function_is_too_long():
    """Modules of at most MAX_MODULE_LINES and functions of at most MAX_FUNCTION_LINES
    lines."""
    oversize = _oversize(MODULES)
    assert not oversize, oversize
