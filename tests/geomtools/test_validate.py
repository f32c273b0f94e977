"""Checks of single parameters (geomtools.validate): the field and the value in each refusal."""

import math

import pytest

from geomtools.errors import InvalidDesign
from geomtools.validate import (
    MAX_CD,
    require_cd,
    require_count,
    require_finite,
    require_positive,
    require_preset,
)


def test_values_that_pass_come_back_as_plain_numbers():
    assert require_positive("rim_m", 2, "rim b", "m") == 2.0 and type(require_positive("rim_m", 2, "rim b")) is float
    assert require_finite("offset_m", -0.5, "offset") == -0.5
    assert require_cd("cd", MAX_CD) == MAX_CD
    assert require_count("n_ribs", 3, "rib count", 2, 8) == 3
    assert require_preset("material", {"pla": "PLA"}, " PLA ", "print material") == "PLA"


@pytest.mark.parametrize("call, field, message", [
    (lambda: require_positive("rim_m", 0.0, "rim b", "m"), "rim_m", "rim b must be positive, got 0 m"),
    (lambda: require_positive("rim_m", True, "rim b"), "rim_m", "rim b must be a finite number, got True"),
    (lambda: require_finite("offset_m", math.inf, "offset", "m"), "offset_m",
     "offset must be a finite number, got inf m"),
    (lambda: require_cd("cd", 12.0), "cd", "C_d 12 is above 10, beyond any drag coefficient"),
    (lambda: require_count("n_ribs", 2.0, "rib count", 2, 8), "n_ribs", "rib count must be an integer, got 2.0"),
    (lambda: require_count("n_ribs", 9, "rib count", 2, 8), "n_ribs", "rib count must be from 2 to 8, got 9"),
    (lambda: require_preset("material", {"pla": 1, "abs": 2}, "wood", "print material"), "material",
     "unknown print material 'wood'; choose one of abs, pla"),
])
def test_a_refusal_names_the_field_and_quotes_the_value(call, field, message):
    with pytest.raises(InvalidDesign) as info:
        call()
    assert info.value.field == field
    assert str(info.value) == message
