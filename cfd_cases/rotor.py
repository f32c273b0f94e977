"""Write an OpenFOAM case of a rotor spinning in still air (a multiple reference frame).

The rotor turns at ``omega`` about an axis through the origin (``x``, ``y``
or ``z``; right-handed, so a positive omega about ``y`` turns +x towards
-z).  Round it is a closed cylinder of air, the cell zone ``rotor`` (the cells
whose centres lie in the cylinder, made by topoSet), that turns with it: simpleFoam solves the absolute velocity with the frame's
Coriolis and centripetal terms in that zone (``constant/MRFProperties``),
and the rotor's walls, all inside the zone, move with it.  Outside the zone
the air is at rest in a box (patch ``outer``) that lets it in and out at
zero total pressure (``totalPressure`` with ``pressureInletOutletVelocity``).
The flow round an isolated rotor is steady in the turning frame, so a
steady solver is the right one (spec, cfd.md: a rotor in still air).

A stationary body beside the rotor (the pendulum arm and the motor housing
of the rig, say) lies outside the zone; its walls do not move.

The rotor's STL may hold several parts (``solid <name>`` blocks): each
becomes a patch ``rotor_<name>`` and gets a ``forces`` function object of
its own, so the torque splits by part.  ``forces`` sums them all, with
``CofR`` on the axis; the torque about the axis is its moment projected on
the axis (:mod:`cfd_cases.rotor_results`).

The stopping rule is the tunnel's (:mod:`cfd_cases.stopping`), applied by
the runner to the torque instead of C_d.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import trimesh
from foamlib import FoamFile

from cfd_cases.case_files import (case_record, claim_case_folder, solve_steps, vector, write_block_mesh,
                                  write_control, write_decomposition, write_dictionary, write_feature_extract,
                                  write_fields, write_numerics, write_physics, write_scripts, write_snappy)
from cfd_cases.intersections import crossing_faces
from cfd_cases.records import CASE_FILE, ROTOR_KIND, ROTOR_SCHEMA
from cfd_cases.spec import NU_AIR_M2_PER_S, OMEGA_MODELS, PRESETS, RHO_AIR_KG_PER_M3, MeshPreset, is_case_name
from cfd_cases.writer import (CASE_FOLDER, CROSSING_DEPTH, FORCES, MAX_BASE_CELLS, RESIDUALS, STOP_REQUEST,
                              WRITTEN, YPLUS, stop_request_function)
from geomtools.errors import InvalidDesign, MeshDefect
from geomtools.meshcheck import as_stored, check_mesh
from geomtools.outdir import remove_stale
from geomtools.records import write_record
from geomtools.validate import require_count, require_positive

__all__ = ["AXIS_VECTORS", "ROTOR_KIND", "ROTOR_SCHEMA", "ZONE", "RotorSpec", "rotor_steps",
           "split_by_radius", "tip_radius_m", "write_rotor_case",
           "write_tail_case"]

#: The rotating cell zone and the prefix of the rotor's patches.
ZONE = "rotor"
#: Unit vectors of the axes a rotor may turn about.
AXIS_VECTORS = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
#: |omega| a case may have, rad/s: below, the flow is creeping for any rotor
#: this toolkit builds; above, its tip speed leaves incompressible flow for
#: rotors past a few centimetres.
OMEGA_RANGE_RAD_PER_S = (0.01, 5000.0)
#: The rotor must be centred on its axis: the centre of its bounding box in
#: the plane of rotation within this fraction of its tip radius of the axis.
CENTRE_TOL = 0.05
#: Fewest cells of the wake level (the refinement within half a D of the
#: rotor) between the rotor's ends and the ends of its zone along the axis:
#: topoSet puts a cell in the zone by its centre, so a thinner gap leaves the
#: cells on the rotor's end faces half in, half out of the turning frame.
ZONE_GAP_CELLS = 2
#: Prefix of a stationary body's patches.
STATIONARY = "fixed"

#: Meshing steps of a rotor case.  snappyHexMesh refines the zone's cylinder
#: but does not snap to it; topoSet then makes the cell zone of the cells
#: whose centres lie inside it.  (Snapping a faceZone to the cylinder left
#: faces beyond snappy's non-orthogonality limit on rig designs a.2, b.2
#: and c.1 at 65 degrees, and on a.2 at 70.)
ROTOR_MESH_STEPS = [
    ("blockMesh", ["blockMesh"]),
    ("surfaceFeatureExtract", ["surfaceFeatureExtract"]),
    ("snappyHexMesh", ["snappyHexMesh", "-overwrite"]),
    ("topoSet", ["topoSet"]),
    ("checkMesh", ["checkMesh"]),
]


def rotor_steps(n_procs: int, solver: str = "simpleFoam") -> list[tuple[str, list[str]]]:
    """The steps of a rotor case, in order (``solver`` serial or on ``n_procs`` ranks)."""
    return ROTOR_MESH_STEPS + solve_steps(n_procs, solver)


@dataclass(frozen=True)
class RotorSpec:
    """One rotor case.

    Parameters
    ----------
    name : str
        Case name (letters, digits, ``._-``).
    omega_rad_per_s : float
        Spin about ``axis`` (right-handed), non-zero; its sign sets the sense.
    axis : str
        ``x``, ``y`` or ``z``: the axis, through the origin.
    ref_length_m : float
        Reference length D that the preset's cell sizes are relative to (a
        DI's diameter for a tail).
    mesh : MeshPreset
        Cell sizes and stopping settings.  The zone is refined to the
        preset's ``wake_level``, the body to its ``surface_level``; the
        tunnel's clearances and wake box do not apply.
    preset_name : str
    zone_radius_factor : float
        Radius of the rotating zone in tip radii (above 1).
    zone_gap_factor : float
        The zone reaches this many D beyond the rotor at each end along the
        axis: at least :data:`ZONE_GAP_CELLS` cells of the preset's wake level.
    box_factor : float
        Half the size of the box of still air, in tip radii (a cube centred
        on the origin); it must hold the zone with room to spare.
    n_procs : int
    design : dict or None
        The design record the rotor came from (recorded).
    di_centres_m : tuple of (3,) tuples
        Centres of the DIs on the rotor, for pictures and the record.
    """

    name: str
    omega_rad_per_s: float
    ref_length_m: float
    axis: str = "y"
    mesh: MeshPreset = field(default_factory=lambda: PRESETS["ci"])
    preset_name: str = "ci"
    zone_radius_factor: float = 1.3
    zone_gap_factor: float = 0.5
    box_factor: float = 3.0
    n_procs: int = 1
    design: dict | None = None
    di_centres_m: tuple = ()

    def __post_init__(self):
        if not is_case_name(self.name):
            raise InvalidDesign("name", f"case name {self.name!r} may hold only letters, digits and ._-")
        if self.axis not in AXIS_VECTORS:
            raise InvalidDesign("axis", f"the axis must be one of {', '.join(AXIS_VECTORS)}, got {self.axis!r}")
        omega = self.omega_rad_per_s
        low, high = OMEGA_RANGE_RAD_PER_S
        if isinstance(omega, bool) or not isinstance(omega, (int, float)) or not math.isfinite(omega) \
                or not low <= abs(omega) <= high:
            raise InvalidDesign("omega", f"|omega| must be from {low:g} to {high:g} rad/s, got {omega!r}")
        require_positive("ref_length_m", self.ref_length_m, "reference length", "m")
        require_positive("zone_radius_factor", self.zone_radius_factor, "zone radius factor")
        if not 1.05 <= self.zone_radius_factor <= 3.0:
            raise InvalidDesign("zone_radius_factor", "the rotating zone's radius must be 1.05 to 3 tip radii "
                                f"(it must hold the rotor with a gap), got {self.zone_radius_factor:g}")
        require_positive("zone_gap_factor", self.zone_gap_factor, "zone gap", "D")
        wake_cell = self.mesh.cell_sizes(self.ref_length_m)["wake_cell_m"] if isinstance(self.mesh, MeshPreset) \
            else None
        if wake_cell is not None and self.zone_gap_factor * self.ref_length_m < ZONE_GAP_CELLS * wake_cell:
            raise InvalidDesign(
                "zone_gap_factor",
                f"the zone must reach at least {ZONE_GAP_CELLS} of the cells round the rotor "
                f"({ZONE_GAP_CELLS} x {wake_cell * 1e3:.4g} mm = {ZONE_GAP_CELLS * wake_cell / self.ref_length_m:.4g} "
                f"D at wake_level {self.mesh.wake_level}) past its ends, so that every cell on the rotor's end "
                f"faces turns with it; got {self.zone_gap_factor:g} D")
        require_positive("box_factor", self.box_factor, "box size factor")
        if not self.box_factor >= self.zone_radius_factor + 0.5:
            raise InvalidDesign("box_factor", f"the box's half size ({self.box_factor:g} tip radii) must exceed "
                                f"the zone's radius ({self.zone_radius_factor:g} tip radii) by half a tip radius")
        require_count("n_procs", self.n_procs, "core count", 1, 256)

    def time_step_s(self, tip_radius: float) -> float | None:
        """The transient solver's fixed time step (None for the steady one): the
        preset's ``courant`` on the smallest cell at twice the tip speed."""
        if not self.mesh.transient:
            return None
        sizes = self.mesh.cell_sizes(self.ref_length_m)
        smallest = min(sizes["surface_cell_m"], sizes["wake_cell_m"])
        return self.mesh.courant * smallest / (2.0 * abs(self.omega_rad_per_s) * tip_radius)

    @property
    def axis_vector(self) -> np.ndarray:
        return np.array(AXIS_VECTORS[self.axis])

    def ambient_k_m2_per_s2(self, tip_radius: float) -> float:
        """k of the still air: 1.5 (I omega R_tip)^2 with the preset's intensity."""
        return 1.5 * (self.mesh.turbulence_intensity * abs(self.omega_rad_per_s) * tip_radius) ** 2

    def ambient_epsilon_m2_per_s3(self, tip_radius: float) -> float:
        """epsilon = C_mu k^2 / nu_t with nu_t the preset's ratio times nu."""
        return 0.09 * self.ambient_k_m2_per_s2(tip_radius) ** 2 / (self.mesh.viscosity_ratio * NU_AIR_M2_PER_S)

    def to_record(self) -> dict:
        return {"name": self.name, "omega_rad_per_s": float(self.omega_rad_per_s), "axis": self.axis,
                "ref_length_m": self.ref_length_m, "preset": self.preset_name, "mesh": asdict(self.mesh),
                "zone_radius_factor": self.zone_radius_factor, "zone_gap_factor": self.zone_gap_factor,
                "box_factor": self.box_factor, "n_procs": self.n_procs, "rho_kg_per_m3": RHO_AIR_KG_PER_M3,
                "nu_m2_per_s": NU_AIR_M2_PER_S, "cell_sizes": self.mesh.cell_sizes(self.ref_length_m)}


def tip_radius_m(mesh: trimesh.Trimesh, axis: str) -> float:
    """The largest distance of a vertex from the axis through the origin."""
    v = np.asarray(mesh.vertices, float)
    a = np.array(AXIS_VECTORS[axis])
    radial = v - np.outer(v @ a, a)
    return float(np.max(np.linalg.norm(radial, axis=1)))


def _check_body(mesh: trimesh.Trimesh, what: str) -> None:
    check_mesh(mesh, what, single_body=True, file_scale=1.0)
    stored = as_stored(mesh, 1.0)
    size = float(np.linalg.norm(np.ptp(stored.vertices, axis=0)))
    crossings = crossing_faces(stored.vertices, stored.faces, depth=CROSSING_DEPTH * size)
    if len(crossings):
        raise MeshDefect(f"{what}: refusing a mesh that intersects itself "
                         f"({len(crossings)} pair(s) of faces pass through each other)")


def split_by_radius(mesh: trimesh.Trimesh, axis: str, radius_m: float, inner: str, outer: str) -> dict:
    """Faces of ``mesh`` by part: those whose centroid lies nearer the axis than
    ``radius_m`` are ``inner``, the rest ``outer`` (a tail's rod and hub, and its DIs)."""
    a = np.array(AXIS_VECTORS[axis])
    c = np.asarray(mesh.triangles_center, float)
    r = np.linalg.norm(c - np.outer(c @ a, a), axis=1)
    near = r < radius_m
    return {inner: np.flatnonzero(near), outer: np.flatnonzero(~near)}


def _check_parts(mesh: trimesh.Trimesh, parts: dict) -> dict:
    """``parts`` (name: face indices) checked to name every face once; all faces ``rotor`` when None."""
    n = len(mesh.faces)
    if parts is None:
        return {"rotor": np.arange(n)}
    seen = np.zeros(n, int)
    out = {}
    for name, faces in parts.items():
        if not (isinstance(name, str) and name and all(c.isalnum() or c == "_" for c in name)):
            raise InvalidDesign("part", f"a part name may hold only letters, digits and _, got {name!r}")
        faces = np.asarray(faces, int)
        if len(faces) == 0:
            raise InvalidDesign("part", f"part {name!r} has no faces")
        seen[faces] += 1
        out[name] = faces
    if not np.all(seen == 1):
        raise InvalidDesign("part", f"the parts must name every face of the rotor once: {int(np.sum(seen == 0))} "
                                    f"face(s) in none, {int(np.sum(seen > 1))} in more than one")
    return out


def rotor_patches(parts: list[str]) -> dict[str, str]:
    """The patch snappyHexMesh makes of each part: ``rotor_<part>`` for a body
    of several ``solid`` regions, ``rotor`` (the surface's own name) for one."""
    if len(parts) == 1:
        return {parts[0]: ZONE}
    return {name: f"{ZONE}_{name}" for name in parts}


def _check_centred(mesh: trimesh.Trimesh, spec: RotorSpec, tip: float) -> None:
    a = spec.axis_vector
    centre = 0.5 * (mesh.vertices.min(axis=0) + mesh.vertices.max(axis=0))
    off = centre - (centre @ a) * a
    if np.linalg.norm(off) > CENTRE_TOL * tip:
        raise InvalidDesign("axis", f"the rotor is not centred on its axis ({spec.axis} through the origin): "
                            f"its bounding box's centre is {np.linalg.norm(off) * 1e3:.3g} mm off it, more than "
                            f"{CENTRE_TOL:g} of its tip radius {tip * 1e3:.4g} mm; move the STL (units right?)")


def _write_solids(path: Path, mesh: trimesh.Trimesh, parts: dict) -> None:
    """One ASCII STL holding each part's faces as its own ``solid`` (snappyHexMesh's regions)."""
    v = np.asarray(mesh.vertices, float)
    normals = np.asarray(mesh.face_normals, float)
    lines = []
    for name, faces in parts.items():
        lines.append(f"solid {name}")
        for index in faces:
            n = normals[index]
            lines.append(f"  facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}")
            lines.append("    outer loop")
            for i in mesh.faces[index]:
                lines.append(f"      vertex {v[i, 0]:.10e} {v[i, 1]:.10e} {v[i, 2]:.10e}")
            lines.append("    endloop")
            lines.append("  endfacet")
        lines.append(f"endsolid {name}")
    path.write_text("\n".join(lines) + "\n")


def write_rotor_case(spec: RotorSpec, body_m: trimesh.Trimesh, out_dir, overwrite: bool = False,
                     parts: dict | None = None, stationary: dict | None = None) -> Path:
    """Write the case of ``body_m`` (metres, one closed rotor) spinning per ``spec`` into ``out_dir``.

    ``parts`` names the rotor's faces by part (name: face indices, every
    face once; all ``rotor`` by default).  ``stationary`` bodies (name:
    closed mesh, metres) stay outside the zone and do not move.  The folder
    follows the output-folder rule of :func:`cfd_cases.writer.write_case`.

    Raises
    ------
    MeshDefect
        For a body that is open, inconsistently oriented, more than one solid
        or passing through itself.
    InvalidDesign
        For a rotor off its axis, parts that do not name each face once, a
        stationary body inside the zone, a box of more than
        :data:`~cfd_cases.writer.MAX_BASE_CELLS` cells, or a folder the rule
        refuses (field ``out``).
    """
    _check_body(body_m, "rotor STL")
    parts = _check_parts(body_m, parts)
    stationary = dict(stationary or {})
    for name, mesh in stationary.items():
        if not (isinstance(name, str) and name and all(c.isalnum() or c == "_" for c in name)):
            raise InvalidDesign("stationary", f"a part name may hold only letters, digits and _, got {name!r}")
        _check_body(mesh, f"stationary part {name!r}")
    a = spec.axis_vector
    tip = tip_radius_m(body_m, spec.axis)
    _check_centred(body_m, spec, tip)
    axial = np.asarray(body_m.vertices) @ a
    D = spec.ref_length_m
    zone_r = spec.zone_radius_factor * tip
    zone_lo = float(axial.min() - spec.zone_gap_factor * D)
    zone_hi = float(axial.max() + spec.zone_gap_factor * D)
    half = spec.box_factor * tip
    if not half > max(abs(zone_lo), abs(zone_hi)) + 0.25 * tip:
        raise InvalidDesign("box_factor", f"the box ({half * 1e3:.4g} mm each way) does not hold the zone, which "
                            f"reaches {max(abs(zone_lo), abs(zone_hi)) * 1e3:.4g} mm along the axis")
    for name, mesh in stationary.items():
        v = np.asarray(mesh.vertices, float)
        r = np.linalg.norm(v - np.outer(v @ a, a), axis=1)
        inside = (r < zone_r) & (v @ a > zone_lo) & (v @ a < zone_hi)
        if inside.any():
            raise InvalidDesign("stationary", f"stationary part {name!r} reaches into the rotating zone "
                                f"(radius {zone_r * 1e3:.4g} mm, {zone_lo * 1e3:.4g} to {zone_hi * 1e3:.4g} mm "
                                "along the axis); move it out or shrink the zone")
        if np.abs(v).max() > 0.9 * half:
            raise InvalidDesign("stationary", f"stationary part {name!r} reaches the box's edge "
                                f"({half * 1e3:.4g} mm); enlarge the box (box_factor)")
    base = spec.mesh.cell_sizes(D)["base_cell_m"]
    n = int(max(1, math.ceil(2 * half / base)))
    if n ** 3 > MAX_BASE_CELLS:
        raise InvalidDesign("base_cells_per_length", f"the box would have {n ** 3:,} base cells, more than "
                            f"{MAX_BASE_CELLS:,}")
    case = claim_case_folder(out_dir, CASE_FOLDER, overwrite, ("0", "constant/triSurface", "system"))
    _write_solids(case / "constant" / "triSurface" / "body.stl", body_m, parts)
    if stationary:
        fixed = trimesh.util.concatenate(list(stationary.values()))
        offsets = np.cumsum([0] + [len(m.faces) for m in stationary.values()])
        _write_solids(case / "constant" / "triSurface" / "fixed.stl", fixed,
                      {name: np.arange(offsets[i], offsets[i + 1]) for i, name in enumerate(stationary)})
    # A point in the still air near a corner of the box, off every cell face.
    inside = np.full(3, -0.8 * half) + np.array([0.1234, 0.0567, 0.0891]) * base
    geometry = {"half_size_m": half, "cells_per_side": n, "zone_radius_m": zone_r,
                "zone_axial_m": [zone_lo, zone_hi], "tip_radius_m": tip, "location_in_mesh_m": inside.tolist()}
    patch_of = rotor_patches(list(parts))
    patches = [patch_of[name] for name in parts]
    fixed_patches = [f"{STATIONARY}_{name}" for name in stationary]
    steps = rotor_steps(spec.n_procs, spec.mesh.solver)
    lo, hi = -half, half
    write_block_mesh(case, [[lo, lo, lo], [hi, lo, lo], [hi, hi, lo], [lo, hi, lo],
                            [lo, lo, hi], [hi, lo, hi], [hi, hi, hi], [lo, hi, hi]],
                     ["hex", [0, 1, 2, 3, 4, 5, 6, 7], [n, n, n], "simpleGrading", [1, 1, 1]],
                     [("outer", {"type": "patch", "faces": [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4],
                                                             [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]})])
    write_feature_extract(case, ["body.stl", *(["fixed.stl"] if stationary else [])])
    _write_snappy(case, spec, geometry, list(parts), list(stationary))
    write_zone_set(case, zone_lo * a, zone_hi * a, zone_r)
    write_physics(case, NU_AIR_M2_PER_S, spec.mesh.turbulence_model)
    write_numerics(case, spec.mesh)
    if not spec.mesh.transient:
        write_rotor_relaxation(case, "(k|omega)" if spec.mesh.turbulence_model in OMEGA_MODELS else "(k|epsilon)")
    write_mrf_properties(case, spec.omega_rad_per_s, spec.axis_vector)
    _write_control(case, spec, patches, list(parts), tip)
    write_decomposition(case, spec.n_procs)
    _write_fields(case, spec, tip, patches, fixed_patches)
    write_scripts(case, steps, "meshing with the rotating zone, mesh check, solver")
    record = case_record(ROTOR_KIND, {
        "inputs": spec.to_record(),
        "design": spec.design,
        "rotor": {"origin_m": [0.0, 0.0, 0.0], "axis": a.tolist(), "axis_name": spec.axis,
                  "omega_rad_per_s": float(spec.omega_rad_per_s), "tip_radius_m": tip,
                  "zone": {"radius_m": zone_r, "axial_m": [zone_lo, zone_hi], "cell_zone": ZONE},
                  "box": {"half_size_m": half, "cells_per_side": n},
                  "parts": {name: {"patch": patch_of[name], "forces": f"{FORCES}_{name}",
                                   "faces": int(len(faces))} for name, faces in parts.items()},
                  "stationary": {name: {"patch": f"{STATIONARY}_{name}", "faces": int(len(mesh.faces))}
                                 for name, mesh in stationary.items()},
                  "di_centres_m": [list(map(float, c)) for c in spec.di_centres_m],
                  "volume_m3": float(body_m.volume)},
        "body": {"file": "constant/triSurface/body.stl", "unit": "m", "faces": int(len(body_m.faces))},
        "tunnel": geometry,
        "patches": {"outer": "still air, totalPressure 0 and pressureInletOutletVelocity",
                    **{name: "rotating wall (turns with the zone)" for name in patches},
                    **{name: "stationary wall" for name in fixed_patches}},
        "function_objects": {"forces": FORCES, "parts": {name: f"{FORCES}_{name}" for name in parts},
                             "residuals": RESIDUALS, "y_plus": YPLUS},
        "steps": [[name, cmd] for name, cmd in steps],
    })
    remove_stale(case, CASE_FOLDER, WRITTEN)
    write_record(case / CASE_FILE, ROTOR_SCHEMA, record)
    return case


def write_tail_case(design, spec_options: dict, out_dir, overwrite: bool = False) -> Path:
    """Write the spinning-tail case of ``design`` (a read
    :class:`drag_inducers.design_record.DesignRecord`); returns the folder.

    ``spec_options`` are :class:`~cfd_cases.rotor.RotorSpec`'s fields but
    ``ref_length_m``, ``axis``, ``design`` and ``di_centres_m``, which come
    from the design.

    Raises
    ------
    RecordFileError
        When the design has no spinning tail.
    InvalidDesign, MeshDefect
        As :func:`cfd_cases.rotor.write_rotor_case`.
    """
    tail = design.read_rotor()
    parts = split_by_radius(tail.mesh_m, tail.axis, tail.split_radius_m, "rod_hub", "di")
    spec = RotorSpec(ref_length_m=design.reference_length_m, axis=tail.axis, design=design.record,
                     di_centres_m=tail.di_centres_m, **spec_options)
    return write_rotor_case(spec, tail.mesh_m, out_dir, overwrite=overwrite, parts=parts)


def _write_snappy(case: Path, spec: RotorSpec, g: dict, parts, stationary) -> None:
    m = spec.mesh
    a = spec.axis_vector
    lo, hi = g["zone_axial_m"]
    geometry = {ZONE: {"type": "triSurfaceMesh", "file": '"body.stl"'},
                "zone": {"type": "searchableCylinder", "point1": vector(lo * a), "point2": vector(hi * a),
                         "radius": g["zone_radius_m"]}}
    surfaces = {ZONE: {"level": [m.surface_level, m.surface_level], "patchInfo": {"type": "wall"},
                       "regions": {name: {"level": [m.surface_level, m.surface_level],
                                          "patchInfo": {"type": "wall"}} for name in parts}}}
    features = [{"file": '"body.eMesh"', "level": m.surface_level}]
    if stationary:
        geometry["fixed"] = {"type": "triSurfaceMesh", "file": '"fixed.stl"'}
        surfaces["fixed"] = {"level": [m.surface_level - 1, m.surface_level - 1], "patchInfo": {"type": "wall"},
                             "regions": {name: {"level": [m.surface_level - 1, m.surface_level - 1],
                                                "patchInfo": {"type": "wall"}} for name in stationary}}
        features.append({"file": '"fixed.eMesh"', "level": m.surface_level - 1})
    # The DI's wake is the air it has just passed through: the cells within
    # half a D of the rotor get the preset's wake level.
    regions = {"zone": {"mode": "inside", "levels": [[1e15, max(0, m.wake_level - 1)]]},
               ZONE: {"mode": "distance", "levels": [[0.5 * spec.ref_length_m, m.wake_level]]}}
    write_snappy(case, m, geometry, features, surfaces, regions, g["location_in_mesh_m"], layers={})


#: Under-relaxation of a rotor case: plain SIMPLE with pressure relaxed.  The
#: tunnel's SIMPLEC (consistent, U at 0.9, p unrelaxed) diverged on the ci
#: tail of rig design a.2 at iteration 44, its continuity errors growing
#: from 0.03 to 1e70; with these it ran 425 iterations to a torque steady to
#: 0.1 % (-14.98 mN m).
ROTOR_RELAXATION = {"p": 0.3, "U": 0.7, "turbulence": 0.7}


def write_rotor_relaxation(case: Path, turbulence_fields: str | None) -> None:
    """Set ``fvSolution`` to plain SIMPLE with :data:`ROTOR_RELAXATION`."""
    with FoamFile(case / "system" / "fvSolution") as d:
        simple = dict(d["SIMPLE"])
        simple["consistent"] = False
        d["SIMPLE"] = simple
        equations = {"U": ROTOR_RELAXATION["U"]}
        if turbulence_fields:
            equations[f'"{turbulence_fields}"'] = ROTOR_RELAXATION["turbulence"]
        d["relaxationFactors"] = {"fields": {"p": ROTOR_RELAXATION["p"]}, "equations": equations}


def write_zone_set(case: Path, point1, point2, radius_m: float) -> None:
    """``system/topoSetDict``: the cell zone :data:`ZONE` of the cells whose
    centres lie in the cylinder from ``point1`` to ``point2`` of ``radius_m``."""
    write_dictionary(case / "system" / "topoSetDict", {"actions": [
        {"name": f"{ZONE}Cells", "type": "cellSet", "action": "new", "source": "cylinderToCell",
         "p1": vector(point1), "p2": vector(point2), "radius": float(radius_m)},
        {"name": ZONE, "type": "cellZoneSet", "action": "new", "source": "setToCellZone", "set": f"{ZONE}Cells"},
    ]})


def write_mrf_properties(case: Path, omega: float, axis, origin=(0.0, 0.0, 0.0),
                         non_rotating: list[str] = ()) -> None:
    """``constant/MRFProperties``: the zone :data:`ZONE` turning at ``omega`` about ``axis`` through ``origin``."""
    write_dictionary(case / "constant" / "MRFProperties", {
        "MRF1": {"cellZone": ZONE, "active": True, "nonRotatingPatches": list(non_rotating),
                 "origin": vector(origin), "axis": vector(axis), "omega": float(omega)}})


def write_rotor_control(case: Path, application: str, max_iterations: int, patches: list[str],
                        parts: dict[str, list[str]], fields: list[str], y_plus: bool = True,
                        time_step_s: float = 1.0) -> None:
    """controlDict of a rotor case: the iteration cap, the stop request, a
    ``forces`` object over all rotor ``patches`` and one per part, with
    ``CofR`` at the origin (on the axis), the residuals and y+."""
    common = {"rho": "rhoInf", "rhoInf": RHO_AIR_KG_PER_M3, "CofR": [0.0, 0.0, 0.0],
              "writeControl": "timeStep", "writeInterval": 1, "log": False}
    functions = {STOP_REQUEST: stop_request_function(),
                 FORCES: {"type": "forces", "libs": ['"libforces.so"'], "patches": patches, **common}}
    for name, own in parts.items():
        functions[f"{FORCES}_{name}"] = {"type": "forces", "libs": ['"libforces.so"'], "patches": own, **common}
    functions[RESIDUALS] = {"type": "solverInfo", "libs": ['"libutilityFunctionObjects.so"'],
                            "writeControl": "timeStep", "writeInterval": 1, "fields": fields}
    if y_plus:
        functions[YPLUS] = {"type": "yPlus", "libs": ['"libfieldFunctionObjects.so"'],
                            "writeControl": "writeTime", "log": False}
    write_control(case, application, max_iterations, time_step_s, functions)


def _write_control(case: Path, spec: RotorSpec, patches: list[str], parts_of: list[str], tip: float) -> None:
    turbulence = "omega" if spec.mesh.turbulence_model in OMEGA_MODELS else "epsilon"
    parts = dict(zip(parts_of, ([name] for name in patches)))
    step = spec.time_step_s(tip)
    write_rotor_control(case, spec.mesh.solver, spec.mesh.max_iterations, patches, parts,
                        ["p", "U", "k", turbulence], time_step_s=step or 1.0)


def _write_fields(case: Path, spec: RotorSpec, tip: float, patches: list[str], fixed: list[str]) -> None:
    """Still air: zero velocity and pressure inside; the outer boundary lets air in
    and out at zero total pressure; the rotor's walls get zero velocity, which
    the zone's frame replaces by its own (omega x r) at every iteration."""
    k = spec.ambient_k_m2_per_s2(tip)
    omega_model = spec.mesh.turbulence_model in OMEGA_MODELS
    walls = patches + fixed

    def on_walls(entry):
        return {name: entry for name in walls}

    def turbulence(value, wall):
        return {"outer": {"type": "inletOutlet", "inletValue": value, "value": value},
                **on_walls({"type": wall, "value": value})}

    fields = {
        "U": ("volVectorField", [0, 1, -1, 0, 0, 0, 0], [0.0, 0.0, 0.0], {
            "outer": {"type": "pressureInletOutletVelocity", "value": [0.0, 0.0, 0.0]},
            **on_walls({"type": "fixedValue", "value": [0.0, 0.0, 0.0]})}),
        "p": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], 0.0, {
            "outer": {"type": "totalPressure", "p0": 0.0, "value": 0.0},
            **on_walls({"type": "zeroGradient"})}),
        "k": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], k, turbulence(k, "kqRWallFunction")),
    }
    if omega_model:
        w = spec.ambient_epsilon_m2_per_s3(tip) / (0.09 * k)
        fields["omega"] = ("volScalarField", [0, 0, -1, 0, 0, 0, 0], w, turbulence(w, "omegaWallFunction"))
        nut_wall = "nutUSpaldingWallFunction"
    else:
        eps = spec.ambient_epsilon_m2_per_s3(tip)
        fields["epsilon"] = ("volScalarField", [0, 2, -3, 0, 0, 0, 0], eps, turbulence(eps, "epsilonWallFunction"))
        nut_wall = "nutkWallFunction"
    fields["nut"] = ("volScalarField", [0, 2, -1, 0, 0, 0, 0], 0.0, {
        "outer": {"type": "calculated", "value": 0.0}, **on_walls({"type": nut_wall, "value": 0.0})})
    write_fields(case, fields)
