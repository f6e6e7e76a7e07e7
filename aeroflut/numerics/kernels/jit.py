"""How every kernel is compiled: numba's ``njit`` with its disk cache, or not at all.

numba is a dependency, but where it cannot be imported (a Python it does not support
yet, a broken LLVM install), or ``AEROFLUT_KERNELS=numpy`` asks for the twins
(`numerics.backend`: numba is then not even imported), `njit` is None, `compiled` leaves
each function as plain Python, and the package's entry points (`numerics.kernels`) fall
back to their NumPy/SciPy twins.

Compiled code is cached on disk by numba (``cache=True``): in ``NUMBA_CACHE_DIR`` if set,
else in ``__pycache__`` next to the kernel's module, else in the user's cache directory.
Where none is writable (a read-only install without a home directory) the kernels are
compiled at each start instead (a few seconds), never an error.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from ..backend import NUMPY, requested

if requested() == NUMPY:
    njit = None
else:
    try:
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency; keep the library usable
        njit = None

F = TypeVar("F", bound=Callable[..., Any])


def compiled(**options: Any) -> Callable[[F], F]:
    """A decorator: ``njit(fn, **options)`` with numba's disk cache where it has a writable
    location (module docstring), else without it; ``fn`` itself where numba is missing."""

    def decorate(fn: F) -> F:
        if njit is None:
            return fn
        try:
            return njit(cache=True, **options)(fn)
        except RuntimeError:  # numba: "cannot cache function ...: no locator available"
            return njit(**options)(fn)

    return decorate
