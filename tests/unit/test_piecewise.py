"""The piecewise determinant (aeroflut.numerics.piecewise) against independent evaluations.

Its two paths (the direct product of exponentials and the scaled banded matrix) must give
the analytic ``log det D`` of the chain: equal to the uniform cantilever's for one piece
or for identical pieces, to a 50-digit product of exponentials where the chain is stiff,
and to each other on chains of every kind of piece.
"""

import mpmath as mp
import numpy as np
import pytest

import aeroflut
from aeroflut.numerics import determinant
from aeroflut.numerics import piecewise as pw
from aeroflut.numerics.counts import count_zeros
from aeroflut.numerics.determinant import log_det, secant_det
from aeroflut.solvers.flutter import FlutterProblem
from tests.helpers import CONFIGS, clamped_layout, random_chain


def _ratio(l1, l2):
    """|f1/f2 - 1| for log values (the same up to 2 pi i)."""
    return np.abs(np.exp(np.asarray(l1) - np.asarray(l2)) - 1)


def _flutter_operators(*overrides, k=0.4):
    wing = aeroflut.load_config(CONFIGS / "goland.yaml", list(overrides))
    op = FlutterProblem(wing).operator(k)
    return op.matrix(np.array([2000 + 10j, 9000 * (1 - 0.1j), 40000 + 1j])), op.n_disp


CASES = [(), ("structure.warping=restrained",),
         ("structure.warping=restrained", "structure.shear.R=1e-3"),
         ("structure.warping=restrained", "structure.shear.R=1000"),
         ("structure.warping=restrained", "structure.beam.EGamma=1e-2")]  # stiff: e^300


@pytest.mark.parametrize("overrides", CASES)
@pytest.mark.parametrize("m", [1, 3, 100])
def test_identical_pieces_equal_the_uniform_cantilever(overrides, m):
    """m pieces of A/m: the same transfer, so the same determinant on both paths, stiff
    operators (warping boundary layer, Phi ~ e^300) and many pieces included."""
    A, nd = _flutter_operators(*overrides)
    layout = clamped_layout(2 * nd, [pw.CONSTANT] * m)
    chain = np.repeat(A[:, None] / m, m, axis=1)
    ref = log_det(A, nd)
    assert np.all(_ratio(pw.log_det(chain, layout), ref) < 1e-9)
    assert np.all(_ratio(pw.log_det_direct(chain, layout), ref) < 1e-9)


def _oracle(A: np.ndarray, layout: pw.Layout) -> complex:
    """log det D of one chain in 50 digits: the plain product of exponentials."""
    mp.mp.dps = 50
    Om = pw.exponents(A, layout)
    X = mp.matrix(layout.root.tolist())
    for j in range(Om.shape[0]):
        X = mp.expm(mp.matrix(Om[j].tolist())) * X
    rows = mp.matrix([[X[int(i), c] for c in range(X.cols)] for i in layout.tip])
    return complex(mp.log(mp.det(rows)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_paths_agree_on_chains_of_every_kind(seed):
    """CONSTANT, POINT and MAGNUS pieces, a general root basis: the compiled product, the
    Python product and the scaled banded matrix give the same analytic log det."""
    A, layout = random_chain(seed)
    direct = pw.log_det_direct(A, layout)
    assert np.all(_ratio(pw.log_det(A, layout), direct) < 1e-11)
    assert np.all(_ratio(pw._chain_numpy(A, layout)[0], direct) < 1e-11)
    assert np.all(_ratio(pw.log_det_direct(A.real.copy(), layout),
                         pw.log_det(A.real.copy(), layout)) < 1e-11)
    assert _ratio(direct[0], _oracle(A[0], layout)) < 1e-11


def test_stiff_chain_against_a_50_digit_oracle():
    """A piece with e^(+-60) modes: the direct product loses every digit (it is refused,
    growth > GROWTH_MAX), the scaled matrix gives the analytic value."""
    A, layout = random_chain(3, stiff=60.0)
    L = pw.log_det_direct(A, layout)  # falls back to the scaled basis
    assert _ratio(L[0], _oracle(A[0], layout)) < 1e-9
    assert _ratio(pw.log_det(A, layout)[0], _oracle(A[0], layout)) < 1e-9


def test_the_analytic_factor_keeps_the_argument_principle():
    """The zero count of det D(p) around an interval is the same whichever path evaluates
    it: the scaled value is the analytic function itself, not a rescaled one."""
    A0, layout = random_chain(4)
    A1 = random_chain(5)[0][0]

    def f_direct(p):
        return pw.log_det_direct(A0[0] + np.asarray(p)[:, None, None, None] * A1, layout)

    def f_scaled(p):
        return pw.log_det(A0[0] + np.asarray(p)[:, None, None, None] * A1, layout)

    counts = [count_zeros(f, -3.0, 3.0, aspect=1.0) for f in (f_direct, f_scaled)]
    assert counts[0] == counts[1] and counts[0] > 0


@pytest.mark.parametrize("compiled", [True, False])
def test_secant_on_chains(monkeypatch, compiled):
    """The compiled secant on a chain finds roots of the same det D as the Python one."""
    A0, layout = random_chain(6)
    A1 = random_chain(7)[0][0]
    if not compiled:
        monkeypatch.setattr(determinant, "secant_expm", None)
    guess = np.array([0.3 + 0.2j, -0.5 + 0.1j])
    p, conv = secant_det(A0[0], A1, guess, guess * (1 + 1e-6), 3, rtol=1e-12,
                         layout=layout)
    assert conv.all()
    L = pw.log_det(A0[0] + p[:, None, None, None] * A1, layout)
    Lnear = pw.log_det(A0[0] + (p * (1 + 1e-6))[:, None, None, None] * A1, layout)
    assert np.all(L.real < Lnear.real - 10)  # a root: |D| far below its neighbourhood


def test_magnus_steps_converge_at_sixth_order():
    """Y' = A(t) Y with A(t) = A0 + t A1 + t^2 A2 on [0, 1] in N MAGNUS steps: the error
    of the transfer falls as N^-6 (against 256 steps)."""
    rng = np.random.default_rng(9)
    B = [rng.standard_normal((4, 4)) for _ in range(3)]

    def transfer(N):
        t = (np.arange(N)[:, None] + pw.MAGNUS_NODES[None, :]) / N
        A = (B[0] + t[..., None, None] * B[1] + t[..., None, None] ** 2 * B[2]) / N
        layout = clamped_layout(4, [pw.MAGNUS] * N)
        return pw.transfer(A.reshape(-1, 4, 4), layout)

    ref = transfer(256)
    err = [np.abs(transfer(N) - ref).max() for N in (4, 8, 16)]
    order = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((order > 5.7) & (order < 6.5)), order


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_polynomial_exponents_equal_the_node_matrices(seed):
    """The exponents expanded in p (`Polynomial`, Horner per evaluation) give the direct
    product of the assembled node matrices to rounding (1e-11: random pieces whose
    product grows to ~1e5), at real and complex p, for complex and real operators; a real
    chain without MAGNUS steps (the stepped wings in vacuo and static) to the bit."""
    A, layout = random_chain(seed)
    A0, A1 = A[0], A[1] / 3
    p = np.array([0.0, 0.4, -1.3 + 0.2j, 2.0 - 1.0j])

    def nodes(A0, A1, p):
        return pw.log_det_direct(A0 + p[:, None, None, None] * A1, layout)

    assert np.all(_ratio(pw.Polynomial(A0, A1, layout).log_det(p), nodes(A0, A1, p)) < 1e-11)
    real = pw.Polynomial(A0.real.copy(), A1.real.copy(), layout)
    assert np.all(_ratio(real.log_det(p), nodes(A0.real, A1.real, p)) < 1e-11)
    assert np.all(_ratio(real.log_det(p.real), nodes(A0.real, A1.real, p.real)) < 1e-11)
    kinds = np.where(layout.kinds == pw.MAGNUS, pw.CONSTANT, layout.kinds)
    plain = pw.Layout(kinds=kinds, ends=layout.ends, root=layout.root, tip=layout.tip)
    first = layout.first_node[layout.kinds == pw.MAGNUS]
    keep = np.setdiff1d(np.arange(layout.n_nodes), np.concatenate([first + 1, first + 2]))
    B0, B1 = A0[keep].real.copy(), A1[keep].real.copy()
    for q in (p, p.real.copy()):
        got = pw.Polynomial(B0, B1, plain).log_det(q)
        assert np.array_equal(got, pw.log_det_direct(B0 + q[:, None, None, None] * B1, plain))


def test_polynomial_hands_growth_to_the_scaled_basis():
    """Where the product grows beyond GROWTH_MAX (e^(+-60) modes), `Polynomial` returns
    the scaled basis's value, as `log_det_direct` does."""
    A, layout = random_chain(3, stiff=60.0)
    L = pw.Polynomial(A[0], 0 * A[1], layout).log_det(np.array([1.0 + 0j]))
    assert _ratio(L[0], _oracle(A[0], layout)) < 1e-9


def test_secant_on_polynomial_exponents_equals_the_node_matrices(monkeypatch):
    """The compiled in-vacuo secant (``squared``) on the polynomial exponents of a real
    chain converges to the roots of the node matrices' secant, within its tolerance."""
    A, layout = random_chain(8)
    A0, A1 = A[0].real.copy(), A[1].real.copy() / 3
    guess = np.array([0.8, 1.3, 2.1])
    got, conv = secant_det(A0, A1, guess, guess * (1 + 1e-6), 3, rtol=1e-12,
                           squared=True, layout=layout)
    monkeypatch.setattr(determinant, "chain_polynomial",
                        lambda *a: (_ for _ in ()).throw(AssertionError("not called")))
    with pytest.raises(AssertionError, match="not called"):
        secant_det(A0, A1, guess, guess * (1 + 1e-6), 3, rtol=1e-12, squared=True,
                   layout=layout)
    monkeypatch.undo()
    A1s = np.stack([A1] * 3)  # one operator per root: the node matrices
    ref, conv_ref = secant_det(A0, A1s, guess, guess * (1 + 1e-6), 3, rtol=1e-12,
                               index=np.arange(3), squared=True, layout=layout)
    assert np.array_equal(conv, conv_ref)
    assert np.all(np.abs(got[conv] - ref[conv]) <= 1e-10 * np.abs(ref[conv]))


@pytest.mark.parametrize("config", ["goland_tapered.yaml", "goland_stepped_store.yaml"])
def test_span_factory_rows_formed_once_equal_the_nodes_own(config):
    """The inertia rows and strip data a `SpanFactory` forms once (every sweep point asks
    for them several times) have the bits of the nodes' own, and stay read-only."""
    from aeroflut.model.operator import inertia_rows, mass_rows
    from aeroflut.model.span import SpanFactory, Store, strip_data
    from tests.helpers import CONFIGS

    factory = SpanFactory(aeroflut.load_config(CONFIGS / config).wing)
    fresh = np.array([inertia_rows(s.mass, s.static_moment, s.axis_inertia)
                      if isinstance(s, Store) else mass_rows(s)
                      for s in (node.section for node in factory.nodes)])
    assert np.array_equal(factory.mass_rows(), fresh)
    assert not factory.mass_rows().flags.writeable
    sections = [n.section for n in factory.nodes if not isinstance(n.section, Store)]
    assert np.array_equal(factory._section_strips, np.array([strip_data(s) for s in sections]),
                          equal_nan=True)
    stores = [isinstance(n.section, Store) for n in factory.nodes]
    assert np.array_equal(factory.strips[~np.array(stores)], factory._section_strips,
                          equal_nan=True)
    assert np.array_equal(factory.strips[np.array(stores)],
                          np.full((sum(stores), 4), [0.0, 0.0, np.nan, np.nan]), equal_nan=True)
    assert not factory.strips.flags.writeable and not factory._section_strips.flags.writeable


def test_along_span_interpolates_the_node_matrices():
    """At a MAGNUS step's Gauss nodes the operator is its node matrices, on a CONSTANT
    piece its one node matrix (each over its length); the interpolation reproduces a
    quadratic and sums to one."""
    A, layout = random_chain(5)
    A = A[0]
    nodes = layout.node_positions()
    op = pw.along_span(A, layout, nodes)
    finite = layout.first_node[layout.finite]
    expected = []
    for j, first in zip(layout.finite, finite, strict=True):
        h = layout.ends[j + 1] - layout.ends[j]
        count = 3 if layout.kinds[j] == pw.MAGNUS else 1
        expected += [A[first + i] / h for i in range(count)]
    assert np.allclose(op, np.array(expected), rtol=1e-13, atol=1e-14)
    s = np.linspace(-0.5, 1.5, 9)
    L = pw.magnus_interpolation(s)
    assert np.allclose(L.sum(axis=-1), 1.0, atol=1e-13)
    assert np.allclose(L @ (pw.MAGNUS_NODES**2 - 3 * pw.MAGNUS_NODES), s**2 - 3 * s,
                       atol=1e-12)
