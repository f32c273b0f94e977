"""Printer profiles and the PrusaSlicer configuration written for each.

A :class:`PrinterProfile` is plain data (SI units): its bed, its layers and,
for a filament printer, nozzle and shells.  :meth:`PrinterProfile.slicer_config`
turns a profile and a :class:`~geomtools.materials.Material` into the text
of a PrusaSlicer ``.ini`` file (``key = value`` lines, PrusaSlicer's own
option names and units: millimetres, g/cm^3, percent), written in full so
that no PrusaSlicer default decides anything silently.  PrusaSlicer ignores
a key it does not know without a word; the test suite therefore checks that
every key written here comes back, with its value, in the configuration
PrusaSlicer prints at the end of the G-code.

Two profiles ship (:data:`PRINTERS`):

``prusa-mk3s-like``
    An FDM printer like the Original Prusa MK3S: 250 x 210 x 210 mm, 0.4 mm
    nozzle, 0.2 mm layers, two perimeters, 15 % gyroid infill, no support
    material (parts are laid flat, see :mod:`prints.orient`), the MK3S's
    machine limits and speeds so that the time estimate means something.
``sla-145-like``
    A masked-SLA resin printer with a 145 x 145 mm exposure area and 175 mm
    of height (the build volume of a Formlabs Form 2), 0.05 mm layers,
    sliced by PrusaSlicer's SLA mode (``printer_technology = SLA``,
    ``--export-sla``), which works headless in PrusaSlicer 2.5.0.  Supports
    and pad are on, as a resin print needs them; the part then stands
    :attr:`PrinterProfile.lift_m` above the plate.  Its time is PrusaSlicer's
    model of a tilting masked printer (exposure plus tilt per layer), not a
    laser printer's own estimate; the resin figure counts supports and pad.
"""

from __future__ import annotations

import numbers
import re
from dataclasses import dataclass, field
from typing import Literal

from geomtools.errors import InvalidDesign
from geomtools.materials import Material
from geomtools.validate import require_count, require_positive, require_preset

__all__ = ["PRINTERS", "PrinterProfile", "get_printer"]

#: Machine limits and speeds of an Original Prusa MK3S (normal mode), in
#: PrusaSlicer's units: mm/s, mm/s^2, mm/s jerk.  Used for the time estimate.
MK3S_MOTION = (
    ("machine_limits_usage", "time_estimate_only"),
    ("machine_max_acceleration_e", "5000"),
    ("machine_max_acceleration_extruding", "1250"),
    ("machine_max_acceleration_retracting", "1250"),
    ("machine_max_acceleration_travel", "1250"),
    ("machine_max_acceleration_x", "1000"),
    ("machine_max_acceleration_y", "1000"),
    ("machine_max_acceleration_z", "200"),
    ("machine_max_feedrate_e", "120"),
    ("machine_max_feedrate_x", "200"),
    ("machine_max_feedrate_y", "200"),
    ("machine_max_feedrate_z", "12"),
    ("machine_max_jerk_e", "1.5"),
    ("machine_max_jerk_x", "8"),
    ("machine_max_jerk_y", "8"),
    ("machine_max_jerk_z", "0.4"),
    ("perimeter_speed", "45"),
    ("external_perimeter_speed", "25"),
    ("small_perimeter_speed", "25"),
    ("infill_speed", "80"),
    ("solid_infill_speed", "80"),
    ("top_solid_infill_speed", "40"),
    ("gap_fill_speed", "40"),
    ("bridge_speed", "30"),
    ("first_layer_speed", "20"),
    ("travel_speed", "180"),
    ("retract_length", "0.8"),
    ("retract_speed", "35"),
)

_KEY = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class PrinterLimits:
    """What a printer profile's values may be: beyond these a value is a unit
    mistake (millimetres given as metres) or no printer."""

    #: Largest bed side or height, m.
    max_bed_m: float = 2.0
    #: Thickest layer, m.
    max_layer_height_m: float = 1e-3
    #: An FFF layer is at most this share of the nozzle diameter.
    max_layer_share_of_nozzle: float = 0.8
    #: Most perimeters or solid layers.
    max_shells: int = 100
    #: Pixels of an SLA mask across one side.
    min_display_pixels: int = 16
    max_display_pixels: int = 100_000


PRINTER_LIMITS = PrinterLimits()


def _sized(field: str, value, size: int, what: str) -> tuple:
    """``value`` as a tuple if it is a tuple or list of ``size`` items."""
    items = tuple(value) if isinstance(value, (tuple, list)) else ()
    if len(items) != size:
        raise InvalidDesign(field, f"{what}, got {value!r}")
    return items


def _mm(value_m: float) -> str:
    """A length in PrusaSlicer's unit, millimetres, without float noise."""
    return f"{value_m * 1e3:.6g}"


@dataclass(frozen=True)
class PrinterProfile:
    """A printer and the way it slices (SI units).

    Parameters
    ----------
    name : str
        Profile name (``"prusa-mk3s-like"``).
    technology : {"fff", "sla"}
        PrusaSlicer's printer technology: fused filament or resin.
    bed_size_m : (3,) float, m
        Printable x, y (the rectangular bed) and z (height).
    layer_height_m, first_layer_height_m : float, m
    nozzle_diameter_m : float or None, m
        FFF only.
    perimeters, top_solid_layers, bottom_solid_layers : int
        FFF shells.
    fill_density : float
        FFF infill share of the interior, in [0, 1].
    fill_pattern : str
        FFF infill pattern (PrusaSlicer's name).
    supports : bool
        FFF: support material; SLA: support tree and pad.
    display_pixels : (2,) int
        SLA only: pixels of the mask across x and y (its resolution).
    support_elevation_m, pad_thickness_m : float, m
        SLA with supports: the part's gap above the pad, and the pad.
    settings : tuple of (str, str)
        Further PrusaSlicer keys, verbatim (speeds, machine limits); none may
        repeat a key the fields above write.

    Raises
    ------
    InvalidDesign
        For a value out of range (quoted), a field of the other technology,
        or a setting that is not a PrusaSlicer key or repeats one.
    """

    name: str
    technology: Literal["fff", "sla"]
    bed_size_m: tuple[float, float, float]
    layer_height_m: float
    first_layer_height_m: float
    nozzle_diameter_m: float | None = None
    perimeters: int = 2
    top_solid_layers: int = 5
    bottom_solid_layers: int = 4
    fill_density: float = 0.15
    fill_pattern: str = "gyroid"
    supports: bool = False
    display_pixels: tuple[int, int] | None = None
    support_elevation_m: float = 5e-3
    pad_thickness_m: float = 2e-3
    settings: tuple[tuple[str, str], ...] = field(default=())

    def __post_init__(self):
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", self.name):
            raise InvalidDesign("printer", f"printer name must be letters, digits, '.', '_' or '-', "
                                           f"got {self.name!r}")
        if self.technology not in ("fff", "sla"):
            raise InvalidDesign("technology", f"printer {self.name!r}: technology must be 'fff' or "
                                              f"'sla', got {self.technology!r}")
        bed = _sized("bed_size_m", self.bed_size_m, 3,
                     f"printer {self.name!r}: bed_size_m must be (x, y, z) in metres")
        object.__setattr__(self, "bed_size_m", tuple(require_positive("bed_size_m", v, f"printer {self.name!r}: "
                                                                                       "bed size", "m")
                                                     for v in bed))
        if max(self.bed_size_m) > PRINTER_LIMITS.max_bed_m:
            raise InvalidDesign("bed_size_m", f"printer {self.name!r}: bed_size_m = "
                                              f"{tuple(self.bed_size_m)} is implausible for a bed in "
                                              f"metres (was it given in millimetres?)")
        for name in ("layer_height_m", "first_layer_height_m"):
            value = require_positive(name, getattr(self, name), f"printer {self.name!r}: {name}", "m")
            if value > PRINTER_LIMITS.max_layer_height_m:
                raise InvalidDesign(name, f"printer {self.name!r}: {name} = {value * 1e3:g} mm is not a "
                                          f"layer height (is it in mm?)")
        if self.technology == "fff":
            nozzle = require_positive("nozzle_diameter_m", self.nozzle_diameter_m,
                                      f"FFF printer {self.name!r}: nozzle diameter", "m")
            share = PRINTER_LIMITS.max_layer_share_of_nozzle
            if max(self.layer_height_m, self.first_layer_height_m) > share * nozzle:
                raise InvalidDesign("layer_height_m", f"printer {self.name!r}: layers of "
                                                      f"{self.layer_height_m * 1e3:g} mm (first "
                                                      f"{self.first_layer_height_m * 1e3:g} mm) exceed "
                                                      f"{share * 100:g} % of the {nozzle * 1e3:g} mm nozzle")
            if self.display_pixels is not None:
                raise InvalidDesign("display_pixels", f"FFF printer {self.name!r} has no mask display")
        else:
            if self.nozzle_diameter_m is not None:
                raise InvalidDesign("nozzle_diameter_m", f"SLA printer {self.name!r} has no nozzle, got "
                                                         f"nozzle_diameter_m = {self.nozzle_diameter_m!r}")
            pixels = _sized("display_pixels", self.display_pixels, 2,
                            f"SLA printer {self.name!r} needs display_pixels (x, y)")
            object.__setattr__(self, "display_pixels",
                               tuple(require_count("display_pixels", v, f"printer {self.name!r}: display pixels",
                                                   PRINTER_LIMITS.min_display_pixels,
                                                   PRINTER_LIMITS.max_display_pixels) for v in pixels))
            for name in ("support_elevation_m", "pad_thickness_m"):
                require_positive(name, getattr(self, name), f"printer {self.name!r}: {name}", "m")
        for name in ("perimeters", "top_solid_layers", "bottom_solid_layers"):
            require_count(name, getattr(self, name), f"printer {self.name!r}: {name}", 0,
                          PRINTER_LIMITS.max_shells)
        density = self.fill_density
        if isinstance(density, bool) or not isinstance(density, numbers.Real) or not 0.0 <= density <= 1.0:
            raise InvalidDesign("fill_density", f"printer {self.name!r}: fill_density is a share in "
                                                f"[0, 1], got {density!r}")
        if not isinstance(self.supports, bool):
            raise InvalidDesign("supports", f"printer {self.name!r}: supports must be True or False, "
                                            f"got {self.supports!r}")
        object.__setattr__(self, "settings", tuple((str(k), str(v)) for k, v in self.settings))
        own = {key for key, _ in self._typed_settings(None)}
        seen = set()
        for key, value in self.settings:
            if not _KEY.match(key) or "\n" in value:
                raise InvalidDesign("settings", f"printer {self.name!r}: {key!r} = {value!r} is not a "
                                                f"PrusaSlicer key = value setting")
            if key in own or key in seen:
                raise InvalidDesign("settings", f"printer {self.name!r}: setting {key!r} is given twice "
                                                f"(the profile's fields already write it)" if key in own
                                                else f"printer {self.name!r}: setting {key!r} repeats")
            seen.add(key)

    # -- geometry ------------------------------------------------------------
    @property
    def lift_m(self) -> float:
        """Height under the part's lowest point when printed: the SLA support
        elevation and pad when supports are on, else 0."""
        if self.technology == "sla" and self.supports:
            return self.support_elevation_m + self.pad_thickness_m
        return 0.0

    @property
    def bed_centre_m(self) -> tuple[float, float]:
        return (self.bed_size_m[0] / 2.0, self.bed_size_m[1] / 2.0)

    def bed_problems(self, extents_m) -> list[str]:
        """Why a part of bounding-box ``extents_m`` ((3,) m, as it lies on the
        bed) does not fit this printer; empty if it fits.

        The footprint may also fit turned by 90 degrees (the caller then
        turns it, see :func:`prints.orient.place_on_bed`).
        """
        x, y, z = (float(v) for v in extents_m)
        bx, by, bz = self.bed_size_m
        problems = []
        if not ((x <= bx and y <= by) or (y <= bx and x <= by)):
            problems.append(f"footprint {x * 1e3:.1f} x {y * 1e3:.1f} mm does not fit the "
                            f"{bx * 1e3:.0f} x {by * 1e3:.0f} mm bed of {self.name} in either direction")
        if z + self.lift_m > bz:
            lift = f" plus {self.lift_m * 1e3:.0f} mm of supports" if self.lift_m else ""
            problems.append(f"height {z * 1e3:.1f} mm{lift} exceeds the {bz * 1e3:.0f} mm build height "
                            f"of {self.name}")
        return problems

    # -- the slicer ----------------------------------------------------------
    def check_material(self, material: Material) -> None:
        """Raise :class:`InvalidDesign` unless this printer prints ``material``'s process."""
        if material.process.technology != self.technology:
            raise InvalidDesign("printer", f"material {material.name!r} is a {material.process} material; "
                                           f"printer {self.name!r} is {self.technology.upper()}: choose "
                                           f"an {material.process.technology.upper()} printer profile (or "
                                           f"the material's own, {material.printer!r})")

    def _typed_settings(self, material: Material | None) -> list[tuple[str, str]]:
        """The keys the typed fields write (values need ``material``; with
        None only the key names are meaningful)."""
        bx, by, bz = self.bed_size_m
        common = [
            ("bed_shape", f"0x0,{_mm(bx)}x0,{_mm(bx)}x{_mm(by)},0x{_mm(by)}"),
            ("max_print_height", _mm(bz)),
            ("layer_height", _mm(self.layer_height_m)),
        ]
        m = material
        if self.technology == "fff":
            return [("printer_technology", "FFF"), *common,
                    ("first_layer_height", _mm(self.first_layer_height_m)),
                    ("nozzle_diameter", _mm(self.nozzle_diameter_m)),
                    ("gcode_flavor", "marlin2"),
                    ("perimeters", str(self.perimeters)),
                    ("top_solid_layers", str(self.top_solid_layers)),
                    ("bottom_solid_layers", str(self.bottom_solid_layers)),
                    ("fill_density", f"{self.fill_density * 100:.6g}%"),
                    ("fill_pattern", self.fill_pattern),
                    ("support_material", "1" if self.supports else "0"),
                    ("skirts", "1"),
                    ("filament_type", m.filament_type if m else ""),
                    ("filament_diameter", _mm(m.filament_diameter_m) if m else ""),
                    ("filament_density", f"{m.density_g_per_cm3:.6g}" if m else ""),
                    ("temperature", f"{m.nozzle_temperature_c:.6g}" if m else ""),
                    ("first_layer_temperature", f"{m.nozzle_temperature_c:.6g}" if m else ""),
                    ("bed_temperature", f"{m.bed_temperature_c:.6g}" if m else ""),
                    ("first_layer_bed_temperature", f"{m.bed_temperature_c:.6g}" if m else "")]
        px, py = self.display_pixels
        return [("printer_technology", "SLA"), *common,
                ("display_width", _mm(bx)),
                ("display_height", _mm(by)),
                ("display_pixels_x", str(px)),
                ("display_pixels_y", str(py)),
                ("display_orientation", "landscape"),
                ("initial_layer_height", _mm(self.first_layer_height_m)),
                ("supports_enable", "1" if self.supports else "0"),
                ("pad_enable", "1" if self.supports else "0"),
                ("support_object_elevation", _mm(self.support_elevation_m)),
                ("pad_wall_thickness", _mm(self.pad_thickness_m)),
                ("material_density", f"{m.density_g_per_cm3:.6g}" if m else ""),
                ("exposure_time", f"{m.exposure_time_s:.6g}" if m else ""),
                ("initial_exposure_time", f"{m.initial_exposure_time_s:.6g}" if m else "")]

    def slicer_settings(self, material: Material) -> list[tuple[str, str]]:
        """Every ``(key, value)`` written for ``material`` on this printer."""
        self.check_material(material)
        return self._typed_settings(material) + list(self.settings)

    def slicer_config(self, material: Material) -> str:
        """Text of the PrusaSlicer ``.ini`` that slices ``material`` on this printer.

        Raises
        ------
        InvalidDesign
            When the printer does not print the material's process.
        """
        lines = ["# PrusaSlicer configuration written by aerotail's prints package",
                 f"# printer profile {self.name} ({self.technology.upper()}), material {material.name}",
                 "# lengths in mm, densities in g/cm^3, speeds in mm/s (PrusaSlicer's units)"]
        lines += [f"{key} = {value}" for key, value in self.slicer_settings(material)]
        return "\n".join(lines) + "\n"

    def to_record(self) -> dict:
        """Plain data: SI with the unit in each key, and the bed in mm."""
        record = {
            "name": self.name,
            "technology": self.technology,
            "bed_size_m": list(self.bed_size_m),
            "bed_size_mm": [round(v * 1e3, 6) for v in self.bed_size_m],
            "layer_height_m": self.layer_height_m,
            "first_layer_height_m": self.first_layer_height_m,
            "supports": self.supports,
        }
        if self.technology == "fff":
            record.update(nozzle_diameter_m=self.nozzle_diameter_m, perimeters=self.perimeters,
                          top_solid_layers=self.top_solid_layers, bottom_solid_layers=self.bottom_solid_layers,
                          fill_density=self.fill_density, fill_pattern=self.fill_pattern)
        else:
            record.update(display_pixels=list(self.display_pixels), lift_m=self.lift_m)
        return record


#: The shipped profiles (module notes).
PRINTERS = {
    "prusa-mk3s-like": PrinterProfile(
        "prusa-mk3s-like", "fff", bed_size_m=(0.25, 0.21, 0.21), layer_height_m=0.2e-3,
        first_layer_height_m=0.2e-3, nozzle_diameter_m=0.4e-3, settings=MK3S_MOTION),
    "sla-145-like": PrinterProfile(
        "sla-145-like", "sla", bed_size_m=(0.145, 0.145, 0.175), layer_height_m=0.05e-3,
        first_layer_height_m=0.05e-3, supports=True, display_pixels=(1450, 1450)),
}


def get_printer(name) -> PrinterProfile:
    """The profile called ``name`` (a :class:`PrinterProfile` is returned as is).

    Raises
    ------
    InvalidDesign
        Field ``"printer"``, naming the profiles there are.
    """
    if isinstance(name, PrinterProfile):
        return name
    return require_preset("printer", PRINTERS, name, "printer profile")
