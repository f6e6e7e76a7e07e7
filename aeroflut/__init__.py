"""aeroflut: exact flutter and divergence of swept, anisotropic (composite) wings.

The modules, in the order data flows through them (each imports only earlier ones)::

    errors       the one error family (ConfigError for bad input)
    laminate     classical lamination theory: plies -> A, B, D -> 6x6 section C
    section      condensed sectional stiffness (bending block + shear compliance)
    wing         the frozen Wing the solvers take
    config       YAML -> validated Wing (units, ranges, unknown keys)
    aero         Theodorsen / Barmby strip loads (harmonic and static)
    operator     the first-order ODE operator A(p) = A0 + p A1
    determinant  the exact cantilever determinant, stable for stiff A
    roots        root finders on log-determinants
    modes        natural frequencies (V = 0)
    flutter      V-g-f branch tracking + exact (k, omega) refinement
    divergence   static determinant, smallest positive root
    plots        V-g-f and mode-shape figures
    cli          the `aeroflut` command (thin)
"""

from .config import load_config, wing_from_dict  # YAML -> Wing
from .divergence import DivergenceResult, divergence  # static instability
from .errors import AeroflutError, ConfigError  # error family
from .flutter import FlutterPoint, FlutterResult, flutter  # dynamic instability
from .modes import ModesResult, natural_frequencies  # in-vacuo modes
from .wing import Analysis, Wing  # the model

__all__ = [
    "AeroflutError",
    "Analysis",
    "ConfigError",
    "DivergenceResult",
    "FlutterPoint",
    "FlutterResult",
    "ModesResult",
    "Wing",
    "divergence",
    "flutter",
    "load_config",
    "natural_frequencies",
    "wing_from_dict",
]
__version__ = "0.1.0"
