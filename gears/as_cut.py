"""The stroke a built gear pair gives: its designed ratio beside the ratio its cut teeth transmit.

A pair folder written by :func:`gears.pair.write_pair` holds the designed
pitch curves (``pitch_curves.csv``: ``theta_rad, r1_m, r2_m, phi_rad``) and
the meshing check of the cut teeth (``mesh_check.json``), whose samples give,
at each checked driving angle ``theta``, the designed driven angle
``phi(theta)`` and the *drive play*: how far the driven gear must turn back
from ``phi`` before its flanks touch the driving gear's.  When the driving
gear pushes, the driven gear therefore stands at

    phi_as_cut(theta) = phi(theta) - drive_play(theta),

the transmission the teeth really cut.  :func:`simulate_pair` runs the
stroke of :mod:`gears.simulate` twice: with the designed transmission over
the design's whole turn ("ideal"), and with the as-cut one over the
working range of the meshing check ("as_cut").

From rotation to the leg
------------------------
The spring's input travel and the leg's output travel are tied to the gears
by a drum on the driving shaft and a pinion on the driven shaft, of fixed
radii chosen so that the design's whole driving turn ``Theta`` takes the
whole spring stroke and the driven turn ``phi(Theta)`` the whole leg stroke
``x_max``::

    x_in  = r_in  (theta - theta_0),   r_in  = x_max / Theta,
    x_out = r_out (phi - phi_0),       r_out = x_max / phi(Theta),

so that ``d x_out / d x_in = (r_out / r_in) d phi / d theta``.  For the
published linear profile (``Gr = 1.96 - 0.306 theta`` over ``2 pi``,
``phi(2 pi) = 6.275 rad``) this is ``1.963 - 9.626 x_in`` per metre, close to
the linear model's ``Gr = G0 - R x_in``.  The drum and pinion are the same
parts in both runs.  The ideal stroke starts at the design's first angle
(``theta_0``, ``phi_0`` its first row) and the leg leaves at ``x_out = x_max``.
The as-cut stroke starts, with the spring relaxed and the leg at rest, where
the working range starts; the teeth drive only over the working range, so
the leg leaves where they stop driving if that comes before ``x_max``
("at the end of the working range"), else at ``x_max`` ("at full stroke").

The as-cut ratio
----------------
The drive play is bracketed to a ten-thousandth of a module of arc
(:attr:`gears.contact.MeshingTolerances.angle_resolution_rel`) and repeats
once per tooth as the contact runs along each flank.  Differentiating it
sample by sample would give mostly that noise.  The as-cut ratio at each
sample is instead the secant of the measured driven angle across one
circular pitch of driving arc (``p / r1`` of driving angle, centred on the
sample, moved inside the working range at its ends; a closed pair wraps
round): its mean over one tooth-mesh period, which cancels any ripple that
repeats with the teeth and divides the quantisation by the window's width.
The as-cut driven angle used in the stroke is the integral of that ratio;
how far the measured angle strays from it is reported as the transmission
error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gears.meshing import MeshingVerdict
from gears.pair import MESH_CHECK_FILE, PITCH_FILE, GearPair
from gears.pair_record import MeshingRecord, read_pair_record
from gears.requirements import JumpRequirements
from gears.simulate import Method, simulate_stroke
from gears.stroke import Actuator, StrokeModel, StrokeResult, TableGearbox, Variant
from geomtools.errors import InvalidDesign
from geomtools.records import Fields, RecordFileError

__all__ = [
    "AS_CUT_TOL",
    "AsCutTolerances",
    "AsCutTransmission",
    "CutPair",
    "LegMapping",
    "PairStroke",
    "as_cut_gearbox",
    "as_cut_transmission",
    "cut_pair_of",
    "ideal_gearbox",
    "read_cut_pair",
    "simulate_pair",
    "working_range_gearbox",
]

#: Keys of ``mesh.samples`` in :data:`MESH_CHECK_FILE`, each an (n,) list.
SAMPLE_KEYS = ("theta_rad", "phi_rad", "r2_m", "drive_play_rad")


@dataclass(frozen=True)
class AsCutTolerances:
    """How closely the files of one pair must agree, and what counts as the full stroke."""

    #: The meshing check's designed driven angles may stray from the pitch
    #: curves' by this much, rad: both come from the same samples, so only
    #: rounding separates them; more means the files are of different pairs.
    phi_agreement_rad: float = 1e-6
    #: The same for the driven pitch radius at each sample, as a share of the
    #: centre distance (it sets the driving radius ``A - r2`` of the as-cut ratio).
    r2_agreement_rel: float = 1e-6
    #: Two driving angles this close are the same, rad (the ends of the
    #: working range and of the design's turn).
    angle_rad: float = 1e-9
    #: An output travel within this share of the stroke reaches it, unitless.
    travel_rel: float = 1e-9


AS_CUT_TOL = AsCutTolerances()


# ---------------------------------------------------------------------------
# Reading a pair folder


def _sample_column(fields: Fields, samples: dict, key: str, count: int | None,
                   nullable: bool = False) -> np.ndarray:
    """One list of ``mesh.samples`` as a float array (None -> NaN where ``nullable``)."""
    where = f"mesh.samples.{key}"
    values = fields.entry(samples, key, "mesh.samples")
    if not isinstance(values, list):
        fields.fail(f"'{where}' must be a list of numbers, got {type(values).__name__}")
    if count is not None and len(values) != count:
        fields.fail(f"'{where}' holds {len(values)} values where 'mesh.samples.theta_rad' holds "
                    f"{count}")
    out = np.empty(len(values))
    for i, value in enumerate(values):
        if value is None and nullable:
            out[i] = math.nan
        else:
            out[i] = fields.number(value, f"{where}[{i}]")
    return out


@dataclass(frozen=True, eq=False)
class CutPair:
    """What a built pair's folder says of its transmission (SI units).

    Attributes
    ----------
    folder : Path
    check : MeshingRecord
        The checked keys of ``mesh_check.json``.
    theta_rad, phi_rad, ratio : (n,) float
        The designed pitch curves: driving angle, driven angle and
        ``Gr = r1 / r2`` (``pitch_curves.csv``).
    sample_theta_rad, sample_phi_rad, sample_r1_m : (k,) float
        The meshing check's samples: driving angle, designed driven angle and
        driving pitch radius ``A - r2``.
    drive_play_rad : (k,) float
        Drive play at each sample, rad (NaN where no flank touched).
    circular_pitch_m : float, m
    centre_distance_m : float, m
    """

    folder: Path
    check: MeshingRecord
    theta_rad: np.ndarray
    phi_rad: np.ndarray
    ratio: np.ndarray
    sample_theta_rad: np.ndarray
    sample_phi_rad: np.ndarray
    sample_r1_m: np.ndarray
    drive_play_rad: np.ndarray
    circular_pitch_m: float
    centre_distance_m: float

    @property
    def turn_rad(self) -> float:
        """The design's driving turn ``Theta``, rad."""
        return float(self.theta_rad[-1] - self.theta_rad[0])

    @property
    def driven_turn_rad(self) -> float:
        """The design's driven turn ``phi(Theta) - phi_0``, rad."""
        return float(self.phi_rad[-1] - self.phi_rad[0])

    @property
    def working_range_rad(self) -> tuple[float, float]:
        return self.check.working_range_rad


def read_cut_pair(folder) -> CutPair:
    """Read and check the transmission records of a built pair.

    Parameters
    ----------
    folder : path-like
        A folder written by ``aerotail gears build`` (:func:`gears.pair.write_pair`).

    Raises
    ------
    InvalidDesign
        On ``pair`` (a :class:`~geomtools.records.RecordFileError`, naming
        the file) for a folder that does not exist or lacks
        ``mesh_check.json`` or ``pitch_curves.csv``; a record that
        :meth:`MeshingRecord.from_record` refuses or that lacks the per-sample
        lists (``mesh.samples``: written since the meshing check records every
        sample); lists of unequal length, values that are not finite
        numbers, driving or driven angles that do not rise strictly; a pair
        that does not mesh; a sample inside the working range without
        contact; files that disagree on the designed driven angle or pitch
        radius; and everything :func:`gears.pair_record.read_pair_record`
        refuses (a design ``gears build`` would not take or that does not
        make the folder's pitch curves, module and circular pitch).
    """
    folder = Path(folder)
    path = folder / MESH_CHECK_FILE
    # The record as input: its design checked as gears build checks its
    # options and held to pitch_curves.csv, its module and pitch to the design.
    pair_record = read_pair_record(folder, "pair")
    check = pair_record.check
    fields = Fields(path, "pair")
    if not check.meshes:
        fields.fail(f"the pair does not mesh ({'; '.join(check.reasons)}); its stroke is not "
                    f"simulated")
    record = pair_record.record
    mesh = fields.mapping(fields.entry(record, "mesh"), "mesh")
    if "samples" not in mesh:
        fields.fail("has no 'mesh.samples' (the per-sample mesh check); build the pair again "
                    "with this release")
    samples = fields.mapping(mesh["samples"], "mesh.samples")
    theta = _sample_column(fields, samples, "theta_rad", None)
    if theta.size < 2:
        fields.fail(f"'mesh.samples.theta_rad' holds {theta.size} samples; at least 2 are needed")
    phi = _sample_column(fields, samples, "phi_rad", theta.size)
    r2 = _sample_column(fields, samples, "r2_m", theta.size)
    play = _sample_column(fields, samples, "drive_play_rad", theta.size, nullable=True)
    for name, column in (("theta_rad", theta), ("phi_rad", phi)):
        steps = np.diff(column)
        if np.any(steps <= 0.0):
            i = int(np.argmax(steps <= 0.0)) + 1
            fields.fail(f"'mesh.samples.{name}' must rise strictly: sample {i} ({column[i]:.9g} "
                        f"rad) follows {column[i - 1]:.9g} rad")
    centre = pair_record.design.centre_distance_m
    pitch = fields.number(fields.entry(record, "circular_pitch_m"), "circular_pitch_m", positive=True)
    if np.any(r2 <= 0.0) or np.any(r2 >= centre):
        i = int(np.argmax((r2 <= 0.0) | (r2 >= centre)))
        fields.fail(f"'mesh.samples.r2_m[{i}]' = {r2[i]:g} m must lie between 0 and the centre "
                    f"distance {centre:g} m")
    lo, hi = check.working_range_rad
    inside = (theta >= lo - AS_CUT_TOL.angle_rad) & (theta <= hi + AS_CUT_TOL.angle_rad)
    if np.count_nonzero(inside) < 2:
        fields.fail(f"fewer than 2 samples lie in the working range [{lo:.6g}, {hi:.6g}] rad")
    lost = inside & np.isnan(play)
    if np.any(lost):
        fields.fail(f"'mesh.samples.drive_play_rad' is null at theta = "
                    f"{theta[np.argmax(lost)]:.6g} rad, inside the working range")

    p_theta, r1, p_r2, p_phi = pair_record.pitch_table.T
    # A closed pair's samples run on past the first turn: compare them modulo the turn.
    turn = float(p_theta[-1] - p_theta[0])
    driven_turn = float(p_phi[-1] - p_phi[0])
    laps = np.floor((theta - p_theta[0]) / turn + AS_CUT_TOL.angle_rad) if check.closed else 0.0
    expected = np.interp(theta - laps * turn, p_theta, p_phi) + laps * driven_turn
    stray = np.abs(expected - phi)
    if float(np.max(stray)) > AS_CUT_TOL.phi_agreement_rad:
        i = int(np.argmax(stray))
        fields.fail(f"the designed driven angle at theta = {theta[i]:.6g} rad is {phi[i]:.9g} rad "
                    f"here but {expected[i]:.9g} rad in {PITCH_FILE}: the files are of different "
                    f"pairs")
    expected_r2 = np.interp(theta - laps * turn, p_theta, p_r2)
    stray = np.abs(expected_r2 - r2) / centre
    if float(np.max(stray)) > AS_CUT_TOL.r2_agreement_rel:
        i = int(np.argmax(stray))
        fields.fail(f"the driven pitch radius at theta = {theta[i]:.6g} rad is {r2[i]:.9g} m here but "
                    f"{expected_r2[i]:.9g} m in {PITCH_FILE}: the files are of different pairs")
    return CutPair(folder=folder, check=check, theta_rad=p_theta, phi_rad=p_phi, ratio=r1 / p_r2,
                   sample_theta_rad=theta, sample_phi_rad=phi, sample_r1_m=centre - r2,
                   drive_play_rad=play, circular_pitch_m=pitch, centre_distance_m=centre)


def cut_pair_of(built: GearPair, folder=".") -> CutPair:
    """The :class:`CutPair` of a pair just built, as :func:`read_cut_pair` would read its folder.

    The same numbers :func:`gears.pair.write_pair` writes (the pitch curves
    and the meshing check's samples) are taken from ``built`` itself, so a
    search can simulate every candidate's as-cut stroke without writing it;
    ``folder`` only names the pair in messages.

    Raises
    ------
    InvalidDesign
        On ``pair`` for a pair that does not mesh or has a sample inside its
        working range without contact (as :func:`read_cut_pair`).
    """
    folder = Path(folder)
    record = built.check_record()
    if not built.mesh.meshes:
        raise RecordFileError(folder / MESH_CHECK_FILE, f"the pair does not mesh ({'; '.join(built.mesh.reasons)}); "
                                                        f"its stroke is not simulated", "pair")
    teeth = record["teeth"]
    check = MeshingRecord(
        verdict=MeshingVerdict(record["verdict"]), meshes=True,
        working_range_rad=tuple(float(v) for v in built.mesh.working_range_rad),
        pitch_working_range_rad=tuple(float(v) for v in built.pitch_working_range_rad),
        driving_teeth=int(teeth["driving"]["teeth"]), driven_teeth=int(teeth["driven"]["teeth"]),
        module_m=float(record["module_m"]), closed=bool(record["closed"]), reasons=(),
        warnings=tuple(record["warnings"]), files={})
    samples = built.mesh.samples
    theta = np.array([s.theta_rad for s in samples], float)
    play = np.array([math.nan if s.drive_play_rad is None else s.drive_play_rad for s in samples], float)
    lo, hi = check.working_range_rad
    inside = (theta >= lo - AS_CUT_TOL.angle_rad) & (theta <= hi + AS_CUT_TOL.angle_rad)
    if np.any(inside & np.isnan(play)):
        raise RecordFileError(folder / MESH_CHECK_FILE, f"no contact at theta = "
                                                        f"{theta[np.argmax(inside & np.isnan(play))]:.6g} rad, "
                                                        f"inside the working range", "pair")
    pitch = built.pitch
    centre = float(pitch.centre_distance_m)
    r2 = np.asarray(built.r2_of(theta), float)
    return CutPair(folder=folder, check=check, theta_rad=np.asarray(pitch.theta, float),
                   phi_rad=np.asarray(pitch.phi, float), ratio=np.asarray(pitch.r1 / pitch.r2, float),
                   sample_theta_rad=theta, sample_phi_rad=np.array([s.phi_rad for s in samples], float),
                   sample_r1_m=centre - r2, drive_play_rad=play,
                   circular_pitch_m=float(built.cutter.pitch_m), centre_distance_m=centre)


# ---------------------------------------------------------------------------
# From rotation to the leg, and the as-cut transmission


@dataclass(frozen=True)
class LegMapping:
    """The drum and pinion that tie the gears to the spring and the leg (module notes).

    Parameters
    ----------
    stroke_m : float, m
        Spring and leg stroke ``x_max``.
    turn_rad : float, rad
        The design's driving turn ``Theta``.
    driven_turn_rad : float, rad
        The design's driven turn ``phi(Theta)``.
    """

    stroke_m: float
    turn_rad: float
    driven_turn_rad: float

    @property
    def drum_radius_m(self) -> float:
        """``r_in = x_max / Theta``, m."""
        return self.stroke_m / self.turn_rad

    @property
    def pinion_radius_m(self) -> float:
        """``r_out = x_max / phi(Theta)``, m."""
        return self.stroke_m / self.driven_turn_rad

    @property
    def ratio_scale(self) -> float:
        """``r_out / r_in``: ``d x_out / d x_in`` over ``d phi / d theta``."""
        return self.turn_rad / self.driven_turn_rad

    def to_record(self) -> dict:
        return {
            "x_in": "r_in (theta - theta_0)",
            "x_out": "r_out (phi - phi_0)",
            "drum_radius_m": self.drum_radius_m,
            "pinion_radius_m": self.pinion_radius_m,
            "turn_rad": self.turn_rad,
            "driven_turn_rad": self.driven_turn_rad,
            "ratio_scale": self.ratio_scale,
        }


@dataclass(frozen=True, eq=False)
class AsCutTransmission:
    """The driven angle the cut teeth transmit over the as-cut stroke (module notes).

    Attributes
    ----------
    theta_rad : (m,) float, rad
        Driving angles, from ``start`` to the end of the as-cut stroke.
    measured_phi_rad : (m,) float, rad
        ``phi - drive_play`` there, less its value at the start.
    phi_rad : (m,) float, rad
        The integral of :attr:`ratio` from the start: the driven angle used.
    ratio : (m,) float
        The as-cut ratio ``r1 / r2 - d play / d theta``.
    design_phi_rad : (m,) float, rad
        The designed driven angle there, less its value at the start.
    design_ratio : (m,) float
        The designed ``r1 / r2`` at the same angles.
    full_turn : bool
        True when the as-cut stroke reaches the end of the design's turn.
    """

    theta_rad: np.ndarray
    measured_phi_rad: np.ndarray
    phi_rad: np.ndarray
    ratio: np.ndarray
    design_phi_rad: np.ndarray
    design_ratio: np.ndarray
    full_turn: bool
    window: str = field(default="")

    @property
    def transmission_error_rad(self) -> float:
        """Largest ``|measured - integrated|`` driven angle, rad."""
        return float(np.max(np.abs(self.measured_phi_rad - self.phi_rad)))

    def to_record(self) -> dict:
        rel = self.ratio / self.design_ratio - 1.0
        return {
            "phi_as_cut": "phi(theta) - drive_play(theta)",
            "ratio_method": self.window,
            "theta_range_rad": [float(self.theta_rad[0]), float(self.theta_rad[-1])],
            "samples": int(self.theta_rad.size),
            "driven_turn_measured_rad": float(self.measured_phi_rad[-1]),
            "driven_turn_used_rad": float(self.phi_rad[-1]),
            "transmission_error_max_rad": self.transmission_error_rad,
            "ratio_rel_to_design_min": float(np.min(rel)),
            "ratio_rel_to_design_max": float(np.max(rel)),
        }


def _design_phi(pair: CutPair, theta: np.ndarray) -> np.ndarray:
    """The designed driven angle at driving angles ``theta`` (a closed pair repeats), rad."""
    start = float(pair.theta_rad[0])
    laps = np.floor((theta - start) / pair.turn_rad) if pair.check.closed else 0.0
    return (np.interp(theta - laps * pair.turn_rad, pair.theta_rad, pair.phi_rad)
            + laps * pair.driven_turn_rad)


def as_cut_transmission(pair: CutPair) -> AsCutTransmission:
    """The as-cut driven angle and ratio of ``pair`` over its as-cut stroke (module notes).

    The stroke runs from the start of the working range over the design's
    turn ``Theta`` (a closed pair) or to the end of the working range (an
    open one, whose teeth drive no further).  The designed ``phi`` and
    ``Gr = r1 / r2`` are exact; only the drive play is smoothed: its slope
    is its secant over one circular pitch of driving arc (module notes), and
    ``phi_as_cut = phi - play_0 - integral of that slope``, so that the
    as-cut ratio is ``Gr - d play / d theta``.

    Raises
    ------
    InvalidDesign
        On ``pair`` when the as-cut driven angle turns back or the as-cut
        ratio is not positive (the record's samples are then not those of
        a driving pair).
    """
    lo, hi = pair.working_range_rad
    theta = pair.sample_theta_rad
    inside = (theta >= lo - AS_CUT_TOL.angle_rad) & (theta <= hi + AS_CUT_TOL.angle_rad)
    t = theta[inside]
    play = pair.drive_play_rad[inside]
    r1 = pair.sample_r1_m[inside]
    where = pair.folder / MESH_CHECK_FILE
    design_end = float(pair.theta_rad[0]) + pair.turn_rad
    if pair.check.closed:
        # The samples cover one period [lo, hi) of the closed pair, over
        # which the play repeats: wrap them.
        period = hi - lo
        if period < pair.turn_rad - AS_CUT_TOL.angle_rad:
            raise RecordFileError(where, f"this closed pair drives over {period:.6g} rad only, less "
                                         f"than its turn of {pair.turn_rad:.6g} rad", "pair")
        grid_t = np.concatenate([t - period, t, t + period])
        grid_play = np.tile(play, 3)
        end = lo + pair.turn_rad
        nodes = np.concatenate([t[t < end - AS_CUT_TOL.angle_rad], [end]])
        node_r1 = np.interp(nodes, grid_t, np.tile(r1, 3))
        bounds = (-math.inf, math.inf)
        full = True
    else:
        grid_t, grid_play = t, play
        end = min(hi, design_end)
        keep = t <= end + AS_CUT_TOL.angle_rad
        nodes, node_r1 = t[keep], r1[keep]
        bounds = (float(t[0]), float(t[-1]))
        full = end >= design_end - AS_CUT_TOL.angle_rad
    # One circular pitch of driving arc, centred, moved inside the range.
    width = np.minimum(pair.circular_pitch_m / node_r1, bounds[1] - bounds[0])
    a = np.clip(nodes - width / 2.0, bounds[0], bounds[1] - width)
    b = a + width
    play_slope = (np.interp(b, grid_t, grid_play) - np.interp(a, grid_t, grid_play)) / width
    play_used = np.concatenate([[0.0], np.cumsum(0.5 * (play_slope[1:] + play_slope[:-1])
                                                 * np.diff(nodes))])
    design_phi = _design_phi(pair, nodes)
    design_phi = design_phi - design_phi[0]
    period = pair.turn_rad if pair.check.closed else None
    start = float(pair.theta_rad[0])
    design_ratio = np.interp(nodes - start, pair.theta_rad - start, pair.ratio, period=period)
    ratio = design_ratio - play_slope
    if np.any(ratio <= 0.0):
        i = int(np.argmax(ratio <= 0.0))
        raise RecordFileError(where, f"the as-cut ratio is {ratio[i]:.4g} at theta = {nodes[i]:.6g} "
                                     f"rad, not positive", "pair")
    node_play = np.interp(nodes, grid_t, grid_play)
    measured = design_phi - (node_play - node_play[0])
    steps = np.diff(measured)
    if np.any(steps <= 0.0):
        i = int(np.argmax(steps <= 0.0)) + 1
        raise RecordFileError(where, f"the as-cut driven angle phi - drive_play turns back at "
                                     f"theta = {nodes[i]:.6g} rad", "pair")
    return AsCutTransmission(
        theta_rad=nodes, measured_phi_rad=measured, phi_rad=design_phi - play_used,
        ratio=ratio, design_phi_rad=design_phi, design_ratio=design_ratio, full_turn=bool(full),
        window=("as-cut ratio = r1 / r2 - d(drive_play)/d(theta), the play's slope its secant over "
                "one circular pitch of driving arc (p / r1 of driving angle), centred on each "
                "sample and moved inside the working range at its ends; phi_as_cut = phi - the "
                "integral of that slope"))


def ideal_gearbox(pair: CutPair, mapping: LegMapping) -> TableGearbox:
    """The designed transmission over the whole turn as a leg gearbox (module notes)."""
    scale = mapping.ratio_scale
    return TableGearbox(
        x_in_m=mapping.drum_radius_m * (pair.theta_rad - pair.theta_rad[0]),
        x_out_m=mapping.pinion_radius_m * (pair.phi_rad - pair.phi_rad[0]),
        ratio=scale * pair.ratio,
        description=f"designed pitch curves of {pair.folder / PITCH_FILE}")


def _leg_gearbox(theta: np.ndarray, phi: np.ndarray, ratio: np.ndarray, mapping: LegMapping,
                 description: str) -> TableGearbox:
    """A driven angle ``phi`` (from 0) against ``theta`` as a leg gearbox, cut at ``x_max``."""
    x_in = mapping.drum_radius_m * (theta - theta[0])
    x_out = mapping.pinion_radius_m * phi
    ratio = mapping.ratio_scale * ratio
    stroke = mapping.stroke_m
    if x_out[-1] > stroke:
        # The leg's stroke ends first: cut the table where it reaches x_max.
        k = int(np.searchsorted(x_out, stroke))
        share = (stroke - x_out[k - 1]) / (x_out[k] - x_out[k - 1])
        x_end = x_in[k - 1] + share * (x_in[k] - x_in[k - 1])
        ratio_end = ratio[k - 1] + share * (ratio[k] - ratio[k - 1])
        keep = x_out < stroke * (1.0 - AS_CUT_TOL.travel_rel)
        x_in = np.append(x_in[keep], x_end)
        x_out = np.append(x_out[keep], stroke)
        ratio = np.append(ratio[keep], ratio_end)
    return TableGearbox(x_in_m=x_in, x_out_m=x_out, ratio=ratio, description=description)


def as_cut_gearbox(pair: CutPair, transmission: AsCutTransmission,
                   mapping: LegMapping) -> TableGearbox:
    """The as-cut transmission as a leg gearbox, ending at the leg's full stroke at the latest."""
    return _leg_gearbox(transmission.theta_rad, transmission.phi_rad, transmission.ratio, mapping,
                        f"as-cut teeth of {pair.folder / MESH_CHECK_FILE}")


def working_range_gearbox(pair: CutPair, transmission: AsCutTransmission,
                          mapping: LegMapping) -> TableGearbox:
    """The designed transmission over the as-cut stroke's angles only.

    It tells the two causes of a difference apart: the working range that
    ends before the turn, and the ratio the teeth transmit within it.
    """
    return _leg_gearbox(transmission.theta_rad, transmission.design_phi_rad,
                        transmission.design_ratio, mapping,
                        f"designed pitch curves of {pair.folder / PITCH_FILE} over the working range")


# ---------------------------------------------------------------------------
# The two strokes


#: How the body leaves, for the record.
LIFTOFF_FULL = "at full stroke"
LIFTOFF_RANGE = "at the end of the working range"


@dataclass(frozen=True, eq=False)
class PairStroke:
    """The ideal and the as-cut stroke of one pair (:func:`simulate_pair`)."""

    pair: CutPair
    mapping: LegMapping
    transmission: AsCutTransmission
    gearboxes: dict
    results: dict

    @property
    def ideal(self) -> StrokeResult:
        return self.results["ideal"]

    @property
    def as_cut(self) -> StrokeResult:
        return self.results["as_cut"]

    def liftoff(self, name: str) -> str:
        """Where the body of run ``name`` leaves: :data:`LIFTOFF_FULL` or :data:`LIFTOFF_RANGE`."""
        travel = self.gearboxes[name].output_travel_m
        if travel >= self.mapping.stroke_m * (1.0 - AS_CUT_TOL.travel_rel):
            return LIFTOFF_FULL
        return LIFTOFF_FULL if name != "ideal" and self.transmission.full_turn else LIFTOFF_RANGE

    def to_record(self) -> dict:
        as_cut_range = [float(self.transmission.theta_rad[0]), float(self.transmission.theta_rad[-1])]
        ranges = {"ideal": [float(self.pair.theta_rad[0]), float(self.pair.theta_rad[-1])],
                  "as_cut": as_cut_range, "ideal_over_working_range": as_cut_range}
        record = {"pair": str(self.pair.folder)}
        for name, result in self.results.items():
            box = self.gearboxes[name]
            record[name] = {**result.to_record(), "liftoff": self.liftoff(name),
                            "theta_range_rad": ranges[name],
                            "input_travel_m": box.input_travel_m,
                            "output_travel_m": box.output_travel_m,
                            "ratio_start": float(box.ratio[0]), "ratio_end": float(box.ratio[-1])}

        def change(later: StrokeResult, earlier: StrokeResult) -> dict:
            speed = later.takeoff_speed_m_per_s - earlier.takeoff_speed_m_per_s
            height = later.jump_height_m - earlier.jump_height_m
            return {"takeoff_speed_m_per_s": speed,
                    "takeoff_speed_rel": speed / self.ideal.takeoff_speed_m_per_s,
                    "jump_height_m": height, "jump_height_rel": height / self.ideal.jump_height_m}

        ranged = self.results["ideal_over_working_range"]
        record["difference"] = {
            "what": "as_cut minus ideal; relative to ideal",
            **change(self.as_cut, self.ideal),
            # The two parts add up to the whole.
            "from_working_range": change(ranged, self.ideal),
            "from_as_cut_ratio": change(self.as_cut, ranged),
        }
        record["mapping"] = self.mapping.to_record()
        record["working_range_rad"] = list(self.pair.working_range_rad)
        record["as_cut_ratio"] = self.transmission.to_record()
        return record


def simulate_pair(pair: CutPair, requirements: JumpRequirements, actuator_mass_kg: float,
                  actuator: Actuator = Actuator.IDEAL, motor_damping_N_s_per_m: float = 0.0,
                  method: Method = Method.EVENTS, step_s: float = 1e-4) -> PairStroke:
    """The stroke with the pair's designed and with its as-cut transmission.

    Parameters
    ----------
    pair : CutPair
        From :func:`read_cut_pair`.
    requirements : JumpRequirements
        Body mass, jump and stroke: the spring and actuator force of
        :meth:`StrokeModel.from_requirements`.
    actuator_mass_kg, actuator, motor_damping_N_s_per_m
        As :class:`StrokeModel` takes them.
    method, step_s
        As :func:`gears.simulate.simulate_stroke` takes them.

    Returns
    -------
    PairStroke

    Raises
    ------
    InvalidDesign
        For a model :class:`StrokeModel` refuses, or a transmission
        :class:`TableGearbox` refuses (its ratio leaves
        :data:`~gears.limits.RATIO_RANGE` once scaled to the leg).
    InfeasibleDesign
        When either stroke does not lift off (:func:`simulate_stroke`).
    """
    if not isinstance(pair, CutPair):
        raise InvalidDesign("pair", f"pair must be a CutPair (read_cut_pair), got "
                                    f"{type(pair).__name__}")
    mapping = LegMapping(requirements.stroke_m, pair.turn_rad, pair.driven_turn_rad)
    transmission = as_cut_transmission(pair)
    gearboxes = {"ideal": ideal_gearbox(pair, mapping),
                 "as_cut": as_cut_gearbox(pair, transmission, mapping),
                 "ideal_over_working_range": working_range_gearbox(pair, transmission, mapping)}
    results = {}
    for name, box in gearboxes.items():
        model = StrokeModel.from_requirements(
            requirements, actuator_mass_kg, actuator=actuator,
            motor_damping_N_s_per_m=motor_damping_N_s_per_m, gearbox=box)
        results[name] = simulate_stroke(model, Variant.CSEA, method, step_s)
    return PairStroke(pair=pair, mapping=mapping, transmission=transmission, gearboxes=gearboxes,
                      results=results)
