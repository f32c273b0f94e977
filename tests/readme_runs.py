"""Run the command blocks of a page as the README's contract says, for its test and its output script.

Each section runs in its own fresh folder under ``/tmp`` holding only a link
``examples`` to the repository's ``examples/``; each command line runs in its
own ``bash -e`` from that folder (a ``cd`` or an ``export`` does not carry to
the next line), with the repository's ``.venv/bin`` first on ``PATH``,
``AEROTAIL_EXAMPLES`` unset, 80 columns and no standard input.  A command that
exits non-zero, or runs longer than its timeout, ends the section's run with
:class:`CommandFailed`, naming the page, line and command.

``sh long`` blocks are not run: :func:`long_block_problems` asks each of
their ``aerotail`` commands for its ``--help`` (all in one process, by the
function the ``aerotail`` script calls), and checks that the scripts they
name are in the repository.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import signal
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from readme_blocks import SETUP_RE, CommandBlock, Page, Section, read_page
from readme_compare import output_differences

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = REPO / ".venv" / "bin"
#: The longest one command of a ``sh`` block may run.
COMMAND_TIMEOUT_S = 300.0
#: Lines of a failed command's standard error quoted in its failure.
STDERR_TAIL_LINES = 20
#: Environment variables a README run does not inherit (item 4 of the contract, and forced colours).
DROPPED_VARIABLES = ("AEROTAIL_EXAMPLES", "PYTHONHOME", "FORCE_COLOR", "CLICOLOR_FORCE", "PYTHONPATH")
_OPERATORS = frozenset("();<>|&")
_WRAPPERS = frozenset({"time", "nohup", "env", "command", "exec"})
_SCRIPT_DIRS = ("scripts/", "benchmarks/", "examples/")


def pages(repo: Path = REPO) -> list[Page]:
    """The pages the contract covers: README.md, then each docs/*.md (docs/tour.md read whole)."""
    found = [read_page(repo / "README.md", "README.md")]
    for path in sorted((repo / "docs").glob("*.md")):
        found.append(read_page(path, path.relative_to(repo).as_posix(), whole=path.name == "tour.md"))
    return found


def environment() -> dict[str, str]:
    """The environment of a README command: this one's, as after ``. .venv/bin/activate``."""
    env = {k: v for k, v in os.environ.items() if k not in DROPPED_VARIABLES}
    env["PATH"] = os.pathsep.join([str(VENV_BIN), env.get("PATH", "")]).rstrip(os.pathsep)
    env["VIRTUAL_ENV"] = str(VENV_BIN.parent)
    env["COLUMNS"] = "80"
    return env


@contextmanager
def fresh_folder(repo: Path = REPO) -> Iterator[Path]:
    """An empty folder under /tmp with the link ``examples`` -> the repository's examples/, removed after."""
    with tempfile.TemporaryDirectory(prefix="readme-", dir="/tmp") as name:
        folder = Path(name)
        (folder / "examples").symlink_to(repo / "examples", target_is_directory=True)
        yield folder


@dataclass(frozen=True)
class Ran:
    """One command's run: exit status (None if it timed out), outputs and seconds."""

    returncode: int | None
    stdout: str
    stderr: str
    seconds: float


def run_command(command: str, folder: Path, timeout_s: float = COMMAND_TIMEOUT_S) -> Ran:
    """Run one command line with ``bash -e`` in ``folder``; past ``timeout_s`` its process group is killed."""
    start = time.monotonic()
    proc = subprocess.Popen(["bash", "-e", "-c", command], cwd=folder, env=environment(),
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
        returncode: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        returncode = None
    return Ran(returncode, stdout, stderr, time.monotonic() - start)


class CommandFailed(Exception):
    """A command of a ``sh`` block exited non-zero, ran past its timeout, or was not run (the set-up)."""

    def __init__(self, message: str, page: str, line: int, command: str):
        super().__init__(message)
        self.page, self.line, self.command = page, line, command


def command_failed(page: str, line: int, command: str, ran: Ran, timeout_s: float) -> CommandFailed:
    """The failure of a command that ran: its place, how it ended and its standard error's tail."""
    tail = "\n".join(ran.stderr.rstrip().splitlines()[-STDERR_TAIL_LINES:]) or "(nothing on stderr)"
    how = (f"ran past its {timeout_s:g} s and was stopped" if ran.returncode is None
           else f"exited {ran.returncode} after {ran.seconds:.1f} s")
    return CommandFailed(f"{page}:{line}: `{command}` {how}; its stderr ends:\n{tail}", page, line, command)


@dataclass(frozen=True)
class BlockRun:
    """A ``sh`` block's run: the standard output of its last command and the block's seconds."""

    block: CommandBlock
    stdout: str
    seconds: float


def run_section(page: str, section: Section, folder: Path,
                timeout_s: float = COMMAND_TIMEOUT_S) -> list[BlockRun]:
    """Run a section's ``sh`` blocks in order in ``folder``; the first failure raises :class:`CommandFailed`."""
    for block in section.runnable:
        for command in block.commands:
            if SETUP_RE.search(command.text):
                raise CommandFailed(f"{page}:{command.line}: `{command.text}` is not run: the set-up belongs in "
                                    "a `sh long` block", page, command.line, command.text)
    runs = []
    for block in section.runnable:
        seconds = 0.0
        ran = None
        for command in block.commands:
            ran = run_command(command.text, folder, timeout_s)
            seconds += ran.seconds
            if ran.returncode != 0:
                raise command_failed(page, command.line, command.text, ran, timeout_s)
        runs.append(BlockRun(block, ran.stdout if ran else "", seconds))
    return runs


def run_differences(page: str, runs: list[BlockRun]) -> list[str]:
    """Each output block of a page that disagrees with its command's run, as one message."""
    found = []
    for run in runs:
        if run.block.output is None:
            continue
        differences = output_differences(run.block.output.text, run.stdout)
        if differences:
            command = run.block.commands[-1]
            found.append(f"{page}:{run.block.output.start}: the output shown for `{command.text}` "
                         f"(line {command.line}) differs from the run's:\n    " + "\n    ".join(differences))
    return found


def simple_commands(text: str) -> list[list[str]]:
    """The simple commands of a command line, as words (operators and redirections end a command's words)."""
    lexer = shlex.shlex(text, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    commands: list[list[str]] = [[]]
    ended = False
    for word in lexer:
        if word and set(word) <= _OPERATORS:
            ended = not set(word) <= set(";|&()")
            if not ended:
                commands.append([])
            continue
        if not ended:
            commands[-1].append(word)
    return [c for c in commands if c]


def aerotail_command_names(text: str) -> list[list[str]]:
    """The words naming each ``aerotail`` command of a line: ``['cfd', 'run', 'cases/x']`` of
    ``aerotail cfd run cases/x --np 2`` (the words before its first option)."""
    found = []
    for words in simple_commands(text):
        while words and ("=" in words[0] and not words[0].startswith("=") or words[0] in _WRAPPERS):
            words = words[1:]
        if words and os.path.basename(words[0]) == "aerotail":
            names = []
            for word in words[1:]:
                if word.startswith("-"):
                    break
                names.append(word)
            found.append(names)
    return found


#: Asks ``aerotail.cli.main`` (what the ``aerotail`` script runs) for each command's ``--help`` in one
#: process: the argument lists come as JSON on stdin, each one's status and last error line go out.
_HELP_CHECK = """
import contextlib, io, json, sys
from aerotail.cli import main
verdicts = []
for names in json.load(sys.stdin):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main([*names, "--help"])
        except SystemExit as stop:
            status = stop.code
    lines = err.getvalue().strip().splitlines()
    verdicts.append([status, lines[-1] if lines else ""])
print(json.dumps(verdicts))
"""


def help_failures(commands: list[tuple[str, ...]], repo: Path = REPO) -> dict[tuple[str, ...], str]:
    """The ``aerotail`` commands (by their words) whose ``--help`` does not exit 0, with the error line.

    They are asked in one process of the repository's ``.venv`` python, from a fresh folder.
    """
    unique = list(dict.fromkeys(commands))
    if not unique:
        return {}
    with fresh_folder(repo) as folder:
        proc = subprocess.run([str(VENV_BIN / "python"), "-c", _HELP_CHECK], cwd=folder, env=environment(),
                              input=json.dumps([list(c) for c in unique]), capture_output=True, text=True,
                              timeout=COMMAND_TIMEOUT_S)
    if proc.returncode != 0:
        raise RuntimeError(f"asking aerotail for its commands' help failed: {proc.stderr.strip()[-2000:]}")
    verdicts = json.loads(proc.stdout.strip().splitlines()[-1])
    return {names: f"status {status}: {line}" for names, (status, line) in zip(unique, verdicts) if status != 0}


def long_block_problems(page: str, blocks: tuple[CommandBlock, ...] | list[CommandBlock],
                        repo: Path = REPO) -> list[str]:
    """What is wrong with a page's ``sh long`` blocks: an ``aerotail`` command whose ``--help`` fails,
    or a script under scripts/, benchmarks/ or examples/ that is not in the repository."""
    named = [(command, tuple(names)) for block in blocks for command in block.commands
             for names in aerotail_command_names(command.text)]
    failures = help_failures([names for _, names in named], repo)
    problems = [f"{page}:{command.line}: `{shlex.join(['aerotail', *names])} --help` fails "
                f"({failures[names]}) in `{command.text}`" for command, names in named if names in failures]
    for block in blocks:
        for command in block.commands:
            for words in simple_commands(command.text):
                for word in words:
                    if (word.startswith(_SCRIPT_DIRS) and word.endswith((".sh", ".py"))
                            and not (repo / word).is_file()):
                        problems.append(f"{page}:{command.line}: `{word}` is not in the repository")
    return sorted(problems, key=lambda p: int(p.split(":")[1]))


def aerotail_version() -> str:
    """The installed aerotail's version, from ``aerotail --version`` (``aerotail, version 0.1.0``)."""
    with fresh_folder() as folder:
        ran = run_command("aerotail --version", folder, 60.0)
    if ran.returncode != 0 or not ran.stdout.split():
        raise RuntimeError(f"`aerotail --version` failed: {ran.stderr.strip()}")
    return ran.stdout.split()[-1]


def short_commit(repo: Path = REPO) -> str:
    """The repository's HEAD commit, abbreviated (``git rev-parse --short HEAD``)."""
    proc = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=repo, capture_output=True, text=True,
                          timeout=30)
    if proc.returncode != 0:
        raise RuntimeError(f"`git rev-parse --short HEAD` failed: {proc.stderr.strip()}")
    return proc.stdout.strip()


def section_failure(page: str, section: Section, timeout_s: float = COMMAND_TIMEOUT_S) -> str | None:
    """Run a section in a fresh folder: why it fails (a command, or outputs that differ), or None."""
    with fresh_folder() as folder:
        try:
            runs = run_section(page, section, folder, timeout_s)
        except CommandFailed as failed:
            return str(failed)
    differences = run_differences(page, runs)
    if not differences:
        return None
    return "\n".join(differences) + "\n(if the run is right: .venv/bin/python scripts/readme_outputs.py rewrites them)"


def section_id(page: Page, section: Section) -> str:
    """A test id naming a section: ``README.md:111:a-ten-minute-tour``."""
    slug = re.sub(r"[^a-z0-9]+", "-", section.title.lower()).strip("-")[:40]
    return f"{page.name}:{section.line}:{slug}"


def sections_outside_tours(found: list[Page], part: int, parts: int) -> list[tuple[Page, Section]]:
    """Every ``parts``-th section with ``sh`` blocks outside the tours, from the ``part``-th (0-based):
    the README's sections spread over test files that workers run side by side."""
    every = [(p, s) for p in found for s in p.sections if s.runnable and not s.tour]
    return every[part::parts]
