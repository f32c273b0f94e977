"""The search for the drag inducer whose spinning tail makes the most torque.

Each trial draws a design from a :class:`~design_search.di_space.DISpace`,
builds it exactly as ``aerotail di build`` does (every check at
construction), and measures it at the search's fidelity:

- ``cfd``: the tail case (``aerotail cfd tail-case``) at the operating
  point, serial, on the search's preset; the objective is its torque, the
  mean over the stopping window, with its band;
- ``model``: the mass-averaged-velocity torque of the design's outline with
  the catalogue C_d of its film's shape (instant; it cannot see what the
  film's depth does, which is why it screens and does not decide).

With ``screen = "model"`` a ``cfd`` trial first reports its model torque
(step 0), with ``screen = "coarse"`` the torque of a coarse tail case
(:data:`COARSE_SCREEN`), and Optuna's percentile pruner stops the trials
whose screen falls in the lower half of those already measured; they are
kept as ``pruned`` with their screen value.  Which screen pays is measured
by ``benchmarks/bench_search.py --screens`` (docs/di-search.md).  With a second objective, ``mass``, the search
also minimises the printed mass of the DI pair (frames and films) and keeps
a Pareto front.

Each trial's files are in ``trials/NNNN/`` (``design/`` as ``di build``
writes it, ``tail-case/``); the tables and the best design are written by
:func:`write_outputs`.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import asdict, dataclass, field, replace
from enum import StrEnum
from pathlib import Path

import optuna

from cfd_cases.records import CaseState
from cfd_cases.rotor import write_tail_case
from cfd_cases.rotor_results import rotor_result
from cfd_cases.runner import run_case
from cfd_cases.spec import preset as make_preset
from design_search.di_space import VARIABLES, DISpace, a2_params
from design_search.optimiser import Direction, Sampler, Search, TrialOutcome, TrialRecord
from drag_inducers.build import build_di_set, write_di_set
from drag_inducers.design_record import DesignRecord
from drag_inducers.rig import CATALOGUE_CD, RIG_OMEGA_RAD_PER_S
from drag_inducers.ranking.torque import tail_torques
from geomtools.cores import CorePool
from geomtools.errors import InvalidDesign
from geomtools.outdir import OutputKind
from geomtools.records import Schema

__all__ = ["FILM_SHEET_KG_PER_M2", "RESULT_COLUMNS", "SEARCH_OUTPUT", "SEARCH_SCHEMA", "DISearch", "Fidelity",
           "Screen", "best_trial", "coarse_mesh", "copy_best", "evaluate", "open_search", "pair_mass_kg", "reference_trial", "run_tail_case", "trial_table"]

SEARCH_SCHEMA = Schema("aerotail-search", 1)
#: Areal mass of the film, kg/m^2: a 50 um heat-shrink PVC sheet at
#: 1.38 g/cm^3 (the films are modelled 1 mm thick for the CFD; the printed
#: pair's mass counts the sheet as it is).
FILM_SHEET_KG_PER_M2 = 50e-6 * 1380.0
#: Trials the pruner lets through before it judges a screen.
SCREEN_STARTUP = 4
TRIALS_DIR = "trials"
#: The file in ``best/`` naming the trial it is a copy of.
BEST_MARKER = "trial.txt"
#: What a search folder holds (:mod:`geomtools.outdir`): it is resumed, not
#: staged, so the trials of a killed search stay where they are.
SEARCH_OUTPUT = OutputKind("search folder", ("search.journal", "search.json"),
                           (TRIALS_DIR, "best", ".best.tmp", "pictures", "confirm", "trials.csv", "search.json",
                            "search.journal", "search.journal.lock", "search.lock"),
                           marks=(("search.json", "schema", SEARCH_SCHEMA.name),))


class Fidelity(StrEnum):
    MODEL = "model"
    CFD = "cfd"


class Screen(StrEnum):
    NONE = "none"
    MODEL = "model"
    COARSE = "coarse"


#: The coarse tail case of ``screen = "coarse"``: the search's mesh with
#: cells 1 / 0.6 times larger, one refinement level less at the body and the
#: wake, and at most 150 iterations (the window 25 from iteration 100), about
#: a tenth of a ci tail case's time.
COARSE_SCREEN = {"base_factor": 0.6, "levels_less": 1, "max_iterations": 150, "cd_rule_start": 100,
                 "cd_window": 25}


#: The rotating zone's reach past the rotor, in D, of a tail case (``cfd tail-case --zone-gap``).
DEFAULT_ZONE_GAP = 0.5
#: The coarsest refinement level of a screen: the rotating zone needs two
#: wake cells past the rotor's ends, which its default gap gives from level 2.
MIN_SCREEN_LEVEL = 2


def coarse_mesh(mesh):
    """The screen's mesh made from the search's (:data:`COARSE_SCREEN`)."""
    c = COARSE_SCREEN
    return replace(mesh, base_cells_per_length=mesh.base_cells_per_length * c["base_factor"],
                   surface_level=max(MIN_SCREEN_LEVEL, mesh.surface_level - c["levels_less"]),
                   wake_level=max(MIN_SCREEN_LEVEL, mesh.wake_level - c["levels_less"]),
                   max_iterations=min(mesh.max_iterations, c["max_iterations"]),
                   cd_rule_start=min(mesh.cd_rule_start, c["cd_rule_start"]),
                   cd_window=min(mesh.cd_window, c["cd_window"]))


@dataclass(frozen=True)
class DISearch:
    """What a drag-inducer search is asked for (its signature is all but the budget and the workers).

    Parameters
    ----------
    space : DISpace
    fidelity : Fidelity
    preset : str
        The tail cases' mesh preset (``ci``, ``standard``, ``accurate``).
    settings : dict
        Overrides of the preset's numbers, as ``cfd tail-case --set`` takes.
    omega_rad_per_s : float
        The operating point (150 rad/s on the rig).
    screen : Screen
    mass : bool
        Also minimise the pair's mass (two objectives).
    sampler : Sampler or None
        None for TPE with one objective, NSGA-II with two.
    seed : int or None
    start_from_a2 : bool
        Make the rig's a.2 the first trial (the reference a gain is measured
        against), when the space holds it.
    """

    space: DISpace = field(default_factory=DISpace)
    fidelity: Fidelity = Fidelity.CFD
    preset: str = "ci"
    settings: dict = field(default_factory=dict)
    omega_rad_per_s: float = RIG_OMEGA_RAD_PER_S
    screen: Screen = Screen.NONE
    mass: bool = False
    sampler: Sampler | None = None
    seed: int | None = None
    start_from_a2: bool = True

    def __post_init__(self):
        object.__setattr__(self, "fidelity", Fidelity(self.fidelity))
        object.__setattr__(self, "screen", Screen(self.screen))
        if self.sampler is not None:
            object.__setattr__(self, "sampler", Sampler(self.sampler))
        if self.screen is not Screen.NONE and self.fidelity is Fidelity.MODEL:
            raise InvalidDesign("screen", f"a {self.screen} screen before model trials screens nothing: "
                                          "use --screen none")
        if not (math.isfinite(self.omega_rad_per_s) and 0.01 <= abs(self.omega_rad_per_s) <= 5000):
            raise InvalidDesign("omega_rad_per_s", f"|omega| must be 0.01 to 5000 rad/s, got {self.omega_rad_per_s:g}")
        self.mesh()  # the preset and its overrides, checked now

    def mesh(self):
        return make_preset(self.preset, **self.settings)

    @property
    def objectives(self) -> tuple[str, ...]:
        return ("torque_Nm", "mass_kg") if self.mass else ("torque_Nm",)

    @property
    def directions(self) -> tuple[Direction, ...]:
        return (Direction.MAXIMISE, Direction.MINIMISE) if self.mass else (Direction.MAXIMISE,)

    def chosen_sampler(self) -> Sampler:
        if self.sampler is not None:
            return self.sampler
        return Sampler.NSGA2 if self.mass else Sampler.TPE

    def signature(self) -> dict:
        mesh = asdict(self.mesh()) if self.fidelity is Fidelity.CFD else None
        return {"kind": "drag-inducer", "space": self.space.to_record(), "fidelity": str(self.fidelity),
                "preset": self.preset if self.fidelity is Fidelity.CFD else None, "mesh": mesh,
                "omega_rad_per_s": self.omega_rad_per_s, "screen": str(self.screen), "objectives": list(self.objectives),
                "sampler": str(self.chosen_sampler()), "seed": self.seed, "start_from_a2": self.start_from_a2}


def _model_torque(design, omega: float) -> float:
    result = tail_torques(design.frame, design.style, cd=CATALOGUE_CD[design.film.kind], omega_rad_per_s=omega,
                          tail_radius_m=design.tail.tail_radius_m)
    return float(result.tau_amv_Nm)


def pair_mass_kg(record: dict) -> float:
    """The printed mass of the DI pair: two frames and two films (sheet area from the CFD shell)."""
    thickness = record["inputs"]["film"]["thickness_m"]
    sheet_m2 = record["film_volume_m3"] / thickness
    return 2.0 * (record["frame_mass_kg"] + sheet_m2 * FILM_SHEET_KG_PER_M2)


def _derived(design) -> dict:
    return {"n_ribs": design.frame.n_ribs, "rim_m": design.frame.rim_m,
            "frontal_area_m2": design.frame.frontal_area_m2}


def evaluate(search: DISearch, folder: Path, trial: optuna.Trial, pool: CorePool | None = None) -> TrialOutcome:
    """One trial: draw, build, screen, measure (see the module notes).

    ``pool``: the cores shared with other work; the tail case waits for one.
    """
    design = search.space.suggest(trial)
    attrs = _derived(design)
    for key, value in attrs.items():
        trial.set_user_attr(key, value)
    model = _model_torque(design, search.omega_rad_per_s)
    attrs["model_torque_Nm"] = model
    if search.fidelity is Fidelity.MODEL and not search.mass:
        # The design's checks ran as it was made; the model needs no solid.
        return TrialOutcome((model,), attrs={**attrs, "fidelity": "model", "torque_Nm": model})
    built = build_di_set(design)
    mass = pair_mass_kg(built.record)
    attrs["mass_kg"] = mass
    if search.fidelity is Fidelity.MODEL:
        return TrialOutcome((model, mass), attrs={**attrs, "fidelity": "model", "torque_Nm": model})
    if search.screen is Screen.MODEL:
        trial.report(model, 0)
        if trial.should_prune():
            return TrialOutcome(None, pruned=True, attrs={**attrs, "fidelity": "screen (model)"})
    trial_dir = folder / TRIALS_DIR / f"{trial.number:04d}"
    write_di_set(built, trial_dir / "design", preview=False)
    record = DesignRecord.from_record(trial_dir / "design" / "design.json")
    if search.screen is Screen.COARSE:
        screened = run_tail_case(search, record, trial_dir / "screen-case", coarse_mesh(search.mesh()),
                                 f"trial-{trial.number:04d}-screen", pool)
        attrs["screen_torque_Nm"] = screened
        if screened is None:
            return TrialOutcome(None, reason="the coarse screen's tail case failed", attrs=attrs)
        trial.report(screened, 0)
        if trial.should_prune():
            return TrialOutcome(None, pruned=True, attrs={**attrs, "fidelity": "screen (coarse tail case)"})
    options = {"name": f"trial-{trial.number:04d}", "omega_rad_per_s": search.omega_rad_per_s, "mesh": search.mesh(),
               "preset_name": search.preset, "n_procs": 1}
    case = write_tail_case(record, options, trial_dir / "tail-case", overwrite=True)
    outcome = run_case(case, n_procs=1, pool=pool)
    attrs.update(folder=f"{TRIALS_DIR}/{trial.number:04d}", case_status=str(outcome.status),
                 fidelity=f"cfd ({search.preset})")
    if outcome.status is CaseState.FAILED:
        return TrialOutcome(None, reason=f"tail case failed: {outcome.reason}", attrs=attrs)
    result = rotor_result(case)
    attrs.update(torque_Nm=result["torque_Nm"], torque_uncertainty_Nm=result["torque_uncertainty_Nm"],
                 cells=result.get("cells"), iterations=result.get("iterations"))
    if outcome.status is CaseState.NOT_CONVERGED:
        attrs["case_note"] = outcome.reason
    torque = result["torque_Nm"]
    return TrialOutcome((torque, mass) if search.mass else (torque,), attrs=attrs)


def run_tail_case(search: DISearch, record: DesignRecord, folder: Path, mesh, name: str,
                  pool: CorePool | None = None) -> float | None:
    """Write and run a tail case of a built design on ``mesh``; its torque, or None if it failed."""
    # The rotating zone reaches two wake cells past the rotor's ends (the
    # writer's rule): on a coarse mesh that is more than the default half D.
    wake_cell_D = 1.0 / (mesh.base_cells_per_length * 2 ** mesh.wake_level)
    options = {"name": name, "omega_rad_per_s": search.omega_rad_per_s, "mesh": mesh, "preset_name": search.preset,
               "n_procs": 1, "zone_gap_factor": max(DEFAULT_ZONE_GAP, 2.0 * wake_cell_D * 1.01)}
    case = write_tail_case(record, options, folder, overwrite=True)
    if run_case(case, n_procs=1, pool=pool).status is CaseState.FAILED:
        return None
    return rotor_result(case)["torque_Nm"]


def open_search(search: DISearch, out, storage: str | None = None) -> Search:
    """The search in ``out`` (new or resumed), with a.2 queued first on a new one."""
    pruner = (optuna.pruners.PercentilePruner(50.0, n_startup_trials=SCREEN_STARTUP, n_warmup_steps=0)
              if search.screen is not Screen.NONE else None)
    opened = Search(out, search.signature(), search.directions, sampler=search.chosen_sampler(), seed=search.seed,
                    storage=storage, pruner=pruner)
    if search.start_from_a2 and not opened.trials():
        params = a2_params(search.space)
        if params is not None:
            opened.study.enqueue_trial(params, user_attrs={"reference": "a.2"})
    return opened


# --------------------------------------------------------------------------- outputs

#: Columns of ``trials.csv`` after the variables.
RESULT_COLUMNS = ("rim_fraction", "torque_Nm", "torque_uncertainty_Nm", "mass_kg", "model_torque_Nm",
                  "screen_torque_Nm", "fidelity",
                  "status", "counted", "case_status", "reason", "seconds", "retry_of", "reference", "folder")


def _value(row: TrialRecord, key: str):
    if key in VARIABLES:
        if key in row.params:
            return row.params[key]
        return row.attrs.get(key)
    if key == "rim_fraction":
        return row.params.get(key)
    if key == "status":
        return row.status
    if key == "counted":
        return row.counted
    if key == "reason":
        return row.attrs.get("reason") or row.attrs.get("interrupted") or row.attrs.get("case_note")
    return row.attrs.get(key)


def trial_table(records: list[TrialRecord]) -> list[dict]:
    """One row a trial: ``trial``, every variable, the results (see :data:`RESULT_COLUMNS`)."""
    return [{"trial": r.number, **{key: _value(r, key) for key in (*VARIABLES, *RESULT_COLUMNS)}} for r in records]


def reference_trial(records: list[TrialRecord]) -> TrialRecord | None:
    """The complete trial of the rig's a.2 (the reference trial 0 of :func:`open_search`), or None."""
    return next((r for r in records if r.attrs.get("reference") == "a.2" and r.status == "complete" and r.values),
                None)


def best_trial(records: list[TrialRecord]) -> TrialRecord | None:
    """The complete trial of the most torque (the first objective)."""
    complete = [r for r in records if r.status == "complete" and r.values]
    return max(complete, key=lambda r: r.values[0]) if complete else None


def copy_best(out: Path, best: TrialRecord | None) -> Path | None:
    """Copy the best trial's design and tail case to ``out/best`` (replacing an earlier best)."""
    if best is None or not best.attrs.get("folder"):
        return None
    source = out / best.attrs["folder"]
    target = out / "best"
    marker = target / BEST_MARKER
    if marker.is_file() and marker.read_text().strip() == str(best.number) and \
            ((target / "preview.png").is_file() or not (source / "preview.png").is_file()):
        return target  # already this trial's, preview and all
    staging = out / ".best.tmp"
    shutil.rmtree(staging, ignore_errors=True)
    shutil.copytree(source / "design", staging)
    if (source / "tail-case").is_dir():
        shutil.copytree(source / "tail-case", staging / "tail-case", symlinks=True)
    if (source / "preview.png").is_file():  # drawn for the search's pictures
        shutil.copy2(source / "preview.png", staging / "preview.png")
    (staging / BEST_MARKER).write_text(f"{best.number}\n")
    shutil.rmtree(target, ignore_errors=True)
    staging.rename(target)
    return target
