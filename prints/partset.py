"""The print-ready part set of a study: each part named, laid flat, in its material.

Drag-inducer study (:func:`di_parts`)
    Per design: its frame (the T frame with the socket bore that slides on
    the tail rod), the film mould, and the printed tail (hub, rod and both
    frames in one piece) for each connection style asked for.  The socket
    bore is opened by the material's fit clearance: the design is rebuilt
    with a :class:`~drag_inducers.parts.TailDesign` whose ``fit_clearance_m``
    is the material's (:func:`di_design_for`), so the bore radius is
    ``rod_diameter_m / 2 + fit_clearance_m``.  Designs that share frame and
    film (the same design in two styles) share one mould.
Gear study (:func:`gear_parts`)
    The two bodies of a built pair, their bores opened by the material's fit
    clearance: the pair's :class:`~gears.body.Bore` carries ``clearance_m``,
    and a pair built with another clearance is rebuilt with the material's
    (:func:`gear_design_for` makes that design up front, so one build does).
Spur pinion and rack (:func:`spur_rack_parts`)
    A standard pinion cut by the same rack generator and its mating rack,
    the rack's outline extruded to the face width.

Every part's mesh is in metres, laid flat by :func:`prints.orient.orient_flat`
and centred on the bed of its material's printer.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from functools import partial

import trimesh

from drag_inducers.build import build_di_set
from drag_inducers.layout import ConnectionStyle
from gears.body import BodySpec
from gears.pair import build_pair
from gears.rack import RackCutter
from gears.spur import spur_gear
from geomtools.errors import InvalidDesign
from geomtools.materials import Material, get_material
from geomtools.meshcheck import to_trimesh
from geomtools.solids import checked, extrude, from_arrays
from prints.orient import Placement, orient_flat
from prints.part_files import PartSolid
from prints.printers import get_printer

__all__ = ["PART_NAME", "PART_TOL", "PartTolerances", "PrintPart", "di_design_for", "di_parts", "gear_design_for",
           "gear_parts", "make_part", "print_mesh", "spur_rack_parts"]

#: A part name: it becomes a file name.
PART_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,95}$")


@dataclass(frozen=True)
class PartTolerances:
    """Tolerances of a print part's mesh and fits, m."""

    #: Edges shorter than this are collapsed before a part is written: 0.1 um,
    #: a two-thousandth of a 0.2 mm layer (see :func:`print_mesh`).
    edge_m: float = 1e-7
    #: Two bore clearances closer than this are the same.
    clearance_m: float = 1e-9


PART_TOL = PartTolerances()


@dataclass(frozen=True, eq=False)
class PrintPart:
    """One part to print.

    Attributes
    ----------
    name : str
        Unique in a part set; the file stem (``c.2-frame``).
    kind : str
        What it is: ``di-frame``, ``di-mould``, ``di-tail``, ``gear-driving``,
        ``gear-driven``, ``spur-pinion``, ``rack``, or a caller's own.
    mesh : trimesh.Trimesh
        Metres, laid flat (lowest point z = 0).
    material : Material
    placement : Placement or None
        How the mesh was laid flat from the design's frame (rotation,
        translation, rule); None for a mesh given already placed.
    source : dict
        Plain data naming what it was made from (design name, record).
    solid : callable or None
        Makes the part's B-rep solid (:class:`prints.part_files.PartSolid`,
        in the design's frame) for its STEP file; called only when STEP is
        asked for.
    outlines : callable or None
        Makes its flat outlines (a list of (n, 2) loops, metres, in the
        design's plane) for its DXF file; None for a part that has none.
    """

    name: str
    kind: str
    mesh: trimesh.Trimesh
    material: Material
    placement: Placement | None = None
    source: dict = field(default_factory=dict)
    solid: Callable[[], object] | None = field(default=None, repr=False)
    outlines: Callable[[], list] | None = field(default=None, repr=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not PART_NAME.match(self.name):
            raise InvalidDesign("part", f"part name {self.name!r} must be 1-96 letters, digits, '.', '_' "
                                        f"or '-' (it becomes a file name)")
        if not isinstance(self.mesh, trimesh.Trimesh) or len(self.mesh.faces) == 0:
            raise InvalidDesign("part", f"part {self.name!r}: mesh must be a non-empty trimesh.Trimesh")
        if not isinstance(self.material, Material):
            raise InvalidDesign("material", f"part {self.name!r}: material must be a Material, "
                                            f"got {type(self.material).__name__}")


def print_mesh(mesh: trimesh.Trimesh, what: str) -> trimesh.Trimesh:
    """``mesh`` (metres) with every edge shorter than ``PART_TOL.edge_m``
    collapsed, by manifold3d, which keeps the solid closed and oriented.

    Booleans leave vertices a nanometre apart (a gear body from
    :func:`gears.pair.build_pair` has them).  Binary STL stores float32
    millimetres, whose spacing is 15 nm at 250 mm from the origin: moved onto
    the middle of a bed, such vertices fall onto one float32 value, the STL
    reader merges them and the stored mesh is no longer closed.  Collapsing
    the edges first keeps every stored vertex distinct anywhere on the bed.
    """
    solid = from_arrays(mesh.vertices, mesh.faces, what)
    return to_trimesh(checked(solid.simplify(PART_TOL.edge_m), f"{what}: collapsing sub-micrometre edges"))


def make_part(name: str, kind: str, mesh: trimesh.Trimesh, material, source: dict | None = None,
              solid: Callable[[], object] | None = None, outlines: Callable[[], list] | None = None) -> PrintPart:
    """A part cleaned (:func:`print_mesh`), laid flat and centred on the bed
    of ``material``'s printer.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Metres, in the design's own frame; a closed, oriented solid.
    material : Material or str
    solid, outlines : callable or None
        See :class:`PrintPart`.

    Raises
    ------
    GeometryError
        When manifold3d does not take the mesh as a closed solid.
    """
    material = get_material(material)
    placement = orient_flat(print_mesh(mesh, f"part {name}"), get_printer(material.printer).bed_size_m)
    return PrintPart(name=name, kind=kind, mesh=placement.mesh, material=material, placement=placement,
                     source=dict(source or {}), solid=solid, outlines=outlines)


# -- the parts' solids and outlines (made only when a STEP or DXF is asked for) --
def _di_solid(design, name: str) -> PartSolid:
    from drag_inducers.cad import di_parts as cad_parts, expected_stl_volume_m3

    part = cad_parts(design, [name])[name]
    return PartSolid(part.shape_mm, None, expected_stl_volume_m3(part) / part.volume_m3)


def _frame_loops(design) -> list:
    from drag_inducers.cad import frame_outline_loops

    return frame_outline_loops(design)


def _gear_solid(built, which: str) -> PartSolid:
    from gears.cad import pair_solid

    return PartSolid(*pair_solid(built, which))


def _gear_loops(built, which: str) -> list:
    from gears.cad import pair_dxf_layers

    return [loop for _, loops in pair_dxf_layers(built)[which] for loop in loops]


def _spur_solid(gear) -> PartSolid:
    from gears.cad import spur_solid

    return PartSolid(*spur_solid(gear))


def _spur_loops(gear) -> list:
    from gears.cad import spur_dxf_layers

    return [loop for _, loops in spur_dxf_layers(gear) for loop in loops]


def _rack_solid(cutter, teeth: int, thickness_m: float) -> PartSolid:
    from gears.cad import rack_solid

    return PartSolid(*rack_solid(cutter, teeth, thickness_m))


def _rack_loops(cutter, teeth: int) -> list:
    from gears.cad import rack_dxf_layers

    return [loop for _, loops in rack_dxf_layers(cutter, teeth) for loop in loops]


# -- drag inducers -------------------------------------------------------------
def di_design_for(design, material):
    """``design`` (a :class:`~drag_inducers.build.DIDesign`) in ``material``:
    its density for the masses, its fit clearance on the tail's socket."""
    material = get_material(material)
    tail = replace(design.tail, fit_clearance_m=material.fit_clearance_m)
    return replace(design, tail=tail, material=material)


def _pairs(designs) -> list[tuple[str, object]]:
    items = list(designs.items()) if isinstance(designs, dict) else list(designs)
    out = []
    for item in items:
        if not (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str)):
            raise InvalidDesign("designs", f"designs must be (name, DIDesign) pairs, got {item!r}")
        out.append(item)
    names = [name for name, _ in out]
    if len(set(names)) != len(names):
        raise InvalidDesign("designs", f"design names repeat: {sorted(n for n in set(names) if names.count(n) > 1)}")
    return out


def di_parts(designs, material="pla", styles: Iterable | None = None) -> list[PrintPart]:
    """Frame, film mould and tail of every design of a drag-inducer study.

    Parameters
    ----------
    designs : sequence of (str, DIDesign), or dict
        Name and design (``[("c.2", DIDesign(...))]``).
    material : Material or str
        Every part's material; its fit clearance opens the frame's socket.
    styles : iterable of ConnectionStyle (or 1, 2, "along-rib", ...) or None
        Connection styles to make a frame and a tail for; None: the design's
        own style.  With ``styles`` the frame and tail names carry the style
        (``c-frame-style1``); without, they do not (``c.2-frame``).

    Returns
    -------
    list of PrintPart
        Per design, in order: frame(s), mould (unless an earlier design has
        the same frame and film: then that mould's ``source["used_by"]``
        names both), tail(s).

    Raises
    ------
    InvalidDesign
        For a style the design's frame cannot take, or repeated names.
    """
    material = get_material(material)
    wanted = None if styles is None else [ConnectionStyle.parse(s) for s in styles]
    parts: list[PrintPart] = []
    moulds: dict[str, PrintPart] = {}
    for name, design in _pairs(designs):
        design = di_design_for(design, material)
        frames, tails = [], []
        mould_mesh = None
        for style in (wanted if wanted is not None else [design.style]):
            styled = replace(design, style=style)
            built = build_di_set(styled)
            suffix = "" if wanted is None else f"-style{int(style)}"
            source = {"design": name, "style": int(style), "inputs": built.record["inputs"]}
            frames.append(make_part(f"{name}-frame{suffix}", "di-frame", built.parts["frame"], material,
                                    {**source, "socket_bore_radius_m": styled.tail.rod_diameter_m / 2
                                     + styled.tail.fit_clearance_m},
                                    solid=partial(_di_solid, styled, "frame"),
                                    outlines=partial(_frame_loops, styled)))
            tails.append(make_part(f"{name}-tail{suffix}", "di-tail", built.parts["tail"], material, source,
                                   solid=partial(_di_solid, styled, "tail")))
            mould_mesh = built.parts["mould"]
        key = json.dumps([design.frame.to_record(), design.film.to_record()], sort_keys=True, default=str)
        parts += frames
        if key in moulds:
            moulds[key].source["used_by"].append(name)
        else:
            mould = make_part(f"{name}-mould", "di-mould", mould_mesh, material,
                              {"design": name, "used_by": [name], "film": design.film.to_record()},
                              solid=partial(_di_solid, design, "mould"))
            moulds[key] = mould
            parts.append(mould)
        parts += tails
    _unique(parts)
    return parts


# -- gears ---------------------------------------------------------------------
def gear_design_for(design, material):
    """``design`` (a :class:`~gears.pair.GearPairDesign`) with its bore opened
    by the material's fit clearance."""
    material = get_material(material)
    bore = replace(design.body.bore, clearance_m=material.fit_clearance_m)
    return replace(design, body=replace(design.body, bore=bore))


def gear_parts(built, material="pla", prefix: str = "gear", rebuild: bool = True) -> list[PrintPart]:
    """The driving and driven bodies of a built pair (:func:`gears.pair.build_pair`).

    Parameters
    ----------
    built : GearPair
    material : Material or str
    prefix : str
        Part names are ``{prefix}-driving`` and ``{prefix}-driven``.
    rebuild : bool
        When the pair's bore clearance is not the material's: rebuild the
        pair with it (a full :func:`~gears.pair.build_pair`, seconds), or with
        False refuse.  The bore clearance also sizes the hub, and with it
        where teeth can stand, so the bodies alone cannot be re-made.

    Raises
    ------
    InvalidDesign
        When the pair does not mesh (it is never printed), or its clearance
        differs and ``rebuild`` is False.
    """
    material = get_material(material)
    if abs(built.design.body.bore.clearance_m - material.fit_clearance_m) > PART_TOL.clearance_m:
        if not rebuild:
            raise InvalidDesign("bore_clearance_m", f"the pair's bore clearance is "
                                                    f"{built.design.body.bore.clearance_m * 1e3:g} mm but "
                                                    f"{material.name} wants {material.fit_clearance_m * 1e3:g} mm: "
                                                    f"build it from gear_design_for(design, material)")
        built = build_pair(gear_design_for(built.design, material))
    if not built.mesh.meshes:
        raise InvalidDesign("gears", "the gear pair does not mesh (see its mesh check); it is not printed")
    record = built.design.to_record()
    parts = []
    for which, solid in zip(("driving", "driven"), built.bodies()):
        parts.append(make_part(f"{prefix}-{which}", f"gear-{which}", to_trimesh(solid), material,
                               {"gear": which, "design": record}, solid=partial(_gear_solid, built, which),
                               outlines=partial(_gear_loops, built, which)))
    _unique(parts)
    return parts


def spur_rack_parts(teeth: int, module_m: float, pressure_angle_rad: float, thickness_m: float, bore,
                    rack_teeth: int, material="pla", backlash_m: float = 0.1e-3,
                    prefix: str = "spur") -> list[PrintPart]:
    """A standard spur pinion and its mating rack.

    Parameters
    ----------
    teeth : int
        Pinion teeth.
    module_m, pressure_angle_rad, backlash_m
        Of the rack generator (:class:`gears.rack.RackCutter`).
    thickness_m : float, m
        Face width of both.
    bore : gears.body.Bore
        The pinion's shaft hole; its clearance is replaced by the material's.
    rack_teeth : int
    material : Material or str
    prefix : str
        Names ``{prefix}-pinion`` and ``{prefix}-rack``.
    """
    material = get_material(material)
    cutter = RackCutter(module_m, pressure_angle_rad, backlash_m=backlash_m)
    spec = BodySpec(thickness_m, replace(bore, clearance_m=material.fit_clearance_m))
    pinion = spur_gear(teeth, cutter, spec)
    rack = extrude(cutter.mating_rack_outline(rack_teeth), 0.0, thickness_m)
    source = {"teeth": int(teeth), "module_m": module_m, "pressure_angle_rad": pressure_angle_rad,
              "backlash_m": backlash_m, "thickness_m": thickness_m}
    parts = [make_part(f"{prefix}-pinion", "spur-pinion", to_trimesh(pinion.body()), material,
                       {**source, "bore": spec.bore.describe(), "bore_clearance_m": spec.bore.clearance_m},
                       solid=partial(_spur_solid, pinion), outlines=partial(_spur_loops, pinion)),
             make_part(f"{prefix}-rack", "rack", to_trimesh(rack), material,
                       {**source, "rack_teeth": int(rack_teeth),
                        "rack_length_m": float(rack_teeth * math.pi * module_m)},
                       solid=partial(_rack_solid, cutter, rack_teeth, thickness_m),
                       outlines=partial(_rack_loops, cutter, rack_teeth))]
    _unique(parts)
    return parts


def _unique(parts: list[PrintPart]) -> None:
    names = [p.name for p in parts]
    if len(set(names)) != len(names):
        raise InvalidDesign("part", f"part names repeat: {sorted(n for n in set(names) if names.count(n) > 1)}")

