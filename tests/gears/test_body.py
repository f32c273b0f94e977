"""Gear bodies (gears.body): bores parsed, body specs refused, a spur gear's body."""

import math

import numpy as np
import pytest

from gears.body import BODY_SIMPLIFY_M, BodySpec, Bore, BoreKind, gear_body
from gears.pair import build_pair
from gears.rack import RackCutter
from gears.spur import spur_gear
from geomtools.errors import InvalidDesign
from geomtools.meshcheck import to_trimesh
from gear_cases import cut

MM = 1e-3
DEG = math.pi / 180.0
TWO_PI = 2.0 * math.pi


def parse_mm(text):
    assert text.endswith("mm")
    return float(text[:-2]) * MM


def test_bore_parse():
    bore = Bore.parse("hex:5.5mm", parse_mm)
    assert bore.kind is BoreKind.HEX
    assert bore.size_m == pytest.approx(5.5 * MM, rel=1e-15)
    assert bore.clearance_m == pytest.approx(0.1 * MM, rel=1e-15)
    assert bore.describe() == "hex:5.5mm"
    # Across flats 5.5 mm + 2 x 0.1 mm: corners at 2.85 mm / cos 30 deg.
    assert bore.circumradius_m == pytest.approx(2.85 * MM / math.cos(math.pi / 6), rel=1e-12)
    # manifold3d keeps vertices to a few nanometres (measured 3.5 nm, 1.3e-6
    # of the hexagon's area).
    assert bore.section().area() == pytest.approx(2 * math.sqrt(3) * (2.85 * MM) ** 2, rel=1e-5)
    round_bore = Bore.parse(" Round : 3mm", parse_mm, clearance_m=0.0)
    assert round_bore.kind is BoreKind.ROUND
    assert round_bore.circumradius_m == pytest.approx(1.5 * MM, rel=1e-12)
    # 96-gon inscribed in the circle.
    assert round_bore.section().area() == pytest.approx(
        48 * math.sin(TWO_PI / 96) * (1.5 * MM) ** 2, rel=1e-5)


@pytest.mark.parametrize("text", ["square:5mm", "hex:", "hex", "hex:  ", ":5mm", "hex:-1mm", "round:0mm"])
def test_bad_bore_strings(text):
    with pytest.raises(InvalidDesign) as info:
        Bore.parse(text, parse_mm)
    assert info.value.field == "bore"


def test_body_spec_refusals():
    bore = Bore(BoreKind.HEX, 5.5 * MM)
    with pytest.raises(InvalidDesign) as info:
        BodySpec(3 * MM, bore, chamfer_m=1 * MM)
    assert info.value.field == "chamfer_m"
    assert "chamfer 1 mm must be under a third of the thickness 3 mm" in str(info.value)
    with pytest.raises(InvalidDesign) as info:
        BodySpec(3 * MM, bore, chamfer_m=1.2 * MM)
    assert info.value.field == "chamfer_m"
    assert BodySpec(3 * MM, bore, chamfer_m=0.99 * MM).chamfer_m == 0.99 * MM
    for kwargs, field in (({"thickness_m": 0.0}, "thickness_m"), ({"bore": "hex:5mm"}, "bore"),
                          ({"hub_length_m": -1.0}, "hub_length_m"), ({"chamfer_steps": 0}, "chamfer_steps"),
                          ({"hub_wall_m": math.nan}, "hub_wall_m")):
        with pytest.raises(InvalidDesign) as info:
            BodySpec(**({"thickness_m": 5 * MM, "bore": bore} | kwargs))
        assert info.value.field == field
    with pytest.raises(InvalidDesign) as info:
        Bore(BoreKind.HEX, 5 * MM, clearance_m=-0.1 * MM)
    assert info.value.field == "bore_clearance_m"
    # A hub reaching past the 17.5 mm root circle: 16 mm + 0.1 + 2 mm wall.
    with pytest.raises(InvalidDesign) as info:
        spur_gear(20, RackCutter(2 * MM, 20 * DEG), body=BodySpec(5 * MM, Bore(BoreKind.ROUND, 32 * MM)))
    assert info.value.field == "bore"
    with pytest.raises(InvalidDesign) as info:
        cut(20, 2 * MM, 20.0).body()
    assert info.value.field == "body"


def test_spur_gear_body():
    spec = BodySpec(5 * MM, Bore(BoreKind.HEX, 5.5 * MM))
    gear = spur_gear(20, RackCutter(2 * MM, 20 * DEG), body=spec)
    solid = gear.body()
    mesh_ = to_trimesh(solid)
    assert mesh_.is_watertight
    assert mesh_.is_winding_consistent
    assert mesh_.is_volume
    assert mesh_.body_count == 1
    t, c, n, hub_len = spec.thickness_m, spec.chamfer_m, spec.chamfer_steps, spec.hub_length_m
    (x0, y0, z0), (x1, y1, z1) = mesh_.bounds
    assert (z0, z1) == pytest.approx((0.0, t + hub_len), abs=1e-12)
    assert max(-x0, x1, -y0, y1) == pytest.approx(22 * MM, abs=1e-6)

    # The hub disk lies inside the roots: the outline's area is the teeth's,
    # and the teeth measure as without a body.
    outline = gear.outline_points()
    area = gear.outline.area()
    assert area == pytest.approx(gear.profile.section.area(), rel=1e-12)
    bare = cut(20, 2 * MM, 20.0)
    for with_hub, without in zip(gear.tooth_reports, bare.tooth_reports):
        assert with_hub.thickness_m == pytest.approx(without.thickness_m, rel=1e-12)
        assert with_hub.tip_land_m == pytest.approx(without.tip_land_m, rel=1e-12)
    perimeter = float(np.sum(np.hypot(*np.diff(np.vstack([outline, outline[:1]]), axis=0).T)))
    hub = math.pi * spec.hub_radius_m**2 * (math.sin(TWO_PI / 96) / (TWO_PI / 96))  # 96-gon
    hexagon = 1.5 * math.sqrt(3) * spec.bore.circumradius_m**2
    # Volume: slab + boss above the top face - bore through both.  The chamfer
    # stair has bands c / n high at both faces, inset by c (n - i) / n.  An
    # inset d removes at most P d of the outline (P: perimeter), and exactly
    # P d - pi d^2 for a smooth simple curve; the 1 um simplification removes
    # at most P 1 um more.
    insets = [c * (n - i) / n for i in range(n)]
    boss_minus_bore = hub * hub_len - hexagon * (t + hub_len)
    upper = area * t + boss_minus_bore
    lower = (area - perimeter * BODY_SIMPLIFY_M) * t - 2 * (c / n) * sum(perimeter * d for d in insets) \
        + boss_minus_bore
    steiner = area * t - 2 * (c / n) * sum(perimeter * d - math.pi * d * d for d in insets) \
        + boss_minus_bore
    volume = mesh_.volume
    assert lower <= volume <= upper
    # The chamfer takes 29.6 mm^3 of 6124 mm^3; the Steiner estimate is
    # 0.1 mm^3 (1.7e-5) off, mostly the simplification.
    assert upper - volume == pytest.approx(upper - steiner, rel=0.02)
    assert volume == pytest.approx(steiner, rel=1e-4)

    # Slices: mid-slab is the outline less the hexagon, the boss is the hub
    # 96-gon less the hexagon, the bottom band is the outline inset by c.
    assert solid.slice(t / 4).area() == pytest.approx(area - hexagon, abs=perimeter * BODY_SIMPLIFY_M)
    assert solid.slice(t + hub_len / 2).area() == pytest.approx(hub - hexagon, rel=1e-5)
    bottom = solid.slice(c / (2 * n)).area()
    assert area - perimeter * c - hexagon - perimeter * BODY_SIMPLIFY_M <= bottom <= area - hexagon
    assert bottom == pytest.approx(area - perimeter * c + math.pi * c * c - hexagon, rel=1e-3)

    # A plain body without bore: no hole, no boss.
    plain = gear_body(gear.profile.section, BodySpec(5 * MM, None))
    plain_mesh = to_trimesh(plain)
    assert plain_mesh.is_watertight and plain_mesh.body_count == 1
    assert plain_mesh.bounds[1][2] == pytest.approx(t, abs=1e-12)
    assert plain_mesh.volume - volume == pytest.approx(-boss_minus_bore, rel=1e-4)


def test_bodies_built_beside_the_checks_are_the_bodies(short_pair):
    """``build_pair(..., bodies=True, workers=2)``: the same pair, and bodies
    (built in a thread) of the same volume, faces and bounds as built after."""
    ahead = build_pair(short_pair.design, bodies=True, workers=2)
    assert ahead.mesh.samples == short_pair.mesh.samples
    assert ahead.check_record() == short_pair.check_record()
    for early, late in zip(ahead.bodies(), short_pair.bodies()):
        assert early.num_tri() == late.num_tri()
        assert early.volume() == pytest.approx(late.volume(), rel=1e-12)
        assert np.allclose(to_trimesh(early).bounds, to_trimesh(late).bounds, rtol=0, atol=1e-12)
