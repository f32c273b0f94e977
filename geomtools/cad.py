"""B-rep solids for CAD programs, and the STEP files that carry them.

A part's STL is a faceted mesh a CAD program can only import as it is; its
STEP file holds the same part as a boundary representation (planes,
cylinders, spheres and splines) that the program can edit, fillet and
dimension.  The solids are built with build123d, on OCCT through its OCP
binding, which this module imports on first use: nothing that writes only
STLs pays for it.

Units: every function here takes metres, like the rest of the toolkit, and
builds its shapes in millimetres, the unit of the STEP file (the print
boundary); :data:`MM_PER_M` is the one scale between them.

Outlines (:func:`outline_wire`) are splines through the points of a cut or
sampled outline, split at its corners; the largest distance from a spline to
the polyline through its points is measured and returned with the wire, and
an outline whose splines would stray further than the tolerance asked for
is split until they do not.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geomtools.atomic import atomic_write_bytes
from geomtools.errors import GeometryError
from geomtools.signals import import_held

__all__ = ["MM_PER_M", "SPLINE_MAX_POINTS", "SPLINE_TOL_M", "STEP_TIMESTAMP", "STEP_VOLUME_TOL", "VOLUME_EPS",
           "Outline", "SolidReport", "assembly", "b3d", "check_volume", "face_from_loops", "outline_wire", "prism",
           "solid_report", "solid_volume_m3", "step_bytes", "write_step"]

#: Millimetres per metre: solids are built in the STEP file's unit.
MM_PER_M = 1000.0
#: The time written in every STEP file's header: fixed, so that one solid
#: always writes the same bytes and the manifests' hashes name the content.
STEP_TIMESTAMP = "2000-01-01T00:00:00"
#: A solid's volume and its STL's may differ by this share of the STL's.
STEP_VOLUME_TOL = 0.005
#: The most a splined outline may stray from the polyline through its
#: points, m (5 um, a twentieth of a fine print layer).
SPLINE_TOL_M = 5e-6
#: A turn of the outline sharper than this at one point is a corner, where
#: one spline ends and the next begins, rad.
CORNER_RAD = math.radians(12.0)
#: Points of an outline closer than this are one point, m.
MERGE_M = 1e-8
#: An outline is split at most this many times while its splines stray too far.
MAX_SPLITS = 2000
#: Points per spline at most for solids whose volume other programs measure
#: (the ``max_points`` of :func:`outline_wire`).
SPLINE_MAX_POINTS = 16


def b3d():
    """The build123d module, imported on first use (with SIGINT held, see
    :func:`geomtools.signals.import_held`)."""
    return import_held("build123d")


def _mm(points_m) -> np.ndarray:
    return np.asarray(points_m, float) * MM_PER_M


@dataclass(frozen=True)
class SolidReport:
    """What OCCT finds of a shape about to be written (metres).

    Attributes
    ----------
    what : str
    valid : bool
        OCCT's shape check (``BRepCheck_Analyzer``) passed.
    closed : bool
        Every shell of every solid is closed (each edge bounds two faces).
    solids : int
    volume_m3 : float
    bbox_min_m, bbox_max_m : tuple of 3 floats
    """

    what: str
    valid: bool
    closed: bool
    solids: int
    volume_m3: float
    bbox_min_m: tuple[float, float, float]
    bbox_max_m: tuple[float, float, float]

    @property
    def extents_m(self) -> np.ndarray:
        return np.subtract(self.bbox_max_m, self.bbox_min_m)

    def to_record(self) -> dict:
        return {"valid": self.valid, "closed": self.closed, "solids": self.solids,
                "volume_m3": self.volume_m3, "bbox_min_m": list(self.bbox_min_m),
                "bbox_max_m": list(self.bbox_max_m)}


def _closed(solid) -> bool:
    from OCP.BRep import BRep_Tool

    shells = solid.shells()
    return bool(shells) and all(BRep_Tool.IsClosed_s(shell.wrapped) for shell in shells)


def solid_report(shape_mm, what: str) -> SolidReport:
    """The checks of :class:`SolidReport` on a shape built in millimetres."""
    solids = list(shape_mm.solids())
    box = shape_mm.bounding_box(optimal=True)
    return SolidReport(what=what, valid=bool(shape_mm.is_valid), closed=bool(solids) and all(map(_closed, solids)),
                       solids=len(solids), volume_m3=float(sum(s.volume for s in solids)) / MM_PER_M ** 3,
                       bbox_min_m=tuple(float(v) / MM_PER_M for v in box.min),
                       bbox_max_m=tuple(float(v) / MM_PER_M for v in box.max))


#: Relative error of each face's share of a volume (:func:`solid_volume_m3`).
VOLUME_EPS = 1e-6


def solid_volume_m3(shape_mm) -> float:
    """The volume of a shape's solids (built in millimetres), m^3, by OCCT's
    adaptive Gauss-Kronrod integration over each span of each face (to
    :data:`VOLUME_EPS` of each face's share).

    OCCT's default (``Shape.volume``, fixed Gauss points per face, which
    :func:`solid_report` and gmsh report) strays on long spline faces: a
    12-tooth spur gear of module 1 mm whose solid holds its STL's volume to
    1e-4 measured 0.18 % under it.
    """
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    total = 0.0
    for solid in shape_mm.solids():
        props = GProp_GProps()
        if BRepGProp.VolumePropertiesGK_s(solid.wrapped, props, VOLUME_EPS, True, True) < 0.0:
            raise GeometryError("OCCT could not integrate a solid's volume")
        total += float(props.Mass())
    return total / MM_PER_M ** 3


def _require_sound(report: SolidReport) -> None:
    if not report.valid:
        raise GeometryError(f"{report.what}: the solid fails OCCT's shape check; no STEP file is written")
    if report.solids == 0 or not report.closed:
        raise GeometryError(f"{report.what}: {report.solids} solid(s), "
                            f"{'closed' if report.closed else 'not all closed'}; a STEP file needs closed "
                            f"solids")
    if not report.volume_m3 > 0.0:
        raise GeometryError(f"{report.what}: the solid's volume is {report.volume_m3:.3g} m^3")


#: The ids OCCT's STEP writer gives the placements of an assembly's parts
#: come from a counter that runs on through the process; they are numbered
#: again from 1 in each file, so one shape writes the same bytes every time.
_USAGE_ID = re.compile(rb"NEXT_ASSEMBLY_USAGE_OCCURRENCE\('\d+'")


def step_bytes(shape_mm) -> bytes:
    """The STEP file (AP214, millimetres, :data:`STEP_TIMESTAMP`) of a shape."""
    b = b3d()
    buffer = io.BytesIO()
    if not b.export_step(shape_mm, buffer, unit=b.Unit.MM, timestamp=STEP_TIMESTAMP):
        raise GeometryError("OCCT's STEP writer refused the shape")
    count = iter(range(1, 1 << 30))
    return _USAGE_ID.sub(lambda _: b"NEXT_ASSEMBLY_USAGE_OCCURRENCE('%d'" % next(count), buffer.getvalue())


def write_step(shape_mm, path, what: str) -> SolidReport:
    """Check a shape (built in millimetres) and write it as a STEP file.

    Raises
    ------
    GeometryError
        When the shape is not valid, not closed, or has no volume: nothing
        is written then.
    """
    report = solid_report(shape_mm, what)
    _require_sound(report)
    atomic_write_bytes(Path(path), step_bytes(shape_mm))
    return report


def check_volume(report: SolidReport, stl_volume_m3: float, tolerance: float = STEP_VOLUME_TOL) -> float:
    """The solid's volume relative to its STL's, minus one; GeometryError when
    it is more than ``tolerance`` either way."""
    gap = report.volume_m3 / stl_volume_m3 - 1.0
    if not abs(gap) <= tolerance:
        raise GeometryError(f"{report.what}: the solid's volume {report.volume_m3 * 1e9:.6g} mm^3 is "
                            f"{gap * 100:+.3g} % of its STL's {stl_volume_m3 * 1e9:.6g} mm^3 (at most "
                            f"{tolerance * 100:g} % either way)")
    return gap


def assembly(children: Sequence[tuple[str, object]], label: str):
    """One compound of labelled solids (a STEP assembly): ``children`` are
    ``(label, shape_mm)``, each already where it belongs."""
    b = b3d()
    parts = []
    for name, shape in children:
        shape.label = name
        parts.append(shape)
    return b.Compound(children=parts, label=label)


# -- outlines -------------------------------------------------------------------
@dataclass(frozen=True)
class Outline:
    """A closed wire (millimetres, z = 0) through an outline's points.

    Attributes
    ----------
    wire : build123d.Wire
    deviation_m : float
        The most any of its splines strays from the polyline through the
        points it passes, m.
    splines, lines : int
        Edges of each kind.
    points : int
        Points of the outline (after merging those closer than :data:`MERGE_M`).
    """

    wire: object
    deviation_m: float
    splines: int
    lines: int
    points: int


def _clean_loop(points_m) -> np.ndarray:
    pts = np.asarray(points_m, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
        raise GeometryError(f"an outline needs (n >= 3, 2) points, got shape {pts.shape}")
    keep = [0]
    for i in range(1, len(pts)):
        if np.linalg.norm(pts[i] - pts[keep[-1]]) > MERGE_M:
            keep.append(i)
    pts = pts[keep]
    if np.linalg.norm(pts[-1] - pts[0]) <= MERGE_M:
        pts = pts[:-1]
    if len(pts) < 3:
        raise GeometryError("an outline has fewer than 3 distinct points")
    return pts


def _turns(pts: np.ndarray) -> np.ndarray:
    """The turn of a closed polyline at each point, rad (0 where it runs straight on)."""
    into = pts - np.roll(pts, 1, axis=0)
    out = np.roll(pts, -1, axis=0) - pts
    cross = into[:, 0] * out[:, 1] - into[:, 1] * out[:, 0]
    dot = (into * out).sum(axis=1)
    return np.abs(np.arctan2(cross, dot))


def _spline_deviation(edge, run_mm: np.ndarray, params: np.ndarray) -> float:
    """The most ``edge`` (a spline through ``run_mm`` at ``params``) strays
    from the polyline of ``run_mm``, mm: at the middle parameter of each span
    and at its quarters."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    curve = BRepAdaptor_Curve(edge.wrapped)
    u0, u1 = curve.FirstParameter(), curve.LastParameter()
    worst = 0.0
    for i in range(len(run_mm) - 1):
        a, b = run_mm[i], run_mm[i + 1]
        ab = b - a
        length2 = float(ab @ ab)
        for share in (0.25, 0.5, 0.75):
            u = params[i] + share * (params[i + 1] - params[i])
            p = curve.Value(u0 + u * (u1 - u0))
            q = np.array([p.X(), p.Y()])
            t = 0.0 if length2 == 0.0 else min(1.0, max(0.0, float((q - a) @ ab) / length2))
            worst = max(worst, float(np.linalg.norm(q - (a + t * ab))))
    return worst


def _run_edge(run_mm: np.ndarray, periodic: bool):
    b = b3d()
    if len(run_mm) == 2:
        return b.Edge.make_line(b.Vector(*run_mm[0], 0.0), b.Vector(*run_mm[1], 0.0)), 0.0, "line"
    through = run_mm if not periodic else np.vstack([run_mm, run_mm[:1]])
    chords = np.linalg.norm(np.diff(through, axis=0), axis=1)
    params = np.concatenate([[0.0], np.cumsum(chords)]) / chords.sum()
    pts = [b.Vector(x, y, 0.0) for x, y in run_mm]
    edge = b.Edge.make_spline(pts, periodic=periodic, parameters=list(params), scale=False)
    return edge, _spline_deviation(edge, through, params), "spline"


def outline_wire(points_m, tol_m: float = SPLINE_TOL_M, corner_rad: float = CORNER_RAD,
                 max_points: int | None = None, breaks: Sequence[int] = ()) -> Outline:
    """A closed wire of splines through a closed outline's points.

    Parameters
    ----------
    points_m : (n, 2) float, m
        The outline, in order, closed implicitly (last to first).
    tol_m : float, m
        The most a spline may stray from the polyline through its points:
        a run whose spline strays further is split at its sharpest turn and
        both halves fitted again.
    corner_rad : float
        Turns sharper than this start a new spline.
    max_points : int or None
        At most this many points per spline (>= 3; None: no limit): a
        longer run between corners is cut into equal pieces.  OCCT's
        default mass properties (what ``Shape.volume`` and other readers
        of the file use) integrate each face with a fixed number of Gauss
        points, whatever the spline's spans: a prism of splines through a
        hundred points each measured 0.4 % over its true volume, one of
        splines through at most :data:`SPLINE_MAX_POINTS` within 1e-5.
    breaks : sequence of int
        Indices of points (of ``points_m`` as given, none of them merged
        into a neighbour) where a spline ends and the next begins, besides
        the corners: where a caller puts an edge of its own.

    Raises
    ------
    GeometryError
        When the outline cannot be splined within ``tol_m``.
    """
    b = b3d()
    pts = _clean_loop(points_m)
    if len(breaks) and len(pts) != len(np.asarray(points_m)):
        raise GeometryError(f"an outline with breaks at given points has points closer than "
                            f"{MERGE_M * 1e9:g} nm, which would be merged")
    mm = _mm(pts)
    turns = _turns(pts)
    breaks = sorted({int(i) for i in np.flatnonzero(turns > corner_rad)}
                    | {int(i) % len(pts) for i in breaks})
    n = len(pts)
    tol_mm = tol_m * MM_PER_M
    if max_points is not None:
        if isinstance(max_points, bool) or not isinstance(max_points, int) or max_points < 3:
            raise ValueError(f"max_points must be a whole number >= 3 or None, got {max_points!r}")
        if not breaks and n > max_points:
            breaks = [0]
        cut = []
        for k, first in enumerate(breaks):
            # Points first .. last (the next break), round the loop for the last run.
            span = (breaks[(k + 1) % len(breaks)] - first) % n or n
            pieces = math.ceil(span / (max_points - 1))
            cut += [(first + round(j * span / pieces)) % n for j in range(pieces)]
        breaks = sorted(set(cut))
    if not breaks:
        edge, dev, _ = _run_edge(mm, periodic=True)
        if dev <= tol_mm:
            return Outline(b.Wire([edge]), dev / MM_PER_M, 1, 0, n)
        breaks = [int(np.argmax(turns)), int((np.argmax(turns) + n // 2) % n)]
        breaks.sort()
    # Runs from break to break, the last wrapping round to the first; a run
    # whose spline strays too far is split in two at its sharpest inner turn.
    def run(first: int, last: int) -> np.ndarray:
        return np.arange(first, last + 1) if last > first else np.r_[np.arange(first, n), np.arange(0, last + 1)]

    stack = [run(breaks[k], breaks[(k + 1) % len(breaks)]) for k in range(len(breaks))][::-1]
    ordered, kinds, worst, splits = [], [], 0.0, 0
    while stack:
        idx = stack.pop()
        edge, dev, kind = _run_edge(mm[idx], periodic=False)
        if dev > tol_mm and len(idx) > 2:
            splits += 1
            if splits > MAX_SPLITS:
                raise GeometryError(f"an outline of {n} points cannot be splined within {tol_m * 1e6:g} um")
            inner = np.arange(1, len(idx) - 1)
            at = int(inner[np.argmax(turns[idx[inner]])]) if len(inner) > 2 else len(idx) // 2
            stack += [idx[at:], idx[:at + 1]]
            continue
        ordered.append(edge)
        kinds.append(kind)
        worst = max(worst, dev)
    wire = b.Wire(ordered)
    if not wire.is_closed:
        raise GeometryError(f"the splines of an outline of {n} points do not close")
    return Outline(wire, worst / MM_PER_M, kinds.count("spline"), kinds.count("line"), n)


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def face_from_loops(loops_m, tol_m: float = SPLINE_TOL_M,
                    max_points: int | None = None) -> tuple[object, float]:
    """A planar face (mm, z = 0) bounded by the largest loop, with the others
    as holes; and the most its splines stray from the loops' points, m
    (``max_points`` as in :func:`outline_wire`)."""
    b = b3d()
    loops = [_clean_loop(loop) for loop in loops_m]
    if not loops:
        raise GeometryError("a face needs at least one loop")
    loops.sort(key=lambda loop: -abs(_signed_area(loop)))
    outlines = [outline_wire(loop, tol_m, max_points=max_points) for loop in loops]
    face = b.Face(outlines[0].wire, [o.wire for o in outlines[1:]])
    return face, max(o.deviation_m for o in outlines)


def prism(loops_m, z0_m: float, z1_m: float, tol_m: float = SPLINE_TOL_M,
          max_points: int | None = None) -> tuple[object, float]:
    """The loops' face (see :func:`face_from_loops`) extruded from ``z0_m`` to
    ``z1_m``: a solid in millimetres, and its outline deviation, m."""
    b = b3d()
    face, deviation = face_from_loops(loops_m, tol_m, max_points)
    solid = b.Solid.extrude(face, b.Vector(0.0, 0.0, (z1_m - z0_m) * MM_PER_M))
    return solid.moved(b.Location((0.0, 0.0, z0_m * MM_PER_M))), deviation
