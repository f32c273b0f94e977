"""Record fields as a reader names them: worded labels, values in the unit a
reader expects.

A record key carries its unit as a suffix (``pressure_angle_rad``,
``jump_height_m``); the report's label drops the suffix and the underscores
(``pressure angle``), and the value is shown in the reader's unit: angles in
degrees, lengths in mm below half a metre and in metres above (a jump height
of 1.000 m, a rim of 2 mm), torques in mN m, masses in g, durations in
minutes and hours.  An unset value reads ``not set``, an empty one ``none``,
never ``None`` or ``{}``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

from aerotail.report.blocks import Row, Table, row
from aerotail.report.formatting import degrees_range, duration, is_number, unit_suffix
from geomtools.units import to_unit

__all__ = ["field_label", "input_rows", "reader_value", "strip_unit", "worded_table"]

#: Unit suffix of a record key -> its kind, compound suffixes first.
_SUFFIX_KIND = (
    ("_rad_per_s", "angular speed"), ("_per_rad", "per angle"), ("_m_per_s", "speed"), ("_kg_per_m3", "density"),
    ("_m2", "area"), ("_m3", "volume"), ("_Nm", "torque"), ("_N_m", "torque"), ("_Pa", "stress"),
    ("_rad", "angle"), ("_deg", "angle deg"), ("_kg", "mass"), ("_mm", "length mm"), ("_m", "length"),
    ("_g", "mass g"), ("_pct", "percent"), ("_s", "duration"), ("_W", "power"),
)

#: Labels where the key, unsuffixed, would not say enough.
_LABELS = {
    "np": "processes per case", "g0": "ratio at the start (g0)", "slope": "ratio slope",
    "rig_designs": "the ten rig designs a.1 to e.2", "omega": "tail speed ω", "speed": "free-stream speed",
    "metric": "ranked by", "set": "solver settings", "cd": "C_d to use without CFD", "executor": "runs on",
    "mode": "CFD mode", "partition": "Slurm partition", "max_parallel": "cases at once",
    "time_limit": "time limit per case", "run": "run", "choose": "search transmission and teeth together",
    "ratio_table": "ratio table", "expression": "ratio expression", "measured_torques": "measured torque",
    "max_width": "largest width", "max_reach": "largest reach", "max_rim": "largest rim", "min_rim": "smallest rim",
    "min_rib": "smallest rib", "min_tip_gap": "smallest gap between rib tips", "min_ribs": "fewest ribs",
    "max_ribs": "most ribs", "extents": "width and reach measured on", "frame_length": "frame length (budget)",
    "pendulum_moment": "pendulum moment M_g", "slice": "slice the parts", "pinion_teeth": "pinion teeth",
    "pinion_module": "pinion module", "rack_teeth": "rack teeth", "centre_distance": "centre distance",
    "driving": "driving gear teeth", "driven": "driven gear teeth", "formats": "file formats",
    "body_mass": "body mass", "jump_height": "jump height", "name": "name", "source": "source",
    "designs": "designs besides the rig's",
}

#: Metric keys and other enumerated words a reader should not see raw.
_WORDS = {"tau_amv": "τ AMV (mass-averaged velocity model)", "tau_point": "τ point (point model)",
          "tau_distributed": "τ distributed (strip model)", "tau_cfd": "τ CFD (spinning tail)"}


def strip_unit(key: str) -> str:
    """``key`` without its unit suffix: ``jump_height_m`` -> ``jump_height``."""
    for suffix, _ in _SUFFIX_KIND:
        if key.endswith(suffix) and len(key) > len(suffix):
            return key[: -len(suffix)]
    return key


def _kind(key: str) -> str | None:
    return next((kind for suffix, kind in _SUFFIX_KIND if key.endswith(suffix) and len(key) > len(suffix)), None)


def field_label(key: str) -> str:
    """The words for a record key: ``pressure_angle_rad`` -> ``pressure angle``."""
    bare = strip_unit(str(key))
    return _LABELS.get(bare, bare.replace("_", " "))


#: Lengths a reader thinks of in metres whatever their size.
_METRES = ("jump_height", "stroke")


def _number(value: float, kind: str | None, key: str = "") -> str:
    if kind == "length" and strip_unit(key) in _METRES:
        return f"{value:.3f} m"
    if kind == "angle":
        return f"{math.degrees(value):.4g}°"
    if kind == "length":
        return f"{value * 1e3:.4g} mm" if abs(value) < 0.5 else f"{value:.3f} m"
    if kind == "torque":
        return f"{value * 1e3:.4g} mN m"
    if kind == "mass":
        return f"{value * 1e3:.4g} g" if abs(value) < 1.0 else f"{value:.3f} kg"
    if kind == "duration":
        return duration(value)
    simple = {"angular speed": "rad/s", "per angle": "1/rad", "speed": "m/s", "density": "kg/m3", "area": "cm2",
              "volume": "cm3", "stress": "MPa", "angle deg": "deg", "length mm": "mm", "mass g": "g",
              "percent": "%", "power": "W"}
    if kind in simple:
        unit = simple[kind]
        shown = value if kind in ("angle deg", "length mm", "mass g", "percent", "power") else to_unit(value, unit)
        return f"{shown:.4g}" + unit_suffix(unit)
    return f"{value:.4g}" if isinstance(value, float) else f"{value:,d}"


def reader_value(key: str, value, none: str = "not set") -> str:
    """A record value as a reader expects it, in the unit its key names."""
    kind = _kind(str(key))
    if value is None:
        return none
    if isinstance(value, bool):
        return "yes" if value else "no"
    if is_number(value) and math.isfinite(value):
        return _number(value, kind, str(key))
    if isinstance(value, str):
        return _WORDS.get(value, value)
    if isinstance(value, dict):
        if not value:
            return "none"
        return ", ".join(f"{field_label(k)} {reader_value(k, v, none)}" for k, v in value.items())
    if isinstance(value, (list, tuple)):
        if not value:
            return "none"
        if kind == "angle" and len(value) == 2 and all(is_number(v) for v in value):
            return degrees_range(value)
        if all(is_number(v) for v in value) and kind:
            shown = [reader_value(key, v, none) for v in value]
            unit = shown[0].split(" ", 1)[1] if " " in shown[0] else ""
            return " × ".join(s.split(" ", 1)[0] for s in shown) + (f" {unit}" if unit else "")
        return ", ".join(reader_value(key, v, none) for v in value)
    return str(value)


def _leaves(data: dict, path: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], str, object]]:
    """``(parents, key, value)`` of nested plain data; a dict keyed by names
    (``measured_torques_Nm``: {"a.1": ...}) gives one leaf per name, in the
    parent's unit."""
    for key, value in data.items():
        key = str(key)
        if isinstance(value, dict) and value and not _kind(key):
            yield from _leaves(value, path + (key,))
        elif isinstance(value, dict) and value:
            for name, item in value.items():
                yield path, f"{key}\0{name}", item
        else:
            yield path, key, value


def _label_and_value(key: str, value, none: str) -> tuple[str, str]:
    if "\0" in key:
        parent, name = key.split("\0", 1)
        return f"{field_label(parent)} of {name}", reader_value(parent, value, none)
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return field_label(key), "; ".join(reader_value(key, v, none) for v in value)
    return field_label(key), reader_value(key, value, none)


def worded_table(data: dict, header: tuple[str, str] = ("setting", "value"), none: str = "not set") -> Table:
    """Nested plain data as one worded row per leaf, each value in a reader's unit."""
    rows = []
    for path, key, value in _leaves(data):
        label, shown = _label_and_value(key, value, none)
        rows.append(row(", ".join([field_label(p) for p in path] + [label]), shown))
    return Table(header, tuple(rows))


def input_rows(inputs: dict, skip: tuple[str, ...] = ()) -> tuple[Row, ...]:
    """The study's inputs as ``(table of the study file, setting, value)`` rows."""
    rows = []
    for path, key, value in _leaves({k: v for k, v in inputs.items() if k not in skip}):
        label, shown = _label_and_value(key, value, "not set")
        table = (f"[{path[0]}]" if path else "[measured]" if key.startswith("measured_torques")
                 else "[[design]]" if key == "designs" else "top level")
        rows.append(row(table, ", ".join([field_label(p) for p in path[1:]] + [label]), shown))
    return tuple(rows)
