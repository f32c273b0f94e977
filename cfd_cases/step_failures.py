"""Why a finished OpenFOAM step failed, from its exit status and its log."""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["log_failure", "step_failure"]


#: Signs of a crash in a log.  The banner every utility prints ("Floating
#: point exception trapping enabled", "sigFpe : Enabling ...") is no crash.
_FATAL = re.compile(r"FOAM FATAL (IO )?ERROR|Floating point exception(?! trapping)|"
                    r"Foam::sigFpe::sigHandler|Segmentation fault|MPI_ABORT")


def log_failure(log: Path) -> str | None:
    """The first sign of a crash in a log, as a short reason, or None."""
    text = log.read_text(errors="replace") if log.is_file() else ""
    match = _FATAL.search(text)
    if not match:
        return None
    times = re.findall(r"^Time = (\S+)", text[:match.start()], re.M)
    where = f" at iteration {times[-1]}" if times else ""
    found = match.group(0)
    if "FATAL" in found:
        lines = [line.strip() for line in text[match.end():match.end() + 600].splitlines() if line.strip()]
        detail = " ".join(line for line in lines[:3] if not line.startswith(("From ", "in file")))
        return f"FOAM FATAL ERROR{where}: {detail[:240]}"
    if "sigFpe" in found or "Floating point" in found:
        return f"floating point exception{where}: the solution diverged"
    if "Segmentation" in found:
        return f"segmentation fault{where}"
    return f"MPI abort{where}"


def step_failure(name: str, cmd: list[str], log: Path, returncode: int) -> str | None:
    """Why a step that ended failed (its exit status, a crash in its log, failed
    mesh checks, unfinished meshing), or None when it did not."""
    reason = log_failure(log)
    if returncode != 0 and reason is None:
        reason = f"{' '.join(cmd)} exited with status {returncode}"
    if reason is not None:
        return f"{name} failed: {reason}"
    if name == "checkMesh":
        text = log.read_text(errors="replace")
        failed = re.search(r"Failed (\d+) mesh checks", text)
        if failed and int(failed.group(1)) > 0:
            # checkMesh marks each failed check's line with "***" ("***Max
            # skewness = 7.66, 1 highly skew faces detected ..."): quote them.
            flagged = [line.strip().lstrip("*").strip() for line in text.splitlines()
                       if line.lstrip().startswith("***")]
            detail = f": {'; '.join(flagged[:3])}" if flagged else ""
            return f"checkMesh failed {failed.group(1)} mesh checks{detail} (see {log.name})"
    if name == "snappyHexMesh":
        return check_snappy(log)
    return None


def check_snappy(log: Path) -> str | None:
    text = log.read_text(errors="replace")
    if "Finished meshing without any errors" in text:
        return None
    if "Finished meshing" in text:
        return "snappyHexMesh finished with mesh errors (see log.snappyHexMesh)"
    return "snappyHexMesh did not finish meshing"
