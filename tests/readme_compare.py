"""Whether an output shown in the README agrees with a real run's, within the README's tolerance.

The rule (README contract, item 3): the two texts agree line for line, after
stripping each line, collapsing runs of spaces to one and runs of a table's
rule characters (``─ ━ ═``, and ``-`` or ``=`` three or more) to one, and
dropping blank lines at either end.  In a line, numbers agree when
``|shown - got| <= max(1e-3 max(|shown|, |got|), u)``, ``u`` one unit in the
last digit the README shows; a number followed by `` s`` (a run time in
seconds) and a path under ``/tmp`` agree with any other of their kind; the
rest of the line must be equal.

A number is a decimal (thousands may be grouped by commas, an exponent may
follow) that does not stand inside a word or a dotted name: the 2 of ``mm2``,
``a.2`` or ``c2`` and the parts of a version ``0.1.0`` are text.
"""

from __future__ import annotations

import re
from decimal import Decimal

#: Relative tolerance of numbers (the README states it as 0.1 %).
RELATIVE = Decimal("1e-3")

_NUMBER = r"[-+]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:[eE][-+]?\d+)?"
_TOKEN_RE = re.compile(
    r"(?P<tmp>/tmp/[^\s'\",;)\]}]*)"
    r"|(?P<seconds>(?<![\w.])" + _NUMBER + r"(?![.,]?\d) ?s\b)"
    r"|(?P<number>(?<![\w.])" + _NUMBER + r"(?![.,]?\d))")
_RULES_RE = re.compile(r"─+|━+|═+|-{3,}|={3,}")
_SPACES_RE = re.compile(r"\s+")


def normalised(line: str) -> str:
    """A line as compared: stripped, runs of spaces and of rule characters collapsed to one."""
    return _SPACES_RE.sub(" ", _RULES_RE.sub(lambda m: m.group(0)[0], line)).strip()


def normalised_lines(text: str) -> list[str]:
    """The lines of ``text`` as compared (:func:`normalised`), without blank lines at either end."""
    lines = [normalised(line) for line in text.splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    return lines


def tokens(line: str) -> list[tuple[str, str]]:
    """A normalised line as (kind, text) pairs: ``text``, ``number``, ``seconds`` or ``tmp``."""
    parts: list[tuple[str, str]] = []
    at = 0
    for match in _TOKEN_RE.finditer(line):
        if match.start() > at:
            parts.append(("text", line[at:match.start()]))
        parts.append((match.lastgroup, match.group(0)))
        at = match.end()
    if at < len(line):
        parts.append(("text", line[at:]))
    return parts


def last_digit_unit(shown: str) -> Decimal:
    """One unit in the last digit of a number as written: ``14.34`` 0.01, ``3.1e-06`` 1e-07, ``209`` 1."""
    value = Decimal(shown.replace(",", ""))
    return Decimal(1).scaleb(value.as_tuple().exponent)


def numbers_agree(shown: str, got: str) -> bool:
    """Whether a number of the README (``shown``) and one of a run (``got``) agree within the tolerance."""
    a, b = Decimal(shown.replace(",", "")), Decimal(got.replace(",", ""))
    tolerance = max(RELATIVE * max(abs(a), abs(b)), last_digit_unit(shown))
    return abs(a - b) <= tolerance


def lines_agree(shown: str, got: str) -> bool:
    """Whether two lines agree once normalised (text equal, numbers within the tolerance, seconds and
    /tmp paths free)."""
    left, right = tokens(normalised(shown)), tokens(normalised(got))
    if [kind for kind, _ in left] != [kind for kind, _ in right]:
        return False
    for (kind, a), (_, b) in zip(left, right):
        if kind == "text" and a != b:
            return False
        if kind == "number" and not numbers_agree(a, b):
            return False
    return True


def output_differences(shown: str, got: str, limit: int = 8) -> list[str]:
    """How the output shown in the README and a run's standard output disagree; empty if they agree.

    Each entry names the line of the shown block (1-based) and both texts;
    at most ``limit`` lines are listed, then a count of the rest.
    """
    left, right = normalised_lines(shown), normalised_lines(got)
    found = []
    if len(left) != len(right):
        found.append(f"{len(left)} lines shown, the run printed {len(right)}")
    for number, (a, b) in enumerate(zip(left, right), start=1):
        if not lines_agree(a, b):
            found.append(f"line {number}: shown {a!r}, got {b!r}")
    if len(left) < len(right):
        found.extend(f"line {n}: not shown, got {b!r}" for n, b in enumerate(right[len(left):], len(left) + 1))
    elif len(left) > len(right):
        found.extend(f"line {n}: shown {a!r}, not printed" for n, a in enumerate(left[len(right):], len(right) + 1))
    if len(found) > limit:
        found = found[:limit] + [f"... and {len(found) - limit} more"]
    return found
