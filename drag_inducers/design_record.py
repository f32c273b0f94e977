"""The design record, ``design.json``: what a built part set is, read back checked.

:func:`drag_inducers.build.write_di_set` and :func:`~drag_inducers.build.write_shape_set`
write it (last, atomically, under :data:`DESIGN_SCHEMA`); the stages after
the build (the CFD case, the study's tables) read it through
:meth:`DesignRecord.from_record`, which refuses, naming the file and the key,
a record that lacks what they use: its kind, the CFD body's STL and unit,
the frontal area and the reference area and length of C_d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import fields as dataclass_fields
from enum import StrEnum
from pathlib import Path

import numpy as np
import trimesh

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle, radial_extent_m
from drag_inducers.parts import TailDesign

from geomtools.export import MAX_STL_BYTES, UNIT_SCALE, StlFileError, read_stl
from geomtools.files import FileRefused, read_regular_file
from geomtools.errors import InvalidDesign
from geomtools.records import Fields, RecordFileError, Schema, read_json, read_record, shown
from geomtools.validate import require_positive

__all__ = ["DESIGN_FILE", "DESIGN_SCHEMA", "DesignKind", "DesignRecord"]

#: The record's file name in a design folder.
DESIGN_FILE = "design.json"

#: Schema of ``design.json``; raise the version when a key changes meaning.
DESIGN_SCHEMA = Schema("aerotail-design", 1)

#: The input a refusal is reported against (``InvalidDesign.field``), except
#: for the reference area and length, reported against their own keys so that
#: a command line can point at the option that stands for them.
FIELD = "design"


#: How far a spinning tail's tip radius may stray, as a factor either way,
#: from the outer radius of the design's outline (as a body's outline and
#: width may from the options that state them, ``aerotail cfd case``).
TIP_RADIUS_FACTOR = 1.5
#: How far a DI centre may lie from the tail radius, relatively (the record
#: holds it to the last digit; rounding is all that may separate them).
CENTRE_REL_TOL = 1e-6

#: The keys of C_d's reference quantities: key, what it is, unit.
_REFERENCES = (("reference_area_m2", "the reference area of C_d", "m^2"),
               ("reference_length_m", "the reference length", "m"))


class DesignKind(StrEnum):
    """What a design record describes (its ``kind`` key)."""

    #: A T-frame drag inducer on its tail (:func:`drag_inducers.build.build_di_set`).
    T_FRAME = "t-frame-di"
    #: A shape of the exploratory catalogue (:func:`drag_inducers.build.build_shape_set`).
    CATALOGUE_SHAPE = "catalogue-shape"


def _looks_like_stl(path: Path) -> bool:
    """Whether the file at ``path`` is an STL: a binary one by its size, an ASCII one by its start."""
    try:
        data = read_regular_file(path, MAX_STL_BYTES, "an STL file")
    except FileRefused:
        return False
    if len(data) >= 84 and len(data) == 84 + 50 * int.from_bytes(data[80:84], "little"):
        return True
    return data.lstrip()[:5].lower() == b"solid"


def _body_entry(fields: Fields, record: dict) -> dict:
    """The record's ``files.di`` entry, the CFD body; refused when it has none."""
    files = record.get("files")
    body = files.get("di") if isinstance(files, dict) else None
    if not isinstance(body, dict):
        fields.fail("is not a design record with a CFD body: it has no 'files.di' entry "
                    "(aerotail di build and di shape write one)")
    return body


@dataclass(frozen=True)
class DesignRecord:
    """A design record as the later stages use it (SI units).

    Attributes
    ----------
    path : Path
        The ``design.json`` read.
    name : str
        The design's name: its folder's (a study writes ``designs/NAME/design.json``).
    kind : DesignKind
    inputs_sha256 : str or None
        Hash of the inputs the set was built from, when a study stamped it.
    body_file : str
        The CFD body's STL (``files.di.file``), relative to the record's folder.
    body_unit : {"mm", "m"}
        Unit of its coordinates (``files.di.unit``).
    frontal_area_m2 : float, m^2
        Area of the opening seen along the flow.
    reference_area_m2, reference_length_m : float, m^2 and m
        The reference area and length of C_d (the record's, or the values
        given to :meth:`from_record` in their place).
    frame_mass_kg : float or None, kg
        Mass of the printed frame: required of a T-frame design, None for a
        catalogue shape without one.
    preview : str or None
        The preview picture's file name, when one was drawn.
    record : dict
        The whole record, for every other key.
    """

    path: Path
    name: str
    kind: DesignKind
    inputs_sha256: str | None
    body_file: str
    body_unit: str
    frontal_area_m2: float
    reference_area_m2: float
    reference_length_m: float
    frame_mass_kg: float | None
    preview: str | None
    record: dict

    @property
    def folder(self) -> Path:
        """The design folder, where the record's files are."""
        return self.path.parent

    @property
    def body_path(self) -> Path:
        """The CFD body's STL file."""
        return self.folder / self.body_file

    @classmethod
    def from_record(cls, path, reference_area_m2: float | None = None,
                    reference_length_m: float | None = None) -> DesignRecord:
        """Read and check the design record at ``path`` (``design.json`` or its folder).

        Parameters
        ----------
        path : path-like
        reference_area_m2, reference_length_m : float or None
            Values that stand for the record's own (a command line's
            options); the record's key is then not read.

        Raises
        ------
        RecordFileError
            Naming the file and the fault: no such file, a folder without
            ``design.json``, an STL given in its place, not JSON, another
            schema or kind, no ``files.di`` entry, a body file outside the
            folder or of another unit, a T frame without its mass, an area or length that is missing or not a
            positive finite number (reported against the key's own name as
            its ``field``).
        """
        path = Path(path)
        if path.is_dir():
            if not (path / DESIGN_FILE).is_file():
                raise RecordFileError(path, f"is a folder without a design record ({DESIGN_FILE})", FIELD)
            path = path / DESIGN_FILE
        fields = Fields(path, FIELD)
        try:
            record = read_record(path, DESIGN_SCHEMA, FIELD)
        except RecordFileError:
            if _looks_like_stl(path):
                raise RecordFileError(path, f"is an STL file, not a design record ({DESIGN_FILE})",
                                      FIELD) from None
            raw = read_json(path, FIELD)
            if isinstance(raw, dict) and "schema" not in raw:
                # An object with neither schema nor body is no design record
                # at all: say what it lacks first.
                _body_entry(fields, raw)
            raise
        kind = DesignKind(fields.choice(record.get("kind"), "kind", DesignKind))
        body = _body_entry(fields, record)
        body_file = fields.file_name(body.get("file"), "files.di.file", optional=False)
        body_unit = fields.choice(body.get("unit"), "files.di.unit", UNIT_SCALE)
        references = {}
        overrides = {"reference_area_m2": reference_area_m2, "reference_length_m": reference_length_m}
        for key, what, unit in _REFERENCES:
            own = Fields(path, key)
            given = overrides[key]
            if given is not None:
                references[key] = require_positive(key, given, what, unit)
            elif key not in record:
                own.fail(f"'{key}' is missing ({what}, {unit})")
            else:
                references[key] = own.number(record[key], key, positive=True)
        framed = kind is DesignKind.T_FRAME
        frame_mass = fields.entry(record, "frame_mass_kg") if framed else record.get("frame_mass_kg")
        return cls(path=path, name=path.absolute().parent.name, kind=kind,
                   inputs_sha256=fields.text(record.get("inputs_sha256"), "inputs_sha256", optional=True),
                   body_file=body_file, body_unit=body_unit,
                   frontal_area_m2=fields.number(fields.entry(record, "frontal_area_m2"), "frontal_area_m2",
                                                 positive=True),
                   reference_area_m2=references["reference_area_m2"],
                   reference_length_m=references["reference_length_m"],
                   frame_mass_kg=fields.number(frame_mass, "frame_mass_kg", optional=not framed, nonnegative=True),
                   preview=fields.file_name(record.get("preview"), "preview"),
                   record=record)

    def read_body(self) -> trimesh.Trimesh:
        """The CFD body, in metres.

        Raises
        ------
        RecordFileError
            Against this record, when the body file is missing or is not a
            usable STL (quoting :func:`geomtools.export.read_stl`'s reason).
        """
        if not self.body_path.exists():  # anything else there, read_stl names
            raise RecordFileError(self.path, f"names the body {self.body_file!r}, but {self.body_path} "
                                             f"does not exist", FIELD)
        try:
            return read_stl(self.body_path, self.body_unit, field=FIELD)
        except StlFileError as exc:
            raise RecordFileError(self.path, f"its body {self.body_path}: {exc.reason}", FIELD) from None

    def t_frame(self) -> tuple[FrameDesign, ConnectionStyle, TailDesign]:
        """The frame, connection style and tail of a T-frame design, as
        ``aerotail di build`` would take them (``inputs.frame``,
        ``inputs.style``, ``inputs.tail``).

        Raises
        ------
        RecordFileError
            Against this record, for a design of another kind, a missing or
            mistyped key, and values ``di build`` refuses (one rib, a tail too
            short for the DI, ...), quoting the rule they break.
        """
        fields = Fields(self.path, FIELD)
        if self.kind is not DesignKind.T_FRAME:
            fields.fail(f"'kind' is {self.kind.value!r}: only a T-frame DI (aerotail di build, kind "
                        f"{DesignKind.T_FRAME.value!r}) has a frame, a connection style and a tail")
        inputs = fields.mapping(fields.entry(self.record, "inputs"), "inputs")
        frame = fields.mapping(fields.entry(inputs, "frame", "inputs"), "inputs.frame")
        tail = fields.mapping(fields.entry(inputs, "tail", "inputs"), "inputs.tail")
        ribs = fields.entry(frame, "n_ribs", "inputs.frame")
        if isinstance(ribs, bool) or not isinstance(ribs, int):
            fields.fail(f"'inputs.frame.n_ribs' must be a whole number, got {shown(ribs)}")
        lengths = {key: fields.number(fields.entry(frame, key, "inputs.frame"), f"inputs.frame.{key}")
                   for key in ("rim_m", "frame_length_m", "section_diameter_m")}
        known = {f.name for f in dataclass_fields(TailDesign)}
        unknown = sorted(set(tail) - known)
        if unknown:
            fields.fail(f"'inputs.tail' holds unknown key(s) {', '.join(unknown)}")
        tail_values = {key: fields.number(value, f"inputs.tail.{key}") for key, value in tail.items()}
        style = fields.entry(inputs, "style", "inputs")
        try:
            built_frame = FrameDesign(ribs, lengths["rim_m"], lengths["frame_length_m"],
                                      lengths["section_diameter_m"])
            built_style = ConnectionStyle.parse(style)
            built_tail = TailDesign(**tail_values)
            built_tail.check_frame(built_frame, built_style)
            radial_extent_m(built_frame, built_style, built_tail.tail_radius_m)
        except InvalidDesign as exc:
            fields.fail(f"its inputs are no design aerotail di build makes: {exc}")
        return built_frame, built_style, built_tail

    def read_rotor(self) -> SpinningTail:
        """The tail as it spins (``files.rotor``, metres) with its axis, DI
        centres and the radius that splits rod and hub from the DIs.

        The record is checked against what ``aerotail di build`` writes: a
        T-frame design (:meth:`t_frame`), the rotor file in the record's
        ``stl_unit``, the axis ``[0, 1, 0]`` through the origin
        ``[0, 0, 0]``, two DI centres at the tail radius on the x axis, a
        split radius between the axis and them, and a tail whose tip radius
        is within a factor :data:`TIP_RADIUS_FACTOR` of the outline's outer
        radius (a file in metres labelled millimetres is off by 1000).

        Raises
        ------
        RecordFileError
            Against this record, when it has no ``rotor`` entry or file (a
            catalogue shape, or a design built before tails were spun: build
            it again), the file is not a usable STL, or a field above is not
            what ``di build`` writes (quoting the value).
        """
        fields = Fields(self.path, FIELD)
        files = self.record.get("files")
        entry = files.get("rotor") if isinstance(files, dict) else None
        rotor = self.record.get("rotor")
        if not isinstance(entry, dict) or not isinstance(rotor, dict):
            fields.fail("has no spinning tail ('files.rotor' and 'rotor'): a T-frame design built by "
                        "aerotail di build has one; build the design again")
        frame, style, tail = self.t_frame()
        name = fields.file_name(entry.get("file"), "files.rotor.file", optional=False)
        unit = fields.choice(entry.get("unit"), "files.rotor.unit", UNIT_SCALE)
        stated = fields.choice(self.record.get("stl_unit"), "stl_unit", UNIT_SCALE)
        if unit != stated:
            fields.fail(f"'files.rotor.unit' is {shown(unit)} but the record's 'stl_unit' is {shown(stated)}")
        axis = rotor.get("axis")
        if axis != [0.0, 1.0, 0.0]:
            fields.fail(f"'rotor.axis' must be [0, 1, 0] (the tail spins about y), got {shown(axis)}")
        origin = rotor.get("origin_m")
        if origin != [0.0, 0.0, 0.0]:
            fields.fail(f"'rotor.origin_m' must be [0, 0, 0] (the tail spins about y through the origin, "
                        f"as di build writes it), got {shown(origin)}")
        L = tail.tail_radius_m
        split = fields.number(fields.entry(rotor, "split_radius_m", "rotor"), "rotor.split_radius_m", positive=True)
        if not split < L:
            fields.fail(f"'rotor.split_radius_m' ({split:g} m) must lie between the axis and the DI centres "
                        f"at the tail radius {L:g} m")
        centres = rotor.get("di_centres_m")
        if not (isinstance(centres, list) and len(centres) == 2
                and all(isinstance(c, list) and len(c) == 3 for c in centres)):
            fields.fail(f"'rotor.di_centres_m' must be the two DI centres [x, y, z], got {shown(centres)}")
        points = [[fields.number(x, f"rotor.di_centres_m[{i}][{j}]") for j, x in enumerate(c)]
                  for i, c in enumerate(centres)]
        for i, (x, y, z) in enumerate(points):
            if abs(math.hypot(x, z) - L) > CENTRE_REL_TOL * L or abs(y) > CENTRE_REL_TOL * L:
                fields.fail(f"'rotor.di_centres_m[{i}]' is {shown(centres[i])}: a DI centre lies in the plane "
                            f"of rotation at the tail radius {L:g} m ('inputs.tail.tail_radius_m')")
        path = self.folder / name
        if not path.exists():  # anything else there (a folder, a device), read_stl names
            fields.fail(f"names the spinning tail {name!r}, but {path} does not exist")
        try:
            mesh = read_stl(path, unit, field=FIELD)
        except StlFileError as exc:
            raise RecordFileError(self.path, f"its spinning tail {path}: {exc.reason}", FIELD) from None
        vertices = np.asarray(mesh.vertices, float)
        tip = float(np.max(np.hypot(vertices[:, 0], vertices[:, 2])))
        outer = radial_extent_m(frame, style, L)[1]
        if not outer / TIP_RADIUS_FACTOR <= tip <= outer * TIP_RADIUS_FACTOR:
            fields.fail(f"its spinning tail {path} reaches {tip:.4g} m from the axis read in "
                        f"{shown(unit)}, but the design's outline ends at {outer:.4g} m: not within a factor "
                        f"{TIP_RADIUS_FACTOR:g} (is 'files.rotor.unit' right?)")
        return SpinningTail(mesh_m=mesh, axis="y", split_radius_m=split,
                            di_centres_m=tuple(tuple(p) for p in points))


@dataclass(frozen=True)
class SpinningTail:
    """A design's tail as it spins: its mesh (metres), axis name (through the
    origin), the radius inside which faces are rod and hub, and the DI centres."""

    mesh_m: trimesh.Trimesh
    axis: str
    split_radius_m: float
    di_centres_m: tuple
