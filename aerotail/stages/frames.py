"""The frame stage: the frame optimisation of the study's limits (``frame_optimisation.json``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from aerotail.stages.common import StageInputs, frozen, plain
from drag_inducers.optimise import FrameOptimisation, optimise_frames
from geomtools.records import Schema, write_record

__all__ = ["FRAME_OPTIMISATION_SCHEMA", "FrameStageResult", "frame_stage"]

#: Schema of ``frame_optimisation.json``.
FRAME_OPTIMISATION_SCHEMA = Schema("aerotail-frame-optimisation", 1)


@dataclass(frozen=True)
class FrameStageResult:
    """The optimal frame of every rib count under the study's limits."""

    record: Mapping
    #: The optimisation itself (None for a result read back from its record).
    optimisation: FrameOptimisation | None = field(default=None, compare=False, repr=False)

    @property
    def best(self) -> Mapping | None:
        return self.record.get("best")

    def to_record(self) -> dict:
        return plain(self.record)

    @classmethod
    def from_record(cls, record: Mapping) -> "FrameStageResult":
        return cls(frozen(record))

    def warnings(self) -> list[str]:
        return []


def frame_stage(inputs: StageInputs) -> FrameStageResult:
    """Optimise the frames and write ``frame_optimisation.json`` (first of the study's files)."""
    bar = inputs.progress.stage("optimising frames", 1)
    optimisation = optimise_frames(inputs.spec.limits)
    record = optimisation.to_record()
    write_record(inputs.out / "frame_optimisation.json", FRAME_OPTIMISATION_SCHEMA, record)
    best = record.get("best")
    bar.step("frame optimisation done" + (
        f": best n = {best['n_ribs']}, rim {best['rim_m'] * 100:.3f} cm, "
        f"area {best['area_m2'] * 1e4:.2f} cm^2" if best else ": no feasible frame"))
    return FrameStageResult(frozen(record), optimisation)
