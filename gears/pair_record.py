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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gears import limits
from gears.body import BodySpec, Bore
from gears.mesh_check import MESH_CHECK_SCHEMA, MeshCheck
from gears.pair import GearPairDesign
from gears.tables import read_pitch_csv
from gears.teeth import PitchCurve
from geomtools.errors import InvalidDesign
from geomtools.records import Fields, RecordFileError, read_record

__all__ = ["PAIR_RECORD_TOL", "PairRecord", "PairRecordTolerances", "read_pair_record"]

#: The files of a pair folder read here.
MESH_CHECK_FILE = "mesh_check.json"
PITCH_FILE = "pitch_curves.csv"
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


@dataclass(frozen=True, eq=False)
class PairRecord:
    """A pair folder's record, checked against its files.

    Attributes
    ----------
    folder : Path
    check : MeshCheck
        The verdict and the keys :meth:`MeshCheck.from_record` checks.
    design : GearPairDesign
        The design the pair was built from (checked as ``gears build``
        checks its options).
    record : dict
        The whole ``mesh_check.json``.
    pitch_table : (n, 4) float
        ``pitch_curves.csv``: ``theta_rad, r1_m, r2_m, phi_rad``.
    """

    folder: Path
    check: MeshCheck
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
        file; a record :meth:`MeshCheck.from_record` refuses; a ``design``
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
        check = MeshCheck.from_record(path)
        record = read_record(path, MESH_CHECK_SCHEMA, field)
        pitch_table = read_pitch_csv(folder / PITCH_FILE)
    except RecordFileError as exc:
        raise RecordFileError(exc.path, exc.reason, field) from None
    fields = Fields(path, field)
    design = _design(fields, fields.mapping(fields.entry(record, "design"), "design"), pitch_table)
    _agree(fields, design, record, pitch_table)
    return PairRecord(folder=folder, check=check, design=design, record=record, pitch_table=pitch_table)
