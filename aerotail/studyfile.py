"""Study files: a TOML description of a whole study, read and checked.

A study file has these tables; everything but at least one design is
optional.  Quantities are strings with a unit (``"12cm"``, ``"150rad/s"``);
a bare number is SI (metres, rad/s, N m, ...).  Unknown keys are refused so
that a misspelt key never silently falls back to a default::

    name = "my balancer"          # shown in the report
    rig_designs = true            # include the ten rig designs a.1 .. e.2

    [limits]                      # the frame optimisation (published values)
    frame_length = "12cm"
    max_width = "5cm"
    max_reach = "5cm"
    min_rim = "2mm"
    max_ribs = 8

    [operating]
    speed = "16m/s"               # CFD free stream
    omega = "150rad/s"            # tail speed for the torque models
    tail_radius = "5cm"
    pendulum_moment = "48mNm"     # optional: balancing angle
    metric = "tau_amv"            # rank by tau_point, tau_distributed, tau_amv or tau_cfd

    [[design]]                    # any number of single designs
    name = "wide-dome"
    ribs = 3
    film = "dome"                 # dome, flat or semi-cylinder (n = 2 only)
    arch = "short"                # semi-cylinder: arches on the short or long edges
    style = 1                     # 1 between ribs, 2 along a rib
    rim = "1.8cm"                 # optional: else the optimal rim for that rib count

    [[family]]                    # any number of sweeps: every combination
    name = "sweep"
    ribs = [2, 3, 4]
    films = ["dome", "flat"]
    arches = ["short"]
    styles = [1, 2]

    [cfd]
    run = true                    # run the cases when OpenFOAM is installed
    mode = "uniform"              # "uniform" (the tunnel), "tail" (the tail spinning
                                  # in still air, at [operating] omega) or "both"
    executor = "local"            # or "slurm": one job array, read back on a later run
    partition = "debug"           # slurm only (optional), with max_parallel and time
    preset = "ci"
    np = 2
    set = { max_iterations = 600 }
    cd = { "wide-dome" = 1.41 }   # C_d to use when the CFD does not run

    [measured]                    # measured torques, for C_dE and model errors
    torques = { "a.1" = "24.98mNm" }

    [gears]                       # the leg's gear pair (gears build options)
    g0 = 1.96
    slope = "0.306/rad"
    centre_distance = "3cm"
    teeth = 20
    pressure_angle = "14.5deg"
    thickness = "6mm"
    bore = "hex:5.5mm"
    body_mass = "100g"            # the leg's jump: its spring loads the teeth and
    jump_height = "1m"            # drives the simulated stroke (ideal and as cut)
    stroke = "0.2m"
    choose = false                # true: search transmission and teeth together
    trials = 30                   # (aerotail gears search, within centre_distance,
                                  # thickness and bore); build the best

    [prints]
    material = "pla"              # pla, petg, abs or tough-2000 (any case)
    slice = true
    formats = ["stl"]             # beside each STL: "step" (solids), "dxf" (outlines), "3mf"
    pinion = { teeth = 12, module = "1.5mm", rack_teeth = 20 }   # optional

    [search]                      # a CFD-in-the-loop search of the DI (aerotail di search),
    trials = 40                   # under [limits], at [operating] omega; in search/
    fidelity = "cfd"              # "cfd" (tail cases) or "model" (instant, catalogue C_d)
    preset = "ci"                 # the tail cases' mesh (default: [cfd] preset)
    set = { max_iterations = 600 }
    vary = { n_ribs = "2:5", rim_m = "5mm:20mm", film = ["dome", "flat"], style = [2] }
    objectives = "torque"         # or "torque,mass" (a Pareto front)
    screen = "none"               # "model": prune the lower half by the model torque
    seed = 1
    confirm = true                # the best against a.2, finer and with the other model
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from pathlib import Path
from typing import Any

from aerotail.study_spec import (CfdMode, CfdSettings, DesignEntry, Executor, GearSettings, Operating,
                                 PrintSettings, SearchSettings, StudySpec)
from design_search.di_search import DISearch, Fidelity, Screen
from design_search.di_space import CHOICES, DEFAULT_RANGES, VARIABLES, DISpace, read_variable
from design_search.optimiser import Sampler
from geomtools.units import KINDS, UnitError, parse_quantity
from cfd_cases.slurm import TIME_LIMIT_RANGE_S, format_time_limit
from cfd_cases.spec import preset as make_preset
from drag_inducers.films import Arch, FilmKind
from drag_inducers.optimise import FrameLimits
from drag_inducers.parts import TailDesign
from drag_inducers.ranking.rows import CFD_METRIC, DEFAULT_METRIC, RANK_METRICS
from drag_inducers.rig import RIG_TORQUE_NM
from gears.limits import MAX_RACK_TEETH, MAX_SPUR_TEETH, MAX_TEETH, MIN_SPUR_TEETH
from geomtools.errors import AerotailError, InvalidDesign
from geomtools.files import FileRefused, read_regular_file
from geomtools.formats import parse_formats
from geomtools.validate import MAX_CD
from geomtools.materials import get_material
from prints.manifest import PRINT_FORMATS

__all__ = ["StudyFileError", "default_study", "load_study", "parse_study"]

NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
FILMS = tuple(sorted(kind.value for kind in FilmKind))
ARCHES = tuple(arch.value for arch in Arch)
MAX_DESIGNS = 200
#: The longest study file read, bytes: a study of :data:`MAX_DESIGNS` designs
#: written out one table each takes some 20 kB.
MAX_STUDY_BYTES = 1_000_000
#: What ``[cfd] mode`` may say: the uniform-flow (tunnel) cases, the tail
#: cases (each design's tail spinning in still air), or both.
CFD_MODES = tuple(mode.value for mode in CfdMode)


class StudyFileError(AerotailError, ValueError):
    """A study file that cannot be used; the message names the file and key."""


# --------------------------------------------------------------------------
# Reading


class _Reader:
    """Takes keys out of one table, checking each; leftovers are refused."""

    def __init__(self, source: str, path: str, table: Any):
        self.source = source
        self.path = path
        if not isinstance(table, dict):
            raise self.error(f"must be a table, got {_shown(table)}")
        self.table = dict(table)

    def error(self, message: str, key: str | None = None) -> StudyFileError:
        where = self.path + (f".{key}" if key else "")
        return StudyFileError(f"{self.source}: [{where}] {message}" if where else
                              f"{self.source}: {message}")

    def done(self) -> None:
        if self.table:
            raise self.error(f"unknown key {sorted(self.table)[0]!r}")

    def take(self, key: str, default: Any = None) -> Any:
        return self.table.pop(key, default)

    def quantity(self, key: str, kind: str, default: Any = None, positive: bool = True,
                 allow_none: bool = False) -> float | None:
        value = self.take(key, default)
        if value is None:
            if allow_none:
                return None
            raise self.error("is required", key)
        if isinstance(value, bool):
            raise self.error(f"expected a {kind} such as '12cm', got {_shown(value)}", key)
        if isinstance(value, (int, float)):
            number = float(value)
        elif isinstance(value, str):
            try:
                number = parse_quantity(value, kind, KINDS[kind].si_unit)
            except UnitError as exc:
                raise self.error(str(exc), key) from None
            except (ValueError, TypeError, OverflowError):
                raise self.error(f"expected a {kind}, got {_shown(value)}", key) from None
        else:
            raise self.error(f"expected a {kind}, got {_shown(value)}", key)
        if not math.isfinite(number):
            raise self.error(f"must be finite, got {_shown(value)}", key)
        if positive and number <= 0.0:
            raise self.error(f"must be positive, got {_shown(value)}", key)
        return number

    def integer(self, key: str, default: Any = None, low: int = 1, high: int = 10**6) -> int:
        value = self.take(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"expected a whole number, got {_shown(value)}", key)
        if not low <= value <= high:
            raise self.error(f"must be between {low} and {high}, got {value}", key)
        return value

    def flag(self, key: str, default: bool) -> bool:
        value = self.take(key, default)
        if not isinstance(value, bool):
            raise self.error(f"expected true or false, got {_shown(value)}", key)
        return value

    def text(self, key: str, default: Any = None, choices: tuple[str, ...] | None = None,
             allow_none: bool = False) -> str | None:
        value = self.take(key, default)
        if value is None and allow_none:
            return None
        if not isinstance(value, str):
            raise self.error(f"expected text, got {_shown(value)}", key)
        if choices is not None and value not in choices:
            raise self.error(f"must be one of {', '.join(choices)}, got {value!r}", key)
        if len(value) > 2000:
            raise self.error("is longer than 2000 characters", key)
        return value

    def name(self, key: str, default: Any = None) -> str:
        value = self.text(key, default)
        if not NAME_PATTERN.match(value):
            raise self.error(f"must be 1 to 64 letters, digits, '.', '_' or '-' (starting with a "
                             f"letter or digit), got {value!r}", key)
        return value

    def table_of(self, key: str) -> "_Reader":
        return _Reader(self.source, f"{self.path}.{key}" if self.path else key, self.take(key, {}))

    def list_of(self, key: str, kind: type, default: list) -> list:
        value = self.take(key, default)
        if not isinstance(value, list) or not value:
            raise self.error(f"expected a non-empty list, got {_shown(value)}", key)
        for item in value:
            if isinstance(item, bool) or not isinstance(item, kind):
                raise self.error(f"list items must be {kind.__name__}, got {_shown(item)}", key)
        if len(value) > 50:
            raise self.error(f"lists hold at most 50 items, got {len(value)}", key)
        return value


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_LIMIT_KEYS = {
    "frame_length": ("frame_length_m", "length", "12cm"),
    "max_width": ("max_width_m", "length", "5cm"),
    "max_reach": ("max_reach_m", "length", "5cm"),
    "min_rim": ("min_rim_m", "length", "2mm"),
}


def _limits(reader: _Reader) -> FrameLimits:
    out = {}
    for key, (field_name, kind, default) in _LIMIT_KEYS.items():
        out[field_name] = reader.quantity(key, kind, default)
    out["max_ribs"] = reader.integer("max_ribs", 8, low=2, high=12)
    reader.done()
    try:
        return FrameLimits(**out)
    except InvalidDesign as exc:
        raise reader.error(str(exc)) from None


def _design(reader: _Reader) -> DesignEntry:
    entry = DesignEntry(
        name=reader.name("name"),
        ribs=reader.integer("ribs", None, low=2, high=12),
        film=reader.text("film", None, FILMS),
        arch=reader.text("arch", "short", ARCHES),
        style=reader.integer("style", 1, low=1, high=2),
        rim_m=reader.quantity("rim", "length", None, allow_none=True),
    )
    reader.done()
    return entry


def _family(reader: _Reader) -> list[DesignEntry]:
    prefix = reader.name("name", "family")
    ribs = reader.list_of("ribs", int, [2])
    films = reader.list_of("films", str, [FilmKind.DOME.value])
    arches = reader.list_of("arches", str, ["short"])
    styles = reader.list_of("styles", int, [1, 2])
    reader.done()
    for value in ribs:
        if not 2 <= value <= 12:
            raise reader.error(f"rib counts must be between 2 and 12, got {value}", "ribs")
    for value in films:
        if value not in FILMS:
            raise reader.error(f"films must be among {', '.join(FILMS)}, got {value!r}", "films")
    for value in arches:
        if value not in ARCHES:
            raise reader.error(f"arches must be among {', '.join(ARCHES)}, got {value!r}", "arches")
    for value in styles:
        if value not in (1, 2):
            raise reader.error(f"styles must be 1 or 2, got {value}", "styles")
    entries = []
    for n, film, arch, style in itertools.product(sorted(set(ribs)), dict.fromkeys(films),
                                                 dict.fromkeys(arches), sorted(set(styles))):
        if film == FilmKind.SEMI_CYLINDER and n != 2:
            continue  # the semi-cylinder needs the two-rib frame
        if film != FilmKind.SEMI_CYLINDER and arch != arches[0]:
            continue  # the arch only matters for semi-cylinders
        suffix = f"-{arch}" if film == FilmKind.SEMI_CYLINDER else ""
        entries.append(DesignEntry(f"{prefix}-n{n}-{film}{suffix}-s{style}", n, film, arch, style))
    if not entries:
        raise reader.error("this family has no valid combination (a semi-cylinder film needs "
                           "two ribs)")
    return entries


#: The keys of ``[gears]`` that give the pair its ratio: a linear one needs
#: ``g0`` and ``slope`` together (as ``gears build --g0 --slope``).
RATIO_KEYS = ("g0", "slope", "ellipse", "ratio_table", "expression")


def _gears(reader: _Reader) -> GearSettings:
    # An explicit [gears] table names its ratio (no published ratio unseen).
    given = [key for key in RATIO_KEYS if key in reader.table]
    sources = sorted({"slope" if key == "g0" else key for key in given}, key=RATIO_KEYS.index)
    if not sources:
        raise reader.error("names no ratio source: give g0 with slope, ellipse, ratio_table or "
                           "expression (as gears build does)")
    if len(sources) > 1:
        raise reader.error(f"give one ratio source, got {', '.join(given)}")
    source = sources[0]
    if source == "slope" and not {"g0", "slope"} <= set(given):
        missing = "slope" if "g0" in given else "g0"
        raise reader.error(f"a linear ratio needs both g0 and slope; {missing} is missing", missing)
    settings = GearSettings(
        centre_distance_m=reader.quantity("centre_distance", "length", "3cm"),
        teeth=reader.integer("teeth", 20, low=1, high=MAX_TEETH),
        pressure_angle_rad=reader.quantity("pressure_angle", "angle", "14.5deg"),
        thickness_m=reader.quantity("thickness", "length", "6mm"),
        bore=reader.text("bore", "hex:5.5mm"),
        g0=reader.quantity("g0", "dimensionless") if source == "slope" else None,
        slope_per_rad=reader.quantity("slope", "per_angle", positive=False)
        if source == "slope" else None,
        eccentricity=reader.quantity("ellipse", "dimensionless", None, positive=False)
        if source == "ellipse" else None,
        ratio_table=reader.text("ratio_table") if source == "ratio_table" else None,
        expression=reader.text("expression") if source == "expression" else None,
        backlash_m=reader.quantity("backlash", "length", "0.1mm", positive=False),
        body_mass_kg=reader.quantity("body_mass", "mass", "100g"),
        jump_height_m=reader.quantity("jump_height", "length", "1m"),
        stroke_m=reader.quantity("stroke", "length", "0.2m"),
        choose=reader.flag("choose", False),
        trials=reader.integer("trials", 30, low=1, high=MAX_GEAR_TRIALS),
    )
    reader.done()
    return settings


#: The most trials a study's gear search may ask for.
MAX_GEAR_TRIALS = 1000


def _check_gears(reader: _Reader, settings: GearSettings) -> None:
    try:
        settings.pair_design()
        settings.jump()
    except InvalidDesign as exc:
        raise reader.error(str(exc)) from None


def parse_study(data: Any, source: str = "study file", base_dir: Path | None = None) -> StudySpec:
    """Check the parsed contents of a study file (a dict) and make a :class:`StudySpec`.

    Raises
    ------
    StudyFileError
        For anything the file format does not allow; the message names the
        table and key.
    """
    top = _Reader(source, "", data)
    name = top.text("name", "study")
    if not 1 <= len(name) <= 200:
        raise top.error("name must be 1 to 200 characters")
    rig = top.flag("rig_designs", False)
    limits = _limits(top.table_of("limits"))
    op_reader = top.table_of("operating")
    operating = Operating(
        speed_m_per_s=op_reader.quantity("speed", "speed", "16m/s"),
        omega_rad_per_s=op_reader.quantity("omega", "angular_speed", "150rad/s"),
        tail_radius_m=op_reader.quantity("tail_radius", "length", "5cm"),
        pendulum_moment_Nm=op_reader.quantity("pendulum_moment", "torque", None, allow_none=True),
        metric=op_reader.text("metric", DEFAULT_METRIC, tuple(RANK_METRICS)),
    )
    op_reader.done()

    designs: list[DesignEntry] = []
    raw_designs = top.take("design", [])
    if not isinstance(raw_designs, list):
        raise top.error("design must be an array of tables: [[design]]")
    for i, item in enumerate(raw_designs):
        designs.append(_design(_Reader(source, f"design #{i + 1}", item)))
    raw_families = top.take("family", [])
    if not isinstance(raw_families, list):
        raise top.error("family must be an array of tables: [[family]]")
    for i, item in enumerate(raw_families):
        designs.extend(_family(_Reader(source, f"family #{i + 1}", item)))
    names = [d.name for d in designs]
    if rig:
        names += list(RIG_TORQUE_NM)
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise top.error(f"design names must be unique; repeated: {', '.join(duplicates)}")
    if not names:
        raise top.error("the study names no designs: add [[design]] or [[family]] tables, or "
                        "rig_designs = true")
    if len(names) > MAX_DESIGNS:
        raise top.error(f"the study has {len(names)} designs, more than {MAX_DESIGNS}")

    cfd_reader = top.table_of("cfd")
    run = cfd_reader.flag("run", True)
    preset = cfd_reader.text("preset", "ci", ("ci", "standard", "accurate"))
    n_procs = cfd_reader.integer("np", 2, low=1, high=256)
    raw_set = cfd_reader.take("set", {})
    if not isinstance(raw_set, dict):
        raise cfd_reader.error(f"expected a table of preset settings, got {_shown(raw_set)}", "set")
    for key, value in raw_set.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise cfd_reader.error(f"setting {key!r} must be a number or text, got {_shown(value)}",
                                   "set")
    if raw_set:
        try:
            make_preset(preset, **raw_set)
        except (InvalidDesign, TypeError, ValueError) as exc:
            raise cfd_reader.error(str(exc), "set") from None
    raw_cd = cfd_reader.take("cd", {})
    if not isinstance(raw_cd, dict):
        raise cfd_reader.error(f"expected a table of design = C_d, got {_shown(raw_cd)}", "cd")
    supplied = []
    for key, value in raw_cd.items():
        if key not in names:
            raise cfd_reader.error(f"C_d given for {key!r}, which is not a design of the study", "cd")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and 0.0 < value <= MAX_CD):
            raise cfd_reader.error(f"C_d of {key!r} must be a number in (0, {MAX_CD:g}], got "
                                   f"{_shown(value)}", "cd")
        supplied.append((key, float(value)))
    executor = Executor(cfd_reader.text("executor", "local", tuple(e.value for e in Executor)))
    mode = CfdMode(cfd_reader.text("mode", "uniform", CFD_MODES))
    tails = mode.tails
    if operating.metric == CFD_METRIC and not (tails and run):
        raise cfd_reader.error(f"[operating] metric = {CFD_METRIC!r} ranks by the tail cases' CFD torque, but "
                               + ("[cfd] run = false" if tails else f"mode = {mode.value!r} runs no tail case")
                               + "; set mode = 'tail' or 'both' and run = true", "mode")
    tail_radius = TailDesign().tail_radius_m
    if tails and abs(operating.tail_radius_m - tail_radius) > 1e-6 * tail_radius:
        raise cfd_reader.error(f"mode = {mode.value!r} spins each design's tail, whose DIs sit {tail_radius * 100:g} cm "
                               f"from the axis, but [operating] tail_radius is {operating.tail_radius_m * 100:g} cm; "
                               "the tail case and the models would be at different radii", "mode")
    partition = cfd_reader.text("partition", None, allow_none=True)
    if partition is not None and not re.fullmatch(r"[A-Za-z0-9._-]+", partition):
        raise cfd_reader.error(f"may hold only letters, digits and ._-, got {partition!r}",
                               "partition")
    max_parallel = cfd_reader.take("max_parallel", None)
    if max_parallel is not None:
        cfd_reader.table["max_parallel"] = max_parallel
        max_parallel = cfd_reader.integer("max_parallel", None, low=1, high=10**5)
    raw_time = cfd_reader.table.get("time", "1h")
    time_limit = cfd_reader.quantity("time", "time", "1h")
    low, high = TIME_LIMIT_RANGE_S
    if not low <= time_limit <= high:  # cfd submit --time's range: whole minutes, at most a year
        raise cfd_reader.error(f"must be from {format_time_limit(low)} (a minute) to "
                               f"{format_time_limit(high)} (365 days), the range of cfd submit --time; "
                               f"got {_shown(raw_time)} ({time_limit:g} s)", "time")
    cfd_reader.done()
    cfd = CfdSettings(run=run, preset=preset, n_procs=n_procs,
                      settings=tuple(sorted(raw_set.items())), supplied_cd=tuple(supplied),
                      executor=executor, partition=partition, max_parallel=max_parallel,
                      time_limit_s=time_limit, mode=mode)

    measured_reader = top.table_of("measured")
    raw_torques = measured_reader.take("torques", {})
    if not isinstance(raw_torques, dict):
        raise measured_reader.error(f"expected a table of design = torque, got {_shown(raw_torques)}",
                                    "torques")
    torque_reader = _Reader(source, "measured.torques", raw_torques)
    measured = []
    for key in list(raw_torques):
        if key not in names:
            raise torque_reader.error(f"torque given for {key!r}, which is not a design of the study")
        measured.append((key, torque_reader.quantity(key, "torque")))
    measured_reader.done()

    gears = None
    if "gears" in top.table:
        gears_reader = top.table_of("gears")
        enabled = gears_reader.flag("run", True)
        settings = _gears(gears_reader)
        if settings.ratio_table is not None and base_dir is not None:
            table_path = Path(settings.ratio_table)
            if not table_path.is_absolute():
                table_path = base_dir / table_path
            settings = GearSettings(**{**vars(settings), "ratio_table": str(table_path)})
        _check_gears(gears_reader, settings)
        gears = settings if enabled else None

    prints_reader = top.table_of("prints")
    pinion = None
    if "pinion" in prints_reader.table:
        pinion_reader = prints_reader.table_of("pinion")
        pinion = (pinion_reader.integer("teeth", 12, low=MIN_SPUR_TEETH, high=MAX_SPUR_TEETH),
                  pinion_reader.quantity("module", "length", "1.5mm"),
                  pinion_reader.integer("rack_teeth", 20, low=1, high=MAX_RACK_TEETH))
        pinion_reader.done()
        if gears is None:
            raise prints_reader.error("a pinion and rack need the [gears] table (pressure angle, "
                                      "thickness and bore)", "pinion")
    try:
        material = get_material(prints_reader.text("material", "pla"))
    except InvalidDesign as exc:
        raise prints_reader.error(str(exc), "material") from None
    formats = prints_reader.take("formats", ["stl"])
    if isinstance(formats, str):
        formats = [formats]
    if not isinstance(formats, list) or not all(isinstance(f, str) for f in formats):
        raise prints_reader.error(f"expected a list of format names such as [\"stl\", \"step\"], got "
                                  f"{_shown(formats)}", "formats")
    try:
        formats = parse_formats(formats, PRINT_FORMATS, "formats")
    except InvalidDesign as exc:
        raise prints_reader.error(str(exc), "formats") from None
    prints = PrintSettings(material=material, slice=prints_reader.flag("slice", True),
                           run=prints_reader.flag("run", True), formats=formats,
                           pinion_teeth=None if pinion is None else pinion[0],
                           pinion_module_m=None if pinion is None else pinion[1],
                           rack_teeth=None if pinion is None else pinion[2])
    prints_reader.done()
    search = _search(top.table_of("search"), limits, operating, preset) if "search" in top.table else None
    top.done()
    return StudySpec(name=name, source=source, limits=limits, rig_designs=rig,
                     designs=tuple(designs), operating=operating, cfd=cfd,
                     measured_Nm=tuple(measured), gears=gears, prints=prints, search=search, raw=dict(data))


def _search(reader: _Reader, limits: FrameLimits, operating: Operating, cfd_preset: str) -> SearchSettings | None:
    """``[search]``: the design search of the drag inducer (``aerotail di search``'s options)."""
    run = reader.flag("run", True)
    trials = reader.integer("trials", 40, low=1, high=10_000)
    fidelity = reader.text("fidelity", "cfd", tuple(f.value for f in Fidelity))
    preset = reader.text("preset", cfd_preset, ("ci", "standard", "accurate"))
    screen = reader.text("screen", "none", tuple(s.value for s in Screen))
    objectives = reader.text("objectives", "torque", ("torque", "torque,mass"))
    sampler = reader.text("sampler", None, tuple(s.value for s in Sampler), allow_none=True)
    seed = reader.take("seed", None)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise reader.error(f"expected a whole number, got {_shown(seed)}", "seed")
    confirm = reader.flag("confirm", True)
    a2 = reader.flag("a2", True)
    raw_set = reader.take("set", {})
    if not isinstance(raw_set, dict) or any(isinstance(v, bool) or not isinstance(v, (int, float, str))
                                            for v in raw_set.values()):
        raise reader.error(f"expected a table of preset numbers, got {_shown(raw_set)}", "set")
    raw_vary = reader.take("vary", {})
    if not isinstance(raw_vary, dict):
        raise reader.error(f"expected a table of variable = \"LOW:HIGH\" or [choices], got {_shown(raw_vary)}",
                           "vary")
    choices, ranges = {}, {}
    try:
        for key, value in raw_vary.items():
            kind, values = read_variable(key, value)
            (choices if kind == "choices" else ranges)[key] = values
        space = DISpace(limits=limits, choices={**CHOICES, **choices}, ranges={**DEFAULT_RANGES, **ranges},
                        tail_radius_m=operating.tail_radius_m)
        search = DISearch(space=space, fidelity=fidelity, preset=preset, settings=dict(raw_set),
                          omega_rad_per_s=operating.omega_rad_per_s, screen=screen,
                          mass=objectives == "torque,mass", sampler=sampler, seed=seed, start_from_a2=a2)
    except InvalidDesign as exc:
        raise reader.error(str(exc), "vary" if exc.field in VARIABLES or exc.field == "limits" else "set") \
            from None
    reader.done()
    return SearchSettings(search=search, trials=trials, confirm=confirm) if run else None


def load_study(path) -> StudySpec:
    """Read and check a study file.

    Raises
    ------
    StudyFileError
        For a missing or unreadable file, one that is no regular file or is
        over :data:`MAX_STUDY_BYTES`, TOML syntax errors (with line and
        column) and everything :func:`parse_study` refuses.
    """
    target = Path(path)
    try:
        text = read_regular_file(target, MAX_STUDY_BYTES, "a study file").decode("utf-8")
    except FileRefused as exc:
        raise StudyFileError(f"cannot read study file {target}: {exc.reason}") from None
    except UnicodeDecodeError:
        raise StudyFileError(f"{target}: the study file is not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyFileError(f"{target}: not valid TOML: {exc}") from None
    return parse_study(data, source=str(target), base_dir=target.parent)


def default_study() -> StudySpec:
    """The built-in published study: the rig's limits and ten designs at 16 m/s and
    150 rad/s, their measured torques, and the published gear pair."""
    data = {
        "name": "published rig study (built-in default)",
        "rig_designs": True,
        "measured": {"torques": {name: value for name, value in RIG_TORQUE_NM.items()}},
        # The published pair (the rig paper's ratio, 1.96 - 0.306 theta); the
        # rest of [gears] keeps its defaults, which are that pair's.
        "gears": {"g0": 1.96, "slope": "0.306/rad"},
    }
    return parse_study(data, source="built-in")
