"""Turning a pair through its range: interference, contact, backlash, pressure angle.

Frame convention (as everywhere in :mod:`gears`): the driving gear turns
about the origin, counter-clockwise by ``theta``; the driven gear about
``(A, 0)``, clockwise by ``phi(theta)``; both outlines are given in their own
frames as posed at ``theta = 0``.

At every sampled driving angle the two outlines are posed and

- their overlap area is the *interference* (above
  :attr:`~gears.contact.MeshingTolerances.area_rel` times the squared
  module it is reported);
- the driven gear is turned back (counter-clockwise) from its nominal pose
  until its overlap with the driving gear, inside a contact window about
  the pitch point, first exceeds that area: that angle ``delta_drive`` is
  the play on the driving flanks; turned forward until it touches again
  gives ``delta_coast``.  Their sum, times the driven pitch radius, is the
  *backlash* along the pitch curve.  Each play is the upper end of a bracket
  no wider than :attr:`~gears.contact.MeshingTolerances.angle_resolution_rel`
  (as arc at the pitch point) holding that angle; nothing touching within a half pitch is
  *loss of contact*;
- a sample *drives* when it is free of interference, its driving play is
  within the design backlash plus a small margin, and every contact obeys
  the law of gearing (below) to
  :attr:`~gears.contact.MeshingTolerances.conjugacy_rel` of the module; the *working range* is the longest run of driving samples;
- at the first driving contact every touching tooth pair is a separate
  overlap region (touches within a module are one); its centroid is the
  contact point, the driving flank's
  normal there (principal axis of the outline vertices within a tenth of a
  module) makes the *pressure angle* of that contact with the velocity of
  the pitch point, which is normal to the line of centres (for an involute
  pair it is the rack's at every contact), and where that normal crosses the
  line of centres is compared with the pitch point (the law of gearing: a
  miss means the contact does not transmit the designed ratio).

Samples step along the driving pitch curve by ``p / samples_per_pitch``, so
every tooth is seen at many poses.

How the overlaps and first touches are found is told in :mod:`gears.contact`.
"""

from __future__ import annotations

import enum
import math
import multiprocessing
import signal
from dataclasses import dataclass, field

import numpy as np
from manifold3d import CrossSection

from gears.contact import MESHING_TOL, OutlinePair
from geomtools.errors import InvalidDesign

__all__ = ["MeshingReport", "MeshingSample", "MeshingVerdict", "check_meshing"]

class MeshingVerdict(enum.StrEnum):
    """What the meshing check says of a pair (the ``verdict`` of ``mesh_check.json``)."""

    MESHES = "meshes"
    DOES_NOT_MESH = "does not mesh"



@dataclass(frozen=True)
class MeshingSample:
    """What the pair does at one driving angle (SI units; None: no contact)."""

    theta_rad: float
    interference_m2: float
    drive_play_rad: float | None
    coast_play_rad: float | None
    backlash_m: float | None
    teeth_in_contact: int
    pressure_angle_rad: float | None
    pitch_point_error_m: float | None = None
    #: Nominal driven angle at this driving angle (the designed phi(theta)).
    phi_rad: float | None = None

    @property
    def in_contact(self) -> bool:
        return self.drive_play_rad is not None


@dataclass(frozen=True)
class MeshingReport:
    """The pair turned through its sampled range."""

    samples: list[MeshingSample]
    module_m: float
    expected_range_rad: tuple[float, float]
    area_tol_m2: float
    play_limit_m: float
    r2_m: tuple[float, ...]
    closed_turn_rad: float | None = None
    verdict: MeshingVerdict = field(init=False)
    reasons: list[str] = field(init=False)
    working_range_rad: tuple[float, float] | None = field(init=False)

    def __post_init__(self) -> None:
        theta = np.array([s.theta_rad for s in self.samples])
        clash = np.array([s.interference_m2 > self.area_tol_m2 for s in self.samples])
        miss_limit = MESHING_TOL.conjugacy_rel * self.module_m
        driving = np.array([s.in_contact and s.drive_play_rad * r <= self.play_limit_m
                            and s.pitch_point_error_m is not None
                            and s.pitch_point_error_m <= miss_limit
                            for s, r in zip(self.samples, self.r2_m)])
        good = driving & ~clash
        reasons = []
        run = None
        if np.any(good):
            edges = np.diff(np.concatenate([[0], good.astype(int), [0]]))
            starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
            longest = int(np.argmax(theta[ends] - theta[starts]))
            run = (float(theta[starts[longest]]), float(theta[ends[longest]]))
            if self.closed_turn_rad is not None and np.all(good):
                # A closed pair sampled all round drives all round.
                run = (float(theta[0]), float(theta[0]) + self.closed_turn_rad)
        if np.any(clash):
            worst = int(np.argmax([s.interference_m2 for s in self.samples]))
            reasons.append(
                f"the teeth interfere at {int(clash.sum())} of {len(self.samples)} sampled angles, "
                f"first at theta = {theta[clash][0]:.4f} rad, worst overlap "
                f"{self.samples[worst].interference_m2 * 1e6:.4g} mm^2 at theta = "
                f"{theta[worst]:.4f} rad")
        lo, hi = self.expected_range_rad
        inside = (theta >= lo) & (theta <= hi)
        # Interfering samples are reported as interference, not as lost contact.
        lost = inside & ~driving & ~clash
        if np.any(lost):
            reasons.append(
                f"contact is lost at {int(lost.sum())} sampled angles inside the toothed range "
                f"[{lo:.4f}, {hi:.4f}] rad (no driving flank within "
                f"{self.play_limit_m * 1e3:.3g} mm whose normal passes within "
                f"{miss_limit * 1e3:.3g} mm of the pitch point), first at theta = "
                f"{theta[lost][0]:.4f} rad")
        if run is None and not np.any(clash):
            if any(s.in_contact for s in self.samples):
                reasons.append("no sampled angle drives: the gears touch only after more play "
                               "than the design backlash, or off the pitch point")
            else:
                reasons.append("the gears never touch while turning")
        object.__setattr__(self, "verdict", MeshingVerdict.DOES_NOT_MESH if reasons else MeshingVerdict.MESHES)
        object.__setattr__(self, "reasons", reasons)
        object.__setattr__(self, "working_range_rad", run)

    @property
    def meshes(self) -> bool:
        return self.verdict is MeshingVerdict.MESHES

    def in_range(self) -> list[MeshingSample]:
        """Samples inside the working range (empty when there is none)."""
        if self.working_range_rad is None:
            return []
        lo, hi = self.working_range_rad
        return [s for s in self.samples if lo <= s.theta_rad <= hi]

    def to_record(self) -> dict:
        inside = self.in_range()
        backlash = [s.backlash_m for s in inside if s.backlash_m is not None]
        angles = [s.pressure_angle_rad for s in inside if s.pressure_angle_rad is not None]
        drive = [s.drive_play_rad for s in inside]
        contacts = [s.teeth_in_contact for s in inside]
        misses = [s.pitch_point_error_m for s in inside if s.pitch_point_error_m is not None]
        return {
            "verdict": self.verdict,
            "meshes": self.meshes,
            "reasons": list(self.reasons),
            "working_range_rad": list(self.working_range_rad) if self.working_range_rad else None,
            "toothed_range_rad": list(self.expected_range_rad),
            "scanned_range_rad": [self.samples[0].theta_rad, self.samples[-1].theta_rad],
            "sampled_angles": len(self.samples),
            "drive_play_limit_m": self.play_limit_m,
            "pitch_point_error_limit_m": MESHING_TOL.conjugacy_rel * self.module_m,
            "max_interference_m2": max(s.interference_m2 for s in self.samples),
            "interference_tolerance_m2": self.area_tol_m2,
            "backlash_min_m": min(backlash) if backlash else None,
            "backlash_max_m": max(backlash) if backlash else None,
            "drive_play_min_rad": min(drive) if drive else None,
            "drive_play_max_rad": max(drive) if drive else None,
            "pressure_angle_min_rad": min(angles) if angles else None,
            "pressure_angle_max_rad": max(angles) if angles else None,
            "pitch_point_error_max_m": max(misses) if misses else None,
            "pitch_point_error_median_m": float(np.median(misses)) if misses else None,
            "teeth_in_contact_min": min(contacts) if contacts else None,
            "teeth_in_contact_max": max(contacts) if contacts else None,
            # Every sample, for readers that follow the pair through its
            # turn (the as-cut transmission is phi - drive play).
            "samples": {
                "theta_rad": [s.theta_rad for s in self.samples],
                "phi_rad": [s.phi_rad for s in self.samples],
                "r2_m": list(self.r2_m),
                "drive_play_rad": [s.drive_play_rad for s in self.samples],
                "coast_play_rad": [s.coast_play_rad for s in self.samples],
                "interference_m2": [s.interference_m2 for s in self.samples],
                "teeth_in_contact": [s.teeth_in_contact for s in self.samples],
            },
        }



def _flank_normal(point: np.ndarray, outlines, radius: float) -> np.ndarray | None:
    """Unit normal of the smoother of the two flanks touching at ``point``.

    The vertices of each outline within ``radius`` are fitted with a line
    (principal axis); a tooth corner in contact fits badly, so the outline
    whose vertices lie closer to their line gives the common normal.
    """
    best = None
    for outline in outlines:
        distance = np.linalg.norm(outline - point, axis=1)
        near = outline[distance <= radius]
        if len(near) < 3:
            # A long straight edge has few vertices: widen the stretch once.
            near = outline[distance <= 3.0 * radius]
        if len(near) < 3:
            continue
        _, singular, axes = np.linalg.svd(near - near.mean(axis=0), full_matrices=False)
        spread = singular[1] / max(singular[0], MESHING_TOL.zero)
        if best is None or spread < best[0]:
            best = (spread, np.array([-axes[0][1], axes[0][0]]))
    return None if best is None else best[1]



def _check_in_child(sample, poses, indices, pipe) -> None:
    """The forked process of :func:`_samples_forked`: each sample down the pipe as it is done."""
    # A Ctrl-C reaches the whole process group; the parent decides and ends this process.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        for i in indices:
            pipe.send((i, sample(*poses[i])))
    except Exception as exc:  # handed to the parent, which raises it or works the samples itself
        pipe.send((None, repr(exc)))
    finally:
        pipe.close()


def _samples_forked(sample, poses: list, progress) -> list:
    """``[sample(*pose) for pose in poses]``, the odd ones in a forked process.

    Should that process fail or end early, this one works whatever it did
    not send, so the samples are those of the loop in every case.
    """
    context = multiprocessing.get_context("fork")
    reader, writer = context.Pipe(duplex=False)
    theirs = list(range(1, len(poses), 2))
    child = context.Process(target=_check_in_child, args=(sample, poses, theirs, writer),
                            name="mesh-check", daemon=True)
    child.start()
    writer.close()
    done: dict[int, MeshingSample] = {}
    open_pipe = True
    received = 0

    def receive(wait: bool) -> None:
        nonlocal open_pipe, received
        while open_pipe and received < len(theirs) and (wait or reader.poll()):
            try:
                i, result = reader.recv()
            except EOFError:
                open_pipe = False
                return
            if i is None:
                open_pipe = False
                return
            done[i] = result
            received += 1
            if progress is not None:
                progress()

    try:
        for i in range(0, len(poses), 2):
            done[i] = sample(*poses[i])
            if progress is not None:
                progress()
            receive(wait=False)
        receive(wait=True)
    finally:
        reader.close()
        if child.is_alive():
            child.kill()
        child.join()
    for i in theirs:
        if i not in done:
            done[i] = sample(*poses[i])
            if progress is not None:
                progress()
    return [done[i] for i in range(len(poses))]


def check_meshing(driving: CrossSection, driven: CrossSection, theta_rad, phi_rad, r2_m,
               centre_distance_m: float, module_m: float, expected_range_rad,
               backlash_m: float = 0.0, pressure_angle_rad: float = math.radians(20.0),
               addendum_m: float | None = None, closed_turn_rad: float | None = None,
               progress=None, workers: int = 1) -> MeshingReport:
    """Turn the pair through the sampled driving angles (module notes).

    Parameters
    ----------
    driving, driven : manifold3d.CrossSection
        Body outlines in their own frames, posed at ``theta = 0`` (metres).
    theta_rad, phi_rad, r2_m : (n,) float
        Sampled driving angles, the driven angles and driven pitch radii there.
    centre_distance_m : float, m
    module_m : float, m
        Sets the tolerances and the contact window.
    expected_range_rad : (float, float), rad
        Driving angles over which the teeth must stay in contact.
    backlash_m : float, m
        Design backlash; a sample drives when its driving play, as arc at the
        pitch point, is within it plus
        :attr:`~gears.contact.MeshingTolerances.play_margin_rel` of the module.
    pressure_angle_rad, addendum_m : float
        Size the contact window: the path of contact reaches about
        ``addendum / sin(alpha)`` either side of the pitch point.
    closed_turn_rad : float or None, rad
        For a closed pair sampled evenly all round, the driving angle after
        which it repeats; a pair that drives at every sample then has this
        whole turn as its working range.
    progress : callable or None
        Called with no argument after each sample.
    workers : int
        2 or more: every other sample is checked in a forked process beside
        this one (where the platform forks); each sample is worked alone, so
        the report is the same.

    Returns
    -------
    MeshingReport
    """
    theta = np.asarray(theta_rad, float)
    phi = np.asarray(phi_rad, float)
    r2 = np.asarray(r2_m, float)
    if theta.ndim != 1 or phi.shape != theta.shape or r2.shape != theta.shape or theta.size < 1:
        raise InvalidDesign("theta_rad", "theta_rad, phi_rad and r2_m must be equal (n,) arrays")
    a = float(centre_distance_m)
    m = float(module_m)
    area_tol = MESHING_TOL.area_rel * m * m
    pitch = math.pi * m
    tip = m if addendum_m is None else float(addendum_m)
    pair = OutlinePair(driving, driven, a, m)

    def sample(t: float, f: float, r: float) -> MeshingSample:
        overlap = pair.overlap(t, f)
        # Contact window about the pitch point; the driven gear keeps all it
        # could swing into the window over a half-pitch turn.
        reach = 1.25 * tip / math.sin(pressure_angle_rad) + pitch / 2.0 + m
        half_pitch = pitch / (2.0 * r)
        drive = coast = None
        contacts = 0
        pressure = pitch_miss = None
        if overlap <= area_tol:
            drive, coast, touching, pose = pair.contact(t, f, r, reach, half_pitch)
            # A touching pair can show as several slivers; slivers closer
            # than a module are one contact.
            points = []
            for _, point in sorted(touching, key=lambda item: -item[0]):
                if all(np.linalg.norm(point - q) > m for q in points):
                    points.append(point)
            outlines = pose.posed_vertices(drive) if points else None
            angles, misses = [], []
            for point in points:
                contacts += 1
                normal = _flank_normal(point, outlines, MESHING_TOL.normal_fit_rel * m)
                if normal is None:
                    continue
                # Against the velocity of the pitch point, normal to the line of centres.
                angles.append(math.acos(min(1.0, abs(float(normal[1])))))
                # Law of gearing: the common normal crosses the line of
                # centres at the pitch point when the ratio is the designed one.
                if abs(normal[1]) > MESHING_TOL.parallel_normal:
                    crossing = point[0] - point[1] * normal[0] / normal[1]
                    misses.append(abs(crossing - (a - r)))
                else:
                    misses.append(math.inf)
            pressure = max(angles) if angles else None
            pitch_miss = max(misses) if misses else None
        backlash = None if drive is None or coast is None else (drive - coast) * r
        return MeshingSample(
            theta_rad=t, phi_rad=f, interference_m2=float(overlap),
            drive_play_rad=drive, coast_play_rad=None if coast is None else -coast,
            backlash_m=backlash, teeth_in_contact=contacts, pressure_angle_rad=pressure,
            pitch_point_error_m=None if pitch_miss is None or not math.isfinite(pitch_miss)
            else float(pitch_miss))

    poses = list(zip(theta.tolist(), phi.tolist(), r2.tolist()))
    if workers > 1 and len(poses) > 1 and "fork" in multiprocessing.get_all_start_methods():
        samples = _samples_forked(sample, poses, progress)
    else:
        samples = []
        for pose in poses:
            samples.append(sample(*pose))
            if progress is not None:
                progress()
    lo, hi = (float(v) for v in expected_range_rad)
    return MeshingReport(samples=samples, module_m=m, expected_range_rad=(lo, hi), area_tol_m2=area_tol,
                      play_limit_m=float(backlash_m) + MESHING_TOL.play_margin_rel * m,
                      r2_m=tuple(float(v) for v in r2), closed_turn_rad=closed_turn_rad)
