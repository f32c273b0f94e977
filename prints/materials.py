"""Print materials: what a part is printed in, and the rules that follow.

A :class:`PrintMaterial` carries what the checks and the slicer need: the
process (fused filament or resin), the density of the printed solid, the
thinnest wall worth printing, the radial clearance of a printed fit, and the
printer profile (:mod:`prints.printers`) that slices it by default.

Values
------
- Densities are the makers' data-sheet values of the solid: PLA 1.24 g/cm^3,
  PETG 1.27 g/cm^3, Formlabs Tough 2000 1.11 g/cm^3 (the same figures
  :mod:`drag_inducers.materials` uses for the frame masses).
- FDM minimum wall: one extrusion line of the 0.4 mm nozzle.  A thinner wall
  gets no perimeter at all and the slicer drops it; :func:`prints.checks`
  also never goes below the nozzle of the printer actually used.
- Resin minimum wall: 0.4 mm, the smallest supported wall of Formlabs'
  design guide for its SLA printers (unsupported walls want more).
- Fit clearance, radial, per side: 0.2 mm for PLA and 0.25 mm for PETG
  (PETG oozes and swells more) are the usual FDM slip-fit values; 0.1 mm
  for Tough 2000, a close fit on a laser SLA printer.  These are starting
  points: tune them with a test print of the printer at hand.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass
from typing import Literal

from geomtools.errors import InvalidDesign

__all__ = ["MATERIALS", "PROCESSES", "PrintMaterial", "get_material"]

#: The two processes a material is printed by.
PROCESSES = ("fdm", "resin")


def _positive(field: str, value, what: str, unit: str) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or value <= 0:
        raise InvalidDesign(field, f"{what} must be a positive finite number, got {value!r} {unit}")


@dataclass(frozen=True)
class PrintMaterial:
    """A print material preset (SI units).

    Parameters
    ----------
    name : str
        Preset name (``"pla"``).
    process : {"fdm", "resin"}
        Fused filament or resin (SLA).
    density_kg_per_m3 : float, kg/m^3
        Density of the solid printed material.
    min_wall_m : float, m
        Thinnest wall the checks accept.
    fit_clearance_m : float, m
        Radial clearance (per side) of a printed part fitting over or into
        another: a socket over a rod, a gear bore over its shaft.
    printer : str
        Name of the printer profile (:data:`prints.printers.PRINTERS`) that
        slices this material unless the caller picks another.
    filament_type : str or None
        FDM only: PrusaSlicer's ``filament_type`` (``"PLA"``, ``"PETG"``).
    filament_diameter_m : float or None, m
        FDM only: filament diameter.
    nozzle_temperature_c, bed_temperature_c : float or None, deg C
        FDM only.
    exposure_time_s, initial_exposure_time_s : float or None, s
        Resin only: layer exposure and the first layers' exposure.

    Raises
    ------
    InvalidDesign
        For a process other than ``fdm``/``resin``, a length, density,
        temperature or time that is not a positive finite number, or a
        process-specific field given for the other process (or missing for
        its own).
    """

    name: str
    process: Literal["fdm", "resin"]
    density_kg_per_m3: float
    min_wall_m: float
    fit_clearance_m: float
    printer: str
    filament_type: str | None = None
    filament_diameter_m: float | None = None
    nozzle_temperature_c: float | None = None
    bed_temperature_c: float | None = None
    exposure_time_s: float | None = None
    initial_exposure_time_s: float | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.strip():
            raise InvalidDesign("material", f"a material needs a name, got {self.name!r}")
        if self.process not in PROCESSES:
            raise InvalidDesign("process", f"material {self.name!r}: process must be one of "
                                           f"{', '.join(PROCESSES)}, got {self.process!r}")
        _positive("density_kg_per_m3", self.density_kg_per_m3, f"material {self.name!r}: density", "kg/m^3")
        _positive("min_wall_m", self.min_wall_m, f"material {self.name!r}: minimum wall", "m")
        _positive("fit_clearance_m", self.fit_clearance_m, f"material {self.name!r}: fit clearance", "m")
        if self.fit_clearance_m >= 2e-3:
            raise InvalidDesign("fit_clearance_m", f"material {self.name!r}: fit clearance "
                                                   f"{self.fit_clearance_m * 1e3:g} mm is not a print "
                                                   f"clearance (expected well under 2 mm; is it in mm?)")
        if self.min_wall_m >= 5e-3:
            raise InvalidDesign("min_wall_m", f"material {self.name!r}: minimum wall "
                                              f"{self.min_wall_m * 1e3:g} mm is implausible "
                                              f"(expected under 5 mm; is it in mm?)")
        if not isinstance(self.printer, str) or not self.printer:
            raise InvalidDesign("printer", f"material {self.name!r}: printer must be a profile name, "
                                           f"got {self.printer!r}")
        own = _PROCESS_FIELDS[self.process]
        other = _PROCESS_FIELDS["resin" if self.process == "fdm" else "fdm"]
        for field in other:
            if getattr(self, field) is not None:
                raise InvalidDesign(field, f"material {self.name!r} is a {self.process} material but "
                                           f"sets {field} = {getattr(self, field)!r}, which belongs "
                                           f"to the other process")
        for field in own:
            value = getattr(self, field)
            if value is None:
                raise InvalidDesign(field, f"{self.process} material {self.name!r} needs {field}")
            if field == "filament_type":
                if not isinstance(value, str) or not value.isalnum():
                    raise InvalidDesign(field, f"material {self.name!r}: filament_type must be a "
                                               f"word such as PLA, got {value!r}")
            else:
                _positive(field, value, f"material {self.name!r}: {field}", "")

    @property
    def density_g_per_cm3(self) -> float:
        """Density in the slicer's unit, g/cm^3 (= g/ml)."""
        return self.density_kg_per_m3 / 1000.0

    def to_record(self) -> dict:
        """Plain data (SI, unit in the keys); unset process fields left out."""
        return {k: v for k, v in asdict(self).items() if v is not None}


#: Fields each process must set (and the other must leave unset).
_PROCESS_FIELDS = {
    "fdm": ("filament_type", "filament_diameter_m", "nozzle_temperature_c", "bed_temperature_c"),
    "resin": ("exposure_time_s", "initial_exposure_time_s"),
}

#: The presets (module notes give the sources of the values).
MATERIALS = {
    "pla": PrintMaterial("pla", "fdm", 1240.0, min_wall_m=0.4e-3, fit_clearance_m=0.2e-3,
                         printer="prusa-mk3s-like", filament_type="PLA", filament_diameter_m=1.75e-3,
                         nozzle_temperature_c=215.0, bed_temperature_c=60.0),
    "petg": PrintMaterial("petg", "fdm", 1270.0, min_wall_m=0.4e-3, fit_clearance_m=0.25e-3,
                          printer="prusa-mk3s-like", filament_type="PETG", filament_diameter_m=1.75e-3,
                          nozzle_temperature_c=240.0, bed_temperature_c=85.0),
    "tough-2000": PrintMaterial("tough-2000", "resin", 1110.0, min_wall_m=0.4e-3, fit_clearance_m=0.1e-3,
                                printer="sla-145-like", exposure_time_s=8.0, initial_exposure_time_s=35.0),
}


def get_material(name) -> PrintMaterial:
    """The preset called ``name`` (a :class:`PrintMaterial` is returned as is).

    Raises
    ------
    InvalidDesign
        Field ``"material"``, naming the presets there are.
    """
    return preset(MATERIALS, name, PrintMaterial, "material", "print material")


def preset(table: dict, name, kind: type, field: str, what: str):
    """``name`` looked up in ``table`` (case and spaces ignored); an instance of
    ``kind`` is returned as is.  Unknown names raise InvalidDesign on ``field``
    listing the choices."""
    if isinstance(name, kind):
        return name
    key = str(name).strip().lower()
    if key not in table:
        raise InvalidDesign(field, f"unknown {what} {name!r}; choose one of "
                                   f"{', '.join(sorted(table))}")
    return table[key]
