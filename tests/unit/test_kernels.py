"""The compiled kernels of aeroflut.numerics.kernels against LAPACK (numpy)."""

import numpy as np
import pytest

import aeroflut
from aeroflut import flutter, load_config
from aeroflut.numerics import kernels as _kernels
from aeroflut.numerics.kernels import chain, dense, direct, eigen, jit, pair, secant
from aeroflut.solvers.modes import modal_operator
from tests.helpers import CONFIGS

pytestmark = pytest.mark.skipif(jit.njit is None, reason="numba not installed")


def _matched(w, w_ref):
    """Largest distance from each eigenvalue of w to the nearest one of w_ref."""
    return np.abs(w[..., :, None] - w_ref[..., None, :]).min(axis=-1).max()


@pytest.mark.parametrize("n", [1, 2, 3, 6, 10, 16])
def test_eig_equals_lapack_on_random_matrices(n):
    rng = np.random.default_rng(n)
    A = rng.standard_normal((50, n, n)) + 1j * rng.standard_normal((50, n, n))
    w, V = _kernels.eig(A)
    scale = np.abs(A).max(axis=(1, 2))
    assert _matched(w, np.linalg.eigvals(A)) < 1e-13 * scale.max()
    assert _matched(np.linalg.eigvals(A), w) < 1e-13 * scale.max()
    assert np.allclose(np.linalg.norm(V, axis=-2), 1.0, rtol=1e-14)
    residual = np.abs(A @ V - V * w[:, None, :]).max(axis=(1, 2)) / scale
    assert residual.max() < 1e-13


def test_eig_of_badly_scaled_matrices_equals_lapack():
    """D^-1 M D with D over 16 decades (the scales of a stiff operator's states): the
    balanced QR gives M's eigenvectors back through D as LAPACK's geev does (without the
    balancing they were wrong by O(1), their residual at rounding level all the same)."""
    rng = np.random.default_rng(3)
    M = rng.standard_normal((20, 8, 8)) + 1j * rng.standard_normal((20, 8, 8))
    d = 10.0 ** np.linspace(-8, 8, 8)
    w, V = _kernels.eig(M / d[:, None] * d[None, :])
    U = d[:, None] * V
    U /= np.linalg.norm(U, axis=-2, keepdims=True)
    residual = np.abs(M @ U - U * w[:, None, :]).max(axis=(1, 2)) / np.abs(M).max(axis=(1, 2))
    assert residual.max() < 1e-13
    assert np.allclose(np.linalg.norm(V, axis=-2), 1.0, rtol=1e-14)


@pytest.mark.parametrize("A", [
    np.zeros((4, 4)),  # all zero
    np.diag([3.0, -1.0, 2.0]),  # already triangular
    np.triu(np.ones((5, 5))),  # defective: one eigenvalue, one eigenvector
    np.array([[0.0, 1.0], [-1.0, 0.0]]),  # a real rotation: +-i
    np.eye(6, k=1) + np.eye(6, k=-5),  # cyclic shift: the 6th roots of unity
    np.kron(np.eye(2), [[1.0, 1e-8], [0.0, 1.0 + 1e-9]]),  # close pairs
])
def test_eig_special_matrices(A):
    w, V = _kernels.eig(A.astype(complex))
    assert _matched(w, np.linalg.eigvals(A)) < 1e-7  # defective: sqrt(eps) sensitivity
    assert np.abs(A @ V - V * w).max() <= 1e-13 * max(np.abs(A).max(), 1.0)


def test_eig_hands_doubtful_matrices_to_lapack(monkeypatch):
    """A residual above EIG_RESIDUAL sends the matrix to numpy.linalg.eig."""
    rng = np.random.default_rng(7)
    A = rng.standard_normal((3, 5, 5)) + 0j
    monkeypatch.setattr(eigen, "EIG_RESIDUAL", -1.0)  # nothing passes
    w, V = _kernels.eig(A)
    w_ref, V_ref = np.linalg.eig(A)
    assert np.array_equal(w, w_ref) and np.array_equal(V, V_ref)


def test_eig_hands_a_failed_qr_to_lapack(monkeypatch):
    """A QR that gives up (residual inf, its w and V unset: zero, as fresh memory) is not
    scaled back by a zero norm (compiled, a ZeroDivisionError): LAPACK takes the matrix
    (the stack's kernel run as Python, its QR made to fail)."""
    import warnings

    def gave_up(B, w, V):
        V[:] = 0.0
        return np.inf

    rng = np.random.default_rng(8)
    A = rng.standard_normal((3, 5, 5)) + 1j * rng.standard_normal((3, 5, 5))
    monkeypatch.setattr(eigen, "_eig_one", gave_up)
    monkeypatch.setattr(eigen, "_eig_stack", getattr(eigen._eig_stack, "py_func",
                                                     eigen._eig_stack))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # 0/0 in Python: a RuntimeWarning
        w, V = _kernels.eig(A)
    w_ref, V_ref = np.linalg.eig(A)
    assert np.array_equal(w, w_ref) and np.array_equal(V, V_ref)


def test_real_determinant_kernel_equals_complex():
    """A real stack (in vacuo) in real arithmetic gives the bits of the complex kernel."""
    op = modal_operator(load_config(CONFIGS / "goland.yaml", ["structure.warping=restrained"]).wing)
    A = op.matrix(np.geomspace(10.0, 1e5, 40))
    assert not np.iscomplexobj(A)
    L, big = _kernels.log_det_expm(A, op.n_disp)
    Lc, bigc = _kernels.log_det_expm(A.astype(complex), op.n_disp)
    assert np.array_equal(np.exp(L - Lc), np.ones(len(L)))  # equal up to 2 pi i
    assert np.array_equal(L.real, Lc.real) and np.array_equal(big, bigc)


def test_eig_of_a_non_finite_matrix_raises_as_numpy():
    A = np.eye(3, dtype=complex)
    A[1, 2] = np.nan
    with pytest.raises(np.linalg.LinAlgError):
        _kernels.eig(A)


@pytest.mark.parametrize("growth", ["direct", "stiff", "no kernel"])
def test_compiled_secant_equals_the_python_one(monkeypatch, growth):
    """`determinant.secant_det` (one compiled call) gives the roots, flags and evaluation
    count of `secant_log_batch` on `log_det_direct`, each root to its own tolerance; with
    GROWTH_MAX lowered, every root is handed to the Python path (as a stiff one is), with
    the same roots."""
    from aeroflut.numerics import determinant, roots
    from aeroflut.numerics.determinant import Evaluations, log_det_direct
    from aeroflut.solvers.flutter.problem import FlutterProblem

    wing = load_config(CONFIGS / "goland.yaml", ["structure.warping=restrained"])
    prob = FlutterProblem(wing)
    ks = np.array([0.1, 0.4, 2.0])
    A1 = prob.p_terms(ks)
    A0, nd = prob._build.A0, prob._build.n_disp
    res = flutter(wing)
    g = np.array([br.eigenvalue[np.argmin(np.abs(br.k - k))] * 1.01
                  for br in res.branches[:3] for k in ks])
    index = np.tile(np.arange(3), 3)
    if growth == "stiff":
        monkeypatch.setattr(determinant, "GROWTH_MAX", 1e-3)  # every Phi "grows"
    if growth == "no kernel":
        monkeypatch.setattr(determinant, "secant_expm", None)  # numba missing: all in Python
    rtol = np.where(np.arange(g.size) % 3 == 0, 1e-6, 1e-10)  # a loose one per k
    evaluations = Evaluations()
    p, conv = determinant.secant_det(A0, A1, g, g * (1 + 1e-6 + 1e-6j), nd, rtol=rtol,
                                     index=index, count=evaluations)
    n = evaluations.n
    count = [0]

    def logf(q, i):
        count[0] += q.size
        return log_det_direct(A0 + q[:, None, None] * A1[index[i]], nd)

    p_ref, conv_ref = roots.secant_log_batch(logf, g, g * (1 + 1e-6 + 1e-6j), rtol=rtol,
                                             indexed=True)
    assert conv.all() and np.array_equal(conv, conv_ref)
    assert np.abs(p / p_ref - 1).max() < 1e-12
    if growth != "stiff":
        assert n == count[0]
    else:
        assert n > count[0]  # the compiled evaluations before the hand-over count too
    tight, _ = roots.secant_log_batch(logf, g, g * (1 + 1e-6 + 1e-6j), rtol=1e-10,
                                      indexed=True)
    assert np.abs(p_ref / tight - 1).max() < 1e-6  # the loose ones near their roots too


def test_compiled_secant_on_natural_frequencies_equals_the_python_one():
    """``squared``: the unknown is omega, p = Re(omega^2), in real arithmetic (in vacuo)."""
    from aeroflut import natural_frequencies
    from aeroflut.numerics import roots
    from aeroflut.numerics.determinant import Evaluations, log_det_direct, secant_det

    wing = load_config(CONFIGS / "goland_wr_shear.yaml")
    op = modal_operator(wing.wing)
    g = np.array(natural_frequencies(wing, 9).frequencies) * 1.003
    evaluations = Evaluations()
    w, conv = secant_det(op.A0, op.A1, g, g * (1 + 1e-7), op.n_disp, rtol=1e-10,
                         squared=True, count=evaluations)
    n = evaluations.n
    count = [0]

    def logf(x):
        count[0] += x.size
        return log_det_direct(op.matrix((x * x).real), op.n_disp)

    w_ref, conv_ref = roots.secant_log_batch(logf, g, g * (1 + 1e-7), rtol=1e-10)
    assert conv.all() and conv_ref.all() and n == count[0]
    assert np.abs(w / w_ref - 1).max() < 1e-13


def test_warm_up_compiles_every_signature_the_solvers_use():
    """After `warm_up` (run by `make install`), flutter (tracking and modal), continued
    sweep points and divergence need no further compilation, of uniform and of
    span-varying wings (segments, taper, a store), with a stiff warping pair (split off,
    `numerics.stiff`) too."""
    from numba.core.dispatcher import Dispatcher  # here: the module runs without numba

    from aeroflut.studies.study import sweep_point

    _kernels.warm_up()
    kernels = [k for module in (chain, dense, direct, eigen, pair, secant)
               for k in vars(module).values() if isinstance(k, Dispatcher)]
    assert {direct._log_det_expm, eigen._eig_stack, secant._secant_expm, chain._log_det_chain,
            chain._chain_transfer, pair.split_stack, pair.pair_rates} <= set(kernels)
    before = [len(k.signatures) for k in kernels]
    wing = load_config(CONFIGS / "goland.yaml", ["structure.warping=restrained"])
    flutter(wing)
    stiff = load_config(CONFIGS / "goland.yaml", ["structure.warping=restrained",
                                                  "structure.beam.EGamma=1e-6"])
    flutter(stiff)
    aeroflut.divergence(stiff)
    aeroflut.clear_caches()
    for r in (10.0, 10.1):
        sweep_point(load_config(CONFIGS / "goland_wr_shear.yaml", [f"structure.shear.R={r}"]))
    span = ["segments=[{length: 3.048}, {length: 3.048, geometry: {chord: [1.8288, 1.2]}}]",
            "stores=[{at: 6.096, mass: 20.0, offset: 0.1}]"]
    flutter(load_config(CONFIGS / "goland.yaml", span))
    for m in (20.0, 20.5):
        sweep_point(load_config(CONFIGS / "goland.yaml", [*span, f"stores.0.mass={m}"]))
    assert [len(k.signatures) for k in kernels] == before


def _run(code: str, **env) -> str:
    import os
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, **env}, timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_without_numba_the_library_gives_the_same_answers(goland):
    """The NumPy/SciPy twins of the kernels (numba not importable): the same flutter
    point and divergence speed as the compiled kernels."""
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import aeroflut\n"
        "from aeroflut.numerics import kernels\n"
        "assert kernels.log_det_expm is None and kernels.secant_expm is None\n"
        f"w = aeroflut.load_config({str(CONFIGS / 'goland.yaml')!r})\n"
        f"d = aeroflut.load_config({str(CONFIGS / 'goland_forward15.yaml')!r})\n"
        "f = aeroflut.flutter(w, search='modal').flutter\n"
        "print(repr(f.speed), repr(f.frequency), repr(aeroflut.divergence(d).speed))\n"
    )
    speed, frequency, divergence = map(float, _run(code).split())
    f = flutter(goland, search="modal").flutter
    d = aeroflut.divergence(load_config(CONFIGS / "goland_forward15.yaml")).speed
    assert speed == pytest.approx(f.speed, rel=1e-12)
    assert frequency == pytest.approx(f.frequency, rel=1e-12)
    assert divergence == pytest.approx(d, rel=1e-12)


def test_kernels_compile_without_a_writable_cache():
    """No writable numba cache location (here: none allowed): the kernels are compiled
    without the disk cache instead of failing the import; with one, they use it."""
    code = ("from aeroflut.numerics.kernels import direct\n"
            "print(type(direct._log_det_expm._cache).__name__)\n")
    assert _run(code, NUMBA_CACHE_LOCATOR_CLASSES="UserProvidedCacheLocator").strip() \
        == "NullCache"
    assert type(direct._log_det_expm._cache).__name__ != "NullCache"


def _expm_oracle(A):
    """expm(A) to 40 digits (mpmath)."""
    from mpmath import mp

    with mp.workdps(40):
        return np.array(mp.expm(mp.matrix(A.tolist())).tolist(), dtype=complex)


def _badly_scaled(rng, n, norm, complex_):
    """A random (n, n) matrix of 1-norm ``norm`` whose rows and columns are scaled up to
    10^3 apart (as the short pieces of a chain: 1-norm ~10 to 100 times the spectral
    radius)."""
    A = rng.standard_normal((n, n))
    if complex_:
        A = A + 1j * rng.standard_normal((n, n))
    D = rng.permutation(np.logspace(-1.5, 1.5, n))
    A = D[:, None] * A / D[None, :]
    return A * (norm / np.abs(A).sum(axis=0).max())


@pytest.mark.parametrize("complex_", [False, True])
def test_balanced_expm_against_a_40_digit_oracle(complex_):
    """`dense.expm_balanced` (the chains' factors) on badly scaled matrices of every
    degree's range and beyond (squarings): accurate to the unit roundoff of the largest
    entry, as `dense.expm` is at best."""
    rng = np.random.default_rng(5 + complex_)
    for norm in (0.005, 0.1, 0.5, 1.5, 4.0, 30.0, 300.0):
        for _ in range(3):
            A = _badly_scaled(rng, 6, norm, complex_)
            W = np.empty((6, 6, 6), dtype=A.dtype)
            ref = _expm_oracle(A)
            R = dense.expm_balanced(A, dense.PADE13, dense.THETA13, W)
            assert np.abs(R - ref).max() < 2e-14 * np.abs(ref).max(), norm


def test_balance_is_exact():
    """`dense.balance` scales by powers of two only: D^-1 A D without rounding."""
    rng = np.random.default_rng(3)
    for complex_ in (False, True):
        A = _badly_scaled(rng, 6, 50.0, complex_)
        B, d = A.copy(), np.empty(6)
        dense.balance(B, d)
        assert np.array_equal(np.log2(d), np.round(np.log2(d)))
        assert np.array_equal(B, A / d[:, None] * d[None, :])
        assert np.abs(B).sum(axis=0).max() < 0.2 * np.abs(A).sum(axis=0).max()


def test_matmul_has_the_bits_of_the_dot_product_loop():
    """`dense.matmul` (row by row, vectorised) sums every entry in the order of the dot
    product ``((a_i0 b_0j + a_i1 b_1j) + ...)``: the bits of the scalar loop."""
    rng = np.random.default_rng(11)
    for A in (rng.standard_normal((2, 7, 7)), rng.standard_normal((2, 7, 7)) * (1 + 1j)):
        out = np.empty_like(A[0])
        dense.matmul(A[0], A[1], out)
        ref = np.empty_like(out)
        for i in range(7):
            for j in range(7):
                s = A[0, i, 0] * A[1, 0, j]
                for k in range(1, 7):
                    s += A[0, i, k] * A[1, k, j]
                ref[i, j] = s
        assert np.array_equal(out, ref)
