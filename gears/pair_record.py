"""The design a built pair's folder was made from, read back and held to its files.

A folder of :func:`gears.pair.write_pair` holds ``mesh_check.json`` (the
verdict, and under ``design`` every :class:`~gears.pair.GearPairDesign`
field) and ``pitch_curves.csv`` (the designed curves).  Whatever reads the
folder back to rebuild or simulate the pair (``gears strength``, ``gears
simulate --pair``, a study's gear stage) reads it through
:func:`read_pair_record`, which treats the record as input:

- every field of ``design`` is checked as ``gears build`` checks its
  options, through :class:`~gears.pair.GearPairDesign` itself, and the
  sampling and cutting resolution is held to
  :data:`~gears.limits.PAIR_RESOLUTION_RANGES` (a record edited to a million
  samples would otherwise cut and check for hours);
- the curves that design makes must be the ones in ``pitch_curves.csv``
  (same rows, to :attr:`PairRecordTolerances.pitch_rel` of the centre
  distance), and the record's module, circular pitch and pitch-curve length
  those of the design, so a file edited, swapped or truncated is refused;
- ``files`` must name this folder's ``mesh_check.json`` and
  ``pitch_curves.csv``.

A pair made from a ratio table records only the table's length; its table
is taken from ``pitch_curves.csv`` (the ratio ``r1 / r2`` at each sampled
angle), and the rebuilt curves are then held to the same file.

:meth:`MeshingRecord.from_record` reads ``mesh_check.json`` alone (schema
:data:`gears.pair.MESH_CHECK_SCHEMA`), checking the keys a reader acts on:
the verdict and its flag, the working ranges, the teeth cut on each gear,
the module, the reasons and warnings, and the files the folder holds.  The
rest (per-tooth and per-sample detail) is for people and is not checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gears import limits
from gears.body import BodySpec, Bore
from gears.meshing import MeshingVerdict
from gears.pair import MESH_CHECK_FILE, MESH_CHECK_SCHEMA, PITCH_FILE, GearPairDesign
from gears.tables import read_pitch_csv
from gears.teeth import PitchCurve
from geomtools.errors import InvalidDesign
from geomtools.records import Fields, RecordFileError, read_record

__all__ = ["PAIR_RECORD_TOL", "MeshingRecord", "PairRecord", "PairRecordTolerances", "read_pair_record"]

#: Transmission kinds a record may name.
KINDS = ("linear", "ellipse", "expression", "table")


@dataclass(frozen=True)
class PairRecordTolerances:
    """How closely a pair folder's record and files must agree."""

    #: The design's pitch curves against ``pitch_curves.csv``: radii to this
    #: share of the centre distance, angles to this many rad.  The file is
    #: written to 17 digits from the same arithmetic, so only round-off may
    #: separate them.
    pitch_rel: float = 1e-9
    #: The record's module, circular pitch and curve length against the
    #: design's, relatively.
    length_rel: float = 1e-9


PAIR_RECORD_TOL = PairRecordTolerances()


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
class MeshingRecord:
    """The keys of a pair's ``mesh_check.json`` a reader acts on (SI units).

    Attributes
    ----------
    verdict : MeshingVerdict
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

    verdict: MeshingVerdict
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
    def from_record(cls, path) -> MeshingRecord:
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
        verdict = MeshingVerdict(fields.choice(fields.entry(record, "verdict"), "verdict",
                                            list(MeshingVerdict)))
        meshes = fields.flag(fields.entry(record, "meshes"), "meshes")
        if meshes != (verdict is MeshingVerdict.MESHES):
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
                                        f"teeth.{gear}.teeth", 1, limits.MAX_TEETH)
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


@dataclass(frozen=True, eq=False)
class PairRecord:
    """A pair folder's record, checked against its files.

    Attributes
    ----------
    folder : Path
    check : MeshingRecord
        The verdict and the keys :meth:`MeshingRecord.from_record` checks.
    design : GearPairDesign
        The design the pair was built from (checked as ``gears build``
        checks its options).
    record : dict
        The whole ``mesh_check.json``.
    pitch_table : (n, 4) float
        ``pitch_curves.csv``: ``theta_rad, r1_m, r2_m, phi_rad``.
    """

    folder: Path
    check: MeshingRecord
    design: GearPairDesign
    record: dict
    pitch_table: np.ndarray


def _design(fields: Fields, design: dict, pitch_table: np.ndarray) -> GearPairDesign:
    """The :class:`GearPairDesign` of a record's ``design`` object."""

    def number(key, positive=False):
        return fields.number(fields.entry(design, key, "design"), f"design.{key}", positive=positive)

    def length(text):
        # The record writes the size as Bore.describe does: a number and "mm".
        try:
            value = float(text[:-2]) if text.endswith("mm") else math.nan
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            fields.fail(f"'design.bore': the size {text!r} is not a number of millimetres (e.g. hex:5.5mm)")
        return value * 1e-3

    bore_text = fields.text(fields.entry(design, "bore", "design"), "design.bore")
    try:
        bore = Bore.parse(bore_text, length, number("bore_clearance_m"))
        body = BodySpec(number("thickness_m", True), bore, hub_wall_m=number("hub_wall_m", True),
                        hub_length_m=number("hub_length_m"), chamfer_m=number("chamfer_m"))
    except InvalidDesign as exc:
        if isinstance(exc, RecordFileError):
            raise
        fields.fail(f"'design': its body is none gears build makes: {exc}")
    kind = fields.choice(fields.entry(design, "kind", "design"), "design.kind", KINDS)
    if kind == "linear":
        ratio = dict(g0=number("g0", True), slope_per_rad=number("slope_per_rad"),
                     turn_rad=number("turn_rad", True))
    elif kind == "ellipse":
        ratio = dict(eccentricity=number("eccentricity"))
    elif kind == "expression":
        ratio = dict(expression=fields.text(fields.entry(design, "expression", "design"), "design.expression"),
                     turn_rad=number("turn_rad", True))
    else:
        # The length of the table the pair was made from (it was resampled
        # onto the pitch curves' angles, so it is not the file's).
        fields.whole(fields.entry(design, "ratio_table_rows", "design"), "design.ratio_table_rows", 2, 10 ** 7)
        theta, r1, r2, _ = pitch_table.T
        ratio = dict(ratio_table=(tuple(theta.tolist()), tuple((r1 / r2).tolist())))
    teeth = fields.whole(fields.entry(design, "teeth", "design"), "design.teeth", limits.MIN_TEETH,
                         limits.MAX_TEETH)
    # How finely the pair was sampled and cut: as gears build cuts, or
    # coarser (records written before these were kept hold the defaults).
    resolution = {key: fields.whole(design[key], f"design.{key}", low, high)
                  for key, (low, high) in limits.PAIR_RESOLUTION_RANGES.items() if key in design}
    try:
        return GearPairDesign(
            centre_distance_m=number("centre_distance_m", True), teeth=teeth,
            pressure_angle_rad=number("pressure_angle_rad", True), body=body,
            addendum_coef=number("addendum_coef", True), clearance_coef=number("clearance_coef"),
            backlash_m=number("backlash_m"), tip_radius_coef=number("tip_radius_coef"), **ratio, **resolution)
    except InvalidDesign as exc:
        if isinstance(exc, RecordFileError):
            raise
        fields.fail(f"'design' is no pair gears build makes: {exc}")


def _agree(fields: Fields, design: GearPairDesign, record: dict, pitch_table: np.ndarray) -> None:
    """Refuse a record whose design does not make the folder's pitch curves, module and pitch."""
    tol = PAIR_RECORD_TOL
    pair = design.pitch_pair()
    made = np.column_stack([pair.theta, pair.r1, pair.r2, pair.phi])
    if made.shape != pitch_table.shape:
        fields.fail(f"its design makes {len(made)} pitch-curve rows but {PITCH_FILE} holds {len(pitch_table)}: "
                    "the files are of different pairs (or edited); build the pair again")
    scale = np.array([1.0, design.centre_distance_m, design.centre_distance_m, 1.0])
    stray = np.abs(made - pitch_table) / scale
    if float(stray.max()) > tol.pitch_rel:
        row, column = np.unravel_index(int(np.argmax(stray)), stray.shape)
        name = ("theta_rad", "r1_m", "r2_m", "phi_rad")[column]
        fields.fail(f"its design makes {name} = {made[row, column]:.9g} at row {row + 1} of the pitch curves, but "
                    f"{PITCH_FILE} holds {pitch_table[row, column]:.9g}: the files are of different pairs "
                    "(or edited); build the pair again")
    # As build_pair measures them: the driving curve's length as cut, over the teeth.
    length = PitchCurve(pair.driving_curve(), pair.theta, closed=pair.closed).length_m
    pitch = length / design.teeth
    expected = {"module_m": pitch / math.pi, "circular_pitch_m": pitch, "pitch_curve_length_m": length}
    for key, value in expected.items():
        found = fields.number(fields.entry(record, key), key, positive=True)
        if not math.isclose(found, value, rel_tol=tol.length_rel):
            fields.fail(f"'{key}' is {found:.9g} m, but the recorded design makes {value:.9g} m")
    files = fields.mapping(fields.entry(record, "files"), "files")
    for key, name in (("mesh_check", MESH_CHECK_FILE), ("pitch_curves", PITCH_FILE)):
        if files.get(key) != name:
            fields.fail(f"'files.{key}' must be {name!r} (the file of this folder), got {files.get(key)!r}")


def read_pair_record(folder, field: str = "pair") -> PairRecord:
    """Read a built pair's ``mesh_check.json`` and ``pitch_curves.csv`` and hold them to each other.

    Parameters
    ----------
    folder : path-like
        A folder written by ``aerotail gears build``.
    field : str
        The input refusals are reported against.

    Raises
    ------
    RecordFileError
        Naming the file and the fault: a folder that is none or lacks either
        file; a record :meth:`MeshingRecord.from_record` refuses; a ``design``
        with a missing key, a value of the wrong type, a value ``gears
        build`` refuses or a resolution outside
        :data:`~gears.limits.PAIR_RESOLUTION_RANGES`; pitch curves, module,
        circular pitch or curve length that the design does not make; and
        ``files`` that do not name this folder's two files.
    """
    folder = Path(folder)
    path = folder / MESH_CHECK_FILE
    try:
        if not folder.is_dir():
            raise RecordFileError(folder, "is not a folder of a built pair (aerotail gears build writes one)"
                                  if folder.exists() else "no such folder", field)
        if not path.exists():
            raise RecordFileError(path, "no such file; the folder is not a built pair (aerotail gears build "
                                        "writes it)", field)
    except OSError as exc:  # a name too long, a folder that may not be read
        raise RecordFileError(folder, f"cannot be read ({(exc.strerror or str(exc)).lower()})", field) from None
    try:
        check = MeshingRecord.from_record(path)
        record = read_record(path, MESH_CHECK_SCHEMA, field)
        pitch_table = read_pitch_csv(folder / PITCH_FILE)
    except RecordFileError as exc:
        raise RecordFileError(exc.path, exc.reason, field) from None
    fields = Fields(path, field)
    design = _design(fields, fields.mapping(fields.entry(record, "design"), "design"), pitch_table)
    _agree(fields, design, record, pitch_table)
    return PairRecord(folder=folder, check=check, design=design, record=record, pitch_table=pitch_table)
