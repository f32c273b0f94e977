"""The exploratory catalogue of film shapes (spec, drag_inducers section 4)."""

import math

import numpy as np
import pytest
from manifold3d import CrossSection

from drag_inducers.catalogue import (
    CAPSULE_RADIUS_RATIO,
    SHAPES,
    get_shape,
    reference_length_m,
    shape_cup,
)
from drag_inducers.cups import film_solid, mould_solid
from geomtools import profiles
from geomtools.errors import InvalidDesign
from geomtools.meshcheck import check_mesh, to_trimesh

P = 0.12  # the published opening perimeter, m
T = 0.001  # film thickness, m
N = 64  # facets round a full circle

#: manifold3d cross-sections round coordinates by a few nanometres; over
#: walls 1 mm thick that moves a volume by a few parts in 1e6, so "exact"
#: volumes of a construction are checked to this relative tolerance, and
#: bounding boxes to ROUNDING_M.
GRID_REL = 1e-5
ROUNDING_M = 1e-8

#: Shapes built as polyhedral cups (convex hull of the opening and top points).
POLYHEDRAL = ["cone", "cylinder-cup", "tetrahedron", "triangular-prism", "pyramid", "angled-cube", "hat",
              "book", "cube", "elongated-cylinder", "long-triangle"]

SPEC_ORDER = [
    "hemisphere", "cone", "cylinder-cup", "tetrahedron", "triangular-prism", "pyramid", "angled-cube", "hat",
    "book", "cube", "semi-cylinder-2.0-4.0", "semi-cylinder-2.4-3.6", "semi-cylinder-2.7-3.3",
    "semi-cylinder-2.9-3.1", "semi-cylinder-3.0-3.0", "semi-cylinder", "deep-semi-cylinder",
    "open-semi-cylinder", "elongated-cylinder", "long-triangle", "capsule", "rhombus", "plate",
]

#: Frontal areas of the semi-cylinders, which the spec does not bracket: h * l, cm^2.
SEMI_CYLINDER_AREAS_CM2 = {
    "semi-cylinder-2.0-4.0": 8.00, "semi-cylinder-2.4-3.6": 8.64, "semi-cylinder-2.7-3.3": 8.91,
    "semi-cylinder-2.9-3.1": 8.99, "semi-cylinder-3.0-3.0": 9.00, "semi-cylinder": 9.00,
    "deep-semi-cylinder": 9.00, "open-semi-cylinder": 9.00,
}


@pytest.fixture(scope="module")
def cups():
    """Every shape's default cup at 12 cm, built once."""
    return {name: shape_cup(name, P, T, N) for name in SHAPES}


def test_every_spec_shape_listed_in_spec_order():
    assert list(SHAPES) == SPEC_ORDER


@pytest.mark.parametrize("name", SPEC_ORDER)
def test_opening_perimeter_and_centre(name):
    shape = get_shape(name)
    opening = shape.opening(P, segments=N)
    assert profiles.is_counter_clockwise(opening)
    np.testing.assert_allclose(profiles.centroid(opening), 0.0, atol=1e-12)
    ratio = profiles.perimeter(opening) / P
    if shape.curved_outline:
        # area-matched facetting: a regular n-gon of a circle's area is
        # sqrt((n/pi) tan(pi/n)) times longer; a stadium's arcs add less.
        assert 1.0 <= ratio <= math.sqrt(N / math.pi * math.tan(math.pi / N)) + 1e-12
        assert ratio - 1 < 1e-3
    else:
        assert ratio == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("name", SPEC_ORDER)
def test_frontal_area_matches_publication(name):
    shape = get_shape(name)
    if shape.published_area_cm2 is None:
        area_cm2 = profiles.area(shape.opening(P, segments=N)) * 1e4
        assert area_cm2 == pytest.approx(SEMI_CYLINDER_AREAS_CM2[name], abs=1e-9)
        return
    area_cm2 = profiles.area(shape.opening(shape.published_perimeter_m, segments=N)) * 1e4
    published = shape.published_area_cm2
    assert abs(area_cm2 - published) <= 0.005 * published
    assert abs(area_cm2 - published) <= 0.005 + 1e-9  # to the printed hundredths


def test_curved_outlines_enclose_the_smooth_area():
    circle = get_shape("hemisphere").opening(P, segments=N)
    assert profiles.area(circle) == pytest.approx(P ** 2 / (4 * math.pi), rel=1e-12)
    r = CAPSULE_RADIUS_RATIO * P
    stadium = get_shape("capsule").opening(P, segments=N)
    assert profiles.area(stadium) == pytest.approx(r * P - math.pi * r ** 2, rel=1e-12)


def test_capsule_radius_gives_the_published_area():
    assert CAPSULE_RADIUS_RATIO == pytest.approx(0.10640, abs=5e-6)
    r = CAPSULE_RADIUS_RATIO * P
    straight = P / 2 - math.pi * r
    assert straight > 0
    assert (2 * r * straight + math.pi * r ** 2) * 1e4 == pytest.approx(10.2, rel=1e-12)


@pytest.mark.parametrize("name", SPEC_ORDER)
def test_cup_opening_is_the_shape_opening(cups, name):
    np.testing.assert_allclose(cups[name].opening, get_shape(name).opening(P, segments=N), atol=1e-15)


@pytest.mark.parametrize("name", SPEC_ORDER)
def test_film_and_mould_are_sound_solids(cups, name):
    cup = cups[name]
    solid = film_solid(cup)
    film = to_trimesh(solid)
    film_report = check_mesh(film, f"{name} film")
    check_mesh(to_trimesh(mould_solid(cup)), f"{name} mould")
    assert film_report.volume > 0
    (x0, y0, z0), (x1, y1, z1) = film.bounds
    if cup.inner is None:  # a flat film is the whole outer solid, t thick, its top at depth_m
        assert solid.volume() == pytest.approx(cup.outer.volume(), rel=1e-12)
        assert z1 - z0 == pytest.approx(T, abs=ROUNDING_M)
    else:
        assert solid.volume() < cup.outer.volume()
        assert z0 == pytest.approx(0.0, abs=ROUNDING_M)
    assert z1 == pytest.approx(cup.depth_m, abs=ROUNDING_M)
    (ox0, oy0), (ox1, oy1) = cup.opening.min(axis=0), cup.opening.max(axis=0)
    overhang = 0.0
    if name == "angled-cube":  # the oblique prism leans towards +x by depth tan(angle)
        overhang = cup.depth_m * math.tan(math.radians(30.0))
    eps = ROUNDING_M
    assert ox0 - T - eps <= x0 and x1 <= ox1 + overhang + T + eps
    assert oy0 - T - eps <= y0 and y1 <= oy1 + T + eps


@pytest.mark.parametrize("name", POLYHEDRAL)
def test_cavity_footprint_survives_a_cross_section(cups, name):
    """Regression: a cutting face a hair off a base left near-duplicate
    vertices.  The cavity's base must coincide exactly with the opening plug
    that film_solid extrudes from a cross-section, which rounds coordinates."""
    footprint = cups[name].inner_footprint
    again = np.asarray(CrossSection([np.ascontiguousarray(footprint)]).to_polygons()[0])
    assert {tuple(p) for p in again} == {tuple(p) for p in footprint}


# ----------------------------------------------------------------- analytic volumes

def _rings_volume(base_area_m2, depth_m, rings):
    """Volume of dome_cup's ring solid: frustums between homothetic rings
    scaled cos(phi), lifted H sin(phi)."""
    phi = np.linspace(0.0, np.pi / 2, rings + 1)
    s, z = np.cos(phi), depth_m * np.sin(phi)
    s[-1] = 0.0
    return float(np.sum(np.diff(z) * base_area_m2 * (s[:-1] ** 2 + s[:-1] * s[1:] + s[1:] ** 2) / 3))


def _half_disc_area(radius_m, facets):
    """Inscribed polygon of a half disc, ``facets`` triangles from the centre."""
    return facets / 2 * radius_m ** 2 * math.sin(math.pi / facets)


def test_hemisphere_shell_volume(cups):
    cup = cups["hemisphere"]
    volume = film_solid(cup).volume()
    R = P / (2 * math.pi)
    exact = (_rings_volume(profiles.area(cup.opening), R, N // 4)
             - _rings_volume(profiles.area(cup.inner_footprint), R - T, N // 4))
    assert volume == pytest.approx(exact, rel=GRID_REL)
    # the smooth shell; 16 rings per quarter cost about (pi/32)^2 / 4 = 0.24 %
    assert volume == pytest.approx(2 / 3 * math.pi * (R ** 3 - (R - T) ** 3), rel=5e-3)


def test_cylinder_cup_shell_volume(cups):
    cup = cups["cylinder-cup"]
    volume = film_solid(cup).volume()
    R = H = P / (2 * math.pi)
    exact = profiles.area(cup.opening) * H - profiles.area(cup.inner_footprint) * (H - T)
    assert volume == pytest.approx(exact, rel=GRID_REL)
    # bottom disc pi R^2 t plus the wall ring pi (R^2 - (R-t)^2) over the cavity depth H - t
    smooth = math.pi * R ** 2 * T + math.pi * (2 * R * T - T ** 2) * (H - T)
    assert volume == pytest.approx(smooth, rel=1e-3)


def test_cube_cup_volume(cups):
    s = P / 4
    assert film_solid(cups["cube"]).volume() == pytest.approx(s ** 3 - (s - 2 * T) ** 2 * (s - T), rel=GRID_REL)


def test_angled_cube_volume(cups):
    """A shear keeps volumes: the cavity is a (s - 2t/cos a) x (s - 2t) base
    (the leaning walls are t thick normal to themselves) times s - t."""
    s, a = P / 4, math.radians(30.0)
    cup = cups["angled-cube"]
    assert cup.outer.volume() == pytest.approx(s ** 3, rel=1e-12)
    cavity = (s - 2 * T / math.cos(a)) * (s - 2 * T) * (s - T)
    assert film_solid(cup).volume() == pytest.approx(s ** 3 - cavity, rel=GRID_REL)


@pytest.mark.parametrize("name, apothem, depth", [
    ("pyramid", P / 8, P / 4 / math.sqrt(2)),
    ("tetrahedron", P / 3 / (2 * math.sqrt(3)), P / 3 * math.sqrt(2 / 3)),
])
def test_pyramid_shell_volume(cups, name, apothem, depth):
    """Over a polygon with its incircle centred under the apex, every face
    plane moved in by t gives a similar pyramid scaled by
    k = 1 - t sqrt(1 + a^2/H^2) / a (a the apothem)."""
    cup = cups[name]
    area = profiles.area(cup.opening)
    k = 1 - T * math.sqrt(1 + apothem ** 2 / depth ** 2) / apothem
    assert film_solid(cup).volume() == pytest.approx(area * depth / 3 * (1 - k ** 3), rel=GRID_REL)


def test_cone_shell_volume(cups):
    R = H = P / (2 * math.pi)
    k = 1 - T * math.hypot(R, H) / (H * R)
    assert film_solid(cups["cone"]).volume() == pytest.approx(math.pi * R ** 2 * H / 3 * (1 - k ** 3), rel=1e-3)


def test_book_volume_has_open_ends(cups):
    """The ridge section is a triangle; the cavity's is a similar triangle
    (its sides moved in by t, its base on z = 0) running out of both ends."""
    s = P / 4
    H = s / 2
    k = 1 - T * math.hypot(1, H / (s / 2)) / H
    assert film_solid(cups["book"]).volume() == pytest.approx(s * s * H / 2 * (1 - k ** 2), rel=GRID_REL)


@pytest.mark.parametrize("name", ["semi-cylinder-2.0-4.0", "semi-cylinder-3.0-3.0", "open-semi-cylinder"])
def test_semi_cylinder_shell_volume(cups, name):
    cup = cups[name]
    length, height = profiles.extents(cup.opening)
    r = height / 2
    closed = name != "open-semi-cylinder"
    cavity_length = length - 2 * T if closed else length
    exact = _half_disc_area(r, N // 2) * length - _half_disc_area(r - T, N // 2) * cavity_length
    smooth = math.pi / 2 * (r ** 2 * length - (r - T) ** 2 * cavity_length)
    volume = film_solid(cup).volume()
    assert volume == pytest.approx(exact, rel=GRID_REL)
    # inscribed half discs of 32 facets fall short by about pi^2 / (6 * 32^2) = 0.16 %
    assert volume == pytest.approx(smooth, rel=2.5e-3)


def test_plate_volume():
    cup = shape_cup("plate", 0.08, T, N)
    assert profiles.area(cup.opening) == pytest.approx(4e-4, rel=1e-12)
    assert film_solid(cup).volume() == pytest.approx(4e-4 * T, rel=GRID_REL)


# ----------------------------------------------------------------- dimensions and parameters

def test_hemisphere_reference_length():
    opening = get_shape("hemisphere").opening(P, segments=N)
    assert reference_length_m(opening) == pytest.approx(0.0382, abs=1e-4)


@pytest.mark.parametrize("name", ["cube", "long-triangle", "semi-cylinder-2.4-3.6", "rhombus"])
def test_openings_scale_with_the_perimeter(name):
    shape = get_shape(name)
    np.testing.assert_allclose(shape.opening(2 * P), 2 * shape.opening(P), atol=1e-15)


def test_parameters_default_and_change_the_cup():
    cone = get_shape("cone")
    assert cone.resolve() == {"depth_ratio": 1.0}
    assert all(p.unit == "" for p in cone.parameters)
    assert shape_cup("cone", P, depth_ratio=2.0).depth_m == pytest.approx(2 * P / (2 * math.pi))
    assert get_shape("tetrahedron").resolve()["depth_ratio"] == pytest.approx(math.sqrt(2 / 3))
    assert get_shape("pyramid").resolve()["depth_ratio"] == pytest.approx(1 / math.sqrt(2))
    assert shape_cup("semi-cylinder", P, height_ratio=2.0 / 6).depth_m == pytest.approx(0.01)
    assert shape_cup("deep-semi-cylinder", P).depth_m == pytest.approx(1.5 * 0.015)
    pyramid = shape_cup("rhombus", P, form="pyramid")
    check_mesh(to_trimesh(film_solid(pyramid)), "rhombus pyramid film")


# ----------------------------------------------------------------- bad input

def _field(call, *args, **kwargs):
    with pytest.raises(InvalidDesign) as err:
        call(*args, **kwargs)
    return err.value.field, str(err.value)


def test_unknown_shape_lists_the_valid_names():
    field, message = _field(get_shape, "banana")
    assert field == "shape"
    assert "banana" in message and "hemisphere" in message and "plate" in message
    assert _field(shape_cup, "banana", P)[0] == "shape"


def test_unknown_parameter():
    field, message = _field(shape_cup, "cone", P, height_ratio=0.5)
    assert field == "height_ratio" and "depth_ratio" in message
    assert _field(shape_cup, "cube", P, depth_ratio=1.0)[0] == "depth_ratio"


@pytest.mark.parametrize("perimeter", [-0.12, 0.0, math.nan, "12cm"])
def test_bad_perimeter(perimeter):
    assert _field(shape_cup, "hemisphere", perimeter)[0] == "perimeter_m"
    assert _field(get_shape("cube").opening, perimeter)[0] == "perimeter_m"


@pytest.mark.parametrize("name, params, quoted", [
    ("cone", {"depth_ratio": 10.0}, "10"),
    ("cone", {"depth_ratio": "deep"}, "deep"),
    ("deep-semi-cylinder", {"depth_scale": 0.5}, "0.5"),
    ("angled-cube", {"shear_angle_deg": 75.0}, "75"),
    ("hat", {"top_scale": 1.0}, "1"),
    ("capsule", {"radius_ratio": 0.2}, "0.2"),
    ("rhombus", {"form": "ellipse"}, "ellipse"),
])
def test_parameter_out_of_range(name, params, quoted):
    field, message = _field(shape_cup, name, P, **params)
    assert field == next(iter(params))
    assert quoted in message


@pytest.mark.parametrize("name, thickness", [
    ("cube", 0.02),           # wider than half the 30 mm opening
    ("semi-cylinder-2.0-4.0", 0.01),
    ("pyramid", 0.011),       # deeper than half the 21 mm depth
    ("tetrahedron", 0.011),   # passes width (34.6 mm) and depth (32.7 mm), but leaves no cavity
    ("hemisphere", 0.0),
    ("plate", -0.001),
])
def test_thickness_too_large_or_not_positive(name, thickness):
    assert _field(shape_cup, name, P, thickness)[0] == "thickness_m"


def test_bad_segments():
    assert _field(shape_cup, "hemisphere", P, T, 30)[0] == "segments"
    assert _field(shape_cup, "hemisphere", P, T, 8)[0] == "segments"
