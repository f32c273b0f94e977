"""Pictures of part sets, rendered off screen with pyvista.

Rendering needs an OpenGL context; off screen pyvista's VTK picks EGL or
OSMesa.  A machine without either raises :class:`MissingComponent` naming
what to install.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from geomtools.errors import MissingComponent
from geomtools.signals import held_signals

#: Colours cycled through the parts of a picture.
PALETTE = ("#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3")


@dataclass(frozen=True)
class Shown:
    """One mesh in a picture, in metres, drawn at ``offset_m``."""

    label: str
    mesh: trimesh.Trimesh
    offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    opacity: float = 1.0


@contextmanager
def off_screen(plotter) -> Iterator:
    """Close the pyvista ``plotter`` after the block; a failed off-screen render in
    it (VTK's RuntimeError) raises :class:`MissingComponent` naming what to install."""
    try:
        yield plotter
    except RuntimeError as exc:
        raise MissingComponent(
            f"off-screen rendering failed ({exc}); install an OpenGL runtime "
            "(Debian: libegl1 libgl1 libosmesa6)") from exc
    finally:
        plotter.close()


def save_png(plotter, path) -> Path:
    """Save the pyvista ``plotter``'s picture as a PNG at ``path`` (its folder made); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(out))
    return out


def _polydata(mesh: trimesh.Trimesh, offset):
    import pyvista as pv

    faces = np.column_stack([np.full(len(mesh.faces), 3), mesh.faces]).ravel()
    return pv.PolyData(np.asarray(mesh.vertices) + np.asarray(offset, float), faces)


def render_parts(parts: Sequence[Shown], path, title: str = "", size_px=(1200, 800),
                 view: tuple[float, float, float] = (1.0, -1.4, 0.9)) -> Path:
    """Render ``parts`` into a PNG at ``path`` and return the path.

    The camera looks at the parts' joint bounding box from direction ``view``.
    Each part is labelled, and its bounding box (mm) is listed in a corner.
    """
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        # VTK's modules do not survive an interrupt while they load (a
        # segmentation fault, or an ImportError), nor a plotter half made
        # (its renderer, half built, fails when it is collected): the
        # interrupt is delivered after.
        with held_signals():
            import pyvista as pv
            import pyvista.plotting  # noqa: F401  (loaded by pv.Plotter otherwise)
            plotter = pv.Plotter(off_screen=True, window_size=list(size_px))
    except ImportError as exc:
        raise MissingComponent(f"rendering needs pyvista ({exc}); install aerotail's dependencies") from exc
    with off_screen(plotter):
        plotter.set_background("white")
        anchors, names, sizes = [], [], []
        for index, part in enumerate(parts):
            poly = _polydata(part.mesh, part.offset_m)
            poly.points *= 1000.0
            plotter.add_mesh(poly, color=PALETTE[index % len(PALETTE)], opacity=part.opacity,
                             smooth_shading=False, show_edges=False)
            lo, hi = poly.points.min(axis=0), poly.points.max(axis=0)
            anchors.append([(lo[0] + hi[0]) / 2, lo[1], hi[2]])
            names.append(part.label)
            sizes.append(f"{part.label}: {hi[0] - lo[0]:.1f} x {hi[1] - lo[1]:.1f} x {hi[2] - lo[2]:.1f}")
        plotter.add_point_labels(np.asarray(anchors), names, font_size=14, point_size=1,
                                 shape_opacity=0.6, always_visible=True, show_points=False)
        if title:
            plotter.add_text(title, position="upper_left", font_size=12, color="black")
        plotter.add_text("bounding boxes, mm:\n" + "\n".join(sizes), position="upper_right",
                         font_size=9, color="black")
        plotter.camera_position = "iso"
        plotter.camera.position = tuple(np.asarray(plotter.camera.focal_point) + 1000 * np.asarray(view))
        plotter.reset_camera()
        plotter.camera.zoom(1.35)
        return save_png(plotter, path)
