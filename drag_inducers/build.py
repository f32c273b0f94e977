"""A T-frame drag inducer design, its part set, and its design record.

``DIDesign`` is plain data, validated at construction; ``build_di_set`` turns
it into meshes (metres) and a record; ``write_di_set`` writes the STLs
(millimetres, the print boundary), ``design.json`` and ``preview.png``, and,
when asked for, a STEP solid beside every STL and a DXF drawing of the frame
(:mod:`drag_inducers.cad_files`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import trimesh

from drag_inducers.cad_files import DXF_FILE, STEP_FILES, THREEMF_FILES, write_cad_files
from drag_inducers.catalogue import check_segments, get_shape, reference_length_m, shape_cup
from drag_inducers.cups import film_solid, mould_solid
from drag_inducers.design_record import DESIGN_FILE, DESIGN_SCHEMA, DesignKind, DesignRecord
from drag_inducers.films import MAX_FILM_SEGMENTS, MIN_FILM_SEGMENTS, FilmDesign, frame_cup
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle, placement_angle_rad, radial_extent_m, width_profile
from drag_inducers.limits import MAX_ROD_SEGMENTS, RIM_RING_SEGMENTS
from drag_inducers.parts import (TailDesign, bored_frame, di_placements, frame_solid, on_tail, socket_length_m,
                                 spinning_tail, tail_body)
from geomtools import profiles
from geomtools.errors import InvalidDesign
from geomtools.export import CheckedMesh, checked_mesh, write_stl
from geomtools.formats import DEFAULT_FORMATS, FileFormat, parse_formats
from geomtools.materials import Material, get_material
from geomtools.meshcheck import to_trimesh
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Fields, RecordFileError, file_digest, shown, write_record
from geomtools.render import Shown, render_parts
from geomtools.solids import swept_polyline, union
from geomtools.validate import require_count, require_positive

#: Unit of every STL aerotail writes for printing.
STL_UNIT = "mm"

#: Direction of the free stream in the DI's own frame: into the open side.
FLOW_DIRECTION = (0.0, 0.0, 1.0)

PART_FILES = {
    "frame": "frame.stl",
    "film": "film.stl",
    "mould": "mould.stl",
    "di": "di.stl",
    "tail": "tail.stl",
    "rotor": "rotor.stl",
}


#: The formats :func:`write_di_set` and :func:`write_shape_set` write: STL
#: always; STEP solids, the DXF drawing and the printed parts' 3MF files
#: when asked for.
DI_SET_FORMATS = (FileFormat.STL, FileFormat.STEP, FileFormat.DXF, FileFormat.THREEMF)
SHAPE_SET_FORMATS = (FileFormat.STL, FileFormat.STEP, FileFormat.DXF, FileFormat.THREEMF)

#: What a design or shape folder holds (``geomtools.outdir``).  ``error.txt``
#: is the study's note on a design that could not be built.
DESIGN_OUTPUT = OutputKind("design folder", (DESIGN_FILE,),
                           (*PART_FILES.values(), *(STEP_FILES[name] for name in PART_FILES), *THREEMF_FILES.values(),
                            DXF_FILE,
                            DESIGN_FILE, "preview.png", "error.txt"), staged=True)
#: A T-frame DI's part set (``aerotail di build``): a design folder whose
#: record is of kind ``t-frame-di``, told apart from a catalogue shape's.
DI_SET_OUTPUT = replace(DESIGN_OUTPUT, what="T-frame DI part set",
                        marks=((DESIGN_FILE, "kind", DesignKind.T_FRAME.value),))
#: A catalogue shape's part set (``aerotail di shape``): kind ``catalogue-shape``.
SHAPE_SET_OUTPUT = replace(DESIGN_OUTPUT, what="catalogue shape part set",
                           marks=((DESIGN_FILE, "kind", DesignKind.CATALOGUE_SHAPE.value),))


@dataclass(frozen=True)
class DIDesign:
    """Everything that defines one T-frame drag inducer on its tail."""

    frame: FrameDesign
    film: FilmDesign
    style: ConnectionStyle = ConnectionStyle.ALONG_RIB
    tail: TailDesign = field(default_factory=TailDesign)
    material: Material = get_material("tough-2000")
    segments: int = 24

    def __post_init__(self):
        object.__setattr__(self, "style", ConnectionStyle.parse(self.style))
        if not isinstance(self.material, Material):
            raise InvalidDesign("material", f"a design's material must be a Material "
                                            f"(geomtools.materials.get_material), got {self.material!r}")
        require_count("segments", self.segments, "facets round a rod (segments)", 8, MAX_ROD_SEGMENTS)
        self.film.check_frame(self.frame)
        self.tail.check_frame(self.frame, self.style)
        radial_extent_m(self.frame, self.style, self.tail.tail_radius_m)

    @property
    def reference_length_m(self) -> float:
        """Largest frontal extent of the opening, the CFD reference length."""
        return float(max(profiles.extents(self.frame.polygon())))

    def to_record(self) -> dict:
        return {
            "frame": self.frame.to_record(),
            "film": self.film.to_record(),
            "style": int(self.style),
            "style_name": self.style.name.lower().replace("_", "-"),
            "tail": {k: v for k, v in vars(self.tail).items()},
            # The masses need only the density; the print settings are the
            # prints manifest's.
            "material": {"name": self.material.name, "density_kg_per_m3": self.material.density_kg_per_m3},
            "segments": self.segments,
        }


def read_di_design(path) -> tuple[DesignRecord, DIDesign]:
    """The T-frame design a ``di build`` folder (or a study's design folder) was built from.

    Parameters
    ----------
    path : path-like
        The folder or its ``design.json``.

    Returns
    -------
    (DesignRecord, DIDesign)
        The checked record and the design its ``inputs`` name: frame, style
        and tail (:meth:`DesignRecord.t_frame`), film, rod segments and the
        material (its name and density).

    Raises
    ------
    RecordFileError
        Naming the file and the key: no design record, a catalogue shape
        (it has no T frame), a missing or mistyped key, values ``di build``
        refuses, or inputs the design read back does not write again as
        they stand (an edited record).
    """
    record = DesignRecord.from_record(path)
    frame, style, tail = record.t_frame()
    fields = Fields(record.path, "design")
    inputs = record.record["inputs"]
    film = fields.mapping(fields.entry(inputs, "film", "inputs"), "inputs.film")
    material = fields.mapping(fields.entry(inputs, "material", "inputs"), "inputs.material")
    name = fields.text(fields.entry(material, "name", "inputs.material"), "inputs.material.name")
    density = fields.number(fields.entry(material, "density_kg_per_m3", "inputs.material"),
                            "inputs.material.density_kg_per_m3", positive=True)
    try:
        film_design = FilmDesign(
            kind=fields.text(fields.entry(film, "kind", "inputs.film"), "inputs.film.kind"),
            arch=fields.text(film.get("arch"), "inputs.film.arch", optional=True) or "short",
            thickness_m=fields.number(fields.entry(film, "thickness_m", "inputs.film"), "inputs.film.thickness_m"),
            dome_depth_m=fields.number(film.get("dome_depth_m"), "inputs.film.dome_depth_m", optional=True),
            segments=fields.whole(fields.entry(film, "segments", "inputs.film"), "inputs.film.segments",
                                  MIN_FILM_SEGMENTS, MAX_FILM_SEGMENTS),
            arch_depth_ratio=fields.number(film.get("arch_depth_ratio", 1.0), "inputs.film.arch_depth_ratio"))
        preset = get_material(name.removesuffix(DENSITY_GIVEN))
        if density != preset.density_kg_per_m3:
            preset = replace(preset, name=name, density_kg_per_m3=density)
        design = DIDesign(frame=frame, film=film_design, style=style, tail=tail, material=preset,
                          segments=fields.whole(fields.entry(inputs, "segments", "inputs"), "inputs.segments",
                                                8, MAX_ROD_SEGMENTS))
    except InvalidDesign as exc:
        if isinstance(exc, RecordFileError):
            raise
        fields.fail(f"its inputs are no design aerotail di build makes: {exc}")
    stray = _first_difference(json.loads(json.dumps(design.to_record())), inputs, "inputs")
    if stray is not None:
        fields.fail(f"'{stray[0]}' is {shown(stray[2])}, but the design it describes writes {shown(stray[1])}: "
                    f"the record was edited; build the design again")
    return record, design


#: What ``di build --density`` appends to a preset's name.
DENSITY_GIVEN = " (density given)"


def _first_difference(made, held, key: str):
    """The first key path at which ``held`` is not ``made`` (floats to 1e-12), with both values; or None."""
    if isinstance(made, dict) and isinstance(held, dict):
        for name in sorted(set(made) | set(held)):
            if name not in held or name not in made:
                return f"{key}.{name}", made.get(name), held.get(name)
            found = _first_difference(made[name], held[name], f"{key}.{name}")
            if found is not None:
                return found
        return None
    if isinstance(made, list) and isinstance(held, list) and len(made) == len(held):
        for i, (a, b) in enumerate(zip(made, held)):
            found = _first_difference(a, b, f"{key}[{i}]")
            if found is not None:
                return found
        return None
    numbers_ = (int, float)
    if (isinstance(made, numbers_) and isinstance(held, numbers_) and not isinstance(made, bool)
            and not isinstance(held, bool)):
        return None if math.isclose(made, held, rel_tol=1e-12, abs_tol=1e-15) else (key, made, held)
    return None if made == held else (key, made, held)


@dataclass(frozen=True)
class PartSet:
    """A built design: its parts (trimesh, metres, keyed as :data:`PART_FILES`)
    and its design record (written as ``design.json``)."""

    design: DIDesign | ShapeDesign
    parts: dict[str, trimesh.Trimesh]
    record: dict
    #: Each part's mesh check as its STL stores it, which the writing takes
    #: instead of checking the part again (while the part is unchanged).
    checks: dict[str, CheckedMesh] = field(default_factory=dict, compare=False, repr=False)


def build_di_set(design: DIDesign) -> PartSet:
    """Build frame, film, mould, CFD body and tail of a design, all checked.

    Every mesh is watertight, oriented and one body before it is returned.
    """
    frame, style, tail = design.frame, design.style, design.tail
    cup = frame_cup(frame, design.film)
    frame_plain = frame_solid(frame, style, tail, bore=False, segments=design.segments)
    frame_bored = bored_frame(frame_plain, frame, style, tail, segments=design.segments)
    film = film_solid(cup)
    solids = {
        "frame": frame_bored,
        "film": film,
        "mould": mould_solid(cup),
        "di": union([frame_plain, film], "DI body (frame and film)"),
        "tail": tail_body(frame_plain, frame, style, tail, segments=design.segments),
        "rotor": spinning_tail(frame_plain, film, frame, style, tail, segments=design.segments),
    }
    parts, checks = _checked_parts(solids)
    reports = {name: check.report for name, check in checks.items()}

    radius, chord = width_profile(frame, style, tail.tail_radius_m)
    inner, outer = radial_extent_m(frame, style, tail.tail_radius_m)
    frame_volume = reports["frame"].volume
    rho = design.material.density_kg_per_m3
    record = {
        "schema": DESIGN_SCHEMA.tag,
        "kind": DesignKind.T_FRAME,
        "inputs": design.to_record(),
        "frontal_area_m2": frame.frontal_area_m2,
        "frame_length_m": frame.frame_length_m,
        "rib_m": frame.rib_m,
        "rim_m": frame.rim_m,
        "frame_volume_m3": frame_volume,
        "frame_mass_kg": frame_volume * rho,
        "frame_volume_centreline_m3": frame.centreline_volume_m3,
        "frame_mass_centreline_kg": frame.centreline_volume_m3 * rho,
        "film_volume_m3": reports["film"].volume,
        "film_depth_m": cup.depth_m,
        "di_volume_m3": reports["di"].volume,
        "tail_volume_m3": reports["tail"].volume,
        "tail_mass_kg": reports["tail"].volume * rho,
        "radial_extent_m": [inner, outer],
        "width_profile": {"radius_m": radius.tolist(), "width_m": chord.tolist(),
                          "interpolation": "linear between knots (exact for the polygon)"},
        "placement_angle_rad": placement_angle_rad(frame.n_ribs, style),
        "flow_direction": list(FLOW_DIRECTION),
        "reference_length_m": design.reference_length_m,
        "reference_area_m2": frame.frontal_area_m2,
        "coordinates": ("DI parts: frame centre line and film opening in z = 0, rib 0 along +x, film "
                        "bulging to +z, free stream along +z into the open side. Tail: along x, "
                        "rotation axis along y through the origin, DIs centred at x = +-L."),
        "stl_unit": STL_UNIT,
        "files": _file_records(reports),
        "rotor": {"axis": [0.0, 1.0, 0.0], "origin_m": [0.0, 0.0, 0.0],
                  "omega_sense": "positive omega about +y drives both DIs into their open sides",
                  "di_centres_m": [np.round(offset, 12).tolist() for _, offset in di_placements(frame, style, tail)],
                  # Faces nearer the axis than where a frame's socket starts are rod and hub.
                  "split_radius_m": tail.tail_radius_m - socket_length_m(frame, style, tail)},
        "tail_note": "tail.stl is the printed tail body: hub, rod and both frames (films are shrunk on afterwards)",
    }
    return PartSet(design=design, parts=parts, record=record, checks=checks)


def _checked_parts(solids: dict) -> tuple[dict[str, trimesh.Trimesh], dict[str, CheckedMesh]]:
    """Each solid as a mesh (metres), and its checks as its STL will store it.

    Raises
    ------
    MeshDefect
        For a part that is not watertight, oriented and one body.
    """
    parts = {name: to_trimesh(solid) for name, solid in solids.items()}
    checks = {name: checked_mesh(mesh, PART_FILES[name], unit=STL_UNIT) for name, mesh in parts.items()}
    return parts, checks


def _file_records(reports: dict) -> dict:
    """Per part: its file, unit and what the checks measured on it as stored."""
    return {name: {"file": PART_FILES[name], "unit": STL_UNIT, "volume_m3": report.volume,
                   "faces": report.faces, "watertight": report.watertight,
                   "winding_consistent": report.winding_consistent}
            for name, report in reports.items()}


def preview_parts(di_set: PartSet) -> list[Shown]:
    """Parts laid out side by side for one picture: the assembled tail with its
    films, then frame, film, mould and the CFD body."""
    design = di_set.design
    frame = design.frame
    films_on_tail = on_tail(film_solid(frame_cup(frame, design.film)), frame, design.style, design.tail)
    spacing = 1.3 * max(profiles.extents(frame.polygon())) + 0.01
    half = design.tail.tail_radius_m
    row_y = -(half + spacing)
    shown = [Shown("tail", di_set.parts["tail"]),
             Shown("films on tail", trimesh.util.concatenate([to_trimesh(f) for f in films_on_tail]), opacity=0.6)]
    for i, name in enumerate(("frame", "film", "mould", "di")):
        shown.append(Shown(name, di_set.parts[name], offset_m=(-1.5 * spacing + i * spacing, row_y, 0.0)))
    return shown


def write_di_set(di_set: PartSet, out_dir, preview: bool = True, formats=DEFAULT_FORMATS,
                 lay_flat=None) -> Path:
    """Write the STLs (mm), ``design.json`` and ``preview.png`` into ``out_dir``.

    Parameters
    ----------
    formats : str or iterable of FileFormat or str
        Among :data:`DI_SET_FORMATS` (:func:`geomtools.formats.parse_formats`):
        with ``step``, ``NAME.step`` beside every ``NAME.stl``; with ``dxf``,
        ``frame.dxf``; with ``3mf``, ``NAME.3mf`` of the frame, mould and
        tail, laid flat by ``lay_flat`` (:mod:`drag_inducers.cad_files`).
        STL only by default.
    lay_flat : callable(trimesh.Trimesh, str) -> trimesh.Trimesh, optional
        Lays a printed part flat on a bed (needed for 3MF; the command
        passes the print package's rule).

    Raises
    ------
    InvalidDesign
        On field ``formats``, for a format this does not write.
    GeometryError
        When a part's STEP solid cannot be built or does not match its STL;
        nothing is written then.
    """
    d = di_set.design
    title = (f"n = {d.frame.n_ribs}, b = {d.frame.rim_m * 100:.3g} cm, {d.film.kind.value}"
             + (f" ({d.film.arch.value})" if d.film.kind.value == "semi-cylinder" else "")
             + f", style {int(d.style)}, A = {d.frame.frontal_area_m2 * 1e4:.2f} cm2")
    return _write_set(di_set, out_dir, (lambda: preview_parts(di_set)) if preview else None, title,
                      parse_formats(formats, DI_SET_FORMATS), catalogue=False, lay_flat=lay_flat)


def _write_set(part_set: PartSet, out_dir, shown, title: str, formats: tuple[FileFormat, ...],
               catalogue: bool, lay_flat=None) -> Path:
    """Write every part's STL (mm), the CAD files ``formats`` ask for, then
    the preview, then ``design.json``.

    The set is written whole into a hidden folder beside ``out_dir`` and then
    replaces it (:func:`geomtools.outdir.staged_folder`), so that the folder
    holds the earlier set or this one, never a mix; an earlier run's preview
    (or note of failure) does not survive beside this set.  Beyond STL only,
    the record lists every file written (``part_files``: format, part, file,
    SHA-256 and what was checked on it) and the formats (``formats``).
    """
    if FileFormat.THREEMF in formats and lay_flat is None:
        raise InvalidDesign("formats", "3mf needs the printed parts laid flat for a bed: pass lay_flat "
                                       "(aerotail di build and di shape do)")
    with staged_folder(out_dir, DESIGN_OUTPUT) as out:
        for name, mesh in part_set.parts.items():
            write_stl(mesh, out / PART_FILES[name], unit=STL_UNIT, checked=part_set.checks.get(name))
        record = dict(part_set.record)
        if formats != DEFAULT_FORMATS:
            stls = [{"format": FileFormat.STL.value, "file": PART_FILES[name], "part": name,
                     "sha256": file_digest(out / PART_FILES[name])} for name in part_set.parts]
            record["formats"] = [f.value for f in formats]
            record["part_files"] = stls + write_cad_files(part_set, out, formats, catalogue, lay_flat)
        if shown is not None:
            render_parts(shown(), out / "preview.png", title=title)
            record["preview"] = "preview.png"
        write_record(out / DESIGN_FILE, DESIGN_SCHEMA, record)
    return Path(out_dir)


@dataclass(frozen=True)
class ShapeDesign:
    """A shape of the exploratory catalogue at a given opening perimeter.

    Parameters
    ----------
    name : str
        Catalogue name (``drag_inducers.catalogue.SHAPES``).
    perimeter_m : float
        Opening perimeter.
    thickness_m : float
        Film shell thickness.
    section_diameter_m : float
        Round section of the rim ring that holds the film (``frame.stl``).
    params : dict
        Shape parameters; the shape's defaults for the rest.
    segments : int
        Facets of a full circle.
    """

    name: str
    perimeter_m: float = 0.12
    thickness_m: float = 0.001
    section_diameter_m: float = 0.002
    params: dict = field(default_factory=dict)
    segments: int = 64

    def __post_init__(self):
        get_shape(self.name)
        check_segments(self.segments)
        for label, value in (("perimeter_m", self.perimeter_m), ("film_thickness_m", self.thickness_m),
                             ("section_diameter_m", self.section_diameter_m)):
            require_positive(label, value, label, "m")

    def to_record(self) -> dict:
        return {"shape": self.name, "perimeter_m": self.perimeter_m, "thickness_m": self.thickness_m,
                "section_diameter_m": self.section_diameter_m, "params": dict(self.params),
                "segments": self.segments}


def build_shape_set(design: ShapeDesign) -> PartSet:
    """Film, mould, CFD body and rim ring of a catalogue shape, all checked.

    The CFD body (``di``) is the film alone, as in the exploratory study and
    the wind-tunnel references it is compared with; ``frame`` is a closed rim
    ring of round section along the opening that holds the film on a rig.
    """
    shape = get_shape(design.name)
    cup = shape_cup(design.name, design.perimeter_m, design.thickness_m, design.segments, **design.params)
    opening = np.asarray(cup.opening, float)
    ring_points = np.column_stack([opening, np.zeros(len(opening))])
    solids = {
        "frame": swept_polyline(ring_points, design.section_diameter_m / 2, closed=True,
                                segments=RIM_RING_SEGMENTS),
        "film": film_solid(cup),
        "mould": mould_solid(cup),
    }
    solids["di"] = solids["film"]
    parts, checks = _checked_parts(solids)
    reports = {name: check.report for name, check in checks.items()}
    area = profiles.area(opening)
    record = {
        "schema": DESIGN_SCHEMA.tag,
        "kind": DesignKind.CATALOGUE_SHAPE,
        "inputs": design.to_record(),
        "description": shape.description,
        "published_area_cm2": shape.published_area_cm2,
        "frontal_area_m2": area,
        "opening_perimeter_m": profiles.perimeter(opening),
        "opening_m": opening.tolist(),
        "film_volume_m3": reports["film"].volume,
        "film_depth_m": cup.depth_m,
        "di_volume_m3": reports["di"].volume,
        "frame_volume_m3": reports["frame"].volume,
        "flow_direction": list(FLOW_DIRECTION),
        "reference_length_m": reference_length_m(opening),
        "reference_area_m2": area,
        "coordinates": "opening in z = 0, centred on the origin, film bulging to +z, free stream along +z",
        "stl_unit": STL_UNIT,
        "di_note": "di.stl, the CFD body, is the film alone; frame.stl is a rim ring to hold it on a rig",
        "files": _file_records(reports),
    }
    return PartSet(design=design, parts=parts, record=record, checks=checks)


def write_shape_set(shape_set: PartSet, out_dir, preview: bool = True, formats=DEFAULT_FORMATS,
                    lay_flat=None) -> Path:
    """Write a catalogue shape's STLs (mm), ``design.json`` and ``preview.png``;
    and the STEP solids, ``frame.dxf`` (the rim ring and the opening) and the
    3MF files of its rim ring and mould that ``formats`` asks for, among
    :data:`SHAPE_SET_FORMATS` (see :func:`write_di_set`)."""
    d = shape_set.design
    title = f"{d.name}, perimeter {d.perimeter_m * 100:.3g} cm, A = {shape_set.record['frontal_area_m2'] * 1e4:.2f} cm2"

    def shown():
        spacing = 1.4 * max(profiles.extents(np.asarray(shape_set.record["opening_m"]))) + 0.01
        return [Shown(name, shape_set.parts[name], offset_m=(i * spacing, 0.0, 0.0))
                for i, name in enumerate(("frame", "film", "mould"))]

    return _write_set(shape_set, out_dir, shown if preview else None, title,
                      parse_formats(formats, SHAPE_SET_FORMATS), catalogue=True, lay_flat=lay_flat)
