"""The one error family of aeroflut.

`ConfigError` is raised for bad input (the CLI maps it to one stderr line, exit 2);
`AeroflutError` is the base of everything the library raises on purpose.
"""

from __future__ import annotations

from typing import Any


class AeroflutError(Exception):
    """Base class of the errors aeroflut raises on purpose."""


class ConfigError(AeroflutError, ValueError):
    """Bad input: names the key, the value found and what is allowed.

    >>> str(ConfigError("geometry.sweep", 95, "must be in (-90, 90) deg"))
    'geometry.sweep = 95: must be in (-90, 90) deg'
    """

    def __init__(self, key: str, value: Any, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(f"{key} = {value!r}: {allowed}" if key else f"{value!r}: {allowed}")


class SolverError(AeroflutError, RuntimeError):
    """A numerical failure the solver could not recover from (CLI exit 1)."""
