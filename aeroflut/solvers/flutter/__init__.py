"""Flutter: every g = 0 crossing of the V-g-f branches, solved exactly (docs/theory.md sections
6.2-6.3).

At fixed reduced frequency k the harmonic problem is linear in
``p = omega^2 / (1 + i g)``: structural damping g is the damping the wing needs for
harmonic motion (the V-g method: stiffness K (1 + i g)). The wing has the structural
damping g_s (``structure.damping``, `Wing.damping_of` per mode; 0 by default), so a
branch flutters where its required damping reaches g_s: ``g > g_s`` is unstable, and
each crossing solves ``det D(k, omega^2 / (1 + i g_s)) = 0``. Two searches find the
branches
(``analysis.search``, dispatched by `SEARCH_METHODS`):

* ``tracking`` (`tracking`): each in-vacuo mode is followed as a branch ``p(k)`` of the
  exact determinant from ``k_max`` down to ``k_min`` (V grows as k falls); every sign
  change of g - g_s is refined by Newton's method on the two real unknowns ``(k, omega)``
  of ``det D(k, omega^2 / (1 + i g_s)) = 0``, to machine precision (`crossings`).
* ``modal`` (`modal_search`): the critical onset (the flutter point), faster: branches of
  the modal V-g problem on the exact in-vacuo modes, only the crossings up to the first
  onset solved and checked on the exact determinant; a branch that does not check out is
  tracked exactly instead.

``auto`` (the default) is tracking for one analysis and modal in sweeps
(`aeroflut.studies.study.sweep_point`). The modules: `problem` (det D(k, p), counted),
`tracking`, `crossings`, `modal_search`, `results`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...aero.theory import require_local
from ...errors import ConfigError, SolverError
from ...io.problem import SEARCHES, Problem
from ...numerics.determinant import null_solution
from ..matched import matched_point
from ..modes import BASIS_RTOL, ModesResult, natural_frequencies, refuse_rigid_body
from .modal_search import MODAL_EXTRA, Unverified, modal_flutter
from .problem import FlutterProblem
from .results import Branch, FlutterPoint, FlutterResult, unverified_reason
from .tracking import tracked_crossings

__all__ = ["Branch", "FlutterPoint", "FlutterResult", "flutter", "flutter_mode_shape"]


def _tracking(prob: FlutterProblem, opts, guess, starts=None):
    """Exact tracking of the first ``n_modes`` branches: (modes, branches, crossings,
    notes, worst step, search used, fallbacks: how the search changed its way, which no
    result depends on); ``starts`` is the modal search's (`flutter`)."""
    modes = natural_frequencies(prob.problem, opts.n_modes, guess=guess)
    refuse_rigid_body(prob.problem.wing, "flutter", modes)
    prob.count.n += modes.n_det  # the flutter solve's count includes its modes'
    return (modes, *tracked_crossings(prob, modes.frequencies[:opts.n_modes], opts),
            "tracking", [])


def _modal(prob: FlutterProblem, opts, guess, starts=None):
    """The modal search on MODAL_EXTRA more modes than branches (the count certifies the
    branches' modes, `modes.natural_frequencies`'s ``certified``; continued, its roots to
    `modes.BASIS_RTOL`: they are the basis and the starts of exact solves), exact
    tracking where it is not possible; returns as `_tracking`."""
    modes: ModesResult = natural_frequencies(prob.problem, opts.n_modes + MODAL_EXTRA,
                                             guess=guess, certified=opts.n_modes,
                                             rtol=BASIS_RTOL)
    refuse_rigid_body(prob.problem.wing, "flutter", modes)
    prob.count.n += modes.n_det
    try:
        branches, crossings, notes, worst, fallbacks = modal_flutter(prob, modes, opts,
                                                                     starts)
        return modes, branches, crossings, notes, worst, "modal", fallbacks
    except (Unverified, SolverError) as exc:
        note = f"modal search not possible ({exc}): exact tracking used"
    branches, crossings, notes, worst = tracked_crossings(
        prob, modes.frequencies[:opts.n_modes], opts)
    return modes, branches, crossings, notes, worst, "tracking", [note]


#: the flutter searches by ``analysis.search`` (`problem.SEARCHES`); "auto" is the
#: tracking here (sweeps choose the modal search, `studies.study.sweep_point`)
SEARCH_METHODS = {"auto": _tracking, "tracking": _tracking, "modal": _modal}


def flutter(problem: Problem, *, n_modes: int | None = None, speed_max: float | None = None,
            k_min: float | None = None, k_max: float | None = None,
            search: str | None = None, guess=None, starts=None) -> FlutterResult:
    """Flutter speed and frequency of the problem's wing: every g = g_s crossing of the
    first modes.

    Parameters override ``problem.analysis``: n_modes [-], speed_max [m/s], k_min, k_max [-],
    search ("tracking", "modal" or "auto" = "tracking", see the module docstring).
    ``guess``: in-vacuo frequencies of a neighbouring wing [rad/s], e.g.
    `FlutterResult.basis`, continued instead of scanned (`modes.natural_frequencies`).
    ``starts``: predicted crossings {(mode, onset): (k [-], omega [rad/s])}, e.g.
    extrapolated from neighbouring wings' (`studies.study.sweep_point`): the modal
    search's Newton starts from them (`modal_search`); the crossings do not depend on
    either (a crossing is polished from its rounded root, `crossings.polish`). The
    natural frequencies the modal search continues are its basis's, to about 1e-8
    (`modes.BASIS_RTOL`).

    With ``aero.compressibility: prandtl-glauert`` the flutter point is matched
    (`solvers.matched`): the lift-curve slope is that of the flutter speed's own normal
    Mach number, to 1e-10; the other crossings are listed at that Mach number.
    """
    kw = {"n_modes": n_modes, "speed_max": speed_max, "k_min": k_min, "k_max": k_max,
          "search": search}
    require_local(problem.theory, "exact flutter")
    wing = problem.wing
    opts = replace(problem.analysis, **{key: v for key, v in kw.items() if v is not None})
    if opts.search not in SEARCHES:
        raise ConfigError("search", opts.search, f"one of {', '.join(SEARCHES)}")
    refuse_rigid_body(wing, "flutter")  # a spring of 0, before any work
    if not problem.theory.matched:
        return _flutter_at(problem, opts, guess, starts)
    return matched_point(
        lambda p: _flutter_at(p, opts, guess, starts),
        lambda r: None if r.flutter is None else r.flutter.speed, problem,
        no_point=lambda r, why: replace(r, flutter=None, crossings=(), verified=False,
                                        message=why, reason=why))


def _flutter_at(problem: Problem, opts, guess, starts=None) -> FlutterResult:
    """`flutter` with the aerodynamics at the theory's fixed Mach number."""
    prob = FlutterProblem(problem)
    wing = problem.wing
    modes, branches, crossings, notes, worst, used, fallbacks = SEARCH_METHODS[opts.search](
        prob, opts, guess, starts)
    crossings.sort(key=lambda c: c.speed)
    # flutter is where a mode becomes unstable (g from - to +); a recovery crossing
    # (+ to -) is listed but never reported as the flutter point
    onsets = [c for c in crossings if c.onset]
    critical = onsets[0] if onsets else None
    msgs = [br.message for br in branches if br.message] + notes
    for br in branches:
        if br.damping.size and br.damping[0] > br.structural_damping:
            # e.g. Barmby's sweep terms at high k on a forward-swept wing: a tiny g > 0
            msgs.append(f"mode {br.mode} needs g = {br.damping[0]:+.2g} already at the "
                        f"lowest tracked speed {br.speed[0]:.3g} m/s (k = {br.k[0]:g})")
    if critical is None:
        msgs.insert(0, _no_flutter(branches, opts))
    n = opts.n_modes
    reason = unverified_reason(modes.verified, branches,
                               None if critical is None else critical.speed)
    return FlutterResult(
        flutter=critical, crossings=tuple(crossings), branches=tuple(branches),
        omega_h=wing.omega_h, natural_frequencies=modes.frequencies[:n], n_det=prob.n_det,
        worst_step=worst, message="; ".join(msgs), problem=problem, search=used,
        basis=modes.frequencies, notes=tuple(fallbacks),
        verified=not reason, reason=reason)


def _no_flutter(branches, opts) -> str:
    """Why there is no flutter point, in the user's terms: the modes searched, down to
    which reduced frequency, and the speeds [m/s] that reaches on the branches (the
    lowest and the highest of their top speeds)."""
    modes = f"modes 1-{len(branches)}" if len(branches) > 1 else "mode 1"
    if opts.speed_max is not None:
        return f"no flutter onset of {modes} below speed_max = {opts.speed_max:g} m/s"
    reached = [float(np.max(br.speed)) for br in branches if br.speed.size]
    span = f"; the branches reach V = {min(reached):.4g} to {max(reached):.4g} m/s" \
        if reached else ""
    return (f"no flutter onset of {modes} for reduced frequencies down to k = "
            f"{opts.k_min:g}{span} (a lower analysis.k_min searches higher speeds)")


def flutter_mode_shape(problem: Problem, point: FlutterPoint,
                       eta: np.ndarray | None = None):
    """Complex flutter mode along eta = y/l: h [m], theta [rad], normalised so that the
    largest |h| or |theta| b is one and its phase is zero there."""
    eta = np.linspace(0, 1, 41) if eta is None else np.asarray(eta)
    prob = FlutterProblem(problem)
    wing = problem.wing
    op = prob.operator(point.reduced_frequency)
    Y = null_solution(op.matrix(point.frequency**2), op.n_disp, eta, op.layout, op.stiff)
    Y = Y * op.scale[:, None]
    h, th = Y[0], Y[1]
    ref = h[np.argmax(np.abs(h))] if np.max(np.abs(h)) >= np.max(np.abs(th * wing.semichord)) \
        else th[np.argmax(np.abs(th))] * wing.semichord
    return {"eta": eta, "h": h / ref, "theta": th / ref}
