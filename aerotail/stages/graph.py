"""Run a study's stages, those marked ``alongside`` in threads of their own.

A stage runs as soon as the stages it needs have finished.  The main chain
(frames, designs, CFD, ranking) runs in the calling thread, so an interrupt
lands where it always did; a stage marked :attr:`Stage.alongside` (the gear
pair, the prints and their slicer runs) runs in a thread beside it, on the
cores the CFD cases leave free (:class:`geomtools.cores.CorePool`).

Every stage is timed: when it started (seconds after the study started),
its wall time, and the CPU time this process and the programs it waited for
used meanwhile, as a share of the machine's cores
(:class:`geomtools.cores.CpuMeter`).  Stages that overlap share the
machine, so a stage's CPU time is that of everything running during it.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future, InvalidStateError
from dataclasses import dataclass

from aerotail.stages.common import Stage, StageInputs, StageResult
from geomtools.cores import CpuMeter, CpuUse

__all__ = ["StageTime", "run_stages"]


@dataclass(frozen=True)
class StageTime:
    """When a stage ran and what the machine did meanwhile."""

    started_s: float
    use: CpuUse
    alongside: bool

    def to_record(self) -> dict:
        return {"started_s": self.started_s, **self.use.to_record(), "alongside": self.alongside}


def run_stages(stages: tuple[Stage, ...], inputs: StageInputs) -> tuple[dict[str, StageResult],
                                                                        dict[str, StageTime]]:
    """Run ``stages`` (each after those it needs); their results and times by key.

    Raises
    ------
    Exception
        The first stage's exception (an interrupt included), once every
        stage already running has ended.
    """
    seen: set[str] = set()
    for stage in stages:
        late = [name for name in (*stage.needs, *stage.after) if name not in seen]
        if late:
            raise ValueError(f"stage {stage.key!r} needs {', '.join(late)}, which must come before it")
        seen.add(stage.key)
    futures: dict[str, Future] = {stage.key: Future() for stage in stages}
    times: dict[str, StageTime] = {}
    origin = time.perf_counter()

    def run(stage: Stage) -> None:
        future = futures[stage.key]
        try:
            for name in stage.after:
                futures[name].result()
            needed = [futures[name].result() for name in stage.needs]
            started = time.perf_counter() - origin
            meter = CpuMeter(inputs.cores.cores)
            result = stage.run(inputs, *needed)
            times[stage.key] = StageTime(started, meter.stop(), stage.alongside)
        except BaseException as exc:
            _settle(future, exc)
        else:
            _settle(future, result=result)

    # Stages alongside start first and wait in their threads for what they need.
    threads = [threading.Thread(target=run, args=(stage,), name=f"stage {stage.key}", daemon=True)
               for stage in stages if stage.alongside]
    for thread in threads:
        thread.start()
    try:
        for stage in stages:
            if not stage.alongside:
                run(stage)
                futures[stage.key].result()
        results = {stage.key: futures[stage.key].result() for stage in stages}
    except BaseException as exc:
        # Stages still waiting for one that will never finish are told so.
        for future in futures.values():
            _settle(future, exc)
        for thread in threads:
            thread.join()
        raise
    for thread in threads:
        thread.join()
    return results, times


def _settle(future: Future, exc: BaseException | None = None, result=None) -> None:
    """Give ``future`` its result or exception, unless it has one already."""
    try:
        if exc is not None:
            future.set_exception(exc)
        else:
            future.set_result(result)
    except InvalidStateError:
        pass
