"""The search for the gear pair whose cut teeth jump highest: transmission and teeth together.

Each trial draws a point of a :class:`~design_search.gear_space.GearSpace`
(margin, turn, centre distance, teeth, pressure angle, addendum, hub wall),
derives ``G0`` and ``R`` from the margin as ``gears design`` does, builds
the pair exactly as ``gears build`` does (:func:`gears.pair.build_pair`:
teeth cut by the rack, every tooth checked, the pair turned through its
range by the meshing check) and measures it:

- the meshing check must pass (interference, contact, and the driving play
  within the design backlash: :class:`gears.meshing.MeshingReport`);
- the root stress of every tooth under the jump spring unwinding over the
  turn (:func:`gears.strength.pair_strength`, at the envelope's largest face
  width); the candidate gets the thinnest width that reaches the minimum
  safety factor (the stress goes as one over the width, :mod:`gears.choose`);
- the stroke through the mesh check's measured ``phi(theta)``, as
  ``gears simulate --pair`` runs it (:func:`gears.as_cut.simulate_pair`
  on :func:`gears.as_cut.cut_pair_of`): the designed and the as-cut jump.

The objective is the as-cut jump height, m.  A pair whose teeth do not
reach the minimum safety factor even at the largest width scores its jump
less :data:`WEAK_PENALTY_M`, below every pair that does, so the sampler
still learns which way the jump rises; a pair that cannot be built or does
not mesh fails with its reason.  Every trial's record keeps what ends its
working range (:func:`range_ends`).  The tables and the best pair are
written by :mod:`design_search.gear_outputs`.
"""

from __future__ import annotations

import math
import multiprocessing
import sys
import time
from dataclasses import dataclass, field, replace

import numpy as np
import optuna

from design_search.gear_space import GearPoint, GearSpace
from design_search.optimiser import Direction, Sampler, Search, SearchError, TrialOutcome
from gears.as_cut import cut_pair_of, simulate_pair
from gears.limits import PAIR_RESOLUTION_RANGES
from gears.pair import GearPair, GearPairDesign, build_pair
from gears.requirements import JumpRequirements, rotational_profile
from gears.strength import PrintLayers, pair_strength, print_layers, spring_torque
from gears.stroke import Actuator
from geomtools.errors import GeometryError, InfeasibleDesign, InvalidDesign
from geomtools.materials import get_material
from geomtools.outdir import OutputKind
from geomtools.records import Schema

__all__ = ["GEAR_SEARCH_OUTPUT", "GEAR_SEARCH_SCHEMA", "WEAK_PENALTY_M", "Evaluation", "GearSearch",
           "Verdict", "evaluate", "evaluate_point", "open_gear_search", "range_ends", "run_search"]

GEAR_SEARCH_SCHEMA = Schema("aerotail-gear-search", 1)
#: What a gear search folder holds (resumed, not staged: the journal stays).
GEAR_SEARCH_OUTPUT = OutputKind("gear search folder", ("search.journal", "search.json"),
                                ("best", "candidates.csv", "search.json", "search.journal",
                                 "search.journal.lock", "search.lock"),
                                marks=(("search.json", "schema", GEAR_SEARCH_SCHEMA.name),))
#: Taken off the jump of a pair whose teeth are too weak, m: more than any jump a
#: feasible pair can lose, so every feasible pair ranks above every weak one.
WEAK_PENALTY_M = 1000.0
#: A safety factor this little under the minimum reaches it (the width grid's round-off).
SAFETY_REL = 1e-9


class Verdict:
    """What a candidate came to (the ``verdict`` column)."""

    FEASIBLE = "feasible"
    WEAK = "weak teeth"
    NOT_MESHING = "does not mesh"
    NOT_BUILT = "cannot be built"
    REFUSED = "refused"
    NOT_SIMULATED = "not simulated"


@dataclass(frozen=True)
class GearSearch:
    """What a gear search is asked for (its signature is all but the budget and the workers).

    Parameters
    ----------
    space : GearSpace
    requirements : JumpRequirements
    actuator_mass_kg : float, kg
    actuator : Actuator
    motor_damping_N_s_per_m : float
        ``k_m`` of a linear actuator (0 for the ideal one).
    material : str
        Print material of both gears (with a bending strength).
    layers : PrintLayers
    min_safety : float
        The weakest tooth's least safety factor.
    resolution : dict
        ``samples``, ``placements_per_pitch``, ``mesh_samples_per_pitch`` of
        every pair (``gears build``'s, the finest, unless set: coarser only
        for quick runs).
    sampler : Sampler
    seed : int or None
    """

    space: GearSpace
    requirements: JumpRequirements
    actuator_mass_kg: float = 0.01
    actuator: Actuator = Actuator.IDEAL
    motor_damping_N_s_per_m: float = 0.0
    material: str = "pla"
    layers: PrintLayers = PrintLayers.FLAT
    min_safety: float = 2.0
    resolution: dict = field(default_factory=dict)
    sampler: Sampler = Sampler.TPE
    seed: int | None = None

    def __post_init__(self):
        object.__setattr__(self, "actuator", Actuator(self.actuator))
        object.__setattr__(self, "layers", print_layers(self.layers))
        object.__setattr__(self, "sampler", Sampler(self.sampler))
        mat = get_material(self.material)
        if mat.bending_strength_Pa is None:
            raise InvalidDesign("material", f"material {mat.name!r} has no bending strength on record, so its "
                                            f"teeth cannot be rated")
        if not (math.isfinite(self.min_safety) and self.min_safety > 0.0):
            raise InvalidDesign("min_safety_factor", f"the minimum safety factor must be a positive number, "
                                                     f"got {self.min_safety!r}")
        for name, value in self.resolution.items():
            if name not in PAIR_RESOLUTION_RANGES:
                raise InvalidDesign("samples", f"{name!r} is no resolution of a pair "
                                               f"({', '.join(PAIR_RESOLUTION_RANGES)})")
            low, high = PAIR_RESOLUTION_RANGES[name]
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise InvalidDesign(name, f"{name} must be a whole number from {low} to {high} (gears build "
                                          f"cuts at {high}), got {value!r}")

    def signature(self) -> dict:
        req = self.requirements
        return {"kind": "gear-pair", "space": self.space.to_record(),
                "requirements": {"body_mass_kg": req.body_mass_kg, "jump_height_m": req.jump_height_m,
                                 "stroke_m": req.stroke_m},
                "actuator": str(self.actuator), "actuator_mass_kg": self.actuator_mass_kg,
                "motor_damping_N_s_per_m": self.motor_damping_N_s_per_m, "material": self.material,
                "layers": str(self.layers), "min_safety_factor": self.min_safety,
                "resolution": dict(sorted(self.resolution.items())), "objective": "jump_as_cut_m",
                "sampler": str(self.sampler), "seed": self.seed}


@dataclass(frozen=True, eq=False)
class Evaluation:
    """One candidate measured: its record (``attrs``), score, and the pair at its face width (if built)."""

    point: GearPoint
    attrs: dict
    score: float | None
    pair: GearPair | None = None

    @property
    def verdict(self) -> str:
        return self.attrs["verdict"]


def _deg(value: float) -> float:
    return math.degrees(float(value))


def range_ends(built: GearPair) -> dict:
    """What starts and what ends the pair's working range, and where (degrees of driving turn).

    Teeth are cut only where the pitch curves can carry them (the *pitch
    working range*, :attr:`GearPair.pitch_working_range_rad`): its ends are
    where a stretch of :attr:`GearPair.limits` (``tooth_limits`` of
    ``mesh_check.json``: a pitch radius too small for a root above the hub, a
    concave pitch curve) begins, or the ends of the turn.  Inside it whole
    teeth, and the meshing check, take the rest; where the driving range
    stops more than :data:`MESH_GAP_PITCHES` pitches short of the pitch
    working range the meshing check ended it, and the cause names the
    undercut or pointed teeth near that end (the undercut limit is the rack
    criterion of :mod:`gears.toothcheck`, ``ha m > rho sin^2(alpha)``), or
    the mesh check's own reasons.
    """
    lo, hi = built.mesh.working_range_rad
    p_lo, p_hi = built.pitch_working_range_rad
    theta = built.pitch.theta
    start, end = float(theta[0]), float(theta[-1])
    eps = 1e-9
    after = [item for item in built.limits if item["theta_rad"][0] >= p_hi - eps]
    before = [item for item in built.limits if item["theta_rad"][1] <= p_lo + eps]
    out = {}
    for side, items, pick, edge, turn_edge, working in (
            ("end", after, min, p_hi, end, hi), ("start", before, max, p_lo, start, lo)):
        index = 0 if side == "end" else 1
        if items:
            limit = pick(items, key=lambda item: item["theta_rad"][index])
            cause = f"{limit['gear']} gear: {limit['reason']}"
            at = limit["theta_rad"][index]
        else:
            cause, at = f"the {side} of the turn", turn_edge
        # One pitch of driving arc at that end, in driving angle.
        r1 = float(np.interp(working, theta, built.pitch.r1))
        pitch_angle = built.cutter.pitch_m / max(r1, 1e-12)
        gap = abs(edge - working)
        if gap > MESH_GAP_PITCHES * pitch_angle:
            near = [(gear, r) for gear, reports in (("driving", built.driving_teeth), ("driven", built.driven_teeth))
                    for r in reports if abs(r.param - working) <= 1.5 * pitch_angle]
            flaws = [f"{gear} tooth {r.index} {'undercut' if r.undercut else 'pointed'}"
                     for gear, r in near if r.undercut or r.pointed]
            cause = ("the meshing check, by " + ", ".join(flaws[:3]) if flaws
                     else "the meshing check: " + ("; ".join(built.mesh.reasons) or "contact or conjugacy lost"))
            at = working
        out[side] = {"cause": cause, "at_deg": _deg(at), "gap_deg": _deg(gap)}
    return out


#: More than this many pitches of driving arc between the driving range and the
#: pitch working range is not the rounding to whole teeth: the meshing check cut it.
MESH_GAP_PITCHES = 2.5


def _design(search: GearSearch, point: GearPoint, g0: float, slope: float) -> GearPairDesign:
    space = search.space
    return GearPairDesign(centre_distance_m=point.centre_distance_m, teeth=point.teeth,
                          pressure_angle_rad=math.radians(point.pressure_angle_deg),
                          body=space.body(point.hub_wall_m), g0=g0, slope_per_rad=slope, turn_rad=point.turn_rad,
                          addendum_coef=point.addendum_coef, backlash_m=space.backlash_m, **search.resolution)


def evaluate_point(search: GearSearch, point: GearPoint) -> Evaluation:
    """Build, check, rate and simulate the pair of ``point`` (module notes).

    Never raises for a candidate's own faults: they are its verdict and
    ``reason``; ``score`` is None unless the pair was simulated.
    """
    attrs: dict = {"verdict": Verdict.REFUSED}
    try:
        g0, slope = rotational_profile(point.turn_rad, point.margin_rad)
        attrs.update(g0=g0, slope_per_rad=slope)
        design = _design(search, point, g0, slope)
        attrs["module_m"] = design.module_m()
    except InvalidDesign as exc:
        return Evaluation(point, {**attrs, "reason": f"refused: {exc}"}, None)
    try:
        built = build_pair(design)
    except (InvalidDesign, InfeasibleDesign, GeometryError) as exc:
        return Evaluation(point, {**attrs, "verdict": Verdict.NOT_BUILT, "reason": f"cannot be built: {exc}"}, None)
    attrs.update(undercut_driving=sum(r.undercut for r in built.driving_teeth),
                 undercut_driven=sum(r.undercut for r in built.driven_teeth),
                 pointed_driving=sum(r.pointed for r in built.driving_teeth),
                 pointed_driven=sum(r.pointed for r in built.driven_teeth),
                 pitch_working_from_deg=_deg(built.pitch_working_range_rad[0]),
                 pitch_working_to_deg=_deg(built.pitch_working_range_rad[1]),
                 tooth_limits="; ".join(f"{item['gear']} {item['reason']} {_deg(item['theta_rad'][0]):.1f}-"
                                        f"{_deg(item['theta_rad'][1]):.1f} deg" for item in built.limits))
    if not built.mesh.meshes:
        return Evaluation(point, {**attrs, "verdict": Verdict.NOT_MESHING,
                                  "reason": "does not mesh: " + "; ".join(built.mesh.reasons)}, None)
    mesh = built.mesh.to_record()
    lo, hi = built.mesh.working_range_rad
    ends = range_ends(built)
    attrs.update(working_from_deg=_deg(lo), working_to_deg=_deg(hi), working_range_deg=_deg(hi - lo),
                 turn_deg=_deg(point.turn_rad), backlash_min_m=mesh["backlash_min_m"],
                 backlash_max_m=mesh["backlash_max_m"],
                 range_start_cause=ends["start"]["cause"], range_start_deg=ends["start"]["at_deg"],
                 range_end_cause=ends["end"]["cause"], range_end_deg=ends["end"]["at_deg"])
    try:
        report = pair_strength(built, spring_torque(search.requirements, point.turn_rad),
                               search.material, layers=search.layers)
    except (InvalidDesign, InfeasibleDesign, GeometryError) as exc:
        return Evaluation(point, {**attrs, "verdict": Verdict.NOT_BUILT, "reason": f"not rated: {exc}"}, None)
    if report.min_safety_factor is None:
        return Evaluation(point, {**attrs, "verdict": Verdict.NOT_BUILT,
                                  "reason": "not rated: no tooth carries the load inside the working range"}, None)
    space = search.space
    at_max = float(report.min_safety_factor)
    width = space.face_width_for(at_max, search.min_safety)
    safety = at_max * width / space.thickness_max_m
    weakest = report.weakest_tooth
    attrs.update(face_width_m=width, min_safety_factor=safety, safety_at_max_width=at_max,
                 weakest_tooth=f"{weakest['gear']} {weakest['index']}",
                 weakest_theta_deg=_deg(report.weakest_theta_rad))
    pair = replace(built, design=replace(built.design, body=space.body(point.hub_wall_m, width)))
    try:
        stroke = simulate_pair(cut_pair_of(pair, "candidate"), search.requirements, search.actuator_mass_kg,
                               actuator=search.actuator, motor_damping_N_s_per_m=search.motor_damping_N_s_per_m)
    except (InvalidDesign, InfeasibleDesign) as exc:
        return Evaluation(point, {**attrs, "verdict": Verdict.NOT_SIMULATED, "reason": f"not simulated: {exc}"},
                          None, pair)
    cut, ideal = stroke.as_cut.jump_height_m, stroke.ideal.jump_height_m
    # The peak leg force shows what the CVT still does: the jump of an ideal actuator hardly
    # depends on the ratio, the peak force it takes to reach it does.
    attrs.update(jump_as_cut_m=cut, jump_designed_m=ideal, jump_as_cut_rel=cut / ideal - 1.0,
                 liftoff_as_cut=stroke.liftoff("as_cut"),
                 peak_output_force_as_cut_N=stroke.as_cut.peak_output_force_N,
                 peak_output_force_designed_N=stroke.ideal.peak_output_force_N)
    strong = safety >= search.min_safety * (1.0 - SAFETY_REL)
    attrs["verdict"] = Verdict.FEASIBLE if strong else Verdict.WEAK
    if not strong:
        attrs["reason"] = (f"the weakest tooth's safety factor is {safety:.3g} at the largest face width "
                           f"{space.thickness_max_m * 1e3:.3g} mm, under {search.min_safety:g}")
    score = cut if strong else cut - WEAK_PENALTY_M
    attrs["score"] = score
    return Evaluation(point, attrs, score, pair)


def evaluate(search: GearSearch, trial: optuna.Trial) -> TrialOutcome:
    """One trial: the point it draws, evaluated (:func:`evaluate_point`)."""
    result = evaluate_point(search, search.space.suggest(trial))
    attrs = {k: v for k, v in result.attrs.items() if k != "reason"}
    if result.score is None:
        return TrialOutcome(None, reason=result.attrs.get("reason"), attrs=attrs)
    if "reason" in result.attrs:
        attrs["note"] = result.attrs["reason"]
    return TrialOutcome((result.score,), attrs=attrs)


def open_gear_search(search: GearSearch, out, storage: str | None = None, worker: int = 0) -> Search:
    """The search in ``out``, new or resumed (:class:`design_search.optimiser.Search`).

    ``worker`` numbers one of several processes sharing the folder: each
    offsets the sampler's seed by it, so workers started together do not draw
    the same random first trials (the signature keeps the search's own seed).
    """
    seed = None if search.seed is None else search.seed + SEED_STRIDE * worker
    return Search(out, search.signature(), (Direction.MAXIMISE,), sampler=search.sampler, seed=seed,
                  storage=storage)


#: Seed offset between worker processes of one search.
SEED_STRIDE = 7919
#: Seconds between the parent's looks at the journal while worker processes run.
POLL_S = 1.0


def _work(search: GearSearch, out: str, budget: int, storage: str | None, worker: int) -> None:
    """One worker process: trials one at a time until the budget is taken.

    An interrupt ends it quietly (its trial is recorded as interrupted and
    queued again by :class:`~design_search.optimiser.Search`); any other
    failure ends it with one line on stderr and exit status 1.
    """
    try:
        found = open_gear_search(search, out, storage, worker)
        found.run(budget, lambda trial: evaluate(search, trial), jobs=1)
    except KeyboardInterrupt:
        return
    except Exception as exc:  # the parent reports the exit status; this says why
        sys.stderr.write(f"aerotail: error: gear search worker {worker}: {type(exc).__name__}: {exc}\n")
        sys.stderr.flush()
        sys.exit(1)


def run_search(search: GearSearch, found: Search, budget: int, jobs: int = 1, on_done=None,
               storage: str | None = None) -> None:
    """Run ``found`` until ``budget`` trials count, ``jobs`` trials at once.

    One job runs in this process.  More run as that many worker processes
    sharing the folder (the search's claim lock keeps them to the budget):
    the meshing check is Python's work, so threads would share one core
    (measured: two threads finished no more trials a minute than one).
    ``on_done(trial)`` is called here with every trial that finishes, in
    any worker.  The workers end when the budget is taken; one that fails
    ends the others (each trial it held is recovered as interrupted on the
    next run), and so does an interrupt here.

    Raises
    ------
    SearchError
        When a worker process ends with a failure (its traceback is on stderr).
    """
    if jobs <= 1:
        found.run(budget, lambda trial: evaluate(search, trial), jobs=1, on_done=on_done)
        return
    found.recover()
    seen = {t.number for t in found.trials() if t.state.is_finished()}

    def report() -> None:
        for trial in sorted(found.trials(), key=lambda t: t.number):
            if trial.state.is_finished() and trial.number not in seen:
                seen.add(trial.number)
                if on_done is not None:
                    on_done(trial)

    context = multiprocessing.get_context("spawn")
    workers = [context.Process(target=_work, args=(search, str(found.folder), budget, storage, index),
                               name=f"gear-search-worker-{index}", daemon=True) for index in range(jobs)]
    try:
        for worker in workers:
            worker.start()
        while any(w.is_alive() for w in workers):
            report()
            broken = [w for w in workers if w.exitcode not in (None, 0)]
            if broken:
                raise SearchError(f"worker process {broken[0].name} (pid {broken[0].pid}) ended with exit code "
                                  f"{broken[0].exitcode}; run the search again to carry on")
            time.sleep(POLL_S)
        report()
        broken = [w for w in workers if w.exitcode != 0]
        if broken:
            raise SearchError(f"worker process {broken[0].name} (pid {broken[0].pid}) ended with exit code "
                              f"{broken[0].exitcode}; run the search again to carry on")
    finally:
        for worker in workers:
            if worker.is_alive():
                worker.terminate()
        for worker in workers:
            if worker.pid is not None:
                worker.join(WORKER_JOIN_S)
                if worker.is_alive():
                    worker.kill()
                    worker.join(WORKER_JOIN_S)


#: Seconds a stopped worker process is given to end before it is killed.
WORKER_JOIN_S = 10.0
