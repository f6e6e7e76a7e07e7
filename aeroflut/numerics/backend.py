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
              ``numpy`` for a wing whose determinant is one uniform operator (a direct
              expm: the twins answer a Goland flutter before numba would have loaded)
              and to ``compiled`` for a chain of pieces (segments, stores, a taper: many
              expm an evaluation) by `resolve_auto` once the problem is read; unresolved
              when the kernels are imported, it means ``compiled``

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


def requested() -> str:
    """The kernels ``AEROFLUT_KERNELS`` asks for (`CHOICES`; unset: `COMPILED`); a
    ConfigError naming the variable, its value and the choices for any other value."""
    value = os.environ.get(KERNELS, COMPILED)
    if value not in CHOICES:
        raise ConfigError(KERNELS, value, f"must be one of {', '.join(CHOICES)} (an "
                          "environment variable)")
    return value


def resolve_auto(one_operator: bool) -> None:
    """Turn ``AEROFLUT_KERNELS=auto`` into `NUMPY` where every determinant is of one
    uniform operator (``one_operator``), else into `COMPILED`; any other value is left
    as it is. Called by the command line on the problem it has read, before anything
    imports the kernels."""
    if os.environ.get(KERNELS) == AUTO:
        os.environ[KERNELS] = NUMPY if one_operator else COMPILED
