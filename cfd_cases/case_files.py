"""What every case folder shares, whatever it holds (a tunnel, a rotor, the Couette check).

The folder claim, the solver steps, the ``Allrun`` / ``Allclean`` scripts,
the field files of ``0/``, the physics and numerics, the decomposition, the
``controlDict`` frame, the block mesh, the feature extraction and the frame
of ``snappyHexMeshDict``, and the record's version header.  Every
dictionary is written with foamlib.  The case modules
(:mod:`cfd_cases.writer`, :mod:`cfd_cases.rotor`, :mod:`cfd_cases.couette`)
list their own steps and entries and call these.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from importlib import metadata
from pathlib import Path

from foamlib import FoamFieldFile, FoamFile

from cfd_cases.records import CASE_FILE
from cfd_cases.spec import OMEGA_MODELS, decomposition
from geomtools.errors import InvalidDesign
from geomtools.outdir import OutputKind, claim_folder

__all__ = ["MESH_QUALITY_CONTROLS", "PARAVIEW_FILE", "SNAP_CONTROLS", "aerotail_version", "case_record", "claim_case_folder",
           "layer_controls", "set_entries", "solve_steps", "vector", "write_block_mesh", "write_control",
           "write_decomposition", "write_dictionary", "write_feature_extract", "write_fields", "write_numerics",
           "write_physics", "write_scripts", "write_snappy"]

#: ``snapControls`` of every snapped case.
SNAP_CONTROLS = {"nSmoothPatch": 3, "tolerance": 2.0, "nSolveIter": 100, "nRelaxIter": 5,
                 "nFeatureSnapIter": 10, "implicitFeatureSnap": False,
                 "explicitFeatureSnap": True, "multiRegionFeatureSnap": False}
#: ``meshQualityControls`` of every snapped case.  Boundary faces are held
#: to checkMesh's skewness limit, not snappy's usual 20: both measure a
#: boundary face's skewness the same way, but checkMesh fails any face above
#: 4, internal or not.  At 20, feature snapping left a body face of rig
#: design e.1 at 7.7 (whole tunnel) and one of e.2 at 4.4 (half tunnel),
#: which checkMesh then failed; at 4 snappy scales back the snap of those few
#: faces, and the hemisphere's and the plate's meshes are unchanged to the byte.
MESH_QUALITY_CONTROLS = {"maxNonOrtho": 65, "maxBoundarySkewness": 4, "maxInternalSkewness": 4,
                         "maxConcave": 80, "minVol": 1e-15, "minTetQuality": 1e-15,
                         "minArea": -1, "minTwist": 0.02, "minDeterminant": 0.001,
                         "minFaceWeight": 0.05, "minVolRatio": 0.01, "minTriangleTwist": -1,
                         "nSmoothScale": 4, "errorReduction": 0.75,
                         "relaxed": {"maxNonOrtho": 75}}


def aerotail_version() -> str:
    """The installed aerotail's version, ``unknown`` when it is not installed."""
    try:
        return metadata.version("aerotail")
    except metadata.PackageNotFoundError:
        return "unknown"


def case_record(kind: str, entries: dict) -> dict:
    """A ``case.json`` record: ``kind`` and the version header, then ``entries``."""
    return {"kind": kind, "aerotail_version": aerotail_version(), **entries}


def vector(v) -> list[float]:
    """``v`` (a point or direction) as a list of floats, as foamlib writes a vector."""
    return [float(x) for x in v]


def solve_steps(n_procs: int, solver: str = "simpleFoam") -> list[tuple[str, list[str]]]:
    """Solver steps: serial, or decompose / mpirun / reconstruct (``solver`` of :data:`cfd_cases.spec.SOLVERS`)."""
    if n_procs == 1:
        return [(solver, [solver])]
    return [("decomposePar", ["decomposePar", "-force"]),
            (solver, ["mpirun", "-np", str(n_procs), solver, "-parallel"]),
            ("reconstructPar", ["reconstructPar", "-latestTime"])]


def claim_case_folder(out_dir, kind: OutputKind, overwrite: bool, subfolders) -> Path:
    """Claim ``out_dir`` for a case under ``kind``'s folder rule and make ``subfolders``.

    A folder holding a case (``case.json``) is refused unless ``overwrite``.

    Raises
    ------
    InvalidDesign
        On ``out`` for a folder the rule refuses.
    """
    case = Path(out_dir)
    try:
        holds_case = (case / CASE_FILE).is_file()
    except OSError:
        holds_case = False  # a name too long, say: claim_folder says what is wrong
    if holds_case and not overwrite:
        raise InvalidDesign("out", f"{case} holds a CFD case already ({CASE_FILE}); choose another "
                                   "folder or overwrite it (--overwrite)")
    case = claim_folder(case, kind, overwrite=overwrite)
    for sub in subfolders:
        (case / sub).mkdir(parents=True, exist_ok=True)
    return case


def set_entries(file: FoamFile, keywords: tuple[str, ...], entries: Mapping) -> None:
    """Set ``entries`` in ``file``'s (sub-)dictionary ``keywords``, one entry at a time, depth first.

    The same steps, and so the same bytes, as ``file[keywords] = entries``:
    foamlib sets a mapping as an empty dictionary and then each of its
    entries under it, but first checks the whole mapping, at every level
    again (each word of a dictionary three levels deep is parsed three
    times); set here level by level, each entry is checked once.
    """
    for key, value in entries.items():
        if isinstance(value, Mapping):
            file[(*keywords, key)] = {}
            set_entries(file, (*keywords, key), value)
        else:
            file[(*keywords, key)] = value


#: foamlib's text of each new file written so far in this process, by what
#: it was written from (:func:`_written_key`): the next case of a batch
#: takes the same text for the same entries (fvSchemes, the fields of ``0/``
#: ...) instead of foamlib's building it again, entry by entry.
_TEXTS: dict[tuple, bytes] = {}
#: Texts kept at most.
_TEXTS_KEPT = 256


def _plain(value) -> bool:
    """``value`` holds only what ``repr`` tells apart exactly: str, bool, int,
    float, None, DimensionSet, and lists, tuples and str-keyed dicts of them."""
    if value is None or isinstance(value, (str, bool, int, float, FoamFile.DimensionSet)):
        return True
    if isinstance(value, (list, tuple)):
        return all(_plain(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _plain(v) for k, v in value.items())
    return False


def _written_key(path: Path, *inputs) -> tuple | None:
    """What a new file's text follows from: its name, its folder's name (the
    header's ``location``) and ``inputs``; None when an input is not plain."""
    if not _plain(inputs):
        return None
    return path.parent.name, path.name, repr(inputs)


def _write_new(path: Path, key: tuple | None, write: Callable[[Path], None]) -> None:
    """``write(path)`` (through foamlib), or, for a file not there yet, the
    text it gave for the same ``key`` before."""
    if key is None or path.exists():
        write(path)
        return
    text = _TEXTS.get(key)
    if text is not None:
        path.write_bytes(text)
        return
    write(path)
    if len(_TEXTS) < _TEXTS_KEPT:
        _TEXTS[key] = path.read_bytes()


def write_dictionary(path: Path, entries: dict) -> None:
    """A dictionary file at ``path`` holding ``entries`` in order; foamlib writes its FoamFile header."""
    def write(target: Path) -> None:
        with FoamFile(target) as d:
            set_entries(d, (), entries)

    _write_new(path, _written_key(path, "dictionary", entries), write)


def write_block_mesh(case: Path, vertices: list, blocks: list, boundary: list, edges: list = ()) -> None:
    """``system/blockMeshDict`` in metres: ``boundary`` is a list of (patch, entry) pairs."""
    write_dictionary(case / "system" / "blockMeshDict",
                     {"scale": 1, "vertices": vertices, "blocks": blocks, "edges": list(edges),
                      "boundary": boundary, "mergePatchPairs": []})


def write_feature_extract(case: Path, surfaces) -> None:
    """``system/surfaceFeatureExtractDict``: the feature edges of each STL in ``surfaces``."""
    write_dictionary(case / "system" / "surfaceFeatureExtractDict", {
        name: {"extractionMethod": "extractFromSurface", "extractFromSurfaceCoeffs": {"includedAngle": 150},
               "subsetFeatures": {"nonManifoldEdges": False, "openEdges": True}, "writeObj": False}
        for name in surfaces})


def layer_controls(layers: dict) -> dict:
    """``addLayersControls`` with ``layers`` (patch: ``{"nSurfaceLayers": n}``)."""
    return {"relativeSizes": True, "layers": layers, "expansionRatio": 1.2,
            "finalLayerThickness": 0.4, "minThickness": 0.05, "nGrow": 0,
            "featureAngle": 60, "nRelaxIter": 3, "nSmoothSurfaceNormals": 1,
            "nSmoothNormals": 3, "nSmoothThickness": 10, "maxFaceThicknessRatio": 0.5,
            "maxThicknessToMedialRatio": 0.3, "minMedialAxisAngle": 90,
            "nBufferCellsNoExtrude": 0, "nLayerIter": 50}


def write_snappy(case: Path, mesh, geometry: dict, features: list, surfaces: dict, regions: dict,
                 location_m, layers: dict) -> None:
    """``system/snappyHexMeshDict``: the case's ``geometry``, feature files, refinement
    ``surfaces`` and ``regions`` and point in the fluid, with the shared controls and
    ``mesh``'s (a :class:`cfd_cases.spec.MeshPreset`) cells between levels; layers
    are added when ``layers`` names any patch."""
    write_dictionary(case / "system" / "snappyHexMeshDict", {
        "castellatedMesh": True,
        "snap": True,
        "addLayers": bool(layers),
        "geometry": geometry,
        "castellatedMeshControls": {
            "maxLocalCells": 5_000_000,
            "maxGlobalCells": 20_000_000,
            "minRefinementCells": 0,
            "maxLoadUnbalance": 0.10,
            "nCellsBetweenLevels": mesh.cells_between_levels,
            "features": features,
            "refinementSurfaces": surfaces,
            "resolveFeatureAngle": 30,
            "refinementRegions": regions,
            "locationInMesh": vector(location_m),
            "allowFreeStandingZoneFaces": True,
        },
        "snapControls": SNAP_CONTROLS,
        "addLayersControls": layer_controls(layers),
        "meshQualityControls": MESH_QUALITY_CONTROLS,
        "mergeTolerance": 1e-6,
    })


def write_physics(case: Path, nu_m2_per_s: float, turbulence_model: str | None) -> None:
    """``transportProperties`` (Newtonian, ``nu``) and ``turbulenceProperties``
    (the RAS model ``turbulence_model``, laminar when None)."""
    write_dictionary(case / "constant" / "transportProperties",
                     {"transportModel": "Newtonian", "nu": nu_m2_per_s})
    if turbulence_model is None:
        write_dictionary(case / "constant" / "turbulenceProperties", {"simulationType": "laminar"})
        return
    write_dictionary(case / "constant" / "turbulenceProperties", {
        "simulationType": "RAS",
        "RAS": {"RASModel": turbulence_model, "turbulence": True, "printCoeffs": True}})


def write_numerics(case: Path, mesh) -> None:
    """fvSchemes and fvSolution of a RANS case (``mesh`` a :class:`cfd_cases.spec.MeshPreset`):
    SIMPLEC for the steady solver; for the transient one, second-order backward
    time stepping and PIMPLE with two outer correctors (the same spatial schemes
    either way)."""
    turbulence = "omega" if mesh.turbulence_model in OMEGA_MODELS else "epsilon"
    # "bounded" removes the continuity error of a steady run; not for a transient one.
    bounded = () if mesh.transient else ("bounded",)
    write_dictionary(case / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "backward" if mesh.transient else "steadyState"},
        "gradSchemes": {"default": ("Gauss", "linear"), "grad(U)": ("cellLimited", "Gauss", "linear", 1)},
        "divSchemes": {
            "default": "none",
            "div(phi,U)": (*bounded, "Gauss", "linearUpwind", "grad(U)"),
            "div(phi,k)": (*bounded, "Gauss", "upwind"),
            f"div(phi,{turbulence})": (*bounded, "Gauss", "upwind"),
            "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear"),
        },
        "laplacianSchemes": {"default": ("Gauss", "linear", "limited", "corrected", 0.33)},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": ("limited", "corrected", 0.33)},
        "wallDist": {"method": "meshWave"},
    })
    fields = f'"(U|k|{turbulence})"'
    if mesh.transient:
        solution = {
            "solvers": {
                "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-6, "relTol": 0.01},
                "pFinal": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-6, "relTol": 0},
                f'"(U|k|{turbulence})Final"': {"solver": "smoothSolver", "smoother": "symGaussSeidel",
                                                "tolerance": 1e-7, "relTol": 0},
                fields: {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-7,
                         "relTol": 0.1},
            },
            "PIMPLE": {"nOuterCorrectors": 2, "nCorrectors": 2, "nNonOrthogonalCorrectors": 0,
                       "consistent": True},
            "relaxationFactors": {"equations": {'".*"': 1}},
        }
    else:
        solution = {
            "solvers": {
                "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-7, "relTol": 0.05},
                fields: {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8,
                         "relTol": 0.1},
            },
            "SIMPLE": {"nNonOrthogonalCorrectors": 0, "consistent": True,
                       "residualControl": {"p": 1e-6, "U": 1e-7, f'"(k|{turbulence})"': 1e-7}},
            "relaxationFactors": {"equations": {"U": mesh.relaxation_u,
                                                f'"(k|{turbulence})"': mesh.relaxation_turbulence}},
        }
    write_dictionary(case / "system" / "fvSolution", solution)


def write_decomposition(case: Path, n_procs: int) -> None:
    """``system/decomposeParDict``: ``n_procs`` hierarchical subdomains (:func:`cfd_cases.spec.decomposition`)."""
    write_dictionary(case / "system" / "decomposeParDict", {
        "numberOfSubdomains": n_procs, "method": "hierarchical",
        "coeffs": {"n": list(decomposition(n_procs)), "order": "xyz"}})


def write_control(case: Path, application: str, max_iterations: int, time_step_s: float,
                  functions: dict) -> None:
    """``system/controlDict``: ``application`` to ``max_iterations`` steps of
    ``time_step_s``, from the latest time, writing the last one only, with the
    function objects ``functions``."""
    write_dictionary(case / "system" / "controlDict", {
        "application": application,
        "startFrom": "latestTime",
        "startTime": 0,
        "stopAt": "endTime",
        "endTime": max_iterations * time_step_s,
        "deltaT": time_step_s,
        "writeControl": "timeStep",
        "writeInterval": max_iterations,
        "purgeWrite": 1,
        "writeFormat": "ascii",
        "writePrecision": 8,
        "writeCompression": False,
        "timeFormat": "general",
        "timePrecision": 8,
        "runTimeModifiable": False,
        "functions": functions,
    })


def write_fields(case: Path, fields: dict, every_patch: dict | None = None) -> None:
    """The field files of ``0/``.

    ``fields`` maps a field's name to ``(class, dimensions, internal value,
    boundary)``: the class (``volScalarField``), the seven exponents of its
    SI dimensions, its internal value and its patches' entries.
    ``every_patch`` (patch: entry) is added to each field's boundary.
    """
    for name, (class_name, dims, internal, boundary) in fields.items():
        patches = {**boundary, **(every_patch or {})}

        def write(target: Path) -> None:
            with FoamFieldFile(target) as f:
                f["dimensions"] = FoamFile.DimensionSet(*dims)
                f["internalField"] = internal
                f["boundaryField"] = {}
                set_entries(f, ("boundaryField",), patches)
                f.class_ = class_name

        path = case / "0" / name
        _write_new(path, _written_key(path, "field", class_name, list(dims), internal, patches), write)


#: The empty file ParaView's OpenFOAM reader opens a case by (File > Open,
#: or ``paraview case.foam``); every case folder holds one.
PARAVIEW_FILE = "case.foam"


def write_scripts(case: Path, steps: list[tuple[str, list[str]]], what: str) -> None:
    """``Allrun`` (``steps`` with plain OpenFOAM, each logged to ``log.<step>``,
    stopping at the first failure; ``what`` says what they do), ``Allclean``,
    and the empty :data:`PARAVIEW_FILE` by which ParaView opens the case."""
    (case / PARAVIEW_FILE).write_bytes(b"")
    lines = [
        "#!/usr/bin/env bash",
        f"# Runs this case with plain OpenFOAM: {what}.",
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
    for name, cmd in steps:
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
        "rm -rf constant/polyMesh constant/extendedFeatureEdgeMesh constant/triSurface/*.eMesh",
        "rm -rf processor* postProcessing log.* status.json plots",
        "find . -maxdepth 1 -regextype posix-extended -regex './[0-9.eE+-]+' ! -name 0 -exec rm -rf {} +",
    ]
    allclean = case / "Allclean"
    allclean.write_text("\n".join(clean) + "\n")
    allclean.chmod(0o755)
