"""CAD solids (STEP) and outlines (DXF) of the drag-inducer parts.

Every part :func:`drag_inducers.build.build_di_set` and
:func:`~drag_inducers.build.build_shape_set` mesh is built here again as a
B-rep solid (build123d on OCCT, millimetres, imported on first use), in the
same frame as its mesh and from the same figures, with true surfaces:

- ``frame``: true cylinders along every rod of the frame's rod network
  (:func:`drag_inducers.parts.frame_network`), each inset
  :data:`~geomtools.solids.JOINT_INSET` of its radius at both ends, true
  balls of :data:`~geomtools.solids.JOINT_BALL_SCALE` times the radius at
  the joints, the socket tube and its ball, fused, and the socket bored for
  the tail rod (:func:`drag_inducers.parts.socket`), as
  :func:`drag_inducers.parts.frame_solid` builds the mesh;
- ``film`` and ``mould``: from what the cup is (:mod:`drag_inducers.cad_films`);
- ``di``: frame without bore and film, fused (the CFD body);
- ``tail``: tail rod, hub and both frames without bore, fused, minus the
  shaft bore; ``rotor``: the same without the bore and with both films;
- a catalogue shape's ``frame`` (its rim ring): the rod network along the
  opening polygon, with :data:`~drag_inducers.limits.RIM_RING_SEGMENTS`
  facets in its mesh; its ``di`` is its film.

The STEP solid against the STL
------------------------------
The meshes are facetted with their vertices on the true surfaces (rods are
inscribed polygons of ``segments`` facets, balls manifold3d's spheres,
arches inscribed half polygons, domes ring stacks on the dome), so each STL
holds less than its solid by an amount the facet counts fix
(:mod:`drag_inducers.cad_solids`, :func:`drag_inducers.cad_films.film_volume_ratio`).
Every :class:`CadPart` carries that deficit, ``stl_deficit_m3``, computed
from its own B-rep: the rods', balls' and bores' faces left after the fuse
(for the DI body and the rotor, only those of the frames and the tail, the
films' own faces being facetted otherwise) and the film's volume times its
mesh's known share; the STEP's volume is then checked against the STL's
plus that deficit (:func:`expected_stl_volume_m3`), within
:data:`geomtools.cad.STEP_VOLUME_TOL` (0.5 %).  A rod of 24 facets holds
1.14 % less than the true rod and a ball of 24 segments 3.9 % less, so
without the deficit a frame's solid is some 1.5 % larger than its STL; with
it, the two agree within about 0.1 % down to 8 facets (what remains is where two
round faces meet: the meshes' seams are not the true ones).

Outlines
--------
:func:`frame_outline_loops` is the frame's plan view in its plane z = 0
(its shadow: the frame is symmetric about that plane, and the bore hides
inside the socket's outline): every rod's centre line offset by the rod's
radius with round ends, joined with the joint balls' discs and the
socket's flat-ended tube and ball, unioned with manifold3d's CrossSection
(a rod ends flat inside its balls, 0.3 r from the joint, where its corners
lie 1.044 r from the joint, inside the ball's disc of 1.1 r, which also
covers the round end); loops wind
counter-clockwise round material, holes (the windows of a frame whose rim
tips are joined) clockwise.  Circles are polygons within
:data:`PLANFORM_TOL_M` of the true outline (vertices on it).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from drag_inducers.cad_films import film_part, mould_part
from drag_inducers.cad_solids import cut, cylinder, fused, placed, round_facet_deficit_m3, sphere
from drag_inducers.catalogue import shape_cup
from drag_inducers.films import frame_cup
from drag_inducers.limits import RIM_RING_SEGMENTS
from drag_inducers.parts import di_placements, frame_network, socket
from geomtools.cad import MM_PER_M
from geomtools.errors import GeometryError, InvalidDesign
from geomtools.solids import JOINT_BALL_SCALE, JOINT_INSET

__all__ = ["DI_PARTS", "PLANFORM_TOL_M", "SHAPE_PARTS", "CadPart", "di_outlines", "di_parts", "di_solids",
           "expected_stl_volume_m3", "frame_outline_loops", "ring_outline_loops", "shape_outlines",
           "shape_parts", "shape_solids"]

#: The parts of a T-frame set and of a catalogue shape's set (``PART_FILES``' keys).
DI_PARTS = ("frame", "film", "mould", "di", "tail", "rotor")
SHAPE_PARTS = ("frame", "film", "mould", "di")
#: The most a planform's polygon strays inside its true outline, m (a
#: twentieth of the DXF's chordal tolerance, so the drawing's own
#: reduction is what the drawing's tolerance states).
PLANFORM_TOL_M = 2.5e-7


@dataclass(frozen=True)
class CadPart:
    """One part's B-rep solid and what its STL is expected to lack.

    Attributes
    ----------
    name : str
        The part (a key of ``PART_FILES``).
    shape_mm : build123d.Solid
        Millimetres, in the part's mesh's frame.
    stl_deficit_m3 : float
        The volume the part's STL lacks against this solid, from its facet
        counts (module docstring), m^3.
    """

    name: str
    shape_mm: object
    stl_deficit_m3: float

    @property
    def volume_m3(self) -> float:
        return float(self.shape_mm.volume) / MM_PER_M ** 3


def expected_stl_volume_m3(part: CadPart) -> float:
    """The volume the part's STL should have: the solid's minus its facet deficit, m^3."""
    return part.volume_m3 - part.stl_deficit_m3


def _names(names: Iterable[str] | None, known: tuple[str, ...]) -> tuple[str, ...]:
    if names is None:
        return known
    names = tuple(names)
    unknown = [n for n in names if n not in known]
    if unknown:
        raise InvalidDesign("parts", f"no part {unknown[0]!r}; the parts are {', '.join(known)}")
    return tuple(n for n in known if n in names)


def _rod_network(points_m: np.ndarray, edges, radius_m: float, what: str) -> list:
    """Cylinders along ``edges`` inset at both ends, and balls at the joints
    (as :func:`geomtools.solids.rod_network`), each ball's pole inside one
    of its rods (:func:`drag_inducers.cad_solids.sphere`)."""
    inset = JOINT_INSET * radius_m
    parts, poles = [], {}
    for i, j in edges:
        a, b = points_m[i], points_m[j]
        length = float(np.linalg.norm(b - a))
        if length <= 2 * inset:
            raise GeometryError(f"{what}: rod from {a} to {b} ({length * 1e3:.3g} mm) is shorter than its "
                                f"joints ({2 * inset * 1e3:.3g} mm)")
        step = (b - a) / length * inset
        parts.append(cylinder(a + step, b - step, radius_m))
        poles.setdefault(i, b - a)
        poles.setdefault(j, a - b)
    return parts + [sphere(p, JOINT_BALL_SCALE * radius_m, poles.get(k)) for k, p in enumerate(points_m)]


class _DiBuild:
    """The solids of one T-frame design, each built once when first asked for."""

    def __init__(self, design):
        self.design = design
        self.segments = int(design.segments)

    @functools.cached_property
    def cup(self):
        return frame_cup(self.design.frame, self.design.film)

    @functools.cached_property
    def frame_plain(self):
        """The frame without the bore (the DI body's, the tail's)."""
        frame, design = self.design.frame, self.design
        points, edges = frame_network(frame)
        mount = socket(frame, design.style, design.tail)
        parts = _rod_network(points, edges, frame.section_diameter_m / 2, f"T frame of {frame.n_ribs} ribs")
        parts += [cylinder(mount.start, mount.end, mount.radius_m),
                  sphere(np.zeros(3), mount.ball_radius_m, mount.direction)]
        return fused(parts, f"frame of {frame.n_ribs} ribs")

    @functools.cached_property
    def film(self):
        return film_part(self.cup)

    @functools.cached_property
    def tail_core(self):
        """Tail rod, hub and both frames without bores, in the tail's frame."""
        tail, design = self.design.tail, self.design
        half = tail.tail_radius_m
        parts = [cylinder((-half, 0, 0), (half, 0, 0), tail.rod_diameter_m / 2),
                 cylinder((0, -tail.hub_length_m / 2, 0), (0, tail.hub_length_m / 2, 0), tail.hub_diameter_m / 2)]
        parts += [placed(self.frame_plain, rotation, offset) for rotation, offset in
                  di_placements(design.frame, design.style, tail)]
        return fused(parts, "tail (hub, rod and both frames)")

    def part(self, name: str) -> CadPart:
        design, n = self.design, self.segments
        if name == "frame":
            mount = socket(design.frame, design.style, design.tail)
            bore = cylinder(mount.bore_start, mount.bore_end, mount.bore_radius_m)
            shape = cut(self.frame_plain, [bore], "socket bore")
            return CadPart(name, shape, round_facet_deficit_m3(shape, n))
        if name == "film":
            return CadPart(name, self.film.shape_mm, self.film.stl_deficit_m3)
        if name == "mould":
            mould = mould_part(self.cup)
            return CadPart(name, mould.shape_mm, mould.stl_deficit_m3)
        if name == "di":
            shape = fused([self.frame_plain, self.film.shape_mm], "DI body (frame and film)")
            deficit = round_facet_deficit_m3(shape, n, of=self.frame_plain) + self.film.stl_deficit_m3
            return CadPart(name, shape, deficit)
        tail = design.tail
        if name == "tail":
            shaft = cylinder((0, -tail.hub_length_m, 0), (0, tail.hub_length_m, 0), tail.shaft_diameter_m / 2)
            shape = cut(self.tail_core, [shaft], "hub shaft bore")
            return CadPart(name, shape, round_facet_deficit_m3(shape, n))
        films = [placed(self.film.shape_mm, rotation, offset) for rotation, offset in
                 di_placements(design.frame, design.style, tail)]
        shape = fused([self.tail_core, *films], "spinning tail")
        deficit = round_facet_deficit_m3(shape, n, of=self.tail_core) + 2 * self.film.stl_deficit_m3
        return CadPart(name, shape, deficit)


def di_parts(design, names: Iterable[str] | None = None) -> dict[str, CadPart]:
    """B-rep solids of a T-frame design's parts (:class:`drag_inducers.build.DIDesign`).

    Parameters
    ----------
    design : DIDesign
    names : iterable of str, optional
        Parts among :data:`DI_PARTS`; all of them when None.

    Returns
    -------
    dict of str to CadPart
        In the order of :data:`DI_PARTS`.

    Raises
    ------
    InvalidDesign
        For a name that is no part.
    GeometryError
        When OCCT cannot build a part as one solid.
    """
    build = _DiBuild(design)
    return {name: build.part(name) for name in _names(names, DI_PARTS)}


def di_solids(design, names: Iterable[str] | None = None) -> dict[str, object]:
    """The solids (build123d, millimetres) of :func:`di_parts`."""
    return {name: part.shape_mm for name, part in di_parts(design, names).items()}


def _shape_cup(design):
    return shape_cup(design.name, design.perimeter_m, design.thickness_m, design.segments, **design.params)


def shape_parts(design, names: Iterable[str] | None = None) -> dict[str, CadPart]:
    """B-rep solids of a catalogue shape's parts (:class:`drag_inducers.build.ShapeDesign`),
    keyed as :data:`SHAPE_PARTS`; see :func:`di_parts`."""
    chosen = _names(names, SHAPE_PARTS)
    cup = _shape_cup(design)
    out: dict[str, CadPart] = {}
    film = film_part(cup) if {"film", "di"} & set(chosen) else None
    for name in chosen:
        if name == "frame":
            opening = np.asarray(cup.opening, float)
            points = np.column_stack([opening, np.zeros(len(opening))])
            index = np.arange(len(points))
            edges = np.column_stack([index, np.roll(index, -1)])
            shape = fused(_rod_network(points, edges, design.section_diameter_m / 2, "rim ring"), "rim ring")
            out[name] = CadPart(name, shape, round_facet_deficit_m3(shape, RIM_RING_SEGMENTS))
        elif name == "mould":
            mould = mould_part(cup)
            out[name] = CadPart(name, mould.shape_mm, mould.stl_deficit_m3)
        else:
            out[name] = CadPart(name, film.shape_mm, film.stl_deficit_m3)
    return out


def shape_solids(design, names: Iterable[str] | None = None) -> dict[str, object]:
    """The solids (build123d, millimetres) of :func:`shape_parts`."""
    return {name: part.shape_mm for name, part in shape_parts(design, names).items()}


# -- outlines ---------------------------------------------------------------------
def _circle_facets(radius_m: float) -> int:
    """Facets of a circle whose chords stray at most PLANFORM_TOL_M inside it
    (a chord of angle 2 pi/n lies r (1 - cos(pi/n)) inside), a multiple of 4."""
    n = math.pi / math.acos(1.0 - PLANFORM_TOL_M / radius_m)
    return 4 * math.ceil(n / 4)


def _disc(centre_m, radius_m: float):
    from manifold3d import CrossSection

    c = np.asarray(centre_m, float)[:2]
    return CrossSection.circle(radius_m, _circle_facets(radius_m)).translate((float(c[0]), float(c[1])))


def _stadium(a_m, b_m, radius_m: float):
    """A centre line from a to b offset by the radius, round ends."""
    from manifold3d import CrossSection

    return CrossSection.batch_hull([_disc(a_m, radius_m), _disc(b_m, radius_m)])


def _strip(a_m, b_m, radius_m: float):
    """A centre line from a to b offset by the radius, flat ends (a tube's plan view)."""
    from manifold3d import CrossSection

    a, b = np.asarray(a_m, float)[:2], np.asarray(b_m, float)[:2]
    along = (b - a) / np.linalg.norm(b - a)
    across = np.array([-along[1], along[0]]) * radius_m
    return CrossSection([np.ascontiguousarray([a - across, b - across, b + across, a + across])])


def _loops(shapes: list, what: str) -> list[np.ndarray]:
    from manifold3d import CrossSection, OpType

    union = CrossSection.batch_boolean(shapes, OpType.Add)
    loops = [np.asarray(p, float) for p in union.to_polygons()]
    if not loops:
        raise GeometryError(f"{what}: the planform is empty")
    return loops


def _network_discs(points_m, edges, radius_m: float) -> list:
    shapes = [_stadium(points_m[i], points_m[j], radius_m) for i, j in edges]
    return shapes + [_disc(p, JOINT_BALL_SCALE * radius_m) for p in points_m]


def frame_outline_loops(design) -> list[np.ndarray]:
    """The T frame's plan view in z = 0 (module docstring), loops (m, 2) in metres."""
    frame = design.frame
    points, edges = frame_network(frame)
    mount = socket(frame, design.style, design.tail)
    shapes = _network_discs(points, edges, frame.section_diameter_m / 2)
    shapes += [_strip(mount.start, mount.end, mount.radius_m), _disc(np.zeros(2), mount.ball_radius_m)]
    return _loops(shapes, f"frame of {frame.n_ribs} ribs")


def ring_outline_loops(design) -> list[np.ndarray]:
    """A catalogue shape's rim ring in plan view (its outer loop and the hole
    inside it), metres."""
    opening = np.asarray(_shape_cup(design).opening, float)
    index = np.arange(len(opening))
    edges = np.column_stack([index, np.roll(index, -1)])
    return _loops(_network_discs(opening, edges, design.section_diameter_m / 2), "rim ring")


def di_outlines(design) -> dict[str, list[np.ndarray]]:
    """A T-frame design's drawing, by layer: ``frame``, its plan view
    (:func:`frame_outline_loops`), and ``film``, the film's opening in z = 0
    (where it meets the frame), metres."""
    return {"frame": frame_outline_loops(design),
            "film": [np.asarray(frame_cup(design.frame, design.film).opening, float)]}


def shape_outlines(design) -> dict[str, list[np.ndarray]]:
    """A catalogue shape's drawing, by layer: ``frame``, its rim ring in plan
    view (:func:`ring_outline_loops`), and ``film``, the opening, metres."""
    return {"frame": ring_outline_loops(design), "film": [np.asarray(_shape_cup(design).opening, float)]}
