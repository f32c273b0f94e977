"""The ranking stage: every built design ranked by the rotating-tail torque
models and, where the study ran tail cases, by the CFD torque of its spinning
tail (``tau_cfd``) beside them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum

from aerotail.stages.cfd import CaseEntry, CaseEntryStatus, CfdStageResult
from aerotail.stages.common import StageInputs, frozen, plain
from aerotail.stages.designs import DesignRow, DesignsResult
from aerotail.study_spec import StudySpec
from drag_inducers.ranking.rows import CFD_METRIC, FINISHED_TAIL_STATUSES, OperatingPoint, RankRow, TailTorque
from drag_inducers.ranking.rank import rank_designs
from drag_inducers.ranking.output import CSV_COLUMNS, plot_ranking, ranking_csv
from drag_inducers.rig import CATALOGUE_CD, CATALOGUE_SHAPE
from drag_inducers.ranking.torque import TorqueModel
from geomtools.errors import InvalidDesign
from geomtools.atomic import atomic_write_text
from geomtools.records import Schema, write_record

__all__ = ["RANKING_SCHEMA", "CdStatus", "RankingStageResult", "rank_stage"]

#: Schema of ``ranking.json``.
RANKING_SCHEMA = Schema("aerotail-ranking", 1)


class CdStatus(StrEnum):
    """Where a ranking row's C_d stands (its ``status``)."""

    #: From the study's CFD, which met the C_d rule.
    CONVERGED = CaseEntryStatus.CONVERGED.value
    #: From the study's CFD, stopped at its iteration cap.
    NOT_CONVERGED = CaseEntryStatus.NOT_CONVERGED.value
    #: Its case is on Slurm: not ranked yet.
    SUBMITTED = CaseEntryStatus.SUBMITTED.value
    RUNNING = CaseEntryStatus.RUNNING.value
    #: Supplied in the study file or from the catalogue.
    OK = "ok"
    #: No C_d: the design or its case failed.
    FAILED = "failed"


@dataclass(frozen=True)
class RankingStageResult:
    """The study's ``ranking`` section (``ranking.csv``, ``.json``, ``.png`` beside it)."""

    record: Mapping

    @property
    def rows(self) -> tuple[Mapping, ...]:
        return tuple(self.record.get("rows") or ())

    def to_record(self) -> dict:
        return plain(self.record)

    @classmethod
    def from_record(cls, record: Mapping) -> "RankingStageResult":
        return cls(frozen(record))

    def warnings(self) -> list[str]:
        return []


def _cd_for(spec: StudySpec, row: DesignRow, cases: dict[str, CaseEntry]) -> dict:
    """What the ranking uses for a built design: ``status``, ``cd``, ``cd_source``,
    ``reason`` and, for a finished CFD case, ``cd_uncertainty`` and its source
    (:func:`cfd_cases.results.case_result`); a C_d supplied in the study file or
    taken from the catalogue has no stated uncertainty (None)."""
    name = row.name
    case = cases.get(name)
    if case is not None:
        if case.status.finished and case.get("cd") is not None:
            label = "converged" if case.status == CaseEntryStatus.CONVERGED else "not converged: iteration cap"
            return {"status": CdStatus(case.status), "cd": case.get("cd"),
                    "cd_source": f"cfd ({spec.cfd.preset} preset, {label})",
                    "cd_uncertainty": case.get("cd_uncertainty"),
                    "cd_uncertainty_source": case.get("cd_uncertainty_source")}
        if case.status.on_slurm:
            return {"status": CdStatus(case.status), "cd": None, "cd_source": "cfd", "reason": case.reason}
        return {"status": CdStatus.FAILED, "cd": None, "cd_source": "cfd",
                "reason": case.reason or f"CFD case {case.status}"}
    supplied = dict(spec.cfd.supplied_cd)
    if name in supplied:
        return {"status": CdStatus.OK, "cd": supplied[name], "cd_source": "supplied in the study file"}
    film = row.figures["film"]
    return {"status": CdStatus.OK, "cd": CATALOGUE_CD[film],
            "cd_source": f"catalogue: published CFD of the {CATALOGUE_SHAPE[film]} ({CATALOGUE_CD[film]:g})"}


def _tail_for(entry: CaseEntry | None) -> TailTorque | None:
    """The CFD torque a tail case entry of the CFD stage gives (None without
    one); an entry whose figures a ranking cannot take is a failed one, its
    reason the refusal."""
    if entry is None:
        return None
    status = str(entry.status)
    finished = status in FINISHED_TAIL_STATUSES
    try:
        return TailTorque(status=status, torque_Nm=entry.get("torque_Nm") if finished else None,
                          uncertainty_Nm=entry.get("torque_uncertainty_Nm") if finished else None,
                          uncertainty_source=entry.get("torque_uncertainty_source"),
                          parts_Nm=entry.get("parts") or {}, omega_rad_per_s=entry.get("omega_rad_per_s"),
                          di_radius_m=entry.get("di_radius_m"), di_count=entry.get("di_count"),
                          origin=entry.case, reason=entry.reason, preset=entry.get("preset"))
    except InvalidDesign as exc:
        return TailTorque(status=CdStatus.FAILED, origin=entry.case, reason=str(exc))


def _agreement(a: dict, head: str) -> dict:
    """A comparison with the measurement as the report reads it."""
    return {"text": head + a["text"],
            "spearman": a["spearman_rho"], "agrees": a["same_place"],
            "disagrees": a["moved"], "discordant_pairs": a["discordant_pairs"],
            "designs": len(a["designs"]), "pairs": a["n_pairs"],
            "discordant": a["n_discordant_pairs"],
            "pairs_with_uncertainty": a["pairs_with_uncertainty"],
            "not_separated_pairs": a["not_separated_pairs"],
            "discordant_not_separated_pairs": a["discordant_not_separated_pairs"],
            "model_rank": a["model_rank"], "measured_rank": a["measured_rank"]}


def rank_stage(inputs: StageInputs, designs: DesignsResult, cfd: CfdStageResult) -> RankingStageResult:
    """Rank the built designs on their C_d; write ``ranking.csv``, ``.json`` and ``.png``."""
    spec, out = inputs.spec, inputs.out
    op = spec.operating
    point = OperatingPoint(omega_rad_per_s=op.omega_rad_per_s, tail_radius_m=op.tail_radius_m,
                           pendulum_moment_Nm=op.pendulum_moment_Nm)
    cases = {c.design: c for c in cfd.cases}
    tails = {c.design: c for c in cfd.tail_cases or ()}
    rows = []
    for row in designs.built:
        design = row.design
        rows.append(RankRow(design=row.name, frame=design.frame, style=design.style,
                            origin=cases[row.name].case if row.name in cases else None,
                            tail=_tail_for(tails.get(row.name)), **_cd_for(spec, row, cases)))
    measured = {k: v for k, v in spec.measured_Nm if any(r.design == k for r in rows)}
    if rows:
        ranking = rank_designs(rows, point, metric=op.metric, measured_torques_Nm=measured or None)
        record = ranking.to_record()
        csv_text = ranking_csv(ranking)
    else:
        ranking = None
        record = {"rows": [], "agreement": None}
        csv_text = ",".join(CSV_COLUMNS) + "\n"
    # Designs that could not be built have no frame: they are listed, unranked.
    for row in designs.rows:
        if not row.built:
            cells = {"design": row.name, "status": CdStatus.FAILED}
            csv_text += ",".join(cells.get(column, "") for column in CSV_COLUMNS) + "\n"
            record["rows"].append({"design": row.name, "status": CdStatus.FAILED, "rank": None,
                                   "cd": None, "cd_source": None, "reason": row.error})
    atomic_write_text(out / "ranking.csv", csv_text)
    write_record(out / "ranking.json", RANKING_SCHEMA, record)
    plot = None
    if ranking is not None and ranking.ranked:
        plot_ranking(ranking, out / "ranking.png",
                     title=f"{spec.name}: torque at {op.omega_rad_per_s:g} rad/s, L = "
                           f"{op.tail_radius_m * 100:g} cm")
        plot = "ranking.png"
    for item in record["rows"]:
        for model in TorqueModel:
            if f"rel_error_{model}" in item:
                item[f"error_{model}"] = item[f"rel_error_{model}"]
        if "rel_error_cfd" in item:
            item["error_cfd"] = item["rel_error_cfd"]
    agreement = None
    if record.get("agreement"):
        agreement = _agreement(record["agreement"], "Against the measured torques: ")
    by_metric = record.get("agreement_by_metric") or {}
    tail_agreement = _agreement(by_metric[CFD_METRIC], "") if CFD_METRIC in by_metric else None
    return RankingStageResult(frozen({"metric": op.metric, "omega_rad_per_s": op.omega_rad_per_s,
            "tail_radius_m": op.tail_radius_m, "speed_m_per_s": op.speed_m_per_s,
            "csv": "ranking.csv", "json": "ranking.json", "plot": plot, "rows": record["rows"],
            "agreement": agreement, "agreement_by_metric": record.get("agreement_by_metric"),
            "separation": record.get("separation"),
            "mean_abs_rel_error": record.get("mean_abs_rel_error"),
            "tail_cfd": record.get("tail_cfd"), "tail_agreement": tail_agreement,
            "style_pairs": record.get("style_pairs")}))
