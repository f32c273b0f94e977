"""A non-circular gear pair from its design record to checked, printable bodies.

:class:`GearPairDesign` holds everything that defines a pair (the
transmission function, centre distance, teeth, rack, bodies) and validates
it at construction; :func:`build_pair` makes the geometry and checks it;
:func:`write_pair` writes the files a user prints and reads.

Teeth.  ``teeth`` is the number of circular pitches along the driving pitch
curve over its whole domain, so the pitch is ``p = L / teeth`` and the
module ``m = p / pi``.  A closed pair is toothed all round (the driving gear
carries ``teeth`` teeth and the driven one ``teeth`` times the driving
turns per driven turn).  An open pair carries whole teeth only inside its
*pitch working range*: where both pitch radii leave room for the root above
the hub and both curves are convex (a rack cannot cut a concave stretch).
At ``theta = 0`` a driving tooth (on the grid ``s = k p``) faces a driven
tooth space on the line of centres.

Frame convention: the driving gear's centre is at the origin and the driven
gear's at ``(A, 0)``; at ``theta = 0`` the pitch point lies on the line of
centres; the driving gear turns counter-clockwise by ``theta`` and the
driven gear clockwise by ``phi(theta)``.  Outlines are in each gear's own
frame, posed as at ``theta = 0``.
"""

from __future__ import annotations

import math
import numbers
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from manifold3d import CrossSection, OpType

from gears.body import CIRCLE_SEGMENTS, BodySpec, gear_body
from gears.cad_files import (GEAR_FORMATS, assembly_entry, dxf_entry, gear_formats, step_entry, stl_entry,
                              wants_cad)
from gears.expression import expression_ratio
from gears.limits import MAX_TEETH, MIN_TEETH, MODULE_RANGE_M, PAIR_RESOLUTION_RANGES
from gears.meshing import MeshingReport, check_meshing
from gears.pitch import PitchPair, elliptical_pair, pitch_pair
from gears.rack import RackCutter
from gears.tables import write_outline_csv, write_pitch_csv
from gears.teeth import CUT_TOL, PitchCurve, ToothedProfile, cut_teeth, single_contour
from gears.toothcheck import ToothReport, check_teeth
from gears.transmission import TWO_PI, RatioProfile, linear_ratio, table_ratio
from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.export import write_stl
from geomtools.formats import DEFAULT_FORMATS, FileFormat
from geomtools.meshcheck import to_trimesh
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Schema, write_record

__all__ = ["FRAME_CONVENTION", "GEAR_FORMATS", "MAX_TEETH", "MESH_CHECK_FILE", "MESH_CHECK_SCHEMA", "MIN_TEETH",
           "PAIR_OUTPUT", "PITCH_FILE", "GearPair", "GearPairDesign", "build_pair", "write_pair"]

#: The record of a pair folder (the meshing verdict, the teeth, the design)
#: and the designed pitch curves; :mod:`gears.pair_record` reads them back.
MESH_CHECK_FILE = "mesh_check.json"
PITCH_FILE = "pitch_curves.csv"
#: Schema of ``mesh_check.json``.
MESH_CHECK_SCHEMA = Schema("aerotail-gear-mesh-check", 1)

#: What :func:`write_pair` writes into its folder (``mesh_check.json`` marks it).
PAIR_OUTPUT = OutputKind(
    what="gear pair folder",
    records=(MESH_CHECK_FILE,),
    owned=("driving.stl", "driven.stl", PITCH_FILE, "driving_profile.csv",
           "driven_profile.csv", MESH_CHECK_FILE, "pair.png", "ratio.png", "torque.png",
           "animation.gif", "driving.step", "driven.step", "pair.step", "driving.dxf", "driven.dxf",
           "pair.dxf"),
    staged=True,
)

FRAME_CONVENTION = (
    "driving gear centre at the origin, driven gear centre at (A, 0); at theta = 0 the pitch "
    "point lies on the line of centres; the driving gear turns counter-clockwise by theta and "
    "the driven gear clockwise by phi(theta); profiles are in each gear's own frame, posed as "
    "at theta = 0")


@dataclass(frozen=True)
class GearPairDesign:
    """Everything that defines a gear pair (SI units).

    Exactly one transmission function is given: ``g0`` with
    ``slope_per_rad`` (linear, over ``turn_rad``), ``eccentricity``
    (identical ellipses about their foci), ``ratio_table`` (``(theta_rad,
    ratio)`` rows) or ``expression`` (in ``theta``, over ``turn_rad``).

    Raises
    ------
    InvalidDesign
        For a missing or doubled transmission function, one the pitch module
        refuses (ratio reaching zero inside the turn or leaving
        :data:`~gears.limits.RATIO_RANGE`, an open driven turn over 360 deg,
        ...), ``teeth`` not a whole number from :data:`MIN_TEETH` to
        :data:`MAX_TEETH` (on either gear), a centre distance outside
        :data:`~gears.limits.CENTRE_DISTANCE_RANGE_M`, teeth that make a
        module outside :data:`~gears.limits.MODULE_RANGE_M`, or a rack or body
        value out of range.
    """

    centre_distance_m: float
    teeth: int
    pressure_angle_rad: float
    body: BodySpec
    g0: float | None = None
    slope_per_rad: float | None = None
    turn_rad: float = TWO_PI
    eccentricity: float | None = None
    ratio_table: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    expression: str | None = None
    addendum_coef: float = 1.0
    clearance_coef: float = 0.25
    backlash_m: float = 0.1e-3
    tip_radius_coef: float = 0.25
    samples: int = 2000
    placements_per_pitch: int = 32
    mesh_samples_per_pitch: int = 16

    def __post_init__(self) -> None:
        given = [name for name, value in (("g0/slope", self.g0 if self.g0 is not None else self.slope_per_rad),
                                          ("ellipse", self.eccentricity),
                                          ("ratio table", self.ratio_table),
                                          ("expression", self.expression)) if value is not None]
        if len(given) != 1:
            raise InvalidDesign("ratio", f"give exactly one transmission function (g0 with slope, "
                                         f"ellipse, ratio table or expression), got "
                                         f"{', '.join(given) if given else 'none'}")
        if given == ["g0/slope"] and (self.g0 is None or self.slope_per_rad is None):
            raise InvalidDesign("g0" if self.g0 is None else "slope_per_rad",
                                "a linear ratio needs both g0 and slope_per_rad")
        if isinstance(self.teeth, bool) or not isinstance(self.teeth, numbers.Integral):
            raise InvalidDesign("teeth", f"teeth must be a whole number, got {self.teeth!r}")
        if self.teeth < MIN_TEETH:
            raise InvalidDesign("teeth", f"{self.teeth} teeth are too few: a pair needs at least "
                                         f"{MIN_TEETH} pitches along the driving curve to keep a "
                                         f"tooth in contact")
        if self.teeth > MAX_TEETH:
            raise InvalidDesign("teeth", f"{self.teeth} teeth are too many: a pair may have at "
                                         f"most {MAX_TEETH} pitches along the driving curve")
        if not isinstance(self.body, BodySpec):
            raise InvalidDesign("body", f"body must be a BodySpec, got {type(self.body).__name__}")
        if self.body.bore is None:
            raise InvalidDesign("bore", "a gear pair needs a bore for each shaft (hex or round)")
        for name, (low, high) in PAIR_RESOLUTION_RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
                raise InvalidDesign(name, f"{name} must be a whole number from {low} to {high} (gears build "
                                          f"cuts at {high}), got {value!r}")
        pair = self.pitch_pair()  # the transmission function and the centre distance
        self.rack_at(self.module_m(pair))  # the rack's own ranges, at the pair's module
        if pair.closed:
            turns = int(round(TWO_PI / float(pair.phi[-1] - pair.phi[0])))
            if self.teeth * turns > MAX_TEETH:
                raise InvalidDesign(
                    "teeth", f"the driven gear of this closed pair closes after {turns} driving "
                             f"turns and would carry {turns} x {self.teeth} = "
                             f"{turns * self.teeth} teeth, more than the {MAX_TEETH} a gear may "
                             f"carry; use at most {MAX_TEETH // turns} teeth")

    def module_m(self, pair: PitchPair | None = None) -> float:
        """The module ``L / (pi teeth)`` of the driving pitch curve of length ``L``, m.

        Raises
        ------
        InvalidDesign
            On ``teeth`` when the module is outside
            :data:`~gears.limits.MODULE_RANGE_M` (the curve's length and the
            count are quoted).
        """
        pair = self.pitch_pair() if pair is None else pair
        length = float(pair.arc_length_driving()[-1])
        module = length / (math.pi * self.teeth)
        low, high = MODULE_RANGE_M
        if not low <= module <= high:
            advice = ("use fewer teeth or a larger centre distance" if module < low
                      else "use more teeth or a smaller centre distance")
            raise InvalidDesign(
                "teeth", f"{self.teeth} pitches along the {length * 1e3:.4g} mm driving pitch "
                         f"curve make a module of {module * 1e3:.4g} mm, outside the range "
                         f"{low * 1e3:g} to {high * 1e3:g} mm; {advice}")
        return module

    # -- the transmission ------------------------------------------------------
    @property
    def kind(self) -> str:
        if self.eccentricity is not None:
            return "ellipse"
        if self.ratio_table is not None:
            return "table"
        if self.expression is not None:
            return "expression"
        return "linear"

    def ratio_profile(self) -> RatioProfile | None:
        """The transmission function (None for the ellipse pair, which is exact)."""
        if self.kind == "linear":
            return linear_ratio(self.g0, self.slope_per_rad, self.turn_rad)
        if self.kind == "table":
            theta, ratio = self.ratio_table
            return table_ratio(theta, ratio)
        if self.kind == "expression":
            return expression_ratio(self.expression, self.turn_rad)
        return None

    def pitch_pair(self) -> PitchPair:
        if self.kind == "ellipse":
            return elliptical_pair(self.eccentricity, self.centre_distance_m, self.samples)
        return pitch_pair(self.ratio_profile(), self.centre_distance_m, self.samples)

    def rack_at(self, module_m: float) -> RackCutter:
        return RackCutter(module_m, self.pressure_angle_rad, self.addendum_coef,
                          self.clearance_coef, self.backlash_m, self.tip_radius_coef)

    def to_record(self) -> dict:
        record = {
            "kind": self.kind,
            "centre_distance_m": self.centre_distance_m,
            "teeth": self.teeth,
            "pressure_angle_rad": self.pressure_angle_rad,
            "addendum_coef": self.addendum_coef,
            "clearance_coef": self.clearance_coef,
            "backlash_m": self.backlash_m,
            "tip_radius_coef": self.tip_radius_coef,
            "thickness_m": self.body.thickness_m,
            "bore": self.body.bore.describe(),
            "bore_clearance_m": self.body.bore.clearance_m,
            "hub_wall_m": self.body.hub_wall_m,
            "hub_length_m": self.body.hub_length_m,
            "chamfer_m": self.body.chamfer_m,
            "samples": self.samples,
            "placements_per_pitch": self.placements_per_pitch,
            "mesh_samples_per_pitch": self.mesh_samples_per_pitch,
        }
        if self.kind == "linear":
            record.update(g0=self.g0, slope_per_rad=self.slope_per_rad, turn_rad=self.turn_rad)
        elif self.kind == "ellipse":
            record.update(eccentricity=self.eccentricity)
        elif self.kind == "expression":
            record.update(expression=self.expression, turn_rad=self.turn_rad)
        else:
            record.update(ratio_table_rows=len(self.ratio_table[0]))
        return record


@dataclass(frozen=True, eq=False)
class GearPair:
    """A built pair: pitch curves, toothed profiles, bodies and their checks."""

    design: GearPairDesign
    pitch: PitchPair
    cutter: RackCutter
    pitch_working_range_rad: tuple[float, float]
    limits: list[dict]
    driving: ToothedProfile
    driven: ToothedProfile
    driving_outline: CrossSection
    driven_outline: CrossSection
    driving_teeth: list[ToothReport]
    driven_teeth: list[ToothReport]
    mesh: MeshingReport
    phi_of: object = field(repr=False)
    r2_of: object = field(repr=False)
    #: The bodies being built beside the mesh check (``build_pair(...,
    #: bodies=True)``), or None.
    bodies_ahead: Future | None = field(default=None, repr=False)

    @property
    def toothed_range_rad(self) -> tuple[float, float]:
        return self.mesh.expected_range_rad

    def pose(self, theta_rad: float) -> tuple[np.ndarray, np.ndarray]:
        """Both outlines ((k, 2) m each) posed in the pair frame at ``theta_rad``."""
        a = self.pitch.centre_distance_m
        phi = float(self.phi_of(theta_rad))
        drive = single_contour(self.driving_outline.rotate(math.degrees(theta_rad)), "driving gear")
        driven = single_contour(self.driven_outline.rotate(-math.degrees(phi)).translate((a, 0.0)),
                                "driven gear")
        return drive, driven

    def bodies(self):
        """``(driving, driven)`` manifold3d solids, metres."""
        if self.bodies_ahead is not None:
            return self.bodies_ahead.result()
        return _bodies(self.driving_outline, self.driven_outline, self.design.body)

    def check_record(self) -> dict:
        """Everything ``mesh_check.json`` holds."""
        teeth_records = {}
        for name, reports in (("driving", self.driving_teeth), ("driven", self.driven_teeth)):
            teeth_records[name] = {
                "teeth": len(reports),
                "undercut_teeth": [r.index for r in reports if r.undercut],
                "pointed_teeth": [r.index for r in reports if r.pointed],
                "thickness_at_pitch_min_m": min(r.thickness_m for r in reports),
                "thickness_at_pitch_max_m": max(r.thickness_m for r in reports),
                "tip_land_min_m": min(r.tip_land_m for r in reports),
                "per_tooth": [r.to_record() for r in reports],
            }
        warnings = []
        for name, reports in (("driving", self.driving_teeth), ("driven", self.driven_teeth)):
            under = [r for r in reports if r.undercut]
            if under:
                warnings.append(f"{name} gear: {len(under)} undercut teeth (indices "
                                f"{', '.join(str(r.index) for r in under)}) where the pitch curve's "
                                f"radius of curvature is below ha m / sin^2(alpha) = "
                                f"{self.cutter.addendum_m / math.sin(self.cutter.pressure_angle_rad) ** 2 * 1e3:.3g} mm")
            pointed = [r for r in reports if r.pointed]
            if pointed:
                warnings.append(f"{name} gear: {len(pointed)} pointed teeth (indices "
                                f"{', '.join(str(r.index) for r in pointed)})")
        mesh = self.mesh.to_record()
        return {
            "frame_convention": FRAME_CONVENTION,
            "verdict": mesh["verdict"],
            "meshes": mesh["meshes"],
            "working_range_rad": mesh["working_range_rad"],
            "reasons": mesh["reasons"],
            "warnings": warnings,
            "design": self.design.to_record(),
            "module_m": self.cutter.module_m,
            "circular_pitch_m": self.cutter.pitch_m,
            "pitch_curve_length_m": self.driving.curve.length_m,
            "closed": self.pitch.closed,
            "pitch_working_range_rad": list(self.pitch_working_range_rad),
            "tooth_limits": self.limits,
            "mesh": mesh,
            "teeth": teeth_records,
        }


def _runs(theta: np.ndarray, mask: np.ndarray) -> list[list[float]]:
    """``[start, end]`` driving angles of every run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [[float(theta[s]), float(theta[e])] for s, e in zip(starts, ends)]


def _limits(pair: PitchPair, min_radius_m: float) -> list[dict]:
    """Where teeth cannot exist, and why."""
    out = []
    checks = (
        ("driving", "pitch radius too small for a root above the hub", pair.r1 <= min_radius_m),
        ("driven", "pitch radius too small for a root above the hub", pair.r2 <= min_radius_m),
        ("driving", "concave pitch curve (a rack cannot cut it)", ~pair.convex_driving),
        ("driven", "concave pitch curve (a rack cannot cut it)", ~pair.convex_driven),
    )
    for gear, why, mask in checks:
        for lo, hi in _runs(pair.theta, mask):
            out.append({"gear": gear, "reason": why, "theta_rad": [lo, hi]})
    return out


def _driven_curve(pair: PitchPair) -> tuple[PitchCurve, int]:
    """The driven pitch curve, tiled over the driving turns it takes to close."""
    if not pair.closed:
        return PitchCurve(pair.driven_curve(), pair.theta, closed=False), 1
    turns = int(round(TWO_PI / (pair.phi[-1] - pair.phi[0])))
    points, params = [], []
    base = pair.driven_curve()
    for k in range(turns):
        rotation = TWO_PI * k / turns
        c, s = math.cos(rotation), math.sin(rotation)
        piece = base @ np.array([[c, s], [-s, c]])
        start = 0 if k == 0 else 1
        points.append(piece[start:])
        params.append(pair.theta[start:] + TWO_PI * k)
    return PitchCurve(np.vstack(points), np.concatenate(params), closed=True), turns


def _bodies(driving: CrossSection, driven: CrossSection, spec: BodySpec):
    return gear_body(driving, spec, "driving gear"), gear_body(driven, spec, "driven gear")


def build_pair(design: GearPairDesign, progress=None, bodies: bool = False, workers: int = 1) -> GearPair:
    """Pitch curves, teeth, outlines and checks of ``design`` (module notes).

    Parameters
    ----------
    design : GearPairDesign
    progress : callable or None
        ``progress(stage, total)`` is called once per stage name ("cutting
        teeth", "checking the mesh") with the count of steps, then with ``(None, 1)`` per step.
    bodies : bool
        Also build both bodies, in a thread beside the tooth and mesh checks
        (manifold3d works without holding the interpreter), for a caller
        that writes them: :meth:`GearPair.bodies` then waits for them and
        raises what building them raised.
    workers : int
        2 or more: both gears are cut at once (threads) and the mesh is
        checked by that many processes (:func:`gears.meshing.check_meshing`);
        the pair is the same for any number.

    Raises
    ------
    InfeasibleDesign
        When no whole tooth fits in the pitch working range, or a closed pair
        has a stretch where teeth cannot exist.
    """
    pair = design.pitch_pair()
    drive_curve = PitchCurve(pair.driving_curve(), pair.theta, closed=pair.closed)
    driven_curve, driven_turns = _driven_curve(pair)
    p = drive_curve.length_m / design.teeth
    cutter = design.rack_at(p / math.pi)
    min_radius = design.body.hub_radius_m + cutter.dedendum_m
    limits = _limits(pair, min_radius)

    if pair.closed:
        if limits:
            where = "; ".join(f"{item['gear']} gear, theta {item['theta_rad'][0]:.4f} to "
                              f"{item['theta_rad'][1]:.4f} rad: {item['reason']}" for item in limits)
            raise InfeasibleDesign(f"this closed pair cannot carry teeth all round: {where}")
        working = (float(pair.theta[0]), float(pair.theta[-1]))
        cut_drive = dict(space_phase_m=p / 2.0)
        cut_driven = dict(space_phase_m=0.0)
    else:
        try:
            working = pair.working_range(min_radius)
        except InvalidDesign as exc:
            raise InfeasibleDesign(
                f"no driving angle can carry teeth: {exc}"
            ) from None
        s_lo = float(drive_curve.arc_length_at(np.array([working[0]]))[0])
        s_hi = float(drive_curve.arc_length_at(np.array([working[1]]))[0])
        # Driving teeth centred on k p, driven teeth on (k + 1/2) p.
        grid = CUT_TOL.grid_rel
        k_first = math.ceil((s_lo + p / 2.0) / p - grid)
        k_last = math.floor((s_hi - p / 2.0) / p + grid)
        j_first = math.ceil(s_lo / p - grid)
        j_last = math.floor(s_hi / p - 1.0 + grid)
        if k_last < k_first or j_last < j_first:
            raise InfeasibleDesign(
                f"no whole tooth of pitch {p * 1e3:.4g} mm fits in the pitch working range "
                f"theta = {working[0]:.4f} to {working[1]:.4f} rad ({(s_hi - s_lo) * 1e3:.4g} mm of "
                f"pitch curve); use more teeth or a smaller bore")
        ds_lo = float(driven_curve.arc_length_at(np.array([working[0]]))[0])
        ds_hi = float(driven_curve.arc_length_at(np.array([working[1]]))[0])
        cut_drive = dict(space_phase_m=p / 2.0, span_m=((k_first - 0.5) * p, (k_last + 0.5) * p),
                         roll_range_m=(s_lo, s_hi))
        cut_driven = dict(space_phase_m=0.0, span_m=(j_first * p, (j_last + 1) * p),
                          roll_range_m=(ds_lo, ds_hi))
    if progress:
        progress("cutting teeth", 2)
    cuts = ((drive_curve, cut_drive), (driven_curve, cut_driven))
    if workers > 1:
        # The cuts are manifold3d's booleans, which run without holding the interpreter.
        with ThreadPoolExecutor(max_workers=2, thread_name_prefix="gear-teeth") as cutting:
            pending = [cutting.submit(cut_teeth, curve, cutter,
                                      placements_per_pitch=design.placements_per_pitch, **where)
                       for curve, where in cuts]
            profiles = []
            for future in pending:
                profiles.append(future.result())
                if progress:
                    progress(None, 1)
    else:
        profiles = []
        for curve, where in cuts:
            profiles.append(cut_teeth(curve, cutter, placements_per_pitch=design.placements_per_pitch,
                                      **where))
            if progress:
                progress(None, 1)
    driving, driven = profiles
    hub = CrossSection.circle(design.body.hub_radius_m, CIRCLE_SEGMENTS)
    driving_outline = CrossSection.batch_boolean([driving.section, hub], OpType.Add)
    driven_outline = CrossSection.batch_boolean([driven.section, hub], OpType.Add)
    single_contour(driving_outline, "driving gear outline")
    single_contour(driven_outline, "driven gear outline")
    bodies_ahead = None
    if bodies:
        builder = ThreadPoolExecutor(max_workers=1, thread_name_prefix="gear-bodies")
        bodies_ahead = builder.submit(_bodies, driving_outline, driven_outline, design.body)
        builder.shutdown(wait=False)
    driving_teeth = check_teeth(driving, single_contour(driving_outline, "driving gear outline"))
    driven_teeth = check_teeth(driven, single_contour(driven_outline, "driven gear outline"))

    # Driven angle and radius at any driving angle (closed pairs repeat).
    turn = float(pair.theta[-1] - pair.theta[0])
    driven_turn = float(pair.phi[-1] - pair.phi[0])

    def phi_of(theta):
        theta = np.asarray(theta, float)
        if not pair.closed:
            return np.interp(theta, pair.theta, pair.phi)
        k = np.floor((theta - pair.theta[0]) / turn)
        return np.interp(theta - k * turn, pair.theta, pair.phi) + k * driven_turn

    def r2_of(theta):
        theta = np.asarray(theta, float)
        if pair.closed:
            theta = pair.theta[0] + np.mod(theta - pair.theta[0], turn)
        return np.interp(theta, pair.theta, pair.r2)

    # Sample by driving arc length: every turn of a closed pair; an open pair
    # over its toothed span and a pitch either side (the range it is meant to
    # turn through; past it the gears are not in mesh by design).
    if pair.closed:
        length = drive_curve.length_m * driven_turns
        count = int(math.ceil(length / p * design.mesh_samples_per_pitch))
        s = np.linspace(0.0, length, count + 1)[:-1]
        lap = np.floor(s / drive_curve.length_m)
        theta = drive_curve.param_at(s - lap * drive_curve.length_m) + lap * turn
        expected = (float(theta[0]), float(theta[-1]))
    else:
        span = driving.span_m
        lo = max(0.0, span[0] - p)
        hi = min(drive_curve.length_m, span[1] + p)
        count = int(math.ceil((hi - lo) / p * design.mesh_samples_per_pitch))
        theta = drive_curve.param_at(np.linspace(lo, hi, count + 1))
        edge = drive_curve.param_at(np.array([span[0] + p, span[1] - p]))
        expected = (float(edge[0]), float(edge[1]))
    phi = phi_of(theta)
    if progress:
        progress("checking the mesh", len(theta))
    mesh = check_meshing(driving_outline, driven_outline, theta, phi, r2_of(theta),
                      pair.centre_distance_m, cutter.module_m, expected,
                      backlash_m=cutter.backlash_m, pressure_angle_rad=cutter.pressure_angle_rad,
                      addendum_m=cutter.addendum_m,
                      closed_turn_rad=turn * driven_turns if pair.closed else None,
                      progress=(lambda: progress(None, 1)) if progress else None, workers=workers)
    return GearPair(design=design, pitch=pair, cutter=cutter, pitch_working_range_rad=working,
                    limits=limits, driving=driving, driven=driven,
                    driving_outline=driving_outline, driven_outline=driven_outline,
                    driving_teeth=driving_teeth, driven_teeth=driven_teeth, mesh=mesh,
                    phi_of=phi_of, r2_of=r2_of, bodies_ahead=bodies_ahead)


def write_pair(built: GearPair, out_dir, pictures: bool = True, progress=None,
               formats=DEFAULT_FORMATS) -> dict:
    """Write the pair's files into ``out_dir`` and return the record of ``mesh_check.json``.

    Always: ``pitch_curves.csv`` (``theta_rad,r1_m,r2_m,phi_rad``),
    ``driving_profile.csv`` and ``driven_profile.csv`` (``x_mm,y_mm``, closed
    outer outline in the gear's own frame at ``theta = 0``),
    ``mesh_check.json`` and, with ``pictures``, the pictures of
    :mod:`gears.pictures`.  ``driving.stl`` and ``driven.stl`` (millimetres)
    only when the pair meshes: a pair that does not is never written as parts.

    ``formats`` (:data:`GEAR_FORMATS`, e.g. ``"stl,step,dxf"``) adds, for a
    pair that meshes: with STEP, ``driving.step`` and ``driven.step`` (each
    gear's B-rep solid in its STL's frame, :func:`gears.cad.pair_solids`) and
    ``pair.step`` (both, placed as they mesh at ``theta = 0``,
    :func:`gears.cad.pair_assembly`); with DXF, ``driving.dxf`` and
    ``driven.dxf`` (each gear's cut outline and bore on a layer named after
    it) and ``pair.dxf`` (both layers, posed as in ``pair.step``).  Every
    STEP solid is held to its STL's volume.  The record then lists each part
    file under ``part_files`` (:mod:`gears.cad_files`).

    ``mesh_check.json`` (schema :data:`MESH_CHECK_SCHEMA`, read back by
    :meth:`gears.pair_record.MeshingRecord.from_record`) is written
    last.  The files are written into a hidden folder beside ``out_dir``,
    which then replaces it whole (:func:`geomtools.outdir.staged_folder`):
    the folder holds the earlier pair or this one, never a mix, and no file
    of :data:`PAIR_OUTPUT` that this call did not write (the STLs of an
    earlier pair that meshed, the pictures of a run with pictures) survives;
    other files are carried over.

    Raises
    ------
    InvalidDesign
        On ``formats`` for one a gear writer does not write.
    GeometryError
        When a STEP solid cannot be built, or fails OCCT's checks or its
        STL's volume: nothing is written then.
    """
    chosen = gear_formats(formats)
    # The bodies first: one the chamfer consumes is refused before a file is written.
    bodies = built.bodies() if built.mesh.meshes else ()
    solids = None
    if built.mesh.meshes and FileFormat.STEP in chosen:
        # Deferred: the B-rep kernel loads only when STEP is asked for.
        from gears.cad import pair_solids

        if progress:
            progress("building STEP solids", 1)
        solids = pair_solids(built)
        if progress:
            progress(None, 1)
    with staged_folder(out_dir, PAIR_OUTPUT) as out:
        return _write_pair_files(built, bodies, out, pictures, progress, chosen, solids)


def _write_pair_files(built: GearPair, bodies, out: Path, pictures: bool, progress,
                      formats: tuple, solids) -> dict:
    """:func:`write_pair`'s files, into the (new, empty) folder ``out``."""
    files = {}
    write_pitch_csv(built.pitch, out / PITCH_FILE)
    files["pitch_curves"] = PITCH_FILE
    for name, outline in (("driving", built.driving_outline), ("driven", built.driven_outline)):
        write_outline_csv(single_contour(outline, f"{name} gear outline"), out / f"{name}_profile.csv")
        files[f"{name}_profile"] = f"{name}_profile.csv"
    record = built.check_record()
    parts = {}
    part_files = []
    if built.mesh.meshes:
        names = ("driving", "driven")
        # Both at once: much of the checks and the writing is numpy's, which
        # lets go of the interpreter.
        with ThreadPoolExecutor(max_workers=2, thread_name_prefix="gear-stl") as writing:
            reports = list(writing.map(lambda name, solid: write_stl(to_trimesh(solid), out / f"{name}.stl",
                                                                     unit="mm"), names, bodies))
        for name, report in zip(names, reports):
            parts[name] = {"file": f"{name}.stl", "volume_m3": report.volume,
                           "watertight": report.watertight, "faces": report.faces}
            files[name] = f"{name}.stl"
            part_files.append(stl_entry(out / f"{name}.stl"))
        if solids is not None:
            part_files += _write_pair_steps(built, solids, reports, out, files)
        if FileFormat.DXF in formats:
            part_files += _write_pair_dxfs(built, out, files)
    record["parts"] = parts
    if wants_cad(formats):
        record["formats"] = [f.value for f in formats]
        record["part_files"] = part_files
    if pictures:
        # Deferred: the pictures need matplotlib, which a run without them never loads.
        from gears.pictures import write_pictures

        files.update(write_pictures(built, out, progress=progress))
    files["mesh_check"] = MESH_CHECK_FILE
    record["files"] = files
    return write_record(out / MESH_CHECK_FILE, MESH_CHECK_SCHEMA, record)


def _write_pair_steps(built: GearPair, solids: dict, reports, out: Path, files: dict) -> list[dict]:
    """``driving.step``, ``driven.step`` and ``pair.step``; their entries."""
    from gears.cad import pair_assembly

    entries = []
    volumes = {}
    for name, report in zip(("driving", "driven"), reports):
        shape, deviation = solids[name]
        entries.append(step_entry(shape, deviation, out / f"{name}.step", f"{name} gear", report.volume))
        files[f"{name}_step"] = f"{name}.step"
        volumes[name] = report.volume
    entries.append(assembly_entry(pair_assembly(built, solids), list(entries), out / "pair.step", "gear pair",
                                  sum(volumes.values())))
    files["pair_step"] = "pair.step"
    return entries


def _write_pair_dxfs(built: GearPair, out: Path, files: dict) -> list[dict]:
    """``driving.dxf``, ``driven.dxf`` and ``pair.dxf``; their entries."""
    from gears.cad import pair_dxf_layers, posed_pair_dxf_layers

    entries = []
    for name, layers in pair_dxf_layers(built).items():
        entries.append(dxf_entry(layers, out / f"{name}.dxf"))
        files[f"{name}_dxf"] = f"{name}.dxf"
    entries.append(dxf_entry(posed_pair_dxf_layers(built), out / "pair.dxf"))
    files["pair_dxf"] = "pair.dxf"
    return entries
