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
from importlib import metadata
from pathlib import Path

import numpy as np
import trimesh
from foamlib import FoamFieldFile, FoamFile

from cfd_cases.intersections import crossing_faces
from cfd_cases.symmetry import AXES, Symmetry, symmetry_of, turned
from cfd_cases.records import CASE_FILE, CASE_KIND, CASE_SCHEMA, STATUS_FILE
from cfd_cases.spec import (NU_AIR_M2_PER_S, OMEGA_MODELS, RHO_AIR_KG_PER_M3, SOLVERS, CfdCaseSpec,
                             decomposition)
from geomtools.errors import InvalidDesign, MeshDefect
from geomtools.export import write_stl
from geomtools.meshcheck import as_stored, check_mesh
from geomtools.outdir import OutputKind, claim_folder, remove_stale
from geomtools.records import write_record
from geomtools.solids import from_arrays

#: Function-object names; the read-back looks for these.
FORCES = "forces"
COEFFS = "forceCoeffs"
RESIDUALS = "solverInfo"
YPLUS = "yPlus"
#: The C_d stopping rule, as ``case.json`` names it: the runner applies it
#: (:mod:`cfd_cases.stopping`); it is no function object of the case.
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

#: The steps of a case, in order: (log name, command). ``{np}`` marks the
#: solver's MPI width.  Allrun and the runner both follow this list.
MESH_STEPS = [
    ("blockMesh", ["blockMesh"]),
    ("surfaceFeatureExtract", ["surfaceFeatureExtract"]),
    ("snappyHexMesh", ["snappyHexMesh", "-overwrite"]),
    ("checkMesh", ["checkMesh"]),
]


def solve_steps(n_procs: int, solver: str = "simpleFoam") -> list[tuple[str, list[str]]]:
    """Solver steps: serial, or decompose / mpirun / reconstruct (``solver`` of :data:`cfd_cases.spec.SOLVERS`)."""
    if n_procs == 1:
        return [(solver, [solver])]
    return [("decomposePar", ["decomposePar", "-force"]),
            (solver, ["mpirun", "-np", str(n_procs), solver, "-parallel"]),
            ("reconstructPar", ["reconstructPar", "-latestTime"])]


def case_steps(n_procs: int, solver: str = "simpleFoam") -> list[tuple[str, list[str]]]:
    return MESH_STEPS + solve_steps(n_procs, solver)


#: What :func:`write_case` writes at the top of a case folder.
WRITTEN = ("0", "constant", "system", "Allrun", "Allclean", CASE_FILE)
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
    owned=(*WRITTEN, STATUS_FILE, "postProcessing", "plots", *STEP_LOGS, "mesh_study.json",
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


def _aerotail_version() -> str:
    try:
        return metadata.version("aerotail")
    except metadata.PackageNotFoundError:
        return "unknown"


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


def _vector(v) -> list[float]:
    return [float(x) for x in v]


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
    case = Path(out_dir)
    try:
        holds_case = (case / CASE_FILE).is_file()
    except OSError:
        holds_case = False  # a name too long, say: claim_folder says what is wrong
    if holds_case and not overwrite:
        raise InvalidDesign("out", f"{case} holds a CFD case already ({CASE_FILE}); choose another "
                                   "folder or overwrite it (--overwrite)")
    case = claim_folder(case, CASE_FOLDER, overwrite=overwrite)
    for sub in ("0", "constant/triSurface", "system"):
        (case / sub).mkdir(parents=True, exist_ok=True)
    write_stl(body_m, case / "constant" / "triSurface" / "body.stl", unit="m")

    _write_block_mesh(case, spec, geometry)
    _write_feature_extract(case)
    _write_snappy(case, spec, info, geometry)
    _write_physics(case, spec.mesh)
    _write_numerics(case, spec.mesh)
    _write_control(case, spec, info, symmetry)
    _write_decomposition(case, spec)
    _write_fields(case, spec, symmetry)
    _write_scripts(case, spec)
    record = {
        "kind": CASE_KIND,
        "aerotail_version": _aerotail_version(),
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
        "steps": [[name, cmd] for name, cmd in case_steps(spec.n_procs, spec.mesh.solver)],
    }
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


def _header(path: Path) -> FoamFile:
    """A new dictionary file; foamlib writes its FoamFile header."""
    return FoamFile(path)


def _write_block_mesh(case: Path, spec: CfdCaseSpec, g: dict) -> None:
    (x0, y0, z0), (x1, y1, z1) = g["min_m"], g["max_m"]
    vertices = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]
    with _header(case / "system" / "blockMeshDict") as d:
        d["scale"] = 1
        d["vertices"] = [_vector(v) for v in vertices]
        d["blocks"] = ["hex", [0, 1, 2, 3, 4, 5, 6, 7], [int(c) for c in g["cells"]],
                       "simpleGrading", [1, 1, 1]]
        d["edges"] = []
        # The faces at y min, x max, y max and x min; a cut plane's face is the symmetry patch.
        walls = {"y": [0, 1, 5, 4], "x+": [1, 2, 6, 5], "y+": [2, 3, 7, 6], "x": [3, 0, 4, 7]}
        cut = [walls[name] for name in g["symmetry_planes"]]
        sides = [face for name, face in walls.items() if name not in g["symmetry_planes"]]
        d["boundary"] = [
            ("inlet", {"type": "patch", "faces": [[0, 3, 2, 1]]}),
            ("outlet", {"type": "patch", "faces": [[4, 5, 6, 7]]}),
            ("sides", {"type": "patch", "faces": sides}),
            *([("symmetry", {"type": "symmetry", "faces": cut})] if cut else []),
        ]
        d["mergePatchPairs"] = []


def _write_feature_extract(case: Path) -> None:
    with _header(case / "system" / "surfaceFeatureExtractDict") as d:
        d["body.stl"] = {
            "extractionMethod": "extractFromSurface",
            "extractFromSurfaceCoeffs": {"includedAngle": 150},
            "subsetFeatures": {"nonManifoldEdges": False, "openEdges": True},
            "writeObj": False,
        }


def _write_snappy(case: Path, spec: CfdCaseSpec, info: BodyInfo, g: dict) -> None:
    m = spec.mesh
    with _header(case / "system" / "snappyHexMeshDict") as d:
        d["castellatedMesh"] = True
        d["snap"] = True
        d["addLayers"] = m.wall_layers > 0
        d["geometry"] = {
            "body": {"type": "triSurfaceMesh", "file": '"body.stl"'},
            "wake": {"type": "searchableBox", "min": _vector(g["wake_min_m"]), "max": _vector(g["wake_max_m"])},
        }
        d["castellatedMeshControls"] = {
            "maxLocalCells": 5_000_000,
            "maxGlobalCells": 20_000_000,
            "minRefinementCells": 0,
            "maxLoadUnbalance": 0.10,
            "nCellsBetweenLevels": m.cells_between_levels,
            "features": [{"file": '"body.eMesh"', "level": m.surface_level}],
            "refinementSurfaces": {"body": {"level": [m.surface_level, m.surface_level],
                                            "patchInfo": {"type": "wall"}}},
            "resolveFeatureAngle": 30,
            "refinementRegions": {"wake": {"mode": "inside", "levels": [[1e15, m.wake_level]]}},
            "locationInMesh": _vector(g["location_in_mesh_m"]),
            "allowFreeStandingZoneFaces": True,
        }
        d["snapControls"] = {"nSmoothPatch": 3, "tolerance": 2.0, "nSolveIter": 100, "nRelaxIter": 5,
                             "nFeatureSnapIter": 10, "implicitFeatureSnap": False,
                             "explicitFeatureSnap": True, "multiRegionFeatureSnap": False}
        layers = {"body": {"nSurfaceLayers": m.wall_layers}} if m.wall_layers else {}
        d["addLayersControls"] = {"relativeSizes": True, "layers": layers, "expansionRatio": 1.2,
                                  "finalLayerThickness": 0.4, "minThickness": 0.05, "nGrow": 0,
                                  "featureAngle": 60, "nRelaxIter": 3, "nSmoothSurfaceNormals": 1,
                                  "nSmoothNormals": 3, "nSmoothThickness": 10, "maxFaceThicknessRatio": 0.5,
                                  "maxThicknessToMedialRatio": 0.3, "minMedialAxisAngle": 90,
                                  "nBufferCellsNoExtrude": 0, "nLayerIter": 50}
        # Boundary faces are held to checkMesh's skewness limit, not snappy's
        # usual 20: both measure a boundary face's skewness the same way, but
        # checkMesh fails any face above 4, internal or not.  At 20, feature
        # snapping left a body face of rig design e.1 at 7.7 (whole tunnel)
        # and one of e.2 at 4.4 (half tunnel), which checkMesh then failed;
        # at 4 snappy scales back the snap of those few faces, and the
        # hemisphere's and the plate's meshes are unchanged to the byte.
        d["meshQualityControls"] = {"maxNonOrtho": 65, "maxBoundarySkewness": 4, "maxInternalSkewness": 4,
                                    "maxConcave": 80, "minVol": 1e-15, "minTetQuality": 1e-15,
                                    "minArea": -1, "minTwist": 0.02, "minDeterminant": 0.001,
                                    "minFaceWeight": 0.05, "minVolRatio": 0.01, "minTriangleTwist": -1,
                                    "nSmoothScale": 4, "errorReduction": 0.75,
                                    "relaxed": {"maxNonOrtho": 75}}
        d["mergeTolerance"] = 1e-6


def _write_physics(case: Path, mesh) -> None:
    with _header(case / "constant" / "transportProperties") as d:
        d["transportModel"] = "Newtonian"
        d["nu"] = NU_AIR_M2_PER_S
    with _header(case / "constant" / "turbulenceProperties") as d:
        d["simulationType"] = "RAS"
        d["RAS"] = {"RASModel": mesh.turbulence_model, "turbulence": True, "printCoeffs": True}


def _write_numerics(case: Path, mesh) -> None:
    """fvSchemes and fvSolution: SIMPLEC for the steady solver; for the
    transient one, second-order backward time stepping and PIMPLE with two
    outer correctors (the same spatial schemes either way)."""
    turbulence = "omega" if mesh.turbulence_model in OMEGA_MODELS else "epsilon"
    with _header(case / "system" / "fvSchemes") as d:
        d["ddtSchemes"] = {"default": "backward" if mesh.transient else "steadyState"}
        d["gradSchemes"] = {"default": ("Gauss", "linear"), "grad(U)": ("cellLimited", "Gauss", "linear", 1)}
        # "bounded" removes the continuity error of a steady run; not for a transient one.
        bounded = () if mesh.transient else ("bounded",)
        d["divSchemes"] = {
            "default": "none",
            "div(phi,U)": (*bounded, "Gauss", "linearUpwind", "grad(U)"),
            "div(phi,k)": (*bounded, "Gauss", "upwind"),
            f"div(phi,{turbulence})": (*bounded, "Gauss", "upwind"),
            "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear"),
        }
        d["laplacianSchemes"] = {"default": ("Gauss", "linear", "limited", "corrected", 0.33)}
        d["interpolationSchemes"] = {"default": "linear"}
        d["snGradSchemes"] = {"default": ("limited", "corrected", 0.33)}
        d["wallDist"] = {"method": "meshWave"}
    fields = f'"(U|k|{turbulence})"'
    with _header(case / "system" / "fvSolution") as d:
        if mesh.transient:
            d["solvers"] = {
                "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-6, "relTol": 0.01},
                "pFinal": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-6, "relTol": 0},
                f'"(U|k|{turbulence})Final"': {"solver": "smoothSolver", "smoother": "symGaussSeidel",
                                                "tolerance": 1e-7, "relTol": 0},
                fields: {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-7,
                         "relTol": 0.1},
            }
            d["PIMPLE"] = {"nOuterCorrectors": 2, "nCorrectors": 2, "nNonOrthogonalCorrectors": 0,
                           "consistent": True}
            d["relaxationFactors"] = {"equations": {'".*"': 1}}
            return
        d["solvers"] = {
            "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-7, "relTol": 0.05},
            fields: {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8, "relTol": 0.1},
        }
        d["SIMPLE"] = {"nNonOrthogonalCorrectors": 0, "consistent": True,
                       "residualControl": {"p": 1e-6, "U": 1e-7, f'"(k|{turbulence})"': 1e-7}}
        d["relaxationFactors"] = {"equations": {"U": mesh.relaxation_u,
                                                f'"(k|{turbulence})"': mesh.relaxation_turbulence}}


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
    common = {"patches": ["body"], "rho": "rhoInf", "rhoInf": RHO_AIR_KG_PER_M3, "CofR": _vector(centre),
              "writeControl": "timeStep", "writeInterval": 1, "log": False}
    with _header(case / "system" / "controlDict") as d:
        d["application"] = m.solver
        d["startFrom"] = "latestTime"
        d["startTime"] = 0
        d["stopAt"] = "endTime"
        step = spec.time_step_s or 1
        d["endTime"] = m.max_iterations * step
        d["deltaT"] = step
        d["writeControl"] = "timeStep"
        d["writeInterval"] = m.max_iterations
        d["purgeWrite"] = 1
        d["writeFormat"] = "ascii"
        d["writePrecision"] = 8
        d["writeCompression"] = False
        d["timeFormat"] = "general"
        d["timePrecision"] = 8
        d["runTimeModifiable"] = False
        d["functions"] = {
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
        }


def _write_decomposition(case: Path, spec: CfdCaseSpec) -> None:
    with _header(case / "system" / "decomposeParDict") as d:
        d["numberOfSubdomains"] = spec.n_procs
        d["method"] = "hierarchical"
        d["coeffs"] = {"n": list(decomposition(spec.n_procs)), "order": "xyz"}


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
    for name, (class_name, dims, internal, boundary) in fields.items():
        if symmetry.planes:
            boundary = {**boundary, "symmetry": {"type": "symmetry"}}
        with FoamFieldFile(case / "0" / name) as f:
            f["dimensions"] = FoamFile.DimensionSet(*dims)
            f["internalField"] = internal
            f["boundaryField"] = boundary
            f.class_ = class_name


def _write_scripts(case: Path, spec: CfdCaseSpec) -> None:
    lines = [
        "#!/usr/bin/env bash",
        "# Runs this case with plain OpenFOAM: meshing, mesh check, solver.",
        "# Each step logs to log.<step>; the script stops at the first failure.",
        "set -euo pipefail",
        'cd "$(dirname "$0")"',
        "# Debian's OpenFOAM finds its etc files through WM_PROJECT_DIR.",
        'if [ -z "${WM_PROJECT_DIR:-}" ] && [ -d /usr/share/openfoam ]; then export WM_PROJECT_DIR=/usr/share/openfoam; fi',
        'mpi_flags=""',
        'if [ "$(id -u)" -eq 0 ]; then mpi_flags="--allow-run-as-root"; fi',
        "run() {",
        '    local name=$1; shift',
        '    echo "running $name"',
        '    "$@" > "log.$name" 2>&1 || { echo "$name failed: see log.$name" >&2; exit 1; }',
        "}",
    ]
    for name, cmd in case_steps(spec.n_procs, spec.mesh.solver):
        if cmd[0] == "mpirun":
            cmd = ["mpirun", "$mpi_flags", "--oversubscribe", "-x", "WM_PROJECT_DIR"] + cmd[1:]
        lines.append(f"run {name} {' '.join(cmd)}")
        if name == "checkMesh":
            lines.append('if grep -q "Failed [1-9][0-9]* mesh checks" log.checkMesh; then '
                         'echo "checkMesh reports failed mesh checks: see log.checkMesh" >&2; exit 1; fi')
    allrun = case / "Allrun"
    allrun.write_text("\n".join(lines) + "\n")
    allrun.chmod(0o755)
    clean = [
        "#!/usr/bin/env bash",
        "# Removes everything Allrun made, leaving the case as written.",
        "set -euo pipefail",
        'cd "$(dirname "$0")"',
        "rm -rf constant/polyMesh constant/extendedFeatureEdgeMesh constant/triSurface/body.eMesh",
        "rm -rf processor* postProcessing log.* status.json plots",
        "find . -maxdepth 1 -regextype posix-extended -regex './[0-9.eE+-]+' ! -name 0 -exec rm -rf {} +",
    ]
    allclean = case / "Allclean"
    allclean.write_text("\n".join(clean) + "\n")
    allclean.chmod(0o755)
