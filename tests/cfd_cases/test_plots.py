"""The plots of a case folder: the convergence plot and the mesh-study plot, drawn to PNG."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from cfd_cases.gci import grid_convergence
from cfd_cases.plots import _case_record, _case_title, convergence_plot, mesh_study_plot
from geomtools.errors import AerotailError

#: The function-object output and log of a real OpenFOAM v1912 run.
REAL = Path(__file__).resolve().parent / "data" / "openfoam" / "v1912_real"


def test_mesh_study_plot_writes_a_picture(tmp_path):
    import matplotlib.image

    # the published hemisphere-cup study of spec/cfd.md, plus a fourth mesh
    cells = (14_000, 46_000, 374_000, 535_000)
    cd = (1.444, 1.422, 1.414, 1.370)
    result = grid_convergence(cells[:3], cd[:3])
    out = mesh_study_plot(cells, cd, result, tmp_path / "study" / "mesh.png")
    assert out == tmp_path / "study" / "mesh.png"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 15_000
    pixels = matplotlib.image.imread(out)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 400
    assert pixels[..., :3].std() > 0.03
    assert len(np.unique(pixels[..., :3].reshape(-1, 3), axis=0)) > 50


def test_mesh_study_plot_checks_its_inputs(tmp_path):
    result = grid_convergence((8000, 1000, 125), (1.0, 1.05, 1.2))
    with pytest.raises(ValueError, match="one length"):
        mesh_study_plot((8000, 1000, 125), (1.0, 1.05), result, tmp_path / "m.png")
    with pytest.raises(ValueError, match="positive"):
        mesh_study_plot((8000, 0, 125), (1.0, 1.05, 1.2), result, tmp_path / "m.png")


def _assert_picture(path: Path, min_bytes: int = 20_000):
    import matplotlib.image

    assert path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > min_bytes
    pixels = matplotlib.image.imread(path)
    assert pixels.shape[0] > 300 and pixels.shape[1] > 400
    assert pixels[..., :3].std() > 0.05                     # not a blank page
    assert len(np.unique(pixels[..., :3].reshape(-1, 3), axis=0)) > 50   # lines in several colours


def test_convergence_plot_writes_a_picture(tmp_path):
    case = tmp_path / "cube"
    shutil.copytree(REAL, case)
    (case / "case.json").write_text('{"name": "cube, 24 mm, 16 m/s"}')
    out = convergence_plot(case, tmp_path / "pictures" / "convergence.png", window=3)
    assert out == tmp_path / "pictures" / "convergence.png"
    _assert_picture(out)


def test_convergence_plots_drawn_from_many_threads_all_come_out(tmp_path):
    # Regression: `cfd run --jobs 2` crashed in matplotlib's text layout
    # (not thread-safe) when two cases finished at once.
    from concurrent.futures import ThreadPoolExecutor

    case = tmp_path / "cube"
    shutil.copytree(REAL, case)
    (case / "case.json").write_text('{"name": "cube, 24 mm, 16 m/s"}')
    with ThreadPoolExecutor(max_workers=4) as pool:
        outs = list(pool.map(lambda i: convergence_plot(case, tmp_path / f"c{i}.png", window=3),
                             range(8)))
    for out in outs:
        _assert_picture(out)


def test_convergence_plot_falls_back_on_the_log(tmp_path):
    case = tmp_path / "case"
    shutil.copytree(REAL / "postProcessing/forces", case / "postProcessing/forces")
    shutil.copy(REAL / "log.simpleFoam", case / "log.simpleFoam")
    _assert_picture(convergence_plot(case, tmp_path / "c.png"))


def test_convergence_plot_needs_something_to_draw(tmp_path):
    with pytest.raises(AerotailError, match="no residual output"):
        convergence_plot(tmp_path, tmp_path / "c.png")
    with pytest.raises(ValueError, match="window"):
        convergence_plot(REAL, tmp_path / "c.png", window=0)


def test_convergence_plot_reads_names_from_case_json(tmp_path):
    case = tmp_path / "renamed"
    shutil.copytree(REAL / "postProcessing/forceCoeffs", case / "postProcessing/cdRule")
    with pytest.raises(AerotailError, match="no residual output"):
        convergence_plot(case, tmp_path / "c.png")
    (case / "case.json").write_text(
        '{"inputs": {"name": "cup-19mm"}, "function_objects": {"coefficients": "cdRule"}, '
        '"flow_direction": [0, 0, 1]}')
    _assert_picture(convergence_plot(case, tmp_path / "c.png"), min_bytes=10_000)


@pytest.mark.parametrize("text, title", [
    ('{"name": "plate"}', "plate"),
    ('{"inputs": {"name": "cup-19mm"}}', "cup-19mm"),
    ('{"inputs": 3}', "case"),
    ("not json", "case"),
])
def test_plot_title_from_case_json(tmp_path, text, title):
    case = tmp_path / "case"
    case.mkdir()
    (case / "case.json").write_text(text)
    assert _case_title(case, _case_record(case)) == title
