"""Recorded OpenFOAM output, and helpers, shared by the table, force and residual tests.

Golden files live in tests/cfd_cases/data/openfoam/<layout>/postProcessing: one real
v1912 run (``v1912_real``) and hand-made files for the other layouts.
"""

from pathlib import Path

DATA = Path(__file__).resolve().parent / "cfd_cases" / "data" / "openfoam"
REAL = DATA / "v1912_real"

VECTOR = ("x", "y", "z")


def vector_names(prefix, parts):
    """Column names ``<prefix><part>_<x|y|z>`` of vector groups, in order."""
    return tuple(f"{prefix}{part}_{c}" for part in parts for c in VECTOR)


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path``, making its folders; returns the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path
