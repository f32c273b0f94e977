"""A laminar Taylor-Couette case: the exact check of the rotating-frame set-up.

An inner cylinder of radius R1 spins at omega inside a fixed outer one of
radius R2; between them the steady laminar flow is u_theta = A r + B / r and
the torque on a length L of the inner cylinder is

    T = 4 pi mu L omega R1^2 R2^2 / (R2^2 - R1^2)

(spec, cfd.md).  The case is the rotor cases' machinery on a geometry with a
known answer: the same MRF zone (cell zone ``rotor``, here the cells inside
radius ``zone_radius_m``, so the zone's edge lies in the fluid as it does
round a tail), the inner wall turning with the zone, the same ``forces``
function object with ``CofR`` on the axis, the same runner and read-back.
The annulus is a plane mesh one cell thick (``empty`` front and back), the
axis along z through the origin.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

from cfd_cases.case_files import (case_record, claim_case_folder, solve_steps, write_block_mesh,
                                  write_decomposition, write_dictionary, write_fields, write_physics, write_scripts)
from cfd_cases.records import CASE_FILE, ROTOR_KIND, ROTOR_SCHEMA
from cfd_cases.rotor import ZONE, write_mrf_properties, write_rotor_control, write_rotor_relaxation, write_zone_set
from cfd_cases.spec import MeshPreset, RHO_AIR_KG_PER_M3
from cfd_cases.writer import CASE_FOLDER, FORCES, RESIDUALS, WRITTEN
from geomtools.errors import InvalidDesign
from geomtools.outdir import remove_stale
from geomtools.records import write_record
from geomtools.validate import require_count, require_positive

__all__ = ["CouetteSpec", "couette_steps", "couette_torque_Nm", "write_couette_case"]

#: The inner wall's patch; the case's one rotor part is ``inner``.
INNER = f"{ZONE}_inner"


def couette_torque_Nm(mu_Pa_s: float, length_m: float, omega_rad_per_s: float, r_inner_m: float,
                      r_outer_m: float) -> float:
    """The exact laminar torque on the inner cylinder, opposing its spin (positive)."""
    return (4 * math.pi * mu_Pa_s * length_m * abs(omega_rad_per_s) * r_inner_m ** 2 * r_outer_m ** 2
            / (r_outer_m ** 2 - r_inner_m ** 2))


def couette_steps(n_procs: int) -> list[tuple[str, list[str]]]:
    return [("blockMesh", ["blockMesh"]), ("topoSet", ["topoSet"]), ("checkMesh", ["checkMesh"]),
            *solve_steps(n_procs, "simpleFoam")]


@dataclass(frozen=True)
class CouetteSpec:
    """A Taylor-Couette case; the default is the suite's (Re = omega R1 (R2 - R1) / nu = 6.7).

    ``nu_m2_per_s`` is the kinematic viscosity (``mu = rho nu`` with the
    forces' rho of 1.225 kg/m^3); ``radial_cells`` and ``cells_round`` the
    mesh across the gap and round the annulus.
    """

    name: str = "couette"
    r_inner_m: float = 0.01
    r_outer_m: float = 0.02
    length_m: float = 0.002
    omega_rad_per_s: float = 1.0
    nu_m2_per_s: float = 1.5e-5
    zone_radius_m: float = 0.015
    radial_cells: int = 24
    cells_round: int = 160
    max_iterations: int = 2000
    window: int = 50
    tolerance: float = 1e-4
    rule_start: int = 100

    def __post_init__(self):
        for name in ("r_inner_m", "r_outer_m", "length_m", "nu_m2_per_s", "zone_radius_m", "tolerance"):
            require_positive(name, getattr(self, name), name.replace("_", " "))
        if not self.r_inner_m < self.zone_radius_m < self.r_outer_m:
            raise InvalidDesign("zone_radius_m", f"the zone's radius {self.zone_radius_m:g} m must lie between "
                                f"R1 {self.r_inner_m:g} m and R2 {self.r_outer_m:g} m")
        if not math.isfinite(self.omega_rad_per_s) or self.omega_rad_per_s == 0:
            raise InvalidDesign("omega", f"omega must be finite and non-zero, got {self.omega_rad_per_s!r}")
        require_count("radial_cells", self.radial_cells, "cells across the gap", 4, 1000)
        if self.cells_round % 4:
            raise InvalidDesign("cells_round", f"cells round the annulus must be a multiple of 4, got "
                                f"{self.cells_round}")
        require_count("cells_round", self.cells_round, "cells round the annulus", 16, 10000)

    @property
    def mesh(self) -> MeshPreset:
        """The stopping settings in the form the runner reads (the sizes are unused)."""
        return MeshPreset(base_cells_per_length=1.0, surface_level=0, wake_level=0,
                          max_iterations=self.max_iterations, cd_window=self.window, cd_tolerance=self.tolerance,
                          cd_rule_start=self.rule_start)

    @property
    def expected_torque_Nm(self) -> float:
        return couette_torque_Nm(RHO_AIR_KG_PER_M3 * self.nu_m2_per_s, self.length_m, self.omega_rad_per_s,
                                 self.r_inner_m, self.r_outer_m)


def write_couette_case(spec: CouetteSpec, out_dir, overwrite: bool = False) -> Path:
    """Write the Taylor-Couette case of ``spec`` into ``out_dir`` (the output-folder rule of the writer)."""
    case = claim_case_folder(out_dir, CASE_FOLDER, overwrite, ("0", "constant", "system"))
    steps = couette_steps(1)
    _write_block_mesh(case, spec)
    write_zone_set(case, (0.0, 0.0, -spec.length_m), (0.0, 0.0, 2 * spec.length_m), spec.zone_radius_m)
    write_physics(case, spec.nu_m2_per_s, None)
    _write_numerics(case)
    write_rotor_relaxation(case, None)
    write_mrf_properties(case, spec.omega_rad_per_s, (0.0, 0.0, 1.0))
    write_rotor_control(case, "simpleFoam", spec.max_iterations, [INNER], {"inner": [INNER]}, ["p", "U"],
                        y_plus=False)
    write_decomposition(case, 1)
    _write_fields(case)
    write_scripts(case, steps, "annulus mesh, rotating zone, mesh check, solver")
    record = case_record(ROTOR_KIND, {
        "inputs": {"name": spec.name, "couette": asdict(spec), "mesh": asdict(spec.mesh), "preset": "couette",
                   "n_procs": 1, "rho_kg_per_m3": RHO_AIR_KG_PER_M3, "nu_m2_per_s": spec.nu_m2_per_s},
        "design": None,
        "rotor": {"origin_m": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "axis_name": "z",
                  "omega_rad_per_s": float(spec.omega_rad_per_s), "tip_radius_m": spec.r_inner_m,
                  "zone": {"radius_m": spec.zone_radius_m, "cell_zone": ZONE},
                  "parts": {"inner": {"patch": INNER, "forces": f"{FORCES}_inner"}},
                  "stationary": {"outer": {"patch": "outer"}}, "di_centres_m": [],
                  "expected_torque_Nm": spec.expected_torque_Nm,
                  "expected_torque_formula": "4 pi mu L omega R1^2 R2^2 / (R2^2 - R1^2)"},
        "patches": {INNER: "inner cylinder, turning with the zone", "outer": "fixed outer cylinder",
                    "frontAndBack": "empty (plane flow)"},
        "function_objects": {"forces": FORCES, "parts": {"inner": f"{FORCES}_inner"}, "residuals": RESIDUALS},
        "steps": [[name, cmd] for name, cmd in steps],
    })
    remove_stale(case, CASE_FOLDER, WRITTEN)
    write_record(case / CASE_FILE, ROTOR_SCHEMA, record)
    return case


def _write_block_mesh(case: Path, spec: CouetteSpec) -> None:
    """Four quarter-annulus blocks with arc edges; x radial, y round, z through the thickness."""
    r1, r2, L = spec.r_inner_m, spec.r_outer_m, spec.length_m
    angles = [0.5 * math.pi * k for k in range(4)]
    vertices = []
    for z in (0.0, L):
        vertices += [[r1 * math.cos(a), r1 * math.sin(a), z] for a in angles]
        vertices += [[r2 * math.cos(a), r2 * math.sin(a), z] for a in angles]

    def i(k, top=False):
        return (k % 4) + (8 if top else 0)

    def o(k, top=False):
        return 4 + (k % 4) + (8 if top else 0)

    blocks, edges, inner, outer, ends = [], [], [], [], []
    for k in range(4):
        blocks += ["hex", [i(k), o(k), o(k + 1), i(k + 1), i(k, True), o(k, True), o(k + 1, True), i(k + 1, True)],
                   [spec.radial_cells, spec.cells_round // 4, 1], "simpleGrading", [1, 1, 1]]
        mid = angles[k] + 0.25 * math.pi
        for top in (False, True):
            z = L if top else 0.0
            edges += ["arc", i(k, top), i(k + 1, top), [r1 * math.cos(mid), r1 * math.sin(mid), z]]
            edges += ["arc", o(k, top), o(k + 1, top), [r2 * math.cos(mid), r2 * math.sin(mid), z]]
        inner.append([i(k), i(k, True), i(k + 1, True), i(k + 1)])
        outer.append([o(k), o(k + 1), o(k + 1, True), o(k, True)])
        ends.append([i(k), i(k + 1), o(k + 1), o(k)])
        ends.append([i(k, True), o(k, True), o(k + 1, True), i(k + 1, True)])
    write_block_mesh(case, vertices, blocks, [(INNER, {"type": "wall", "faces": inner}),
                                              ("outer", {"type": "wall", "faces": outer}),
                                              ("frontAndBack", {"type": "empty", "faces": ends})], edges)


def _write_numerics(case: Path) -> None:
    """fvSchemes and fvSolution of the laminar annulus (second-order, tight tolerances)."""
    write_dictionary(case / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "steadyState"},
        "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": {"default": "none", "div(phi,U)": ("bounded", "Gauss", "linear"),
                       "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear")},
        "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": "corrected"}})
    write_dictionary(case / "system" / "fvSolution", {
        "solvers": {"p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-9, "relTol": 0.01},
                    "U": {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-10,
                          "relTol": 0.05}},
        "SIMPLE": {"nNonOrthogonalCorrectors": 0, "pRefCell": 0, "pRefValue": 0.0,
                   "residualControl": {"p": 1e-7, "U": 1e-8}}})


def _write_fields(case: Path) -> None:
    fields = {
        "U": ("volVectorField", [0, 1, -1, 0, 0, 0, 0], [0.0, 0.0, 0.0],
              {INNER: {"type": "fixedValue", "value": [0.0, 0.0, 0.0]}, "outer": {"type": "noSlip"},
               "frontAndBack": {"type": "empty"}}),
        "p": ("volScalarField", [0, 2, -2, 0, 0, 0, 0], 0.0,
              {INNER: {"type": "zeroGradient"}, "outer": {"type": "zeroGradient"},
               "frontAndBack": {"type": "empty"}}),
    }
    write_fields(case, fields)
