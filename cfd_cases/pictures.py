"""Pictures of a solved case's flow: slices of the velocity magnitude, PNG.

A slice is cut through the internal mesh of the case's latest time (the
top-level time folder, so a parallel run must have been reconstructed) with
a plane, coloured by |U| in m/s, and drawn face-on with the walls' outline
where the plane cuts them, the section of a closed wall filled grey.
The plane's two in-plane axes are chosen by :func:`plane_axes`; coordinates
along them are shown in millimetres.  :func:`rotor_pictures` draws the two
slices of a rotor case, in its plane of rotation and across its first drag
inducer, into the case's ``plots/`` folder.

Rendering is off screen with pyvista (VTK picks EGL or OSMesa); a machine
without pyvista or an OpenGL runtime raises :class:`MissingComponent`
naming what to install, as :mod:`geomtools.render` does.
"""

from __future__ import annotations

import math
import numbers
import os
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfd_cases.records import CASE_FILE
from cfd_cases.tables import TIME_FOLDER
from geomtools.errors import AerotailError, InvalidDesign, MissingComponent
from geomtools.records import Fields, read_json
from geomtools.render import off_screen, save_png

__all__ = ["ACROSS_DI_PNG", "CaseNotSolved", "ON_FACE_TOL", "ROTATION_PLANE_PNG", "SIZE_PX", "latest_time",
           "plane_axes", "rotor_pictures", "slice_picture"]

#: Files :func:`rotor_pictures` writes, in the case's ``plots/`` folder.
PLOTS_DIR = "plots"
ROTATION_PLANE_PNG = "velocity_rotation_plane.png"
ACROSS_DI_PNG = "velocity_across_di.png"
#: Half-width of the square each rotor picture shows, in tip radii: the
#: whole rotor with the air it drags round it, and one DI with its near wake.
ROTATION_EXTENT_TIPS = 1.6
DI_EXTENT_TIPS = 0.6
#: Picture size, pixels (width, height): the square of the slice on the
#: left, the scalar bar on the right.
SIZE_PX = (1040, 880)
#: The view's half-height as a multiple of the square's half-width: room
#: for the axis labels below and to the left of the square.
_MARGIN = 1.22
#: The square's centre, as a fraction of the picture's width from its left
#: edge (the rest is the scalar bar's).
_SQUARE_CENTRE_X = 0.44
#: ``rotor.axis`` must be a unit vector to this tolerance on its length.
AXIS_UNIT_TOL = 1e-6
#: A DI centre closer to the axis than this fraction of the tip radius has
#: no radial direction.
_ON_AXIS_TIPS = 1e-6

#: A plane this close to a boundary face of the mesh, relative to the mesh's
#: size, is moved into the mesh by as much (a plane on a face cuts no cell).
ON_FACE_TOL = 1e-6
#: Fill of a body's section where the plane cuts it.
_SECTION_COLOUR = "#a0a0a0"

#: VTK's renderers are not thread-safe, and the runner works on several
#: cases at once with ``--jobs``: one picture is drawn at a time.
_DRAWING = threading.Lock()


class CaseNotSolved(AerotailError):
    """A case has no solution to draw: no mesh, no time folder beyond 0, or
    no such field in its latest one.

    The message starts with the folder at fault, also kept as ``path``.
    """

    def __init__(self, path, message: str):
        self.path = Path(path)
        super().__init__(f"{path}: {message}")


@dataclass(frozen=True)
class _Flow:
    """A case's mesh and one velocity field at one time, as pyvista read them."""

    case: Path
    time: str
    field: str
    internal: object  # pyvista.UnstructuredGrid, point and cell data
    walls: list  # pyvista.PolyData, one per wall patch


def latest_time(case_dir) -> str:
    """The name of the case's latest top-level time folder after 0 (``"428"``).

    Raises
    ------
    CaseNotSolved
        For a folder that does not exist or holds no time folder beyond 0;
        when only ``processor*`` folders hold later times, the message says
        to reconstruct them.
    """
    case = Path(case_dir)
    if not case.is_dir():
        raise CaseNotSolved(case, "no such case folder")
    times = [(float(p.name), p.name) for p in case.iterdir() if p.is_dir() and TIME_FOLDER.match(p.name)]
    solved = [item for item in times if item[0] > 0]
    if solved:
        return max(solved)[1]
    found = ", ".join(name for _, name in sorted(times)) or "none"
    decomposed = sorted(p.name for p in case.glob("processor*") if p.is_dir())
    hint = (f"; {len(decomposed)} processor folders hold the parallel run: reconstruct it "
            "(reconstructPar -latestTime)") if decomposed else "; run the case first (aerotail cfd run CASE)"
    raise CaseNotSolved(case, f"has no time folder beyond 0 (time folders: {found}){hint}")


def _solved_case(case_dir, field: str) -> tuple[Path, str]:
    """The case folder and its latest time, checked to hold a mesh and ``field``."""
    case = Path(case_dir)
    time = latest_time(case)
    if not ((case / "constant" / "polyMesh" / "boundary").is_file()
            or (case / time / "polyMesh" / "boundary").is_file()):
        raise CaseNotSolved(case, "has no mesh (no constant/polyMesh/boundary); mesh the case first")
    folder = case / time
    if not ((folder / field).is_file() or (folder / f"{field}.gz").is_file()):
        present = ", ".join(sorted(p.name.removesuffix(".gz") for p in folder.iterdir() if p.is_file())) or "none"
        raise CaseNotSolved(folder, f"has no field {field!r} (fields there: {present})")
    return case, time


def _pyvista():
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        import pyvista as pv
    except ImportError as exc:
        raise MissingComponent(f"flow pictures need pyvista ({exc}); install aerotail's dependencies") from exc
    return pv


def _read_flow(case_dir, field: str) -> _Flow:
    """Read the internal mesh and the wall patches of the latest time with ``field``."""
    case, time = _solved_case(case_dir, field)
    pv = _pyvista()
    # The reader takes any file of the case; controlDict is always there, so
    # no ``case.foam`` need be written into a finished case.
    reader = pv.OpenFOAMReader(str(case / "system" / "controlDict"))
    reader.cell_to_point_creation = True
    reader.disable_all_patch_arrays()
    reader.enable_patch_array("internalMesh")
    wall_group = "group/wall" in reader.patch_array_names
    if wall_group:
        reader.enable_patch_array("group/wall")
    matches = [t for t in reader.time_values if math.isclose(t, float(time), rel_tol=1e-9, abs_tol=1e-12)]
    if not matches:
        raise CaseNotSolved(case, f"pyvista's OpenFOAM reader does not list time {time} "
                                  f"(it lists {', '.join(f'{t:g}' for t in reader.time_values)})")
    reader.set_active_time_value(matches[0])
    reader.disable_all_cell_arrays()
    if field not in reader.cell_array_names:
        raise CaseNotSolved(case / time, f"pyvista's OpenFOAM reader finds no cell field {field!r} "
                                         f"(it finds: {', '.join(reader.cell_array_names) or 'none'})")
    reader.enable_cell_array(field)
    blocks = reader.read()
    internal = blocks["internalMesh"] if "internalMesh" in blocks.keys() else None
    if internal is None or internal.n_cells == 0:
        raise CaseNotSolved(case, "pyvista's OpenFOAM reader read no cells from the mesh")
    data = internal.point_data.get(field)
    if data is None or data.ndim != 2 or data.shape[1] != 3:
        shape = "absent" if data is None else f"of shape {data.shape}"
        raise CaseNotSolved(case / time, f"field {field!r} is {shape} on the mesh's points; a picture of "
                                         "its magnitude needs a vector (velocity) field")
    walls = []
    if wall_group and "boundary" in blocks.keys():
        boundary = blocks["boundary"]
        walls = [boundary[name] for name in boundary.keys() if boundary[name] is not None
                 and boundary[name].n_points > 0]
    return _Flow(case, time, field, internal, walls)


def _vector(value, name: str) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InvalidDesign(name, f"{name} must be 3 finite numbers (x, y, z), got {value!r}")
    return array


def plane_axes(normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit normal of a plane and its two in-plane axes (right, up).

    ``right`` is the first of x, y, z least along the normal, with its
    normal component taken off; ``up`` is ``normal x right``, so that the
    plane is seen from the side its normal points to, as a right-handed
    (right, up) pair: normal z gives x right and y up, normal y gives x
    right and -z up.

    Parameters
    ----------
    normal : (3,) float
        Any non-zero vector.

    Returns
    -------
    tuple of (3,) float
        ``normal``, ``right``, ``up``, unit vectors.
    """
    n = _vector(normal, "normal")
    length = float(np.linalg.norm(n))
    if not length > 0:
        raise InvalidDesign("normal", f"normal must not be the zero vector, got {normal!r}")
    n = n / length
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    right = axis - np.dot(axis, n) * n
    right /= np.linalg.norm(right)
    return n, right, np.cross(n, right)


def _axis_title(direction: np.ndarray) -> str:
    """How an in-plane axis reads: ``x, mm`` along a coordinate axis, else its direction."""
    for index, name in enumerate("xyz"):
        for sign, mark in ((1.0, ""), (-1.0, "-")):
            if np.allclose(direction, sign * np.eye(3)[index], atol=1e-9):
                return f"{mark}{name}, mm"
    return "along ({:.3f}, {:.3f}, {:.3f}), mm".format(*direction)


def _flattened(poly, right: np.ndarray, up: np.ndarray):
    """``poly`` (on the plane, metres) with its points in the plane's
    (right, up) coordinates, millimetres, at depth 0."""
    flat = poly.copy()
    points = np.asarray(poly.points, dtype=float)
    flat.points = np.column_stack([points @ right * 1000.0, points @ up * 1000.0, np.zeros(len(points))])
    return flat


def _in_square(flat, centre: np.ndarray, half: float):
    """The part of a flat ``flat`` (mm) inside the square of half-width ``half`` round ``centre``."""
    for axis in (0, 1):
        for sign in (1.0, -1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            at = np.zeros(3)
            at[axis] = centre[axis] + sign * half
            # pyvista's clip drops the side the normal points to.
            flat = flat.clip(normal=normal, origin=at)
    return flat


def _filled(pv, outline):
    """The closed loops of a flat ``outline`` (lines) filled with triangles;
    an open loop (a wall cut short by a symmetry plane) fills nothing."""
    from vtkmodules.vtkFiltersGeneral import vtkContourTriangulator

    triangulator = vtkContourTriangulator()
    triangulator.SetInputData(outline)
    triangulator.Update()
    return pv.wrap(triangulator.GetOutput())


@dataclass(frozen=True)
class _Plane:
    """A checked plane to draw: a point of it (m), its unit normal and in-plane axes, the half-width shown."""

    origin_m: np.ndarray
    normal: np.ndarray
    right: np.ndarray
    up: np.ndarray
    extent_m: float | None


def _plane(origin_m, normal, extent_m) -> _Plane:
    origin = _vector(origin_m, "origin_m")
    n, right, up = plane_axes(normal)
    if extent_m is not None and (isinstance(extent_m, bool) or not isinstance(extent_m, numbers.Real)
                                 or not math.isfinite(extent_m) or not extent_m > 0):
        raise InvalidDesign("extent_m", f"extent_m must be a positive number of metres, got {extent_m!r}")
    return _Plane(origin, n, right, up, None if extent_m is None else float(extent_m))


def _decimals(top: float) -> int:
    """Decimals that show three significant digits of speeds up to ``top``."""
    return max(0, 2 - math.floor(math.log10(top))) if top > 0 else 2


def _cut(flow: _Flow, origin: np.ndarray, n: np.ndarray):
    """The slice of ``flow``'s internal mesh by the plane, and how far (m,
    along ``n``) the plane was moved to cut it: 0 unless it lay on the
    mesh's boundary face."""
    cut = flow.internal.slice(normal=n, origin=origin)
    moved_m = 0.0
    if cut.n_points == 0:
        # A plane on a boundary face of the mesh (the end of a slab, as the
        # plane of rotation through a Couette case's origin) may cut no cell:
        # VTK's cutter leaves out the lowest value of the plane's distance.
        # It is moved into the mesh by a hair, and the picture says by how much.
        points = np.asarray(flow.internal.points, dtype=float)
        heights = points @ n
        hair = ON_FACE_TOL * float(np.ptp(points, axis=0).max())
        at = float(origin @ n)
        for face, inward in ((heights.min(), 1.0), (heights.max(), -1.0)):
            if abs(at - face) <= hair:
                moved_m = face + inward * hair - at
                cut = flow.internal.slice(normal=n, origin=origin + moved_m * n)
                break
    if cut.n_points == 0:
        lo, hi = np.reshape(flow.internal.bounds, (3, 2)).T
        raise InvalidDesign("origin_m", f"the plane through {origin.tolist()} m with normal {n.round(6).tolist()} "
                                        f"misses the mesh of {flow.case} (bounds {lo.tolist()} to {hi.tolist()} m)")
    return cut, moved_m


def _draw(flow: _Flow, plane: _Plane, out_png, title: str) -> Path:
    """Cut ``flow`` with ``plane`` and render the cut into ``out_png``."""
    pv = _pyvista()
    origin, n, right, up, extent_m = plane.origin_m, plane.normal, plane.right, plane.up, plane.extent_m
    cut, moved_m = _cut(flow, origin, n)
    label = f"{flow.field} magnitude, m/s"
    flat = _flattened(cut, right, up)
    flat.point_data[label] = np.linalg.norm(np.asarray(cut.point_data[flow.field], dtype=float), axis=1)
    if extent_m is None:
        x0, x1, y0, y1 = flat.bounds[:4]
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        half = max(x1 - x0, y1 - y0) / 2
        if not half > 0:
            raise InvalidDesign("origin_m", f"the plane through {origin.tolist()} m cuts the mesh of {flow.case} "
                                            "in a line or a point, not an area")
    else:
        centre = np.array([origin @ right, origin @ up]) * 1000.0
        half = extent_m * 1000.0
        flat = _in_square(flat, centre, half)
        if flat.n_points == 0:
            raise InvalidDesign("extent_m", f"the square of half-width {extent_m:g} m round {origin.tolist()} m "
                                            f"holds no cell of the slice of {flow.case}")
    speed = np.asarray(flat.point_data[label])
    top = float(speed.max()) if speed.size else 0.0
    decimals = _decimals(top)
    with _DRAWING:
        plotter = pv.Plotter(off_screen=True, window_size=list(SIZE_PX))
        with off_screen(plotter):
            plotter.set_background("white")
            plotter.add_mesh(flat, scalars=label, cmap="viridis", clim=[0.0, top if top > 0 else 1.0],
                             show_edges=False, lighting=False,
                             scalar_bar_args={"title": label + "\n", "vertical": True, "position_x": 0.86,
                                              "position_y": 0.15, "height": 0.7, "width": 0.06,
                                              "color": "black", "title_font_size": 18, "label_font_size": 15,
                                              "fmt": f"%.{decimals}f", "n_labels": 6})
            for wall in flow.walls:
                outline = wall.slice(normal=n, origin=origin + moved_m * n)
                if outline.n_points == 0:
                    continue
                flat_outline = _flattened(outline, right, up)
                section = _in_square(_filled(pv, flat_outline), centre, half)
                if section.n_cells:
                    # Under the slice: it shows only where the slice has no
                    # cell inside a closed wall, which is the body's section
                    # (a loop round fluid, as an outer wall, is covered by it).
                    section.points[:, 2] = -0.01 * half
                    plotter.add_mesh(section, color=_SECTION_COLOUR, lighting=False)
                flat_outline = _in_square(flat_outline, centre, half)
                if flat_outline.n_cells:
                    flat_outline.points[:, 2] = 0.01 * half
                    plotter.add_mesh(flat_outline, color="black", line_width=2.0, lighting=False)
            plotter.show_bounds(bounds=[centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half,
                                        0.0, 0.0],
                                xtitle=_axis_title(right), ytitle=_axis_title(up), ztitle="",
                                show_zaxis=False, show_zlabels=False, location="front", color="black",
                                font_size=12, fmt="%.0f", use_2d=True)
            if title:
                plotter.add_text(title, position="upper_left", font_size=12, color="black")
            plotter.add_text(f"{flow.case.resolve().name}, time {flow.time}: plane through "
                             "({:.1f}, {:.1f}, {:.1f}) mm, normal ({:.3f}, {:.3f}, {:.3f}); ".format(
                                 *(origin * 1000.0), *n) + f"max {top:.{decimals}f} m/s"
                             + (f"\n(moved {moved_m:.2g} m into the mesh off its boundary face)" if moved_m else ""),
                             position=(10, SIZE_PX[1] - 62), font_size=9, color="black")
            plotter.enable_parallel_projection()
            scale = _MARGIN * half
            width, height = SIZE_PX
            mm_per_px = 2.0 * scale / height
            focus = np.array([centre[0] + (0.5 - _SQUARE_CENTRE_X) * width * mm_per_px, centre[1], 0.0])
            plotter.camera.focal_point = tuple(focus)
            plotter.camera.position = tuple(focus + np.array([0.0, 0.0, 10.0 * half]))
            plotter.camera.up = (0.0, 1.0, 0.0)
            plotter.camera.parallel_scale = scale
            plotter.camera.clipping_range = (0.1 * half, 30.0 * half)
            return save_png(plotter, out_png)


def slice_picture(case_dir, origin_m, normal, out_png, *, title: str = "", field: str = "U",
                  extent_m: float | None = None) -> Path:
    """Draw the magnitude of ``field`` on a plane through a solved case, as a PNG.

    Parameters
    ----------
    case_dir : path-like
        An OpenFOAM case with a mesh and a top-level time folder after 0
        (a parallel run reconstructed); its latest time is drawn.
    origin_m : (3,) float, metres
        A point of the plane.  A plane on a boundary face of the mesh (which
        VTK's cutter may find no cell on) is moved into the mesh by
        :data:`ON_FACE_TOL` of the mesh's size, and the picture says so.
    normal : (3,) float
        The plane's normal, any length; the plane is seen from the side it
        points to (:func:`plane_axes` gives the picture's axes).
    out_png : path-like
        The picture; its folder is made if need be.
    title : str
        Drawn at the top left when given.
    field : str
        A velocity field (vector, m/s) of the case.
    extent_m : float, metres, optional
        Half-width of the square shown, centred on ``origin_m``; the whole
        slice when None.

    Returns
    -------
    Path
        ``out_png``.

    Raises
    ------
    CaseNotSolved
        For a case without a mesh, without a time folder beyond 0, or
        without ``field`` (a vector) in its latest one.
    InvalidDesign
        For an origin or normal that is not 3 finite numbers, a zero
        normal, a non-positive extent, or a plane that misses the mesh.
    MissingComponent
        Without pyvista or an OpenGL runtime.
    """
    plane = _plane(origin_m, normal, extent_m)
    return _draw(_read_flow(case_dir, field), plane, out_png, title)


@dataclass(frozen=True)
class _Rotor:
    origin_m: np.ndarray
    axis: np.ndarray
    tip_radius_m: float
    di_centres_m: list


def _rotor_record(case: Path) -> _Rotor:
    """The ``rotor`` object of ``case.json``, checked key by key."""
    path = case / CASE_FILE
    fields = Fields(path, "case")
    record = fields.mapping(read_json(path, "case"), "")
    rotor = fields.mapping(fields.entry(record, "rotor"), "rotor")

    def point(value, key):
        if not (isinstance(value, list) and len(value) == 3):
            fields.fail(f"'{key}' must be a list of 3 numbers (x, y, z), got {value!r}")
        return np.array([fields.number(v, f"{key}[{i}]") for i, v in enumerate(value)])

    origin = point(fields.entry(rotor, "origin_m", "rotor"), "rotor.origin_m")
    axis = point(fields.entry(rotor, "axis", "rotor"), "rotor.axis")
    if abs(np.linalg.norm(axis) - 1.0) > AXIS_UNIT_TOL:
        fields.fail(f"'rotor.axis' must be a unit vector, got {axis.tolist()} of length {np.linalg.norm(axis):.9g}")
    tip = fields.number(fields.entry(rotor, "tip_radius_m", "rotor"), "rotor.tip_radius_m", positive=True)
    raw = rotor.get("di_centres_m")
    if raw is None:
        raw = []
    if not isinstance(raw, list):
        fields.fail(f"'rotor.di_centres_m' must be a list of points, got {raw!r}")
    centres = [point(value, f"rotor.di_centres_m[{i}]") for i, value in enumerate(raw)]
    return _Rotor(origin, axis, tip, centres)


def rotor_pictures(case_dir, out_dir=None) -> list[Path]:
    """The slices of a solved rotor case: its plane of rotation and across its first DI.

    ``plots/velocity_rotation_plane.png`` (the plane through the rotor's
    origin normal to its axis, 1.6 tip radii either side) always, and, when
    ``case.json`` names a DI centre, ``plots/velocity_across_di.png``: the
    plane through the first centre whose normal is the radial direction from
    the axis to it, so that it cuts across the DI perpendicular to the tail
    that carries it (0.6 tip radii either side).  ``U`` of a rotating-frame
    (MRF) case is the absolute velocity: still air far off reads 0.

    Parameters
    ----------
    case_dir : path-like
        A solved case whose ``case.json`` holds a ``rotor`` object:
        ``origin_m`` (3 numbers, m), ``axis`` (a unit vector),
        ``tip_radius_m`` (m) and optionally ``di_centres_m`` (points, m).
    out_dir : path-like, optional
        Where the pictures go; the case's ``plots/`` folder by default.

    Returns
    -------
    list of Path
        The pictures written, the plane of rotation first.

    Raises
    ------
    CaseNotSolved
        As :func:`slice_picture` does, before anything is written.
    RecordFileError
        For a missing or broken ``case.json`` or ``rotor`` object (naming
        the key), or a DI centre on the axis.
    """
    case = Path(case_dir)
    rotor = _rotor_record(case)
    planes = [(_plane(rotor.origin_m, rotor.axis, ROTATION_EXTENT_TIPS * rotor.tip_radius_m), ROTATION_PLANE_PNG,
               "velocity magnitude in the plane of rotation")]
    if rotor.di_centres_m:
        centre = rotor.di_centres_m[0]
        offset = centre - rotor.origin_m
        radial = offset - np.dot(offset, rotor.axis) * rotor.axis
        distance = float(np.linalg.norm(radial))
        if distance < _ON_AXIS_TIPS * rotor.tip_radius_m:
            Fields(case / CASE_FILE, "case").fail(
                f"'rotor.di_centres_m[0]' {centre.tolist()} lies on the axis through {rotor.origin_m.tolist()} "
                f"along {rotor.axis.tolist()}: it has no radial direction to cut across")
        planes.append((_plane(centre, radial / distance, DI_EXTENT_TIPS * rotor.tip_radius_m), ACROSS_DI_PNG,
                       f"velocity magnitude across DI 1, {distance * 1000.0:.1f} mm from the axis"))
    flow = _read_flow(case, "U")
    folder = Path(out_dir) if out_dir is not None else case / PLOTS_DIR
    return [_draw(flow, plane, folder / name, title) for plane, name, title in planes]
