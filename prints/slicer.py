"""Running PrusaSlicer's command line and reading what it estimates.

Filament (FFF) parts are sliced with::

    prusa-slicer --export-gcode --load CONFIG.ini --output OUT.gcode PART.stl

and the estimates read from the comments PrusaSlicer 2.5.0 writes near the
end of the G-code::

    ; filament used [g] = 0.79
    ; total filament used [g] = 0.79
    ; estimated printing time (normal mode) = 5m 13s

Resin (SLA) parts are sliced with ``--export-sla`` into an ``.sl1`` archive
(a zip of layer images) whose ``config.ini`` holds ``printTime`` (seconds)
and ``usedMaterial`` (millilitres of resin, supports and pad included);
grams are millilitres times the material's density.

PrusaSlicer's command line slices without a display: it never starts its
GTK interface for ``--export-gcode`` or ``--export-sla``, so no X server (or
xvfb) is needed.  It reads no user presets either: everything comes from the
``--load``-ed file.  It prints progress on stdout and errors on stderr
(an object off the bed ends in ``terminate called after throwing an
instance of 'Slic3r::RuntimeError'`` and exit status 134); a failure is
raised as :class:`SliceFailed` carrying the tail of both.  Note that it does
not refuse a part taller than ``max_print_height``: :mod:`prints.checks`
does.
"""

from __future__ import annotations

import configparser
import functools
import re
import shutil
import subprocess
import tempfile
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path

from geomtools.errors import AerotailError, MissingComponent
from geomtools.processes import StallBound, Supervised

__all__ = ["DEFAULT_SLICER", "SLICE_TIMEOUT_S", "SliceFailed", "SliceResult", "find_slicer",
           "parse_duration_s", "read_gcode_estimates", "read_sl1_estimates", "slice_stl", "slicer_version"]

#: The binary looked up on PATH unless a caller names another.
DEFAULT_SLICER = "prusa-slicer"

#: Longest a single slice may take, s.
SLICE_TIMEOUT_S = 300.0
#: No slice is judged hung before it has been silent this long, seconds: its
#: longest stage (G-code export of a large part) prints nothing for a while.
SLICER_STALL_FLOOR_S = 60.0

#: How a missing slicer is put right.
INSTALL_HINT = ("install PrusaSlicer: apt-get install prusa-slicer (Debian/Ubuntu; the project's "
                "scripts/setup.sh does it), or pass the path of a prusa-slicer binary")

#: Lines of stderr/stdout quoted in a failure.
TAIL_LINES = 15


class SliceFailed(AerotailError, RuntimeError):
    """PrusaSlicer exited with an error, timed out or wrote no output.

    Attributes
    ----------
    command : list of str
    returncode : int or None
        None when it timed out.
    stderr_tail, stdout_tail : str
        The last lines of what it printed.
    """

    def __init__(self, message: str, command: list[str], returncode: int | None,
                 stderr_tail: str = "", stdout_tail: str = ""):
        super().__init__(message)
        self.command = command
        self.returncode = returncode
        self.stderr_tail = stderr_tail
        self.stdout_tail = stdout_tail


@dataclass(frozen=True)
class SliceResult:
    """What one slice produced.

    Attributes
    ----------
    output : Path
        The G-code (FFF) or ``.sl1`` archive (SLA).
    technology : {"fff", "sla"}
    print_time_s : float, s
        PrusaSlicer's estimate (normal mode for FFF).
    material_g : float, g
        Filament (FFF) or resin (SLA) used.
    material_ml : float or None, ml
        SLA: resin volume; FFF: filament volume (cm^3 = ml) when reported.
    elapsed_s : float, s
        How long the slicer ran.
    """

    output: Path
    technology: str
    print_time_s: float
    material_g: float
    material_ml: float | None
    elapsed_s: float


def find_slicer(slicer=None) -> Path:
    """The PrusaSlicer binary: ``slicer`` (a name on PATH or a path), or
    :data:`DEFAULT_SLICER` on PATH.

    Raises
    ------
    MissingComponent
        Saying what to install.
    """
    name = str(slicer) if slicer is not None else DEFAULT_SLICER
    candidate = Path(name)
    if candidate.parent != Path(".") or candidate.is_absolute():
        if candidate.is_file() and shutil.which(str(candidate)):
            return candidate.resolve()
        raise MissingComponent(f"the slicer {name!r} does not exist or is not executable; {INSTALL_HINT}")
    found = shutil.which(name)
    if found is None:
        raise MissingComponent(f"the slicer {name!r} is not on PATH; {INSTALL_HINT}")
    return Path(found).resolve()


@functools.lru_cache(maxsize=8)
def _version_of(binary: str) -> str:
    run = subprocess.run([binary, "--help"], capture_output=True, text=True, timeout=60, check=False)
    for line in (run.stdout + "\n" + run.stderr).splitlines():
        if line.startswith("PrusaSlicer"):
            return line.strip()
    raise MissingComponent(f"{binary} --help did not name a PrusaSlicer version (exit status "
                           f"{run.returncode}); is it PrusaSlicer? {INSTALL_HINT}")


def slicer_version(slicer=None) -> str:
    """The version line of ``prusa-slicer --help`` (``"PrusaSlicer-2.5.0+UNKNOWN based on
    Slic3r (with GUI support)"``).  It is the first line on stdout (a trace
    line on stderr comes before it)."""
    return _version_of(str(find_slicer(slicer)))


def _tail(text: str, lines: int = TAIL_LINES) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


_DURATION = re.compile(r"(\d+)\s*([dhms])")
_UNIT_S = {"d": 86400, "h": 3600, "m": 60, "s": 1}


def parse_duration_s(text: str) -> float:
    """Seconds of a PrusaSlicer duration such as ``"1d 2h 3m 4s"`` or ``"6m 26s"``."""
    parts = _DURATION.findall(text)
    if not parts or _DURATION.sub("", text).strip():
        raise ValueError(f"not a PrusaSlicer duration: {text!r}")
    return float(sum(int(n) * _UNIT_S[u] for n, u in parts))


def read_gcode_estimates(path) -> tuple[float, float, float | None]:
    """``(print_time_s, filament_g, filament_cm3)`` from a G-code's comments.

    Raises
    ------
    ValueError
        Naming the file and the comment that is missing.
    """
    path = Path(path)
    values: dict[str, str] = {}
    with path.open("r", errors="replace") as handle:
        for line in handle:
            if line.startswith("; ") and " = " in line:
                key, _, value = line[2:].partition(" = ")
                if key in ("estimated printing time (normal mode)", "filament used [g]",
                           "total filament used [g]", "filament used [cm3]"):
                    values[key] = value.strip()
    if "estimated printing time (normal mode)" not in values:
        raise ValueError(f"{path}: no '; estimated printing time (normal mode) = ...' comment")
    grams_text = values.get("total filament used [g]", values.get("filament used [g]"))
    if grams_text is None:
        raise ValueError(f"{path}: no '; filament used [g] = ...' comment")
    # Several extruders list one value each, comma-separated.
    grams = sum(float(v) for v in grams_text.split(","))
    cm3 = sum(float(v) for v in values["filament used [cm3]"].split(",")) \
        if "filament used [cm3]" in values else None
    return parse_duration_s(values["estimated printing time (normal mode)"]), grams, cm3


def read_sl1_estimates(path) -> tuple[float, float]:
    """``(print_time_s, resin_ml)`` from an ``.sl1`` archive's ``config.ini``."""
    path = Path(path)
    with zipfile.ZipFile(path) as archive:
        text = archive.read("config.ini").decode("utf-8", "replace")
    parser = configparser.ConfigParser()
    parser.read_string("[sl1]\n" + text)
    section = parser["sl1"]
    for key in ("printTime", "usedMaterial"):
        if key not in section:
            raise ValueError(f"{path}: config.ini has no {key}")
    return float(section["printTime"]), float(section["usedMaterial"])


def slice_stl(stl_path, config_path, output_path, technology: str, density_g_per_cm3: float,
              slicer=None, timeout_s: float = SLICE_TIMEOUT_S, stall: StallBound = StallBound(SLICER_STALL_FLOOR_S)
              ) -> SliceResult:
    """Slice one STL (millimetres) with PrusaSlicer and read its estimates.

    Parameters
    ----------
    stl_path, config_path, output_path : path-like
        The part, the ``.ini`` to ``--load`` and the G-code / ``.sl1`` to write.
    technology : {"fff", "sla"}
        Must match the configuration's ``printer_technology``.
    density_g_per_cm3 : float
        SLA: resin density, to turn millilitres into grams (FFF: PrusaSlicer
        reports grams itself from the configuration's ``filament_density``).
    slicer : path-like or None
        The binary (:func:`find_slicer`).
    timeout_s : float, s
        The longest a slice may take in all.
    stall : StallBound
        How long the slicer may go without its log or its output growing
        before it is ended as hung (with every process it started).

    Raises
    ------
    MissingComponent
        When the slicer is not installed.
    SliceFailed
        When it fails, hangs, times out, writes nothing or writes no
        estimates; the message quotes the end of its output.
    """
    if technology not in ("fff", "sla"):
        raise ValueError(f"technology must be 'fff' or 'sla', got {technology!r}")
    binary = find_slicer(slicer)
    output = Path(output_path)
    output.parent.mkdir(parents=True, exist_ok=True)
    partial = output.with_name(f".{output.stem}.partial{output.suffix}")
    partial.unlink(missing_ok=True)
    action = "--export-gcode" if technology == "fff" else "--export-sla"
    # Log level 3 (info) names each stage as it starts: the watchdog's sign of life.
    command = [str(binary), "--loglevel", "3", action, "--load", str(config_path),
               "--output", str(partial), str(stl_path)]
    name = Path(stl_path).name
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="aerotail-slicer-") as folder:
        log = Path(folder) / "slicer.log"

        def progress():
            return tuple(path.stat().st_size if path.exists() else -1 for path in (log, partial))

        proc = Supervised(command, log, bound=stall, progress=progress)
        code = proc.poll()
        while code is None:
            if time.monotonic() - start > timeout_s:
                proc.end()
                partial.unlink(missing_ok=True)
                raise SliceFailed(f"PrusaSlicer did not finish slicing {name} within {timeout_s:g} s",
                                  command, None, _tail(log.read_text(errors="replace")), "")
            time.sleep(0.05)
            code = proc.poll()
        text = _tail(log.read_text(errors="replace"))
    elapsed = time.monotonic() - start
    if proc.hung_after_s is not None:
        partial.unlink(missing_ok=True)
        raise SliceFailed(f"PrusaSlicer hung slicing {name}: no progress for {proc.hung_after_s:.1f} s "
                          f"(bound {stall.seconds(proc.longest_silence_s):.1f} s = {stall.describe()}); it was "
                          "ended", command, code, text, "")
    if code != 0 or not partial.is_file() or partial.stat().st_size == 0:
        partial.unlink(missing_ok=True)
        why = (f"exit status {code}" if code != 0 else "it wrote no output")
        raise SliceFailed(f"PrusaSlicer failed to slice {name} ({why}); its output ends:\n"
                          f"{text or '(empty)'}", command, code, text, "")
    try:
        if technology == "fff":
            print_time, grams, ml = read_gcode_estimates(partial)
        else:
            print_time, ml = read_sl1_estimates(partial)
            grams = ml * density_g_per_cm3
    except (ValueError, KeyError, zipfile.BadZipFile) as exc:
        partial.unlink(missing_ok=True)
        raise SliceFailed(f"PrusaSlicer sliced {Path(stl_path).name} but its output has no estimates: {exc}",
                          command, code, text, "") from None
    partial.replace(output)
    return SliceResult(output=output, technology=technology, print_time_s=print_time, material_g=grams,
                       material_ml=ml, elapsed_s=elapsed)
