"""The process table, for tests that check what a run leaves behind."""

import os
from pathlib import Path


def processes_in(folder: Path) -> list[tuple[int, str]]:
    """(pid, name) of every live process whose working folder is ``folder`` or
    inside it; zombies are dead and left out."""
    found = []
    root = str(Path(folder).resolve())
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            cwd = os.readlink(f"/proc/{entry.name}/cwd")
            with open(f"/proc/{entry.name}/stat") as handle:
                stat = handle.read()
        except OSError:
            continue  # it ended while the table was read, or is not ours to look at
        state = stat.rsplit(")", 1)[1].split()[0]
        if (cwd == root or cwd.startswith(root + "/")) and state not in ("Z", "X"):
            found.append((int(entry.name), stat[stat.index("(") + 1:stat.rindex(")")]))
    return found


def alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return False
