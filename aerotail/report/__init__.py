"""The study report: one self-contained HTML page and its Markdown twin.

:func:`write_report` reads a study's summary record (the ``study.json`` the
pipeline writes) and writes ``report.html`` and ``report.md`` into the study
folder.  Both are rendered from one list of blocks (headings, paragraphs,
tables, picture galleries), so the two always carry the same sections:

1. summary (what a designer came for: which design to build, or why the
evidence cannot decide and what would; the designs the uncertainty cannot
tell apart; the models' gap to the rig; the top three; the ranking chart;
failures and warnings; the gear verdict; the prints), 2. frame optimisation,
3. designs and their previews, 4. CFD, 5. ranking, 6. comparison with the
published ranking, 7. design search, 8. gear pair, 9. slicer figures,
10. warnings, 11. timing, 12. study inputs.

Two designs "cannot be told apart" when their intervals, torque ± its
uncertainty by the ranking's metric, overlap (:mod:`.sections.verdict`).
A table cell without a value shows a dash, and a line under the table says
why for each column that has one (:class:`~aerotail.report.blocks.Table`);
labels are worded and values in the unit a reader expects
(:mod:`aerotail.report.wording`), never a record key or ``None``.

A section whose record is absent or empty says so in words.  Every path in the
record is relative to the study folder.  The HTML page embeds each picture as a
base64 data URI and loads nothing from anywhere (its Content-Security-Policy
forbids it); it links only to local files that exist, and names a missing one
in plain text.  Each table sits in a box that scrolls sideways when the table
is wider than the page; each picture fills the text column (up to 880 px) and
links to its file.  A small inline script counts, on load, the pictures that
decoded and writes ``data-images-total`` and ``data-images-ok`` on ``<body>``
(``data-images-expected`` is written by this module), and the tables cut off
at the window's width, the page's sideways overflow and the narrowest
picture's width, for a headless browser to check.  The Markdown twin
references the pictures by relative path, each linked to its file.

A finished study's report is written again from its ``study.json`` alone by
:func:`aerotail.study.write_study_report` (``aerotail study report FOLDER``).

Units: the record is SI; the report shows lengths in mm (a jump height or a
stroke, and any length from half a metre up, in m), areas in cm^2,
volumes in cm^3, masses in g, torques in mN m and angles in degrees, each
column naming its unit.  ``error_*`` of a ranking row are relative errors
against the measured torque, ``(tau_model - tau_measured) / tau_measured``,
shown in percent.
"""

from __future__ import annotations

from pathlib import Path

from aerotail.report.blocks import SECTIONS
from aerotail.report.html import render_html
from aerotail.report.markdown import render_markdown
from aerotail.report.sections import report_blocks
from geomtools.atomic import atomic_write_text

__all__ = ["SECTIONS", "render_html", "render_markdown", "report_blocks", "write_report"]


# --------------------------------------------------------------------------- entry point


def write_report(summary: dict, out_dir) -> dict:
    """Write ``report.html`` and ``report.md`` of a study into its folder.

    Parameters
    ----------
    summary : dict
        The study's summary record (``study.json``); any section may be absent
        or empty, and the report then says so.
    out_dir : path-like
        The study folder.  Every path in the record is relative to it.

    Returns
    -------
    dict
        ``{"html": Path, "markdown": Path}`` of the files written, each
        atomically.
    """
    if not isinstance(summary, dict):
        raise TypeError(f"summary must be a dict (the study's summary record), got {type(summary).__name__}")
    out = Path(out_dir)
    blocks = report_blocks(summary, out)
    paths = {"html": out / "report.html", "markdown": out / "report.md"}
    atomic_write_text(paths["html"], render_html(blocks))
    atomic_write_text(paths["markdown"], render_markdown(blocks))
    return paths
