"""The command and output blocks of a markdown page, as the README's contract marks them.

A fenced block whose info string is ``sh`` holds commands the README test runs;
``sh long`` holds commands too long for the suite (only their names are
checked); ``text output`` shows the standard output of the last command of the
``sh`` block right above it.  Any other tag (``toml``, ``python``, ``json``,
``text``) is left alone, except a shell's name (``bash``, ``console``,
``shell`` ...) or no tag at all: such a block would escape the test, so it is
reported as a problem of the page.  So is a ``sh`` line that only changes
its shell (``cd``, ``export``, ``X=1``): each line runs in a shell of its
own, from its section's folder, so the change would not reach the next line.

Sections are the page's top-level parts: a ``#`` or ``##`` heading and
everything under it down to the next one (its ``###`` parts included), so the
blocks of one section may use what its earlier blocks made.  A page read
``whole`` (``docs/tour.md``) is one section.

The test (``tests/docs/test_readme*.py``) and ``scripts/readme_outputs.py``
both read pages with :func:`read_page`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

#: Info string of a block of commands the test runs.
COMMANDS_TAG = "sh"
#: Info string of a block of commands the test does not run (a CFD solve, the set-up, a whole study).
LONG_TAG = "sh long"
#: Info string of the output block that follows a ``sh`` block.
OUTPUT_TAG = "text output"
#: First words of info strings that name a shell: a block tagged so is neither run nor ignored.
SHELL_WORDS = frozenset({"sh", "bash", "shell", "console", "zsh", "fish", "ksh", "dash", "terminal",
                         "shell-session", "sh-session", "shellsession", "bash-session", "powershell",
                         "pwsh", "ps1", "cmd", "bat", "batch"})
#: A line of a ``sh`` block that would run the set-up: it belongs in a ``sh long`` block.
SETUP_RE = re.compile(r"(^|[\s;&|(])(\./)?scripts/setup\.sh\b")

#: First words of a ``sh`` line whose effect would not reach the next line (each line runs in its own shell).
SHELL_STATE_WORDS = frozenset({"cd", "pushd", "popd", "export", "unset", "source", ".", "set", "alias"})
_ASSIGNMENT_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*=")

_FENCE_RE = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")
_HEADING_RE = re.compile(r"^ {0,3}(?P<marks>#{1,6})(?:[ \t]+(?P<text>.*?))?[ \t]*#*[ \t]*$")
#: The line that names the version which made a page's outputs (``scripts/readme_outputs.py`` writes it).
VERSION_LINE_RE = re.compile(r"Outputs below are from aerotail (?P<version>\S+) \(commit (?P<commit>[^)\s]+)\),"
                             r" made by scripts/readme_outputs\.py; numbers agree within 0\.1 %\.")
#: The version line as the script writes it.
VERSION_LINE = ("Outputs below are from aerotail {version} (commit {commit}), made by "
                "scripts/readme_outputs.py; numbers agree within 0.1 %.")


@dataclass(frozen=True)
class Fence:
    """One fenced block: its info string (runs of spaces collapsed), lines and body.

    ``start`` and ``end`` are the 1-based lines of the opening and closing
    fences; ``body`` the lines between them, the fence's indentation removed.
    """

    tag: str
    start: int
    end: int
    indent: str
    body: tuple[str, ...]


@dataclass(frozen=True)
class Command:
    """One command of a block: its text (``\\`` continuations joined) and the line it starts on."""

    text: str
    line: int


@dataclass(frozen=True)
class Output:
    """A ``text output`` block: its fences' lines (1-based), indentation and shown text."""

    start: int
    end: int
    indent: str
    text: str


@dataclass(frozen=True)
class CommandBlock:
    """A ``sh`` or ``sh long`` block, its commands and the output block that follows it."""

    long: bool
    start: int
    end: int
    commands: tuple[Command, ...]
    output: Output | None


@dataclass(frozen=True)
class Section:
    """A top-level part of a page: its heading (``line`` 1-based) and its command blocks in order.

    ``tour`` marks the tour: a page read whole, or a section whose heading has the word.
    """

    title: str
    line: int
    blocks: tuple[CommandBlock, ...]
    tour: bool = False

    @property
    def runnable(self) -> tuple[CommandBlock, ...]:
        """The blocks the test runs (tagged ``sh``)."""
        return tuple(b for b in self.blocks if not b.long)

    @property
    def long_blocks(self) -> tuple[CommandBlock, ...]:
        """The blocks the test only names (tagged ``sh long``)."""
        return tuple(b for b in self.blocks if b.long)



@dataclass(frozen=True)
class VersionLine:
    """Where a page names the version that made its outputs (``line`` 1-based)."""

    line: int
    version: str
    commit: str


@dataclass(frozen=True)
class Page:
    """A markdown page read by the contract.

    ``name`` is how messages name the page (its path from the repository
    root); ``problems`` are the page's blocks that break the contract, each
    message starting with ``name:line:``.
    """

    name: str
    path: Path
    lines: tuple[str, ...]
    fences: tuple[Fence, ...]
    sections: tuple[Section, ...]
    version_lines: tuple[VersionLine, ...]
    problems: tuple[str, ...]

    @property
    def blocks(self) -> tuple[CommandBlock, ...]:
        """Every command block of the page, in order."""
        return tuple(b for s in self.sections for b in s.blocks)


def fences_of(lines: list[str] | tuple[str, ...]) -> tuple[list[Fence], list[tuple[int, str]]]:
    """The fenced blocks of ``lines`` and the line numbers of fences left open at the end.

    A fence closes on a line of the same character, at least as long, with
    nothing after it but spaces (CommonMark's rule; any indentation is taken).
    """
    fences: list[Fence] = []
    unclosed: list[tuple[int, str]] = []
    index = 0
    while index < len(lines):
        match = _FENCE_RE.match(lines[index])
        if not match or (match["fence"][0] == "`" and "`" in match["info"]):
            index += 1
            continue
        fence, indent = match["fence"], match["indent"]
        closing = re.compile(r"^\s*" + re.escape(fence[0]) + "{" + str(len(fence)) + r",}\s*$")
        end = next((j for j in range(index + 1, len(lines)) if closing.match(lines[j])), None)
        if end is None:
            unclosed.append((index + 1, " ".join(match["info"].split())))
            break
        body = tuple(line[len(indent):] if line.startswith(indent) else line.lstrip()
                     for line in lines[index + 1:end])
        fences.append(Fence(" ".join(match["info"].split()), index + 1, end + 1, indent, body))
        index = end + 1
    return fences, unclosed


def commands_of(fence: Fence) -> tuple[tuple[Command, ...], list[str]]:
    """The commands of a command block and the problems of its lines (without the page's name).

    Blank lines and comment lines (first character ``#``) are skipped; a line
    ending in ``\\`` continues on the next one, joined with one space.
    """
    commands: list[Command] = []
    problems: list[str] = []
    pending: list[str] = []
    first_line = 0
    for offset, raw in enumerate(fence.body):
        number = fence.start + 1 + offset
        text = raw.strip()
        if not pending and (not text or text.startswith("#")):
            continue
        if not pending:
            first_line = number
        if text.endswith("\\"):
            pending.append(text[:-1].rstrip())
            continue
        pending.append(text)
        commands.append(Command(" ".join(p for p in pending if p), first_line))
        pending = []
    if pending:
        problems.append(f"{first_line}: the block ends inside a command continued with \\")
    elif not commands:
        problems.append(f"{fence.start}: a `{fence.tag}` block with no command")
    return tuple(commands), problems


def _tag_problem(fence: Fence) -> str | None:
    """Why a fence's tag breaks the contract, or None."""
    if not fence.tag:
        return (f"{fence.start}: a fenced block with no tag (commands are `sh` or `sh long`, outputs "
                "`text output`, anything else its language: `toml`, `python`, `json`, `text`)")
    words = fence.tag.split()
    if words[0].lower() in SHELL_WORDS and fence.tag not in (COMMANDS_TAG, LONG_TAG):
        return (f"{fence.start}: a block tagged `{fence.tag}` is neither run nor checked: "
                f"tag it `{COMMANDS_TAG}` (run by the test) or `{LONG_TAG}` (too long for it)")
    if words[0].lower() == "text" and words[1:] and fence.tag != OUTPUT_TAG:
        return f"{fence.start}: unknown tag `{fence.tag}` (an output block is `{OUTPUT_TAG}`)"
    return None


def _only_blank_between(lines: tuple[str, ...], after: int, before: int) -> bool:
    """Whether the lines strictly between 1-based lines ``after`` and ``before`` are blank."""
    return all(not line.strip() for line in lines[after:before - 1])


def read_page(path: Path, name: str | None = None, whole: bool = False) -> Page:
    """Read a markdown page: its fences, sections, command blocks, version lines and problems.

    ``whole`` makes the page one section (a tour page); otherwise each ``#``
    or ``##`` heading starts one.  ``name`` defaults to the path as given.
    """
    path = Path(path)
    name = name if name is not None else str(path)
    lines = tuple(path.read_text(encoding="utf-8").splitlines())
    fences, unclosed = fences_of(lines)
    problems = [f"{line}: a `{tag}` fence is never closed" for line, tag in unclosed]
    inside = set()
    for fence in fences:
        inside.update(range(fence.start, fence.end + 1))
    if unclosed:
        inside.update(range(unclosed[0][0], len(lines) + 1))

    headings: list[tuple[int, str]] = []
    versions: list[VersionLine] = []
    for number, line in enumerate(lines, start=1):
        if number in inside:
            continue
        heading = _HEADING_RE.match(line)
        if heading and len(heading["marks"]) <= 2:
            headings.append((number, (heading["text"] or "").strip()))
        for match in VERSION_LINE_RE.finditer(line):
            versions.append(VersionLine(number, match["version"], match["commit"]))

    blocks: list[CommandBlock] = []
    previous: Fence | None = None
    previous_block: CommandBlock | None = None
    for fence in fences:
        problem = _tag_problem(fence)
        if problem:
            problems.append(problem)
        if fence.tag == OUTPUT_TAG:
            follows = (previous is not None and previous_block is not None and previous.tag == COMMANDS_TAG
                       and _only_blank_between(lines, previous.end, fence.start))
            if not follows:
                problems.append(f"{fence.start}: a `{OUTPUT_TAG}` block must follow a `{COMMANDS_TAG}` block "
                                "with only blank lines between (an illustration is tagged `text`)")
            elif any(line.lstrip().startswith(("```", "~~~")) for line in fence.body):
                problems.append(f"{fence.start}: an output block cannot show a fence line")
            else:
                output = Output(fence.start, fence.end, fence.indent, "\n".join(fence.body))
                blocks[-1] = CommandBlock(False, previous_block.start, previous_block.end,
                                          previous_block.commands, output)
        elif fence.tag in (COMMANDS_TAG, LONG_TAG):
            commands, command_problems = commands_of(fence)
            problems.extend(command_problems)
            if fence.tag == COMMANDS_TAG:
                for command in commands:
                    if SETUP_RE.search(command.text):
                        problems.append(f"{command.line}: the set-up runs in a `{LONG_TAG}` block, "
                                        f"not `{COMMANDS_TAG}`: {command.text}")
                    words = command.text.split()
                    if words[0] in SHELL_STATE_WORDS or all(_ASSIGNMENT_RE.match(w) for w in words):
                        problems.append(f"{command.line}: `{command.text}` would not reach the next line: "
                                        "each line runs in its own shell from the section's folder")
            blocks.append(CommandBlock(fence.tag == LONG_TAG, fence.start, fence.end, commands, None))
        previous = fence
        previous_block = blocks[-1] if fence.tag in (COMMANDS_TAG, LONG_TAG) and blocks else None

    sections = _sections(lines, headings, blocks, whole)
    problems.sort(key=lambda p: int(p.split(":", 1)[0]))
    return Page(name, path, lines, tuple(fences), sections, tuple(versions),
                tuple(f"{name}:{p}" for p in problems))


def _sections(lines: tuple[str, ...], headings: list[tuple[int, str]], blocks: list[CommandBlock],
              whole: bool) -> tuple[Section, ...]:
    """The command blocks grouped by the headings that start sections."""
    if whole:
        title = headings[0][1] if headings else "(the page)"
        return (Section(title, headings[0][0] if headings else 1, tuple(blocks), True),)
    starts = list(headings)
    if not starts or starts[0][0] > 1:
        starts.insert(0, (1, "(top of the page)"))
    sections = []
    for index, (line, title) in enumerate(starts):
        stop = starts[index + 1][0] if index + 1 < len(starts) else len(lines) + 1
        inside = tuple(b for b in blocks if line <= b.start < stop)
        tour = re.search(r"\btour\b", title, re.IGNORECASE) is not None
        sections.append(Section(title, line, inside, tour))
    return tuple(s for s in sections if s.blocks)
