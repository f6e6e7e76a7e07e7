"""Quasi-steady strip theory: the strip loads with C(k) = 1, the textbook comparison
(docs/theory.md section 4.6; Bisplinghoff, Ashley & Halfman, Aeroelasticity, 1955).

The circulatory lift follows the downwash at the three-quarter chord without the lag of
the shed wake: Theodorsen's C(k) is replaced by its k -> 0 limit 1. Every apparent-mass
term, Barmby's sweep terms and Yates' c_l_alpha and a_c stay those of `strip`, so the
two theories agree at rest (divergence, static response) and part as k grows.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from .strip import StripTheory


class QuasiSteadyTheory(StripTheory):
    """`StripTheory` with the lift deficiency C(k) = 1 (module docstring)."""

    name: ClassVar[str] = "quasi-steady"
    title: ClassVar[str] = "quasi-steady"

    @staticmethod
    def lift_deficiency(k):
        """C(k) = 1 [-] at every reduced frequency k (the shape of k, complex)."""
        return np.ones_like(np.asarray(k, dtype=float), dtype=complex)
