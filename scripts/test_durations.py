"""Write tests/durations.json, each test file's total seconds, from a pytest JUnit XML report.

Run: .venv/bin/python -m pytest -n 2 --junitxml=/tmp/suite.xml && .venv/bin/python scripts/test_durations.py /tmp/suite.xml

The suite starts its files longest first (tests/conftest.py), so that two
workers finish together; refresh the file when tests are added or slowed.
Times are of the run given: a shared machine's load weighs on them, so
only their order matters.
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def file_of(case: ET.Element) -> str | None:
    """The test file of a ``testcase``: from its ``file`` attribute, else its dotted ``classname``."""
    if case.get("file"):
        return case.get("file")
    name = case.get("classname") or ""
    parts = name.split(".")
    for end in range(len(parts), 0, -1):
        candidate = Path(*parts[:end]).with_suffix(".py")
        if (ROOT / candidate).is_file():
            return candidate.as_posix()
    return None


def main() -> None:
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    totals: dict[str, float] = defaultdict(float)
    for case in ET.parse(sys.argv[1]).getroot().iter("testcase"):
        path = file_of(case)
        if path is not None:
            totals[path] += float(case.get("time") or 0.0)
    ordered = dict(sorted(((k, round(v, 1)) for k, v in totals.items()), key=lambda kv: -kv[1]))
    out = ROOT / "tests" / "durations.json"
    out.write_text(json.dumps(ordered, indent=1) + "\n")
    print(f"{out}: {len(ordered)} files, {sum(ordered.values()):.0f} s in all; longest "
          + ", ".join(f"{k} {v:.0f} s" for k, v in list(ordered.items())[:5]))


if __name__ == "__main__":
    main()
