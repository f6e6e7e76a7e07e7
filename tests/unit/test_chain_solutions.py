"""The solutions of a chain along the span (aeroflut.numerics.chain_solutions) against
independent ones: the uniform cantilever's mode shapes for a chain of identical pieces,
the scaled basis's solutions for the direct path on span-varying wings, and the chain's
own transfer for a forced solution."""

import numpy as np
import pytest
from scipy.linalg import expm

import aeroflut
from aeroflut.numerics import chain_solutions, determinant
from aeroflut.numerics import piecewise as pw
from aeroflut.solvers.flutter import FlutterProblem
from aeroflut.solvers.modes import modal_operator
from tests.helpers import CONFIGS, clamped_layout, random_chain


def _shape_error(Y: np.ndarray, ref: np.ndarray) -> float:
    """The largest relative difference of solutions (m, n, k) each defined up to a
    factor (the best factor of each taken out)."""
    err = 0.0
    for y, r in zip(Y, ref, strict=True):
        f = np.vdot(y.ravel(), r.ravel()) / np.vdot(y.ravel(), y.ravel())
        err = max(err, np.abs(r - f * y).max() / np.abs(r).max())
    return err


def _in_vacuo(config: str, *overrides: str, modes: int = 4):
    """(operator in vacuo, its matrices at the first natural frequencies) of a config."""
    wing = aeroflut.load_config(CONFIGS / config, list(overrides)).wing
    omega = np.asarray(aeroflut.natural_frequencies(wing, modes).frequencies)
    op = modal_operator(wing)
    return op, op.matrix(omega**2)


@pytest.mark.parametrize("overrides, direct", [
    ((), True),
    (("structure.warping=restrained",), True),  # the transfer grows to 3e4
    (("structure.warping=restrained", "structure.beam.EGamma=1e-2"), False),  # e^300
])
@pytest.mark.parametrize("m", [1, 5])
def test_identical_pieces_give_the_cantilever_mode_shapes(overrides, direct, m):
    """m pieces of A/m at the natural frequencies of the uniform Goland wing: the mode
    shapes of the uniform cantilever (`determinant.null_solutions`, its own eigenbasis),
    directly where the transfer grows little, on the scaled basis where it is stiff."""
    op, A = _in_vacuo("goland.yaml", *overrides)
    nd = op.n_disp
    eta = np.linspace(0.0, 1.0, 13)
    ref = determinant.null_solutions(A, nd, eta, stiff=op.stiff)
    layout = clamped_layout(2 * nd, [pw.CONSTANT] * m)
    chain = np.repeat(A[:, None] / m, m, axis=1)
    assert np.all(chain_solutions._direct_null(chain, layout, eta)[1] == direct)
    assert _shape_error(chain_solutions.null_solutions(chain, layout, eta), ref) < 1e-8


@pytest.mark.parametrize("config", ["goland_stepped_store.yaml", "goland_tapered.yaml"])
def test_direct_mode_shapes_equal_the_scaled_basis(config):
    """On the bench's span-varying wings (ten segments and a tip store: CONSTANT and
    POINT pieces; a linear taper: MAGNUS steps) the direct path is taken and gives the
    scaled basis's mode shapes of six modes at the pieces' ends and inside them."""
    op, A = _in_vacuo(config, modes=6)
    eta = np.linspace(0.0, 1.0, 37)
    Y, direct = chain_solutions._direct_null(A, op.layout, eta)
    assert direct.all()
    systems = pw.scaled_systems(A, op.layout)
    ref = np.array(chain_solutions._evaluated(systems, [s.null_vector() for s in systems],
                                              eta))
    assert _shape_error(Y, ref) < 1e-10


@pytest.mark.parametrize("config", ["goland_stepped_store.yaml", "goland_tapered.yaml"])
def test_direct_flutter_mode_equals_the_scaled_basis(config):
    """At the flutter point (a complex operator: the strips' unsteady loads) the direct
    path's mode equals the scaled basis's."""
    problem = aeroflut.load_config(CONFIGS / config)
    f = aeroflut.flutter(problem, search="modal").flutter
    op = FlutterProblem(problem).operator(f.reduced_frequency)
    A = op.matrix(np.array([f.frequency**2]))
    eta = np.linspace(0.0, 1.0, 21)
    Y, direct = chain_solutions._direct_null(A, op.layout, eta)
    assert direct.all() and np.iscomplexobj(A)
    systems = pw.scaled_systems(A, op.layout)
    ref = np.array(chain_solutions._evaluated(systems, [s.null_vector() for s in systems],
                                              eta))
    assert _shape_error(Y, ref) < 1e-10


def _singular_chain(seed: int, stiff: float = 0.0):
    """A random chain (every kind of piece, a store at the tip, complex) whose first root
    state is a null vector of the tip rows of its transfer: det D = 0, and its solution
    is that state carried through the pieces."""
    A, layout = random_chain(seed, stiff=stiff)
    A = A[:1]
    T = pw.transfer(A, layout)[0]
    u = np.linalg.svd(T[layout.tip])[2][-1].conj()  # T[tip] u = 0
    R = np.linalg.qr(np.column_stack([u, layout.root[:, 1:]]))[0]
    R[:, 0] = u
    return A, pw.Layout(kinds=layout.kinds, ends=layout.ends, root=R, tip=layout.tip), u


def test_direct_null_solution_of_random_chains_is_the_carried_root_state():
    """At every piece end (junctions, a store's stations, the tip) the direct path's
    solution is the root state carried by the pieces' ``expm`` (up to a factor), and
    equals the scaled basis's; a store at the tip is seen from its inboard side."""
    for seed in range(3):
        A, layout, u = _singular_chain(seed)
        eta = np.unique(layout.ends)
        Y, direct = chain_solutions._direct_null(A, layout, eta)
        assert direct.all()
        Om = pw.exponents(A, layout)[0]
        y, carried = u, []
        for j, kind in enumerate(layout.kinds):  # at every finite piece's start, the end
            if kind != pw.POINT:
                carried.append(y)
            y = expm(Om[j]) @ y
            if kind != pw.POINT:
                end = y
        ref = np.array([*carried, end]).T[None]
        assert _shape_error(Y, ref) < 1e-12
        systems = pw.scaled_systems(A, layout)
        scaled = np.array(chain_solutions._evaluated(systems, [s.null_vector() for s in
                                                               systems], eta))
        assert _shape_error(Y, scaled) < 1e-10


def test_a_growing_chain_takes_the_scaled_basis():
    """A chain whose transfer grows beyond SHAPES_GROWTH_MAX (a boundary layer e^20) has
    no direct solution: `null_solutions` gives the scaled basis's."""
    A, layout = random_chain(3, stiff=20.0)
    eta = np.linspace(0.0, 1.0, 9)
    assert not chain_solutions._direct_null(A, layout, eta)[1].any()
    systems = pw.scaled_systems(A, layout)
    ref = chain_solutions._evaluated(systems, [s.null_vector() for s in systems], eta)
    assert np.array_equal(chain_solutions.null_solutions(A, layout, eta), np.array(ref))


def test_null_solution_and_solve_satisfy_the_chain():
    """The null vector at a root and a forced solution: root states in the root basis,
    the tip rows as asked, and each piece's transfer between its ends."""
    A, layout = random_chain(8)
    A = A[0]
    Om = pw.exponents(A, layout)
    ends = layout.ends
    Y, _ = chain_solutions.solve(A, layout, np.array([1.0, -2.0, 0.5]), ends)
    R = layout.root
    assert np.allclose(Y[:, 0], R @ np.linalg.lstsq(R, Y[:, 0], rcond=None)[0], atol=1e-12)
    # march the root state through every piece: it meets Y at every piece end
    y = Y[:, 0]
    for j in range(len(layout.kinds)):
        y = expm(Om[j]) @ y
        if layout.kinds[j] != pw.POINT and j + 1 < len(layout.kinds) \
                and layout.kinds[j + 1] != pw.POINT:
            assert np.allclose(Y[:, j + 1], y, rtol=1e-10, atol=1e-12)
    assert np.allclose(y[layout.tip], [1.0, -2.0, 0.5], atol=1e-11)




def test_each_chain_of_a_stack_takes_its_own_path():
    """A stack of a chain that grows little and one that grows e^20: the first directly,
    the second on the scaled basis, each as alone."""
    mild, layout = random_chain(3)
    steep, same = random_chain(3, stiff=20.0)
    assert np.array_equal(layout.root, same.root)
    A = np.stack([mild[0], steep[0]])
    eta = np.linspace(0.0, 1.0, 9)
    assert list(chain_solutions._direct_null(A, layout, eta)[1]) == [True, False]
    Y = chain_solutions.null_solutions(A, layout, eta)
    for q in range(2):
        assert np.array_equal(Y[q], chain_solutions.null_solutions(A[q:q + 1], layout, eta)[0])
