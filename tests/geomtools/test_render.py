"""Pictures of parts (geomtools.render)."""

import matplotlib.image
import numpy as np

from geomtools.meshcheck import to_trimesh
from geomtools.render import Shown, render_parts
from geomtools.solids import ball
from mesh_cases import cube


def test_render_parts_writes_a_png_of_the_stated_size(tmp_path):
    parts = [Shown("cube", cube()),
             Shown("ball", to_trimesh(ball((0.0, 0.0, 0.0), 0.006, 24)), offset_m=(0.0, 0.03, 0.0), opacity=0.7)]
    width, height = 320, 240
    out = render_parts(parts, tmp_path / "pictures" / "parts.png", title="two parts", size_px=(width, height))
    assert out == tmp_path / "pictures" / "parts.png"
    assert out.stat().st_size > 0
    image = matplotlib.image.imread(out)
    assert image.shape[:2] == (height, width)
    pixels = image.reshape(-1, image.shape[-1])[:, :3]
    assert len(np.unique(pixels, axis=0)) > 10  # not one colour: the parts were drawn
    # a white background round coloured parts
    assert np.allclose(image[0, 0, :3], 1.0)
    assert np.any(np.abs(pixels[:, 0] - pixels[:, 2]) > 0.2)
    assert [p.name for p in out.parent.iterdir()] == ["parts.png"]
