"""Natural frequencies and in-vacuo mode shapes (docs/theory.md section 6.1, V = 0).

``det D(omega^2)`` is real at V = 0. The search scans omega on a grid finer than the
closest spacing of the uncoupled bending and torsion families, from below the lowest
frequency the wing's data give (its elastic scale and the rigid rotations on its root
springs, `_scan_start`), and refines the sign changes of the roots wanted with a
bracketing secant. Two roots inside one grid step (or a double root) give no sign
change, so the count is checked by the argument principle: ``det D`` is entire in ``p =
omega^2`` and, the problem being self-adjoint with a positive semi-definite stiffness,
all its zeros are real and ``>= 0``, so the winding of ``log det D`` around an interval
is the exact number of natural frequencies in it. It is counted from zero: below the
scan's start (`_zeros_below`; a frequency below `RIGID_BODY` of the elastic scale is a
rigid-body mode, reported at 0 rad/s as a free root rotation's), then over the scan with
its sign changes divided out (`counts.count_zeros_deflated`: one flat ellipse, none left
where they are all the roots), else in pieces of `COUNT_STEPS` grid steps (`_pieces`:
one ellipse of det D itself over the whole scan aliases); where a piece counts more
roots than sign changes it is bisected on counts until every root is isolated. None is
missed below the reported bound ``omega_max``.

Two shortcuts for parametric studies: results are cached by the in-vacuo operator (a sweep
over aerodynamic data only, sweep angle or density, reuses the modes bit for bit), and
``guess`` (the frequencies of a neighbouring wing) replaces the scan by a
batched secant from each guess (to ``rtol``: 1e-10, or `BASIS_RTOL` for a modal basis,
whose roots only start exact solves); it is accepted only if every root converges, the roots
stay distinct and in order, none moved by more than `GUESS_MOVE`, and the argument
principle finds no zero of ``det D`` left once the continued roots are divided out
(`counts.count_zeros_even_deflated`: det D(omega^2) is even in omega, so a quarter of a
flat ellipse around (-omega, omega), omega just above the last certified root, gives the
count, the roots divided out with their mirror images; a root skipped leaves +2, one
taken twice -2, a rigid-body zero at 0 +2), else the full scan runs: a continued result
is certified as a scanned one, as many roots below its highest certified one as it
continued.
Sweeps continue only from a neighbour whose in-vacuo operator is within
`CONTINUE_CHANGE`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..caches import MODES
from ..errors import ConfigError
from ..io.problem import Analysis, Problem
from ..io.quantities import with_units
from ..model.operator import Operator
from ..model.span import operator_factory
from ..model.wing import PROBE_MODES, Wing, bending_frequency, torsion_frequency
from ..numerics.counts import (
    count_zeros,
    count_zeros_deflated,
    count_zeros_even_deflated,
    count_zeros_real,
    count_zeros_real_many,
    real_sign,
)
from ..numerics.determinant import Determinant, null_solution, secant_det
from ..numerics.roots import SPLIT, bracketed_real_root, bracketed_real_roots

#: grid points per smallest uncoupled frequency spacing: the scan's sign changes; two
#: roots within one step (no sign change) are found by the count (`_certified`) [-]
POINTS_PER_SPACING = 12
#: the scan starts at this fraction of the lowest reference frequency (`_scan_start`) [-]
SCAN_START = 1e-3
#: a natural frequency below this fraction of the wing's elastic frequency scale
#: (`_frequency_scale`) is a rigid-body mode, reported at omega = 0 as a free root
#: rotation's (a spring of 0) is: its omega^2 is below 1e-14 of the elastic ones, a
#: restoring moment at the round-off of the wing's own stiffness, which no flutter
#: branch or modal model can start from (both refuse it, `refuse_rigid_body`). On the
#: Goland wing, 1.4e-6 rad/s: a torsion spring below ~1e-10 N m/rad, a bending spring
#: below ~5e-9 N m/rad. (The determinant itself resolves such a root: the rigid pitch on
#: k_t = 1e-20 N m/rad comes out at (k_t/(I_alpha l))^(1/2) to 2e-16.) [-]
RIGID_BODY = 1e-7
#: the scan is counted by the argument principle in pieces of at most this many grid
#: steps (`_pieces`), two family spacings. The exponential factors of det D wind by
#: about pi per family spacing, so by about 2 pi along the top of a piece's ellipse, which
#: its 9 first points (`count_zeros_real`) resolve: over the first 60 modes of the
#: wings of configs/ the phase moves by at most 0.95 pi between two of them (refined
#: from pi/4 on; a turn hides only from 7 pi/4 on). One ellipse over a long scan
#: aliases: it counts 30 of the 40 frequencies below 5915 rad/s of the Goland wing [-]
COUNT_STEPS = 2 * POINTS_PER_SPACING
#: grid points per block of the scan (one batched determinant call), and, once roots
#: are found, the margin on the points the roots still wanted take at the density of
#: those found, with the least block (`_block_points`) [-]
SCAN_BLOCK, BLOCK_MARGIN, BLOCK_MIN = 63, 1.5, 8
#: the scan's grid steps beyond the last certified root, in steps of the certified part:
#: the extra roots of a modal basis need sign changes only (a close pair missed there
#: changes the basis, which no result depends on, `natural_frequencies`'s certified) [-]
EXTRA_STRIDE = 2
#: first points on the ellipse of `_zeros_below` (below the scan's start det D hardly
#: varies but near a root, and the contour is refined there) [-]
ZERO_POINTS = 8
#: largest relative change of a frequency continued from a guess [-]
GUESS_MOVE = 0.1
#: largest relative change of the in-vacuo operator (`operator_change`) from a wing to a
#: neighbour that continues its frequencies (`study.sweep_point`); beyond it, the scan [-]
CONTINUE_CHANGE = 0.05
#: the continuation's secant: second start (relative offset) and tolerance (its last
#: step relative to the root; the root is then within about that step times the one
#: before) [-]
SECANT_OFFSET, SECANT_RTOL = 1e-7, 1e-10
#: the secant's tolerance for the roots of a modal basis, which are the starts of exact
#: solves (the modal flutter search asks it of all its roots, `natural_frequencies`'s
#: ``rtol``; the extra roots take it at least): it mostly stops after its first step, which
#: leaves them within ~1e-8 (1.1e-9 at most on the bench's sweeps, whose guesses are
#: extrapolated from the neighbours) instead of one evaluation more each for 1e-10 [-]
BASIS_RTOL = 1e-6
#: continued roots closer than this (relative) are one root taken twice; the count of a
#: continuation ends this far above the last certified root [-]
DISTINCT = 1e-6
#: the deflated counts (`counts.count_zeros_deflated`, `count_zeros_even_deflated`): the
#: first points of a scan's on the upper half of a flat ellipse, the first intervals of a
#: continuation's on its quarter, and the ellipse's aspect [-]
DEFLATED_POINTS, DEFLATED_STEPS, DEFLATED_ASPECT = 8, 3, 0.25
#: a bracket of `_isolate` narrower than this (relative) holds a multiple root; the
#: minimum of |det D| is located to a tenth of it [-]
MULTIPLE_ROOT = 1e-12


@dataclass(frozen=True)
class ModesResult:
    """In-vacuo natural frequencies of the cantilever.

    frequencies : ascending natural frequencies [rad/s]
    omega_h : reference frequency (C_kk/(m l^4))^(1/2) [rad/s]
    n_det : determinant evaluations used [-] (0 when taken from the cache)
    omega_max : upper end of the scanned range [rad/s]
    success : ``n_modes`` frequencies found;  message : what went wrong ("" if nothing)
    verified : the count is certified by the argument principle (of the lowest
    ``certified`` frequencies: none is missed below the highest of them);  reason : why
    not ("" when it is)
    certified : the frequencies the count covers [-] (all, but the extra modes of a modal
    basis: `natural_frequencies`'s ``certified``)
    """

    frequencies: tuple[float, ...]
    omega_h: float
    n_det: int
    omega_max: float
    success: bool = True
    message: str = ""
    verified: bool = True
    reason: str = ""
    certified: int | None = None
    #: derived (`results.Result`): "ok", or "incomplete" (fewer modes than asked for)
    status: str = field(init=False, default="ok", repr=False)

    def __post_init__(self):
        object.__setattr__(self, "status", "ok" if self.success else "incomplete")
        if self.certified is None:
            object.__setattr__(self, "certified", len(self.frequencies))

    @property
    def frequencies_hz(self) -> tuple[float, ...]:
        """Natural frequencies [Hz]."""
        return tuple(w / (2 * np.pi) for w in self.frequencies)

    def to_dict(self) -> dict:
        return with_units({"frequencies": list(self.frequencies), "omega_h": self.omega_h,
                           "frequencies_hz": list(self.frequencies_hz),
                           "n_det": self.n_det, "success": self.success,
                           "message": self.message, "verified": self.verified,
                           "reason": self.reason or None})


def modal_operator(wing: Wing, n_modes: int = PROBE_MODES) -> Operator:
    """``A(omega^2)`` of the wing in vacuo (mass operator only); n_modes: those a
    span-varying wing's chain resolves (`model.span.operator_factory`)."""
    factory = operator_factory(wing, n_modes)
    return factory(factory.mass_rows(), rotary=True)


def _frequency_scale(wing: Wing) -> float:
    """The wing's elastic frequency scale [rad/s]: the lowest bending and torsion scales
    (`model.wing.bending_frequency`, `torsion_frequency`) of the sections on its span,
    each with the stores' inertia spread over the span (`Wing.scale_sections`: the whole
    wing's mass, not the top-level reference section's). Torsion is not referred to
    omega_h: ``omega_t / omega_h ~ l`` at a given section, so a short wing's first
    torsion modes lie far below omega_h."""
    return min(min(bending_frequency(s), torsion_frequency(s))
               for s in wing.scale_sections)


def _rigid_body_bound(wing: Wing) -> float:
    """The frequency below which a mode is a rigid-body one [rad/s] (`RIGID_BODY`)."""
    return RIGID_BODY * _frequency_scale(wing)


def _spring_frequencies(wing: Wing) -> dict[str, tuple[float, float]]:
    """{config key: (k [N m/rad], omega [rad/s])} for each root spring k > 0: the whole
    wing turning rigidly on it, ``omega^2 = k_t / J_t`` in twist and ``k_b / J_b`` in
    bending, the Rayleigh quotient of that motion (the first mode of a soft spring, far
    below the elastic scale: ~0.14 k_t^(1/2) and ~0.019 k_b^(1/2) rad/s on the Goland
    wing). The pitch inertia ``J_t = int I_alpha dy`` and the flap inertia
    ``J_b = int m y^2 dy`` about the root are those of the heaviest section over the
    whole span (an estimate from below of omega), each store at its station added (its
    rotary inertia J_b in bending too)."""
    root = wing.root
    if root is None:
        return {}
    l, sections = wing.semispan, _sections(wing)
    j_t = max(s.pitch_inertia for s in sections) * l + sum(s.axis_inertia
                                                           for s in wing.stores)
    j_b = max(s.mass for s in sections) * l**3 / 3 + sum(s.mass * s.at**2 + s.bending_inertia
                                                          for s in wing.stores)
    return {key: (k, float(np.sqrt(k / j))) for key, k, j in (
        ("root.torsion_spring", root.torsion, j_t), ("root.bending_spring", root.bending, j_b))
        if k is not None and k > 0 and j > 0}


def _scan_start(wing: Wing) -> float:
    """The lowest frequency scanned [rad/s]: SCAN_START of the lowest of the elastic
    scale (`_frequency_scale`) and the rigid rotations on the root springs
    (`_spring_frequencies`), but not below the rigid-body bound (`_rigid_body_bound`).
    What lies below is counted from zero (`_below_start`)."""
    springs = [omega for _, omega in _spring_frequencies(wing).values()]
    return max(SCAN_START * min([_frequency_scale(wing), *springs]), _rigid_body_bound(wing))


def _frequency_step(wing: Wing, omega: float) -> float:
    """Grid step [rad/s]: a fraction of the closest uncoupled family spacing near omega
    (of the most demanding section on the span, with the whole wing's inertia:
    `Wing.scale_sections`)."""
    return min(_family_step(s, omega) for s in wing.scale_sections)


def _family_step(wing: Wing, omega: float) -> float:
    """`_frequency_step` of the uniform wing of this section (inf for a section with
    neither mass nor pitch inertia)."""
    wh = bending_frequency(wing)
    bending = 2 * np.pi * np.sqrt(max(omega, wh) * wh)  # d omega / dn of (n pi)^2 omega_h
    torsion = np.pi * torsion_frequency(wing)
    return min(bending, torsion) / POINTS_PER_SPACING


def _sections(wing: Wing) -> list[Wing]:
    """The wing's own section and those at both ends of each segment (the heaviest of
    them bounds the rigid rotations on the root springs, `_spring_frequencies`)."""
    return [wing, *(s for seg in wing.segments for s in (seg.inboard, seg.outboard)
                    if s is not None)]


def _zeros_below(f, omega: float, l_omega: complex) -> int | None:
    """The number of natural frequencies in [0, omega) [rad/s], rigid-body modes included
    (None if the count is not resolved). ``f(w) = log det D(w^2)`` is entire and even in
    w, real on the real axis; its zeros are the ``+-omega_n`` and, for each rigid-body
    mode (a root rotation that moves without strain), a double zero at w = 0, so the
    argument principle counts twice the number inside the ellipse around
    [-omega, omega]. ``l_omega = f(omega) = f(-omega)``."""
    n = count_zeros_real(f, -omega, omega, la=l_omega, lb=l_omega, n=ZERO_POINTS)
    return None if n is None else n // 2


def _below_start(wing: Wing, f, logf, w_start: float,
                 l_start: complex) -> tuple[int, list[float]] | None:
    """(rigid, roots): the natural frequencies below the scan's start w_start [rad/s]
    (l_start = f(w_start)), none missed whatever the wing, counted from zero
    (`_zeros_below`): ``rigid`` below the rigid-body bound (`_rigid_body_bound`), to be
    reported at 0 rad/s, and the ``roots`` above it, isolated on counts (`_isolate`).
    None when a count is not resolved."""
    total = _zeros_below(f, w_start, l_start)
    if not total:
        return None if total is None else (0, [])
    w_rigid = _rigid_body_bound(wing)
    if w_start <= w_rigid:  # the start is the bound itself
        return total, []
    rigid = _zeros_below(f, w_rigid, logf(w_rigid))
    if rigid is None or rigid > total:
        return None
    roots = _isolate(f, logf, w_rigid, w_start, total - rigid)
    return None if roots is None else (rigid, roots)


def rigid_body_spring(wing: Wing, modes: ModesResult | None = None) -> tuple[str, float] | None:
    """(config key, stiffness [N m/rad]) of a root spring that leaves a rigid-body mode,
    or None: a spring of 0 (`RootSprings.free`), or, given the wing's ``modes``, the
    softer spring (`_spring_frequencies`) when their first frequency is reported at
    0 rad/s (a rotation below `RIGID_BODY` of the elastic scale)."""
    root = wing.root
    if root is None:
        return None
    if root.free is not None:
        return root.free, 0.0
    springs = _spring_frequencies(wing)
    if modes is None or not modes.frequencies or modes.frequencies[0] != 0.0 or not springs:
        return None
    key = min(springs, key=lambda key: springs[key][1])
    return key, springs[key][0]


def refuse_rigid_body(wing: Wing, solver: str, modes: ModesResult | None = None) -> None:
    """Raise a ConfigError naming the root spring behind a rigid-body mode
    (`rigid_body_spring`): ``solver`` (e.g. "flutter") needs every mode elastic."""
    spring = rigid_body_spring(wing, modes)
    if spring is not None:
        raise ConfigError(*spring, f"{solver} needs a stiffer spring: this one leaves a "
                          "rigid-body mode at 0 rad/s (a root rotation free, or turning "
                          f"below {RIGID_BODY:g} of the wing's elastic frequency scale), "
                          "with no elastic restoring moment to start from")


def natural_frequencies(
    wing: Wing | Problem, n_modes: int | None = None, *, omega_max: float | None = None,
    guess=None, certified: int | None = None, rtol: float = SECANT_RTOL,
) -> ModesResult:
    """The lowest natural frequencies of the wing, none missed (docs/theory.md section 6.1).

    Parameters
    ----------
    wing : the wing, or a problem (its wing in vacuo: the flow is irrelevant here)
    n_modes : number of modes wanted (default the problem's ``analysis.n_modes``)
    omega_max : instead, every frequency below this bound [rad/s]
    guess : frequencies of a neighbouring wing [rad/s] (at least ``n_modes``): continue
        them instead of scanning (module docstring); ignored with ``omega_max``
    certified : only the lowest this many frequencies certified by the argument
        principle's count (default all ``n_modes``; all with ``omega_max``): the others
        are the extra modes of a modal basis (`flutter.modal_search.MODAL_EXTRA`), found
        by the scan's sign changes or the continuation's secant (distinct, in order;
        the count ends between the last certified root and the next), where a missed one
        would only change the basis, whose crossings are solved and checked on the exact
        determinant (the scan's count winds by about pi per root: three extra roots
        would cost it a third more evaluations)
    rtol : the continued roots' tolerance [-] (with ``guess``; SECANT_RTOL, or
        BASIS_RTOL where they are only the starts of exact solves: the modal flutter
        search of a sweep); the extra roots take the looser of rtol and BASIS_RTOL. A scan
        refines every root to 4 eps.
    """
    analysis = wing.analysis if isinstance(wing, Problem) else Analysis()
    wing = wing.wing if isinstance(wing, Problem) else wing
    n_modes = analysis.n_modes if n_modes is None else n_modes
    certified = n_modes if certified is None or omega_max is not None else min(certified,
                                                                               n_modes)
    op = modal_operator(wing, analysis.n_modes)
    key = (op.A0.tobytes(), op.A1.tobytes(), op.n_disp, n_modes, certified, omega_max,
           None if op.layout is None else op.layout.key())
    # a scan's roots serve every request (unverified, only a continuation), a
    # continuation's only a continuation to the same tolerance
    continued_key = key + (rtol,)
    hit = MODES.get(key)
    if guess is not None and (hit is None or not hit.verified):
        hit = MODES.get(continued_key) or hit
    if hit is not None and (hit.verified or guess is not None):
        return replace(hit, n_det=0)
    det = Determinant(op, direct=True)
    if guess is not None and omega_max is None and len(guess) >= n_modes:
        res = _continued(wing, det, np.asarray(guess[:n_modes], dtype=float), certified,
                         rtol)
        if res is not None:
            MODES.put(continued_key, res)
            return res
    res = _scanned(wing, det, n_modes, omega_max, certified)
    MODES.put(key, res)
    return res


def _continued(wing: Wing, det: Determinant, guess: np.ndarray,
               certified: int, rtol: float) -> ModesResult | None:
    """The roots continued from ``guess`` by a batched secant (the lowest ``certified`` to
    ``rtol``, the others to BASIS_RTOL), or None if doubtful; those ``certified``
    counted (`natural_frequencies`)."""
    # det D(omega^2) is real on the real axis (real arithmetic is faster): the secant's
    # iterates only gain rounding-level imaginary parts from the log's phase
    op = det.op
    tolerances = np.where(np.arange(len(guess)) < certified, rtol, max(rtol, BASIS_RTOL))
    w, conv = secant_det(op.A0, op.A1, guess, guess * (1 + SECANT_OFFSET), op.n_disp,
                         rtol=tolerances, squared=True, layout=op.layout, stiff=op.stiff,
                         count=det.count)
    w = w.real
    ok = (np.all(conv) and np.all(w > 0) and np.all(np.diff(w) > DISTINCT * w[1:])
          and np.all(np.abs(w - guess) <= GUESS_MOVE * guess))
    if not ok:
        return None

    # the argument principle on det D(omega^2), even in omega, with the continued roots
    # and their mirror images divided out (no zero left: none missed, none taken twice,
    # no rigid-body zero at 0), around (-top, top), top just above the last certified
    # root (the extra roots of a modal basis lie beyond it)
    top = w[certified - 1] * (1 + DISTINCT)
    left = count_zeros_even_deflated(lambda z: det(z * z), w, top, steps=DEFLATED_STEPS,
                                     aspect=DEFLATED_ASPECT)
    if left != 0:
        return None
    return ModesResult(frequencies=tuple(float(x) for x in w), omega_h=wing.omega_h,
                       n_det=det.n_det, omega_max=float(top), verified=True,
                       certified=certified)


def _scanned(wing: Wing, det: Determinant, n_modes: int, omega_max: float | None,
             certified: int):
    """The scan of the module docstring, certified by the argument principle from zero
    up to the first grid point above its ``certified``-th sign change (every point
    scanned with ``omega_max``)."""
    def f(w):  # log det D(omega^2): entire in omega, real on the real axis
        return det(w * w)

    def logf(w):  # the same at one omega
        return complex(f(w))

    roots: list[float] = []
    w_start = w_lo = _scan_start(wing)
    l_lo = logf(w_lo)
    below = _below_start(wing, f, logf, w_start, l_lo)
    rigid, low = (0, []) if below is None else below
    n_scan = n_modes - rigid - len(low)  # the roots wanted above the start
    n_count = certified - rigid - len(low)  # those among them the count certifies
    xs, ls = [w_lo], [l_lo]  # the grid and log det D there, for the count
    while True:
        # next block of grid points (vectorised determinant), no longer than the roots
        # still wanted need at the density of those found (the grid is the same); past
        # the certified roots, the extra ones are looked for on a coarser grid
        grid = [w_lo]
        stride = EXTRA_STRIDE if omega_max is None and len(roots) >= max(n_count, 1) else 1
        while len(grid) <= _block_points(len(xs), len(roots), n_scan, stride):
            grid.append(grid[-1] + stride * _frequency_step(wing, grid[-1]))
        grid = np.array(grid)
        if omega_max is not None:
            grid = grid[grid <= omega_max]
            if grid[-1] < omega_max:
                grid = np.append(grid, omega_max)
        L = np.concatenate([[l_lo], det(grid[1:] ** 2)])
        xs += list(grid[1:])
        ls += list(L[1:])
        sa, sb = real_sign(L[:-1]), real_sign(L[1:])
        i = np.flatnonzero((sa == 0) | (sa * sb < 0))
        if omega_max is None:  # those beyond the roots wanted are not refined
            i = i[:max(n_scan - len(roots), 0)]
        if i.size:  # the sign changes of the block refined at once
            roots += list(bracketed_real_roots(f, grid[i], grid[i + 1], L[i], L[i + 1]))
        w_lo, l_lo = grid[-1], L[-1]
        done_n = omega_max is None and len(roots) >= n_scan
        if done_n or (omega_max is not None and w_lo >= omega_max):
            break
        if len(roots) == 0 and w_lo > 1e4 * wing.totals.omega_h:
            break
    # the argument principle counts every root in (w_start, w_top), close pairs included
    # (`_certified`), as `_below_start` did below w_start
    roots = sorted(set(roots))
    xs, ls = np.array(xs), np.array(ls)
    top = len(xs)
    if omega_max is None and roots:
        last = roots[min(max(n_count, 1), len(roots)) - 1]
        top = max(int(np.searchsorted(xs, last, side="right")) + 1, 2)
    w_top, extra = xs[top - 1], [r for r in roots if r >= xs[top - 1]]
    roots, total, verified = _certified(wing, f, logf, xs[:top], ls[:top],
                                        [r for r in roots if r < w_top])
    counted = rigid + len(low) + len(roots)
    reason = "" if verified else (
        "the argument principle's count of natural frequencies below "
        f"{w_top:.6g} rad/s could not be resolved" if total is None else
        f"the argument principle counts {total} natural frequencies below {w_top:.6g} "
        f"rad/s, {len(roots)} were isolated")
    if below is None:
        verified, reason = False, ("the count of natural frequencies below the scan's "
                                   f"start {w_start:.6g} rad/s is not resolved")
    roots = [0.0] * rigid + low + roots + extra
    if omega_max is None:
        roots = roots[:n_modes]
    ok = omega_max is not None or len(roots) >= n_modes
    return ModesResult(
        frequencies=tuple(float(r) for r in roots),
        omega_h=wing.omega_h,
        n_det=det.n_det,
        omega_max=float(w_lo),
        success=ok,
        verified=verified,
        reason=reason,
        certified=min(counted, len(roots)),
        message=("" if ok else f"found {len(roots)} of {n_modes} modes")
        + ("" if verified else f" (not verified: {reason})"),
    )


def _block_points(scanned: int, found: int, wanted: int, stride: int = 1) -> int:
    """The grid points of the scan's next block [-]: SCAN_BLOCK, or, once roots are found,
    BLOCK_MARGIN times the points a root has taken so far for each root still wanted (at
    least BLOCK_MIN; ``stride`` times fewer on a grid that many times coarser): the last
    block stops near the last root wanted instead of up to SCAN_BLOCK points beyond it."""
    if found == 0 or wanted <= found:
        return SCAN_BLOCK
    need = BLOCK_MARGIN * scanned / found * (wanted - found) / stride
    return int(min(SCAN_BLOCK, max(BLOCK_MIN, np.ceil(need))))


def _pieces(wing: Wing, f, x: np.ndarray, L: np.ndarray) -> list[tuple[float, float, int | None]]:
    """(a, b, count) for the pieces of (x[0], x[-1]) [rad/s]: the natural frequencies in
    each, counted by the argument principle (`count_zeros_real_many`, all pieces at
    once). x: ascending points (a scan's grid, the continuation's probes) with
    ``L = f(x) = log det D(x^2)``; the pieces are cut at them, each at most COUNT_STEPS
    grid steps wide (`_frequency_step` at its start: the step never falls as omega
    grows), but for an interval wider than that alone, cut in equal parts. count: None
    where it is not resolved."""
    cx, cl = [x[0]], [L[0]]  # the cuts and log det D there
    i = 0
    while i < len(x) - 1:
        budget = COUNT_STEPS * _frequency_step(wing, x[i])
        j = int(np.searchsorted(x, x[i] + budget, side="right")) - 1
        if j <= i:  # one interval wider than a piece
            j = i + 1
            inner = np.linspace(x[i], x[j], int(np.ceil((x[j] - x[i]) / budget)) + 1)[1:-1]
            cx += list(inner)
            cl += list(f(inner))
        cx.append(x[j])
        cl.append(L[j])
        i = j
    cx, cl = np.array(cx), np.array(cl)
    counts = count_zeros_real_many(f, cx[:-1], cx[1:], cl[:-1], cl[1:])
    return list(zip(cx[:-1], cx[1:], counts, strict=True))


def _certified(wing: Wing, f, logf, x: np.ndarray, L: np.ndarray,
               roots: list[float]) -> tuple[list[float], int | None, bool]:
    """The scan's roots checked by the argument principle: (roots, total, verified).

    x [rad/s], L: the scan's grid and ``log det D(x^2)``; roots: its sign changes
    refined, ascending. (x[0], x[-1]) is counted with the roots divided out
    (`counts.count_zeros_deflated`, one contour): none left, they are all. Else it is
    counted in pieces (`_pieces`); where a piece counts more roots than sign changes (a
    close pair or a double root in one grid step) they are isolated on counts
    (`_isolate`). total: the roots counted (None if a piece is not resolved); verified:
    every piece resolved and its roots isolated."""
    left = count_zeros_deflated(f, roots, x[0], x[-1], L[0], L[-1], n=DEFLATED_POINTS,
                                aspect=DEFLATED_ASPECT)
    if left == 0:
        return list(roots), len(roots), True
    found = np.asarray(roots, dtype=float)
    out: list[float] = []
    total, verified = 0, True
    for a, b, n in _pieces(wing, f, x, L):
        got = [float(r) for r in found[(found > a) & (found < b)]]
        if n is None or n < len(got):  # a sign change is a root: never fewer
            return roots, None, False
        if n > len(got):
            isolated = _isolate(f, logf, a, b, n)
            verified &= isolated is not None
            got = got if isolated is None else isolated
        total += n
        out += got
    return out, total, verified


def _isolate(f, logf, a: float, b: float, count: int) -> list[float] | None:
    """The ``count`` roots omega in (a, b), isolated by bisection on argument-principle
    counts of ``f(omega) = det D(omega^2)``."""
    from scipy.optimize import minimize_scalar

    if count <= 0:
        return []
    if count == 1:
        try:
            return [bracketed_real_root(logf, a, b)]
        except ValueError:  # a root touching the real axis: the minimum of |D|
            res = minimize_scalar(lambda w: logf(w).real, bounds=(a, b), method="bounded",
                                  options={"xatol": MULTIPLE_ROOT / 10 * b})
            return [float(res.x)]
    if b - a <= MULTIPLE_ROOT * b:
        return [(a + b) / 2] * count
    m = a + SPLIT * (b - a)  # off-centre, so a symmetric pair is split
    left = count_zeros(f, a, m)
    if left is None:
        return None
    lo, hi = _isolate(f, logf, a, m, left), _isolate(f, logf, m, b, count - left)
    return None if lo is None or hi is None else lo + hi


def mode_shape(wing: Wing, omega: float, eta: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """In-vacuo mode shape at natural frequency omega [rad/s]: h [m], theta [rad] along
    eta = y/l, of the null vector's own (arbitrary) scale and phase: normalise it for
    the use at hand."""
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta)
    op = modal_operator(wing)
    Y = null_solution(op.matrix(omega**2), op.n_disp, eta, op.layout, op.stiff)
    Y = Y * op.scale[:, None]
    return {"eta": eta, "h": Y[0], "theta": Y[1]}
