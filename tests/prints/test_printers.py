"""Printer presets (prints.printers): validation, slicer configurations in millimetres, the bed."""

from __future__ import annotations

from dataclasses import replace

import pytest

from geomtools.errors import InvalidDesign
from geomtools.materials import MATERIALS, get_material
from print_cases import MK3S, PLA
from prints.checks import min_wall_for
from prints.printers import PRINTERS, get_printer


def test_printer_validation_and_material_mismatch():
    with pytest.raises(InvalidDesign, match=r"\(250.0, 210.0, 210.0\) is implausible"):
        replace(MK3S, bed_size_m=(250.0, 210.0, 210.0))
    with pytest.raises(InvalidDesign, match="given twice"):
        replace(MK3S, settings=(("perimeters", "3"),))
    with pytest.raises(InvalidDesign, match="SLA printer"):
        MK3S.slicer_config(MATERIALS["tough-2000"])
    assert min_wall_for(PLA, replace(MK3S, nozzle_diameter_m=0.6e-3)) == pytest.approx(0.6e-3)


def test_slicer_config_is_millimetres_and_complete():
    text = MK3S.slicer_config(PLA)
    settings = dict(line.split(" = ", 1) for line in text.splitlines() if line and not line.startswith("#"))
    assert settings["bed_shape"] == "0x0,250x0,250x210,0x210"
    assert settings["max_print_height"] == "210"
    assert settings["nozzle_diameter"] == "0.4" and settings["layer_height"] == "0.2"
    assert settings["filament_density"] == "1.24" and settings["filament_diameter"] == "1.75"
    assert settings["fill_density"] == "15%"
    sla = dict(line.split(" = ", 1) for line in PRINTERS["sla-145-like"].slicer_config(MATERIALS["tough-2000"])
               .splitlines() if line and not line.startswith("#"))
    assert sla["printer_technology"] == "SLA" and sla["material_density"] == "1.11"


def test_sla_supports_count_in_the_height():
    sla = PRINTERS["sla-145-like"]
    assert sla.lift_m == pytest.approx(7e-3)
    assert sla.bed_problems((0.05, 0.05, 0.170)) and not sla.bed_problems((0.05, 0.05, 0.160))


def test_unknown_printer_lists_the_choices():
    with pytest.raises(InvalidDesign, match="prusa-mk3s-like, sla-145-like"):
        get_printer("ender-3")
    assert get_printer(MK3S) is MK3S and get_material(PLA) is PLA
