"""Rewrite the example outputs of the README (and docs/) from a real run of their commands.

Run: .venv/bin/python scripts/readme_outputs.py [--check] [PAGE.md ...]

Every ``sh`` block runs as the README test runs it (tests/readme_runs.py: each
section in a fresh folder, ``.venv/bin`` first on PATH); each ``text output``
block is replaced by the standard output of the last command of the block
above it, and each version line by ``Outputs below are from aerotail VERSION
(commit SHORTHASH), made by scripts/readme_outputs.py; numbers agree within
0.1 %.`` (``aerotail --version``, ``git rev-parse --short HEAD``).  Without
pages it does README.md and every docs/*.md that has ``sh`` blocks.

``--check`` only compares, with the test's tolerance, and exits 1 on a
difference.  Either way a page that breaks the contract, or a command that
fails, stops the run with status 1 and nothing written.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from readme_blocks import VERSION_LINE, VERSION_LINE_RE, Page, read_page  # noqa: E402
from readme_runs import (CommandFailed, aerotail_version, fresh_folder, pages, run_section,  # noqa: E402
                         run_differences, short_commit)


def page_of(argument: str) -> Page:
    """The page a command-line argument names (a path; ``tour.md`` is read whole)."""
    path = Path(argument).resolve()
    if not path.is_file():
        raise SystemExit(f"readme_outputs: {argument}: no such file")
    try:
        name = path.relative_to(ROOT).as_posix()
    except ValueError:
        name = argument
    return read_page(path, name, whole=path.name == "tour.md")


def shown_text(stdout: str, indent: str) -> list[str]:
    """The lines an output block shows for a run's standard output: right-stripped, no blank ends."""
    lines = [line.rstrip() for line in stdout.splitlines()]
    while lines and not lines[0]:
        lines.pop(0)
    while lines and not lines[-1]:
        lines.pop()
    return [indent + line if line else line for line in lines]


def dirty_files() -> list[str]:
    """Tracked files changed in the work tree, but for the pages (the commit named is HEAD's)."""
    proc = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    names = [line[3:] for line in proc.stdout.splitlines()]
    return [n for n in names if n != "README.md" and not n.startswith("docs/")]


def refresh(page: Page, version: str, commit: str, check: bool) -> tuple[list[str], bool, bool]:
    """Run a page's blocks; rewrite its outputs and version lines (or only compare them with ``check``).

    Returns the lines to print, whether the page differed from the run, and
    whether it lacks what the script cannot write (its version line).
    """
    report: list[str] = []
    runs = []
    for section in page.sections:
        if not section.runnable:
            continue
        with fresh_folder(ROOT) as folder:
            ran = run_section(page.name, section, folder)
        blocks = "block" if len(ran) == 1 else "blocks"
        report.append(f"{page.name}:{section.line}: {section.title}: {len(ran)} {blocks} ran in "
                      f"{sum(r.seconds for r in ran):.1f} s")
        report.extend(run_differences(page.name, ran))
        runs.extend(r for r in ran if r.block.output)
    agreeing = {id(r) for r in runs if not run_differences(page.name, [r])}
    differs = len(agreeing) < len(runs)

    lines = list(page.lines)
    replaced = []
    for run in runs:
        output, command = run.block.output, run.block.commands[-1]
        new = shown_text(run.stdout, output.indent)
        if not new:
            report.append(f"{page.name}:{output.start}: `{command.text}` printed nothing on stdout")
        if not check and new != lines[output.start:output.end - 1]:
            replaced.append((output, new))
            if id(run) in agreeing:
                report.append(f"{page.name}:{output.start}: the output of `{command.text}` refreshed "
                              "(it agreed within the tolerance)")
    for output, new in sorted(replaced, key=lambda pair: -pair[0].start):
        lines[output.start:output.end - 1] = new

    broken = bool(runs) and not page.version_lines
    if broken:
        report.append(f"{page.name}: no version line; put this line under the tour's heading:\n    "
                      + VERSION_LINE.format(version=version, commit=commit))
    named_now = VERSION_LINE.format(version=version, commit=commit)
    for named in page.version_lines:
        if named.version != version:
            differs = True
            report.append(f"{page.name}:{named.line}: the outputs are said to be from aerotail "
                          f"{named.version}, this is {version}")
        if not check:
            lines[named.line - 1] = VERSION_LINE_RE.sub(lambda _: named_now, lines[named.line - 1])
    if not check and lines != list(page.lines):
        page.path.write_text("\n".join(lines) + "\n", encoding="utf-8")
        beyond = sum(1 for output, _ in replaced if id(next(r for r in runs if r.block.output is output))
                     not in agreeing)
        report.append(f"{page.name}: written: {len(replaced)} output block(s) from this run ({beyond} beyond the "
                      f"tolerance), the version line aerotail {version} (commit {commit})")
    return report, differs, broken


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("pages", nargs="*", help="markdown pages (default: README.md and docs/*.md)")
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 on a difference")
    args = parser.parse_args(argv)
    chosen = [page_of(a) for a in args.pages] if args.pages else [p for p in pages() if any(
        s.runnable for s in p.sections)]
    problems = [p for page in chosen for p in page.problems]
    if problems:
        print("\n".join(problems), file=sys.stderr)
        return 1
    version, commit = aerotail_version(), short_commit()
    dirty = dirty_files()
    if dirty and not args.check:
        print(f"readme_outputs: warning: {len(dirty)} tracked files differ from HEAD ({', '.join(dirty[:5])}): "
              f"the outputs are of the work tree, the line names commit {commit}", file=sys.stderr)
    failed = False
    for page in chosen:
        try:
            report, differs, broken = refresh(page, version, commit, args.check)
        except CommandFailed as error:
            print(f"readme_outputs: {error}", file=sys.stderr)
            return 1
        print("\n".join(report))
        failed = failed or broken or (differs and args.check)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
