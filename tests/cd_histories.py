"""Synthetic C_d histories shaped like the 2 x 2 cm plate's ci run, for the
stopping-rule and runner tests."""

import numpy as np

#: The 2 x 2 cm plate's ci run as the issue saw it: C_d 1.166, window std 0.00015.
PLATE_CD = 1.166
PLATE_STD = 1.5e-4
TOL = 1e-3
WINDOW = 50


def plate_like(seed: int, n: int = 300) -> np.ndarray:
    """A settled C_d: the plate's noise plus a tiny wiggle of a 7-iteration period."""
    i = np.arange(n)
    rng = np.random.default_rng(seed)
    return PLATE_CD + PLATE_STD * rng.standard_normal(n) + 5e-5 * np.sin(2 * np.pi * i / 7)
