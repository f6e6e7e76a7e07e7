"""Which kernels evaluate the determinants: numba's compiled ones or their NumPy/SciPy twins.

Chosen once per process, when the kernels are first imported (`kernels.jit`), by the
environment variable ``AEROFLUT_KERNELS``:

    compiled  numba's kernels (the default): an evaluation several times faster, but
              loading them costs a fresh process 0.7-1 s (numba's own start-up, then its
              cached machine code): sweeps, samples, studies, the optimiser, the API
    numpy     the NumPy/SciPy twins (scipy's ``expm``, numpy's ``slogdet`` and ``eig``, the
              Python secant), numba not even imported; the values agree with the
              compiled ones to round-off (tests/unit/test_backend.py: 1e-10 relative)
    auto      the command line's one-answer commands (`aeroflut.cli`): resolved to
              ``numpy`` for a wing whose determinant is one uniform operator of a strip
              theory (a direct expm: the twins answer a Goland flutter before numba would
              have loaded), with SciPy's BLAS on one thread (`TWIN_BLAS`), and to
              ``compiled`` for a chain of pieces (segments, stores, a taper: many expm an
              evaluation) or a lifting surface, by `resolve_auto` once the problem is
              read; unresolved when the kernels are imported, it means ``compiled

Where numba cannot be imported the twins run whatever the variable says.
"""

from __future__ import annotations

import os

from ..errors import ConfigError

#: the environment variable that chooses the kernels
KERNELS = "AEROFLUT_KERNELS"
#: its values (module docstring)
COMPILED, NUMPY, AUTO = "compiled", "numpy", "auto"
CHOICES = (COMPILED, NUMPY, AUTO)
#: the BLAS of the twins ``auto`` chooses: one thread. Their expm is thousands of products
#: of 8 x 8 matrices, which OpenBLAS's thread pool makes ten times slower on a busy
#: machine (a Goland flutter: 10.7 s instead of 1.0 s at a load of 3.7 on 2 cores); set
#: before SciPy loads its OpenBLAS (the user's own setting kept)
TWIN_BLAS = {"OPENBLAS_NUM_THREADS": "1"}


def requested() -> str:
    """The kernels ``AEROFLUT_KERNELS`` asks for (`CHOICES`; unset: `COMPILED`); a
    ConfigError naming the variable, its value and the choices for any other value."""
    value = os.environ.get(KERNELS, COMPILED)
    if value not in CHOICES:
        raise ConfigError(KERNELS, value, f"must be one of {', '.join(CHOICES)} (an "
                          "environment variable)")
    return value


def resolve_auto(one_operator: bool) -> None:
    """Turn ``AEROFLUT_KERNELS=auto`` into `NUMPY` (with `TWIN_BLAS`) where every
    determinant is of one uniform operator (``one_operator``), else into `COMPILED`; any
    other value is left as it is. Called by the command line on the problem it has read,
    before anything imports the kernels or SciPy's linear algebra."""
    if os.environ.get(KERNELS) != AUTO:
        return
    os.environ[KERNELS] = NUMPY if one_operator else COMPILED
    if one_operator:
        for name, value in TWIN_BLAS.items():
            os.environ.setdefault(name, value)
