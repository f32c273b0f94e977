"""Standard involute spur gears and racks, made by the same rack generator.

A spur gear is the constant-ratio case: its pitch curve is the circle of
radius ``r = z m / 2`` and the rack rolled around it cuts involute flanks of
base radius ``r cos(alpha)``.  The gear is posed with a tooth centred on the
+x axis.  Its tooth thickness at any radius ``R`` between the base and tip
circles is the textbook

    t(R) = 2 R (t_p / (2 r) + inv(alpha) - inv(alpha_R)),
    cos(alpha_R) = r_b / R,  inv(x) = tan(x) - x,

with ``t_p = p / 2 - j / 2`` at the pitch circle (:func:`involute_thickness`),
which the test suite checks the cut profile against.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from manifold3d import CrossSection, OpType

from gears.body import CIRCLE_SEGMENTS, BodySpec, gear_body
from gears.cad_files import GEAR_FORMATS, dxf_entry, gear_formats, step_entry, stl_entry, wants_cad
from gears.limits import MAX_SPUR_DIAMETER_M, MAX_SPUR_TEETH, MIN_SPUR_TEETH, MODULE_RANGE_M
from gears.rack import RackCutter
from gears.toothform import lewis_form_factor
from gears.tables import write_outline_csv
from gears.teeth import ToothedProfile, circle_curve, cut_teeth, single_contour
from gears.toothcheck import TOOTH_TOL, ToothReport, check_teeth
from geomtools.errors import InvalidDesign
from geomtools.export import write_stl
from geomtools.formats import DEFAULT_FORMATS, FileFormat
from geomtools.meshcheck import to_trimesh
from geomtools.outdir import OutputKind, staged_folder
from geomtools.records import Schema, write_record
from geomtools.solids import extrude

__all__ = ["GEAR_FORMATS", "MAX_SPUR_DIAMETER_M", "MAX_SPUR_TEETH", "MIN_SPUR_TEETH", "SPUR_OUTPUT",
           "SPUR_SCHEMA", "SpurGear", "check_spur", "involute_thickness", "spur_gear", "write_spur"]

#: Schema of ``gear.json``.
SPUR_SCHEMA = Schema("aerotail-spur-gear", 1)

#: What :func:`write_spur` writes into its folder (``gear.json`` marks it).
SPUR_OUTPUT = OutputKind(
    what="spur gear folder",
    records=("gear.json",),
    owned=("profile.csv", "gear.stl", "rack_profile.csv", "rack.stl", "gear.json", "gear.step", "gear.dxf",
           "rack.step", "rack.dxf"),
    staged=True,
)


def involute_thickness(radius_m, pitch_radius_m: float, pressure_angle_rad: float,
                       thickness_at_pitch_m: float) -> np.ndarray:
    """Textbook tooth thickness (chord of arc) at radii between base and tip, m."""
    radius = np.asarray(radius_m, float)
    base = pitch_radius_m * math.cos(pressure_angle_rad)
    alpha_r = np.arccos(np.clip(base / radius, -1.0, 1.0))
    inv_a = math.tan(pressure_angle_rad) - pressure_angle_rad
    return 2.0 * radius * (thickness_at_pitch_m / (2.0 * pitch_radius_m) + inv_a
                           - (np.tan(alpha_r) - alpha_r))


@dataclass(frozen=True, eq=False)
class SpurGear:
    """A cut spur gear and its checks."""

    teeth: int
    cutter: RackCutter
    profile: ToothedProfile
    outline: CrossSection
    tooth_reports: list[ToothReport]
    body_spec: BodySpec | None

    @property
    def pitch_radius_m(self) -> float:
        return self.teeth * self.cutter.module_m / 2.0

    @property
    def base_radius_m(self) -> float:
        return self.pitch_radius_m * math.cos(self.cutter.pressure_angle_rad)

    def outline_points(self) -> np.ndarray:
        return single_contour(self.outline, "spur gear outline")

    def body(self):
        if self.body_spec is None:
            raise InvalidDesign("body", "this spur gear was made without a body (thickness, bore)")
        return gear_body(self.outline, self.body_spec, "spur gear")

    def to_record(self) -> dict:
        under = [r.index for r in self.tooth_reports if r.undercut]
        pointed = [r.index for r in self.tooth_reports if r.pointed]
        return {
            "teeth": self.teeth,
            "module_m": self.cutter.module_m,
            "pressure_angle_rad": self.cutter.pressure_angle_rad,
            "pitch_radius_m": self.pitch_radius_m,
            "base_radius_m": self.base_radius_m,
            "tip_radius_m": self.pitch_radius_m + self.cutter.addendum_m,
            "root_radius_m": self.pitch_radius_m - self.cutter.dedendum_m,
            "tooth_thickness_at_pitch_m": self.cutter.tooth_thickness_m,
            "measured_thickness_at_pitch_m": float(np.mean([r.thickness_m for r in self.tooth_reports])),
            "tip_land_m": float(np.mean([r.tip_land_m for r in self.tooth_reports])),
            "undercut": bool(under),
            "pointed": bool(pointed),
            "min_teeth_without_undercut": math.ceil(
                2.0 * self.cutter.addendum_coef / math.sin(self.cutter.pressure_angle_rad) ** 2
                - TOOTH_TOL.whole_count),
            # Lewis' Y measured on the cut tooth, for sigma = F_t / (b m Y) (gears.strength).
            "lewis_form_factor": lewis_form_factor(self.profile, self.outline_points()),
        }


def check_spur(teeth: int, cutter: RackCutter) -> None:
    """Refuse a spur gear that :func:`spur_gear` would not cut, before any work.

    Raises
    ------
    InvalidDesign
        On ``teeth`` for a count that is not a whole number from
        :data:`MIN_SPUR_TEETH` to :data:`MAX_SPUR_TEETH`, on ``module_m`` for
        a module outside :data:`~gears.limits.MODULE_RANGE_M` or a gear wider
        than :data:`MAX_SPUR_DIAMETER_M` across its tips.
    """
    if isinstance(teeth, bool) or not isinstance(teeth, numbers.Integral):
        raise InvalidDesign("teeth", f"teeth must be a whole number, got {teeth!r}")
    if teeth < MIN_SPUR_TEETH:
        raise InvalidDesign("teeth", f"{teeth} teeth are too few: a spur gear needs at least "
                                     f"{MIN_SPUR_TEETH}")
    if teeth > MAX_SPUR_TEETH:
        raise InvalidDesign("teeth", f"{teeth} teeth are too many: a spur gear may have at most "
                                     f"{MAX_SPUR_TEETH}")
    m = cutter.module_m
    low, high = MODULE_RANGE_M
    if not low <= m <= high:
        shown = f"{m * 1e3:.6g} mm" if m < 1.0 else f"{m:.6g} m"
        raise InvalidDesign("module_m", f"module {shown} is outside the range "
                                        f"{low * 1e3:g} to {high * 1e3:g} mm")
    tip_diameter = teeth * m + 2.0 * cutter.addendum_m
    if tip_diameter > MAX_SPUR_DIAMETER_M:
        raise InvalidDesign("module_m", f"{teeth} teeth of module {m * 1e3:.4g} mm make a gear "
                                        f"{tip_diameter:.4g} m across its tips, more than "
                                        f"{MAX_SPUR_DIAMETER_M:g} m")


def spur_gear(teeth: int, cutter: RackCutter, body: BodySpec | None = None,
              placements_per_pitch: int = 32) -> SpurGear:
    """Cut a spur gear of ``teeth`` teeth with ``cutter``.

    Raises
    ------
    InvalidDesign
        For a gear :func:`check_spur` refuses, or a bore whose hub would
        reach the roots.
    """
    check_spur(teeth, cutter)
    radius = teeth * cutter.module_m / 2.0
    samples = max(720, 36 * int(teeth))
    profile = cut_teeth(circle_curve(radius, samples), cutter, space_phase_m=cutter.pitch_m / 2.0,
                        placements_per_pitch=placements_per_pitch)
    outline = profile.section
    if body is not None and body.bore is not None:
        root = radius - cutter.dedendum_m
        if body.hub_radius_m > root:
            raise InvalidDesign("bore", f"the hub (radius {body.hub_radius_m * 1e3:.4g} mm: bore plus "
                                        f"wall) reaches past the root circle ({root * 1e3:.4g} mm); "
                                        f"use a smaller bore or thinner hub wall")
        outline = CrossSection.batch_boolean(
            [outline, CrossSection.circle(body.hub_radius_m, CIRCLE_SEGMENTS)], OpType.Add)
    reports = check_teeth(profile, single_contour(outline, "spur gear outline"))
    return SpurGear(teeth=int(teeth), cutter=cutter, profile=profile, outline=outline,
                    tooth_reports=reports, body_spec=body)


def write_spur(gear: SpurGear, out_dir, rack_teeth: int = 0, formats=DEFAULT_FORMATS) -> dict:
    """Write a spur gear (and its mating rack) into ``out_dir``; return its record.

    Parameters
    ----------
    gear : SpurGear
        Made with a body (:meth:`SpurGear.body`).
    out_dir : path-like
        An existing folder.
    rack_teeth : int
        Also write the mating rack of this many teeth (0: none), as thick
        as the gear.
    formats : str or iterable of str or FileFormat
        Of :data:`GEAR_FORMATS`: STL always; with STEP ``gear.step`` (and
        ``rack.step``), the B-rep solids of :func:`gears.cad.spur_solid` and
        :func:`gears.cad.rack_solid`, each held to its STL's volume; with
        DXF ``gear.dxf`` (layer ``gear``: the cut outline and the bore) and
        ``rack.dxf`` (layer ``rack``).

    Returns
    -------
    dict
        The record as written to ``gear.json`` (``schema`` first):
        :meth:`SpurGear.to_record` with the body's ``volume_m3`` and
        ``watertight``, and ``files`` (key to the path written); with more
        than STL, ``formats`` and ``part_files`` (:mod:`gears.cad_files`).

    Raises
    ------
    InvalidDesign
        On ``formats`` for one a gear writer does not write.
    GeometryError
        When a STEP solid cannot be built, or fails OCCT's checks or its
        STL's volume: nothing is written then.

    Notes
    -----
    Writes ``profile.csv`` (``x_mm,y_mm``, the closed outline), ``gear.stl``
    (millimetres), with a rack ``rack_profile.csv`` and ``rack.stl`` (in the
    rack's own frame: pitch line on ``y = 0``, teeth pointing to ``+y``, the
    first tooth centred on ``x = 0``), and last ``gear.json``, the record (schema :data:`SPUR_SCHEMA`).
    The files are written into a hidden folder beside ``out_dir``, which
    then replaces it whole (:func:`geomtools.outdir.staged_folder`): no file
    of :data:`SPUR_OUTPUT` this call did not write (the rack of an earlier
    run) survives, and the folder never holds a mix of two runs.
    """
    out = Path(out_dir)
    chosen = gear_formats(formats)
    # All the geometry first: a body the chamfer consumes is refused before
    # a file is written.
    outline = gear.outline_points()
    body = to_trimesh(gear.body())
    rack = gear.cutter.mating_rack_outline(rack_teeth) if rack_teeth else None
    rack_body = None if rack is None else to_trimesh(extrude(rack, 0.0, gear.body_spec.thickness_m))
    solids = {}
    if FileFormat.STEP in chosen:
        # Deferred: the B-rep kernel loads only when STEP is asked for.
        from gears.cad import rack_solid, spur_solid

        solids["gear"] = spur_solid(gear)
        if rack is not None:
            solids["rack"] = rack_solid(gear.cutter, rack_teeth, gear.body_spec.thickness_m)
    record = gear.to_record()
    with staged_folder(out, SPUR_OUTPUT) as build:
        write_outline_csv(outline, build / "profile.csv")
        report = write_stl(body, build / "gear.stl", unit="mm")
        files = {"profile": "profile.csv", "gear": "gear.stl"}
        volumes = {"gear": report.volume}
        record.update(volume_m3=report.volume, watertight=report.watertight)
        if rack is not None:
            write_outline_csv(rack, build / "rack_profile.csv")
            volumes["rack"] = write_stl(rack_body, build / "rack.stl", unit="mm").volume
            files.update(rack_profile="rack_profile.csv", rack="rack.stl")
        if wants_cad(chosen):
            record["formats"] = [f.value for f in chosen]
            record["part_files"] = _write_spur_cad(gear, rack_teeth if rack is not None else 0, chosen,
                                                   solids, volumes, build, files)
        # The paths the files will have once the folder is in place.
        record["files"] = {key: str(out / name) for key, name in files.items()}
        written = write_record(build / "gear.json", SPUR_SCHEMA, record)
    return written


def _write_spur_cad(gear: SpurGear, rack_teeth: int, formats: tuple, solids: dict, volumes: dict,
                    build: Path, files: dict) -> list[dict]:
    """The STLs' entries, and the STEP and DXF files asked for with theirs."""
    entries = [stl_entry(build / f"{name}.stl") for name in volumes]
    if FileFormat.STEP in formats:
        for name, (shape, deviation) in solids.items():
            entries.append(step_entry(shape, deviation, build / f"{name}.step",
                                      "spur gear" if name == "gear" else "rack", volumes[name]))
            files[f"{name}_step"] = f"{name}.step"
    if FileFormat.DXF in formats:
        from gears.cad import rack_dxf_layers, spur_dxf_layers

        entries.append(dxf_entry(spur_dxf_layers(gear), build / "gear.dxf"))
        files["gear_dxf"] = "gear.dxf"
        if rack_teeth:
            entries.append(dxf_entry(rack_dxf_layers(gear.cutter, rack_teeth), build / "rack.dxf"))
            files["rack_dxf"] = "rack.dxf"
    return entries
