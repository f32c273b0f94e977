"""Gear parts as B-rep solids (STEP) and flat outlines (DXF).

The solids are the STL bodies of :func:`gears.body.gear_body` as a CAD
program edits them, built in millimetres from the same data:

- the toothed slab is the stair of prisms of :func:`gears.body.slab_layers`
  (the outline simplified as for the STL, and its inward offsets that print
  as the chamfer, computed by the same manifold3d calls).  Each layer's
  outline is a wire of splines through its points
  (:func:`gears.cad_wires.loop_wire`), so a tooth flank is a spline through
  the cut points, within :data:`~geomtools.cad.SPLINE_TOL_M` of the polyline
  the STL is made of;
- the hub boss is a true cylinder, and so is every stretch of the outline
  along the hub disk (an open pair's teeth stand on a fan from the axis,
  round which the hub shows): an arc of the boss's own circle;
- the bore is a true cylinder, or the hexagonal prism of
  :meth:`gears.body.Bore.section` (corners on the circumradius, opened by
  the clearance), through the body and the boss.

The layers are nested, each inside the next by a chamfer step, so the
stair is built face by face, with no boolean: the prisms' side faces, the
flat ring between two layers at each step, the bottom and top faces, the
bore's walls (when the bore lies inside the innermost layer, as it does
unless the hub wall is thinner than the chamfer), and the boss's side and
top (when the hub disk lies inside the innermost layer, as on spur gears
and closed pairs), all sharing their edges.  Where the hub shows in the
outline, the boss (a tube round the bore) is joined to the stair by OCCT's
boolean, the boss's cylinder and the outline's hub arcs one surface; a
bore outside the innermost layer is cut by another.

Every builder returns ``(shape_mm, deviation_m)``: the solid, in the frame
of its STL body (millimetres), and the most its outline curves stray from
the polylines of the STL's cross-sections, m.  The STL's round parts are
96-gons inscribed in the true circles, so the deviation counts their
sagitta ``r (1 - cos(pi / 96))`` too: within the splines' 5 um up to a
radius of 9.3 mm, beyond it the STL's facets' own error.

The DXF layers (:func:`pair_dxf_layers`, :func:`spur_dxf_layers`,
:func:`rack_dxf_layers`) hold each part's cut outline (the hub is inside
it) and its bore, in metres, for :func:`geomtools.dxf.write_dxf`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from manifold3d import CrossSection

from gears.body import CIRCLE_SEGMENTS, BodySpec, Bore, BoreKind, slab_layers
from gears.cad_wires import inside, islands, loop_wire
from gears.rack import RackCutter
from gears.teeth import single_contour
from geomtools.cad import MM_PER_M, SPLINE_MAX_POINTS, assembly, b3d, face_from_loops, prism
from geomtools.dxf import DXF_TOL_M
from geomtools.errors import GeometryError, InvalidDesign

__all__ = ["NEST_GAP_M", "PairPose", "body_outline_loops", "body_solid", "bore_loop",
           "pair_assembly", "pair_dxf_layers", "pair_poses", "pair_solid", "pair_solids", "posed_pair_dxf_layers",
           "rack_dxf_layers", "rack_solid", "spur_dxf_layers", "spur_solid"]

#: A layer of the stair, the hub disk or the bore lies inside another when
#: it does with this margin all round, m.
NEST_GAP_M = 1e-6


# -- B-rep faces ---------------------------------------------------------------------
# OCP (OCCT) is imported inside the functions: it is loaded with build123d,
# on first use (geomtools.cad.b3d), by body_solid before any of these run.
@dataclass(frozen=True)
class _Prism:
    """A face extruded between two heights: its side faces, bottom and
    top face, each as it bounds the prism (OCCT shapes, mm)."""

    sides: list
    bottom: object
    top: object


def _prism(face, z0_mm: float, z1_mm: float) -> _Prism:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Trsf, gp_Vec
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    shift = gp_Trsf()
    shift.SetTranslation(gp_Vec(0.0, 0.0, z0_mm))
    placed = TopoDS.Face(BRepBuilderAPI_Transform(face.wrapped, shift, True).Shape())
    made = BRepPrimAPI_MakePrism(placed, gp_Vec(0.0, 0.0, z1_mm - z0_mm))
    made.Build()
    first, last = made.FirstShape(), made.LastShape()
    sides, bottom, top = [], None, None
    explorer = TopExp_Explorer(made.Shape(), TopAbs_FACE)
    while explorer.More():
        current = explorer.Current()
        if current.IsSame(first):
            bottom = current
        elif current.IsSame(last):
            top = current
        else:
            sides.append(current)
        explorer.Next()
    if bottom is None or top is None:
        raise GeometryError("OCCT's prism of a layer has no bottom or top face")
    return _Prism(sides, bottom, top)


def _ccw_wire(face):
    """The outer wire of a face of a prism, counter-clockwise seen from +z."""
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_REVERSED
    from OCP.TopoDS import TopoDS

    face = TopoDS.Face(face)
    wire = BRepTools.OuterWire_s(face)
    return TopoDS.Wire(wire.Reversed()) if face.Orientation() == TopAbs_REVERSED else wire


def _flat_face(z_mm: float, outer, holes, up: bool):
    """The planar face at ``z_mm`` inside the wire ``outer`` and outside
    ``holes`` (wires counter-clockwise from +z, whose edges it shares),
    facing +z when ``up``."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.gp import gp_Dir, gp_Pln, gp_Pnt
    from OCP.TopoDS import TopoDS

    making = BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(0.0, 0.0, z_mm), gp_Dir(0.0, 0.0, 1.0)), outer)
    for hole in holes:
        making.Add(TopoDS.Wire(hole.Reversed()))
    if not making.IsDone():
        raise GeometryError(f"OCCT cannot make the flat face at z = {z_mm:.4g} mm")
    face = making.Face()
    return face if up else face.Reversed()


def _island_faces(section: CrossSection, radii_m: tuple[float, ...], what: str):
    """The planar faces (mm, z = 0) of a section's islands, each with its
    outer loop (m), and the most their wires stray from the loops, m."""
    b = b3d()
    faces, worst = [], 0.0
    for loops in islands(section, what):
        wires = []
        for loop in loops:
            wire, deviation = loop_wire(loop, radii_m)
            wires.append(wire)
            worst = max(worst, deviation)
        faces.append((b.Face(wires[0], wires[1:]), loops[0]))
    return faces, worst


def _nested(inner: CrossSection, outer: CrossSection) -> bool:
    """``inner`` lies inside ``outer`` with :data:`NEST_GAP_M` to spare."""
    return (inner.offset(NEST_GAP_M) - outer).is_empty()


def _sagitta_m(radius_m: float) -> float:
    """The most a circle strays from the STL's 96-gon inscribed in it, m."""
    return radius_m * (1.0 - math.cos(math.pi / CIRCLE_SEGMENTS))


def _circle_face(radius_m: float):
    b = b3d()
    return b.Face(b.Wire([b.Edge.make_circle(radius_m * MM_PER_M)]))


def _bore_radius_m(bore: Bore) -> float:
    """The round bore's radius, clearance included, m."""
    return bore.size_m / 2.0 + bore.clearance_m


def _circle_cover(radius_m: float) -> CrossSection:
    """A 96-gon round the circle of ``radius_m`` (its sides tangent to it)."""
    return CrossSection.circle(radius_m / math.cos(math.pi / CIRCLE_SEGMENTS), CIRCLE_SEGMENTS)


def _bore_cover(bore: Bore) -> CrossSection:
    """A polygon round the bore's true section."""
    return _circle_cover(_bore_radius_m(bore)) if bore.kind is BoreKind.ROUND else bore.section()


def _bore_face(bore: Bore):
    """The bore's section as a face (mm, z = 0): the true circle, or the hexagon."""
    if bore.kind is BoreKind.ROUND:
        return _circle_face(_bore_radius_m(bore))
    face, _ = face_from_loops([bore_loop(bore)])
    return face


# -- the body --------------------------------------------------------------------------
def body_solid(outline: CrossSection, spec: BodySpec, what: str = "gear body") -> tuple[object, float]:
    """The B-rep solid of :func:`gears.body.gear_body` (module notes).

    Parameters
    ----------
    outline : manifold3d.CrossSection
        The gear's outline (teeth and hub disk), metres, as given to
        :func:`~gears.body.gear_body`.
    spec : BodySpec
    what : str
        Names the part in errors.

    Returns
    -------
    shape_mm : build123d.Solid
        Millimetres, the gear axis on z, bottom face at z = 0.
    deviation_m : float, m
        The most its outline curves (and circles) stray from the polylines
        of the STL's cross-sections.

    Raises
    ------
    InvalidDesign
        On ``chamfer_m`` for a chamfer that consumes the outline.
    GeometryError
        When an outline cannot be splined within
        :data:`~geomtools.cad.SPLINE_TOL_M`, the layers are not nested, or
        OCCT's booleans leave other than one solid.
    """
    b = b3d()
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Shell, TopoDS_Solid

    t = spec.thickness_m
    layers = slab_layers(outline, spec, what)
    for inner, outer in zip(layers[:-1], layers[1:]):
        if not _nested(inner.section, outer.section):
            raise GeometryError(f"{what}: a chamfer step's offset does not lie inside the next one")
    bore, boss = spec.bore, spec.bore is not None and spec.hub_length_m > 0.0
    hub_m = spec.hub_radius_m
    # What lies inside the innermost layer is made face by face with the
    # stair; the rest (a hub that shows in the outline) by OCCT's booleans.
    bore_inside = bore is not None and _nested(_bore_cover(bore), layers[0].section)
    hub_inside = boss and _nested(_circle_cover(hub_m), layers[0].section)
    radii = () if bore is None else (hub_m,)
    faces, deviation = [], 0.0
    for layer in layers:
        island_faces, dev = _island_faces(layer.section, radii, what)
        faces.append(island_faces)
        deviation = max(deviation, dev)
    # Layer i spans z0_i .. t - z0_i: the stack runs up to the outline and down again.
    order = list(range(len(layers))) + list(range(len(layers) - 2, -1, -1))
    levels_mm = [(layer.z0_m * MM_PER_M) for layer in layers] \
        + [(t - layer.z0_m) * MM_PER_M for layer in layers[::-1]]
    builder = BRep_Builder()
    shell = TopoDS_Shell()
    builder.MakeShell(shell)
    stack = []
    for k, index in enumerate(order):
        prisms = [_prism(face, levels_mm[k], levels_mm[k + 1]) for face, _ in faces[index]]
        for made in prisms:
            for side in made.sides:
                builder.Add(shell, side)
        stack.append(prisms)
    # A ring at each step: the larger layer's islands, the smaller's inside them.
    for k in range(len(order) - 1):
        grows = order[k + 1] > order[k]
        large, small = (k + 1, k) if grows else (k, k + 1)
        for i, (_, loop) in enumerate(faces[order[large]]):
            outer = stack[large][i].bottom if grows else stack[large][i].top
            holes = [stack[small][j].top if grows else stack[small][j].bottom
                     for j, (_, inner) in enumerate(faces[order[small]]) if inside(inner[0], loop)]
            builder.Add(shell, _flat_face(levels_mm[k + 1], _ccw_wire(outer), [_ccw_wire(h) for h in holes],
                                          up=not grows))
    top_mm = levels_mm[-1]
    hole = top_hole = None
    if bore_inside:
        # The bore's walls, once from the bottom to the top (of the boss, when
        # it is made here too), facing the axis.
        height_mm = top_mm + (spec.hub_length_m * MM_PER_M if hub_inside else 0.0)
        hole = _prism(_bore_face(bore), 0.0, height_mm)
        for side in hole.sides:
            builder.Add(shell, side.Reversed())
        top_hole = hole.top
        if hub_inside:
            hub = _prism(_circle_face(hub_m), top_mm, height_mm)
            for side in hub.sides:
                builder.Add(shell, side)
            builder.Add(shell, _flat_face(height_mm, _ccw_wire(hub.top), [_ccw_wire(hole.top)], up=True))
            top_hole = hub.bottom
    for k, up, z_mm, end in ((0, False, 0.0, "bottom"), (len(order) - 1, True, top_mm, "top")):
        for i, (_, loop) in enumerate(faces[order[k]]):
            cap = getattr(stack[k][i], end)
            holes = []
            if hole is not None and inside(np.zeros(2), loop):
                holes.append(hole.bottom if end == "bottom" else top_hole)
            builder.Add(shell, _flat_face(z_mm, _ccw_wire(cap), [_ccw_wire(h) for h in holes], up=up))
    solid = TopoDS_Solid()
    builder.MakeSolid(solid)
    builder.Add(solid, shell)
    body = b.Solid(solid)
    if boss and not hub_inside:
        # The hub shows in the outline: the boss (a tube, when the bore is
        # made already) joined from mid-height, where it lies inside the
        # outline, its side on the outline's hub arcs.
        section = b.Face(_circle_face(hub_m).outer_wire(), [_bore_face(bore).outer_wire()]) if bore_inside \
            else _circle_face(hub_m)
        boss_solid = b.Solid.extrude(section, b.Vector(0.0, 0.0, (spec.hub_length_m + t / 2.0) * MM_PER_M))
        body = _one_solid(body.fuse(boss_solid.moved(b.Location((0.0, 0.0, t / 2.0 * MM_PER_M)))), what,
                          "joining the hub boss")
    if bore is not None and not bore_inside:
        tool = b.Solid.extrude(_bore_face(bore), b.Vector(0.0, 0.0, (t + spec.hub_length_m) * MM_PER_M + 2.0))
        body = _one_solid(body.cut(tool.moved(b.Location((0.0, 0.0, -1.0)))), what, "cutting the bore")
    if boss:
        deviation = max(deviation, _sagitta_m(hub_m))
    if bore is not None and bore.kind is BoreKind.ROUND:
        deviation = max(deviation, _sagitta_m(_bore_radius_m(bore)))
    return body, deviation


def _one_solid(shape, what: str, doing: str):
    """The one solid of a boolean's result (its faces merged where they
    share a plane or cylinder)."""
    solids = list(shape.clean().solids())
    if len(solids) != 1:
        raise GeometryError(f"{what}: {doing} leaves {len(solids)} solids, not one")
    return solids[0]


# -- the parts -----------------------------------------------------------------------
@dataclass(frozen=True)
class PairPose:
    """Where a gear of a pair stands in the pair frame (:data:`gears.pair.FRAME_CONVENTION`).

    Attributes
    ----------
    angle_rad : float, rad
        Counter-clockwise turn about the gear's own axis.
    centre_m : (float, float), m
        Its axis in the pair frame, after the turn.
    """

    angle_rad: float
    centre_m: tuple[float, float]

    def apply(self, points_m) -> np.ndarray:
        """Points ``(k, 2)`` of the gear's frame in the pair frame, m."""
        c, s = math.cos(self.angle_rad), math.sin(self.angle_rad)
        pts = np.asarray(points_m, float)
        return pts @ np.array([[c, s], [-s, c]]) + np.asarray(self.centre_m, float)

    def place(self, shape_mm):
        """A copy of ``shape_mm`` (in the gear's frame) placed in the pair frame."""
        b = b3d()
        turned = shape_mm.rotate(b.Axis.Z, math.degrees(self.angle_rad))
        return turned.translate(b.Vector(self.centre_m[0] * MM_PER_M, self.centre_m[1] * MM_PER_M, 0.0))


def pair_poses(built, theta_rad: float = 0.0) -> dict[str, PairPose]:
    """``{"driving": ..., "driven": ...}``: both gears posed as they mesh at
    ``theta_rad`` (as :meth:`gears.pair.GearPair.pose`, which the pictures
    and the mesh check use)."""
    phi = float(built.phi_of(theta_rad))
    return {"driving": PairPose(float(theta_rad), (0.0, 0.0)),
            "driven": PairPose(-phi, (float(built.pitch.centre_distance_m), 0.0))}


def pair_solid(built, name: str) -> tuple[object, float]:
    """``(shape_mm, deviation_m)`` of one gear of a built pair (``name``
    "driving" or "driven"), in its own frame, like its body of
    :meth:`gears.pair.GearPair.bodies`."""
    outlines = {"driving": built.driving_outline, "driven": built.driven_outline}
    if name not in outlines:
        raise InvalidDesign("gear", f"a pair's gears are 'driving' and 'driven', not {name!r}")
    return body_solid(outlines[name], built.design.body, f"{name} gear")


def pair_solids(built) -> dict[str, tuple[object, float]]:
    """``{"driving": (shape_mm, deviation_m), "driven": ...}`` of a built pair
    (:func:`pair_solid`)."""
    return {name: pair_solid(built, name) for name in ("driving", "driven")}


def pair_assembly(built, solids: dict | None = None, theta_rad: float = 0.0):
    """Both gears as one STEP assembly (mm), placed as they mesh at
    ``theta_rad`` (:func:`pair_poses`); ``solids`` as from
    :func:`pair_solids` (made when not given)."""
    solids = pair_solids(built) if solids is None else solids
    poses = pair_poses(built, theta_rad)
    return assembly([(name, poses[name].place(solids[name][0])) for name in ("driving", "driven")],
                    "gear pair")


def spur_solid(gear) -> tuple[object, float]:
    """The B-rep solid of a spur gear's body (:meth:`gears.spur.SpurGear.body`)."""
    if gear.body_spec is None:
        raise InvalidDesign("body", "this spur gear was made without a body (thickness, bore)")
    return body_solid(gear.outline, gear.body_spec, "spur gear")


def rack_solid(cutter: RackCutter, teeth: int, thickness_m: float) -> tuple[object, float]:
    """The mating rack of ``teeth`` teeth (:meth:`gears.rack.RackCutter.mating_rack_outline`)
    extruded from 0 to ``thickness_m``: a straight-sided prism, mm, as the
    rack STLs of :func:`gears.spur.write_spur` and the print sets."""
    return prism([cutter.mating_rack_outline(teeth)], 0.0, thickness_m, max_points=SPLINE_MAX_POINTS)


# -- flat outlines ---------------------------------------------------------------------
def bore_loop(bore: Bore, tol_m: float = DXF_TOL_M) -> np.ndarray:
    """The bore's outline, (k, 2) m, counter-clockwise: the hexagon's corners
    (on the circumradius, a corner on +x), or the circle sampled so finely
    that its chords stray at most ``tol_m / 2`` from it."""
    if bore.kind is BoreKind.HEX:
        angles = np.arange(6) * math.pi / 3.0
        return bore.circumradius_m * np.column_stack([np.cos(angles), np.sin(angles)])
    radius = bore.circumradius_m
    # A chord over 2 pi / k strays r (1 - cos(pi / k)) from its arc.
    count = max(8, math.ceil(math.pi / math.acos(max(-1.0, 1.0 - 0.5 * tol_m / radius))))
    angles = np.arange(count) * 2.0 * math.pi / count
    return radius * np.column_stack([np.cos(angles), np.sin(angles)])


def body_outline_loops(outline: CrossSection, spec: BodySpec | None, what: str) -> list[np.ndarray]:
    """A gear body's flat outlines, m: the cut outline (hub disk inside it)
    and, with a bore, the bore's loop."""
    loops = [single_contour(outline, f"{what} outline")]
    if spec is not None and spec.bore is not None:
        loops.append(bore_loop(spec.bore))
    return loops


def pair_dxf_layers(built) -> dict[str, list[tuple[str, list[np.ndarray]]]]:
    """``{"driving": [("driving", loops)], "driven": [...]}``: each gear's
    layer in its own frame (for ``driving.dxf`` and ``driven.dxf``)."""
    spec = built.design.body
    return {name: [(name, body_outline_loops(outline, spec, f"{name} gear"))]
            for name, outline in (("driving", built.driving_outline), ("driven", built.driven_outline))}


def posed_pair_dxf_layers(built, theta_rad: float = 0.0) -> list[tuple[str, list[np.ndarray]]]:
    """Both gears' layers in the pair frame, posed as they mesh at
    ``theta_rad`` (for ``pair.dxf``)."""
    poses = pair_poses(built, theta_rad)
    return [(name, [poses[name].apply(loop) for loop in layers[0][1]])
            for name, layers in pair_dxf_layers(built).items()]


def spur_dxf_layers(gear) -> list[tuple[str, list[np.ndarray]]]:
    """``[("gear", loops)]`` of a spur gear."""
    return [("gear", body_outline_loops(gear.outline, gear.body_spec, "spur gear"))]


def rack_dxf_layers(cutter: RackCutter, teeth: int) -> list[tuple[str, list[np.ndarray]]]:
    """``[("rack", [outline])]`` of the mating rack of ``teeth`` teeth."""
    return [("rack", [cutter.mating_rack_outline(teeth)])]

