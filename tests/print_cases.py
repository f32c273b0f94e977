"""Parts and settings shared by the tests of the print pipeline (prints/).

Tests that slice run the real PrusaSlicer (CI installs it, scripts/setup.sh);
they are skipped, with a reason saying what to install, only where the
``prusa-slicer`` binary is absent (:data:`needs_slicer`).
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import trimesh

from geomtools.materials import MATERIALS
from prints.printers import PRINTERS

HAVE_SLICER = shutil.which("prusa-slicer") is not None
needs_slicer = pytest.mark.skipif(not HAVE_SLICER, reason="PrusaSlicer is not installed "
                                                          "(apt-get install prusa-slicer; CI installs it)")

PLA = MATERIALS["pla"]
MK3S = PRINTERS["prusa-mk3s-like"]


def box(size_mm, at_mm=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    """A box of ``size_mm`` (x, y, z), corner at ``at_mm``, returned in metres."""
    size = np.asarray(size_mm, float) * 1e-3
    mesh = trimesh.creation.box(size)
    mesh.apply_translation(size / 2 + np.asarray(at_mm, float) * 1e-3)
    return mesh


def thin_tube() -> trimesh.Trimesh:
    """A 20 mm square tube with 0.3 mm walls, open at both ends."""
    outer = box((20, 20, 20))
    inner = box((19.4, 19.4, 30), at_mm=(0.3, 0.3, -5))
    return trimesh.boolean.difference([outer, inner], engine="manifold")


def c_design(style=2):
    """Rig design "c": 3 ribs, rim 1.55 cm, 12 cm of frame, dome film."""
    from drag_inducers.build import DIDesign
    from drag_inducers.films import FilmDesign
    from drag_inducers.frame import FrameDesign

    return DIDesign(frame=FrameDesign(3, 0.0155, 0.12), film=FilmDesign("dome"), style=style)


def entry(manifest: dict, name: str) -> dict:
    return next(e for e in manifest["parts"] if e["part"] == name)
