"""The record of a built pair, ``mesh_check.json``, and its checked reader.

:func:`gears.pair.write_pair` writes the record of
:meth:`gears.pair.GearPair.check_record` under :data:`MESH_CHECK_SCHEMA`
(:mod:`geomtools.records`); :meth:`MeshCheck.from_record` reads one back,
checking the keys a reader acts on: the verdict and its flag, the working
ranges, the teeth cut on each gear, the module, the reasons and warnings,
and the files the folder holds.  The rest of the record (per-tooth and
per-sample detail) is for people and is not checked.
"""

from __future__ import annotations

from dataclasses import dataclass

from gears.limits import MAX_TEETH
from gears.meshing import MeshVerdict
from geomtools.records import Fields, Schema, read_record

__all__ = ["MESH_CHECK_SCHEMA", "MeshCheck"]

#: Schema of ``mesh_check.json``.
MESH_CHECK_SCHEMA = Schema("aerotail-gear-mesh-check", 1)


def _angle_range(fields: Fields, value, key: str, optional: bool = False):
    """``(start, end)`` rad from a list of two finite numbers, start <= end (None if optional and null)."""
    if value is None and optional:
        return None
    if not isinstance(value, list) or len(value) != 2:
        fields.fail(f"'{key}' must be a list [start, end] of two angles in rad, got "
                    f"{'null' if value is None else type(value).__name__}")
    start = fields.number(value[0], f"{key}[0]")
    end = fields.number(value[1], f"{key}[1]")
    if end < start:
        fields.fail(f"'{key}' must run forwards, got [{start:g}, {end:g}] rad")
    return start, end


def _texts(fields: Fields, value, key: str) -> tuple[str, ...]:
    """A list of strings as a tuple."""
    if not isinstance(value, list):
        fields.fail(f"'{key}' must be a list of strings")
    return tuple(fields.text(item, f"{key}[{i}]") for i, item in enumerate(value))


@dataclass(frozen=True)
class MeshCheck:
    """What ``mesh_check.json`` says of a pair (SI units).

    Attributes
    ----------
    verdict : MeshVerdict
    meshes : bool
        True exactly when the verdict is "meshes".
    working_range_rad : (float, float) or None, rad
        Driving angles over which the pair drives (None: nowhere).
    pitch_working_range_rad : (float, float), rad
        Driving angles over which the pitch curves can carry teeth.
    driving_teeth, driven_teeth : int
        Teeth cut on each gear.
    module_m : float, m
    closed : bool
        True for a periodic pair.
    reasons, warnings : tuple of str
        Why the pair does not mesh (empty when it does); what to look at.
    files : dict of str to str
        Key to the name of each file written, relative to the record's folder.
    """

    verdict: MeshVerdict
    meshes: bool
    working_range_rad: tuple[float, float] | None
    pitch_working_range_rad: tuple[float, float]
    driving_teeth: int
    driven_teeth: int
    module_m: float
    closed: bool
    reasons: tuple[str, ...]
    warnings: tuple[str, ...]
    files: dict

    @classmethod
    def from_record(cls, path) -> MeshCheck:
        """Read and check the ``mesh_check.json`` at ``path``.

        Raises
        ------
        geomtools.records.RecordFileError
            For a file that is not a record of :data:`MESH_CHECK_SCHEMA`, a
            missing key, a value of the wrong type or range (NaN included), a
            flag ``meshes`` that contradicts the verdict, or a pair said to
            mesh without a working range.
        """
        record = read_record(path, MESH_CHECK_SCHEMA)
        fields = Fields(path)
        verdict = MeshVerdict(fields.choice(fields.entry(record, "verdict"), "verdict",
                                            list(MeshVerdict)))
        meshes = fields.flag(fields.entry(record, "meshes"), "meshes")
        if meshes != (verdict is MeshVerdict.MESHES):
            fields.fail(f"'meshes' is {str(meshes).lower()} but the verdict is {verdict.value!r}")
        working = _angle_range(fields, fields.entry(record, "working_range_rad"),
                               "working_range_rad", optional=True)
        if meshes and working is None:
            fields.fail("'working_range_rad' is null, but the pair is said to mesh")
        teeth = fields.mapping(fields.entry(record, "teeth"), "teeth")
        counts = {}
        for gear in ("driving", "driven"):
            entry = fields.mapping(fields.entry(teeth, gear, "teeth"), f"teeth.{gear}")
            counts[gear] = fields.whole(fields.entry(entry, "teeth", f"teeth.{gear}"),
                                        f"teeth.{gear}.teeth", 1, MAX_TEETH)
        files = fields.mapping(fields.entry(record, "files"), "files")
        return cls(
            verdict=verdict,
            meshes=meshes,
            working_range_rad=working,
            pitch_working_range_rad=_angle_range(fields, fields.entry(record, "pitch_working_range_rad"),
                                                 "pitch_working_range_rad"),
            driving_teeth=counts["driving"],
            driven_teeth=counts["driven"],
            module_m=fields.number(fields.entry(record, "module_m"), "module_m", positive=True),
            closed=fields.flag(fields.entry(record, "closed"), "closed"),
            reasons=_texts(fields, fields.entry(record, "reasons"), "reasons"),
            warnings=_texts(fields, fields.entry(record, "warnings"), "warnings"),
            files={key: fields.file_name(name, f"files.{key}", optional=False)
                   for key, name in files.items()},
        )
