"""The meshing check against a slow reference made of booleans (gears.meshing).

The reference follows the check's definition literally with manifold3d
booleans: the overlap of the whole posed outlines; the driven gear turned
step by step inside the contact window until the overlap exceeds the area
tolerance, then bisected; contacts from the overlap's pieces at that turn.
The check itself finds the same turns from where vertices of one outline
meet the other, measuring the overlap only near those points.  Both must
give the same verdict and working range, the same overlaps, and plays within
the angle resolution on every sample.
"""

import math

import numpy as np
import pytest
from manifold3d import CrossSection

from gears.body import BodySpec, Bore, BoreKind
from gears.contact import MESHING_TOL, OutlinePair
from gears.meshing import MeshingReport, MeshingSample, check_meshing
from gears.pair import GearPairDesign, build_pair
from gears.rack import RackCutter
from gears.teeth import PitchCurve, circle_curve, cut_teeth

MM = 1e-3
TWO_PI = 2.0 * math.pi


# -- the reference -------------------------------------------------------------

def turned(section, angle_rad, centre_x):
    """``section`` turned counter-clockwise by ``angle_rad`` about ``(centre_x, 0)``."""
    return section.translate((-centre_x, 0.0)).rotate(math.degrees(angle_rad)).translate((centre_x, 0.0))


def centroid(contour):
    x, y = np.asarray(contour, float).T
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    if area == 0.0:
        return 0.0, np.array([x.mean(), y.mean()])
    return abs(area), np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)


def fitted_normal(point, outlines, radius):
    """Normal of the straighter of the two outlines near ``point`` (principal axes)."""
    best = None
    for vertices in outlines:
        for scale in (1.0, 3.0):
            near = vertices[np.hypot(*(vertices - point).T) <= scale * radius]
            if len(near) >= 3:
                break
        if len(near) < 3:
            continue
        _, singular, axes = np.linalg.svd(near - near.mean(axis=0))
        spread = singular[1] / singular[0]
        if best is None or spread < best[0]:
            best = (spread, np.array([-axes[0][1], axes[0][0]]))
    return None if best is None else best[1]


def reference_sample(driving, driven, theta, phi, r, a, m, alpha, addendum, steps=8):
    """One sample of the mesh check, by booleans (module notes)."""
    tol = MESHING_TOL.area_rel * m * m
    resolution = MESHING_TOL.angle_resolution_rel * m / r
    d1 = driving.rotate(math.degrees(theta))
    d2 = turned(driven.translate((a, 0.0)), -phi, a)
    overlap = (d1 ^ d2).area()
    if overlap > tol:
        return MeshingSample(theta, overlap, None, None, None, 0, None, None, phi)
    reach = 1.25 * addendum / math.sin(alpha) + math.pi * m / 2.0 + m
    half = math.pi * m / (2.0 * r)
    far = max(float(np.max(np.hypot(*np.asarray(c).T))) for c in driven.to_polygons())
    d1w = d1 ^ CrossSection.circle(reach, 96).translate((a - r, 0.0))
    d2w = d2 ^ CrossSection.circle(reach + half * far, 96).translate((a - r, 0.0))

    def area(delta):
        return (d1w ^ turned(d2w, delta, a)).area()

    def first(sign):
        lo = 0.0
        for k in range(1, steps + 1):
            hi = sign * half * k / steps
            if area(hi) > tol:
                while abs(hi - lo) > resolution:
                    mid = (lo + hi) / 2.0
                    lo, hi = (lo, mid) if area(mid) > tol else (mid, hi)
                return hi
            lo = hi
        return None

    drive, coast = first(1.0), first(-1.0)
    contacts, angles, misses = 0, [], []
    if drive is not None:
        pieces = sorted((centroid(c) for c in (d1w ^ turned(d2w, drive, a)).to_polygons()),
                        key=lambda item: -item[0])
        points = []
        for size, point in pieces:
            if size > 0.0 and all(np.hypot(*(point - q)) > m for q in points):
                points.append(point)
        outlines = [np.concatenate([np.asarray(c) for c in s.to_polygons()])
                    for s in (d1, turned(d2, drive, a))]
        for point in points:
            contacts += 1
            normal = fitted_normal(point, outlines, MESHING_TOL.normal_fit_rel * m)
            if normal is None:
                continue
            angles.append(math.acos(min(1.0, abs(normal[1]))))
            misses.append(abs(point[0] - point[1] * normal[0] / normal[1] - (a - r)))
    return MeshingSample(theta, overlap, drive, None if coast is None else -coast,
                      None if drive is None or coast is None else (drive - coast) * r, contacts,
                      max(angles) if angles else None, max(misses) if misses else None, phi)


def compare(fast, theta, phi, r2, driving, driven, a, m, alpha, addendum, expected_range):
    """The fast report against the reference on the same samples; returns the reference."""
    samples = [reference_sample(driving, driven, t, f, r, a, m, alpha, addendum)
               for t, f, r in zip(theta, phi, r2)]
    slow = MeshingReport(samples=samples, module_m=m, expected_range_rad=expected_range,
                      area_tol_m2=fast.area_tol_m2, play_limit_m=fast.play_limit_m,
                      r2_m=tuple(float(v) for v in r2))
    assert fast.verdict == slow.verdict
    assert fast.working_range_rad == slow.working_range_rad
    tol = fast.area_tol_m2
    resolution = MESHING_TOL.angle_resolution_rel * m
    for quick, ref, r in zip(fast.samples, slow.samples, r2):
        assert (quick.interference_m2 <= tol) == (ref.interference_m2 <= tol)
        if ref.interference_m2 > tol:
            assert quick.interference_m2 == pytest.approx(ref.interference_m2, rel=1e-9)
        for field in ("drive_play_rad", "coast_play_rad"):
            mine, theirs = getattr(quick, field), getattr(ref, field)
            assert (mine is None) == (theirs is None), (quick.theta_rad, field)
            if mine is not None:
                # Both are the upper end of a bracket of the resolution
                # (as arc at the pitch point) holding the same turn.
                assert abs(mine - theirs) * r <= resolution, (quick.theta_rad, field)
        if ref.pressure_angle_rad is not None and quick.pressure_angle_rad is not None:
            # Fitted at the overlap's centroid in both; the point moves by a
            # fraction of a micrometre between the two turns.
            assert math.degrees(abs(quick.pressure_angle_rad - ref.pressure_angle_rad)) < 0.5
    return slow


# -- pairs ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def spur_pair():
    """Two 20-tooth, 2 mm, 20 deg spur gears cut by the same rack (j = 0.1 mm)."""
    cutter = RackCutter(2 * MM, math.radians(20.0), backlash_m=0.1 * MM)
    r = 20 * MM
    driving = cut_teeth(circle_curve(r), cutter, space_phase_m=cutter.pitch_m / 2)
    turn = np.linspace(0.0, TWO_PI, 721)
    curve = PitchCurve(r * np.column_stack([np.cos(math.pi + turn), np.sin(math.pi + turn)]), turn,
                       closed=True)
    driven = cut_teeth(curve, cutter, space_phase_m=0.0)
    return cutter, r, driving.section, driven.section


@pytest.fixture(scope="module")
def short_pair():
    """A short non-circular pair: Gr = 1.96 - 0.306 theta over 3/4 turn, 8 pitches, 20 deg."""
    return build_pair(GearPairDesign(0.03, 8, math.radians(20.0), BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3)),
                                     g0=1.96, slope_per_rad=0.306, turn_rad=0.75 * math.pi))


def spur_check(spur_pair, centre_distance, theta):
    cutter, r, driving, driven = spur_pair
    return check_meshing(driving, driven, theta, theta, np.full(theta.size, r), centre_distance,
                      cutter.module_m, (theta[0], theta[-1]), backlash_m=cutter.backlash_m,
                      pressure_angle_rad=cutter.pressure_angle_rad, addendum_m=cutter.addendum_m)


def test_spur_pair_agrees_with_the_reference(spur_pair):
    cutter, r, driving, driven = spur_pair
    theta = np.linspace(0.0, TWO_PI / 20, 5)
    fast = spur_check(spur_pair, 2 * r, theta)
    slow = compare(fast, theta, theta, np.full(theta.size, r), driving, driven, 2 * r,
                   cutter.module_m, cutter.pressure_angle_rad, cutter.addendum_m, (theta[0], theta[-1]))
    assert fast.meshes and slow.meshes
    # The design backlash, both ways (see test_teeth: bisection and scallops).
    for sample in fast.samples:
        assert sample.backlash_m == pytest.approx(cutter.backlash_m, abs=1e-6)


def test_short_non_circular_pair_agrees_with_the_reference(short_pair):
    built = short_pair
    cutter = built.cutter
    samples = built.mesh.samples
    # Across the sampled range: both ends (past the teeth, and where the
    # last teeth leave), and the body of the range.
    picks = sorted(set(np.linspace(0, len(samples) - 1, 9).astype(int)) | {3, len(samples) - 4})
    theta = np.array([samples[i].theta_rad for i in picks])
    phi, r2 = built.phi_of(theta), built.r2_of(theta)
    a = built.pitch.centre_distance_m
    fast = check_meshing(built.driving_outline, built.driven_outline, theta, phi, r2, a,
                      cutter.module_m, built.mesh.expected_range_rad, backlash_m=cutter.backlash_m,
                      pressure_angle_rad=cutter.pressure_angle_rad, addendum_m=cutter.addendum_m)
    # The same samples as in the whole check.
    for i, sample in zip(picks, fast.samples):
        assert sample == samples[i]
    compare(fast, theta, phi, r2, built.driving_outline, built.driven_outline, a, cutter.module_m,
            cutter.pressure_angle_rad, cutter.addendum_m, built.mesh.expected_range_rad)
    assert built.mesh.meshes


def test_pairs_too_close_interfere_as_in_the_reference(spur_pair, short_pair):
    cutter, r, driving, driven = spur_pair
    theta = np.linspace(0.0, TWO_PI / 20, 3)
    fast = spur_check(spur_pair, 2 * r - 0.3 * MM, theta)
    assert not fast.meshes and fast.reasons[0].startswith("the teeth interfere at 3 of 3")
    for sample in fast.samples:
        d1 = driving.rotate(math.degrees(sample.theta_rad))
        d2 = turned(driven.translate((2 * r - 0.3 * MM, 0.0)), -sample.theta_rad, 2 * r - 0.3 * MM)
        assert sample.interference_m2 == pytest.approx((d1 ^ d2).area(), rel=1e-9)
        assert sample.interference_m2 > 1e3 * fast.area_tol_m2
    built = short_pair
    picks = [len(built.mesh.samples) // 3, len(built.mesh.samples) // 2]
    theta = np.array([built.mesh.samples[i].theta_rad for i in picks])
    a = built.pitch.centre_distance_m - 0.2 * MM
    c = built.cutter
    fast = check_meshing(built.driving_outline, built.driven_outline, theta, built.phi_of(theta),
                      built.r2_of(theta), a, c.module_m, built.mesh.expected_range_rad,
                      backlash_m=c.backlash_m, pressure_angle_rad=c.pressure_angle_rad,
                      addendum_m=c.addendum_m)
    compare(fast, theta, built.phi_of(theta), built.r2_of(theta), built.driving_outline,
            built.driven_outline, a, c.module_m, c.pressure_angle_rad, c.addendum_m,
            built.mesh.expected_range_rad)
    assert not fast.meshes and all(s.interference_m2 > fast.area_tol_m2 for s in fast.samples)


def test_overlap_is_zero_exactly_when_the_booleans_find_none(short_pair):
    """Around first contact the outlines' overlap is the boolean's, and 0
    (not a sliver of rounding) before it."""
    built = short_pair
    pair = OutlinePair(built.driving_outline, built.driven_outline, built.pitch.centre_distance_m,
                 built.cutter.module_m)
    a = built.pitch.centre_distance_m
    for sample in built.mesh.in_range()[::20]:
        theta, phi = sample.theta_rad, sample.phi_rad
        for delta in sample.drive_play_rad * np.array([0.0, 0.5, 0.999, 1.001, 1.5]):
            d1 = built.driving_outline.rotate(math.degrees(theta))
            d2 = turned(built.driven_outline.translate((a, 0.0)), delta - phi, a)
            expected = (d1 ^ d2).area()
            got = pair.overlap(theta, phi - delta)
            if expected == 0.0:
                assert got == 0.0
            else:
                assert got == pytest.approx(expected, rel=1e-9)
        # Past the play the outlines overlap, before it they do not.
        assert pair.overlap(theta, phi - 1.5 * sample.drive_play_rad) > built.mesh.area_tol_m2


def test_overlap_near_a_contact_is_the_booleans(short_pair):
    """The overlap measured from the pieces near a touch (the shoelace sums
    between crossings) against a boolean of the whole outlines, as the driven
    gear turns on past first contact, slivers to 10^4 times the tolerance."""
    built = short_pair
    m = built.cutter.module_m
    a = built.pitch.centre_distance_m
    pair = OutlinePair(built.driving_outline, built.driven_outline, a, m)
    checked = 0
    for sample in built.mesh.in_range()[::15]:
        theta, phi, r = sample.theta_rad, sample.phi_rad, float(built.r2_of(sample.theta_rad))
        found = pair.contact(theta, phi, r, 1.25 * m / math.sin(built.cutter.pressure_angle_rad)
                             + math.pi * m / 2 + m, math.pi * m / (2 * r))
        drive, touching, pose = found[0], found[2], found[3]
        if len(touching) != 1:
            continue
        point = touching[0][1] - np.array([a, 0.0])
        for extra in (1.0, 3.0, 10.0, 30.0):
            delta = drive + extra * MESHING_TOL.angle_resolution_rel * m / r
            (near, centre), = pose.area(delta, [point])
            d1 = built.driving_outline.rotate(math.degrees(theta))
            d2 = turned(built.driven_outline.translate((a, 0.0)), delta - phi, a)
            whole = d1 ^ d2
            assert near == pytest.approx(whole.area(), rel=1e-6, abs=1e-3 * built.mesh.area_tol_m2)
            if whole.num_contour() == 1:
                _, expected = centroid(whole.to_polygons()[0])
                assert np.hypot(*(centre + np.array([a, 0.0]) - expected)) < 1e-9
        checked += 1
    assert checked >= 3


def test_an_outline_held_inside_the_other_overlaps_by_its_whole_area():
    """No edges cross, yet one outline lies inside the other: the boolean's area."""
    big = CrossSection.square((40 * MM, 40 * MM), True)
    small = CrossSection.circle(3 * MM, 64)
    pair = OutlinePair(big, small, 5 * MM, 1 * MM)
    assert pair.overlap(0.3, -0.2) == pytest.approx(small.area(), rel=1e-12)
    apart = OutlinePair(big, small, 40 * MM, 1 * MM)
    assert apart.overlap(0.0, 0.0) == 0.0


def test_record_holds_every_sample_with_its_meaning(short_pair):
    """``mesh_check.json`` keeps each sample; its drive play is the turn back
    from the nominal pose to first touch on the driving flanks."""
    built = short_pair
    mesh = built.mesh
    record = mesh.to_record()["samples"]
    assert set(record) == {"theta_rad", "phi_rad", "r2_m", "drive_play_rad", "coast_play_rad",
                           "interference_m2", "teeth_in_contact"}
    assert all(len(values) == len(mesh.samples) for values in record.values())
    theta = np.array(record["theta_rad"])
    np.testing.assert_allclose(record["phi_rad"], built.phi_of(theta), rtol=0, atol=1e-15)
    np.testing.assert_allclose(record["r2_m"], built.r2_of(theta), rtol=0, atol=1e-15)
    assert record["drive_play_rad"] == [s.drive_play_rad for s in mesh.samples]
    a = built.pitch.centre_distance_m
    m = built.cutter.module_m
    for i in range(0, len(theta), 25):
        play = record["drive_play_rad"][i]
        if play is None:
            continue
        resolution = MESHING_TOL.angle_resolution_rel * m / record["r2_m"][i]
        d1 = built.driving_outline.rotate(math.degrees(theta[i]))

        def overlap(delta):
            d2 = turned(built.driven_outline.translate((a, 0.0)), delta - record["phi_rad"][i], a)
            return (d1 ^ d2).area()

        assert overlap(play) > mesh.area_tol_m2
        assert overlap(play - resolution) <= mesh.area_tol_m2


@pytest.mark.parametrize("where", [0, 100])
def test_overlap_from_nearby_pieces_matches_the_boolean_across_a_contour_seam(where):
    """Two disks overlapping by a sliver at vertex ``where`` of the larger
    one's contour (0: the pieces used run over the contour's seam)."""
    from gears.contact import Outline, overlap_near

    big = CrossSection.circle(20 * MM, 400)
    one = Outline(big, 0.05 * MM)
    corner = np.array([one.x[where], one.y[where]])
    outward = corner / np.hypot(*corner)
    small = CrossSection.circle(2 * MM, 200).translate(tuple(corner + outward * (2 * MM - 20e-6)))
    two = Outline(small, 0.05 * MM)
    pick = lambda o: np.flatnonzero(np.hypot(o.px + o.pdx / 2 - corner[0], o.py + o.pdy / 2 - corner[1])
                                    <= 0.6 * MM)
    i1, i2 = pick(one), pick(two)
    if where == 0:
        assert i1[0] == 0 and i1[-1] == len(one.px) - 1  # the seam is inside the stretch
    area, centre = overlap_near(one, i1, one.px[i1], one.py[i1], one.pdx[i1], one.pdy[i1],
                                 two, i2, two.px[i2], two.py[i2], two.pdx[i2], two.pdy[i2])
    whole = big ^ small
    assert whole.area() > 0.0
    assert area == pytest.approx(whole.area(), rel=1e-9)
    _, expected = centroid(whole.to_polygons()[0])
    assert np.hypot(*(centre - expected)) < 1e-10
