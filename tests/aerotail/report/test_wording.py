"""Record fields as a reader names them, in the units a reader expects."""

import math

from aerotail.report.markdown import render_markdown
from aerotail.report.wording import field_label, input_rows, reader_value, strip_unit, worded_table


def test_a_label_drops_the_unit_and_the_underscores():
    assert strip_unit("jump_height_m") == "jump_height" and strip_unit("speed_m_per_s") == "speed"
    assert strip_unit("m") == "m"  # a key that is only a unit letter stays whole
    assert field_label("pressure_angle_rad") == "pressure angle"
    assert field_label("omega_rad_per_s") == "tail speed ω" and field_label("np") == "processes per case"
    assert field_label("max_reach") == "largest reach"  # an active constraint's name


def test_a_value_is_shown_in_the_unit_a_reader_expects():
    assert reader_value("pressure_angle_rad", math.radians(14.5)) == "14.5°"
    assert reader_value("jump_height_m", 1.0) == "1.000 m" and reader_value("stroke_m", 0.2) == "0.200 m"
    assert reader_value("min_rim_m", 0.002) == "2 mm" and reader_value("frame_length_m", 0.12) == "120 mm"
    assert reader_value("tail_radius_m", 0.6) == "0.600 m"
    assert reader_value("measured_torques_Nm", 24.98e-3) == "24.98 mN m"
    assert reader_value("body_mass_kg", 0.1) == "100 g" and reader_value("time_limit_s", 3600) == "1 h 00 min"
    assert reader_value("speed_m_per_s", 16.0) == "16 m/s" and reader_value("slope_per_rad", 0.306) == "0.306 1/rad"
    assert reader_value("area_m2", 17.5e-4) == "17.5 cm²"
    assert reader_value("range_rad", [0.0, math.pi]) == "0.0° to 180.0° (span 180.0°)"
    assert reader_value("bed_size_m", [0.25, 0.21]) == "250 × 210 mm"
    assert reader_value("partition", None) == "not set" and reader_value("max_reach_m", None, "no limit") == "no limit"
    assert reader_value("set", {}) == "none" and reader_value("designs", []) == "none"
    assert reader_value("run", True) == "yes" and reader_value("metric", "tau_amv").startswith("τ AMV")
    assert reader_value("teeth", 20) == "20" and reader_value("bore", "hex:5.5mm") == "hex:5.5mm"


def test_the_inputs_sit_under_the_study_file_s_tables():
    inputs = {"gears": {"pressure_angle_rad": math.radians(14.5), "jump_height_m": 1.0, "eccentricity": None},
              "measured_torques_Nm": {"a.1": 24.98e-3}, "rig_designs": True, "cfd": {"set": {}}}
    cells = [tuple(c[0] for c in r.cells) for r in input_rows(inputs)]
    assert cells == [("[gears]", "pressure angle", "14.5°"), ("[gears]", "jump height", "1.000 m"),
                     ("[gears]", "eccentricity", "not set"), ("[measured]", "measured torque of a.1", "24.98 mN m"),
                     ("top level", "the ten rig designs a.1 to e.2", "yes"), ("[cfd]", "solver settings", "none")]
    markdown = render_markdown([worded_table({"limits": {"min_rim_m": 0.002, "max_ribs": 8}})])
    assert "| limits, smallest rim | 2 mm |" in markdown and "| limits, most ribs | 8 |" in markdown
