"""Checks of single parameters, raising :class:`InvalidDesign` with the field."""

from __future__ import annotations

import math
import numbers

from geomtools.errors import InvalidDesign


def require_positive(field: str, value, what: str, unit: str = "") -> float:
    """``value`` as a float if it is a finite real number above zero.

    Parameters
    ----------
    field : str
        Design-record name of the parameter (``"tail_radius_m"``).
    what : str
        How the message names it ("tail radius L").
    unit : str
        Unit quoted after the value ("m"); empty for a pure number.

    Raises
    ------
    InvalidDesign
        For a bool, a non-number, NaN or infinity, zero or a negative value.
    """
    value = require_finite(field, value, what)
    if value <= 0:
        unit_text = f" {unit}" if unit else ""
        raise InvalidDesign(field, f"{what} must be positive, got {value:g}{unit_text}")
    return float(value)


#: The largest drag coefficient any input may claim.  Bluff bodies reach
#: about 2 to 3 in uniform flow and the rig's effective values of a spinning
#: tail 2.8 to 4.9; a C_d above this is a typing error, not a design.
MAX_CD = 10.0


def require_cd(field: str, value, what: str = "C_d") -> float:
    """``value`` as a float if it is a drag coefficient in (0, :data:`MAX_CD`].

    Raises
    ------
    InvalidDesign
        For a non-number, NaN or infinity, zero or a negative value, or one
        above :data:`MAX_CD`.
    """
    cd = require_positive(field, value, what)
    if cd > MAX_CD:
        raise InvalidDesign(field, f"{what} {cd:g} is above {MAX_CD:g}, beyond any drag coefficient")
    return cd


def require_count(field: str, value, what: str, low: int, high: int) -> int:
    """``value`` as an int if it is an integer in ``[low, high]``.

    Raises
    ------
    InvalidDesign
        For a bool, a non-integer, or one outside the range (quoting both).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidDesign(field, f"{what} must be an integer, got {value!r}")
    if not low <= value <= high:
        raise InvalidDesign(field, f"{what} must be from {low} to {high}, got {value}")
    return int(value)


def require_finite(field: str, value, what: str, unit: str = "") -> float:
    """``value`` as a float if it is a finite real number (of any sign).

    The parameters are those of :func:`require_positive`.

    Raises
    ------
    InvalidDesign
        For a bool, a non-number, NaN or infinity (the value is quoted as given).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        unit_text = f" {unit}" if unit else ""
        raise InvalidDesign(field, f"{what} must be a finite number, got {value!r}{unit_text}")
    return float(value)


def require_preset(field: str, table, name, what: str):
    """The entry of ``table`` called ``name``, case and surrounding spaces ignored.

    Parameters
    ----------
    field : str
        Design-record name of the parameter (``"material"``).
    table : mapping of str to object
        The presets, keyed by lower-case name.
    name : str
        The name asked for (``"PETG"``, ``" pla "``).
    what : str
        How the message names a preset ("print material").

    Raises
    ------
    InvalidDesign
        For a name that is not a string or not a key of ``table``, listing
        the names there are.
    """
    key = name.strip().lower() if isinstance(name, str) else None
    if key not in table:
        raise InvalidDesign(field, f"unknown {what} {name!r}; choose one of {', '.join(sorted(table))}")
    return table[key]
