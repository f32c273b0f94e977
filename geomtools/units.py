"""Physical quantities written as text: ``12cm``, ``1.11g/cm3``, ``0.306/deg``.

A quantity is a number followed, optionally after white space, by a unit
expression.  A unit expression is built from atoms joined by ``*``, ``.`` or
``·`` (product), ``/`` (division, left to right: ``N*s/m`` is N s m^-1) and
parentheses; a leading ``/`` means "one per" (``0.306/rad``).  An atom is a
symbol with an optional SI prefix and an optional integer exponent, written
``cm2``, ``m^2``, ``s-1`` or ``cm²``.

Symbols are matched whole before a prefix is split off, so ``min`` is the
minute, ``mm`` the millimetre and ``mNm`` the milli newton-metre.  Prefixes
(n, u, µ, m, c, d, k, M, G) apply to the SI-style symbols m, g, s, N, Nm, Pa,
J, W, L and rad; deg, rev, rpm, min, h and % take none.

Every unit maps to an SI magnitude and a dimension vector over
(length, mass, time, angle).  Angle is kept as a dimension of its own so that
a torsional stiffness (N m/rad) is not mistaken for a torque (N m), nor a
slope per degree for a plain number.  One unit's SI magnitude is kept as a
power of ten times a float factor, so that decimal inputs convert without
binary round-off: ``120mm`` is exactly the float ``0.12``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from decimal import Decimal

__all__ = [
    "BASE_DIMENSIONS",
    "KINDS",
    "Kind",
    "UnitError",
    "format_quantity",
    "parse_quantity",
    "to_unit",
    "unit_dimension",
]

#: Order of the exponents in a dimension vector.
BASE_DIMENSIONS = ("length", "mass", "time", "angle")

Dimension = tuple[int, int, int, int]


class UnitError(ValueError):
    """A quantity's text could not be read, or it is of the wrong kind.

    The message quotes the text and says what was wrong, for example
    ``'5kg' is a mass, expected a length (m, cm, mm)``.
    """


def _dim(length: int = 0, mass: int = 0, time: int = 0, angle: int = 0) -> Dimension:
    return (length, mass, time, angle)


DIMENSIONLESS: Dimension = _dim()


@dataclass(frozen=True)
class _Unit:
    """One unit: SI magnitude ``10**scale10 * factor`` and a dimension."""

    scale10: int
    factor: float
    dimension: Dimension

    def __mul__(self, other: _Unit) -> _Unit:
        return _Unit(
            self.scale10 + other.scale10,
            self.factor * other.factor,
            tuple(a + b for a, b in zip(self.dimension, other.dimension)),
        )

    def __truediv__(self, other: _Unit) -> _Unit:
        return _Unit(
            self.scale10 - other.scale10,
            self.factor / other.factor,
            tuple(a - b for a, b in zip(self.dimension, other.dimension)),
        )

    def __pow__(self, exponent: int) -> _Unit:
        return _Unit(
            self.scale10 * exponent,
            self.factor**exponent,
            tuple(a * exponent for a in self.dimension),
        )

    def to_si(self, number: Decimal) -> float:
        """SI value of ``number`` of this unit (one rounding when factor is 1)."""
        return float(number.scaleb(self.scale10)) * self.factor

    def from_si(self, value_si: float) -> float:
        """Value in this unit of the SI value ``value_si``."""
        if not math.isfinite(value_si):
            return value_si / self.factor
        return float(Decimal(value_si).scaleb(-self.scale10)) / self.factor


_ONE = _Unit(0, 1.0, DIMENSIONLESS)

# symbol -> (unit, takes an SI prefix)
_SYMBOLS: dict[str, tuple[_Unit, bool]] = {
    "m": (_Unit(0, 1.0, _dim(length=1)), True),
    "g": (_Unit(-3, 1.0, _dim(mass=1)), True),
    "s": (_Unit(0, 1.0, _dim(time=1)), True),
    "N": (_Unit(0, 1.0, _dim(length=1, mass=1, time=-2)), True),
    "Nm": (_Unit(0, 1.0, _dim(length=2, mass=1, time=-2)), True),
    "Pa": (_Unit(0, 1.0, _dim(length=-1, mass=1, time=-2)), True),
    "J": (_Unit(0, 1.0, _dim(length=2, mass=1, time=-2)), True),
    "W": (_Unit(0, 1.0, _dim(length=2, mass=1, time=-3)), True),
    "L": (_Unit(-3, 1.0, _dim(length=3)), True),
    "rad": (_Unit(0, 1.0, _dim(angle=1)), True),
    "deg": (_Unit(0, math.pi / 180.0, _dim(angle=1)), False),
    "rev": (_Unit(0, 2.0 * math.pi, _dim(angle=1)), False),
    "rpm": (_Unit(0, 2.0 * math.pi / 60.0, _dim(time=-1, angle=1)), False),
    "min": (_Unit(0, 60.0, _dim(time=1)), False),
    "h": (_Unit(0, 3600.0, _dim(time=1)), False),
    "%": (_Unit(-2, 1.0, DIMENSIONLESS), False),
}

_PREFIXES: dict[str, int] = {
    "n": -9,
    "u": -6,
    "\u00b5": -6,  # micro sign
    "\u03bc": -6,  # Greek small mu
    "m": -3,
    "c": -2,
    "d": -1,
    "k": 3,
    "M": 6,
    "G": 9,
}

_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_NOT_FINITE = re.compile(r"[+-]?(?:nan|inf(?:inity)?)\b", re.IGNORECASE)
_LETTERS = "A-Za-z\u00b5\u03bc"
_TOKEN = re.compile(
    rf"""\s*(?:
        (?P<atom>(?:[{_LETTERS}]+|%)(?:\^?[+-]?\d+)?)
      | (?P<op>[*./\u00b7\u22c5])
      | (?P<open>\()
      | (?P<close>\)(?:\^[+-]?\d+)?)
    )""",
    re.VERBOSE,
)
_ATOM = re.compile(rf"([{_LETTERS}]+|%)(?:\^?([+-]?\d+))?")
_CLOSE = re.compile(r"\)(?:\^([+-]?\d+))?")


@dataclass(frozen=True)
class Kind:
    """A named kind of quantity.

    Attributes
    ----------
    name : str
        Key in :data:`KINDS` (``"torsional_stiffness"``).
    dimension : tuple of 4 int
        Exponents of (length, mass, time, angle).
    si_unit : str
        The SI unit, as this module spells it (``"N*m/rad"``).
    examples : tuple of str
        Units quoted in messages and help texts (``("m", "cm", "mm")``).
    """

    name: str
    dimension: Dimension
    si_unit: str
    examples: tuple[str, ...]

    @property
    def label(self) -> str:
        """The kind in words, with its article: ``"an angular speed"``."""
        return _with_article(_words(self.name))


#: The largest magnitude (SI) any input of a kind may have: far beyond a
#: small robot, its prints, its CFD and its test rig, so that a value above
#: it can only be a slip of the keyboard (``1km`` for ``1cm``, ``1e300``).
#: A command refuses it in one line rather than build or solve nonsense.
SANITY_MAX_SI = {
    "length": 100.0, "area": 1e4, "volume": 1e6, "angle": 1e4, "mass": 1e5, "density": 1e5,
    "time": 1e7, "speed": 1e4, "angular_speed": 1e6, "force": 1e7, "torque": 1e6,
    "linear_stiffness": 1e9, "torsional_stiffness": 1e6, "per_length": 1e9, "per_angle": 1e6,
    "damping": 1e9, "moment_of_inertia": 1e6, "dimensionless": 1e6,
}

#: The smallest non-zero magnitude (SI) an input may have (a picometre, a
#: picogram, a picosecond...): below it a value is noise, not a design.
SANITY_MIN_SI = 1e-12


def _words(name: str) -> str:
    return "dimensionless number" if name == "dimensionless" else name.replace("_", " ")


def _with_article(words: str) -> str:
    return ("an " if words[0] in "aeiou" else "a ") + words


KINDS: dict[str, Kind] = {
    kind.name: kind
    for kind in (
        Kind("length", _dim(length=1), "m", ("m", "cm", "mm")),
        Kind("area", _dim(length=2), "m2", ("m2", "cm2", "mm2")),
        Kind("volume", _dim(length=3), "m3", ("m3", "cm3", "mm3")),
        Kind("angle", _dim(angle=1), "rad", ("rad", "deg", "rev")),
        Kind("mass", _dim(mass=1), "kg", ("kg", "g", "mg")),
        Kind("density", _dim(length=-3, mass=1), "kg/m3", ("kg/m3", "g/cm3")),
        Kind("time", _dim(time=1), "s", ("s", "ms", "min")),
        Kind("speed", _dim(length=1, time=-1), "m/s", ("m/s", "cm/s")),
        Kind("angular_speed", _dim(time=-1, angle=1), "rad/s", ("rad/s", "deg/s", "rpm")),
        Kind("force", _dim(length=1, mass=1, time=-2), "N", ("N", "mN")),
        Kind("torque", _dim(length=2, mass=1, time=-2), "N*m", ("N*m", "mNm")),
        Kind("linear_stiffness", _dim(mass=1, time=-2), "N/m", ("N/m", "N/mm")),
        Kind(
            "torsional_stiffness",
            _dim(length=2, mass=1, time=-2, angle=-1),
            "N*m/rad",
            ("N*m/rad", "mNm/rad", "mNm/deg"),
        ),
        Kind("per_length", _dim(length=-1), "1/m", ("1/m", "1/cm")),
        Kind("per_angle", _dim(angle=-1), "1/rad", ("1/rad", "1/deg")),
        Kind("damping", _dim(mass=1, time=-1), "N*s/m", ("N*s/m", "mN*s/m")),
        Kind("moment_of_inertia", _dim(length=2, mass=1), "kg*m2", ("kg*m2", "g*cm2")),
        Kind("dimensionless", DIMENSIONLESS, "1", ("1", "%")),
    )
}

# Names for dimensions that are no kind of their own, used in messages only.
_OTHER_DIMENSIONS: dict[Dimension, str] = {
    _dim(length=-1, mass=1, time=-2): "pressure",
    _dim(length=2, mass=1, time=-3): "power",
    _dim(time=-1): "frequency",
}


def _describe(dimension: Dimension) -> str:
    """``"a mass"`` or ``"of dimension kg m^-1"`` for a dimension vector."""
    for kind in KINDS.values():
        if kind.dimension == dimension:
            return "is " + kind.label
    if dimension in _OTHER_DIMENSIONS:
        return "is " + _with_article(_OTHER_DIMENSIONS[dimension])
    parts = []
    for symbol, exponent in zip(("m", "kg", "s", "rad"), dimension):
        if exponent:
            parts.append(symbol if exponent == 1 else f"{symbol}^{exponent}")
    return "has dimension " + " ".join(parts)


def _expected(kind: Kind) -> str:
    return f"expected {kind.label} ({', '.join(kind.examples)})"


def _get_kind(kind: str) -> Kind:
    try:
        return KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown kind {kind!r}; known kinds: {', '.join(KINDS)}") from None


# ---------------------------------------------------------------------------
# Unit expressions


def _lookup(symbol: str) -> _Unit:
    """The unit of one symbol, exact match first, then prefix + symbol."""
    if symbol in _SYMBOLS:
        return _SYMBOLS[symbol][0]
    head, rest = symbol[:1], symbol[1:]
    if head in _PREFIXES and rest in _SYMBOLS and _SYMBOLS[rest][1]:
        return _Unit(_PREFIXES[head], 1.0, DIMENSIONLESS) * _SYMBOLS[rest][0]
    raise UnitError(
        f"unknown unit '{symbol}' (units: {', '.join(_SYMBOLS)}; "
        "SI prefixes n, u, m, c, d, k, M, G)"
    )


def _tokenise(text: str) -> list[tuple[str, str]]:
    tokens = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            raise UnitError(f"unexpected '{text[pos:].strip()[:1]}' in unit '{text.strip()}'")
        kind = match.lastgroup
        tokens.append((kind, match.group(kind)))
        pos = match.end()
    return tokens


def _parse_product(tokens: list[tuple[str, str]], pos: int, text: str) -> tuple[_Unit, int]:
    """Parse ``atom (op atom)*`` from ``tokens[pos]`` up to a ``)`` or the end."""
    result = _ONE
    dividing = False
    operands = 0
    pending_operator = False
    while pos < len(tokens):
        kind, value = tokens[pos]
        if kind == "close":
            break
        if kind == "op":
            leading_slash = operands == 0 and value == "/" and not pending_operator
            if pending_operator or (operands == 0 and not leading_slash):
                raise UnitError(f"misplaced '{value}' in unit '{text}'")
            dividing = value == "/"
            pending_operator = True
            pos += 1
            continue
        if kind == "atom":
            symbol, exponent = _ATOM.fullmatch(value).groups()
            unit = _lookup(symbol) ** int(exponent or 1)
            pos += 1
        else:  # an opening parenthesis
            unit, pos = _parse_product(tokens, pos + 1, text)
            if pos >= len(tokens) or tokens[pos][0] != "close":
                raise UnitError(f"unbalanced '(' in unit '{text}'")
            exponent = _CLOSE.fullmatch(tokens[pos][1]).group(1)
            unit = unit ** int(exponent or 1)
            pos += 1
        result = result / unit if dividing else result * unit
        dividing = False
        pending_operator = False
        operands += 1
    if pending_operator or operands == 0:
        raise UnitError(f"incomplete unit '{text}'")
    return result, pos


def _parse_unit(text: str) -> _Unit:
    """Parse a unit expression; ``""`` and ``"1"`` are dimensionless."""
    text = text.translate(_SUPERSCRIPTS).strip()
    if text in ("", "1"):
        return _ONE
    if re.match(r"1\s*/", text):  # "1/m": one per metre
        text = text[1:].lstrip()
    tokens = _tokenise(text)
    unit, pos = _parse_product(tokens, 0, text)
    if pos != len(tokens):
        raise UnitError(f"unbalanced ')' in unit '{text}'")
    return unit


def unit_dimension(unit: str) -> Dimension:
    """Dimension vector of a unit expression.

    Parameters
    ----------
    unit : str
        A unit expression such as ``"N*m/rad"``.

    Returns
    -------
    tuple of 4 int
        Exponents of (length, mass, time, angle).
    """
    return _parse_unit(unit).dimension


# ---------------------------------------------------------------------------
# Public conversions


def parse_quantity(text: str, kind: str, default_unit: str) -> float:
    """Read a quantity and return its SI value.

    Parameters
    ----------
    text : str
        A number with an optional unit: ``"12cm"``, ``"1.11 g/cm3"``,
        ``"0.306/deg"``, ``"10%"``, ``"0.12"``.
    kind : str
        A key of :data:`KINDS`; a unit of any other dimension is refused.
    default_unit : str
        Unit of a bare number (``"cm"``); it must be of ``kind``.

    Returns
    -------
    float
        The value in the kind's SI unit (metres, kilograms, radians...).

    Raises
    ------
    UnitError
        If the text is no number, has an unknown unit, is of another kind,
        or is not finite (``nan``, ``inf``, an overflow).
    """
    expected = _get_kind(kind)
    default = _parse_unit(default_unit)
    if default.dimension != expected.dimension:
        raise ValueError(
            f"default unit {default_unit!r} {_describe(default.dimension)}, "
            f"not {expected.label}"
        )
    if not isinstance(text, str):
        raise UnitError(f"{text!r} is not text; {_expected(expected)}")
    stripped = text.strip()
    if not stripped:
        raise UnitError(f"empty value; {_expected(expected)}")
    if _NOT_FINITE.match(stripped):
        raise UnitError(f"'{stripped}' is not a finite number")
    number = _NUMBER.match(stripped)
    if number is None:
        raise UnitError(f"'{stripped}' does not start with a number; {_expected(expected)}")
    rest = stripped[number.end():].strip()
    if rest[:1] in ("e", "E"):
        raise UnitError(f"'{stripped}' is not a number: malformed exponent")
    if rest:
        try:
            unit = _parse_unit(rest)
        except UnitError as exc:
            raise UnitError(f"'{stripped}': {exc}") from None
    else:
        unit = default
    if unit.dimension != expected.dimension:
        raise UnitError(f"'{stripped}' {_describe(unit.dimension)}, {_expected(expected)}")
    value = unit.to_si(Decimal(number.group()))
    if not math.isfinite(value):
        raise UnitError(f"'{stripped}' is not a finite number")
    return value


def to_unit(value_si: float, unit: str) -> float:
    """Express an SI value in ``unit``.

    Parameters
    ----------
    value_si : float
        Value in the SI unit of its kind.
    unit : str
        Target unit expression (``"cm"``, ``"g/cm3"``, ``"mNm/deg"``).

    Returns
    -------
    float
    """
    return _parse_unit(unit).from_si(float(value_si))


def format_quantity(value_si: float, unit: str, digits: int = 4) -> str:
    """Format an SI value in ``unit`` with ``digits`` significant digits.

    Examples
    --------
    >>> format_quantity(0.035, "cm")
    '3.5 cm'
    """
    number = f"{to_unit(value_si, unit):.{digits}g}"
    if number == "-0":
        number = "0"
    return number if unit.strip() in ("", "1") else f"{number} {unit}"
