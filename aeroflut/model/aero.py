"""Aerodynamics: Theodorsen strip theory with Barmby's sweep terms (docs/theory.md section 4),
generalised as in Yates' modified strip analysis.

All loads are per unit span along the reference axis, in the wing's normal-section frame:
lift `L` up positive [N/m], torque `T` about the pitch axis nose-up positive [N m / m].
The harmonic loads are written as the *aerodynamic mass operator*
``L = omega^2 * (row_L . w)``, ``T = omega^2 * (row_T . w)`` acting on
``w = [h, theta, h_y, theta_y]`` so that they add to the inertia of the wing
(``-omega^2 (M + A(k))``) and stay linear in ``omega^2`` at fixed reduced frequency.

Modified strip analysis (Yates, NACA RM L57L10, 1958; J. Aircraft 3 (1966) 25-29; NASA
program LAR-10199): the section lift-curve slope ``c_l_alpha`` and aerodynamic centre
``a_c`` (semichords aft of midchord) replace Barmby's 2 pi and quarter chord (-1/2). As
LAR-10199 computes its loads, with ``r = c_l_alpha / (2 pi)``:

* the circulatory lift is ``c_l_alpha rho V_n b C{Q}`` (2 pi -> c_l_alpha) and acts at
  a_c: its moment arm about the pitch axis is ``(a - a_c) b`` (was ``(1/2 + a) b``);
* the downwash point of Q, Barmby's three-quarter chord ``x = b/2``, moves to
  ``x_w = (a_c + r) b`` (a_c plus r semichords; LAR-10199's ``c_l_alpha/2pi + a_c``):
  the quarter-chord-to-three-quarter-chord distance scales with r, so that the lift due
  to pitch rate keeps its thin-airfoil share of the steady lift, and x_w tends to a_c
  (where piston theory puts it) as c_l_alpha falls at high Mach number;
* LAR-10199 moves the three-quarter-chord point in the two pitch-rate couples of the
  torque as well: ``-V_n b (1/2 - a) theta_dot -> -V_n b (a_c + r - a) theta_dot`` and
  ``-1/2 V_n V_s b theta_y -> -(a_c + r) V_n V_s b theta_y``; aeroflut follows the
  program. Every other apparent-mass term is Theodorsen's and Barmby's, unchanged.

With the defaults (c_l_alpha = 2 pi, a_c = -1/2: r = 1, x_w = b/2) every coefficient is
Barmby's to the last bit.
"""

from __future__ import annotations

import numpy as np

#: lift-curve slope of the thin airfoil in incompressible flow, 2 pi [1/rad]
THIN_AIRFOIL_LIFT_SLOPE = 2 * np.pi
#: the quarter chord, the thin airfoil's aerodynamic centre [semichords aft of midchord]
QUARTER_CHORD = -0.5
#: compressibility corrections of the lift-curve slope (``aero.compressibility``)
COMPRESSIBILITY = ("none", "prandtl-glauert")
#: above this free-stream Mach number incompressible strip theory is out of its range [-]
#: (the Prandtl-Glauert factor 1/(1 - M^2)^(1/2) is 1.155 there: the lift-curve slope
#: would be 13 % low; a warning is printed, the number is still reported)
INCOMPRESSIBLE_MACH_MAX = 0.5
#: above this normal Mach number the Prandtl-Glauert correction itself is out of its
#: range (transonic flow: shocks, no linear theory) [-]
PRANDTL_GLAUERT_MACH_MAX = 0.7

def theodorsen(k: float | np.ndarray) -> complex | np.ndarray:
    """Theodorsen's function C(k) = H1(k) / (H1(k) + i H0(k)) [-] (docs/theory.md section 4.2).

    Hankel functions of the second kind, for real ``k > 0``: ``H_n = J_n - i Y_n`` from
    the real-argument Bessel functions of orders 0 and 1 (a sixth of the cost of the
    complex-argument ``hankel2``; C the same to 2e-15 for k <= 50, 3e-14 up to k = 1e3,
    where the real functions' asymptotic forms round more). ``C -> 1`` as ``k -> 0``
    and ``C -> 1/2`` as ``k -> inf``.
    """
    from scipy.special import j0, j1, y0, y1  # here: a config is read without SciPy

    h1 = j1(k) - 1j * y1(k)
    h0 = j0(k) - 1j * y0(k)
    return h1 / (h1 + 1j * h0)


def section_lift_slope(lift_slope: float, normal_mach: float,
                       compressibility: str = "none") -> float:
    """The lift-curve slope c_l_alpha [1/rad] at normal Mach number M_n [-].

    ``"none"``: ``lift_slope`` itself; ``"prandtl-glauert"``:
    ``lift_slope / (1 - M_n^2)^(1/2)`` (M_n < 1), ``lift_slope`` the value at M = 0.
    """
    if compressibility == "none":
        return lift_slope
    if compressibility != "prandtl-glauert":
        raise ValueError(f"compressibility {compressibility!r}: one of {COMPRESSIBILITY}")
    if not 0 <= normal_mach < 1:
        raise ValueError(f"Prandtl-Glauert needs 0 <= M_n < 1, not {normal_mach!r}")
    return lift_slope / np.sqrt(1 - normal_mach**2)


def compressibility_warning(mach: float, normal_mach: float, compressibility: str) -> str:
    """One line if a critical speed at free-stream Mach ``mach`` (normal Mach
    ``normal_mach``) lies outside the range of the strip theory used, else ""."""
    if compressibility == "none" and mach > INCOMPRESSIBLE_MACH_MAX:
        return (f"Mach {mach:.3g} > {INCOMPRESSIBLE_MACH_MAX}: outside the range of "
                "incompressible strip theory (aero.compressibility: prandtl-glauert "
                "corrects the lift-curve slope)")
    if compressibility == "prandtl-glauert" and normal_mach > PRANDTL_GLAUERT_MACH_MAX:
        return (f"normal Mach {normal_mach:.3g} > {PRANDTL_GLAUERT_MACH_MAX}: transonic, "
                "outside the range of the Prandtl-Glauert correction")
    return ""


def strip_coefficients(k: complex, a: float, lift_slope: float = THIN_AIRFOIL_LIFT_SLOPE,
                       aerodynamic_center: float = QUARTER_CHORD,
                       lift_deficiency=theodorsen) -> dict[str, complex]:
    """The eight nondimensional coefficients of docs/theory.md section 4.2 at reduced frequency k,
    generalised to lift-curve slope c_l_alpha [1/rad] and aerodynamic centre a_c [-]
    (Yates, module docstring). With ``r = c_l_alpha / 2 pi``, ``x_w = a_c + r`` (the
    downwash point), ``d = x_w - a`` and ``e = a - a_c``::

        lh  = 1 - 2 r i C/k             lt  = a + i/k + 2 r C/k^2 + 2 r i d C/k
        mh  = a - 2 r i e C/k           mt  = 1/8 + a^2 - i d/k + 2 r e C/k^2
                                              + 2 r i e d C/k
                                        ltp = -i a + 2 r d C/k
                                        mtp = -x_w/k - i (1/8 + a^2) + 2 r e d C/k

    (r = 1, d = 1/2 - a, e = 1/2 + a, x_w = 1/2: those of section 4.2). ``lh, lt, mh, mt`` are
    Theodorsen's; ``ltp, mtp`` multiply ``(tan L / k) b theta_y``. ``lift_deficiency``:
    C(k) [-] of the circulatory lift, `theodorsen` (1 in quasi-steady strip theory).
    """
    c = lift_deficiency(k)
    r = lift_slope / THIN_AIRFOIL_LIFT_SLOPE
    xw = aerodynamic_center + r
    d = xw - a
    e = a - aerodynamic_center
    # e d expanded so that the defaults give 1/4 - a^2 bit for bit (2 a_c + r = 0 there)
    ed = a * (2 * aerodynamic_center + r) - a**2 - aerodynamic_center * xw
    return {
        "lh": 1 - 2j * r * c / k,
        "lt": a + 1j / k + 2 * r * c / k**2 + 2j * r * c * d / k,
        "mh": a - 2j * r * e * c / k,
        "mt": 1 / 8 + a**2 - 1j * d / k + 2 * r * e * c / k**2 + 2j * r * ed * c / k,
        "ltp": -1j * a + 2 * r * c * d / k,
        "mtp": -xw / k - 1j * (1 / 8 + a**2) + 2 * r * ed * c / k,
    }


def harmonic_load_rows(
    k: complex, semichord: float, a: float, sweep: float, density: float,
    lift_slope: float = THIN_AIRFOIL_LIFT_SLOPE, aerodynamic_center: float = QUARTER_CHORD,
    lift_deficiency=theodorsen,
) -> np.ndarray:
    """Aerodynamic mass operator at fixed reduced frequency (docs/theory.md sections 4.2 and
    4.4).

    Returns a complex (2, 4) array ``Ma`` such that the harmonic loads are
    ``[L, T] = omega^2 * Ma @ [h, theta, h_y, theta_y]`` with h [m], theta [rad],
    h_y [-], theta_y [rad/m]; ``Ma`` rows in [kg/m, kg m/m] per unit of the unknowns.

    Parameters: k [-], semichord b [m], a [-] (pitch axis aft of midchord in semichords),
    sweep Lambda [rad], density rho [kg/m^3], lift_slope c_l_alpha [1/rad],
    aerodynamic_center a_c [-] (semichords aft of midchord), lift_deficiency C(k):
    `strip_coefficients`.
    """
    b = semichord
    s = strip_coefficients(k, a, lift_slope, aerodynamic_center, lift_deficiency)
    t = np.tan(sweep) / k
    q = np.pi * density * b**3  # L = q omega^2 [...]; T = q b omega^2 [...]
    row_l = q * np.array([s["lh"] / b, s["lt"], -1j * t * s["lh"], t * b * s["ltp"]])
    row_t = q * b * np.array([s["mh"] / b, s["mt"], -1j * t * s["mh"], t * b * s["mtp"]])
    return np.array([row_l, row_t], dtype=complex)


def static_load_rows(semichord, a, sweep: float,
                     lift_slope=THIN_AIRFOIL_LIFT_SLOPE,
                     aerodynamic_center=QUARTER_CHORD) -> np.ndarray:
    """Static (steady, omega = 0, C = 1) loads per unit normal dynamic pressure (section 4).

    Returns a real (2, 4, ...) array ``Ms`` (semichord, a, lift_slope and
    aerodynamic_center broadcast: one strip of numbers, or a stack of strips) with
    ``[L, T] = q_n * Ms @ [h, theta, h_y, theta_y]``
    where ``q_n = rho V_n^2 / 2`` [Pa]; lift-curve slope c_l_alpha, aerodynamic centre a_c,
    downwash point ``x_w = a_c + c_l_alpha / 2 pi`` [semichords] (Yates, module docstring):
    ``L = q_n c c_l_alpha [theta - tan L h_y + b (x_w - a) tan L theta_y]``,
    ``T = (a - a_c) b L - 2 pi x_w q_n b^3 tan L theta_y`` (the k -> 0 limit of
    `harmonic_load_rows`; docs/theory.md section 4.3's with 2 pi, -1/2).
    """
    b = semichord
    t = np.tan(sweep)
    xw = aerodynamic_center + lift_slope / THIN_AIRFOIL_LIFT_SLOPE
    shape = np.broadcast(b, a, lift_slope, aerodynamic_center).shape
    zero = np.zeros(shape)

    def full(x):  # an entry over every strip, its bits kept
        return np.broadcast_to(x, shape)

    row_l = 2 * lift_slope * b * np.array([zero, full(1.0), full(-t), full(b * (xw - a) * t)])
    row_t = (a - aerodynamic_center) * b * row_l \
        + np.array([zero, zero, zero, full(-2 * np.pi * xw * b**3 * t)])
    return np.array([row_l, row_t])
