"""Print materials (geomtools.materials): one table, validated presets, looked up by any case."""

from __future__ import annotations

import json
import math
import re
from dataclasses import replace

import pytest

from geomtools.errors import InvalidDesign
from geomtools.materials import MATERIALS, Material, PrintProcess, get_material
from print_cases import MK3S, PLA
from prints.printers import get_printer


def test_material_presets_carry_documented_values():
    assert PLA.process == "fdm" and PLA.density_kg_per_m3 == 1240.0
    assert PLA.min_wall_m == pytest.approx(MK3S.nozzle_diameter_m)
    assert PLA.fit_clearance_m == pytest.approx(0.2e-3)
    resin = get_material("tough-2000")
    assert resin.process == "resin" and resin.density_kg_per_m3 == 1110.0
    assert resin.fit_clearance_m == pytest.approx(0.1e-3)
    assert get_material("PETG").density_kg_per_m3 == 1270.0
    for material in MATERIALS.values():
        assert get_printer(material.printer).technology == {"fdm": "fff", "resin": "sla"}[material.process]


def test_unknown_material_lists_the_choices():
    with pytest.raises(InvalidDesign, match="petg, pla, tough-2000") as info:
        get_material("nylon")
    assert info.value.field == "material"


@pytest.mark.parametrize("change, field, quoted", [
    ({"density_kg_per_m3": -5.0}, "density_kg_per_m3", "-5.0"),
    ({"fit_clearance_m": 0.2}, "fit_clearance_m", "200 mm"),
    ({"process": "sls"}, "process", "'sls'"),
    ({"exposure_time_s": 8.0}, "exposure_time_s", "8.0"),
    ({"filament_type": None}, "filament_type", "needs filament_type"),
])
def test_material_validation_quotes_the_value(change, field, quoted):
    with pytest.raises(InvalidDesign, match=quoted) as info:
        replace(PLA, **change)
    assert info.value.field == field


def test_one_table_looked_up_by_any_case():
    assert get_material("PLA") is get_material(" pla ") is get_material("Pla") is PLA
    assert get_material("Tough-2000") is MATERIALS["tough-2000"]
    for key, material in MATERIALS.items():
        assert key == material.name == key.lower() and isinstance(material, Material)
    # The frames' own material is in the same table, printable like the others.
    abs_ = get_material("ABS")
    assert abs_.process is PrintProcess.FFF and abs_.density_kg_per_m3 == 1040.0
    assert get_printer(abs_.printer).technology == PrintProcess.FFF.technology == "fff"
    assert PrintProcess.SLA.technology == "sla"


@pytest.mark.parametrize("name", ["nylon", "", "  ", None, 3, "pla2"])
def test_an_unknown_material_is_refused_never_replaced(name):
    with pytest.raises(InvalidDesign) as info:
        get_material(name)
    assert info.value.field == "material"
    assert str(info.value) == (f"unknown print material {name!r}; choose one of abs, petg, pla, tough-2000")


def test_the_process_is_an_enum_that_reads_and_writes_its_string():
    assert replace(PLA, process="fdm") == PLA and replace(PLA, process="fdm").process is PrintProcess.FFF
    assert PLA.process == "fdm" and str(PLA.process) == "fdm"
    record = PLA.to_record()
    assert record["process"] == "fdm" and type(record["process"]) is str
    assert json.loads(json.dumps(record)) == record
    assert set(record) == {"name", "process", "density_kg_per_m3", "min_wall_m", "fit_clearance_m", "printer",
                           "filament_type", "filament_diameter_m", "nozzle_temperature_c", "bed_temperature_c",
                           "bending_strength_Pa", "layer_knockdown"}
    assert "filament_type" not in MATERIALS["tough-2000"].to_record()
    # A material without a bending strength on record leaves both out.
    assert "bending_strength_Pa" not in MATERIALS["petg"].to_record()


@pytest.mark.parametrize("change, field, quoted", [
    ({"density_kg_per_m3": math.nan}, "density_kg_per_m3", "got nan kg/m^3"),
    ({"density_kg_per_m3": "1.24"}, "density_kg_per_m3", "got '1.24'"),
    ({"density_kg_per_m3": 0}, "density_kg_per_m3", "must be positive, got 0 kg/m^3"),
    ({"min_wall_m": 8e-3}, "min_wall_m", "minimum wall 8 mm is implausible"),
    ({"min_wall_m": -4e-4}, "min_wall_m", "minimum wall must be positive, got -0.0004 m"),
    ({"fit_clearance_m": True}, "fit_clearance_m", "fit clearance must be a finite number, got True"),
    ({"nozzle_temperature_c": 0.0}, "nozzle_temperature_c", "must be positive, got 0 deg C"),
    ({"filament_type": "P L A"}, "filament_type", "'P L A'"),
    ({"printer": ""}, "printer", "got ''"),
    ({"name": " "}, "material", "got ' '"),
])
def test_material_validation_names_the_material_and_the_value(change, field, quoted):
    with pytest.raises(InvalidDesign, match=re.escape(quoted)) as info:
        replace(PLA, **change)
    assert info.value.field == field
