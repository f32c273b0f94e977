"""The meshing check against a slow reference made of booleans (gears.meshing).

The reference follows the check's definition literally with manifold3d
booleans: the overlap of the whole posed outlines; the driven gear turned
step by step inside the contact window until the overlap exceeds the area
tolerance, then bisected; contacts from the overlap's pieces at that turn.
The check itself finds the same turns from where vertices of one outline
meet the other, measuring the overlap only near those points.  Both must
give the same verdict and working range, the same overlaps, and plays within
the angle resolution on every sample.  A spur pair is held to textbook
values.
"""

import math

import numpy as np
import pytest
from manifold3d import CrossSection

from gears.contact import MESHING_TOL
from gears.meshing import MeshingReport, MeshingSample, check_meshing
from gears.rack import RackCutter
from gears.spur import involute_thickness
from gears.teeth import PitchCurve, circle_curve, cut_teeth
from gear_cases import centroid, turned

MM = 1e-3
TWO_PI = 2.0 * math.pi
DEG = math.pi / 180.0


# -- the reference -------------------------------------------------------------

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


# -- a spur pair, checked against textbook values ------------------------------

PAIR_Z, PAIR_M, PAIR_ALPHA, PAIR_J = 20, 2 * MM, 20 * DEG, 0.1 * MM


@pytest.fixture(scope="module")
def pair():
    cutter = RackCutter(PAIR_M, PAIR_ALPHA, backlash_m=PAIR_J)
    r = PAIR_Z * PAIR_M / 2
    driving = cut_teeth(circle_curve(r), cutter, space_phase_m=cutter.pitch_m / 2)
    # The driven gear about its own centre, starting at polar angle pi (facing
    # the driving gear) and running counter-clockwise, a space there.
    a = np.linspace(0.0, TWO_PI, 721)
    curve = PitchCurve(r * np.column_stack([np.cos(math.pi + a), np.sin(math.pi + a)]), a, closed=True)
    driven = cut_teeth(curve, cutter, space_phase_m=0.0)
    return cutter, r, driving, driven


def mesh(pair, centre_distance):
    cutter, r, driving, driven = pair
    theta = np.linspace(0.0, TWO_PI / PAIR_Z, 17)
    return theta, check_meshing(driving.section, driven.section, theta, theta, np.full(theta.size, r),
                             centre_distance_m=centre_distance, module_m=PAIR_M,
                             expected_range_rad=(theta[0], theta[-1]), backlash_m=PAIR_J,
                             pressure_angle_rad=PAIR_ALPHA, addendum_m=cutter.addendum_m)


def test_pair_driven_gear_is_the_driving_one_turned(pair):
    # A space at polar angle pi: the same gear turned by half a pitch (z even).
    # Measured 5.3e-6 of the area apart (boolean noise in the root fillets,
    # as for a gear and itself turned by a pitch).
    _, _, driving, driven = pair
    turned = driving.section.rotate(180.0 / PAIR_Z)
    assert ((driven.section - turned).area() + (turned - driven.section).area()) \
        / turned.area() < 2e-5


def test_pair_meshes(pair):
    _, r, _, _ = pair
    theta, report = mesh(pair, 2 * r)
    assert report.verdict == "meshes", report.reasons
    assert report.reasons == []
    assert report.working_range_rad == (theta[0], theta[-1])
    assert all(s.interference_m2 <= report.area_tol_m2 for s in report.samples)
    assert report.play_limit_m == pytest.approx(PAIR_J + MESHING_TOL.play_margin_rel * PAIR_M, rel=1e-12)
    record = report.to_record()
    # Backlash j along the pitch circle: bisection to 1e-4 m = 0.2 um per
    # side plus two scallops; measured +0.09 .. +0.28 um.
    assert record["backlash_min_m"] == pytest.approx(PAIR_J, abs=1e-6)
    assert record["backlash_max_m"] == pytest.approx(PAIR_J, abs=1e-6)
    for sample in report.samples:
        # Symmetric pose: j / 2 on either side.
        assert sample.drive_play_rad * r == pytest.approx(PAIR_J / 2, abs=0.5e-6)
        assert sample.coast_play_rad * r == pytest.approx(PAIR_J / 2, abs=0.5e-6)
    # Involute contact at the rack's pressure angle (flank-normal fit over a
    # tenth of a module: measured 19.74 .. 20.16 deg).
    assert record["pressure_angle_min_rad"] == pytest.approx(PAIR_ALPHA, abs=0.5 * DEG)
    assert record["pressure_angle_max_rad"] == pytest.approx(PAIR_ALPHA, abs=0.5 * DEG)
    # Contact ratio (2 sqrt(ra^2 - rb^2) - 2 r sin a) / (p cos a) = 1.557:
    # two pairs in contact over 56 % of each pitch, one pair otherwise.
    ra, rb = r + PAIR_M, r * math.cos(PAIR_ALPHA)
    ratio = (2 * math.sqrt(ra**2 - rb**2) - 2 * r * math.sin(PAIR_ALPHA)) / (
        math.pi * PAIR_M * math.cos(PAIR_ALPHA))
    assert ratio == pytest.approx(1.557, abs=1e-3)
    contacts = [s.teeth_in_contact for s in report.samples]
    assert set(contacts) == {1, 2}
    assert contacts[0] == contacts[-1]  # one pitch later, the same pose
    assert abs(contacts[:-1].count(2) - 16 * (ratio - 1)) <= 1.0


def test_pair_too_close_interferes(pair):
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r - 0.3 * MM)
    assert report.verdict == "does not mesh"
    assert report.working_range_rad is None
    assert report.reasons[0].startswith("the teeth interfere at 17 of 17 sampled angles")
    assert all(s.interference_m2 > report.area_tol_m2 for s in report.samples)


def test_pair_too_far_apart_loses_contact(pair):
    cutter, r, _, _ = pair
    a = 2 * r + 1.5 * MM
    _, report = mesh(pair, a)
    assert report.verdict == "does not mesh"
    assert report.working_range_rad is None
    assert any(reason.startswith("contact is lost at 17 sampled angles") for reason in report.reasons)
    assert all(s.interference_m2 <= report.area_tol_m2 for s in report.samples)
    # The flanks still meet after a turn: the involute play at the operating
    # pitch circle R_w = a / 2 (pressure angle acos(r_b / R_w) = 25.1 deg),
    # j_w = 2 pi R_w / z - 2 t(R_w), turned back to arc at r: 1.3296 mm.
    # Contact ratio is 0.89 there, so some poses touch tip-first (larger play):
    # the smallest play is the involute one (measured 0.36 um over).
    rw = a / 2
    jw = TWO_PI * rw / PAIR_Z - 2 * float(involute_thickness(rw, r, PAIR_ALPHA, cutter.tooth_thickness_m))
    play = min(s.backlash_m for s in report.samples)
    assert play == pytest.approx(jw * r / rw, abs=2e-6)
    # Every sample touches after a turn, just beyond the play a drive allows.
    assert all(s.in_contact for s in report.samples)
    assert all(s.drive_play_rad * r > report.play_limit_m for s in report.samples)


def test_pair_too_far_apart_is_not_said_to_never_touch(pair):
    # Regression: the report used to add "never touch" whenever no sample
    # drove, although every sample of this pair touches after a 0.66 mm turn.
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r + 1.5 * MM)
    assert all(s.in_contact for s in report.samples)
    assert not any("never touch" in reason for reason in report.reasons), report.reasons
    assert any(reason.startswith("no sampled angle drives") for reason in report.reasons)


def test_interfering_pair_is_not_said_to_lose_contact(pair):
    # Regression: an interfering pair used to be reported as having lost
    # contact and as never touching, which would send a user the wrong way.
    _, r, _, _ = pair
    _, report = mesh(pair, 2 * r - 0.3 * MM)
    assert all(s.interference_m2 > report.area_tol_m2 for s in report.samples)
    assert not any("never touch" in reason or "contact is lost" in reason
                   for reason in report.reasons), report.reasons


def test_forked_check_makes_the_same_samples_in_order(short_pair):
    """``workers=2`` works every other sample in a forked process: the report
    is the single process's, sample for sample, and progress counts each."""
    built = short_pair
    c = built.cutter
    theta = np.array([s.theta_rad for s in built.mesh.samples[::3]])
    ticks = []
    forked = check_meshing(built.driving_outline, built.driven_outline, theta, built.phi_of(theta),
                           built.r2_of(theta), built.pitch.centre_distance_m, c.module_m,
                           built.mesh.expected_range_rad, backlash_m=c.backlash_m,
                           pressure_angle_rad=c.pressure_angle_rad, addendum_m=c.addendum_m,
                           progress=lambda: ticks.append(1), workers=2)
    assert forked.samples == built.mesh.samples[::3]
    assert len(ticks) == len(theta)
