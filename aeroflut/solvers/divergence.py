"""Divergence: the smallest positive root of the static determinant (docs/theory.md
section 6.4).

At omega = 0 the loads are the static strip loads (lift-curve slope c_la, 2 pi by
default, docs/theory.md section 4.3), ``A(q_n) = A0 + q_n A1`` is real, and so is
``det D(q_n)``. The search scans ``lambda_div = Qn^(1/2) / cos(Lambda)`` upward and
refines the first sign change with a bracketing secant (Anderson-Bjorck, to 4 eps as
Brent's method).

A scan sees sign changes only: two roots within one step (a close pair just before the
fold where back-swept divergence disappears), or a root below the scan, would be
skipped. So the result is certified by the argument principle, as the natural
frequencies are: ``F(lambda) = det D(q_n(lambda))`` is entire in lambda (``expm`` of an
operator affine in ``q_n``, and ``q_n`` is a polynomial in lambda) and real on the real
axis, but not self-adjoint: its non-real zeros come in conjugate pairs (at the fold two
real roots merge into one). The zeros inside an ellipse around ``[0, lambda_reported]``
are counted (`roots.first_real_root`); one is the reported root, certified first; more
are resolved by bisection on counts into real roots (the lowest is then reported) and
complex pairs (no divergence). Where the counts cannot be resolved the result says so
(``verified=False``, with the reason). A wing whose determinant has no real root up to
``lambda_div_max`` (typically back-swept) is free of divergence in that range: a status,
not an error.

A sweep continues its points (`divergence`'s ``guess``, a predicted lambda_div): the two
scan points around the prediction are evaluated; where F changes sign between them the
certificate's count over the ellipse of [0, end] (the same contour as the scan's) is
taken at once, the bracket's root divided out and the growth fitted through F at 0 and
at the bracket's ends (`_continued_root`). No zero left proves that this bracket holds the first
real root, so the scan would have found the same bracket: the root, refined from the
same bracket and end values, has the same bits as the scan's. Any other count, or no
sign change, falls back to the scan.

The root and its certificate are kept by the determinant's function (`caches.DIVERGENCE`:
the static operator's bytes, the map lambda -> q_n and the scan points): a point whose F
is bit for bit one already solved and certified (a sweep over the inertia, the density,
the structural damping: none enters the static problem) takes the same certificate of the
same function, and costs no determinant; its speed, Mach number and EAS are its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..aero.theory import require_local
from ..caches import DIVERGENCE, memoized
from ..io.problem import Problem
from ..io.quantities import with_units
from ..model.atmosphere import equivalent_airspeed
from ..model.operator import Operator
from ..model.span import operator_factory
from ..model.wing import Wing
from ..numerics.counts import count_zeros_deflated, deflation_log, real_sign
from ..numerics.determinant import Determinant
from ..numerics.roots import bracketed_real_roots, first_real_root
from .matched import matched_point

#: the standard lambda_div grid (`_lambda_grid`): from GRID_START in steps of GRID_STEP
#: (relative), at least GRID_MIN_STEP [-]
GRID_START, GRID_STEP, GRID_MIN_STEP = 1e-3, 0.04, 0.02
#: the scan starts at SCAN_START min(1, lambda_t) (`torsion_scale`): below it the
#: certificate's count finds any root [-]
SCAN_START = 0.5
#: lambda_div points per scan block (one batched determinant call) [-]
SCAN_BLOCK = 16
#: height / length of the certificate's ellipses: thin, so that complex pairs away from
#: the real axis stay outside and the exponential factor of a stiff operator turns
#: little across it [-]
CERTIFICATE_ASPECT = 0.1
#: the least distance from the reported root to the certificate contour's end, in scan
#: steps [-]
CERTIFICATE_CLEARANCE = 0.25
#: scan intervals tried on each side of the predicted one by a continued search [-]
CONTINUE_REACH = 1


@dataclass(frozen=True)
class DivergenceResult:
    """Result of `divergence` (None fields when the wing does not diverge in the range).

    speed : free-stream divergence speed [m/s]
    dynamic_pressure : free-stream q = rho V^2 / 2 [Pa]
    normal_dynamic_pressure : q_n = q cos^2(Lambda) [Pa]
    Qn : q_n c l^3 / C_kk [-];  lambda_div : Qn^(1/2) / cos(Lambda) [-]
    n_det : determinant evaluations [-];  lambda_div_max : the end of the search [-]
    message : why there is no divergence, and why it is not verified ("" otherwise)
    success : the search ran to its end (divergence found or none up to lambda_div_max)
    verified : the argument principle shows that the static determinant has no real root
    below the one reported (none up to lambda_div_max when there is no divergence)
    mach : free-stream Mach number V/a [-];  eas : equivalent airspeed [m/s]
    problem : the problem solved;  reason : why it is not verified ("" when it is)
    """

    speed: float | None
    dynamic_pressure: float | None
    normal_dynamic_pressure: float | None
    Qn: float | None
    lambda_div: float | None
    n_det: int
    lambda_div_max: float
    message: str = ""
    success: bool = True
    verified: bool = False
    mach: float | None = None
    eas: float | None = None
    problem: Problem | None = field(default=None, repr=False, compare=False)
    reason: str = ""
    #: derived (`results.Result`): "ok", or "no_divergence"
    status: str = field(init=False, default="ok", repr=False)

    def __post_init__(self):
        object.__setattr__(self, "status",
                           "ok" if self.speed is not None else "no_divergence")

    @property
    def no_divergence_below(self) -> float | None:
        """The free-stream speed at the end of the search, lambda_div = lambda_div_max
        [m/s]: below it there is no divergence (None when divergence was found)."""
        if self.speed is not None or self.problem is None:
            return None
        return speed_limit(self.problem, self.lambda_div_max)

    @property
    def warning(self) -> str:
        """One line if the divergence speed lies outside the range of the theory's loads
        (its ``mach_warning``), else ""."""
        if self.speed is None or self.problem is None:
            return ""
        return self.problem.theory.mach_warning(self.mach, self.problem.wing.sweep)

    def to_dict(self) -> dict:
        cond = {} if self.problem is None else self.problem.conditions()
        if self.speed is None:
            return with_units({"divergence": None, "warning": None, **cond,
                               "no_divergence_below": self.no_divergence_below,
                               "lambda_div_max": self.lambda_div_max,
                               "message": self.message, "n_det": self.n_det,
                               "verified": self.verified, "reason": self.reason or None})
        return with_units({
            "divergence": {
                "speed": self.speed,
                "dynamic_pressure": self.dynamic_pressure,
                "normal_dynamic_pressure": self.normal_dynamic_pressure,
                "Qn": self.Qn,
                "lambda_div": self.lambda_div,
                "mach": self.mach,
                "eas": self.eas,
            },
            "warning": self.warning or None,
            **cond,
            "n_det": self.n_det,
            "message": self.message,
            "verified": self.verified,
            "reason": self.reason or None,
        })


def static_operator(problem: Problem) -> Operator:
    """``A(q_n)`` of the static aeroelastic problem (docs/theory.md sections 4.3 and 6.4):
    the wing's structure with the static rows of the problem's (local) theory."""
    factory = operator_factory(problem.wing, problem.analysis.n_modes)
    return factory(factory.static_rows(problem.theory))


def divergence_speed(problem: Problem, qn):
    """Free-stream speed V = (2 q_n / rho)^(1/2) / cos(Lambda) [m/s] at the normal dynamic
    pressure q_n = rho V_n^2 / 2 [Pa] (docs/theory.md section 6.4), via the free-stream q =
    q_n / cos^2(Lambda); rho the flight condition's density; arrays broadcast."""
    return np.sqrt(2 * (qn / np.cos(problem.wing.sweep) ** 2) / problem.flight.density)


def speed_limit(problem: Problem, lambda_div_max: float | None = None) -> float:
    """The divergence speed at the end of the search, lambda_div = lambda_div_max
    (default ``problem.analysis``) [m/s]: a wing without divergence in the searched range
    diverges above it, if at all."""
    lam = problem.analysis.lambda_div_max if lambda_div_max is None else lambda_div_max
    return float(divergence_speed(problem, _qn_from_lambda(problem.wing, lam)))


def _qn_terms(wing: Wing) -> tuple[float, float, float, float]:
    """(cos Lambda, C_kk [N m^2], c [m], l [m]): everything the map lambda -> q_n reads of
    a wing (`_qn_from_lambda`; part of `caches.DIVERGENCE`'s key)."""
    return (np.cos(wing.sweep), wing.stiffness.bending_stiffness, wing.chord,
            wing.semispan)


def _qn_from_lambda(wing: Wing, lam: np.ndarray) -> np.ndarray:
    cos, ckk, chord, l = _qn_terms(wing)
    return (lam * cos) ** 2 * ckk / (chord * l**3)


def torsion_scale(wing: Wing) -> float:
    """``lambda_t = (GJ_eff l / (C_kk c))^(1/2)`` [-]: the lambda_div of a torsional
    divergence up to a factor of order one (``Qn = (pi/8) GJ l / (C_kk e_ac)`` for the
    unswept classical wing, ``e_ac`` the offset of the aerodynamic centre, below ``c``).

    lambda_div is referred to the bending stiffness, so a wing soft in torsion for its
    aspect ratio (a short one: ``lambda_t ~ AR^(1/2)``) diverges at lambda_div << 1,
    where the standard grid's absolute steps would step over many roots at once."""
    st = wing.stiffness
    return float(np.sqrt(st.GJ_eff * wing.semispan / (st.bending_stiffness * wing.chord)))


@memoized(maxsize=8)
def _lambda_grid(lam_max: float) -> np.ndarray:
    """The standard lambda_div grid: steps of 4 % (at least 0.02) from 1e-3 up to lam_max."""
    lam = [GRID_START]
    while lam[-1] < lam_max:
        lam.append(min(lam[-1] + max(GRID_MIN_STEP, GRID_STEP * lam[-1]), lam_max))
    grid = np.array(lam)
    grid.setflags(write=False)
    return grid


def _scan_points(lam_max: float, lam_t: float) -> np.ndarray:
    """The lambda_div scanned: 0 (the certificate's end), then from ``SCAN_START min(1,
    lam_t)`` in relative steps of GRID_STEP up to where the standard grid's steps are
    relative too, then that grid (a wing with ``lam_t >= 1`` is scanned on the standard
    grid's own points)."""
    grid = _lambda_grid(lam_max)
    join = GRID_MIN_STEP / GRID_STEP  # where the standard steps become relative
    start = SCAN_START * min(1.0, lam_t)
    tail = grid[grid >= max(start, join)]
    n_low = int(np.ceil(np.log(tail[0] / start) / np.log1p(GRID_STEP))) if start < join else 0
    return np.concatenate([[0.0], start * (1 + GRID_STEP) ** np.arange(n_low), tail])


def _first_sign_change(F, lam: np.ndarray):
    """(i, L) with ``F(lam[i])``, ``F(lam[i+1])`` of opposite signs (or a zero) for the
    first such i, L the log values up to lam[i+1]; (None, L) when F keeps its sign. The
    points are evaluated in blocks of SCAN_BLOCK, so a low divergence costs few."""
    L = np.empty(0, dtype=complex)
    for start in range(0, len(lam), SCAN_BLOCK):
        L = np.concatenate([L, F(lam[start:start + SCAN_BLOCK])])
        lo = max(start - 1, 0)
        s = real_sign(L[lo:])
        hits = np.flatnonzero(s[:-1] * s[1:] <= 0)
        if hits.size:
            return lo + int(hits[0]), L
    return None, L


def _without_growth(F, lam: np.ndarray, L: np.ndarray, zeros=()):
    """``(G, G(lam))`` with ``G = log F - P``, P the real quadratic fitted to ``log |F(x) /
    prod_i (x - zeros_i)|`` at the scanned points ``lam`` (log values L; ``zeros``: real
    zeros of F already found): ``exp(P)`` is entire, positive on the real axis and never
    zero, so G has F's zeros and signs, while the exponential growth of a stiff operator
    (``log |F| ~ lambda^2`` where a first-order torsion term grows like q_n), which the
    contours would otherwise resolve point by point, is mostly divided out. With the
    zeros left out of the fit, the values next to one (a bracket's ends) do not bend P
    towards its logarithmic dip: ``G / prod_i (z - zeros_i)``, the function a deflated
    count follows, is then nearly flat."""
    dip = deflation_log(lam, zeros).real
    y = L.real - dip
    finite = np.isfinite(y)  # not a scan point exactly on a root
    if np.count_nonzero(finite) < 3:
        return F, L
    unit = lam[-1]  # lambda / unit in [0, 1]: the normal equations are well conditioned
    x = lam[finite] / unit
    V = np.stack([np.ones_like(x), x, x * x], axis=1)
    p0, p1, p2 = np.linalg.solve(V.T @ V, V.T @ y[finite])

    def P(lam_):  # the fitted quadratic growth
        return (p2 * (lam_ / unit) + p1) * (lam_ / unit) + p0

    def G(x):
        return F(x) - P(x)

    return G, L - P(lam)


def divergence(problem: Problem, *, lambda_div_max: float | None = None,
               guess: float | None = None) -> DivergenceResult:
    """Divergence dynamic pressure and speed of the problem's wing (docs/theory.md
    section 6.4).

    lambda_div_max : search limit on Qn^(1/2)/cos(Lambda) [-] (default from
    problem.analysis)
    guess : a predicted lambda_div [-] (a sweep's neighbours, extrapolated): tried first
        (`_continued_root`); the result is the same, only its cost changes

    With ``aero.compressibility: prandtl-glauert`` the divergence speed is matched
    (`solvers.matched`): the lift-curve slope is that of its own normal Mach number.
    """
    require_local(problem.theory, "divergence")
    lam_max = problem.analysis.lambda_div_max if lambda_div_max is None else lambda_div_max
    if not problem.theory.matched:
        return _divergence_at(problem, lam_max, guess)
    none = dict.fromkeys(("speed", "dynamic_pressure", "normal_dynamic_pressure", "Qn",
                          "lambda_div", "mach", "eas"))
    return matched_point(
        lambda p: _divergence_at(p, lam_max), lambda r: r.speed, problem,
        no_point=lambda r, why: replace(r, **none, success=False, message=why,
                                        verified=False, reason=why))


def _divergence_at(problem: Problem, lam_max: float, guess: float | None = None
                   ) -> DivergenceResult:
    """`divergence` with the static loads at the theory's fixed Mach number."""
    wing = problem.wing
    op = static_operator(problem)
    lam = _scan_points(lam_max, torsion_scale(wing))
    # F(lambda) is fixed by the static operator, the map lambda -> q_n and the scan: a
    # point whose F is bit for bit one already solved (a sweep over the inertia, the
    # density or the structural damping) takes its root and its certificate
    key = (op.A0.tobytes(), op.A1.tobytes(), op.n_disp, op.stiff,
           None if op.layout is None else op.layout.key(), lam.tobytes(), _qn_terms(wing))
    hit = DIVERGENCE.get(key)
    if hit is not None:
        return _divergence_result(problem, *hit, n_det=0, lam_max=lam_max)
    # the static operator is defective (zero eigenvalues), so the eigenvector basis would
    # hand every evaluation to the Schur path; the direct kernel is exact here to ~1e-15
    # in q_n (tests/validation) and falls back to the scaled basis where expm grows
    det = Determinant(op, direct=True)

    def F(lam):
        return det(_qn_from_lambda(wing, lam))

    found = None if guess is None else _continued_root(F, lam, guess)
    if found is not None:
        root, verified, reason = found, True, ""
    else:
        i, L = _first_sign_change(F, lam)
        if i is None:
            G, LG = _without_growth(F, lam, L)
            cert = first_real_root(G, 0.0, lam_max, samples=(lam, LG),
                                   aspect=CERTIFICATE_ASPECT)
        else:
            r = float(bracketed_real_roots(F, lam[i:i + 1], lam[i + 1:i + 2], L[i:i + 1],
                                           L[i + 1:i + 2])[0])
            G, LG = _without_growth(F, lam[:i + 2], L[:i + 2])
            cert = first_real_root(G, 0.0, _contour_end(lam, i, r), known=r,
                                   samples=(lam[:i + 2], LG), aspect=CERTIFICATE_ASPECT)
        root = None if cert.root is None else float(cert.root)
        verified, reason = cert.verified, cert.reason
    if verified:  # one not certified is solved again, as `modes` does
        DIVERGENCE.put(key, (root, verified, reason))
    return _divergence_result(problem, root, verified, reason, n_det=det.n_det,
                              lam_max=lam_max)


def _divergence_result(problem: Problem, root: float | None, verified: bool, reason: str,
                       *, n_det: int, lam_max: float) -> DivergenceResult:
    """The `DivergenceResult` of the first real root ``root`` of the static determinant
    (None: none up to lam_max) and its certificate (verified, reason)."""
    doubt = "" if verified else f" (not verified: {reason})"
    if root is None:
        v_max = speed_limit(problem, lam_max)
        return DivergenceResult(None, None, None, None, None, n_det, lam_max,
                                message=f"no divergence for lambda_div <= {lam_max:g}, "
                                f"i.e. below V = {v_max:.4g} m/s (analysis.lambda_div_max "
                                f"extends the search){doubt}", verified=verified,
                                reason=reason, problem=problem)
    qn = float(_qn_from_lambda(problem.wing, root))
    return divergence_point(problem, qn, root, n_det=n_det, lambda_div_max=lam_max,
                            message=doubt.strip(" ()"), verified=verified, reason=reason)


def _contour_end(lam: np.ndarray, i: int, r: float) -> float:
    """The end of the certificate's contour for the root r in the scan interval
    (lam[i], lam[i + 1]): the scan point above the root, unless the root is close to it
    (the contour would pass near the root): then half a step above the root [-]."""
    step = lam[i + 1] - lam[i]
    return float(lam[i + 1]) if lam[i + 1] - r > CERTIFICATE_CLEARANCE * step else r + step / 2


def _bracket_near(F, lam: np.ndarray, i: int) -> tuple[int, complex, complex] | None:
    """(j, F(lam[j]), F(lam[j + 1])) for the first scan interval with a sign change of F
    among (lam[i], lam[i + 1]) and, if that has none, CONTINUE_REACH intervals on each
    side (never below lam[2]); None where there is none, or where a value is not finite
    (a scan point on the root: the scan's own refinement handles it)."""
    lo, hi = max(i, 2), min(i + 1, len(lam) - 1)
    if hi - lo < 1:
        return None
    idx = np.arange(lo, hi + 1)
    L = F(lam[idx])
    for wide in (False, True):
        if wide:  # widen by CONTINUE_REACH intervals on each side
            a, b = max(lo - CONTINUE_REACH, 2), min(hi + CONTINUE_REACH, len(lam) - 1)
            more = np.concatenate([np.arange(a, lo), np.arange(hi + 1, b + 1)])
            if more.size == 0:
                return None
            L = np.concatenate([F(lam[np.arange(a, lo)]) if a < lo else L[:0], L,
                                F(lam[np.arange(hi + 1, b + 1)]) if b > hi else L[:0]])
            lo, hi = a, b
        s = real_sign(L)
        hits = np.flatnonzero(s[:-1] * s[1:] <= 0)
        if hits.size:
            j = lo + int(hits[0])
            la, lb = L[j - lo], L[j - lo + 1]
            if not (np.isfinite(la.real) and np.isfinite(lb.real)):
                return None
            return j, la, lb
    return None


def _continued_root(F, lam: np.ndarray, guess: float):
    """The first real root of F near the predicted lambda_div ``guess`` [-], certified,
    or None (the caller scans).

    The scan interval of the prediction, lam[i] <= guess < lam[i + 1], is evaluated,
    and if F keeps its sign across it, CONTINUE_REACH intervals on each side
    (`_bracket_near`): the first interval with a sign change (Fa Fb <= 0) is the
    bracket. The growth ``exp(P)`` of ``F / (x - r)``, r the bracket's root, is fitted
    (`_without_growth`) through F at 0 and at the bracket's ends, and the zeros of ``G =
    F / exp(P)`` inside the ellipse of [0, end] (`_contour_end`, as the scan's
    certificate) are counted with r divided out (`counts.count_zeros_deflated`; its first
    three points mostly suffice, as ``G / (z - r)`` is nearly flat): none left, r is the
    one zero there, so no real root lies below the bracket, the scan's first sign change
    is this bracket and its root, refined from the same ends
    (`roots.bracketed_real_roots`), has the same bits."""
    found = _bracket_near(F, lam, int(np.searchsorted(lam, guess, side="right")) - 1)
    if found is None:
        return None
    j, la, lb = found
    r = float(bracketed_real_roots(F, lam[j:j + 1], lam[j + 1:j + 2], [la], [lb])[0])
    pts = np.array([0.0, lam[j], lam[j + 1]])
    Lp = np.concatenate([F(pts[:1]), [la, lb]])
    G, LG = _without_growth(F, pts, Lp, zeros=[r])
    end = _contour_end(lam, j, r)
    l_end = LG[-1] if end == lam[j + 1] else G(np.array([end]))[0]
    if count_zeros_deflated(G, [r], 0.0, end, LG[0], l_end, aspect=CERTIFICATE_ASPECT) != 0:
        return None
    return r


def divergence_point(problem: Problem, qn: float, lambda_div: float, **fields) -> DivergenceResult:
    """The `DivergenceResult` of divergence at the normal dynamic pressure q_n [Pa], i.e.
    at lambda_div = Qn^(1/2) / cos(Lambda) [-] (both given: a search finds one of them),
    with its speed, q, Qn, Mach number and EAS; ``fields``: n_det, lambda_div_max and
    the verdict (message, verified, reason)."""
    wing = problem.wing
    speed = float(divergence_speed(problem, qn))
    return DivergenceResult(
        speed=speed,
        dynamic_pressure=qn / np.cos(wing.sweep) ** 2,
        normal_dynamic_pressure=qn,
        Qn=float(nondimensional_pressure(wing, qn)),
        lambda_div=lambda_div,
        mach=float(problem.flight.mach(speed)),
        eas=float(equivalent_airspeed(speed, problem.flight.density)),
        problem=problem,
        **fields,
    )


def nondimensional_pressure(wing: Wing, qn):
    """Qn = q_n c l^3 / C_kk [-] of the normal dynamic pressure q_n [Pa] (docs/theory.md
    section 6)."""
    return qn * wing.chord * wing.semispan**3 / wing.stiffness.bending_stiffness


def lambda_div_of(wing: Wing, qn):
    """lambda_div = Qn^(1/2) / cos(Lambda) [-] at the normal dynamic pressure q_n [Pa]:
    `_qn_from_lambda` inverted."""
    return np.sqrt(nondimensional_pressure(wing, qn)) / np.cos(wing.sweep)
