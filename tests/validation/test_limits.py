"""Limits the model must reproduce (docs/theory.md sections 2, 4, 5).

Uncoupled cantilever: bending (beta_n l)^2 omega_h with beta_n l = 1.8751, 4.6941, 7.8548
(Euler-Bernoulli cantilever roots of cos x cosh x = -1) and torsion
(2n - 1)(pi/2)(GJ/(I_alpha l^2))^(1/2), with warping restraint the Vlasov closed form.
R -> 0+ is the classical beam; EGamma -> 0 with WR is free warping (by the boundary-layer
law, down to 1e-9 N m^4); a wing in other units gives the same physics.
"""


import numpy as np
import pytest
from scipy.optimize import brentq

import aeroflut
from aeroflut.io.config import wing_from_dict
from tests.helpers import GOLAND, rel, with_section


def _cantilever_roots(n):
    def f(x):
        return np.cos(x) * np.cosh(x) + 1
    return [brentq(f, (i - 0.5) * np.pi - 0.5, (i - 0.5) * np.pi + 0.6) for i in range(1, n + 1)]


def _vlasov_torsion_frequencies(egamma: float, n: int) -> np.ndarray:
    """The n lowest torsion frequencies [rad/s] of the uniform Vlasov cantilever, an
    independent closed form: ``EGamma theta'''' - GJ theta'' = I_alpha omega^2 theta``,
    root theta = theta' = 0 (warping restrained), tip bimoment EGamma theta'' = 0 and
    torque GJ theta' - EGamma theta''' = 0. With ``EGamma s^4 - GJ s^2 - I omega^2 = 0``,
    ``s^2 = beta^2 > 0`` or ``-alpha^2``, and ``theta = A cos(alpha y) + B sin(alpha y) +
    C exp(-beta y) + E exp(beta (y - l))`` (the boundary layers referred to their ends, so
    nothing overflows), the four conditions on (A, B, C, E) read, with eps = exp(-beta l)
    and c, s = cos, sin (alpha l) (the torque divided by I omega^2, using EGamma beta^2 -
    GJ = I omega^2 / beta^2 and GJ + EGamma alpha^2 = I omega^2 / alpha^2)::

        [[1, 0, 1, eps], [0, alpha, -beta, beta eps],
         [-alpha^2 c, -alpha^2 s, beta^2 eps, beta^2], [-s/alpha, c/alpha, eps/beta, -1/beta]]

    As EGamma -> 0 the roots tend to St Venant's (2k - 1) (pi/2) (GJ/(I l^2))^(1/2) from
    above, by the factor 1 + 1/(beta l) to first order (the root layer shortens the span)."""
    GJ, inertia, l = GOLAND["GJ"], GOLAND["pitch_inertia"], GOLAND["semispan"]

    def det(omega):
        x = inertia * omega**2
        root = np.sqrt(GJ**2 + 4 * egamma * x)
        beta, alpha = np.sqrt((GJ + root) / (2 * egamma)), np.sqrt(2 * x / (GJ + root))
        eps, c, s = np.exp(-beta * l), np.cos(alpha * l), np.sin(alpha * l)
        return np.linalg.det(np.array([  # rows 2 and 3 divided by beta, beta^2
            [1, 0, 1, eps], [0, alpha / beta, -1, eps],
            [-(alpha / beta) ** 2 * c, -(alpha / beta) ** 2 * s, eps, 1],
            [-s / alpha, c / alpha, eps / beta, -1 / beta]]))

    st_venant = np.sqrt(GJ / (inertia * l**2)) * np.pi / 2 * (2 * np.arange(1, n + 1) - 1)
    layer = np.sqrt(egamma / GJ) / l  # 1/(beta l)
    return np.array([brentq(det, w, w * (1 + 3 * layer) + 1e-9, xtol=1e-14, rtol=1e-15)
                     for w in st_venant])


#: largest ratio of the determinant evaluations of a WR wing (any EGamma) to those of
#: the same wing with free warping (the cost of the boundary layer; 1.00-1.03 measured:
#: 1.5 at EGamma = 100 where the bracketing secant's step rounded onto its last iterate
#: and the bracket was then halved towards it) [-]
WR_BUDGET = 1.2


@pytest.mark.parametrize("egamma", [None, 1e2, 1e-3, 1e-9])
def test_uncoupled_bending_and_torsion_frequencies(goland, egamma):
    """Uncoupled (x_alpha = 0) cantilever: Euler-Bernoulli bending and torsion, St
    Venant's for FW (egamma None), the Vlasov closed form for WR at EGamma [N m^4] from
    moderate to 1e-9 (a boundary layer 5e-9 of the span), certified (the argument
    principle) and at the cost of the free-warping wing."""
    fw = goland.with_wing(cg_offset=0.0)
    wing = fw if egamma is None else with_section(fw, EGamma=egamma, restrained=True)
    res = aeroflut.natural_frequencies(wing, 6)
    w = np.array(res.frequencies)
    bending = np.array(_cantilever_roots(3)) ** 2 * wing.wing.omega_h
    if egamma is None:
        wt = np.sqrt(GOLAND["GJ"] / (GOLAND["pitch_inertia"] * GOLAND["semispan"] ** 2))
        torsion = np.array([(2 * n - 1) * np.pi / 2 * wt for n in (1, 2, 3, 4)])
    else:
        torsion = _vlasov_torsion_frequencies(egamma, 4)
    expected = np.sort(np.concatenate([bending, torsion]))[:6]
    assert np.all(rel(w, expected) < 1e-9), (w, expected)
    assert res.success and res.verified
    if egamma is not None:
        aeroflut.clear_caches()
        assert res.n_det <= WR_BUDGET * aeroflut.natural_frequencies(fw, 6).n_det


def test_shear_flexible_r_to_zero_is_classical(goland):
    for restrained in (False, True):
        base = with_section(goland, R=0.0, restrained=restrained)
        near = with_section(goland, R=1e-7, restrained=restrained)
        w0 = aeroflut.natural_frequencies(base).frequencies
        w1 = aeroflut.natural_frequencies(near).frequencies
        assert np.all(rel(w1, w0) < 1e-6)
        f0, f1 = aeroflut.flutter(base).flutter, aeroflut.flutter(near).flutter
        assert rel(f1.speed, f0.speed) < 1e-6 and rel(f1.frequency, f0.frequency) < 1e-6
        def swept(w):
            return w.with_wing(sweep=np.radians(-20))
        d0, d1 = aeroflut.divergence(swept(base)), aeroflut.divergence(swept(near))
        assert rel(d1.speed, d0.speed) < 1e-6


def test_shear_flexibility_converges_monotonically(goland):
    """R -> 0+ approaches R = 0 at a rate linear in R (continuity, not just closeness)."""
    w0 = aeroflut.natural_frequencies(goland, 3).frequencies[2]
    d = [
        w0 - aeroflut.natural_frequencies(with_section(goland, R=r), 3).frequencies[2]
        for r in (1e-2, 1e-3, 1e-4)
    ]
    assert d[0] > d[1] > d[2] > 0
    assert d[0] / d[1] == pytest.approx(10, rel=0.02)
    assert d[1] / d[2] == pytest.approx(10, rel=0.02)


def _results(wing) -> tuple[np.ndarray, list]:
    """The quantities of the FW limit (6 natural frequencies, divergence speed, flutter
    speed and frequency, tip twist at 150 m/s and 0.05 rad) and the results."""
    aeroflut.clear_caches()  # cold: the determinant counts are the scans'
    modes, div, flut = (aeroflut.natural_frequencies(wing), aeroflut.divergence(wing),
                        aeroflut.flutter(wing))
    static = aeroflut.static_response(wing, 150.0, 0.05, n_points=2, check_divergence=False)
    values = [*modes.frequencies, div.speed, flut.flutter.speed, flut.flutter.frequency,
              static.tip_twist]
    return np.array(values), [modes, div, flut]


@pytest.mark.parametrize("R", [0.0, 50.0])
def test_warping_restraint_tends_to_free_warping_as_EGamma_vanishes(goland, R):
    """WR -> FW continuously for EGamma = 1e2 .. 1e-9 N m^4 (the determinant of the
    operator with its stiff pair not split off is wrong from 1e-4 down: divergence at
    2.11 m/s instead of 252.28 at 1e-6, `numerics.stiff`). Each quantity
    moves toward its FW value by the boundary-layer law ``q_WR / q_FW - 1 = c / (beta l)
    (1 + O(1/(beta l)))``, ``1/(beta l) = (EGamma/GJ_eff)^(1/2)/l``: stiffer (higher
    frequencies and speeds, smaller tip twist), ``|c| <= 4``, and the ratio of successive
    changes that of 1/(beta l) to ``100/(beta l) + 1e-4`` (the next term and the solvers'
    precision); so at most 2e-8 at 1e-9. Every result as certified as the FW one, at most
    WR_BUDGET times its determinant evaluations."""
    fw = with_section(goland, R=R)
    ref, fw_results = _results(fw)
    stiffer = np.sign(ref) * np.array([1] * (len(ref) - 1) + [-1])  # the twist falls
    grid = [1e2, 1.0, 1e-2, 1e-4, 1e-6, 1e-9]
    change, layer = [], []
    for egamma in grid:
        wing = with_section(goland, R=R, restrained=True, EGamma=egamma)
        values, results = _results(wing)
        change.append(values / ref - 1)
        layer.append(np.sqrt(egamma / wing.wing.stiffness.GJ_eff) / wing.wing.semispan)
        for r, r_fw in zip(results, fw_results, strict=True):
            assert r.verified == r_fw.verified and r.success == r_fw.success
            assert r.n_det <= WR_BUDGET * r_fw.n_det, (egamma, type(r).__name__)
    change, layer = np.array(change), np.array(layer)[:, None]
    assert np.all(change * stiffer > 0)
    assert np.all(np.abs(change) <= 4 * layer)
    law = change[:-1] / change[1:] / (layer[:-1] / layer[1:])
    assert np.all(np.abs(law - 1) <= 100 * layer[:-1] + 1e-4), law


def test_warping_restraint_stiffens(goland):
    fw = aeroflut.natural_frequencies(with_section(goland)).frequencies
    wr = aeroflut.natural_frequencies(with_section(goland, restrained=True)).frequencies
    assert wr[1] > fw[1] and wr[0] >= fw[0] * (1 - 1e-12)


def test_results_do_not_depend_on_units(goland_raw):
    """The same wing in mm, kg, s: lengths x1e3, stiffness x1e9, m x1e-3, I_alpha x1e3."""
    mm = {k: dict(v) if isinstance(v, dict) else v for k, v in goland_raw.items()}
    mm["geometry"] = dict(goland_raw["geometry"], semispan=6096.0, chord=1828.8)
    mm["structure"] = dict(
        goland_raw["structure"], beam={"EI": 9.77e15, "GJ": 0.987e15, "EGamma": None}
    )
    mm["inertia"] = dict(goland_raw["inertia"], mass=35.71e-3, pitch_inertia=8.64e3)
    mm["flow"] = {"density": 1.225e-9}
    si, scaled = wing_from_dict(goland_raw), wing_from_dict(mm)
    f_si, f_mm = aeroflut.flutter(si).flutter, aeroflut.flutter(scaled).flutter
    assert rel(f_mm.speed, 1e3 * f_si.speed) < 1e-9
    assert rel(f_mm.frequency, f_si.frequency) < 1e-9
    d_si, d_mm = aeroflut.divergence(si), aeroflut.divergence(scaled)
    assert rel(d_mm.speed, 1e3 * d_si.speed) < 1e-9
    for r in (0.0, 100.0):
        shear = with_section(si, R=r).wing.stiffness
        a = aeroflut.natural_frequencies(si.with_wing(stiffness=shear))
        s2 = with_section(scaled, EI=9.77e15, GJ=0.987e15, R=r)
        b = aeroflut.natural_frequencies(s2)
        assert np.all(rel(b.frequencies, a.frequencies) < 1e-9)


def test_stiff_shear_is_stable_up_to_R_1000(goland):
    """R from 0 to 1000, sweep -45..45: finite answers, frequencies fall with R."""
    last = None
    for R in (0.0, 1e-6, 1.0, 10.0, 100.0, 1000.0):
        for restrained in (False, True):
            w = with_section(goland, R=R, restrained=restrained)
            f = aeroflut.natural_frequencies(w, 3).frequencies
            assert len(f) == 3 and np.all(np.isfinite(f))
        if last is not None:
            assert f[0] <= last * (1 + 1e-9)
        last = f[0]
    for sweep in (-45, 45):
        w = with_section(goland, R=1000.0, restrained=True).with_wing(sweep=np.radians(sweep))
        assert aeroflut.flutter(w, n_modes=3).flutter is not None
