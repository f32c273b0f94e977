"""The slicer figures section: the parts, their totals, the printer and the renders."""

from aerotail.report.formatting import StudyFiles
from aerotail.report.markdown import render_markdown
from aerotail.report.sections.prints import prints_section

PARTS = [{"part": "frame", "file": "prints/frame.stl", "material": "PLA", "volume_m3": 1.234e-6, "mass_kg": 1.53e-3,
          "bbox_mm": [120.0, 50.0, 2.0], "watertight": True, "sliced": True, "print_time_s": 3720, "filament_g": 1.6,
          "problems": []},
         {"part": "film", "file": "prints/film.stl", "material": "TPU", "volume_m3": 0.5e-6, "mass_kg": 0.6e-3,
          "bbox_mm": None, "watertight": False, "sliced": False, "print_time_s": None, "filament_g": None,
          "problems": ["not watertight"]},
         {"part": "pin", "mass_kg": 0.1e-3, "print_time_s": 60, "filament_g": 0.15, "sliced": False}]


def test_each_part_is_a_row_and_the_totals_add_what_is_known(tmp_path):
    blocks = prints_section({"prints": {"parts": PARTS, "printer": {"name": "MK3S", "nozzle_mm": 0.4}}},
                            StudyFiles(tmp_path))
    markdown = render_markdown(blocks)
    assert ("| frame | `prints/frame.stl` **MISSING** | PLA | 1.23 | 1.53 | 120.0 × 50.0 × 2.0 | yes | yes | 1:02 | 1.6 "
            "| none |") in markdown
    assert ("| film | `prints/film.stl` **MISSING** | TPU | 0.50 | 0.60 | – | **NO** | **no** | – | – "
            "| **problems**: not watertight |") in markdown
    assert "| total |   |   |   | 2.23 |   |   |   | 1:03 | 1.8 |   |" in markdown
    assert "Renders" not in markdown
    # The two masses say which is which, the density from the record itself.
    assert "| solid mass (g) |" in markdown and "(PLA 1.24 g/cm³, TPU 1.20 g/cm³)" in markdown
    assert "Filament: what the slicer lays down" in markdown
    assert "– under “print time (h:mm)”: the part was not sliced" in markdown
    table = blocks[-1]
    assert [r.tone for r in table.rows] == [None, "bad", "warn", None]


def test_a_study_without_parts_says_so(tmp_path):
    assert render_markdown(prints_section({}, StudyFiles(tmp_path))) == "No print-ready parts in this study.\n"


def test_the_files_beside_an_stl_are_linked_by_their_format(tmp_path):
    (tmp_path / "prints").mkdir()
    for name in ("frame.stl", "frame.step", "frame.3mf"):
        (tmp_path / "prints" / name).write_bytes(b"x")
    part = {**PARTS[0], "files": [{"format": "stl", "file": "prints/frame.stl"},
                                  {"format": "step", "file": "prints/frame.step"},
                                  {"format": "dxf", "file": None, "note": "no flat outline"},
                                  {"format": "3mf", "file": "prints/frame.3mf"}]}
    markdown = render_markdown(prints_section({"prints": {"parts": [part]}}, StudyFiles(tmp_path)))
    assert "[prints/frame.stl](prints/frame.stl) · [STEP](prints/frame.step) · [3MF](prints/frame.3mf)" in markdown


PRINTER = {"prusa-mk3s-like": {"name": "prusa-mk3s-like", "technology": "fff", "bed_size_m": [0.25, 0.21, 0.21],
                               "bed_size_mm": [250.0, 210.0, 210.0], "layer_height_m": 0.0002,
                               "first_layer_height_m": 0.0002, "supports": False, "nozzle_diameter_m": 0.0004,
                               "perimeters": 2, "top_solid_layers": 5, "bottom_solid_layers": 4, "fill_density": 0.15,
                               "fill_pattern": "gyroid",
                               "configs": {"pla": {"config": "profiles/prusa-mk3s-like+pla.ini",
                                                   "config_sha256": "1bd9053e3c156650864fd7fc404482af"}}}}


def test_the_printer_is_worded_with_its_units(tmp_path):
    markdown = render_markdown(prints_section({"prints": {"parts": PARTS[:1], "printer": PRINTER,
                                                          "slicer": {"version": "PrusaSlicer-2.5.0"}}},
                                              StudyFiles(tmp_path)))
    for line in ("| printer profile | prusa-mk3s-like |", "| technology | FFF |", "| bed size | 250 × 210 × 210 mm |",
                 "| nozzle diameter | 0.4 mm |", "| layer height (first layer) | 0.2 mm (0.2 mm) |",
                 "| solid layers, top and bottom | 5 and 4 |", "| infill | 15 %, gyroid pattern |",
                 "| supports | no |", "| slicer | PrusaSlicer-2.5.0 |",
                 "| slicer profile for pla | `profiles/prusa-mk3s-like+pla.ini` (SHA-256 1bd9053e3c15…) |"):
        assert line in markdown, line
    assert "_m" not in markdown.split("### Parts")[0].replace("mk3s", "")
    assert "(15 % gyroid infill, 2 perimeters, 5 top and 4 bottom solid layers)" in markdown


def test_a_style_2_design_s_mould_is_its_style_1_twin_s(tmp_path):
    mould = {"part": "a.1-mould", "kind": "di-mould", "file": "prints/a.1-mould.stl", "material": "pla",
             "volume_m3": 27.9e-6, "mass_kg": 34.6e-3, "source": {"design": "a.1", "used_by": ["a.1", "a.2"]}}
    markdown = render_markdown(prints_section({"prints": {"parts": [mould]}}, StudyFiles(tmp_path)))
    assert "has no mould row of its own (a.1-mould serves a.1 and a.2)." in markdown
