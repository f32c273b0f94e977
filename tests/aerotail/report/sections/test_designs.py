"""The designs section: a row per design and the previews."""

from aerotail.report.blocks import Gallery, MissingPicture
from aerotail.report.formatting import StudyFiles
from aerotail.report.markdown import render_markdown
from aerotail.report.sections.designs import designs_section


def test_an_older_record_s_preview_true_means_the_folder_s_preview(tmp_path):
    designs = [{"name": "a.1", "status": "built", "folder": "designs/a.1", "preview": True},
               {"name": "b.1", "status": "failed", "preview": None, "error": "boolean failed", "log": "b.log"}]
    blocks = designs_section({"designs": designs}, StudyFiles(tmp_path))
    gallery = next(b for b in blocks if isinstance(b, Gallery))
    assert gallery.pictures == (MissingPicture("design a.1", "designs/a.1/preview.png", "file missing"),)
    markdown = render_markdown(blocks)
    assert "| a.1 | built | – | – | – | – | – | – | – | `designs/a.1` | none |" in markdown
    assert ("| b.1 | **FAILED** | – | – | – | – | – | – | – | – "
            "| boolean failed — log: `b.log` **MISSING** |") in markdown
    # Every dash is explained under the table.
    assert "*– under “record”: no folder recorded.*" in markdown
    assert "– under “frame mass (g)”: a failed design has no figures; the error column says why." in markdown
    assert "No preview for: b.1." in markdown


def test_a_study_without_designs_says_so(tmp_path):
    assert render_markdown(designs_section({"designs": []}, StudyFiles(tmp_path))) == "The study has no designs.\n"
