"""Non-circular gear pairs from design to files (gears.pair, gears.meshing, gears.pictures).

The expensive objects (the published pair built and written, an elliptical
pair, a constant-ratio pair) are built once per module; every test below
reads them.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
import trimesh
from manifold3d import CrossSection
from matplotlib.path import Path as PolygonPath
from PIL import Image
from scipy.optimize import brentq

from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.records import RecordFileError
from gears.body import BodySpec, Bore, BoreKind
from gears.mesh_check import MESH_CHECK_SCHEMA, MeshCheck
from gears.meshing import MeshVerdict, check_mesh
from gears.pair import FRAME_CONVENTION, GearPairDesign, build_pair, write_pair
from gears.pictures import ANIMATION_FRAMES
from gears.tables import read_ratio_table

MM = 1e-3
CM = 1e-2
TWO_PI = 2 * math.pi

# The published pair: Gr = 1.96 - 0.306 theta, A = 3 cm, 20 pitches, 14.5 deg,
# 6 mm thick, hex:5.5mm nut bore (0.1 mm clearance, 2 mm hub wall, 2 mm boss).
G0, SLOPE, A_PUB, TEETH_PUB = 1.96, 0.306, 3 * CM, 20
ALPHA_PUB = math.radians(14.5)
THICKNESS, HUB_LENGTH, CHAMFER = 6 * MM, 2 * MM, 0.3 * MM
BACKLASH = 0.1 * MM  # the design default j
HEX_INRADIUS = 5.5 * MM / 2 + 0.1 * MM
HUB_RADIUS = HEX_INRADIUS / math.cos(math.pi / 6) + 2 * MM


def nut_body(size_m=5.5 * MM):
    return BodySpec(THICKNESS, Bore(BoreKind.HEX, size_m))


def published_design(**overrides):
    fields = dict(centre_distance_m=A_PUB, teeth=TEETH_PUB, pressure_angle_rad=ALPHA_PUB,
                  body=nut_body(), g0=G0, slope_per_rad=SLOPE)
    fields.update(overrides)
    return GearPairDesign(**fields)


@pytest.fixture(scope="module")
def published_files(published, tmp_path_factory):
    """The published pair written once, pictures included: (folder, record)."""
    out = tmp_path_factory.mktemp("published_pair")
    return out, write_pair(published, out)


@pytest.fixture(scope="module")
def ellipse():
    return build_pair(GearPairDesign(centre_distance_m=5 * CM, teeth=21,
                                     pressure_angle_rad=math.radians(20), body=nut_body(),
                                     eccentricity=0.3))


@pytest.fixture(scope="module")
def circles():
    """Constant ratio 1 at A = 6 cm: two 30 mm pitch circles, 20 teeth, 20 deg."""
    return build_pair(GearPairDesign(centre_distance_m=6 * CM, teeth=20,
                                     pressure_angle_rad=math.radians(20), body=nut_body(),
                                     g0=1.0, slope_per_rad=0.0))


def polygon_area(points):
    x, y = np.asarray(points, float).T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def step(built):
    return float(built.pitch.theta[1] - built.pitch.theta[0])


# --------------------------------------------------------------------------- the published pair


def test_published_pair_meshes_over_most_of_its_turn(published):
    record = published.check_record()
    assert record["verdict"] == "meshes" and record["meshes"] is True
    assert record["reasons"] == []
    assert not record["closed"]
    # Teeth can exist from theta = 0 until the driven curve turns concave.
    # Its analytic onset (r^2 + 2 r'^2 - r r'' = 0 in the driven polar
    # angle, as in test_gears_pitch) is at 5.0804 rad = 291.1 deg.
    def convexity(t):
        gr = G0 - SLOPE * t
        r = A_PUB / (1 + gr)
        dr = A_PUB * SLOPE / (1 + gr) ** 2
        ddr = 2 * A_PUB * SLOPE**2 / (1 + gr) ** 3
        r_psi, r_psipsi = dr / gr, (ddr * gr + dr * SLOPE) / gr**3
        return r * r + 2 * r_psi**2 - r * r_psipsi
    onset = brentq(convexity, 4.0, 6.2)
    assert onset == pytest.approx(5.0804, abs=1e-4)
    lo, hi = record["pitch_working_range_rad"]
    assert lo == 0.0
    # The range ends on the last convex sample: within one sample step of the onset.
    assert hi <= onset <= hi + step(published)
    # The mesh drives from the start to shortly before the concave stretch.
    start, end = record["working_range_rad"]
    assert start == pytest.approx(0.0, abs=1e-9)
    assert 4.8 <= end <= 5.08
    assert lo <= start < end <= hi


def test_published_tooth_limits(published):
    limits = {(item["gear"], item["reason"].split(" (")[0]): item["theta_rad"]
              for item in published.check_record()["tooth_limits"]}
    assert len(limits) == 2
    # Driving gear: r1 = A Gr / (1 + Gr) falls to the hub radius plus the
    # dedendum 1.25 m at Gr = r / (A - r), theta = (G0 - Gr) / R (~5.39 rad).
    r_min = HUB_RADIUS + 1.25 * published.cutter.module_m
    too_small = (G0 - r_min / (A_PUB - r_min)) / SLOPE
    lo, hi = limits[("driving", "pitch radius too small for a root above the hub")]
    assert too_small == pytest.approx(5.39, abs=0.01)
    assert too_small <= lo <= too_small + step(published)  # first sample past it
    assert hi == pytest.approx(TWO_PI, abs=1e-12)
    # Driven gear: concave from the onset of 5.08 rad to the end.
    lo, hi = limits[("driven", "concave pitch curve")]
    assert lo == pytest.approx(5.0804, abs=step(published))
    assert hi == pytest.approx(TWO_PI, abs=1e-12)


def test_published_module_teeth_and_backlash(published):
    record = published.check_record()
    length = published.driving.curve.length_m
    # Arc length of the pitch curve agrees with the samples' own chords
    # (chords fall short by O(h^2)).
    chords = float(np.sum(np.hypot(*np.diff(published.pitch.driving_curve(), axis=0).T)))
    assert length == pytest.approx(chords, rel=1e-5)
    assert record["pitch_curve_length_m"] == length
    assert record["module_m"] == pytest.approx(length / (math.pi * TEETH_PUB), rel=1e-12)
    assert record["circular_pitch_m"] == pytest.approx(length / TEETH_PUB, rel=1e-12)
    assert record["module_m"] == pytest.approx(1.4455 * MM, abs=1e-7)
    # Whole teeth only inside the pitch working range: 17 on each gear.
    assert record["teeth"]["driving"]["teeth"] == 17
    assert record["teeth"]["driven"]["teeth"] == 17
    mesh = record["mesh"]
    assert mesh["max_interference_m2"] <= mesh["interference_tolerance_m2"]
    # The tightest mesh is the design backlash j = 0.1 mm; the play searches
    # stop at 1e-4 of the module (0.14 um) and the flanks are facetted, so
    # allow 2 um.
    assert mesh["backlash_min_m"] == pytest.approx(BACKLASH, abs=2e-6)
    assert mesh["teeth_in_contact_min"] >= 1


def test_published_tooth_thickness_is_half_pitch_less_half_backlash(published):
    p = published.cutter.pitch_m
    expected = p / 2 - BACKLASH / 2
    assert published.cutter.tooth_thickness_m == pytest.approx(expected, rel=1e-12)
    for name, profile, reports in (("driving", published.driving, published.driving_teeth),
                                   ("driven", published.driven, published.driven_teeth)):
        # The checker's own measure, every tooth: placements of the cutter
        # facet the flanks, measured scatter is 0.04 um; allow 0.5 um.
        for r in reports:
            assert r.thickness_m == pytest.approx(expected, abs=0.5e-6), (name, r.index)
        # Independently: where the pitch curve runs inside the outline,
        # crossings located by bisection on the arc length.
        outline = PolygonPath(published.driving_outline.to_polygons()[0] if name == "driving"
                              else published.driven_outline.to_polygons()[0])
        curve = profile.curve
        for centre in profile.tooth_centres_m[::4]:
            s = np.linspace(centre - p / 2, centre + p / 2, 400)
            inside = outline.contains_points(curve.frame(s)[0])
            change = np.flatnonzero(inside[1:] != inside[:-1])
            assert change.size == 2, (name, centre)  # one tooth: in once, out once
            a, b, was = s[change], s[change + 1], inside[change]
            for _ in range(40):
                mid = (a + b) / 2
                same = outline.contains_points(curve.frame(mid)[0]) == was
                a, b = np.where(same, mid, a), np.where(same, b, mid)
            thickness = float(np.diff((a + b) / 2)[0])
            # Arc along the curve versus the checker's tangent projection: 1 um.
            assert thickness == pytest.approx(expected, abs=1e-6), (name, centre)


def test_published_undercut_flags_follow_the_rack_criterion(published):
    """Undercut where ha m > rho sin^2(alpha), rho the smallest radius of curvature
    over the tooth's pitch; checked with the pitch curves' own curvature."""
    ha_m = published.cutter.addendum_m
    sin2 = math.sin(ALPHA_PUB) ** 2
    # For 14.5 deg the criterion needs rho >= ha m / sin^2 = 23.06 mm, far
    # above most of these pitch radii (7 to 21 mm).
    assert ha_m / sin2 == pytest.approx(23.06 * MM, abs=0.01 * MM)
    p = published.cutter.pitch_m
    flags = {}
    for name, profile, reports in (("driving", published.driving, published.driving_teeth),
                                   ("driven", published.driven, published.driven_teeth)):
        curve = profile.curve
        mine = []
        for r in reports:
            window = np.clip(np.linspace(r.centre_s_m - p / 2, r.centre_s_m + p / 2, 201),
                             0.0, curve.length_m)
            kappa = float(np.max(curve.curvature(window)))
            rho = 1 / kappa if kappa > 0 else math.inf
            mine.append(ha_m > rho * sin2)
        assert [r.undercut for r in reports] == mine, name
        flags[name] = mine
    # Every driving tooth is undercut; so is every driven tooth but the last,
    # which sits just before the driven curve's inflection (5.08 rad), where
    # its curvature tends to zero (rho about 27 mm there).
    assert all(flags["driving"]) and len(flags["driving"]) == 17
    assert flags["driven"] == [True] * 16 + [False]
    record = published.check_record()
    assert record["teeth"]["driving"]["undercut_teeth"] == list(range(17))
    assert record["teeth"]["driven"]["undercut_teeth"] == list(range(16))
    assert record["teeth"]["driving"]["pointed_teeth"] == []
    assert any("undercut" in w for w in record["warnings"])


def test_published_check_record_layout(published):
    record = published.check_record()
    assert record["frame_convention"] == FRAME_CONVENTION
    assert record["verdict"] == record["mesh"]["verdict"] == published.mesh.verdict
    wr = record["working_range_rad"]
    assert isinstance(wr, list) and len(wr) == 2
    assert wr == list(published.mesh.working_range_rad) == record["mesh"]["working_range_rad"]
    assert record["design"]["kind"] == "linear"
    assert record["design"]["bore"] == "hex:5.5mm"
    assert record["design"]["g0"] == G0 and record["design"]["slope_per_rad"] == SLOPE
    json.dumps(record, allow_nan=False)  # plain, finite JSON values throughout


def test_posed_outlines_touch_without_overlapping(published):
    """At driving angles across the working range the posed outlines do not
    overlap, and turning the driven gear by its measured play closes the gap
    on either flank."""
    mesh = published.mesh
    tol = mesh.area_tol_m2
    a = published.pitch.centre_distance_m
    inside = mesh.in_range()
    assert len(inside) > 200
    for sample in inside[::30]:
        theta = sample.theta_rad
        drive, driven = published.pose(theta)
        assert (CrossSection([drive]) ^ CrossSection([driven])).area() <= tol, theta
        # The driven outline posed at theta, then turned counter-clockwise by
        # delta about its centre (towards the driving flanks).
        phi = float(published.phi_of(theta))
        fixed = CrossSection([drive])

        def overlap(delta):
            moved = published.driven_outline.rotate(math.degrees(delta - phi)).translate((a, 0.0))
            return (fixed ^ moved).area()

        play, coast = sample.drive_play_rad, sample.coast_play_rad
        assert play is not None and coast is not None
        assert play * published.r2_of(theta) <= mesh.play_limit_m
        # 2 % either side of the bisected contact angle (resolved to 1e-4 m).
        assert overlap(0.98 * play) <= tol and overlap(1.02 * play) > 10 * tol, theta
        assert overlap(-0.98 * coast) <= tol and overlap(-1.02 * coast) > 10 * tol, theta


# --------------------------------------------------------------------------- other pairs


def test_elliptical_pair_meshes_all_round(ellipse):
    record = ellipse.check_record()
    assert record["closed"] is True
    assert record["verdict"] == "meshes"
    assert record["teeth"]["driving"]["teeth"] == 21
    assert record["teeth"]["driven"]["teeth"] == 21
    assert record["tooth_limits"] == []
    assert record["pitch_working_range_rad"] == [0.0, pytest.approx(TWO_PI, abs=1e-12)]
    assert record["working_range_rad"] == [pytest.approx(0.0, abs=1e-12),
                                           pytest.approx(TWO_PI, abs=1e-12)]
    np.testing.assert_allclose(ellipse.pitch.r1 + ellipse.pitch.r2, 5 * CM, rtol=1e-12)
    mesh = record["mesh"]
    assert mesh["max_interference_m2"] <= mesh["interference_tolerance_m2"]
    # The contact normal turns with the pitch curve's tangent: not the rack's 20 deg throughout.
    assert mesh["pressure_angle_min_rad"] < math.radians(20) < mesh["pressure_angle_max_rad"]
    # Seen from its focus an ellipse's tangent leans off the normal to the
    # radius by up to asin(e) = 17.46 deg, so the contacts swing about
    # 20 -/+ 17.46 deg; contacts off the pitch point and the fitted normals
    # add a few tenths of a degree (measured 2.33 and 37.68 deg): 1 deg.
    lean = math.degrees(math.asin(0.3))
    assert math.degrees(mesh["pressure_angle_min_rad"]) == pytest.approx(20 - lean, abs=1.0)
    assert math.degrees(mesh["pressure_angle_max_rad"]) == pytest.approx(20 + lean, abs=1.0)
    assert mesh["backlash_min_m"] == pytest.approx(BACKLASH, abs=2e-6)
    # Two identical ellipses with the same number of teeth: congruent gears.
    # Facets of the cut flanks differ between the two; 1e-4 covers them.
    assert ellipse.driven_outline.area() == pytest.approx(ellipse.driving_outline.area(), rel=1e-4)


def test_constant_ratio_is_a_textbook_involute_pair(circles):
    record = circles.check_record()
    assert record["closed"] is True and record["verdict"] == "meshes"
    assert record["working_range_rad"] == [pytest.approx(0.0, abs=1e-12),
                                           pytest.approx(TWO_PI, abs=1e-12)]
    # Pitch radius 30 mm, 20 teeth: m = 2 r / z = 3 mm (arc length integrated
    # on the splines: 1e-9).
    assert record["module_m"] == pytest.approx(3 * MM, rel=1e-9)
    assert record["teeth"]["driving"]["teeth"] == record["teeth"]["driven"]["teeth"] == 20
    mesh = record["mesh"]
    # An involute pair's contact normal is the rack's: 20 deg, up to the
    # fitted normal's scatter (0.5 deg).
    assert math.degrees(mesh["pressure_angle_min_rad"]) == pytest.approx(20.0, abs=0.5)
    assert math.degrees(mesh["pressure_angle_max_rad"]) == pytest.approx(20.0, abs=0.5)
    for key in ("backlash_min_m", "backlash_max_m"):
        assert mesh[key] == pytest.approx(BACKLASH, abs=2e-6), key
    # 20 teeth at 20 deg are above 2 ha / sin^2(alpha) = 17.1: no undercut.
    assert record["teeth"]["driving"]["undercut_teeth"] == []
    assert record["teeth"]["driven"]["undercut_teeth"] == []
    # Tip circle r + m = 33 mm, root circle r - 1.25 m = 26.25 mm, the hub
    # far inside; vertices lie on both to well under a micrometre.
    radius = np.hypot(*circles.driving_outline.to_polygons()[0].T)
    assert radius.max() == pytest.approx(33 * MM, abs=1e-6)
    assert radius.min() == pytest.approx(26.25 * MM, abs=1e-6)


def test_pair_moved_closer_interferes_and_is_not_written(published, tmp_path):
    theta = np.array([s.theta_rad for s in published.mesh.samples])[::10]
    cutter = published.cutter

    def check(centre_distance_m):
        return check_mesh(published.driving_outline, published.driven_outline, theta,
                          published.phi_of(theta), published.r2_of(theta), centre_distance_m,
                          cutter.module_m, published.mesh.expected_range_rad,
                          backlash_m=cutter.backlash_m, pressure_angle_rad=cutter.pressure_angle_rad,
                          addendum_m=cutter.addendum_m)

    assert check(A_PUB).verdict == "meshes"  # the same samples at the design distance
    closer = check(A_PUB - 0.4 * MM)
    assert closer.verdict == "does not mesh" and not closer.meshes
    assert any("interfere" in reason for reason in closer.reasons)
    assert max(s.interference_m2 for s in closer.samples) > 1e3 * closer.area_tol_m2

    jammed = dataclasses.replace(published, mesh=closer)
    record = write_pair(jammed, tmp_path, pictures=False)
    assert not (tmp_path / "driving.stl").exists()
    assert not (tmp_path / "driven.stl").exists()
    on_disk = json.loads((tmp_path / "mesh_check.json").read_text())
    assert on_disk["meshes"] is False and on_disk["verdict"] == "does not mesh"
    assert on_disk["parts"] == {} and record["parts"] == {}
    assert (tmp_path / "driving_profile.csv").exists() and (tmp_path / "pitch_curves.csv").exists()


# --------------------------------------------------------------------------- refused designs


@pytest.mark.parametrize("overrides, field", [
    (dict(slope_per_rad=0.33), "slope_per_rad"),           # Gr = 0 at 5.94 rad, inside the turn
    (dict(g0=3.0, slope_per_rad=0.1), "slope_per_rad"),    # driven turn 16.9 rad > 360 deg
    (dict(teeth=3), "teeth"),
    (dict(teeth=20.0), "teeth"),
    (dict(centre_distance_m=0.0), "centre_distance_m"),
    (dict(centre_distance_m=-3 * CM), "centre_distance_m"),
    (dict(eccentricity=0.3), "ratio"),                     # ellipse and g0 both given
    (dict(g0=None, slope_per_rad=None), "ratio"),          # no ratio at all
    (dict(slope_per_rad=None), "slope_per_rad"),           # g0 alone
    (dict(body=BodySpec(THICKNESS, None)), "bore"),
], ids=["zero-in-turn", "over-360", "3-teeth", "float-teeth", "A-0", "A-negative",
        "ellipse-and-g0", "no-ratio", "g0-alone", "no-bore"])
def test_bad_designs_are_refused_on_their_field(overrides, field):
    with pytest.raises(InvalidDesign) as info:
        published_design(**overrides)
    assert info.value.field == field


def test_ratio_reaching_zero_quotes_the_angle():
    with pytest.raises(InvalidDesign, match=r"zero at theta = g0 / R = 5\.939"):
        published_design(slope_per_rad=0.33)


@pytest.mark.parametrize("design, message", [
    # Hub 7.29 mm plus a huge bore: no pitch radius leaves room for a root.
    (lambda: published_design(body=nut_body(25 * MM)), "no driving angle can carry teeth"),
    # 10 pitches of 9.1 mm, but a 14 mm bore leaves 16 mm of curve room.
    (lambda: published_design(teeth=10, body=nut_body(14 * MM)), "no whole tooth of pitch"),
    # A closed pair must carry teeth all round; a 22 mm bore eats the ellipse's narrow end.
    (lambda: GearPairDesign(centre_distance_m=5 * CM, teeth=21, pressure_angle_rad=math.radians(20),
                            body=nut_body(22 * MM), eccentricity=0.3),
     "cannot carry teeth all round"),
], ids=["huge-bore", "no-whole-tooth", "closed-pair"])
def test_pairs_without_room_for_teeth_are_infeasible(design, message):
    with pytest.raises(InfeasibleDesign, match=message):
        build_pair(design())


# --------------------------------------------------------------------------- written files


def test_pitch_curves_csv(published_files, published):
    out, record = published_files
    lines = (out / "pitch_curves.csv").read_text().splitlines()
    assert lines[0] == "theta_rad,r1_m,r2_m,phi_rad"
    table = np.loadtxt(out / "pitch_curves.csv", delimiter=",", skiprows=1)
    assert table.shape == (published.pitch.theta.size, 4)
    theta, r1, r2, phi = table.T
    np.testing.assert_allclose(r1 + r2, A_PUB, rtol=1e-12)
    np.testing.assert_allclose(r1, A_PUB * (G0 - SLOPE * theta) / (1 + G0 - SLOPE * theta), rtol=1e-12)
    np.testing.assert_allclose(phi, G0 * theta - SLOPE * theta**2 / 2, rtol=1e-12, atol=1e-15)
    assert record["files"]["pitch_curves"] == "pitch_curves.csv"


@pytest.mark.parametrize("name", ["driving", "driven"])
def test_profile_csv_is_the_closed_outline_in_millimetres(published_files, published, name):
    out, _ = published_files
    path = out / f"{name}_profile.csv"
    assert path.read_text().splitlines()[0] == "x_mm,y_mm"
    points = np.loadtxt(path, delimiter=",", skiprows=1)
    radius = np.hypot(*points.T)
    # Millimetres: the tips stand near r1(0) + ha m = 19.86 + 1.45 = 21.31 mm
    # (driving) and the hub circle (a 96-gon of radius 5.29 mm) is the
    # innermost stretch.
    r_tip = (A_PUB * G0 / (1 + G0) + 1.4455 * MM) / MM
    assert r_tip == pytest.approx(21.31, abs=0.01)
    assert 19.0 < radius.max() <= r_tip + 1e-3
    assert HUB_RADIUS / MM * math.cos(math.pi / 96) - 1e-6 <= radius.min() <= HUB_RADIUS / MM + 1e-6
    # A closed counter-clockwise outline: its area after mm -> m is the
    # built outline's (9 significant digits written: 1e-6).
    area = polygon_area(points * MM)
    assert area > 0.0
    outline = getattr(published, f"{name}_outline")
    assert area == pytest.approx(outline.area(), rel=1e-6)


@pytest.mark.parametrize("name", ["driving", "driven"])
def test_stl_parts_are_watertight_millimetre_bodies(published_files, published, name):
    out, record = published_files
    mesh = trimesh.load_mesh(out / f"{name}.stl")
    assert mesh.is_watertight and mesh.is_volume
    assert mesh.body_count == 1
    # Slab 6 mm plus hub boss 2 mm on z; tens of millimetres across.
    assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-4)
    assert mesh.extents[2] == pytest.approx((THICKNESS + HUB_LENGTH) / MM, abs=1e-4)
    assert 20.0 < mesh.extents[0] < 60.0 and 20.0 < mesh.extents[1] < 60.0
    # Outline times thickness, less the hex bore, plus the boss ring: the
    # chamfer stairs only remove material (about perimeter x c^2, under 3 %).
    hex_area = 2 * math.sqrt(3) * HEX_INRADIUS**2
    outline = getattr(published, f"{name}_outline").area()
    nominal = ((outline - hex_area) * THICKNESS
               + (math.pi * HUB_RADIUS**2 - hex_area) * HUB_LENGTH) / MM**3
    assert 0.97 * nominal < mesh.volume < nominal
    # mm^3 in the file, m^3 in the record (float32 coordinates).
    part = record["parts"][name]
    assert part["watertight"] is True and part["file"] == f"{name}.stl"
    assert mesh.volume == pytest.approx(part["volume_m3"] / MM**3, rel=1e-4)


def test_pictures_are_images(published_files):
    out, record = published_files
    for name in ("pair.png", "ratio.png", "torque.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        with Image.open(out / name) as image:
            assert image.width > 300 and image.height > 200, name
    assert (out / "animation.gif").read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    with Image.open(out / "animation.gif") as gif:
        assert gif.n_frames == ANIMATION_FRAMES > 10
    assert record["files"]["animation"] == "animation.gif"


def test_mesh_check_json_is_strict(published_files):
    out, record = published_files

    def refuse(constant):
        raise AssertionError(f"non-finite {constant} in mesh_check.json")

    on_disk = json.loads((out / "mesh_check.json").read_text(), parse_constant=refuse)
    assert on_disk["verdict"] == "meshes" and on_disk["meshes"] is True
    assert on_disk["working_range_rad"] == record["working_range_rad"]
    assert len(on_disk["working_range_rad"]) == 2
    assert on_disk["frame_convention"] == FRAME_CONVENTION
    assert sorted(on_disk["parts"]) == ["driven", "driving"]
    expected = {"pitch_curves.csv", "driving_profile.csv", "driven_profile.csv", "driving.stl",
                "driven.stl", "pair.png", "ratio.png", "torque.png", "animation.gif",
                "mesh_check.json"}
    assert {p.name for p in out.iterdir()} == expected
    # The record on disk lists every file written, itself included.
    assert set(on_disk["files"].values()) == expected


# --------------------------------------------------------------------------- ratio tables


def test_read_ratio_table_good_file(tmp_path):
    path = tmp_path / "ratio.csv"
    path.write_text("# a comment\ntheta_rad, ratio\n0, 1.5\n\n0.5,1.25\n1.0,1e0\n")
    theta, ratio = read_ratio_table(path)
    np.testing.assert_array_equal(theta, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(ratio, [1.5, 1.25, 1.0])


def test_read_ratio_table_bad_header(tmp_path):
    path = tmp_path / "ratio.csv"
    path.write_text("# made by hand\ntheta,ratio\n0,1\n1,1\n")
    with pytest.raises(InvalidDesign, match="header must be theta_rad,ratio") as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert f"{path}:2:" in str(info.value)  # the header's own line


@pytest.mark.parametrize("row", ["0.5,abc", "0.5,1,2", "0.5", "nan,1"])
def test_read_ratio_table_bad_row_quotes_file_and_line(tmp_path, row):
    path = tmp_path / "ratio.csv"
    path.write_text(f"theta_rad,ratio\n0,1\n\n{row}\n1,1\n")
    with pytest.raises(InvalidDesign) as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert f"{path}:4:" in str(info.value)
    assert repr(row) in str(info.value)


def test_read_ratio_table_missing_file(tmp_path):
    path = tmp_path / "missing.csv"
    with pytest.raises(InvalidDesign, match="cannot read ratio table") as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert str(path) in str(info.value)


# --------------------------------------------------------------------------- the mesh-check record


def test_mesh_check_record_round_trip(published, published_files):
    out, record = published_files
    on_disk = json.loads((out / "mesh_check.json").read_text())
    assert next(iter(on_disk)) == "schema" and on_disk["schema"] == MESH_CHECK_SCHEMA.tag
    assert record == on_disk  # write_pair returns the record as written
    expected = MeshCheck(
        verdict=MeshVerdict.MESHES, meshes=True,
        working_range_rad=tuple(published.mesh.working_range_rad),
        pitch_working_range_rad=tuple(published.pitch_working_range_rad),
        driving_teeth=len(published.driving_teeth), driven_teeth=len(published.driven_teeth),
        module_m=published.cutter.module_m, closed=False, reasons=(), warnings=tuple(record["warnings"]),
        files=record["files"])
    assert MeshCheck.from_record(out / "mesh_check.json") == expected


def _edited(published_files, tmp_path, edit):
    """The published record, changed in place by ``edit``, written under ``tmp_path``."""
    out, _ = published_files
    record = json.loads((out / "mesh_check.json").read_text())
    edit(record)
    path = tmp_path / "mesh_check.json"
    path.write_text(json.dumps(record))
    return path


@pytest.mark.parametrize("edit, words", [
    (lambda r: r.pop("verdict"), "has no 'verdict'"),
    (lambda r: r.update(meshes="yes"), "'meshes' must be true or false"),
    (lambda r: r.update(meshes=False), "'meshes' is false but the verdict is 'meshes'"),
    (lambda r: r.update(verdict="maybe"), "'verdict' must be one of meshes, does not mesh"),
    (lambda r: r.update(schema="aerotail-gear-mesh-check/0"), "is a record of schema"),
    (lambda r: r.pop("schema"), "has no 'schema'"),
    (lambda r: r.update(working_range_rad=None), "is null, but the pair is said to mesh"),
    (lambda r: r.update(working_range_rad=[1.0]), "'working_range_rad' must be a list"),
    (lambda r: r["teeth"]["driven"].pop("teeth"), "has no 'teeth.driven.teeth'"),
    (lambda r: r["teeth"]["driving"].update(teeth=2.5), "'teeth.driving.teeth' must be a whole"),
    (lambda r: r["files"].update(pair_picture="../pair.png"), "must name a file inside the folder"),
    (lambda r: r.update(module_m=math.nan), "holds NaN"),
])
def test_mesh_check_record_refusals(published_files, tmp_path, edit, words):
    path = _edited(published_files, tmp_path, edit)
    with pytest.raises(RecordFileError) as info:
        MeshCheck.from_record(path)
    assert words in str(info.value)
    assert str(path) in str(info.value)
