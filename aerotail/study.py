"""The study pipeline: chains the domain stages and decides what is stale.

A study (:mod:`aerotail.studyfile`) runs these stages into one folder:

1. frame optimisation of the study's limits (``frame_optimisation.json``);
2. every design's part set (``designs/NAME/``, its ``design.json`` last);
3. a CFD case per design, run when OpenFOAM is installed: a uniform-flow
   case (``cases/NAME/``), a case of its tail spinning in still air
   (``tail-cases/NAME/``) or both, as ``[cfd] mode`` says;
4. the ranking by the rotating-tail torque models (``ranking.csv``,
   ``ranking.json``, ``ranking.png``), on the CFD C_d or, where the CFD did
   not run, on supplied or catalogue C_d values labelled as such, with the
   tail cases' CFD torque beside them (or ranking, by ``tau_cfd``);
5. the gear pair and its checks (``gears/``);
6. the print parts and their slicer checks (``prints/manifest.json``);
7. with a ``[search]`` table, the design search of the drag inducer and its
   confirmation (``search/``, :mod:`aerotail.stages.search`), last: it uses
   every core;
8. ``study.json`` and the report (``report.html``, ``report.md``).

The gear pair and the prints run alongside the CFD (:mod:`aerotail.stages.graph`),
and the CFD cases side by side on the machine's cores
(:mod:`cfd_cases.side_by_side`).  ``study.json``'s ``timing`` gives each
stage's wall time, and ``cores`` the CPU time and the cores' utilisation of
the whole study and during each stage (when it started, its wall and CPU
seconds, ``utilisation`` = CPU / (wall x cores)).

Every stage writes its records atomically and last, stamped with a content
hash of its inputs; a re-run redoes only what is missing or stale, so a study
killed at any moment (even SIGKILL) loses nothing finished and completes on
the next run.  A design, case or stage that fails is recorded with its
reason and log and left out of the ranking, never ranked silently.
"""

from __future__ import annotations

from pathlib import Path

from aerotail.report import write_report
from aerotail.stages.cfd import cfd_stage
from aerotail.stages.common import Stage, StageInputs, StudyProgress
from aerotail.stages.designs import design_stage
from aerotail.stages.frames import frame_stage
from aerotail.stages.gears import gear_stage
from aerotail.stages.graph import run_stages
from aerotail.stages.prints import prints_stage
from aerotail.stages.ranking import rank_stage
from aerotail.stages.search import search_stage
from aerotail.study_spec import StudySpec
from geomtools.cores import CpuMeter
from geomtools.outdir import OutputKind, claim_folder
from geomtools.records import Fields, Schema, read_record, write_record

__all__ = ["STAGES", "STUDY_OUTPUT", "STUDY_SCHEMA", "StudyProgress", "read_study", "run_study",
           "write_study_report"]

#: Schema of ``study.json``, the study's summary (what the report is made from).
STUDY_SCHEMA = Schema("aerotail-study", 1)

#: The stages, in the order they run: each is given the study's inputs and
#: the results of the stages it names, and owns one section of ``study.json``.
#: The gear pair and the prints need neither the CFD nor the ranking: they
#: run alongside them (:mod:`aerotail.stages.graph`), on the cores the CFD
#: cases leave free.  The gear pair starts once the designs are built:
#: before, both would share one interpreter's Python work for no gain.
STAGES = (
    Stage("frame_optimisation", "frame optimisation", frame_stage),
    Stage("designs", "designs", design_stage, needs=("frame_optimisation",)),
    Stage("cfd", "cfd", cfd_stage, needs=("designs",)),
    Stage("ranking", "ranking", rank_stage, needs=("designs", "cfd")),
    Stage("gears", "gears", gear_stage, alongside=True, after=("designs",)),
    Stage("prints", "prints", prints_stage, needs=("designs", "gears"), alongside=True),
    Stage("search", "design search", search_stage),
)

#: The sections of ``study.json``, each an object.
STUDY_SECTIONS = ("study", "frame_optimisation", "cfd", "ranking", "gears", "prints", "timing")

#: What a study folder holds at its top level (``geomtools.outdir``); the
#: frame optimisation is written first, so a study killed before its summary
#: is still recognised as one.
STUDY_OUTPUT = OutputKind(
    "study folder", ("study.json", "frame_optimisation.json"),
    ("study.json", "frame_optimisation.json", "report.html", "report.md", "ranking.csv",
     "ranking.json", "ranking.png", "designs", "cases", "tail-cases", "gears", "prints", "search"))


def run_study(spec: StudySpec, out_dir, preview: bool = True, progress: StudyProgress | None = None) -> dict:
    """Run every stage of :data:`STAGES` into ``out_dir`` (module notes) and return the summary.

    Raises
    ------
    InvalidDesign
        For limits the frame optimisation refuses.
    """
    inputs = StageInputs(spec, claim_folder(out_dir, STUDY_OUTPUT), preview, progress or StudyProgress())
    meter = CpuMeter(inputs.cores.cores)
    results, times = run_stages(STAGES, inputs)
    warnings = [line for result in results.values() for line in result.warnings()]
    summary = {"study": {"name": spec.name, "source": spec.source, "inputs": spec.to_record()},
               **{key: result.to_record() for key, result in results.items()},
               "warnings": warnings,
               "timing": {stage.label: times[stage.key].use.wall_s for stage in STAGES},
               "cores": {**meter.stop().to_record(),
                         "stages": {stage.label: times[stage.key].to_record() for stage in STAGES}}}
    bar = inputs.progress.stage("writing the report", 1)
    paths = write_report(summary, inputs.out)
    summary["report"] = {"html": str(paths["html"]), "markdown": str(paths["markdown"])}
    summary["out_dir"] = str(inputs.out)
    write_record(inputs.out / "study.json", STUDY_SCHEMA, summary)
    bar.step(f"report written: {paths['html']}")
    return summary


def read_study(out_dir) -> dict:
    """The summary a finished study wrote, ``OUT/study.json``, checked.

    Raises
    ------
    RecordFileError
        For a missing or broken file, another schema, or a summary that lacks
        a section (naming it) or whose designs or warnings are not lists.
    """
    path = Path(out_dir) / "study.json"
    record = read_record(path, STUDY_SCHEMA, field="out_dir")
    fields = Fields(path, "out_dir")
    for key in STUDY_SECTIONS:
        fields.mapping(fields.entry(record, key), key)
    for key in ("designs", "warnings"):
        if not isinstance(fields.entry(record, key), list):
            fields.fail(f"'{key}' must be a list")
    fields.text(fields.mapping(record["study"], "study").get("name"), "study.name")
    return record


def write_study_report(out_dir) -> dict:
    """Write the report of a finished study again from its ``study.json``, running no stage.

    The report is made from the summary record alone (pictures and linked
    files read from the folder), so a newer release's report of an older run
    needs neither the CFD nor the slicer again.

    Returns
    -------
    dict
        ``{"html": Path, "markdown": Path}`` of the files written.

    Raises
    ------
    RecordFileError
        For a folder without a readable ``study.json`` (:func:`read_study`).
    """
    out = Path(out_dir)
    return write_report(read_study(out), out)
