"""Write a complete OpenFOAM case directory for one body in the tunnel.

The case is self-contained: the body's STL (metres) is in
``constant/triSurface``, every dictionary is written with foamlib, and the
``Allrun`` / ``Allclean`` scripts run it with plain OpenFOAM (to the iteration
cap: the C_d stopping rule is the runner's, see :func:`_write_control`).
``case.json`` records the design, the inputs, the mesh sizes and the aerotail
version.

Geometry: flow along +z; the body's open side faces -z (upstream).  The
tunnel's patches are ``inlet`` (z min), ``outlet`` (z max), ``sides`` (the
four walls, slip) and the body, ``body`` (a wall).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import trimesh

from cfd_cases.case_files import (PARAVIEW_FILE, case_record, claim_case_folder, solve_steps, vector,
                                  write_block_mesh, write_control, write_decomposition, write_feature_extract, write_fields,
                                  write_numerics, write_physics, write_scripts, write_snappy)
from cfd_cases.intersections import crossing_faces
from cfd_cases.symmetry import AXES, Symmetry, symmetry_of, turned
from cfd_cases.records import CASE_FILE, CASE_KIND, CASE_SCHEMA, MESH_STUDY_FILE, STATUS_FILE
from cfd_cases.spec import NU_AIR_M2_PER_S, OMEGA_MODELS, RHO_AIR_KG_PER_M3, SOLVERS, CfdCaseSpec
from geomtools.errors import InvalidDesign, MeshDefect
from geomtools.export import write_stl
from geomtools.meshcheck import as_stored, check_mesh
from geomtools.outdir import OutputKind, remove_stale
from geomtools.records import write_record
from geomtools.solids import from_arrays

#: Function-object names; the read-back looks for these.
FORCES = "forces"
COEFFS = "forceCoeffs"
RESIDUALS = "solverInfo"
YPLUS = "yPlus"
#: The function object that ends the solver on request: OpenFOAM's
#: ``abort``, whose master rank looks for :data:`STOP_REQUEST_FILE` in the
#: case folder at the end of every iteration and broadcasts what it found,
#: so that every rank takes the request on the same iteration; it then
#: writes that time and ends.  The runner writes the file when the
#: stopping rule is met.
STOP_REQUEST = "stopRequest"
#: The request file, in the case folder (``$FOAM_CASE``).
STOP_REQUEST_FILE = "stop-request"
#: What the request file says (``abort``'s ``action=`` line).
STOP_REQUEST_TEXT = "action=writeNow\n"


def stop_request_function() -> dict:
    """The ``controlDict`` entry of :data:`STOP_REQUEST`."""
    return {"type": "abort", "libs": ['"libutilityFunctionObjects.so"'],
            "file": f'"$FOAM_CASE/{STOP_REQUEST_FILE}"', "action": "writeNow"}


#: The meshing steps of a tunnel case, in order: (log name, command).
#: Allrun and the runner both follow this list, then :func:`~cfd_cases.case_files.solve_steps`.
TUNNEL_MESH_STEPS = [
    ("blockMesh", ["blockMesh"]),
    ("surfaceFeatureExtract", ["surfaceFeatureExtract"]),
    ("snappyHexMesh", ["snappyHexMesh", "-overwrite"]),
    ("checkMesh", ["checkMesh"]),
]


def case_steps(n_procs: int, solver: str = "simpleFoam") -> list[tuple[str, list[str]]]:
    """The steps of a tunnel case, in order (``solver`` serial or on ``n_procs`` ranks)."""
    return TUNNEL_MESH_STEPS + solve_steps(n_procs, solver)


#: What :func:`write_case` writes at the top of a case folder.
WRITTEN = ("0", "constant", "system", "Allrun", "Allclean", PARAVIEW_FILE, CASE_FILE)
#: Logs of every step a case can run (``log.<step>``).
STEP_LOGS = tuple(dict.fromkeys(f"log.{name}" for solver in SOLVERS
                                 for name, _ in case_steps(2, solver) + solve_steps(1, solver)))


@dataclass(frozen=True)
class CaseFolderKind(OutputKind):
    """A case folder (:class:`geomtools.outdir.OutputKind`): what the writer,
    the runner, the plots, a mesh study and a study put at its top level,
    plus the runner's ``processor<N>`` folders.

    OpenFOAM's time folders (``40``, ``600``) are not counted as the case's:
    a folder of numbered sub-folders is too likely someone else's to be
    emptied on the strength of their names.
    """

    def is_own(self, name: str) -> bool:
        """``name`` is one a case writes, a ``processor<N>`` folder, or the
        temporary of an atomic write of one of them (``.case.json.x1y2z3ab``)."""
        if super().is_own(name) or re.fullmatch(r"processor[0-9]+", name):
            return True
        return bool(re.fullmatch(r"\.(.+)\.[a-z0-9_]{8}", name)) and name[1:-9] in self.owned


#: Every case folder (``geomtools.outdir``): ``case.json`` marks one.
CASE_FOLDER = CaseFolderKind(
    what="CFD case folder",
    records=(CASE_FILE,),
    owned=(*WRITTEN, STATUS_FILE, "postProcessing", "plots", *STEP_LOGS, MESH_STUDY_FILE,
           "mesh_study.png", "study_inputs.json"),
)

#: Base (blockMesh) cells a tunnel may have: more is a setting gone wrong
#: (snappyHexMesh's own limit, maxLocalCells, is 5 million after refinement).
MAX_BASE_CELLS = 5_000_000
#: Crossings of the body's faces shallower than this fraction of its size are
#: rounding, not a fold (a boolean's slivers cross a neighbour by nanometres).
CROSSING_DEPTH = 1e-5


@dataclass(frozen=True)
class BodyInfo:
    """What the case writer measured on the body mesh (metres)."""

    bounds_m: np.ndarray
    projected_area_m2: float
    volume_m3: float
    faces: int


def check_body(mesh_m: trimesh.Trimesh, spec: CfdCaseSpec) -> BodyInfo:
    """Check a body in metres before any file is written.

    It must be closed, consistently oriented and one solid (the mesh checks of
    the export), must not pass through itself (:mod:`cfd_cases.intersections`),
    and its units must agree with the spec: the area of its
    outline seen along the flow must be within a factor 1.5 of the given
    frontal area (a millimetre STL read as metres is off by a million), and
    its size across the flow within a factor 1.5 of the reference length.
    """
    check_mesh(mesh_m, "body STL", single_body=True, file_scale=1.0)
    stored = as_stored(mesh_m, 1.0)
    size = float(np.linalg.norm(np.ptp(stored.vertices, axis=0)))
    crossings = crossing_faces(stored.vertices, stored.faces, depth=CROSSING_DEPTH * size)
    if len(crossings):
        first = stored.vertices[stored.faces[crossings[0]]].reshape(-1, 3).mean(axis=0)
        raise MeshDefect(
            f"body STL: refusing to use a broken mesh: it intersects itself ({len(crossings)} pair(s) of "
            f"faces pass through each other, the first, faces {crossings[0][0] + 1} and "
            f"{crossings[0][1] + 1}, near ({first[0]:.4g}, {first[1]:.4g}, {first[2]:.4g}) m); "
            "snappyHexMesh cannot tell its inside from its outside")
    solid = from_arrays(mesh_m.vertices, mesh_m.faces, "body")
    projected = float(solid.project().area())
    bounds = np.asarray(mesh_m.bounds)
    across = float(max(bounds[1, 0] - bounds[0, 0], bounds[1, 1] - bounds[0, 1]))
    ratio = projected / spec.frontal_area_m2
    if not 1 / 1.5 <= ratio <= 1.5:
        raise InvalidDesign(
            "frontal_area_m2",
            f"the body's outline along the flow covers {projected:.4g} m^2 but the frontal area given is "
            f"{spec.frontal_area_m2:.4g} m^2 (ratio {ratio:.3g}): wrong units or the wrong flow axis "
            "(the flow runs along +z)")
    if not 1 / 1.5 <= across / spec.ref_length_m <= 1.5:
        raise InvalidDesign(
            "ref_length_m",
            f"the body is {across:.4g} m across the flow but the reference length given is "
            f"{spec.ref_length_m:.4g} m: wrong units?")
    return BodyInfo(bounds_m=bounds, projected_area_m2=projected, volume_m3=float(mesh_m.volume),
                    faces=int(len(mesh_m.faces)))


def write_case(spec: CfdCaseSpec, body_m: trimesh.Trimesh, out_dir, overwrite: bool = False) -> Path:
    """Write the case for ``spec`` with ``body_m`` (metres) into ``out_dir``.

    The body and the tunnel's size are checked first; nothing is written for
    a broken body.  The folder follows the output-folder rule
    (:func:`geomtools.outdir.claim_folder` with :data:`CASE_FOLDER`): it may
    be new, empty, or a case folder; one holding a case (``case.json``) is
    refused unless ``overwrite``, which empties it first, and a folder that
    holds anything else is never written into nor emptied.  Names of a case
    that this write does not produce (the logs and results of an interrupted
    earlier case) are removed afterwards.  ``case.json`` is written last.

    Raises
    ------
    MeshDefect
        For a body that is open, inconsistently oriented, more than one
        solid or passing through itself.
    InvalidDesign
        On ``frontal_area_m2`` or ``ref_length_m`` when the body's size
        disagrees with them, on ``base_cells_per_length`` for a tunnel of
        more than :data:`MAX_BASE_CELLS` cells, and on ``out`` for a folder
        the rule refuses.
    """
    info = check_body(body_m, spec)
    symmetry = symmetry_of(body_m, spec.mesh.symmetry)
    if symmetry.planes and symmetry.normal_deg != 0.0:
        body_m = turned(body_m, symmetry)
        info = replace(info, bounds_m=np.asarray(body_m.bounds))
    geometry = _tunnel(spec, info, symmetry)
    case = claim_case_folder(out_dir, CASE_FOLDER, overwrite, ("0", "constant/triSurface", "system"))
    write_stl(body_m, case / "constant" / "triSurface" / "body.stl", unit="m")

    steps = case_steps(spec.n_procs, spec.mesh.solver)
    _write_block_mesh(case, geometry)
    write_feature_extract(case, ["body.stl"])
    _write_snappy(case, spec, geometry)
    write_physics(case, NU_AIR_M2_PER_S, spec.mesh.turbulence_model)
    write_numerics(case, spec.mesh)
    _write_control(case, spec, info, symmetry)
    write_decomposition(case, spec.n_procs)
    _write_fields(case, spec, symmetry)
    write_scripts(case, steps, "meshing, mesh check, solver")
    record = case_record(CASE_KIND, {
        "inputs": spec.to_record(),
        "design": spec.design,
        "body": {"file": "constant/triSurface/body.stl", "unit": "m", "faces": info.faces,
                 "volume_m3": info.volume_m3, "bounds_m": info.bounds_m.tolist(),
                 "projected_area_m2": info.projected_area_m2},
        "tunnel": {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in geometry.items()},
        "flow_direction": [0.0, 0.0, 1.0],
        "patches": {"inlet": "z min", "outlet": "z max", "sides": "slip walls", "body": "no-slip wall",
                    **({"symmetry": f"symmetry planes {', '.join(p + ' = centre' for p in symmetry.planes)}"}
                       if symmetry.planes else {})},
        "symmetry": symmetry.to_record(),
        "function_objects": {"forces": FORCES, "coefficients": COEFFS, "residuals": RESIDUALS,
                             "y_plus": YPLUS},
        "steps": [[name, cmd] for name, cmd in steps],
    })
    remove_stale(case, CASE_FOLDER, WRITTEN)
    write_record(case / CASE_FILE, CASE_SCHEMA, record)
    return case


def _tunnel(spec: CfdCaseSpec, info: BodyInfo, symmetry: Symmetry) -> dict:
    """Tunnel box, base cell counts, wake box and a point in the fluid.

    At a mirror plane the tunnel keeps its half on the plane's + side.
    """
    lo, hi = info.bounds_m
    m = spec.mesh
    box_lo = np.array([lo[0] - m.side_clearance_m, lo[1] - m.side_clearance_m, lo[2] - m.upstream_m])
    for axis, name in enumerate(AXES):
        if name in symmetry.planes:
            box_lo[axis] = symmetry.centre_m[axis]
    box_hi = np.array([hi[0] + m.side_clearance_m, hi[1] + m.side_clearance_m, hi[2] + m.downstream_m])
    base = m.cell_sizes(spec.ref_length_m)["base_cell_m"]
    counts = np.maximum(1.0, np.ceil((box_hi - box_lo) / base))
    total = float(np.prod(counts))
    if not total <= MAX_BASE_CELLS:
        raise InvalidDesign(
            "base_cells_per_length",
            f"the tunnel would have {total:,.0f} base cells ({' x '.join(f'{c:.0f}' for c in counts)}), more than "
            f"{MAX_BASE_CELLS:,}: base_cells_per_length {m.base_cells_per_length:g} makes base cells of "
            f"{base:.3g} m in a tunnel of {' x '.join(f'{e:.3g}' for e in box_hi - box_lo)} m")
    cells = counts.astype(int)
    D = spec.ref_length_m
    centre = 0.5 * (lo + hi)
    # Measured from the body's centre along the flow, as in the mesh study
    # behind the presets (a box reaching 3 D behind the body's back instead
    # read the hemisphere's C_d 4 % higher, 1.525 against 1.456).
    wake_lo = centre - np.array([m.wake_half_width * D, m.wake_half_width * D, m.wake_upstream * D])
    wake_hi = centre + np.array([m.wake_half_width * D, m.wake_half_width * D, m.wake_downstream * D])
    wake_lo = np.maximum(wake_lo, box_lo + base)
    wake_hi = np.minimum(wake_hi, box_hi - base)
    for axis, name in enumerate(AXES):
        if name in symmetry.planes:  # the wake box reaches through the cut, not a cell short of it
            wake_lo[axis] = box_lo[axis] - base
    # A point in the fluid, upstream of the body, off every base-cell face.
    gap = lo[2] - box_lo[2]
    inside = np.array([centre[0] + 0.1234 * base, centre[1] + 0.0567 * base, lo[2] - 0.437 * gap])
    return {"min_m": box_lo, "max_m": box_hi, "cells": cells.tolist(), "wake_min_m": wake_lo,
            "wake_max_m": wake_hi, "location_in_mesh_m": inside, "symmetry_planes": list(symmetry.planes)}


def _write_block_mesh(case: Path, g: dict) -> None:
    (x0, y0, z0), (x1, y1, z1) = g["min_m"], g["max_m"]
    vertices = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]
    # The faces at y min, x max, y max and x min; a cut plane's face is the symmetry patch.
    walls = {"y": [0, 1, 5, 4], "x+": [1, 2, 6, 5], "y+": [2, 3, 7, 6], "x": [3, 0, 4, 7]}
    cut = [walls[name] for name in g["symmetry_planes"]]
    sides = [face for name, face in walls.items() if name not in g["symmetry_planes"]]
    write_block_mesh(
        case, [vector(v) for v in vertices],
        ["hex", [0, 1, 2, 3, 4, 5, 6, 7], [int(c) for c in g["cells"]], "simpleGrading", [1, 1, 1]],
        [("inlet", {"type": "patch", "faces": [[0, 3, 2, 1]]}),
         ("outlet", {"type": "patch", "faces": [[4, 5, 6, 7]]}),
         ("sides", {"type": "patch", "faces": sides}),
         *([("symmetry", {"type": "symmetry", "faces": cut})] if cut else [])])


def _write_snappy(case: Path, spec: CfdCaseSpec, g: dict) -> None:
    m = spec.mesh
    write_snappy(
        case, m,
        geometry={"body": {"type": "triSurfaceMesh", "file": '"body.stl"'},
                  "wake": {"type": "searchableBox", "min": vector(g["wake_min_m"]), "max": vector(g["wake_max_m"])}},
        features=[{"file": '"body.eMesh"', "level": m.surface_level}],
        surfaces={"body": {"level": [m.surface_level, m.surface_level], "patchInfo": {"type": "wall"}}},
        regions={"wake": {"mode": "inside", "levels": [[1e15, m.wake_level]]}},
        location_m=g["location_in_mesh_m"],
        layers={"body": {"nSurfaceLayers": m.wall_layers}} if m.wall_layers else {})


def _write_control(case: Path, spec: CfdCaseSpec, info: BodyInfo, symmetry: Symmetry) -> None:
    """controlDict: the iteration cap, the force, coefficient and residual
    function objects, and the stop request.

    The C_d stopping rule is the runner's (:mod:`cfd_cases.stopping`), not an
    OpenFOAM function object: v1912's runTimeControl ``average`` condition
    compares |window mean - current C_d| with its tolerance, so a settled C_d
    that wiggles by more never stops, and no v1912 condition computes the
    rule's drift.  When the rule is met the runner writes the request file of
    :data:`STOP_REQUEST`, on which the solver (serial, or every rank on the
    same iteration) writes the next time and ends.  A plain ``./Allrun`` has
    no one to write it and runs to the cap (``max_iterations``); a user may
    write it by hand (``echo action=writeNow > stop-request``).
    """
    m = spec.mesh
    centre = 0.5 * (info.bounds_m[0] + info.bounds_m[1])
    common = {"patches": ["body"], "rho": "rhoInf", "rhoInf": RHO_AIR_KG_PER_M3, "CofR": vector(centre),
              "writeControl": "timeStep", "writeInterval": 1, "log": False}
    m = spec.mesh
    centre = 0.5 * (info.bounds_m[0] + info.bounds_m[1])
    common = {"patches": ["body"], "rho": "rhoInf", "rhoInf": RHO_AIR_KG_PER_M3, "CofR": vector(centre),
              "writeControl": "timeStep", "writeInterval": 1, "log": False}
    write_control(case, m.solver, m.max_iterations, spec.time_step_s or 1, {
        STOP_REQUEST: stop_request_function(),
        FORCES: {"type": "forces", "libs": ['"libforces.so"'], **common},
        COEFFS: {"type": "forceCoeffs", "libs": ['"libforces.so"'], **common,
                 "liftDir": [0.0, 1.0, 0.0], "dragDir": [0.0, 0.0, 1.0], "pitchAxis": [1.0, 0.0, 0.0],
                 "magUInf": spec.speed_m_per_s, "lRef": spec.ref_length_m,
                 # The computed part of a cut body has its share of the frontal area.
                 "Aref": spec.frontal_area_m2 / symmetry.factor},
        RESIDUALS: {"type": "solverInfo", "libs": ['"libutilityFunctionObjects.so"'],
                    "writeControl": "timeStep", "writeInterval": 1,
                    "fields": ["p", "U", "k", "omega" if m.turbulence_model in OMEGA_MODELS else "epsilon"]},
        YPLUS: {"type": "yPlus", "libs": ['"libfieldFunctionObjects.so"'], "writeControl": "writeTime",
                "log": False},
    })


def _write_fields(case: Path, spec: CfdCaseSpec, symmetry: Symmetry) -> None:
    """Initial and boundary fields: k and epsilon with log-layer wall
    functions, or k and omega with Spalding's law for k-omega SST; a cut
    tunnel's ``symmetry`` patch mirrors every field."""
    k = spec.inlet_k_m2_per_s2
    inflow = [0.0, 0.0, spec.speed_m_per_s]

    def turbulence(value, wall):
        return {"inlet": {"type": "fixedValue", "value": value},
                "outlet": {"type": "inletOutlet", "inletValue": value, "value": value},
                "sides": {"type": "slip"},
                "body": {"type": wall, "value": value}}

    fields = {
        "U": ("volVectorField", [0, 1, -1, 0, 0, 0, 0], inflow, {
            "inlet": {"type": "fixedValue", "value": inflow},
            "outlet": {"type": "inletOutlet", "inletValue": [0.0, 0.0, 0.0],
                       "value": inflow},
            "sides": {"type": "slip"},
            "body": {"type": "noSlip"},
        }),
        "p": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], 0.0, {
            "inlet": {"type": "zeroGradient"},
            "outlet": {"type": "fixedValue", "value": 0.0},
            "sides": {"type": "slip"},
            "body": {"type": "zeroGradient"},
        }),
        "k": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], k, turbulence(k, "kqRWallFunction")),
    }
    if spec.mesh.turbulence_model in OMEGA_MODELS:
        omega = spec.inlet_omega_per_s
        fields["omega"] = ("volScalarField", [0, 0, -1, 0, 0, 0, 0], omega, turbulence(omega, "omegaWallFunction"))
        nut_wall = "nutUSpaldingWallFunction"
    else:
        eps = spec.inlet_epsilon_m2_per_s3
        fields["epsilon"] = ("volScalarField", [0, 2, -3, 0, 0, 0, 0], eps,
                             turbulence(eps, "epsilonWallFunction"))
        nut_wall = "nutkWallFunction"
    fields["nut"] = ("volScalarField", [0, 2, -1, 0, 0, 0, 0], 0.0, {
        "inlet": {"type": "calculated", "value": 0.0},
        "outlet": {"type": "calculated", "value": 0.0},
        "sides": {"type": "slip"},
        "body": {"type": nut_wall, "value": 0.0},
    })
    write_fields(case, fields, {"symmetry": {"type": "symmetry"}} if symmetry.planes else None)
