"""The file formats a part can be written in, and how a user asks for them.

Every part is written as an STL (the print and CFD format, always); a
user asks for others beside it with ``--formats stl,step,dxf,3mf`` or a
study's ``formats``.  Each command says which it can write: a format it
cannot is refused with that list, never dropped.
"""

from __future__ import annotations

from collections.abc import Iterable
from enum import StrEnum

from geomtools.errors import InvalidDesign

__all__ = ["DEFAULT_FORMATS", "FileFormat", "formats_text", "parse_formats"]


class FileFormat(StrEnum):
    """A part file's format; the value is its file suffix without the dot."""

    #: Triangle mesh, millimetres (every part, always).
    STL = "stl"
    #: B-rep solid (ISO 10303 AP214), millimetres: CAD programs edit it.
    STEP = "step"
    #: Closed 2D outlines, millimetres, one layer per part: laser cutters and sketches.
    DXF = "dxf"
    #: 3D Manufacturing Format: named meshes in millimetres, laid flat for a slicer.
    THREEMF = "3mf"

    @property
    def suffix(self) -> str:
        return f".{self.value}"


#: What every writer writes when no format is asked for.
DEFAULT_FORMATS: tuple[FileFormat, ...] = (FileFormat.STL,)


def formats_text(formats: Iterable[FileFormat]) -> str:
    """``stl,step`` (the form :func:`parse_formats` reads)."""
    return ",".join(f.value for f in formats)


def parse_formats(value, allowed: Iterable[FileFormat], field: str = "formats") -> tuple[FileFormat, ...]:
    """The formats named by ``value``, in :class:`FileFormat` order, STL first
    and always.

    Parameters
    ----------
    value : str, iterable of str or FileFormat, or None
        ``"stl,step,dxf"`` or ``["step", "3mf"]``; None or empty: STL only.
    allowed : iterable of FileFormat
        What the caller can write (STL among them).
    field : str
        The error's field (``formats``); its message names the value and
        what the caller writes, not the field.

    Raises
    ------
    InvalidDesign
        For a name that is no format, or a format the caller cannot write;
        the message lists what it can.
    """
    allowed = tuple(allowed)
    can = formats_text(allowed)
    if value is None:
        names: list = []
    elif isinstance(value, str):
        names = [part.strip() for part in value.split(",")]
        if value.strip() and any(not name for name in names):
            raise InvalidDesign(field, f"{value!r} has an empty name between commas (formats: {can})")
        names = [name for name in names if name]
    elif isinstance(value, Iterable):
        names = list(value)
    else:
        raise InvalidDesign(field, f"expected a comma-separated list such as 'stl,step', got {value!r}")
    chosen = {FileFormat.STL}
    for name in names:
        text = name.value if isinstance(name, FileFormat) else name
        if not isinstance(text, str):
            raise InvalidDesign(field, f"{name!r} is not a format name (formats: {can})")
        try:
            fmt = FileFormat(text.strip().lower().lstrip("."))
        except ValueError:
            known = formats_text(FileFormat)
            raise InvalidDesign(field, f"{text!r} is not a file format (known: {known}); this writes "
                                       f"{can}") from None
        if fmt not in allowed:
            raise InvalidDesign(field, f"this cannot write {fmt.value}; it writes {can}")
        chosen.add(fmt)
    return tuple(f for f in FileFormat if f in chosen)
