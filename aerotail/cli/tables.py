"""The human form of a record: its keys in words, the unit once, the values formatted.

A command's record keeps SI values with the unit in each key
(``speed_m_per_s``, ``frontal_area_m2``), which is what ``--json`` prints.
Its table says the same in words: ``speed | 16 | m/s``, ``frontal area |
4 | cm^2``.  :func:`worded_rows` does that for any record, so that no
command's table shows a raw key, a ``None`` or an unformatted float.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from enum import Enum
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["label", "value_text", "worded_rows"]

#: Key endings -> (unit shown, factor from the SI value to the shown one).
#: Longest first: ``_m2_per_s`` before ``_per_s`` before ``_s``.
_UNITS = (
    ("_m2_per_s3", "m^2/s^3", 1.0), ("_m2_per_s2", "m^2/s^2", 1.0), ("_m2_per_s", "m^2/s", 1.0),
    ("_kg_per_m3", "kg/m^3", 1.0), ("_kg_per_m2", "kg/m^2", 1.0), ("_N_s_per_m", "N s/m", 1.0),
    ("_rad_per_s", "rad/s", 1.0), ("_m_per_s", "m/s", 1.0), ("_per_rad", "1/rad", 1.0), ("_per_m", "1/m", 1.0),
    ("_N_m", "mN m", 1e3), ("_Nm", "mN m", 1e3), ("_m2", "cm^2", 1e4), ("_m3", "cm^3", 1e6),
    ("_mm", "mm", 1.0), ("_cm", "cm", 1.0), ("_deg", "deg", 1.0), ("_rad", "deg", 180.0 / math.pi),
    ("_kg", "g", 1e3), ("_m", "mm", 1e3), ("_s", "s", 1.0), ("_N", "N", 1.0), ("_W", "W", 1.0),
    ("_Pa", "Pa", 1.0), ("_pct", "%", 1.0), ("_percent", "%", 1.0),
)

#: Words a key's parts stand for, where the part alone would not say it.
_WORDS = {
    "cd": "C_d", "rho": "density", "nu": "kinematic viscosity", "n procs": "cores",
    "y plus": "y+", "reynolds number": "Reynolds number", "openfoam": "OpenFOAM", "cfd": "CFD",
    "stl": "STL", "dir": "folder", "ok": "passed", "std": "spread (std)", "sha256": "SHA-256",
    "inlet k": "inlet turbulent kinetic energy k", "inlet epsilon": "inlet dissipation rate epsilon",
    "n ribs": "ribs", "ref": "reference", "gci": "GCI", "json": "JSON", "csv": "CSV", "di": "DI",
}


def _unit_of(key: str) -> tuple[str, str, float]:
    """``(words of the key without its unit, unit, factor)``."""
    for ending, unit, factor in _UNITS:
        if key.endswith(ending) and len(key) > len(ending):
            return key[: -len(ending)], unit, factor
    return key, "", 1.0


def _words(stem: str) -> str:
    text = re.sub(r"(?<=[a-z])(?=[A-Z])", " ", stem).replace("_", " ").strip()
    lowered = text.lower()
    if lowered in _WORDS:
        return _WORDS[lowered]
    return " ".join(_WORDS.get(part.lower(), part) for part in text.split())


def label(key: str) -> tuple[str, str, float]:
    """A record key in words, its unit and the factor to that unit.

    ``label("speed_m_per_s") == ("speed", "m/s", 1.0)``;
    ``label("frontal_area_m2") == ("frontal area", "cm^2", 1e4)``.
    """
    stem, unit, factor = _unit_of(str(key))
    return _words(stem), unit, factor


def value_text(value: Any, factor: float = 1.0) -> str:
    """One value as a table cell: numbers to 4 significant digits, None as ``-``,
    booleans as yes / no, short lists joined, longer ones counted."""
    if isinstance(value, (np.generic, np.ndarray)):
        value = value.tolist()
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, Enum):
        return value_text(value.value)
    if isinstance(value, int) and factor == 1.0:
        return f"{value:,}" if abs(value) >= 10_000 else str(value)
    if isinstance(value, (int, float)):
        number = float(value) * factor
        if not math.isfinite(number):
            return "-"
        return f"{number:,.0f}" if 1e4 <= abs(number) < 1e9 else f"{number:.4g}"
    if isinstance(value, PurePath):
        return str(value)
    if isinstance(value, (list, tuple)):
        if len(value) <= 4 and all(not isinstance(v, (Mapping, list, tuple)) for v in value):
            return ", ".join(value_text(v, factor) for v in value) if value else "none"
        return f"{len(value)} items"
    if isinstance(value, Mapping):
        return f"{len(value)} entries"
    text = str(value)
    # A string value that is a key-like word (``not_converged``) in words too.
    return text.replace("_", " ") if re.fullmatch(r"[a-z]+(_[a-z0-9]+)+", text) else text


def worded_rows(record: Mapping, prefix: str = "") -> list[tuple[str, str, str]]:
    """``(quantity, value, unit)`` rows of ``record``; a nested record's keys
    follow its own name (``mesh: max iterations``), one level deep."""
    rows = []
    for key, value in record.items():
        words, unit, factor = label(key)
        name = f"{prefix}{words}"
        if isinstance(value, Mapping) and not prefix and value:
            rows.extend(worded_rows(value, prefix=f"{name}: "))
            continue
        rows.append((name, value_text(value, factor), unit if value is not None else ""))
    return rows
