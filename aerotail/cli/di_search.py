"""``aerotail di search``: the drag inducer that makes the most torque on the spinning tail.

A thin layer over :mod:`design_search`: it reads the options, opens (or
resumes) the search in ``--out``, runs the trials, and prints the best.
Run the same command on the same folder again to carry on, or with a larger
``--trials`` to go further.
"""

from __future__ import annotations

import dataclasses
import threading

import click

from aerotail.cli._common import (OUT_FOLDER, ItemLog, claimed, design_errors, emit, fail, json_option, progress,
                                  quantity_option)
from aerotail.cli.cfd_options import parse_settings
from design_search.confirm import confirm_search
from design_search.di_search import SEARCH_OUTPUT, DISearch, Fidelity, Screen, evaluate, open_search
from design_search.di_space import CHOICES, DEFAULT_RANGES, VARIABLES, DISpace, read_variable
from design_search.optimiser import Sampler, SearchError
from design_search.outputs import write_confirmation, write_outputs
from design_search.slurm_workers import MAX_WORKERS, submit_workers
from cfd_cases.slurm import TIME_FORMS, BatchOptions, SlurmError, parse_time_limit
from drag_inducers.rig import PUBLISHED_LIMITS
from geomtools.cores import machine_cores
from geomtools.errors import MissingComponent

__all__ = ["search_command"]

FIELD_TO_OPTION = {"frame_length_m": "--frame-length", "max_width_m": "--max-width", "max_reach_m": "--max-reach",
                   "omega_rad_per_s": "--omega", "screen": "--screen", "preset": "--preset", "out": "--out",
                   "limits": "the limits", **{name: f"--set {name}" for name in VARIABLES}}
_SET_HELP = ("A variable's range or choices, NAME=LOW:HIGH or NAME=A,B (n_ribs=2:5, rim_m=5mm:20mm, "
             "dome_depth_ratio=0.8:1.2, film=dome,flat, arch=short, style=2), or a mesh number of the tail "
             "cases as for cfd tail-case (max_iterations=400). Variables: " + ", ".join(VARIABLES) + ".")


def _split_settings(settings) -> tuple[dict, dict, dict]:
    """``--set`` items as (choices, ranges, mesh overrides)."""
    choices, ranges, mesh = {}, {}, []
    for item in settings:
        name, sep, text = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or not name:
            fail("--set", item, "expected NAME=LOW:HIGH, NAME=A,B or NAME=VALUE")
        if name in VARIABLES:
            with design_errors({name: f"--set {name}"}):
                kind, values = read_variable(name, text, length_unit="mm")
            (choices if kind == "choices" else ranges)[name] = values
        else:
            mesh.append(item)
    return choices, ranges, parse_settings(mesh)


@click.command("search")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Search folder: new, empty, or this search's own folder (to resume it).")
@click.option("--trials", type=click.IntRange(1, 10000), default=40, show_default=True,
              help="Budget: trials that finish (complete, pruned or failed for a reason of their own); "
                   "interrupted trials run again and are not counted.")
@click.option("--set", "settings", multiple=True, metavar="NAME=RANGE", help=_SET_HELP)
@quantity_option("--frame-length", "frame_length_m", kind="length", unit="cm", positive=True, default=None,
                 help=f"Frame centre-line length (default {PUBLISHED_LIMITS.frame_length_m * 100:g} cm).")
@quantity_option("--max-width", "max_width_m", kind="length", unit="cm", positive=True, default=None,
                 help=f"Largest frame width (default {PUBLISHED_LIMITS.max_width_m * 100:g} cm).")
@quantity_option("--max-reach", "max_reach_m", kind="length", unit="cm", positive=True, default=None,
                 help=f"Largest frame reach (default {PUBLISHED_LIMITS.max_reach_m * 100:g} cm).")
@quantity_option("--omega", "omega_rad_per_s", kind="angular_speed", unit="rad/s", default="150rad/s",
                 show_default=True, help="The tail's spin at the operating point.")
@click.option("--fidelity", type=click.Choice([str(f) for f in Fidelity]), default="cfd", show_default=True,
              help="cfd: each trial's tail case decides; model: the mass-averaged-velocity torque with the "
                   "catalogue C_d (instant, blind to the film's depth).")
@click.option("--preset", default="ci", show_default=True, help="Mesh preset of the tail cases: ci, standard or accurate.")
@click.option("--screen", type=click.Choice([str(s) for s in Screen]), default="none", show_default=True,
              help="model: prune the trials whose model torque, coarse: whose coarse tail case's torque (a tenth "
                   "of the time), is in the lower half of those measured before their tail case runs.")
@click.option("--objectives", type=click.Choice(["torque", "torque,mass"]), default="torque", show_default=True,
              help="torque,mass also minimises the DI pair's mass (a Pareto front).")
@click.option("--sampler", type=click.Choice([str(s) for s in Sampler]), default=None,
              help="Optuna's sampler (default: tpe with one objective, nsga2 with two; gp needs PyTorch).")
@click.option("--seed", type=int, default=None, help="The sampler's seed.")
@click.option("--jobs", type=click.IntRange(1, 256), default=None,
              help="Trials at once, each on one core (default: the machine's cores).")
@click.option("--storage", default=None, metavar="URL",
              help="A database URL (sqlite:///FILE, postgresql://...) in place of the journal in --out.")
@click.option("--no-a2", "no_a2", is_flag=True, help="Do not run the rig's a.2 as the first trial (the reference).")
@click.option("--confirm/--no-confirm", default=True, show_default=True,
              help="With --fidelity cfd: run the best design and a.2 again on a mesh 1.5 times finer and with the "
                   "other turbulence model, and claim a gain only where it exceeds the summed bands in all three.")
@click.option("--executor", type=click.Choice(["local", "slurm"]), default="local", show_default=True,
              help="slurm: submit --workers search workers as a job array that shares the storage, and return; "
                   "run the command again without it to read back (and confirm) what they did.")
@click.option("--workers", type=click.IntRange(1, MAX_WORKERS), default=2, show_default=True,
              help="With --executor slurm: array tasks, each running one trial at a time.")
@click.option("--partition", default=None, help="With --executor slurm: the Slurm partition.")
@click.option("--time-limit", "time_limit", default="1-00:00:00", show_default=True,
              help="With --executor slurm: each worker's wall-time limit (" + TIME_FORMS + ").")
@click.option("--overwrite", is_flag=True, help="Start the search in --out afresh (its trials are removed), or replace "
                                                         "another command's output there.")
@json_option
def search_command(out_dir, trials, settings, frame_length_m, max_width_m, max_reach_m, omega_rad_per_s, fidelity,
                   preset, screen, objectives, sampler, seed, jobs, storage, no_a2, confirm, executor, workers,
                   partition, time_limit, overwrite, json_out):
    """Search the drag inducer's design space for the most torque on the spinning tail (Optuna, CFD in the loop)."""
    choices, ranges, mesh = _split_settings(settings)
    given = {k: v for k, v in (("frame_length_m", frame_length_m), ("max_width_m", max_width_m),
                               ("max_reach_m", max_reach_m)) if v is not None}
    with design_errors({**FIELD_TO_OPTION, **{k: f"--set {k}" for k in mesh}}):
        limits = dataclasses.replace(PUBLISHED_LIMITS, **given)
        space = DISpace(limits=limits, choices={**CHOICES, **choices}, ranges={**DEFAULT_RANGES, **ranges})
        search = DISearch(space=space, fidelity=fidelity, preset=preset, settings=mesh,
                          omega_rad_per_s=omega_rad_per_s, screen=screen, mass=objectives == "torque,mass",
                          sampler=sampler, seed=seed, start_from_a2=not no_a2)
    # A search refused as it opens leaves no folder behind.
    with claimed(out_dir, SEARCH_OUTPUT, overwrite) as out:
        try:
            found = open_search(search, out, storage=storage)
        except SearchError as exc:
            fail("--storage" if storage else "--out", storage or str(out_dir), str(exc))
    if executor == "slurm":
        command = ["-m", "aerotail.cli", "di", "search", "--out", str(out.resolve()), "--trials", str(trials),
                   "--jobs", "1", "--no-confirm", "--fidelity", fidelity, "--preset", preset, "--screen", screen,
                   "--objectives", objectives, "--omega", f"{omega_rad_per_s!r}rad/s",
                   *[part for item in settings for part in ("--set", item)],
                   *[part for key, value in given.items() for part in (FIELD_TO_OPTION[key], f"{value!r}m")],
                   *(["--sampler", sampler] if sampler else []), *(["--seed", str(seed)] if seed is not None else []),
                   *(["--storage", storage] if storage else []), *(["--no-a2"] if no_a2 else [])]
        with design_errors({"time_limit_s": "--time-limit", "partition": "--partition", "workers": "--workers"}):
            options = BatchOptions(time_limit_s=parse_time_limit(time_limit), partition=partition,
                                   job_name="aerotail-search")
        try:
            submitted = submit_workers(out, command, workers, options)
        except (MissingComponent, SlurmError) as exc:
            fail("--executor", "slurm", str(exc))
        emit({"search": str(out), **submitted, "counted": found.counted(), "budget": trials,
              "next": "when the workers have ended: the same command without --executor slurm"}, json_out,
             title=f"search {out} on Slurm")
        return
    workers = jobs or (1 if fidelity == "model" else machine_cores())
    log = ItemLog(json_out)
    lock = threading.Lock()
    with progress(json_out) as bar:
        task = bar.add_task(f"search: {found.counted()} of {trials} trials", total=trials, completed=found.counted())

        def done(trial) -> None:
            attrs = trial.user_attrs
            with lock:
                write_outputs(search, found, trials, out, pictures=False)
                counted = found.counted()
            bar.update(task, completed=counted, description=f"search: {counted} of {trials} trials")
            log(_trial_line(trial, attrs))

        try:
            found.run(trials, lambda trial: evaluate(search, out, trial), jobs=workers, on_done=done)
        finally:
            with lock:
                record = write_outputs(search, found, trials, out, pictures=True)
        if confirm and search.fidelity is Fidelity.CFD and record.get("confirmation") is None:
            confirmation = _confirm(search, found, out, workers, log, bar)
            if confirmation is not None:
                write_confirmation(out, confirmation)
                record = write_outputs(search, found, trials, out, pictures=True)
    emit(_summary(record, out), json_out, render=_render)


def _render(console, summary: dict) -> None:
    """The search's result for a person: the best beside a.2, the trials, the folder."""
    from rich.table import Table

    def mN(value) -> str:
        return "-" if value is None else f"{value * 1e3:.3f}"

    table = Table(title=f"design search {summary['search']}")
    table.add_column("")
    table.add_column("value", justify="right")
    counts = ", ".join(f"{n} {state}" for state, n in sorted(summary["trials"].items()))
    table.add_row("trials", f"{summary['counted']} of {summary['budget']} counted ({counts})")
    band = summary.get("best_torque_uncertainty_Nm")
    table.add_row("best", f"trial {summary['best_trial']}: {mN(summary['best_torque_Nm'])}"
                  + (f" +- {mN(band)}" if band is not None else "") + f" mN m ({summary.get('best_fidelity')})")
    params = summary.get("best_params") or {}
    table.add_row("best design", ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                                           for k, v in params.items()) or "-")
    table.add_row("a.2", f"{mN(summary.get('a2_torque_Nm'))} mN m")
    gain = summary.get("gain_over_a2")
    table.add_row("gain over a.2", "-" if gain is None else f"{gain * 100:+.1f} %")
    claimed = summary.get("gain_claimed")
    table.add_row("gain confirmed", "not confirmed" if claimed is None else
                  ("yes: beyond the bands, finer and with the other model" if claimed else "no"))
    table.add_row("best design's files", str(summary.get("best_folder") or "-"))
    console.print(table)


def _confirm(search, found, out, workers, log, bar) -> dict | None:
    """The best and a.2 on the finer mesh and with the other model (:mod:`design_search.confirm`)."""
    task = bar.add_task("confirming the best against a.2", total=4)

    def done(case, outcome) -> None:
        bar.advance(task)
        log(f"confirm {case.parent.name} {case.name}: {outcome.status}"
            + (f" ({outcome.reason})" if outcome.reason else ""))

    return confirm_search(search, found, out, jobs=workers, on_done=done, say=log)


def _trial_line(trial, attrs: dict) -> str:
    state = trial.state.name.lower()
    what = ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in trial.params.items())
    if trial.values:
        result = f"{trial.values[0] * 1e3:.3f} mN m"
        band = attrs.get("torque_uncertainty_Nm")
        if band:
            result += f" +- {band * 1e3:.3f}"
    else:
        result = attrs.get("reason") or ("pruned at the screen" if state == "pruned" else state)
    seconds = attrs.get("seconds")
    return f"trial {trial.number} {state}: {result} ({what})" + (f", {seconds:.0f} s" if seconds else "")


def _summary(record: dict, out) -> dict:
    best = record.get("best") or {}
    reference = record.get("reference_a2") or {}
    return {"search": str(out), "trials": record["trials"], "counted": record["counted"], "budget": record["budget"],
            "best_trial": best.get("trial"), "best_torque_Nm": record.get("best_torque_Nm"),
            "best_torque_uncertainty_Nm": best.get("torque_uncertainty_Nm"), "best_fidelity": record.get("best_fidelity"),
            "best_params": best.get("params"), "a2_torque_Nm": reference.get("torque_Nm"),
            "gain_over_a2": record.get("gain_over_a2"), "best_folder": record.get("best_folder"),
            "gain_claimed": (record.get("confirmation") or {}).get("claimed"), "pictures": record.get("pictures")}
