"""Part sets and design records of T-frame DIs and catalogue shapes, and the
validation of the designs a build takes (spec, drag_inducers sections 3 to 5)."""

import functools
import math

import numpy as np
import pytest

from di_geometry import (
    EXACT_REL,
    FRAME_LENGTH_M,
    MM,
    RIG,
    ROD_SEGMENTS,
    SNAP_M,
    T,
    assert_mitred_offset,
    dome_film_volume,
    rig_film,
    rig_frame,
    same_outline,
    semi_cylinder_volume,
    spec_area,
    sweep_frame,
)
from drag_inducers.build import DIDesign, ShapeDesign, build_di_set, build_shape_set
from drag_inducers.catalogue import SHAPES, shape_cup
from drag_inducers.films import FilmDesign
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.parts import TailDesign, frame_solid
from geomtools import profiles
from geomtools.errors import InvalidDesign
from geomtools.meshcheck import check_mesh, to_trimesh


L_TAIL = 0.05  # tail radius, m (spec section 5)


TOUGH_2000_KG_PER_M3 = 1110.0


RIG_CASES = [(key, style) for key in RIG for style in (1, 2)]


@functools.lru_cache(maxsize=None)
def rig_set(key: str, style: int):
    return build_di_set(DIDesign(rig_frame(key), rig_film(key), style))


# --------------------------------------------------------------------------- the rig part sets


def placed_extent(frame: FrameDesign, style: int) -> tuple[float, float]:
    """Radial extent of the polygon on the tail: style 2 turns rib 0 by pi to
    point at the axis, style 1 a further pi/n; the centre sits at L."""
    turn = math.pi if style == 2 else math.pi + math.pi / frame.n_ribs
    x = L_TAIL + np.cos(turn) * frame.polygon()[:, 0] - np.sin(turn) * frame.polygon()[:, 1]
    return float(x.min()), float(x.max())


@pytest.mark.parametrize("key, style", RIG_CASES)
def test_rig_part_set_passes_checks_and_records_the_design(key, style):
    di_set = rig_set(key, style)
    frame = rig_frame(key)
    n, a, b = frame.n_ribs, frame.rib_m, frame.rim_m
    record = di_set.record
    assert sorted(di_set.parts) == ["di", "film", "frame", "mould", "rotor", "tail"]
    reports = {name: check_mesh(mesh, f"{name}.stl", single_body=True, file_scale=MM)
               for name, mesh in di_set.parts.items()}
    assert reports["di"].bodies == 1

    assert record["frontal_area_m2"] == pytest.approx(spec_area(n, a, b), rel=1e-12)
    assert record["reference_area_m2"] == record["frontal_area_m2"]
    assert record["frame_length_m"] == pytest.approx(FRAME_LENGTH_M, rel=1e-15)
    assert record["frame_volume_m3"] == pytest.approx(reports["frame"].volume, rel=1e-12)
    assert record["frame_mass_kg"] == pytest.approx(record["frame_volume_m3"] * TOUGH_2000_KG_PER_M3, rel=1e-12)
    assert record["film_volume_m3"] == pytest.approx(reports["film"].volume, rel=1e-12)
    # the CFD body unites frame and film: more than the film, less than both
    frame_plain = to_trimesh(frame_solid(frame, ConnectionStyle(style), TailDesign(), bore=False,
                                         segments=ROD_SEGMENTS))
    assert reports["film"].volume < record["di_volume_m3"] < reports["film"].volume + frame_plain.volume

    inner, outer = record["radial_extent_m"]
    assert (inner, outer) == pytest.approx(placed_extent(frame, style), abs=1e-12)
    if style == 2:
        assert inner == pytest.approx(L_TAIL - a, abs=1e-12)  # the inner edge is rim 0
    if n == 2:
        half = a if style == 2 else b / 2  # style 2 puts 2a radial, style 1 b
        assert (inner, outer) == pytest.approx((L_TAIL - half, L_TAIL + half), abs=1e-12)

    radius = np.asarray(record["width_profile"]["radius_m"])
    width = np.asarray(record["width_profile"]["width_m"])
    assert radius.shape == width.shape and len(radius) >= 2
    assert np.all(np.diff(radius) > 0) and np.all(width >= 0)
    assert (radius[0], radius[-1]) == pytest.approx((inner, outer), abs=1e-12)
    # Piecewise linear between knots, so the trapezoid rule is exact; and
    # Simpson's rule is exact for l w(l), quadratic on each piece: the
    # polygon's centroid (the DI centre) sits at L.
    h = np.diff(radius)
    area = float(np.sum(h * (width[:-1] + width[1:]) / 2))
    assert area == pytest.approx(record["frontal_area_m2"], rel=1e-9)
    mid_r, mid_w = (radius[:-1] + radius[1:]) / 2, (width[:-1] + width[1:]) / 2
    moment = float(np.sum(h / 6 * (radius[:-1] * width[:-1] + 4 * mid_r * mid_w + radius[1:] * width[1:])))
    assert moment / area == pytest.approx(L_TAIL, rel=1e-9)

    assert record["stl_unit"] == "mm"
    assert record["flow_direction"] == [0.0, 0.0, 1.0]
    assert record["reference_length_m"] == pytest.approx(max(profiles.extents(frame.polygon())), rel=1e-12)
    for name, info in record["files"].items():
        assert info["unit"] == "mm" and info["watertight"] and info["winding_consistent"]
        assert info["volume_m3"] == pytest.approx(reports[name].volume, rel=1e-12)
    depth = {"short": b / 2, "long": a}.get(RIG[key][3]) if RIG[key][2] == "semi-cylinder" \
        else math.sqrt(record["frontal_area_m2"] / math.pi)
    assert record["film_depth_m"] == pytest.approx(depth, rel=1e-12)


@pytest.mark.parametrize("key", list(RIG))
def test_style_changes_the_placement_not_the_dis_parts(key):
    one, two = rig_set(key, 1), rig_set(key, 2)
    assert one.record["frontal_area_m2"] == two.record["frontal_area_m2"]
    assert one.record["film_volume_m3"] == pytest.approx(two.record["film_volume_m3"], rel=1e-12)
    # the style-2 socket runs along a whole rib, so its frame is heavier
    assert two.record["frame_mass_kg"] > one.record["frame_mass_kg"]


# --------------------------------------------------------------------------- every rib count


SWEEP_FILMS = [(2, "flat", "short"), (2, "semi-cylinder", "short"), (2, "semi-cylinder", "long")] \
    + [(n, "dome", "short") for n in range(3, 9)]


@pytest.mark.parametrize("style", [1, 2])
@pytest.mark.parametrize("n, film, arch", SWEEP_FILMS)
def test_every_rib_count_builds_a_checked_set(n, film, arch, style):
    frame = sweep_frame(n)
    di_set = build_di_set(DIDesign(frame, FilmDesign(film, arch), style))
    for name, mesh in di_set.parts.items():
        assert check_mesh(mesh, f"{name}.stl", file_scale=MM).bodies == 1
    record = di_set.record
    assert record["frontal_area_m2"] == pytest.approx(spec_area(n, frame.rib_m, frame.rim_m), rel=1e-12)
    assert tuple(record["radial_extent_m"]) == pytest.approx(placed_extent(frame, style), abs=1e-12)
    if style == 2:  # rim 0 is the inner edge for every n (spec section 5)
        assert record["radial_extent_m"][0] == pytest.approx(L_TAIL - frame.rib_m, abs=1e-12)
    # the tail holds two unbored frames far apart (and more): heavier than two bored ones
    assert record["tail_volume_m3"] > 2 * record["frame_volume_m3"]


# --------------------------------------------------------------------------- catalogue shapes


CATALOGUE = [name for name in SHAPES if name in ("hemisphere", "plate") or "semi-cylinder" in name]


SHAPE_SEGMENTS = 64  # ShapeDesign's default


@functools.lru_cache(maxsize=None)
def shape_set(name: str):
    perimeter = 0.08 if name == "plate" else 0.12
    return build_shape_set(ShapeDesign(name, perimeter))


@pytest.mark.parametrize("name", CATALOGUE)
def test_catalogue_shape_builds_and_passes_checks(name):
    built = shape_set(name)
    assert sorted(built.parts) == ["di", "film", "frame", "mould"]
    for part, mesh in built.parts.items():
        assert check_mesh(mesh, f"{part}.stl", file_scale=MM).bodies == 1
    record = built.record
    opening = np.asarray(record["opening_m"])
    assert record["frontal_area_m2"] == pytest.approx(profiles.area(opening), rel=1e-12)
    assert record["stl_unit"] == "mm"
    assert record["flow_direction"] == [0.0, 0.0, 1.0]
    # the CFD body is the film alone
    assert record["di_volume_m3"] == record["film_volume_m3"]


@pytest.mark.parametrize("name", [n for n in CATALOGUE if "semi-cylinder" in n])
def test_catalogue_semi_cylinders_match_the_facetted_shell(name):
    built = shape_set(name)
    opening = np.asarray(built.record["opening_m"])
    length, height = profiles.extents(opening)
    assert length + height == pytest.approx(0.06, rel=1e-12)  # h + l = P/2
    if name[len("semi-cylinder-"):].replace(".", "").replace("-", "").isdigit():
        h_cm, l_cm = (float(x) for x in name[len("semi-cylinder-"):].split("-"))
        assert (height, length) == pytest.approx((h_cm / 100, l_cm / 100), rel=1e-12)
    params = SHAPES[name].resolve()
    depth_scale = params.get("depth_scale", 1.0)
    expected = semi_cylinder_volume(height / 2, length, SHAPE_SEGMENTS // 2, depth_scale=depth_scale,
                                    closed_ends=not name.startswith("open-"))
    film = built.parts["film"]
    assert film.volume == pytest.approx(expected, rel=1e-5)
    assert film.bounds[1, 2] == pytest.approx(depth_scale * height / 2, abs=SNAP_M)


def test_hemisphere_matches_the_ring_stack():
    built = shape_set("hemisphere")
    opening = np.asarray(built.record["opening_m"])
    radius = 0.12 / (2 * math.pi)
    assert built.record["frontal_area_m2"] == pytest.approx(math.pi * radius ** 2, rel=1e-12)
    assert built.record["film_depth_m"] == pytest.approx(radius, rel=1e-12)
    cup = shape_cup("hemisphere", 0.12, T, SHAPE_SEGMENTS)
    assert same_outline(cup.opening, opening)
    assert_mitred_offset(opening, cup.inner_footprint)
    expected = dome_film_volume(opening, cup.inner_footprint, radius, SHAPE_SEGMENTS // 4)
    assert built.parts["film"].volume == pytest.approx(expected, rel=EXACT_REL)
    # sanity: a hemispherical shell 1 mm thick, 2/3 pi (R^3 - (R - t)^3) when smooth
    smooth = 2 / 3 * math.pi * (radius ** 3 - (radius - T) ** 3)
    assert built.parts["film"].volume == pytest.approx(smooth, rel=0.02)


def test_plate_is_four_square_centimetres_one_millimetre_thick():
    built = shape_set("plate")
    assert built.record["frontal_area_m2"] == pytest.approx(4e-4, rel=1e-12)
    assert built.record["di_volume_m3"] == pytest.approx(4e-4 * T, abs=0.08 * SNAP_M * T)
    np.testing.assert_allclose(built.parts["di"].extents, [0.02, 0.02, T], atol=SNAP_M)


# --------------------------------------------------------------------------- bad input


FRAME_A = FrameDesign(2, 0.035, FRAME_LENGTH_M)


SEMI = FilmDesign("semi-cylinder")


BAD_INPUT = {
    "one rib": (lambda: FrameDesign(1, 0.035, FRAME_LENGTH_M), "n_ribs"),
    "rib count not an integer": (lambda: FrameDesign(2.0, 0.035, FRAME_LENGTH_M), "n_ribs"),
    "rim below the section": (lambda: FrameDesign(2, 0.001, FRAME_LENGTH_M), "rim_m"),
    "rim leaving no rib": (lambda: FrameDesign(2, 0.06, FRAME_LENGTH_M), "rim_m"),
    "rim longer than l/n": (lambda: FrameDesign(3, 0.045, FRAME_LENGTH_M), "rim_m"),
    "rim tips touching": (lambda: FrameDesign(8, 0.011, FRAME_LENGTH_M), "rim_m"),
    "negative frame length": (lambda: FrameDesign(2, 0.035, -FRAME_LENGTH_M), "frame_length_m"),
    "semi-cylinder on three ribs": (lambda: DIDesign(rig_frame("c"), SEMI), "film"),
    "unknown film": (lambda: FilmDesign("banana"), "film"),
    "unknown arch": (lambda: FilmDesign("semi-cylinder", "sideways"), "arch"),
    "film thicker than the opening": (lambda: DIDesign(FRAME_A, FilmDesign("semi-cylinder", thickness_m=0.018)),
                                      "film_thickness_m"),
    "dome thicker than the opening": (lambda: DIDesign(rig_frame("d"), FilmDesign("dome", thickness_m=0.025)),
                                      "film_thickness_m"),
    "negative film thickness": (lambda: FilmDesign("dome", thickness_m=-0.001), "film_thickness_m"),
    "dome shallower than two films": (lambda: DIDesign(rig_frame("d"), FilmDesign("dome", dome_depth_m=0.0015)),
                                      "dome_depth_m"),
    "negative tail radius": (lambda: TailDesign(tail_radius_m=-0.05), "tail_radius_m"),
    "style 2 DI inside the hub": (lambda: DIDesign(FRAME_A, SEMI, 2, TailDesign(tail_radius_m=0.027)),
                                  "tail_radius_m"),
    "style 1 DI inside the hub": (lambda: DIDesign(FRAME_A, SEMI, 1, TailDesign(tail_radius_m=0.02)),
                                  "tail_radius_m"),
    "unknown style": (lambda: DIDesign(FRAME_A, SEMI, 3), "style"),
    "style 1 socket between close tips": (lambda: DIDesign(FrameDesign(8, 0.00375, FRAME_LENGTH_M),
                                                           FilmDesign("dome"), 1), "style"),
    "unknown shape": (lambda: ShapeDesign("banana"), "shape"),
    "negative shape perimeter": (lambda: ShapeDesign("hemisphere", -0.12), "perimeter_m"),
}


@pytest.mark.parametrize("case", list(BAD_INPUT))
def test_bad_input_names_its_field(case):
    make, field = BAD_INPUT[case]
    with pytest.raises(InvalidDesign) as caught:
        make()
    assert caught.value.field == field, str(caught.value)
    assert str(caught.value)  # a message a user can act on


#: Design records also come from files (design.json, TOML), where a value
#: can have the wrong type; FrameDesign refuses those by field, and so must
#: every design dataclass.
BAD_TYPES = {
    "film thickness as text": (lambda: FilmDesign("dome", thickness_m="1mm"), "film_thickness_m"),
    "dome depth as text": (lambda: FilmDesign("dome", dome_depth_m="2cm"), "dome_depth_m"),
    "fractional segment count": (lambda: FilmDesign("semi-cylinder", segments=8.5), "segments"),
    "rib count as text": (lambda: FrameDesign("2", 0.035, FRAME_LENGTH_M), "n_ribs"),
    "rim as text": (lambda: FrameDesign(2, "3.5cm", FRAME_LENGTH_M), "rim_m"),
}


@pytest.mark.parametrize("case", list(BAD_TYPES))
def test_wrong_types_are_invalid_designs_naming_the_field(case):
    make, field = BAD_TYPES[case]
    with pytest.raises(InvalidDesign) as caught:
        make()
    assert caught.value.field == field, str(caught.value)
