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
    assert "| `nozzle_mm` | 0.4 mm |" in markdown and "Renders" not in markdown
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
