"""The exploratory catalogue of film shapes, each at a given opening perimeter.

Spec, drag_inducers section 4: every shape of the published catalogue is made
at an opening perimeter ``P`` (12 cm in the publication), so the frame that
holds its rim always has the same length.  Each entry builds a
:class:`~drag_inducers.cups.Cup` in the DI's own frame: the opening in the
plane z = 0, centred on its area centroid at the origin, the cup bulging
towards +z (the flow direction).  The film, its mould and its CFD body are
then cut from the cup by :func:`~drag_inducers.cups.film_solid` and
:func:`~drag_inducers.cups.mould_solid`.

Conventions shared by every shape
---------------------------------
- Lengths are metres; a shape's own dimensions scale with ``P``, so the
  catalogue at any perimeter is the published one enlarged.  Parameters that
  the publication leaves open are dimensionless ratios (unit ``""``) or
  carry their unit in their name (``shear_angle_deg``).
- The film is ``t`` thick (1 mm by default) measured normal to its surface.
  Polyhedral cups (cone, cylinder cup, tetrahedron, triangular prism,
  pyramid, angled cube, hat, book, cube, elongated cylinder, long triangle,
  rhombus pyramid) are the convex hull of the
  opening and their top points; the cavity is the set of points at least
  ``t`` inside every face except the opening (each face's plane moved inward
  by ``t``), cut at z = 0.  Over a polygon without a centred incircle (the
  long triangle) that cavity is not a scaled copy of the cup, and the wall is
  still ``t`` everywhere.  Domes use :func:`~drag_inducers.films.dome_cup`
  (``t`` at the rim and at the crest), arches
  :func:`~drag_inducers.films.semi_cylinder_cup`.
- ``segments`` counts facets round a full circle: a curved outline has
  ``segments`` facets per full turn, an arch ``segments / 2`` over its half
  turn, a dome ``segments / 4`` rings from rim to crest.  It must be a
  multiple of 4, so a facet vertex lies on every axis and at every crest.
- Facetting rule for curved outlines (circle, stadium): the vertices are put
  on the smooth curve and the polygon is then scaled about its centre so
  that its enclosed area equals the smooth shape's.  The frontal area, which
  C_d is referred to, is therefore exact; the perimeter exceeds ``P`` by a
  factor of at most ``sqrt((n / pi) tan(pi / n))`` for ``n`` facets per turn
  (a regular n-gon of the circle's area), 1 + 4.0e-4 at n = 64.  Straight
  outlines have exactly the perimeter ``P``.
- The published frontal area is that of the opening (the frame's polygon),
  also for the angled cube, whose body overhangs it.

Shapes and their interpretation (``s`` the side, ``R`` the radius of the
opening, ``H`` the depth of the outer surface; areas at P = 12 cm)
-------------------------------------------------------------------------
``hemisphere`` (11.46 cm^2)
    Circle of circumference P (R = 19.1 mm); a dome of depth R, i.e. a
    hemispherical shell of outer radius R and inner radius R - t.
``cone`` (11.46)
    Circle; right circular cone with its apex on the axis at
    H = depth_ratio * R (default 1).
``cylinder-cup`` (11.46)
    Circle; vertical wall and a flat bottom at H = depth_ratio * R (default 1).
``tetrahedron`` (6.93)
    Equilateral triangle of side P/3; three faces meeting at an apex above
    the centroid at H = depth_ratio * s, default sqrt(2/3) (a regular
    tetrahedron: all four faces equilateral).
``triangular-prism`` (6.93)
    The same triangle; vertical walls and a flat bottom at
    H = depth_ratio * s (default 1).
``pyramid`` (9.00)
    Square of side P/4; apex above the centre at H = depth_ratio * s, default
    1/sqrt(2) (every edge of length s: equilateral faces).
``angled-cube`` (9.00)
    Square; a cube sheared in the x-z plane by ``shear_angle_deg`` (default
    30): an oblique square prism of depth s whose bottom is the opening moved
    by (s tan(angle), 0, s).  The two walls facing x lean by the angle, the
    two facing y are parallelograms in vertical planes; the volume is that of
    the cube.  The body overhangs the opening's box by s tan(angle) on +x.
``hat`` (9.00)
    Square; frustum of a square pyramid, its flat bottom a centred square of
    side top_scale * s (default 0.5) at H = depth_ratio * s (default 0.5).
``book`` (9.00)
    Square; two rectangular planes rising from the two edges parallel to x to
    a ridge along x above the centre line at H = depth_ratio * s (default
    0.5), like a book laid open face down.  Both triangular ends are open:
    the cavity runs out through them.
``cube`` (9.00)
    Square; vertical walls, flat bottom at H = s.
``semi-cylinder-2.0-4.0``, ``-2.4-3.6``, ``-2.7-3.3``, ``-2.9-3.1``, ``-3.0-3.0``
    Rectangle of height h (the arch diameter, along y) and length l (the
    axis, along x), h + l = P/2, with h/l the published centimetres at
    P = 12 cm (height_ratio = h / (P/2) = h_cm / 6); a half cylinder of
    depth h/2 with both ends closed.  No frontal area is published for these;
    it is h * l (8.00, 8.64, 8.91, 8.99 and 9.00 cm^2).
``semi-cylinder``
    The same with a free height_ratio (default 0.5, the 3 x 3 cm one).
``deep-semi-cylinder``
    The 3 x 3 cm rectangle (h = l = P/4); a half-elliptic arch of depth
    depth_scale * h/2 (default 1.5), ends closed.
``open-semi-cylinder``
    As the 3 x 3 cm semi-cylinder with both ends open.
``elongated-cylinder`` (9.00)
    Square; a U-shaped section along x: the semicircular arch of diameter s
    stands on straight vertical walls of height wall_height_ratio * s
    (default 0.5), so H = s/2 + the wall height (s by default: a
    semi-cylinder elongated in depth); ends closed by flat walls.  Built as
    a polyhedral cup (the section is convex), so every facet of the arch is
    t thick.
``long-triangle`` (4.90)
    Isosceles triangle of base P/6 and legs 5P/12 (2, 5 and 5 cm), pointing
    along +x; area (P/12) sqrt((5P/12)^2 - (P/12)^2) = 4.899 cm^2.  Three
    faces meeting at an apex above the centroid at H = depth_ratio * base
    (default 1).
``capsule`` (10.2)
    Stadium: half discs of radius r on a straight part s along x, with
    2 s + 2 pi r = P.  Its area is A = 2 r s + pi r^2 = r P - pi r^2, so the
    published A = 10.2 cm^2 at P = 12 cm fixes rho = r/P as the root of
    pi rho^2 - rho + A/P^2 = 0 with s >= 0 (the other root exceeds 1/(2 pi),
    a negative straight part): rho = (1 - sqrt(1 - 4 pi A/P^2)) / (2 pi)
    = 0.106397, r = 12.77 mm, s = 19.89 mm.  ``radius_ratio`` is rho.  Dome
    over it of depth depth_ratio * r (default 1), so the section across the
    narrow way is close to a half disc.
``rhombus`` (7.79)
    Rhombus of side P/4 with angles of 60 and 120 degrees, the long diagonal
    (s sqrt 3) along x; area s^2 sqrt(3)/2.  ``form`` "dome" (default: the
    arched, closed profile spec section 4 finds best) or "pyramid" (apex
    above the centre); depth depth_ratio * the inradius s sqrt(3)/4
    (default 1: 12.99 mm).
``plate`` (4.00 at P = 8 cm)
    Square of side P/4 (2 x 2 cm at the published 8 cm), a flat plate t
    thick made by :func:`~drag_inducers.films.flat_cup` (mid-plane in
    z = 0): the CFD validation case.  Its published area is quoted at 8 cm.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from drag_inducers.convex_cups import apex, convex_cup, dome, lifted, semi_cylinder, u_section
from drag_inducers.cups import Cup
from drag_inducers.films import flat_cup
from drag_inducers.limits import MAX_SHAPE_SEGMENTS, MIN_SHAPE_SEGMENTS
from drag_inducers.shape_outlines import (
    circle,
    long_triangle,
    rhombus,
    rhombus_inradius,
    semi_rectangle,
    square,
    stadium,
    triangle,
)
from geomtools import profiles
from geomtools.errors import InvalidDesign
from geomtools.validate import require_positive

__all__ = [
    "CAPSULE_RADIUS_RATIO",
    "PUBLISHED_PERIMETER_M",
    "CatalogueShape",
    "SHAPES",
    "ShapeParameter",
    "check_segments",
    "get_shape",
    "reference_length_m",
    "shape_cup",
]

#: Opening perimeter at which the catalogue's frontal areas are published, m.
PUBLISHED_PERIMETER_M = 0.12

#: Published capsule area at 12 cm, and the radius ratio r/P it implies (see
#: the module docstring).
_CAPSULE_AREA_CM2 = 10.2
_CAPSULE_AREA_SHARE = _CAPSULE_AREA_CM2 * 1e-4 / PUBLISHED_PERIMETER_M ** 2
CAPSULE_RADIUS_RATIO = (1.0 - math.sqrt(1.0 - 4.0 * math.pi * _CAPSULE_AREA_SHARE)) / (2.0 * math.pi)


# --------------------------------------------------------------------------- records

@dataclass(frozen=True)
class ShapeParameter:
    """One dimension the publication leaves open.

    Attributes
    ----------
    name : str
        Keyword of :meth:`CatalogueShape.cup` and of the command line.
    default : float or str
    unit : str
        ``""`` for a relative (dimensionless) parameter.
    doc : str
        What the parameter is relative to.
    minimum, maximum : float or None
        Inclusive bounds of a numeric parameter.
    choices : tuple of str
        The allowed values of a discrete parameter (then ``default`` is one).
    """

    name: str
    default: float | str
    unit: str
    doc: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] = ()

    def validate(self, value) -> float | str:
        """``value`` converted and checked, else :class:`InvalidDesign` naming the parameter."""
        if self.choices:
            text = str(value)
            if text not in self.choices:
                raise InvalidDesign(self.name, f"{self.name} must be one of {', '.join(self.choices)}; "
                                    f"got {value!r}")
            return text
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InvalidDesign(self.name, f"{self.name} must be a number, got {value!r}") from None
        if isinstance(value, bool) or not math.isfinite(number):
            raise InvalidDesign(self.name, f"{self.name} must be a finite number, got {value!r}")
        low = -math.inf if self.minimum is None else self.minimum
        high = math.inf if self.maximum is None else self.maximum
        if not low <= number <= high:
            unit = f" {self.unit}" if self.unit else ""
            raise InvalidDesign(self.name, f"{self.name} = {number:g}{unit} is outside "
                                f"[{low:g}, {high:g}] ({self.doc})")
        return number


#: ``outline(perimeter_m, segments, params) -> (m, 2)`` and
#: ``build(opening, perimeter_m, thickness_m, segments, params) -> Cup``.
OutlineFn = Callable[[float, int, Mapping], np.ndarray]
BuildFn = Callable[[np.ndarray, float, float, int, Mapping], Cup]


@dataclass(frozen=True)
class CatalogueShape:
    """A named film shape of the catalogue.

    Attributes
    ----------
    name : str
        Command-line name ("hemisphere", "semi-cylinder-2.0-4.0").
    description : str
    published_area_cm2 : float or None
        The spec's frontal area at ``published_perimeter_m``; None where none
        is published.
    parameters : tuple of ShapeParameter
    published_perimeter_m : float
        Perimeter of the published area (0.12 m; 0.08 m for the plate).
    curved_outline : bool
        The outline is facetted from a curve and area-matched (module docstring).
    """

    name: str
    description: str
    published_area_cm2: float | None
    parameters: tuple[ShapeParameter, ...]
    published_perimeter_m: float = PUBLISHED_PERIMETER_M
    curved_outline: bool = False
    _outline: OutlineFn | None = field(default=None, repr=False, compare=False)
    _build: BuildFn | None = field(default=None, repr=False, compare=False)

    def resolve(self, **params) -> dict:
        """Every parameter's value: the given ones checked, the rest (and those
        given as None) defaulted.  This is what a design record should store."""
        known = {p.name: p for p in self.parameters}
        for key in params:
            if key not in known:
                valid = ", ".join(known) if known else "none"
                raise InvalidDesign(key, f"shape {self.name!r} has no parameter {key!r}; its parameters: {valid}")
        return {name: (p.default if params.get(name) is None else p.validate(params[name]))
                for name, p in known.items()}

    def opening(self, perimeter_m: float, segments: int = 64, **params) -> np.ndarray:
        """The opening outline in the plane z = 0.

        Returns
        -------
        (m, 2) float, metres
            Counter-clockwise, centroid at the origin, perimeter ``perimeter_m``
            (curved outlines: area-matched, see the module docstring).
        """
        perimeter_m = require_positive("perimeter_m", perimeter_m, "opening perimeter", "m")
        segments = check_segments(segments)
        return self._outline(perimeter_m, segments, self.resolve(**params))

    def cup(self, perimeter_m: float, thickness_m: float = 0.001, segments: int = 64, **params) -> Cup:
        """The cup of this shape at opening perimeter ``perimeter_m``, film ``thickness_m`` thick."""
        perimeter_m = require_positive("perimeter_m", perimeter_m, "opening perimeter", "m")
        segments = check_segments(segments)
        values = self.resolve(**params)
        t = require_positive("thickness_m", thickness_m, "film thickness", "m")
        opening = self._outline(perimeter_m, segments, values)
        width = profiles.min_width(opening)
        if 2 * t >= width:
            raise InvalidDesign("thickness_m", f"film thickness {t * 1e3:.4g} mm is too thick for the "
                                f"{self.name} opening, {width * 1e3:.4g} mm across at its narrowest "
                                f"(perimeter {perimeter_m * 1e3:.4g} mm)")
        return self._build(opening, perimeter_m, t, segments, values)


def check_segments(segments) -> int:
    """``segments`` as an int if it is a multiple of 4 in the shape range, else ``InvalidDesign``."""
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)):
        raise InvalidDesign("segments", f"segments must be an integer, got {segments!r}")
    if not MIN_SHAPE_SEGMENTS <= segments <= MAX_SHAPE_SEGMENTS or segments % 4:
        raise InvalidDesign("segments", f"segments must be a multiple of 4 from {MIN_SHAPE_SEGMENTS} to "
                            f"{MAX_SHAPE_SEGMENTS}, got {segments}")
    return int(segments)



def reference_length_m(opening) -> float:
    """The larger of the opening's x and y extents, metres (a circle's diameter)."""
    return float(np.max(profiles.extents(opening)))



# --------------------------------------------------------------------------- the catalogue
# Outlines take (perimeter_m, segments, values) and builders
# (opening, perimeter_m, thickness_m, segments, values), ``values`` being the
# resolved parameters.

def _depth_parameter(default: float, relative_to: str) -> ShapeParameter:
    return ShapeParameter("depth_ratio", default, "", f"depth / {relative_to}", 0.05, 4.0)


def _circle_outline(p, n, v):
    return circle(p, n)


def _triangle_outline(p, n, v):
    return triangle(p / 3)


def _square_outline(p, n, v):
    return square(p / 4)


def _semi_outline(height_ratio: float | None = None) -> OutlineFn:
    """Semi-cylinder rectangle of a fixed height ratio, or of the ``height_ratio`` parameter."""
    def outline(p, n, v):
        ratio = v["height_ratio"] if height_ratio is None else height_ratio
        return profiles.rectangle(*semi_rectangle(p, ratio))
    return outline


def _build_hemisphere(o, p, t, n, v):
    return dome(o, p / (2 * math.pi), t, n)


def _build_cone(o, p, t, n, v):
    return convex_cup(o, apex(v["depth_ratio"] * p / (2 * math.pi)), t)


def _build_cylinder_cup(o, p, t, n, v):
    return convex_cup(o, lifted(o, v["depth_ratio"] * p / (2 * math.pi)), t)


def _build_tetrahedron(o, p, t, n, v):
    return convex_cup(o, apex(v["depth_ratio"] * p / 3), t)


def _build_triangular_prism(o, p, t, n, v):
    return convex_cup(o, lifted(o, v["depth_ratio"] * p / 3), t)


def _build_pyramid(o, p, t, n, v):
    return convex_cup(o, apex(v["depth_ratio"] * p / 4), t)


def _build_angled_cube(o, p, t, n, v):
    side = p / 4
    shift = side * math.tan(math.radians(v["shear_angle_deg"]))
    return convex_cup(o, lifted(o, side, shift_x_m=shift), t)


def _build_hat(o, p, t, n, v):
    return convex_cup(o, lifted(o, v["depth_ratio"] * p / 4, scale=v["top_scale"]), t)


def _build_book(o, p, t, n, v):
    half, depth = p / 8, v["depth_ratio"] * p / 4
    ridge = np.array([[-half, 0.0, depth], [half, 0.0, depth]])
    return convex_cup(o, ridge, t, open_normals=((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0)))


def _build_cube(o, p, t, n, v):
    return convex_cup(o, lifted(o, p / 4), t)


def _build_semi_cylinder(o, p, t, n, v):
    return semi_cylinder(o, t, n)


def _build_deep_semi_cylinder(o, p, t, n, v):
    return semi_cylinder(o, t, n, depth_scale=v["depth_scale"])


def _build_open_semi_cylinder(o, p, t, n, v):
    return semi_cylinder(o, t, n, closed_ends=False)


def _build_elongated_cylinder(o, p, t, n, v):
    side = p / 4
    section = u_section(side / 2, v["wall_height_ratio"] * side, n // 2)
    ends = [np.column_stack([np.full(len(section), x), section]) for x in (-side / 2, side / 2)]
    return convex_cup(o, np.vstack(ends), t)


def _long_triangle_outline(p, n, v):
    return long_triangle(p)


def _build_long_triangle(o, p, t, n, v):
    return convex_cup(o, apex(v["depth_ratio"] * p / 6), t)


def _capsule_outline(p, n, v):
    return stadium(p, v["radius_ratio"], n)


def _build_capsule(o, p, t, n, v):
    return dome(o, v["depth_ratio"] * v["radius_ratio"] * p, t, n)


def _rhombus_outline(p, n, v):
    return rhombus(p / 4)


def _build_rhombus(o, p, t, n, v):
    depth = v["depth_ratio"] * rhombus_inradius(p / 4)
    if v["form"] == "dome":
        return dome(o, depth, t, n)
    return convex_cup(o, apex(depth), t)


def _build_plate(o, p, t, n, v):
    return flat_cup(o, t)


#: The published semi-cylinders, (arch diameter, axis length) in cm at 12 cm.
PUBLISHED_SEMI_CYLINDERS_CM = ((2.0, 4.0), (2.4, 3.6), (2.7, 3.3), (2.9, 3.1), (3.0, 3.0))


def _catalogue() -> dict[str, CatalogueShape]:
    def shape(name, description, area, parameters, outline, build, **extra):
        return CatalogueShape(name, description, area, tuple(parameters), _outline=outline, _build=build, **extra)

    shapes = [
        shape("hemisphere", "hollow hemispherical cup over a circle", 11.46, (),
              _circle_outline, _build_hemisphere, curved_outline=True),
        shape("cone", "circular opening, cone with its apex downstream", 11.46,
              (_depth_parameter(1.0, "opening radius"),), _circle_outline, _build_cone, curved_outline=True),
        shape("cylinder-cup", "hollow cylinder cup: circular opening, straight wall, flat bottom", 11.46,
              (_depth_parameter(1.0, "opening radius"),), _circle_outline, _build_cylinder_cup,
              curved_outline=True),
        shape("tetrahedron", "equilateral-triangle opening, three faces meeting at an apex", 6.93,
              (_depth_parameter(math.sqrt(2 / 3), "triangle side"),), _triangle_outline, _build_tetrahedron),
        shape("triangular-prism", "triangle opening, straight walls and a flat bottom", 6.93,
              (_depth_parameter(1.0, "triangle side"),), _triangle_outline, _build_triangular_prism),
        shape("pyramid", "square opening, four faces meeting at an apex", 9.00,
              (_depth_parameter(1 / math.sqrt(2), "square side"),), _square_outline, _build_pyramid),
        shape("angled-cube", "hollow cube cup sheared into an oblique prism, walls inclined", 9.00,
              (ShapeParameter("shear_angle_deg", 30.0, "deg",
                              "inclination of the walls facing x from the vertical", 0.0, 60.0),),
              _square_outline, _build_angled_cube),
        shape("hat", "square opening, frustum cup with a flat bottom smaller than the opening", 9.00,
              (ShapeParameter("top_scale", 0.5, "", "side of the flat bottom / opening side", 0.05, 0.95),
               _depth_parameter(0.5, "square side")), _square_outline, _build_hat),
        shape("book", "square opening, two planes meeting at a ridge, ends open", 9.00,
              (_depth_parameter(0.5, "square side"),), _square_outline, _build_book),
        shape("cube", "hollow cube cup: square opening, straight walls, flat bottom at depth = side", 9.00,
              (), _square_outline, _build_cube),
    ]
    for height_cm, length_cm in PUBLISHED_SEMI_CYLINDERS_CM:
        shapes.append(shape(
            f"semi-cylinder-{height_cm:.1f}-{length_cm:.1f}",
            f"closed semi-cylinder, arch diameter / axis length {height_cm:.1f} / {length_cm:.1f} cm at 12 cm",
            None, (), _semi_outline(height_cm / (height_cm + length_cm)), _build_semi_cylinder))
    shapes += [
        shape("semi-cylinder", "closed semi-cylinder of any height / length split", None,
              (ShapeParameter("height_ratio", 0.5, "", "arch diameter / (P/2); the axis length is the rest",
                              0.1, 0.9),), _semi_outline(), _build_semi_cylinder),
        shape("deep-semi-cylinder", "closed semi-cylinder over 3 x 3 cm, half-elliptic arch deeper than a "
              "semicircle", None,
              (ShapeParameter("depth_scale", 1.5, "", "arch depth / arch radius", 1.0, 4.0),),
              _semi_outline(0.5), _build_deep_semi_cylinder),
        shape("open-semi-cylinder", "semi-cylinder over 3 x 3 cm with both ends open", None, (),
              _semi_outline(0.5), _build_open_semi_cylinder),
        shape("elongated-cylinder", "square opening, U-shaped section (arch on straight walls), ends closed",
              9.00, (ShapeParameter("wall_height_ratio", 0.5, "", "height of the straight walls / square side",
                                    0.05, 3.0),), _square_outline, _build_elongated_cylinder),
        shape("long-triangle", "slim isosceles triangle (base P/6, legs 5P/12), apex above the centroid", 4.90,
              (_depth_parameter(1.0, "triangle base"),), _long_triangle_outline, _build_long_triangle),
        shape("capsule", "stadium opening with a dome over it", _CAPSULE_AREA_CM2,
              (ShapeParameter("radius_ratio", CAPSULE_RADIUS_RATIO, "", "half-disc radius / perimeter",
                              0.02, 0.15),
               _depth_parameter(1.0, "half-disc radius")),
              _capsule_outline, _build_capsule, curved_outline=True),
        shape("rhombus", "rhombus of side P/4 with 60 degree corners, dome or pyramid cup", 7.79,
              (ShapeParameter("form", "dome", "", "cup over the rhombus", choices=("dome", "pyramid")),
               _depth_parameter(1.0, "rhombus inradius")), _rhombus_outline, _build_rhombus),
        shape("plate", "flat square plate of side P/4, film-thick (the CFD validation case)", 4.00, (),
              _square_outline, _build_plate, published_perimeter_m=0.08),
    ]
    return {s.name: s for s in shapes}


#: Every shape of spec section 4, in the order the spec lists them.
SHAPES: dict[str, CatalogueShape] = _catalogue()


def get_shape(name: str) -> CatalogueShape:
    """The catalogue entry called ``name``; :class:`InvalidDesign` ("shape") lists the valid names."""
    try:
        return SHAPES[name]
    except (KeyError, TypeError):
        raise InvalidDesign("shape", f"unknown shape {name!r}; choose one of: {', '.join(SHAPES)}") from None


def shape_cup(name: str, perimeter_m: float, thickness_m: float = 0.001, segments: int = 64, **params) -> Cup:
    """The cup of catalogue shape ``name`` at opening perimeter ``perimeter_m``.

    Parameters
    ----------
    name : str
        A key of :data:`SHAPES`.
    perimeter_m : float
        Opening perimeter, metres (0.12 for the published catalogue).
    thickness_m : float
        Film thickness, metres.
    segments : int
        Facets round a full circle (module docstring).
    **params
        The shape's parameters (:attr:`CatalogueShape.parameters`); the rest
        take their defaults.

    Raises
    ------
    InvalidDesign
        Naming the field at fault: ``shape``, ``perimeter_m``, ``thickness_m``,
        ``segments`` or the parameter.
    """
    return get_shape(name).cup(perimeter_m, thickness_m, segments, **params)
