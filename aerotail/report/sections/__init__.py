"""From the summary record to the report's blocks, a module per section.

Each section module turns its part of the study's summary record into blocks;
:func:`report_blocks` puts them in :data:`~aerotail.report.blocks.SECTIONS`
order under their headings.
"""

from __future__ import annotations

from pathlib import Path

from aerotail.report.blocks import SECTIONS, Block, Heading
from aerotail.report.formatting import StudyFiles, section
from aerotail.report.sections.cfd import cfd_section
from aerotail.report.sections.comparison import comparison_section
from aerotail.report.sections.designs import designs_section
from aerotail.report.sections.frames import frames_section
from aerotail.report.sections.gears import gears_section
from aerotail.report.sections.inputs import inputs_section
from aerotail.report.sections.prints import prints_section
from aerotail.report.sections.ranking import ranking_section
from aerotail.report.sections.search import search_section
from aerotail.report.sections.summary import ranking_chart, summary_section
from aerotail.report.sections.timing import timing_section
from aerotail.report.sections.warnings import warning_entries, warnings_section

__all__ = ["report_blocks"]


def report_blocks(summary: dict, out_dir) -> list[Block]:
    """The report as blocks, every section in :data:`SECTIONS` order.

    Parameters
    ----------
    summary : dict
        The study's summary record.
    out_dir : path-like
        The study folder; the record's paths are relative to it.  Pictures are
        read from it here.
    """
    files = StudyFiles(Path(out_dir))
    builders = {
        "inputs": lambda: inputs_section(summary),
        "frames": lambda: frames_section(summary),
        "designs": lambda: designs_section(summary, files),
        "cfd": lambda: cfd_section(summary, files),
        "ranking": lambda: ranking_section(summary, files),
        "comparison": lambda: comparison_section(summary),
        "search": lambda: search_section(summary, files),
        "gears": lambda: gears_section(summary, files),
        "prints": lambda: prints_section(summary, files),
        "timing": lambda: timing_section(summary),
    }
    # Every section but the summary and the warnings first, so that the files
    # they look up are known; then the warnings, which the summary counts.
    built = {anchor: build() for anchor, build in builders.items()}
    chart = ranking_chart(summary, files)
    entries = warning_entries(summary, files)
    built["summary"] = summary_section(summary, files, entries, chart)
    built["warnings"] = warnings_section(entries)
    blocks: list[Block] = [Heading(1, f"aerotail study report: {_study_name(summary)}")]
    for anchor, title in SECTIONS:
        blocks.append(Heading(2, title, anchor))
        blocks.extend(built[anchor])
    return blocks


def _study_name(summary: dict) -> str:
    return str(section(summary, "study").get("name") or "unnamed study")
