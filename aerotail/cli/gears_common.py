"""What the ``aerotail gears`` commands share: help-text units, options, the bore, the plot and output-folder rules.

The commands live in :mod:`aerotail.cli.gears` (the group, ``design`` and
``simulate``), :mod:`aerotail.cli.gears_build` (``spur`` and ``build``),
:mod:`aerotail.cli.gears_strength` and :mod:`aerotail.cli.gears_choose`;
each imports these from here, so none but the group imports another.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from aerotail.cli._common import fail, option_group, os_reason, quantity_option
from geomtools.units import UnitError, parse_quantity
from gears import limits
from gears.body import Bore

__all__ = [
    "PLOT_SUFFIXES",
    "RATIO_SPAN",
    "REQUIREMENT_FIELDS",
    "centre_distance_option",
    "help_length",
    "help_mass",
    "help_span",
    "linear_ratio_options",
    "parse_bore",
    "plot_target",
]


def help_length(value_m: float) -> str:
    """A length for a help text: ``0.1 mm``, ``1 m``."""
    return f"{value_m * 1e3:g} mm" if value_m < 1.0 else f"{value_m:g} m"


def help_mass(value_kg: float) -> str:
    """A mass for a help text: ``10 mg``, ``100 kg``."""
    if value_kg < 1e-3:
        return f"{value_kg * 1e6:g} mg"
    return f"{value_kg * 1e3:g} g" if value_kg < 1.0 else f"{value_kg:g} kg"


def help_span(bounds, unit=help_length) -> str:
    """A range for a help text: ``0.1 mm to 1 m``."""
    return f"{unit(bounds[0])} to {unit(bounds[1])}"


#: Fields of :class:`gears.requirements.JumpRequirements` -> the options that set them.
REQUIREMENT_FIELDS = {
    "body_mass_kg": "--body-mass",
    "jump_height_m": "--jump-height",
    "stroke_m": "--stroke",
}

#: The ratio range of :data:`gears.limits.RATIO_RANGE` for a help text.
RATIO_SPAN = f"{limits.RATIO_RANGE[0]:g} to {limits.RATIO_RANGE[1]:g}"


def linear_ratio_options(required: bool):
    """``--g0`` and ``--slope`` of a linear ratio Gr = G0 - R theta (``build`` and ``choose``)."""
    return option_group(
        quantity_option("--g0", "g0", kind="dimensionless", unit="", positive=True, default=None,
                        required=required, example="1.96",
                        help=f"Linear ratio Gr = G0 - R theta: G0, {RATIO_SPAN}."),
        quantity_option("--slope", "slope_per_rad", kind="per_angle", unit="1/rad", default=None,
                        required=required, example="0.306/rad",
                        help=f"Linear ratio: slope R; Gr stays within {RATIO_SPAN} over the turn."),
    )


#: ``--centre-distance`` of a non-circular pair (``build`` and ``choose``).
centre_distance_option = quantity_option(
    "--centre-distance", "centre_distance_m", kind="length", unit="mm", required=True,
    example="3cm", help=f"Distance A between the gear axes, {help_span(limits.CENTRE_DISTANCE_RANGE_M)}.")


def parse_bore(bore_text: str, clearance_m: float, allow_none: bool) -> Bore | None:
    """The shaft hole ``--bore`` names, with ``clearance_m`` on each side.

    ``none`` (a solid body) gives None where ``allow_none``; a pair is
    refused it, as each gear sits on a shaft.

    Raises
    ------
    UsageFailure
        One line against ``--bore``: ``none`` refused, or a size that is not a length.
    """
    if bore_text.strip().lower() == "none":
        if not allow_none:
            fail("--bore", bore_text, "a gear pair needs a bore on each shaft (hex:SIZE or round:SIZE)")
        return None

    def length(text):
        try:
            return parse_quantity(text, "length", "mm")
        except UnitError as exc:
            fail("--bore", bore_text, str(exc))

    return Bore.parse(bore_text, length, clearance_m)


PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")


def plot_target(text: str, option: str = "--plot") -> Path:
    """The image file ``text`` names, checked before any work is done.

    The path is used exactly as given: its suffix names the format (one of
    :data:`PLOT_SUFFIXES`), its folder must exist (it is not created), and
    an existing file there must be a regular file (never a device).  A
    temporary file is made and removed beside it, so that a folder the
    command cannot write into is refused now rather than after the work.

    Raises
    ------
    UsageFailure
        One line against ``option`` naming the value and the reason.
    """
    if not text.strip():
        fail(option, text, "names no file")
    path = Path(text)
    if path.suffix.lower() not in PLOT_SUFFIXES:
        fail(option, text, f"the file's suffix names the image format; use one of "
                           f"{', '.join(PLOT_SUFFIXES)}")
    try:
        if path.is_dir():
            fail(option, text, "is a folder; name an image file")
        if path.exists() and not path.is_file():
            fail(option, text, "exists and is not a regular file")
        folder = path.parent
        if not folder.is_dir():
            fail(option, text, f"the folder {folder} does not exist (it is not created)")
        handle, probe = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
        os.close(handle)
        os.unlink(probe)
    except OSError as exc:
        fail(option, text, f"cannot be written: {os_reason(exc)}")
    return path


