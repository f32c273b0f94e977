"""The kinds of folder the commands write, by their records, to tell one from another.

:func:`~aerotail.cli._common.claim_out` hands :func:`known_kinds` to
:func:`geomtools.outdir.claim_folder`, so that a command told to write into a
folder another command made refuses it in one line naming what it holds
and the command that wrote it (or, with ``--overwrite``, replaces it).

Each kind here is its writer's own kind cut down to the records and marks
that recognise it, so that naming a folder needs none of the writers'
modules (the study's alone takes seconds to import); the tests hold each
entry to the kind its writer uses.
"""

from __future__ import annotations

from geomtools.outdir import OutputKind

__all__ = ["FOLDER_KINDS", "known_kinds"]


def _kind(what: str, command: str, records: tuple[str, ...],
          marks: tuple[tuple[str, str, str], ...] = ()) -> OutputKind:
    return OutputKind(f"{what} of 'aerotail {command}'", records, records, marks=marks)


#: The command (its words after ``aerotail``) -> the folder it writes, by record.
FOLDER_KINDS = {
    "di build": _kind("T-frame DI part set", "di build", ("design.json",),
                      (("design.json", "kind", "t-frame-di"),)),
    "di shape": _kind("catalogue shape part set", "di shape", ("design.json",),
                      (("design.json", "kind", "catalogue-shape"),)),
    "di search": _kind("DI search", "di search", ("search.json",),
                       (("search.json", "schema", "aerotail-search"),)),
    "gears build": _kind("gear pair", "gears build", ("mesh_check.json",)),
    "gears spur": _kind("spur gear", "gears spur", ("gear.json",)),
    "gears choose": _kind("gear choice", "gears choose", ("choice.json",)),
    "gears search": _kind("gear search", "gears search", ("search.json",),
                          (("search.json", "schema", "aerotail-gear-search"),)),
    "rank": _kind("ranking", "rank", ("ranking.json",), (("ranking.json", "schema", "aerotail-rank"),)),
    "study run": _kind("study", "study run", ("study.json", "frame_optimisation.json")),
    "cfd case": _kind("CFD case", "cfd case', 'cfd rotor-case' or 'cfd tail-case", ("case.json",)),
    "prints": _kind("print set", "prints", ("manifest.json",), (("manifest.json", "schema", "aerotail-prints"),)),
}


def known_kinds() -> tuple[OutputKind, ...]:
    """Every kind of :data:`FOLDER_KINDS` (for ``claim_folder``'s ``known``)."""
    return tuple(FOLDER_KINDS.values())
