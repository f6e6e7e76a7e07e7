"""The text a command prints: the heading of a result (its flight condition), the tables
of flutter, divergence, modes, a section, a flight point, a comparison of theories and a
static response, and the sensitivities. Plain text, SI units named on every row;
computes nothing (the results carry every number)."""

from __future__ import annotations

import math


def condition(problem, flow: bool = True, *, title: bool = False) -> str:
    """The flight condition of a result's heading: sweep, altitude, rho and a (``flow``),
    g_s, c_l_alpha and a_c (when not thin-airfoil theory's), the theory (when not the
    default). ``title``: for a figure's title, in words and mathtext, without the flow."""
    from ..aero.theory import DEFAULT_THEORY
    from ..model.aero import QUARTER_CHORD, THIN_AIRFOIL_LIFT_SLOPE
    from ..model.atmosphere import A0

    wing, air, theory = problem.wing, problem.flight, problem.theory
    flow = flow and not title
    gs, cla_sym, ac_sym = (("$g_s$", r"$c_{l\alpha}$", "$a_c$") if title
                           else ("g_s", "c_l_alpha", "a_c"))
    parts = [f"sweep {math.degrees(wing.sweep):g}" + ("°" if title else " deg")]
    if flow and air.altitude is not None:
        parts.append(f"altitude {air.altitude:g} m (ISA)")
    if flow:
        parts.append(f"rho = {air.density:.6g} kg/m^3")
    if flow and (air.altitude is not None or air.speed_of_sound != A0):
        parts.append(f"a = {air.speed_of_sound:.6g} m/s")
    g = wing.structural_damping
    if isinstance(g, tuple):
        parts.append(f"{gs} = {', '.join(f'{x:g}' for x in g)} by mode")
    elif g:
        parts.append(f"{gs} = {g:g}")
    if theory.on_lattice:
        # on lattice boxes (a lifting surface, corrected strips): its boxes and Mach number
        how = "matched" if theory.matched else "fixed"
        pieces = f", {theory.pieces} pieces" if theory.local else ""
        parts.append(f"{theory.mesh} boxes{pieces}, M = {theory.mach:.4g} ({how})")
    elif theory.compressibility != "none" or theory.lift_slope != THIN_AIRFOIL_LIFT_SLOPE \
            or theory.aerodynamic_center != QUARTER_CHORD:
        at = f" at M = {theory.mach:.4g}" if theory.compressibility != "none" else ""
        cla = theory.section_lift_slope(wing.sweep)
        how = theory.compressibility
        if title:
            from .plots import report_text

            how = "incompressible" if how == "none" else report_text(how)
        parts.append(f"{cla_sym} = {cla:.5g}/rad{at}, {ac_sym} = "
                     f"{theory.aerodynamic_center:g}, {how}")
    if theory.name != DEFAULT_THEORY:
        parts.append(f"{theory.title} aerodynamics")
    return ", ".join(parts)


def speed_rows(res, q: str = "q") -> list[tuple[str, str, str]]:
    """The `table` rows of the flight condition at a result's speed: Mach number, EAS,
    the dynamic pressure (named ``q``) and the normal one."""
    return [("Mach number", f"{res.mach:.4f}", "-"),
            ("equivalent airspeed", f"{res.eas:.4f}", "m/s (EAS)"),
            (f"dynamic pressure {q}", f"{res.dynamic_pressure:.6g}", "Pa (free stream)"),
            ("normal dynamic pressure q_n", f"{res.normal_dynamic_pressure:.6g}", "Pa")]


def table(rows: list[tuple[str, str, str]]) -> str:
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    return "\n".join(f"  {a:<{w0}}  {b:>{w1}}  {c}" for a, b, c in rows)


def sensitivity_table(sens, symbol: str) -> str:
    """The text table of `solvers.sensitivity.Sensitivities` (``symbol``: V_F or V_D)."""
    flutter = sens.instability == "flutter"
    head = ["key", "value", f"d{symbol}/dp", "domega_F/dp" if flutter else "dq_n/dp",
            "p/V dV/dp"]
    rows, notes = [head], []
    for s in sens.items.values():
        other = s.frequency if flutter else s.normal_dynamic_pressure
        rows.append([s.key, f"{s.value:.6g}", "-" if s.speed is None else f"{s.speed:.7g}",
                     "-" if other is None else f"{other:.7g}",
                     "-" if s.elasticity is None else f"{s.elasticity:.5f}"])
        if s.one_sided is not None:
            lo, hi = s.one_sided["minus"], s.one_sided["plus"]
            notes.append(f"{s.key}: one-sided, from below {lo['speed']:.7g} (mode "
                         f"{lo['mode']}), from above {hi['speed']:.7g} (mode {hi['mode']})")
        if s.message:
            notes.append(f"{s.key}: {s.message}")
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    lines = [f"  sensitivities (per unit of each key; n_det = {sens.n_det}):"]
    lines += ["    " + "  ".join(c.ljust(wd) if i == 0 else c.rjust(wd)
                                for i, (c, wd) in enumerate(zip(r, widths, strict=True)))
              for r in rows]
    return "\n".join(lines + [f"    {n}" for n in notes])


def crossing_kind(res, c, line: str) -> str:
    """onset, recovery, or, for the first crossing of a branch that needs more damping
    than it has from its first point (highest k) on, a recovery said so in words."""
    if c.onset:
        return "onset"
    first = next(x for x in res.crossings if x.mode == c.mode)
    br = next((b for b in res.branches if b.mode == c.mode), None)
    if first is not c or br is None or not br.speed.size or br.excess[0] <= 0:
        return "recovery"
    excess = "g" if line == "g = 0" else "g - g_s"
    return (f"recovery; mode {c.mode} is unstable from its first point (k = {br.k[0]:.4g}, "
            f"V = {br.speed[0]:.3g} m/s, {excess} = {br.excess[0]:+.1e}) up to here")


def cell(value, fmt: str, width: int) -> str:
    """A number right-aligned in ``width`` characters, "-" for a missing one."""
    return f"{'-' if value is None else format(value, fmt):>{width}}"



def flutter_text(res, method: str, sens=None, note: str | None = None) -> str:
    """`aeroflut flutter`'s text: the heading (the condition, omega_h, the method), the
    flutter point or why there is none, the convergence ``note`` (a lifting surface's),
    the warning, every crossing where there are several, and the sensitivities."""
    how = {"tracking": "exact, V-g tracking", "modal": "exact, modal search up to the onset"}
    how = how.get(res.search) if method == "exact" else f"modal p-k, {res.n_modes} modes"
    lines = [f"Flutter of {res.problem.name} ({condition(res.problem)}, "
             f"omega_h = {res.omega_h:.4f} rad/s; {how})"]
    f = res.flutter
    if f is None:
        lines.append(f"  {res.message}")
    else:
        lines.append(table([
            ("flutter speed V_F", f"{f.speed:.4f}", "m/s (free stream, TAS)"),
            ("Mach number M_F", f"{f.mach:.4f}", "-"),
            ("equivalent airspeed", f"{f.eas:.4f}", "m/s (EAS)"),
            ("normal speed V_n", f"{f.normal_speed:.4f}", "m/s"),
            ("flutter frequency", f"{f.frequency:.4f}", f"rad/s ({f.frequency_hz:.4f} Hz)"),
            ("reduced frequency k", f"{f.reduced_frequency:.5f}", "-"),
            ("lambda_F = V_F/(b omega_h)", f"{f.lambda_F:.5f}", "-"),
            ("Omega_F = omega_F/omega_h", f"{f.Omega_F:.5f}", "-"),
            ("branch (mode)", f"{f.mode}", ""),
        ]))
    if note:
        lines.append(f"  {note}")
    if res.warning:
        lines.append(f"  WARNING: {res.warning}")
    if len(res.crossings) > 1 or (f is None and res.crossings):
        line = "g = 0" if method == "pk" or not res.problem.wing.structural_damping \
            else "g = g_s"
        lines.append(f"  all {line} crossings:")
        lines += [f"    mode {c.mode}: V = {c.speed:.3f} m/s, omega = {c.frequency:.3f} "
                  f"rad/s, k = {c.reduced_frequency:.4f} ({crossing_kind(res, c, line)})"
                  for c in res.crossings]
    if sens is not None:
        lines.append(sensitivity_table(sens, "V_F"))
    return "\n".join(lines)


def divergence_text(res, sens=None, note: str | None = None) -> str:
    """`aeroflut divergence`'s text: the heading, the divergence speed with its flight
    condition (or why there is none), the convergence ``note``, the warning and the
    sensitivities."""
    lines = [f"Divergence of {res.problem.name} ({condition(res.problem)})"]
    if res.speed is None:
        lines.append(f"  {res.message}")
        if sens is not None:  # each key says "no divergence", as flutter's say "no flutter"
            lines.append(sensitivity_table(sens, "V_D"))
        return "\n".join(lines)
    lines.append(table([
        ("divergence speed V_D", f"{res.speed:.4f}", "m/s (free stream, TAS)"),
        *speed_rows(res, "q_D"),
        ("Qn = q_n c l^3 / C_kk", f"{res.Qn:.6g}", "-"),
        ("lambda_div = Qn^1/2 / cos(sweep)", f"{res.lambda_div:.6g}", "-"),
    ]))
    if note:
        lines.append(f"  {note}")
    if res.warning:
        lines.append(f"  WARNING: {res.warning}")
    if sens is not None:
        lines.append(sensitivity_table(sens, "V_D"))
    return "\n".join(lines)


def modes_text(res, name: str) -> str:
    """`aeroflut modes`'s text: each natural frequency in rad/s, Hz and omega_h."""
    rows = [(f"mode {i + 1}", f"{w:.4f}", f"rad/s  {w / (2 * math.pi):9.4f} Hz  "
             f"{w / res.omega_h:8.4f} omega_h") for i, w in enumerate(res.frequencies)]
    return (f"Natural frequencies of {name} (omega_h = {res.omega_h:.4f} rad/s)\n"
            + table(rows))


#: the units of the section matrix's rows, by strain
STRAIN_UNITS = {"kappa": "N m^2", "tau": "N m^2", "kappa_w": "N m^4", "gamma": "N",
                "gamma_w": "N m^2"}


def check_text(d: dict, name: str) -> str:
    """`aeroflut check`'s text of `io.config.describe_section`'s ``d``: the derived
    section properties, the section matrix and, for a laminate, its A, B, D."""
    rigid = " (rigid in transverse shear)" if d["rigid_shear"] else ""
    lines = [f"{name}: valid. Derived section properties (SI):", table([
        ("omega_h = (C_kk/(m l^4))^1/2", f"{d['omega_h']:.6g}", "rad/s"),
        ("aspect ratio AR = 2l/c", f"{d['aspect_ratio']:.6g}", "-"),
        ("warping", d["warping"], ""),
        ("GJ_eff, free-warping torsion", f"{d['GJ_eff']:.6g}", "N m^2"),
        ("K = -2 C_ktau, coupling", f"{d['K']:.6g}", "N m^2 (> 0: wash-out)"),
        ("E1 = C_kk/(l^2 C_gg)", f"{d['E1']:.6g}", "-" + rigid),
        ("E2 = C_tt/C_gwgw", f"{d['E2']:.6g}", "-" + rigid),
        ("shear-centre offset e", f"{d['shear_offset_e']:.6g}", "m"),
        ("mass m", f"{d['mass']:.6g}", "kg/m"),
        ("static moment S_alpha", f"{d['static_moment']:.6g}", "kg"),
        ("pitch inertia I_alpha", f"{d['pitch_inertia']:.6g}", "kg m"),
    ])]
    lines.append(f"  C over [{', '.join(d['strains'])}] (diagonal "
                 f"{' | '.join(STRAIN_UNITS[s] for s in d['strains'])}):")
    lines += ["    " + " ".join(f"{v:12.5g}" for v in row) for row in d["C"]]
    lines.append("    tau = 2 theta' (twist strain of the paper), so C_tautau = GJ/4 for a "
                 "beam: GJ = 4 C_tautau")
    if d["rigid_shear"]:
        lines.append("    rigid in transverse shear: gamma = gamma_w = 0, C_gg = C_gwgw = "
                     "inf (give structure.shear.R > 0 for a shear-deformable section)")
    for key, unit in (("A", "N/m"), ("B", "N"), ("D", "N m")):
        if key in d:
            lines.append(f"  {key} [{unit}] (1 = chordwise, 2 = spanwise, 6 = shear):")
            lines += ["    " + " ".join(f"{v:12.5g}" for v in row) for row in d[key]]
    if "span" in d:
        lines += span_lines(d["span"])
    return "\n".join(lines)


#: the columns of `span_lines`' segment table: (key, heading)
_SECTION_COLUMNS = (("EI", "EI [N m^2]"), ("GJ", "GJ [N m^2]"), ("K", "K [N m^2]"),
                    ("mass", "m [kg/m]"), ("cg_offset", "x_alpha [-]"),
                    ("pitch_inertia", "I_alpha [kg m]"))
_STORE_COLUMNS = (("at", "at [m]"), ("mass", "mass [kg]"), ("offset", "offset [m]"),
                  ("pitch_inertia", "I_pitch [kg m^2]"),
                  ("bending_inertia", "J_bend [kg m^2]"))


def span_lines(span: dict) -> list[str]:
    """`check_text`'s lines of the whole model (`io.segments.describe_span`): each
    segment's span range and sections (both ends of a varying one), the stores, the
    root, the totals and the notes."""
    head = f"{'segment':>9} {'y0 [m]':>9} {'y1 [m]':>9} {'end':>4}" + "".join(
        f" {h:>15}" for _, h in _SECTION_COLUMNS)
    lines = ["  The whole model, root to tip (the section above is the reference of "
             "omega_h and b):", "  " + head]
    for seg in span["segments"]:
        ends = ("in", "out") if len(seg["sections"]) == 2 else ("",)
        for end, sec in zip(ends, seg["sections"], strict=True):
            lines.append(f"  {seg['segment']:>9} {seg['y0']:>9.6g} {seg['y1']:>9.6g} "
                         f"{end:>4}" + "".join(f" {sec[k]:>15.6g}"
                                               for k, _ in _SECTION_COLUMNS))
    stores = span["stores"]
    if stores["at"]:
        lines.append("  " + f"{'store':>9}" + "".join(f" {h:>16}" for _, h in _STORE_COLUMNS))
        lines += ["  " + f"{i:>9}" + "".join(f" {stores[k][i]:>16.6g}"
                                             for k, _ in _STORE_COLUMNS)
                  for i in range(len(stores["at"]))]
    root = span["root"]
    springs = [f"{name} {root[key]:.6g} N m/rad" for key, name in (
        ("bending_spring", "bending spring"), ("torsion_spring", "torsion spring"))
        if root[key] is not None]
    lines.append("  root: " + (", ".join(springs) if springs else "clamped"))
    t = span["totals"]
    lines.append("  totals (the sections integrated along the span, the stores added):")
    lines += ["  " + row for row in table([
        ("mass", f"{t['mass']:.6g}", "kg"),
        ("first moment about the root", f"{t['first_moment']:.6g}", "kg m"),
        ("static moment about the axis", f"{t['static_moment']:.6g}",
         "kg m (centre of mass aft: > 0)"),
        ("flap inertia about the root", f"{t['flap_inertia']:.6g}", "kg m^2"),
        ("pitch inertia about the axis", f"{t['pitch_inertia']:.6g}", "kg m^2"),
    ]).split("\n")]
    lines += [f"  note: {note}" for note in span["notes"]]
    return lines


def point_text(res, problem) -> str:
    """`aeroflut point`'s text: the flight condition at the speed and each branch's
    frequency and damping there."""
    lines = [f"Flight point of {problem.name} ({condition(problem)}; modal p-k, "
             f"{res.n_modes} modes)",
             table([("speed V", f"{res.speed:.4f}", "m/s (free stream, TAS)"),
                    *speed_rows(res)]),
             "  mode  omega [rad/s]     f [Hz]     k [-]         g [-]"]
    for b in res.branches:
        if not b.reached:
            lines.append(f"  {b.mode:4d}  {b.message}")
            continue
        lines.append(f"  {b.mode:4d}  {b.frequency:13.6g}  {b.frequency / (2 * math.pi):9.5g}"
                     f"  {b.reduced_frequency:8.4g}  {b.damping:+12.4e}  "
                     f"{'stable' if b.stable else 'UNSTABLE'}")
    lines.append(f"  {res.message}")
    return "\n".join(lines)


def compare_text(res, reference) -> str:
    """`aeroflut compare`'s text: a row per theory (V_F, omega_F, mode, V_D, the changes
    from the reference theory, verified); ``reference``: the problem under the
    reference theory (its heading)."""
    lines = [f"Aerodynamic theories on {reference.name} ({condition(reference)}; changes "
             f"from {res.reference})",
             "  theory            V_F [m/s]  omega_F [rad/s]  mode   V_D [m/s]   "
             "dV_F/V_F  dV_D/V_D  verified"]
    lines += [f"  {r['theory']:<16}{cell(r['flutter_speed'], '.3f', 11)}"
              f"{cell(r['flutter_frequency'], '.3f', 17)}"
              f"{cell(r['flutter_mode'], 'd', 6)}{cell(r['divergence_speed'], '.3f', 12)}"
              f"{cell(r['flutter_speed_change'], '+.1%', 10)}"
              f"{cell(r['divergence_speed_change'], '+.1%', 10)}"
              f"  {'yes' if r['verified'] else 'no'}" for r in res.rows]
    lines += [f"  {r['theory']}: {r['message']}" for r in res.rows if r["message"]]
    return "\n".join(lines)


def static_text(res, name: str, sweep: float, speed: float, alpha: float) -> str:
    """`aeroflut static`'s text: the heading (sweep [rad], speed [m/s], alpha [deg]), the
    totals at the root and tip, and the spanwise distributions at about ten stations."""
    lines = [f"Static response of {name} (sweep {math.degrees(sweep):g} deg, "
             f"V = {speed:g} m/s, alpha = {alpha:g} deg, alpha_n = "
             f"{math.degrees(res.alpha_n):.4g} deg, q_n = {res.normal_dynamic_pressure:.6g} Pa)"]
    if res.status != "ok":
        lines.append(f"  WARNING: {res.message}")
    lines.append(table([
        *speed_rows(res)[:3],  # q_n is in the heading
        ("lift", f"{res.lift_total:.6g}", "N"),
        ("rigid-wing lift", f"{res.rigid_lift:.6g}", "N"),
        ("lift effectiveness", f"{res.lift_effectiveness:.6g}", "- (elastic / rigid)"),
        ("root bending moment", f"{res.root_bending_moment:.6g}", "N m"),
        ("root torque", f"{res.root_torque:.6g}", "N m (nose-up)"),
        ("tip deflection h", f"{res.tip_deflection:.6g}", "m"),
        ("tip twist theta", f"{math.degrees(res.tip_twist):.6g}", "deg"),
        ("divergence speed V_D", "none" if res.divergence_speed is None
         else f"{res.divergence_speed:.4f}", "m/s"),
    ]))
    if res.status == "ok":
        lines.append(f"  {res.message}")
    lines.append("  eta [-]     h [m]         theta [deg]    lift [N/m]")
    lines += [f"  {res.eta[i]:5.3f}  {res.h[i]:12.5g}  {math.degrees(res.theta[i]):12.5g}"
              f"  {res.lift[i]:12.6g}" for i in range(0, len(res.eta),
                                                      max(1, (len(res.eta) - 1) // 10))]
    return "\n".join(lines)
