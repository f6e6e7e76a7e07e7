"""aeroflut: exact flutter and divergence of swept, anisotropic (composite) wings.

The modules, in the order data flows through them (each imports only earlier ones)::

    errors       the one error family (ConfigError for bad input)
    laminate     classical lamination theory: plies -> A, B, D -> 6x6 section C
    section      condensed sectional stiffness (bending block + shear compliance)
    wing         the frozen Wing the solvers take
    keys         dotted keys into nested configs (--set, sweeps)
    config       YAML -> validated Wing (units, ranges, unknown keys)
    aero         Theodorsen / Barmby strip loads (harmonic and static)
    operator     the first-order ODE operator A(p) = A0 + p A1
    _kernels     compiled (numba) expm + log det and eig of small stacks, the hot loops
    determinant  the exact cantilever determinant, stable for stiff A
    roots        root finders and zero counts on log-determinants
    modes        natural frequencies (V = 0), none missed
    modal        the exact-mode reduced model (generalized M, K, Q(k))
    flutter      V-g-f branch tracking + exact (k, omega) refinement
    divergence   static determinant, smallest positive root
    static       subcritical static aeroelastic response (D^ Y = B)
    pk           modal p-k baseline (assumed exact modes, NASTRAN-style)
    plots        V-g-f and mode-shape figures of one wing
    sweep        generic parametric sweeps (grid, CSV, resume, process/Dask pools)
    study        wing sweeps, study files and their plots
    figures      the paper's Figs. 2-12 as studies
    bench        `make bench`: cost per flutter point
    cli          the `aeroflut` command (thin)
"""

from .config import load_config, wing_from_dict  # YAML -> Wing
from .divergence import DivergenceResult, divergence  # static instability
from .errors import AeroflutError, ConfigError  # error family
from .flutter import FlutterPoint, FlutterResult, flutter  # dynamic instability
from .modes import ModesResult, natural_frequencies  # in-vacuo modes
from .pk import pk_flutter  # modal p-k baseline
from .static import StaticResult, static_response  # static aeroelastic response
from .study import run_study, wing_sweep  # parametric studies
from .wing import Analysis, Wing  # the model

__all__ = [
    "AeroflutError",
    "Analysis",
    "ConfigError",
    "DivergenceResult",
    "FlutterPoint",
    "FlutterResult",
    "ModesResult",
    "StaticResult",
    "Wing",
    "divergence",
    "flutter",
    "load_config",
    "natural_frequencies",
    "pk_flutter",
    "run_study",
    "static_response",
    "wing_from_dict",
    "wing_sweep",
]
__version__ = "0.1.0"
