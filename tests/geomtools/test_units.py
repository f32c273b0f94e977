"""Quantity parsing: every documented spelling, its SI value and its kind."""

import math

import pytest

from geomtools.units import (
    KINDS,
    UnitError,
    format_quantity,
    parse_quantity,
    to_unit,
    unit_dimension,
)

PI = math.pi

# (text, kind, bare-number unit, SI value)
EXAMPLES = [
    ("12cm", "length", "cm", 0.12),
    ("120mm", "length", "cm", 0.12),
    ("0.12m", "length", "cm", 0.12),
    ("11.46cm2", "area", "cm2", 11.46e-4),
    ("14.5deg", "angle", "rad", 14.5 * PI / 180),
    ("5g", "mass", "g", 0.005),
    ("1.11g/cm3", "density", "g/cm3", 1110.0),
    ("16m/s", "speed", "m/s", 16.0),
    ("150rad/s", "angular_speed", "rad/s", 150.0),
    ("15.46mNm", "torque", "mNm", 0.01546),
    ("15.46e-3Nm", "torque", "mNm", 0.01546),
    ("0.306/rad", "per_angle", "1/rad", 0.306),
    ("9.9/m", "per_length", "1/m", 9.9),
    ("2N*s/m", "damping", "N*s/m", 2.0),
    ("49.05N/m", "linear_stiffness", "N/m", 49.05),
    ("48mNm", "torque", "N*m", 0.048),
    ("3000rpm", "angular_speed", "rad/s", 3000 * 2 * PI / 60),
    ("1.2e-6kg*m2", "moment_of_inertia", "kg*m2", 1.2e-6),
    ("0.12", "length", "m", 0.12),
    # spellings of the same units
    ("12 cm", "length", "m", 0.12),
    ("  12cm  ", "length", "m", 0.12),
    ("2 m^2", "area", "m2", 2.0),
    ("1 cm²", "area", "m2", 1e-4),
    ("3 mm3", "volume", "m3", 3e-9),
    ("1.2e-6 kg.m^2", "moment_of_inertia", "kg*m2", 1.2e-6),
    ("2 N.s/m", "damping", "N*s/m", 2.0),
    ("2 N s/m", "damping", "N*s/m", 2.0),
    ("3 N/(m/s)", "damping", "N*s/m", 3.0),
    ("4 g*(cm)^2", "moment_of_inertia", "kg*m2", 4e-7),
    ("2 m*s-1", "speed", "m/s", 2.0),
    ("1 N*m/rad", "torsional_stiffness", "N*m/rad", 1.0),
    ("5 mNm/deg", "torsional_stiffness", "N*m/rad", 5e-3 * 180 / PI),
    ("1rev", "angle", "rad", 2 * PI),
    ("2 min", "time", "s", 120.0),
    ("1.5h", "time", "s", 5400.0),
    ("250ms", "time", "s", 0.25),
    ("3 kN", "force", "N", 3000.0),
    ("1 MPa*m2", "force", "N", 1e6),
    ("1 J", "torque", "N*m", 1.0),
    ("2mL", "volume", "m3", 2e-6),
    ("5um", "length", "m", 5e-6),
    ("5µm", "length", "m", 5e-6),
    ("5nm", "length", "m", 5e-9),
    ("2km", "length", "m", 2000.0),
    ("3 dm", "length", "m", 0.3),
    ("1.2mg", "mass", "kg", 1.2e-6),
    ("2 g*cm2", "moment_of_inertia", "kg*m2", 2e-7),
    ("90 deg/s", "angular_speed", "rad/s", PI / 2),
    ("1/cm", "per_length", "1/m", 100.0),
    ("-3cm", "length", "m", -0.03),
    ("+3cm", "length", "m", 0.03),
    (".5m", "length", "m", 0.5),
    ("1e-3 m", "length", "m", 1e-3),
]


@pytest.mark.parametrize("text, kind, unit, expected", EXAMPLES)
def test_examples_parse_to_their_si_value(text, kind, unit, expected):
    assert parse_quantity(text, kind, unit) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("text, expected", [("120mm", 0.12), ("12cm", 0.12), ("1.11g/cm3", 1110.0),
                                            ("2mm", 0.002), ("14.3cm", 0.143), ("0.2cm", 0.002)])
def test_decimal_inputs_convert_without_round_off(text, expected):
    kind = "density" if "g/" in text else "length"
    assert parse_quantity(text, kind, "m" if kind == "length" else "kg/m3") == expected


@pytest.mark.parametrize("text, unit, expected", [
    ("12", "cm", 0.12), ("12", "mm", 0.012), ("0.12", "m", 0.12), ("12.5", "cm", 0.125),
])
def test_bare_number_is_in_the_default_unit(text, unit, expected):
    assert parse_quantity(text, "length", unit) == pytest.approx(expected, rel=1e-15)


def test_bare_number_in_degrees_and_radians():
    assert parse_quantity("90", "angle", "deg") == pytest.approx(PI / 2)
    assert parse_quantity("1.5", "angle", "rad") == 1.5
    assert parse_quantity("180deg", "angle", "rad") == pytest.approx(PI)
    assert parse_quantity("3.14159265358979rad", "angle", "deg") == pytest.approx(PI)


def test_per_angle_converts_degrees():
    per_rad = parse_quantity("0.306/rad", "per_angle", "1/rad")
    per_deg = parse_quantity("0.306/deg", "per_angle", "1/rad")
    assert per_deg == pytest.approx(per_rad * 180 / PI, rel=1e-12)
    assert to_unit(per_deg, "1/deg") == pytest.approx(0.306, rel=1e-12)


@pytest.mark.parametrize("text, expected", [("0.1", 0.1), ("10%", 0.1), ("10 %", 0.1),
                                            ("100%", 1.0), ("2.5%", 0.025)])
def test_dimensionless_takes_bare_numbers_and_percent(text, expected):
    assert parse_quantity(text, "dimensionless", "1") == pytest.approx(expected, rel=1e-15)


def test_wrong_kind_names_both_kinds():
    with pytest.raises(UnitError) as info:
        parse_quantity("5kg", "length", "cm")
    assert str(info.value) == "'5kg' is a mass, expected a length (m, cm, mm)"


@pytest.mark.parametrize("text, kind, found, wanted", [
    ("5kg", "length", "a mass", "a length"),
    ("12cm", "area", "a length", "an area"),
    ("15.46mNm", "torsional_stiffness", "a torque", "a torsional stiffness"),
    ("48mNm/rad", "torque", "a torsional stiffness", "a torque"),
    ("150/s", "angular_speed", "a frequency", "an angular speed"),
    ("0.306 %", "per_angle", "a dimensionless number", "a per angle"),
    ("10%", "length", "a dimensionless number", "a length"),
    ("3 MPa", "force", "a pressure", "a force"),
    ("1rad", "dimensionless", "an angle", "a dimensionless number"),
])
def test_wrong_kind_is_refused(text, kind, found, wanted):
    with pytest.raises(UnitError) as info:
        parse_quantity(text, kind, KINDS[kind].si_unit)
    message = str(info.value)
    assert found in message and f"expected {wanted}" in message


def test_dimension_without_a_kind_is_spelt_out():
    with pytest.raises(UnitError, match=r"has dimension m kg\^-1, expected a length"):
        parse_quantity("5m/kg", "length", "m")


@pytest.mark.parametrize("text", ["12cmm", "5 furlongs", "3 Mm2x", "12 c m", "2 kdeg", "5 MM"])
def test_unknown_unit_is_refused(text):
    with pytest.raises(UnitError, match="unknown unit"):
        parse_quantity(text, "length", "cm")


@pytest.mark.parametrize("text, match", [
    ("abc", "does not start with a number"),
    ("cm", "does not start with a number"),
    ("", "empty value"),
    ("   ", "empty value"),
    ("1e", "malformed exponent"),
    ("1e+m", "malformed exponent"),
    ("nan", "not a finite number"),
    ("-inf cm", "not a finite number"),
    ("Infinity", "not a finite number"),
    ("1e999m", "not a finite number"),
    ("12cm/", "incomplete unit"),
    ("12 */cm", "misplaced"),
    ("12 (cm", r"unbalanced '\('"),
    ("12 cm)", r"unbalanced '\)'"),
    ("12 cm^", "unexpected"),
    ("12 cm#", "unexpected"),
])
def test_garbage_is_refused(text, match):
    with pytest.raises(UnitError, match=match):
        parse_quantity(text, "length", "cm")


def test_non_text_is_refused():
    with pytest.raises(UnitError):
        parse_quantity(12, "length", "cm")


def test_unit_error_is_a_value_error():
    assert issubclass(UnitError, ValueError)


def test_exact_symbols_win_over_prefix_split():
    assert parse_quantity("1min", "time", "s") == 60.0          # minute, not milli-"in"
    assert parse_quantity("1mm", "length", "m") == 0.001         # millimetre
    assert parse_quantity("1mNm", "torque", "N*m") == 0.001      # milli newton-metre
    assert parse_quantity("1Nm", "torque", "N*m") == 1.0
    assert parse_quantity("1ms", "time", "s") == 0.001
    assert parse_quantity("1mrad", "angle", "rad") == 0.001


def test_default_unit_must_be_of_the_kind():
    with pytest.raises(ValueError, match="default unit"):
        parse_quantity("1", "length", "g")


def test_unknown_kind():
    with pytest.raises(ValueError, match="unknown kind"):
        parse_quantity("1", "lenght", "m")


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_kind_spells_its_units(kind):
    spec = KINDS[kind]
    assert spec.name == kind
    assert unit_dimension(spec.si_unit) == spec.dimension
    assert to_unit(1.0, spec.si_unit) == 1.0
    for unit in spec.examples:
        assert unit_dimension(unit) == spec.dimension, unit
        # a value written in any example unit reads back to the same SI value
        value = 0.37
        text = f"{to_unit(value, unit)!r} {unit}" if unit != "1" else repr(value)
        assert parse_quantity(text, kind, spec.si_unit) == pytest.approx(value, rel=1e-12)


def test_kind_table_covers_the_documented_kinds():
    assert set(KINDS) == {
        "length", "area", "volume", "angle", "mass", "density", "time", "speed",
        "angular_speed", "force", "torque", "linear_stiffness", "torsional_stiffness",
        "per_length", "per_angle", "damping", "moment_of_inertia", "dimensionless",
    }
    assert KINDS["angle"].dimension == (0, 0, 0, 1)
    assert KINDS["torsional_stiffness"].dimension == (2, 1, -2, -1)
    assert KINDS["mass"].si_unit == "kg"


@pytest.mark.parametrize("value, unit, digits, expected", [
    (0.035, "cm", 4, "3.5 cm"),
    (0.143383, "cm", 4, "14.34 cm"),
    (0.143383, "m", 3, "0.143 m"),
    (1110.0, "g/cm3", 4, "1.11 g/cm3"),
    (0.1, "%", 4, "10 %"),
    (0.25, "1", 4, "0.25"),
    (PI, "deg", 4, "180 deg"),
    (-0.0, "mm", 4, "0 mm"),
])
def test_format_quantity(value, unit, digits, expected):
    assert format_quantity(value, unit, digits) == expected


@pytest.mark.parametrize("value, unit, expected", [
    (0.12, "cm", 12.0), (0.12, "mm", 120.0), (1110.0, "g/cm3", 1.11),
    (PI, "deg", 180.0), (2 * PI, "rev", 1.0), (2 * PI, "rpm", 60.0), (1e-4, "cm2", 1.0),
])
def test_to_unit(value, unit, expected):
    assert to_unit(value, unit) == pytest.approx(expected, rel=1e-12)
