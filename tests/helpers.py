"""Shared test helpers: the Goland wing data and small builders."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aeroflut.model.section import beam_section
from aeroflut.numerics import piecewise as pw

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
#: Goland wing data (SI), as in configs/goland.yaml
GOLAND = dict(EI=9.77e6, GJ=0.987e6, chord=1.8288, semispan=6.096, mass=35.71,
              cg_offset=0.2, pitch_inertia=8.64, elastic_axis=-0.34, density=1.225)


def with_section(problem, **kw):
    """The same problem on its wing with a beam section built from GOLAND data and
    keyword overrides."""
    wing = problem.wing
    args = dict(EI=GOLAND["EI"], GJ=GOLAND["GJ"], chord=wing.chord, semispan=wing.semispan)
    args.update(kw)
    return problem.with_wing(stiffness=beam_section(**args))


def rel(a, b):
    return abs(np.asarray(a) - np.asarray(b)) / abs(np.asarray(b))


def random_wing(rng: np.random.Generator) -> dict:
    """Overrides of one random wing around the Goland wing (configs/goland.yaml): sweep
    [deg], shear flexibility R [-], pitch axis a [-], centre of mass x_alpha [-] (also
    ahead of the elastic axis), warping and density [kg/m^3]."""
    return {"geometry.sweep": float(rng.uniform(-40, 40)),
            "structure.shear.R": float(rng.choice([0.0, rng.uniform(0, 1000)])),
            "geometry.elastic_axis": float(rng.uniform(-0.5, 0.2)),
            "inertia.cg_offset": float(rng.uniform(-0.1, 0.35)),
            "structure.warping": str(rng.choice(["free", "restrained"])),
            "flow.density": float(rng.uniform(0.4, 1.4))}


def random_wings(seed: int, n: int) -> list[dict]:
    """Overrides of ``n`` random wings (`random_wing`) drawn from one generator."""
    rng = np.random.default_rng(seed)
    return [random_wing(rng) for _ in range(n)]


#: relative tolerance of a float compared with a committed result: far below any physical
#: meaning, far above the round-off drift between releases of numpy/scipy/numba (measured:
#: 3.5e-14 between numpy 2.2 and 2.4)
COMMITTED_RTOL = 1e-12


def _column_kind(values) -> str:
    """'int', 'float' or 'text' for a column of CSV strings ('' is a missing value)."""
    present = [v for v in values if v != ""]
    try:
        floats = [float(v) for v in present]
    except ValueError:
        return "text"
    if all(v.lstrip("-").isdigit() for v in present) or not floats:
        return "int"
    return "float"


def table_differences(new, committed, rtol: float = COMMITTED_RTOL,
                      atol: dict[str, float] | None = None, key: str = "point") -> list[str]:
    """The differences between two tables of strings (``pandas.DataFrame`` read with
    ``dtype=str, keep_default_na=False``), one line each: the column, the row (by ``key``
    where the table has it) and how much it moved.

    Integer and text columns compare exactly; a float column within ``rtol`` relative, with
    an absolute floor ``atol[column]`` for values near zero (default ``rtol`` times the
    column's largest magnitude, so round-off about zero does not count); a missing value
    ('') and ``inf``/``nan`` must match exactly."""
    import math

    atol = atol or {}
    out: list[str] = []
    if list(new.columns) != list(committed.columns):
        return [f"columns differ: {list(new.columns)} vs committed {list(committed.columns)}"]
    if len(new) != len(committed):
        return [f"{len(new)} rows vs {len(committed)} committed"]
    for col in committed.columns:
        old_col, new_col = list(committed[col]), list(new[col])
        kind = _column_kind(old_col + new_col)
        finite = [abs(float(v)) for v in old_col if v != "" and math.isfinite(float(v))] \
            if kind == "float" else []
        floor = atol.get(col, rtol * max(finite, default=0.0))
        for i, (a, b) in enumerate(zip(new_col, old_col, strict=True)):
            row = f"{key} {committed[key].iloc[i]}" if key in committed.columns else f"row {i}"
            if kind != "float" or "" in (a, b):
                if a != b:
                    out.append(f"{col}, {row}: {a!r} vs committed {b!r}")
                continue
            x, y = float(a), float(b)
            if not (math.isfinite(x) and math.isfinite(y)):
                same = (x == y) or (math.isnan(x) and math.isnan(y))
            else:
                same = abs(x - y) <= max(rtol * abs(y), floor)
            if not same:
                moved = abs(x - y) / abs(y) if y else math.inf
                out.append(f"{col}, {row}: {x!r} vs committed {y!r} (relative {moved:.2e}, "
                           f"allowed {rtol:.0e}, floor {floor:.1e})")
    return out


def read_table(path):
    """A CSV as a table of strings ('' for a missing value), for `table_differences`."""
    import pandas as pd

    return pd.read_csv(path, dtype=str, keep_default_na=False)


def assert_same_table(new, committed, **kw) -> None:
    """`table_differences` is empty; the message lists (at most 20 of) the differences.
    ``new`` and ``committed`` are tables of strings or paths of CSV files."""
    from pathlib import Path as _Path

    new = read_table(new) if isinstance(new, (str, _Path)) else new
    committed = read_table(committed) if isinstance(committed, (str, _Path)) else committed
    diffs = table_differences(new, committed, **kw)
    assert not diffs, f"{len(diffs)} differences:\n" + "\n".join(diffs[:20])


def cold_and_continued(config: Path, key: str, near: float, value: float, n_modes: int):
    """The natural frequencies of ``config`` with ``key = value`` scanned cold and
    continued from those of ``key = near`` (each from empty caches): (wing, guess, cold,
    warm)."""
    import aeroflut

    wing = aeroflut.load_config(config, {key: value})
    aeroflut.clear_caches()
    guess = aeroflut.natural_frequencies(aeroflut.load_config(config, {key: near}),
                                         n_modes).frequencies
    aeroflut.clear_caches()
    cold = aeroflut.natural_frequencies(wing, n_modes)
    aeroflut.clear_caches()
    return wing, guess, cold, aeroflut.natural_frequencies(wing, n_modes, guess=guess)


def csv_units_problems(path) -> list[str]:
    """What is wrong with the columns of a CSV aeroflut wrote (empty: nothing): a unit
    in a header (``speed [m/s]``), no sidecar ``FILE.meta.json``, a column without its
    unit there (null, absent), a unit for a column the file lacks, a numeric column
    whose unit says words (empty)."""
    import csv
    import json
    import re

    import pandas as pd

    from aeroflut.studies.provenance import meta_path

    path = Path(path)
    with open(path, newline="", encoding="utf-8") as f:
        header = next(csv.reader(f))
    out = [f"{c!r}: a unit in the header" for c in header
           if re.search(r"\s\[[^\]]*\]\s*$", c)]
    meta = meta_path(path)
    if not meta.is_file():
        return [*out, f"no sidecar {meta.name}"]
    units = json.loads(meta.read_text(encoding="utf-8")).get("units")
    if not isinstance(units, dict):
        return [*out, f"{meta.name} has no units"]
    out += [f"{c!r}: no unit in {meta.name}" for c in header
            if not isinstance(units.get(c), str)]
    out += [f"{c!r}: in {meta.name}, not a column" for c in units if c not in header]
    df = pd.read_csv(path)
    for c in header:
        col = df[c]
        if (pd.api.types.is_numeric_dtype(col) and not pd.api.types.is_bool_dtype(col)
                and col.notna().any() and units.get(c) == ""):
            out.append(f"{c!r}: numbers, but the unit of words")
    return out


def stretched_sets(aspect_ratio: float, config: Path | None = None) -> list[str]:
    """``--set`` items stretching the wing of ``config`` (default the Goland wing) to
    ``aspect_ratio`` at fixed frequencies (`studies.theories.stretch_overrides`)."""
    from aeroflut.io.yamlio import read_yaml
    from aeroflut.studies.theories import stretch_overrides

    raw = read_yaml(CONFIGS / "goland.yaml" if config is None else config)
    return [f"{k}={v!r}" for k, v in stretch_overrides(raw, aspect_ratio).items()]


def clamped_layout(n: int, kinds) -> pw.Layout:
    """The layout of a chain of pieces of the given kinds, equal finite lengths, clamped
    (the first n/2 states at the root, the last n/2 at the tip free)."""
    kinds = np.asarray(kinds)
    finite = np.where(kinds == pw.POINT, 0.0, 1.0)
    ends = np.concatenate([[0.0], np.cumsum(finite) / finite.sum()])
    return pw.Layout(kinds=kinds, ends=ends, root=np.eye(n)[:, n // 2:],
                     tip=np.arange(n // 2, n))


def random_chain(seed: int, n: int = 6, scale: float = 0.7, stiff: float = 0.0):
    """(node matrices (3, n_nodes, n, n), layout) of three random complex chains of every
    kind of piece, random root states; ``stiff``: a boundary layer e^(+-stiff) in the
    first piece."""
    rng = np.random.default_rng(seed)
    kinds = np.array([pw.CONSTANT, pw.POINT, pw.MAGNUS, pw.MAGNUS, pw.CONSTANT, pw.POINT])
    layout = clamped_layout(n, kinds)
    layout = pw.Layout(kinds=layout.kinds, ends=layout.ends,
                       root=np.linalg.qr(rng.standard_normal((n, n // 2)))[0], tip=layout.tip)
    A = scale * (rng.standard_normal((3, layout.n_nodes, n, n))
                 + 1j * rng.standard_normal((3, layout.n_nodes, n, n)))
    for j in np.flatnonzero(kinds == pw.POINT):  # a concentrated mass: nilpotent
        i = layout.first_node[j]
        A[:, i] = 0.0
        A[:, i, n // 2:, : n // 2] = rng.standard_normal((n // 2, n // 2))
    if stiff:  # a boundary layer in the first piece: e^(+-stiff)
        A[:, 0] += np.diag(stiff * np.repeat([1.0, -1.0], n // 2))
    return A, layout


def log_f(real=(), pairs=(), growth=0.0):
    """log of ``exp(growth z^2) prod (z - r) prod (z - p)(z - conj p)`` [-]."""

    def logf(z):
        z = np.asarray(z, dtype=complex)
        out = growth * z * z
        with np.errstate(divide="ignore"):  # log 0 = -inf: a point exactly on a zero
            for r in real:
                out = out + np.log(z - r)
            for p in pairs:
                out = out + np.log(z - p) + np.log(z - np.conj(p))
        return out

    return logf
