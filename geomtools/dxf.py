"""DXF drawings of closed 2D outlines, millimetres, for laser cutters and CAD sketches.

Each part is one layer of closed polylines (LWPOLYLINE, ``closed`` set).
An outline's points are first reduced: a point is dropped while the
polyline without it stays within the chordal tolerance of every point it
replaces (Douglas-Peucker on the closed loop), so a cut flank sampled every
few micrometres becomes a few hundred vertices a CAD program handles, and
the drawing still matches the outline within the stated tolerance.
ezdxf (loaded on first use) writes the file; the writer reads it back and
checks that every entity is closed and on its layer.
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geomtools.atomic import atomic_write_bytes
from geomtools.errors import GeometryError, InvalidDesign
from geomtools.signals import import_held

__all__ = ["DXF_TOL_M", "DxfReport", "reduce_loop", "read_dxf_loops", "write_dxf"]

#: Chordal tolerance of the drawings: the most a reduced outline strays from
#: the points it was reduced from, m.
DXF_TOL_M = 5e-6
#: Millimetres per metre: the drawing's unit.
MM_PER_M = 1000.0
#: DXF's code for millimetres ($INSUNITS).
_INSUNITS_MM = 4
#: A layer name: letters, digits, '.', '_' and '-' (DXF forbids <>/\":;?*|=').
LAYER_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,95}$")


@dataclass(frozen=True)
class DxfReport:
    """What a drawing holds.

    Attributes
    ----------
    layers : dict of str to int
        Closed polylines per layer.
    points_in, points_out : int
        Outline points before and after the reduction.
    tolerance_m : float
        The chordal tolerance asked for.
    deviation_m : float
        The most any dropped point lies from the reduced polyline, m.
    """

    layers: dict
    points_in: int
    points_out: int
    tolerance_m: float
    deviation_m: float

    def to_record(self) -> dict:
        return {"layers": dict(self.layers), "points_in": self.points_in, "points_out": self.points_out,
                "tolerance_m": self.tolerance_m, "deviation_m": self.deviation_m}


def _point_segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    length2 = float(ab @ ab)
    if length2 == 0.0:
        return np.linalg.norm(points - a, axis=1)
    t = np.clip((points - a) @ ab / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def _reduce_open(points: np.ndarray, tol: float) -> tuple[list[int], float]:
    """Indices kept by Douglas-Peucker on an open polyline (ends kept), and
    the largest distance of a dropped point from the kept polyline."""
    keep = {0, len(points) - 1}
    stack = [(0, len(points) - 1)]
    worst = 0.0
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        d = _point_segment_distances(points[i + 1:j], points[i], points[j])
        k = int(np.argmax(d))
        if d[k] > tol:
            keep.add(i + 1 + k)
            stack += [(i, i + 1 + k), (i + 1 + k, j)]
        else:
            worst = max(worst, float(d[k]))
    return sorted(keep), worst


def reduce_loop(loop_m, tol_m: float = DXF_TOL_M) -> tuple[np.ndarray, float]:
    """A closed outline's points reduced to ``tol_m``; and the largest
    distance of a dropped point from the reduced loop, m.

    The loop is cut at its two points furthest apart, and each half reduced,
    so the reduction does not depend on where the loop was started.
    """
    pts = np.asarray(loop_m, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3 or not np.isfinite(pts).all():
        raise GeometryError(f"an outline needs (n >= 3, 2) finite points, got shape {pts.shape}")
    if np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    first = int(np.argmax(np.linalg.norm(pts - pts[0], axis=1)))
    second = int(np.argmax(np.linalg.norm(pts - pts[first], axis=1)))
    pts = np.roll(pts, -second, axis=0)
    first = (first - second) % len(pts)
    half_a, worst_a = _reduce_open(pts[:first + 1], tol_m)
    ring = np.vstack([pts[first:], pts[:1]])
    half_b, worst_b = _reduce_open(ring, tol_m)
    kept = [*half_a, *[first + i for i in half_b[1:-1]]]
    return pts[kept], max(worst_a, worst_b)


def _ezdxf():
    return import_held("ezdxf")


def write_dxf(layers: Sequence[tuple[str, Sequence]], path, tol_m: float = DXF_TOL_M) -> DxfReport:
    """Write closed outlines (metres) as a DXF drawing in millimetres.

    Parameters
    ----------
    layers : sequence of (str, sequence of (n, 2) arrays)
        One layer per part (its name) and the part's outlines, metres.
    path : path-like
    tol_m : float, m
        Chordal tolerance of the point reduction (:func:`reduce_loop`).

    Raises
    ------
    InvalidDesign
        For a layer name DXF cannot hold, or one given twice.
    GeometryError
        For an outline of fewer than three points, or a drawing that does
        not read back closed.
    """
    ezdxf = _ezdxf()
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = _INSUNITS_MM
    doc.header["$MEASUREMENT"] = 1
    space = doc.modelspace()
    counts, points_in, points_out, worst = {}, 0, 0, 0.0
    for name, loops in layers:
        if not isinstance(name, str) or not LAYER_NAME.match(name):
            raise InvalidDesign("layer", f"DXF layer name {name!r} must be 1-96 letters, digits, '.', '_' or '-'")
        if name in counts:
            raise InvalidDesign("layer", f"DXF layer {name!r} is given twice")
        doc.layers.add(name)
        counts[name] = 0
        for loop in loops:
            reduced, deviation = reduce_loop(loop, tol_m)
            points_in += len(loop)
            points_out += len(reduced)
            worst = max(worst, deviation)
            space.add_lwpolyline((reduced * MM_PER_M).tolist(), format="xy", close=True,
                                 dxfattribs={"layer": name})
            counts[name] += 1
    stream = io.StringIO()
    doc.write(stream)
    data = stream.getvalue().encode("utf-8")
    read = read_dxf_loops(data)
    if {k: len(v) for k, v in read.items()} != {k: v for k, v in counts.items() if v}:
        raise GeometryError(f"the DXF drawing reads back as {sorted((k, len(v)) for k, v in read.items())}, "
                            f"not the {sorted(counts.items())} closed outlines written")
    atomic_write_bytes(Path(path), data)
    return DxfReport(counts, points_in, points_out, float(tol_m), worst)


def read_dxf_loops(source) -> dict[str, list[np.ndarray]]:
    """The closed polylines of a drawing, metres, by layer.

    Parameters
    ----------
    source : path-like or bytes
        A DXF file, or its bytes.

    Raises
    ------
    GeometryError
        When an entity is not a closed LWPOLYLINE, or the drawing's unit is
        not millimetres.
    """
    ezdxf = _ezdxf()
    if isinstance(source, bytes):
        doc = ezdxf.read(io.StringIO(source.decode("utf-8")))
    else:
        doc = ezdxf.readfile(str(source))
    if doc.header.get("$INSUNITS") != _INSUNITS_MM:
        raise GeometryError(f"the drawing's unit ($INSUNITS) is {doc.header.get('$INSUNITS')!r}, not millimetres")
    out: dict[str, list[np.ndarray]] = {}
    for entity in doc.modelspace():
        if entity.dxftype() != "LWPOLYLINE" or not entity.closed:
            raise GeometryError(f"the drawing holds a {entity.dxftype()} that is not a closed polyline")
        pts = np.array([(x, y) for x, y in entity.get_points(format="xy")], float) / MM_PER_M
        out.setdefault(entity.dxf.layer, []).append(pts)
    return out
