"""The checked study: what a study file says, as the objects the stages use.

:mod:`aerotail.studyfile` reads a study file into a :class:`StudySpec`; the
spec holds resolved objects (the frame limits, the print
:class:`~geomtools.materials.Material`, the enums of its choices), so no
stage looks a name up again.  :meth:`StudySpec.to_record` is the plain data
of ``study.json``'s ``study.inputs`` and of the stages' content hashes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from design_search.di_search import DISearch
from geomtools.units import UnitError, parse_quantity
from drag_inducers.optimise import FrameLimits
from drag_inducers.ranking.rows import DEFAULT_METRIC
from gears.body import BodySpec, Bore
from gears.pair import GearPairDesign
from gears.requirements import JumpRequirements
from gears.tables import read_ratio_table
from geomtools.errors import InvalidDesign
from geomtools.formats import DEFAULT_FORMATS, FileFormat, parse_formats
from geomtools.materials import Material, get_material
from prints.manifest import PRINT_FORMATS

__all__ = ["LIMIT_FIELDS", "CfdMode", "CfdSettings", "DesignEntry", "Executor", "GearSettings", "Operating",
           "PrintSettings", "SearchSettings", "StudySpec", "limits_record"]

#: The fields of :class:`~drag_inducers.optimise.FrameLimits` a study file sets.
LIMIT_FIELDS = ("frame_length_m", "max_width_m", "max_reach_m", "min_rim_m", "max_ribs")


def limits_record(limits: FrameLimits) -> dict:
    """The study's frame limits as ``study.json`` writes them."""
    return {name: getattr(limits, name) for name in LIMIT_FIELDS}


class CfdMode(StrEnum):
    """Which cases ``[cfd] mode`` asks for."""

    #: The uniform-flow (tunnel) case of each design: its C_d.
    UNIFORM = "uniform"
    #: Each design's tail spinning in still air: its CFD torque.
    TAIL = "tail"
    #: Both kinds.
    BOTH = "both"

    @property
    def uniform(self) -> bool:
        return self in (CfdMode.UNIFORM, CfdMode.BOTH)

    @property
    def tails(self) -> bool:
        return self in (CfdMode.TAIL, CfdMode.BOTH)


class Executor(StrEnum):
    """Where ``[cfd] executor`` runs the cases."""

    #: Here, one after the other.
    LOCAL = "local"
    #: On Slurm, one job array per kind, read back on a later run of the study.
    SLURM = "slurm"


@dataclass(frozen=True)
class DesignEntry:
    """One drag-inducer design of a study (SI units)."""

    name: str
    ribs: int
    film: str
    arch: str = "short"
    style: int = 1
    rim_m: float | None = None

    def to_record(self) -> dict:
        return {"name": self.name, "ribs": self.ribs, "film": self.film, "arch": self.arch,
                "style": self.style, "rim_m": self.rim_m}


@dataclass(frozen=True)
class Operating:
    speed_m_per_s: float = 16.0
    omega_rad_per_s: float = 150.0
    tail_radius_m: float = 0.05
    pendulum_moment_Nm: float | None = None
    metric: str = DEFAULT_METRIC


@dataclass(frozen=True)
class CfdSettings:
    run: bool = True
    preset: str = "ci"
    n_procs: int = 2
    settings: tuple[tuple[str, Any], ...] = ()
    supplied_cd: tuple[tuple[str, float], ...] = ()
    executor: Executor = Executor.LOCAL
    mode: CfdMode = CfdMode.UNIFORM
    partition: str | None = None
    max_parallel: int | None = None
    time_limit_s: float = 3600.0

    def __post_init__(self):
        # Text names the same choice (a replace(..., mode="tail")); anything else is refused.
        object.__setattr__(self, "mode", CfdMode(self.mode))
        object.__setattr__(self, "executor", Executor(self.executor))

    def to_record(self) -> dict:
        return {"run": self.run, "preset": self.preset, "np": self.n_procs, "set": dict(self.settings),
                "cd": dict(self.supplied_cd), "executor": self.executor, "mode": self.mode,
                "partition": self.partition, "max_parallel": self.max_parallel,
                "time_limit_s": self.time_limit_s}


def _bore_length(text: str) -> float:
    try:
        return parse_quantity(text, "length", "mm")
    except UnitError as exc:
        raise InvalidDesign("bore", str(exc)) from None


@dataclass(frozen=True)
class GearSettings:
    """``gears build`` parameters, SI; exactly one ratio source is set."""

    centre_distance_m: float = 0.03
    teeth: int = 20
    pressure_angle_rad: float = math.radians(14.5)
    thickness_m: float = 0.006
    bore: str = "hex:5.5mm"
    g0: float | None = 1.96
    slope_per_rad: float | None = 0.306
    eccentricity: float | None = None
    ratio_table: str | None = None
    expression: str | None = None
    backlash_m: float = 0.1e-3
    #: The leg's jump (``gears design``'s requirements): its spring loads the
    #: teeth (the strength check) and drives the simulated stroke.
    body_mass_kg: float = 0.1
    jump_height_m: float = 1.0
    stroke_m: float = 0.2
    #: Search transmission and teeth together (``aerotail gears search``:
    #: margin, turn, centre distance up to ``centre_distance``, teeth,
    #: pressure angle, addendum, hub wall, face width up to ``thickness``)
    #: and build its best pair instead of the one these settings give.
    choose: bool = False
    #: Trials of that search.
    trials: int = 30

    def to_record(self) -> dict:
        return dict(vars(self))

    def bore_spec(self) -> Bore:
        """The bore of both gears."""
        return Bore.parse(self.bore, _bore_length)

    def pair_design(self) -> GearPairDesign:
        """The :class:`gears.pair.GearPairDesign` of these settings (reads a ratio table)."""
        table = None
        if self.ratio_table is not None:
            theta, ratio = read_ratio_table(self.ratio_table)
            table = (tuple(theta), tuple(ratio))
        return GearPairDesign(
            centre_distance_m=self.centre_distance_m, teeth=self.teeth,
            pressure_angle_rad=self.pressure_angle_rad, body=BodySpec(self.thickness_m, self.bore_spec()),
            g0=self.g0, slope_per_rad=self.slope_per_rad, eccentricity=self.eccentricity,
            ratio_table=table, expression=self.expression, backlash_m=self.backlash_m)

    def jump(self) -> JumpRequirements:
        """The leg's jump."""
        return JumpRequirements(self.body_mass_kg, self.jump_height_m, self.stroke_m)


@dataclass(frozen=True)
class PrintSettings:
    material: Material = field(default_factory=lambda: get_material("pla"))
    slice: bool = True
    run: bool = True
    #: The leg's spur pinion and rack, printed beside the gear pair when set.
    pinion_teeth: int | None = None
    pinion_module_m: float | None = None
    rack_teeth: int | None = None
    #: The files of every part (:data:`prints.manifest.PRINT_FORMATS`): STL always.
    formats: tuple[FileFormat, ...] = DEFAULT_FORMATS

    def __post_init__(self):
        object.__setattr__(self, "material", get_material(self.material))
        object.__setattr__(self, "formats", parse_formats(self.formats, PRINT_FORMATS))

    def to_record(self) -> dict:
        return {"material": self.material.name, "slice": self.slice, "run": self.run,
                "formats": [f.value for f in self.formats],
                "pinion_teeth": self.pinion_teeth, "pinion_module_m": self.pinion_module_m,
                "rack_teeth": self.rack_teeth}


@dataclass(frozen=True)
class SearchSettings:
    """The study's design search of the drag inducer (``[search]``, ``aerotail di search``)."""

    search: DISearch
    trials: int = 40
    confirm: bool = True

    def to_record(self) -> dict:
        return {"trials": self.trials, "confirm": self.confirm, "search": self.search.signature()}


@dataclass(frozen=True)
class StudySpec:
    """A whole study, checked (see :mod:`aerotail.studyfile` for the file format)."""

    name: str
    source: str
    limits: FrameLimits
    rig_designs: bool
    designs: tuple[DesignEntry, ...]
    operating: Operating
    cfd: CfdSettings
    measured_Nm: tuple[tuple[str, float], ...]
    gears: GearSettings | None
    prints: PrintSettings
    search: SearchSettings | None = None
    raw: dict = field(repr=False, default_factory=dict)

    def to_record(self) -> dict:
        """Plain data for ``study.json`` and the content hashes."""
        return {
            "name": self.name,
            "source": self.source,
            "limits": limits_record(self.limits),
            "rig_designs": self.rig_designs,
            "designs": [d.to_record() for d in self.designs],
            "operating": vars(self.operating).copy(),
            "cfd": self.cfd.to_record(),
            "measured_torques_Nm": dict(self.measured_Nm),
            "gears": None if self.gears is None else self.gears.to_record(),
            "prints": self.prints.to_record(),
            "search": None if self.search is None else self.search.to_record(),
        }
