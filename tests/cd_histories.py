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


#: The fields a k-epsilon run of simpleFoam solves, in the order its log names them.
LOG_FIELDS = ("Ux", "Uy", "Uz", "p", "epsilon", "k")


def solver_log(levels) -> str:
    """A simpleFoam log whose step ``i + 1`` solves every field of :data:`LOG_FIELDS`
    at the initial residual ``levels[i]``."""
    lines = ["Starting time loop", ""]
    for i, level in enumerate(levels):
        lines += [f"Time = {i + 1}", ""]
        lines += [f"smoothSolver:  Solving for {name}, Initial residual = {level:.8g}, Final residual = "
                  f"{level / 10:.8g}, No Iterations 2" for name in LOG_FIELDS]
        lines += ["ExecutionTime = 0.1 s  ClockTime = 0 s", ""]
    return "\n".join(lines) + "\n"


def falling(n: int) -> np.ndarray:
    """Initial residuals of a healthy run: 0.1 falling tenfold every 90 iterations."""
    return 0.1 * 10.0 ** (-np.arange(n) / 90.0)


def stalled(n: int, seed: int = 0) -> np.ndarray:
    """Initial residuals that stall at 2e-2 to 5e-2, as a whole-tunnel cup's U did."""
    return 10.0 ** np.random.default_rng(seed).uniform(np.log10(2e-2), np.log10(5e-2), n)
