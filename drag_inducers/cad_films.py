"""B-rep solids of a cup's film and mould (millimetres), from what the cup is exactly.

A :class:`~drag_inducers.cups.Cup` says what its solids are (``Cup.form``);
the CAD solids are built from those figures, not from the meshes:

- :class:`~drag_inducers.cups.ArchForm` (semi-cylinder films): the outer
  arch and the cavity are true half cylinders (a circular arc extruded) or,
  for a deeper or flatter arch, half-elliptic cylinders (an elliptic arc
  extruded); the film is the outer arch minus the cavity and the plug that
  opens it, as the mesh is.
- :class:`~drag_inducers.cups.DomeForm` (domes over the frame polygon, and
  the catalogue's domes over their sampled outlines): the surface
  z = H sqrt(1 - g^2) of :mod:`drag_inducers.films`.  Over the triangle of
  one polygon edge (centre, P_i, P_i+1) the gauge g is linear, g = n.p/d
  (n the edge's unit normal, d its distance from the centre), so there the
  dome is a patch of the elliptic cylinder (n.p/d)^2 + (z/H)^2 = 1 whose
  axis runs along the edge: exactly the rational quadratic Bezier patch with
  rows (P_i, P_i + H z, H z) and (P_i+1, P_i+1 + H z, H z), weights
  (1, sqrt(1/2), 1) (a quarter ellipse through s = cos(phi), z = H sin(phi)
  over each spoke, blended linearly between the two spokes, which the
  cylinder's rulings are).  The film is the closed shell of the outer
  patches, the inner ones (over the inner polygon, H - t deep) and the ring
  between the two outlines at z = 0: no boolean.  Over a catalogue outline
  sampled from a curve (the hemisphere's circle, the capsule's stadium) the
  patches stand on the same sampled polygon as the mesh, so the solid is
  the construction's exact surface over that polygon, not the curve's.
- :class:`~drag_inducers.cups.PlateForm` (flat films): a prism.
- :class:`~drag_inducers.cups.HullForm` (the catalogue's polyhedral cups):
  the convex hulls of the mesh's own points, as planar polygon faces; the
  film is the outer hull minus the cavity hull and the plug.

Each film also has the share of its volume its mesh holds
(:func:`film_volume_ratio`); the mould's base plate is the form's
footprint offset by :data:`~drag_inducers.cups.MOULD_BASE_MARGIN_M` with
true arcs at its corners.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drag_inducers.cad_solids import (cut, facet_area_ratio, fused, hull_solid, polygon_face, prism,
                                     round_facet_deficit_m3, turned_z)
from drag_inducers.cups import (MOULD_BASE_MARGIN_M, MOULD_BASE_THICKNESS_M, ArchForm, Cup, DomeForm, HullForm,
                                PlateForm)
from geomtools import profiles
from geomtools.cad import MM_PER_M, b3d
from geomtools.errors import GeometryError
from geomtools.solids import DEFAULT_SEGMENTS

__all__ = ["CupSolid", "dome_share", "film_part", "film_solid_mm", "film_volume_ratio", "form_solid_mm",
           "mould_part"]

#: Weight of the middle pole of a rational quadratic Bezier quarter ellipse.
QUARTER_WEIGHT = math.sqrt(0.5)
#: Gap (mm) within which the faces of a directly built shell are sewn together.
SEW_TOL_MM = 1e-6


@dataclass(frozen=True)
class CupSolid:
    """A B-rep solid of a cup's film or mould and its mesh's deficit.

    Attributes
    ----------
    shape_mm : build123d.Solid
    stl_deficit_m3 : float
        How much less the part's mesh holds than this solid, m^3, from the
        facet counts (:func:`film_volume_ratio`, :func:`~drag_inducers.cad_solids.round_facet_deficit_m3`).
    """

    shape_mm: object
    stl_deficit_m3: float


def dome_share(rings: int) -> float:
    """V / (A H) of the meshes' dome of ``rings`` rings (a pyramid frustum
    between two rings: ``sum dz (s0^2 + s0 s1 + s1^2) / 3`` with s = cos(phi),
    z = sin(phi)); the true dome's is 2/3 (A s^2 integrated over z)."""
    phi = np.linspace(0.0, math.pi / 2, int(rings) + 1)
    s, z = np.cos(phi), np.sin(phi)
    s[-1] = 0.0
    return float(np.sum(np.diff(z) * (s[:-1] ** 2 + s[:-1] * s[1:] + s[1:] ** 2) / 3.0))


def film_volume_ratio(form) -> float:
    """The share of a true film's (or form's) volume its mesh holds.

    An arch of k facets over its half turn is half an inscribed 2k-gon, so
    every section of the film, outer and cavity alike, holds
    :func:`~drag_inducers.cad_solids.facet_area_ratio` (2k) of the true
    one.  A dome's mesh of ``rings`` rings holds :func:`dome_share` of A H
    against the true 2/3, outer and cavity alike.  Plates and hulls are
    the meshes' own polygons: 1.
    """
    if isinstance(form, ArchForm):
        return facet_area_ratio(2 * form.facets)
    if isinstance(form, DomeForm):
        return dome_share(form.rings) / (2.0 / 3.0)
    if isinstance(form, (PlateForm, HullForm)):
        return 1.0
    raise GeometryError(f"a cup of form {type(form).__name__} has no CAD solid")


# -- arches -----------------------------------------------------------------------
def _arch_section(x_m: float, radius_m: float, depth_m: float, below_m: float = 0.0):
    """The arch's section in the plane x = ``x_m`` (a face, mm): the half disc
    or half ellipse over z = 0, with a rectangle ``below_m`` deep under it."""
    b = b3d()
    plane = b.Plane(origin=(x_m * MM_PER_M, 0.0, 0.0), x_dir=(0.0, 1.0, 0.0), z_dir=(1.0, 0.0, 0.0))
    r, h = radius_m * MM_PER_M, depth_m * MM_PER_M
    if math.isclose(r, h, rel_tol=1e-12):
        arc = b.Edge.make_circle(r, plane, 0.0, 180.0)
    else:
        arc = b.Edge.make_ellipse(r, h, plane, 0.0, 180.0)
    corners = [(-r, 0.0), (r, 0.0)] if below_m <= 0.0 else [(-r, 0.0), (-r, -below_m * MM_PER_M),
                                                            (r, -below_m * MM_PER_M), (r, 0.0)]
    points = [plane.from_local_coords(c) for c in corners]
    lines = [b.Edge.make_line(p, q) for p, q in zip(points[:-1], points[1:])]
    return b.Face(b.Wire([arc, *lines]))


def _arch_prism(half_length_m: float, radius_m: float, depth_m: float, below_m: float = 0.0):
    b = b3d()
    section = _arch_section(-half_length_m, radius_m, depth_m, below_m)
    return b.Solid.extrude(section, b.Vector(2.0 * half_length_m * MM_PER_M, 0.0, 0.0))


def _arch_film(form: ArchForm):
    outer = _arch_prism(form.half_length_m, form.radius_m, form.depth_m)
    cavity = _arch_prism(form.inner_half_length_m, form.inner_radius_m, form.inner_depth_m, below_m=form.depth_m)
    return turned_z(cut(outer, [cavity], "semi-cylinder film (outer arch minus cavity)"), form.turn_rad)


def _arch_form(form: ArchForm):
    return turned_z(_arch_prism(form.inner_half_length_m, form.inner_radius_m, form.inner_depth_m), form.turn_rad)


# -- domes ------------------------------------------------------------------------
def _ccw(polygon) -> np.ndarray:
    poly = profiles.as_polygon(polygon)
    return poly if profiles.is_counter_clockwise(poly) else poly[::-1]


def _dome_patches(polygon_m, depth_m: float) -> list:
    """The dome's faces over each edge of the polygon (module docstring), mm."""
    b = b3d()
    poly = _ccw(polygon_m) * MM_PER_M
    h = depth_m * MM_PER_M
    top = (0.0, 0.0, h)
    weights = [[1.0, QUARTER_WEIGHT, 1.0]] * 2
    faces = []
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        rows = [[(p[0], p[1], 0.0), (p[0], p[1], h), top], [(q[0], q[1], 0.0), (q[0], q[1], h), top]]
        faces.append(b.Face.make_bezier_surface(rows, weights))
    return faces


def _closed_solid(faces: list, what: str):
    """The solid bounded by ``faces`` sewn into one closed shell, outward."""
    b = b3d()
    from OCP.BRepLib import BRepLib

    shell = b.Shell(faces, tolerance=SEW_TOL_MM)
    solid = b.Solid(shell)
    BRepLib.OrientClosedSolid_s(solid.wrapped)
    if not solid.is_valid or not solid.volume > 0.0:
        raise GeometryError(f"{what}: its {len(faces)} faces do not sew into a closed solid")
    return solid


def _dome_outer(form: DomeForm):
    return _closed_solid([*_dome_patches(form.polygon, form.depth_m), polygon_face(_ccw(form.polygon))],
                         "dome")


def _dome_form(form: DomeForm):
    return _closed_solid([*_dome_patches(form.inner_polygon, form.inner_depth_m),
                          polygon_face(_ccw(form.inner_polygon))], "dome cavity")


def _dome_film(form: DomeForm):
    ring = polygon_face(_ccw(form.polygon), holes_m=[_ccw(form.inner_polygon)[::-1]])
    return _closed_solid([*_dome_patches(form.polygon, form.depth_m),
                          *_dome_patches(form.inner_polygon, form.inner_depth_m), ring], "dome film")


# -- the parts --------------------------------------------------------------------
def film_solid_mm(cup: Cup):
    """The film of ``cup`` as a B-rep solid (mm), in the cup's frame."""
    form = cup.form
    if isinstance(form, ArchForm):
        return _arch_film(form)
    if isinstance(form, DomeForm):
        return _dome_film(form)
    if isinstance(form, PlateForm):
        return prism(form.polygon, form.z0_m, form.z1_m)
    if isinstance(form, HullForm):
        outer = hull_solid(form.points, "cup")
        cavity = hull_solid(form.inner_points, "cup cavity")
        plug = prism(cup.inner_footprint, -cup.depth_m, 0.0)
        return cut(outer, [cavity, plug], "polyhedral film (outer hull minus cavity)")
    raise GeometryError(f"a cup of form {type(form).__name__} has no CAD solid")


def form_solid_mm(cup: Cup):
    """The mould's form (the cavity; a flat film's plate), B-rep (mm)."""
    form = cup.form
    if isinstance(form, ArchForm):
        return _arch_form(form)
    if isinstance(form, DomeForm):
        return _dome_form(form)
    if isinstance(form, PlateForm):
        return prism(form.polygon, form.z0_m, form.z1_m)
    if isinstance(form, HullForm):
        return hull_solid(form.inner_points, "cup cavity")
    raise GeometryError(f"a cup of form {type(form).__name__} has no CAD solid")


def _mould_base(footprint_m):
    """The base plate: the footprint offset by the margin, true arcs at the
    corners, from -MOULD_BASE_THICKNESS_M to 0."""
    b = b3d()
    face = polygon_face(_ccw(footprint_m))
    wire = face.outer_wire().offset_2d(MOULD_BASE_MARGIN_M * MM_PER_M, kind=b.Kind.ARC)
    outline = b.Face(wire)
    if not outline.area > face.area:
        raise GeometryError("the mould's base outline did not grow round its form")
    return b.Solid.extrude(outline, b.Vector(0.0, 0.0, -MOULD_BASE_THICKNESS_M * MM_PER_M))


def film_part(cup: Cup) -> CupSolid:
    """The film's solid and its mesh's deficit."""
    shape = film_solid_mm(cup)
    volume_m3 = shape.volume / MM_PER_M ** 3
    return CupSolid(shape, volume_m3 * (1.0 - film_volume_ratio(cup.form)))


def mould_part(cup: Cup) -> CupSolid:
    """The mould (form on its base plate) and its mesh's deficit: the form's
    (:func:`film_volume_ratio`) and the base's arcs (the mesh's base is
    offset with :data:`geomtools.solids.DEFAULT_SEGMENTS` facets a turn)."""
    form = form_solid_mm(cup)
    footprint = cup.inner_footprint if cup.inner is not None else cup.opening
    base = _mould_base(footprint)
    deficit = (form.volume / MM_PER_M ** 3 * (1.0 - film_volume_ratio(cup.form))
               + round_facet_deficit_m3(base, DEFAULT_SEGMENTS))
    return CupSolid(fused([base, form], "mould (form on its base)"), deficit)
