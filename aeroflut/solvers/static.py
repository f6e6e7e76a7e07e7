"""Static aeroelastic response to a rigid angle of attack (docs/theory.md section 6.5,
"D^ Y = B").

The wing is held at a rigid angle of attack ``alpha`` in the streamwise plane, i.e.
``alpha_n = alpha / cos(Lambda)`` in the normal section, at free-stream speed V
(``q_n = rho (V cos Lambda)^2 / 2``). The static strip loads (docs/theory.md section
4.3, as generalised by Yates in section 4.4: `aero.static_load_rows`) with the rigid angle
added to the twist,

    L = q_n c c_l_alpha [alpha_n + theta - tan L h_y + b (x_w - a) tan L theta_y]
    T = (a - a_c) b L - 2 pi x_w q_n b^3 tan L theta_y,

(2 pi, a_c = -1/2, x_w = 1/2 by default; with Prandtl-Glauert, c_l_alpha at the normal
Mach number of V),

turn the divergence operator ``Y' = A(q_n) Y`` (`divergence.static_operator`) into the
forced system ``Y' = A(q_n) Y + f``; ``f`` sits in the equilibrium rows
(``N' = -L_rigid``, ``T' = -T_rigid``) and is the theta column of `aero.static_load_rows`
times ``alpha_n`` (a rigid ``alpha_n`` acts like a uniform theta).

Exact solution, no mesh: with ``Z = [Y~; 1]`` the system is homogeneous,
``Z' = [[A~, f~], [0, 0]] Z``, with root displacements 0, tip forces 0 and last entry 1
(it is constant, so it is imposed at the tip). The solution is written in the same scaled
exponential basis as the determinant (`determinant.schur_path`: growing invariant block
referred to the tip, moderate and decaying ones to the root), so every factor is bounded
by one and the answer stays exact for stiff transverse shear (R -> 0+) as well as R = 1000,
and for a vanishing warping stiffness (the warping pair split off, `numerics.stiff`).
The boundary-condition matrix of that basis is the one whose determinant vanishes at
divergence; the response is finite below it and grows like ``1 / (1 - q_n / q_nD)`` near it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..aero.theory import AerodynamicTheory, require_local
from ..errors import ConfigError, SolverError
from ..io.problem import Problem
from ..io.quantities import units_for
from ..limits import MAX_STATIONS
from ..model.atmosphere import equivalent_airspeed
from ..model.flight import dynamic_pressures
from ..model.operator import OperatorFactory
from ..model.pieces import section_at
from ..model.span import SpanFactory, operator_factory, static_strip_rows, strip_data
from ..numerics.chain_solutions import solve
from ..numerics.determinant import schur_path
from ..numerics.piecewise import Layout
from .divergence import divergence, static_operator
from .matched import at_speed

#: condition number of the boundary-condition matrix above which it counts as singular
COND_SINGULAR = 1e13

#: units of the spanwise arrays and totals (CSV header, JSON)
STATIC_UNITS = {
    "eta": "-",
    "y": "m",
    "h": "m",
    "theta": "rad",
    "lift": "N/m",
    "torque": "N m/m",
    "shear_force": "N",
    "bending_moment": "N m",
    "twisting_moment": "N m",
    "lift_total": "N",
    "rigid_lift": "N",
    "root_bending_moment": "N m",
    "root_torque": "N m",
    "lift_effectiveness": "-",
    "tip_deflection": "m",
    "tip_twist": "rad",
}

_SPAN = ("eta", "y", "h", "theta", "lift", "torque", "shear_force", "bending_moment",
         "twisting_moment")
_TOTALS = ("lift", "rigid_lift", "root_bending_moment", "root_torque", "lift_effectiveness",
           "tip_deflection", "tip_twist")


@dataclass(frozen=True, eq=False)
class StaticResult:
    """Static aeroelastic response of `static_response` (docs/theory.md section 6.5).

    Flight condition:
      speed : free-stream speed V [m/s];  alpha : streamwise rigid angle of attack [rad]
      alpha_n : normal-section angle alpha / cos(Lambda) [rad]
      dynamic_pressure : q = rho V^2 / 2 [Pa];  normal_dynamic_pressure : q_n [Pa]
      mach : free-stream Mach number V / a [-];  eas : equivalent airspeed
        V (rho / rho_0)^(1/2) [m/s]
    Along the span (arrays of len(eta)):
      eta : y / l [-];  y : [m] along the reference axis
      h : plunge of the pitch axis, up positive [m];  theta : elastic twist, nose-up [rad]
      lift : total lift per unit span (rigid + elastic) [N/m]
      torque : aerodynamic torque per unit span about the pitch axis, nose-up [N m/m]
      shear_force : N(y), the lift outboard of y [N]
      bending_moment : -M_b(y), moment of the outboard lift about y, positive up [N m]
      twisting_moment : T(y), torque carried by the section, nose-up [N m]
    Totals:
      lift_total : integral of lift = N(0) [N]
      rigid_lift : q_n c c_la alpha_n l [N] (c_la: aero.lift_slope)
      root_bending_moment : integral of lift * y = -M_b(0) [N m]
      root_torque : integral of torque = T(0) [N m]
      lift_effectiveness : lift_total / rigid_lift [-]
    Diagnostics:
      divergence_speed : free-stream divergence speed [m/s] (None: none in the range)
      condition : 2-norm condition number of the boundary-condition matrix [-]
      n_det : determinant evaluations spent on the divergence check [-]
      status : "ok", or "above_divergence" when V >= V_D (the linear answer is then
        mathematically exact but not a physical equilibrium);  message : text
      success : the response was solved (always: a singular system raises SolverError)
      verified : V is certified below the divergence speed (checked, ``status`` "ok" and
        `DivergenceResult.verified`);  reason : why not ("" when it is)
    """

    speed: float
    alpha: float
    alpha_n: float
    dynamic_pressure: float
    normal_dynamic_pressure: float
    mach: float
    eas: float
    eta: np.ndarray
    y: np.ndarray
    h: np.ndarray
    theta: np.ndarray
    lift: np.ndarray
    torque: np.ndarray
    shear_force: np.ndarray
    bending_moment: np.ndarray
    twisting_moment: np.ndarray
    lift_total: float
    rigid_lift: float
    root_bending_moment: float
    root_torque: float
    lift_effectiveness: float
    divergence_speed: float | None
    condition: float
    n_det: int
    status: str = "ok"
    message: str = ""
    success: bool = True
    verified: bool = False
    reason: str = ""

    @property
    def tip_deflection(self) -> float:
        """h at the tip [m]."""
        return float(self.h[-1])

    @property
    def tip_twist(self) -> float:
        """theta at the tip [rad]."""
        return float(self.theta[-1])

    def span_table(self) -> dict[str, np.ndarray]:
        """The spanwise arrays by name (see `STATIC_UNITS`)."""
        return {k: getattr(self, k) for k in _SPAN}

    def to_dict(self) -> dict:
        """The JSON document: ``"units"`` of the top-level numbers and of the spanwise
        arrays; ``"totals"`` carries its own."""
        doc = {
            "speed": self.speed,
            "alpha": self.alpha,
            "alpha_deg": math.degrees(self.alpha),
            "alpha_n": self.alpha_n,
            "dynamic_pressure": self.dynamic_pressure,
            "normal_dynamic_pressure": self.normal_dynamic_pressure,
            "mach": self.mach,
            "eas": self.eas,
            "totals": {
                "lift": self.lift_total,
                "rigid_lift": self.rigid_lift,
                "root_bending_moment": self.root_bending_moment,
                "root_torque": self.root_torque,
                "lift_effectiveness": self.lift_effectiveness,
                "tip_deflection": self.tip_deflection,
                "tip_twist": self.tip_twist,
                "units": {k: STATIC_UNITS[f"{k}_total" if k == "lift" else k] for k in _TOTALS},
            },
            "span": {k: v.tolist() for k, v in self.span_table().items()},
            "divergence_speed": self.divergence_speed,
            "status": self.status,
            "message": self.message,
            "verified": self.verified,
            "reason": self.reason or None,
            "condition": self.condition,
            "n_det": self.n_det,
        }
        return {**doc, "units": {**units_for(doc), **{k: STATIC_UNITS[k] for k in _SPAN}}}


def static_response(problem: Problem, speed: float, alpha: float, *, n_points: int = 41,
                    check_divergence: bool = True) -> StaticResult:
    """Exact static response of the cantilever to a rigid angle of attack (docs/theory.md
    section 6.5).

    problem : the wing in its flight condition, with a local theory;  speed : free-stream
    V [m/s] > 0;  alpha : streamwise rigid angle of
    attack [rad] (alpha_n = alpha / cos(Lambda) in the normal section);
    n_points : spanwise stations, uniform in eta [-];  check_divergence : also compute the
    divergence speed (`aeroflut.divergence`) to flag V >= V_D.

    Raises ConfigError for bad arguments and SolverError if V is (numerically) exactly the
    divergence speed, where the static matrix is singular.
    """
    require_local(problem.theory, "the static response")
    wing, flight = problem.wing, problem.flight
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise ConfigError("speed", speed, "must be a finite number > 0 m/s")
    if not (isinstance(alpha, (int, float)) and math.isfinite(alpha)
            and abs(alpha) < math.pi / 2):
        raise ConfigError("alpha", alpha, "must be a finite angle in (-pi/2, pi/2) rad (the "
                          "API takes radians; the CLI's --alpha takes degrees)")
    if isinstance(n_points, bool) or not isinstance(n_points, int) \
            or not 2 <= n_points <= MAX_STATIONS:
        raise ConfigError("n_points", n_points, f"must be an integer in [2, {MAX_STATIONS}]")
    speed, alpha = float(speed), float(alpha)
    cosl = math.cos(wing.sweep)
    problem = at_speed(problem, speed)  # the lift-curve slope of this speed's Mach number
    alpha_n = alpha / cosl
    q, qn = dynamic_pressures(flight.density, speed, wing.sweep)
    l = wing.semispan

    op = static_operator(problem)
    factory = operator_factory(wing, problem.analysis.n_modes)
    nd = op.n_disp
    eta = np.linspace(0.0, 1.0, n_points)
    if op.layout is None:  # one exponential: the scaled basis; else the chain's matrix
        Y, condition, observe, rows = _uniform_solution(factory, problem.theory, op, qn,
                                                        alpha_n, eta)
        rigid = qn * rows[:, 1] * alpha_n
        rigid_lift = float(rigid[0] * l)
        w = observe @ Y  # [h, theta, h_y, theta_y] in SI
        loads = qn * rows @ w + rigid[:, None]  # [L, T] per unit span, rigid part included
    else:
        Y, condition, observe, rows, rigid_lift = _span_solution(factory, problem.theory, op,
                                                                 qn, alpha_n, eta)
        w = np.einsum("ers,se->re", observe, Y)
        loads = qn * np.einsum("ers,se->re", rows, w) + qn * rows[:, :, 1].T * alpha_n
    if not condition < COND_SINGULAR:
        raise SolverError(f"the static matrix is singular at V = {speed:g} m/s "
                          f"(cond {condition:.3g}): this is the divergence speed")
    forces = op.scale[nd:, None] * Y[nd:]  # N, T, M_b (, B_w) in SI

    vd, n_det, status, message, verified = None, 0, "ok", "", False
    reason = "the divergence speed was not checked (check_divergence=False)"
    if check_divergence:
        div = divergence(problem)
        vd, n_det, verified = div.speed, div.n_det, div.verified
        reason = "" if div.verified else f"the divergence search: {div.reason}"
        if vd is None:
            message = f"no divergence ({div.message}); the response is subcritical"
        elif speed >= vd:
            status, verified = "above_divergence", False
            reason = "V is at or above the divergence speed"
            message = (f"V = {speed:g} m/s is at or above the divergence speed "
                       f"{vd:.4f} m/s: the linear static response is not a physical "
                       "equilibrium")
        else:
            message = f"subcritical: V / V_D = {speed / vd:.4f} (V_D = {vd:.4f} m/s)"

    return StaticResult(
        speed=speed,
        alpha=alpha,
        alpha_n=alpha_n,
        dynamic_pressure=q,
        normal_dynamic_pressure=qn,
        mach=float(flight.mach(speed)),
        eas=float(equivalent_airspeed(speed, flight.density)),
        eta=eta,
        y=eta * l,
        h=w[0],
        theta=w[1],
        lift=loads[0],
        torque=loads[1],
        shear_force=forces[0],
        bending_moment=-forces[2],
        twisting_moment=forces[1],
        lift_total=float(forces[0, 0]),
        rigid_lift=rigid_lift,
        root_bending_moment=float(-forces[2, 0]),
        root_torque=float(forces[1, 0]),
        lift_effectiveness=float(forces[0, 0] / rigid_lift) if rigid_lift else 1.0,
        divergence_speed=vd,
        condition=condition,
        n_det=n_det,
        status=status,
        message=message,
        verified=verified,
        reason=reason,
    )


def _forcing(rows: np.ndarray, qn: float, alpha_n: float, scale: np.ndarray,
             length: float) -> np.ndarray:
    """The forcing column f~ = l S^-1 f of the rigid loads of load rows (..., 2, 4): the
    rigid ``[L, T] = q_n rows[:, 1] alpha_n`` enters ``N' = -L``, ``T' = -T``."""
    n, nd = len(scale), len(scale) // 2
    f = np.zeros((*rows.shape[:-2], n))
    f[..., nd:nd + 2] = -qn * rows[..., 1] * alpha_n
    return length * f / scale


def _uniform_solution(factory, theory: AerodynamicTheory, op, qn: float, alpha_n: float,
                      eta: np.ndarray):
    """(Y~ (n, len(eta)), condition, observe, load rows) of the uniform cantilever: the
    scaled basis of the augmented system (module docstring)."""
    wing = factory.wing
    n, nd = op.A0.shape[0], op.n_disp
    rows = factory.static_rows(theory)  # (2, 4) per q_n
    # augmented homogeneous system Z = [Y~; 1]
    Aaug = np.zeros((n + 1, n + 1))
    Aaug[:n, :n] = op.matrix(qn)
    Aaug[:n, n] = _forcing(rows, qn, alpha_n, op.scale, wing.semispan)
    # boundary rows of the scaled basis: root displacements, tip forces and tip Z_n = 1
    basis = schur_path(Aaug, nd, op.stiff)
    M = basis.M
    condition = float(np.linalg.cond(M))
    if not condition < COND_SINGULAR:
        return None, condition, op.observe, rows
    rhs = np.zeros(n + 1)
    rhs[-1] = 1.0
    c = np.linalg.solve(M, rhs)
    Y = basis.solution(c, eta)[:n].real  # Y~ (n, n_points)
    return Y, condition, op.observe, rows


def _span_solution(factory: SpanFactory, theory: AerodynamicTheory, op, qn: float,
                   alpha_n: float, eta: np.ndarray):
    """(Y~, condition, observe (len(eta), 4, n), load rows (len(eta), 2, 4), rigid lift [N])
    of a span-varying wing: the augmented system of every node matrix (the rigid loads of
    its section), solved on the chain's scaled banded matrix (`numerics.chain_solutions.solve`)."""
    wing = factory.wing
    n, nd, layout = op.A0.shape[-1], op.n_disp, op.layout
    node_rows = factory.static_rows(theory)
    A = np.zeros((len(factory.nodes), n + 1, n + 1))
    A[:, :n, :n] = op.matrix(qn)
    A[:, :n, n] = factory.weight[:, None] * _forcing(node_rows, qn, alpha_n, op.scale,
                                                     wing.semispan)
    root = np.zeros((n + 1, nd + 1))
    root[:n, :nd], root[n, nd] = layout.root, 1.0
    augmented = Layout(kinds=layout.kinds, ends=layout.ends, root=root,
                       tip=np.append(layout.tip, n))
    rhs = np.zeros(nd + 1)
    rhs[-1] = 1.0
    Y, condition = solve(A, augmented, rhs, eta)
    sections = [section_at(wing, e * wing.semispan) for e in eta]
    observe = np.array([OperatorFactory(s, scale=op.scale).observe for s in sections])
    rows = static_strip_rows(theory, wing, np.array([strip_data(s) for s in sections]))
    rigid_lift = float(factory.quadrature() @ (qn * node_rows[:, 0, 1] * alpha_n))
    return Y[:n].real, condition, observe, rows, rigid_lift
