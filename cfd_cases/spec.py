"""What defines a uniform-flow wind-tunnel case of a drag inducer.

The tunnel and the physics follow the published case (spec, cfd.md): a
rectangular tunnel with side walls 150 mm from the body, inlet 100 mm
upstream and outlet 200 mm downstream, air at 16 m/s, steady RANS.

Every preset solves k-omega SST with Spalding's wall law on the body's
first cell (valid from the viscous sublayer to the log layer, so at any
y+): of the set-ups run on the same ``ci`` meshes of the two validation
bodies (docs/cfd-validation.md), it is the one whose larger gap to the
wind tunnel is the smallest: hemisphere cup 1.4681 against 1.42 (+3.4 %),
2 x 2 cm plate 1.2592 against 1.17 to 1.20 (4.9 % above the range).  With
three near-wall layers SST read the plate 7.3 % above the range; realizable
k-epsilon with wall functions, the earlier default, read the cup 7.4 % low
(the plate inside 0.4 % of 1.17).  ``turbulence_model`` still selects the
realizable, standard or RNG k-epsilon model, and ``wall_layers`` adds
near-wall layers to SST (a k-epsilon model takes none: its wall functions
assume the first cell in the log layer).  Cells are sized
relative to the body's reference length D, which the mesh study behind the
presets showed to matter: the same absolute sizes gave a 2 x 2 cm plate 9 %
more drag than sizes relative to its own width.

Cell sizes are a base cell of D / ``base_cells_per_length`` refined
``surface_level`` times at the body and ``wake_level`` times in a box round
body and wake (each level halves the cell), so the body cells are
D / (base * 2^surface_level).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace

from cfd_cases.stopping import RESIDUAL_CEILING
from cfd_cases.symmetry import SYMMETRY_SETTINGS
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.errors import InvalidDesign
from geomtools.validate import require_count, require_positive

#: Air of the published study.
NU_AIR_M2_PER_S = 1.5e-5


#: RAS models of OpenFOAM v1912 a case may use: the k-epsilon family (wall
#: functions of the log layer: nutkWallFunction, epsilonWallFunction) and
#: k-omega SST (omegaWallFunction and Spalding's law, nutUSpaldingWallFunction,
#: which holds from the viscous sublayer to the log layer, so near-wall layers
#: of any y+ may be added).
TURBULENCE_MODELS = ("realizableKE", "kEpsilon", "RNGkEpsilon", "kOmegaSST")
#: Models that solve for omega rather than epsilon.
OMEGA_MODELS = ("kOmegaSST",)

#: Solvers: the steady SIMPLE solver, or the transient PIMPLE one run at a
#: fixed time step (``courant``) for ``max_iterations`` steps, its C_d averaged
#: over the last ``cd_window`` steps.
SOLVERS = ("simpleFoam", "pimpleFoam")
#: Peak speed round a bluff body relative to the inlet speed, used to size a
#: transient time step from the Courant number (a cup's rim sees about 1.6 U).
PEAK_SPEED_RATIO = 2.0


#: The range of every number of a preset, ends included (floats must also be
#: positive).  Refinement levels past 7 at the body or 6 in the wake are
#: beyond what a desktop meshes; the stopping rule's window needs three
#: values at least (a line through two has no scatter to judge it by);
#: clearances and the wake box are bounded only against typing errors (the
#: tunnel's cell count is checked when a case is written).
SETTING_RANGES = {
    "base_cells_per_length": (0.25, 64.0),
    "surface_level": (0, 7),
    "wake_level": (0, 6),
    "max_iterations": (1, 100_000),
    "cd_window": (3, 10_000),
    "cd_tolerance": (1e-15, 1.0),
    "cd_rule_start": (0, 100_000),
    "residual_ceiling": (1e-15, 1.0),
    "wake_upstream": (0.0, 50.0),
    "wake_downstream": (0.0, 50.0),
    "wake_half_width": (0.0, 50.0),
    "side_clearance_m": (0.0, 10.0),
    "upstream_m": (0.0, 10.0),
    "downstream_m": (0.0, 10.0),
    "turbulence_intensity": (0.0, 1.0),
    "viscosity_ratio": (0.0, 1e5),
    "cells_between_levels": (1, 10),
    "relaxation_u": (0.0, 2.0),
    "relaxation_turbulence": (0.0, 2.0),
    "wall_layers": (0, 10),
    "courant": (0.0, 20.0),
}

#: Settings whose upper end is excluded: a relaxation factor of 2 or more
#: reverses the correction instead of damping it.
_BELOW_HIGH = ("relaxation_u", "relaxation_turbulence")

#: Cores a case may run on: the limit of its decomposition.
N_PROCS_RANGE = (1, 256)

#: Inlet speeds a case may have, m/s: above about 100 m/s (Mach 0.3) air is
#: no longer incompressible, and below 0.1 m/s the flow round a centimetre
#: body is laminar, outside the k-epsilon model's range.
SPEED_RANGE_M_PER_S = (0.1, 100.0)


@dataclass(frozen=True)
class MeshPreset:
    """Mesh and stopping settings; every number can be overridden by name."""

    #: Base (blockMesh) cells per reference length D.
    base_cells_per_length: float
    #: Refinement levels at the body surface (and its feature edges) and in the wake box.
    surface_level: int
    wake_level: int
    #: Iteration cap of the solver (time steps of the transient one).
    max_iterations: int = 1000
    #: Stopping rule (:mod:`cfd_cases.stopping`, applied by the runner): C_d
    #: has settled when, over the last ``cd_window`` iterations (time steps),
    #: its least-squares drift across the window plus two standard errors of
    #: that drift is at most ``cd_tolerance`` of |mean C_d|: 1e-3 is 0.1 % of
    #: C_d across the window.  ``cd_tolerance`` is relative since this rule
    #: came in; cases written before it held an absolute bound on v1912's
    #: runTimeControl ``average`` condition, |window mean - current C_d|
    #: (2e-4), which a settled C_d that wiggles by more never meets (the
    #: plate's ``ci`` case ran to its cap with a window std of 0.00015 on
    #: 1.166).  Their records still read, the number taken as relative.
    cd_window: int = 50
    cd_tolerance: float = 1e-3
    #: The rule looks only from this iteration on (its first window ends at
    #: ``cd_rule_start + cd_window``): earlier, while the flow sets up, C_d
    #: can turn through a flat stretch that a window would call settled.
    cd_rule_start: int = 200
    #: The rule is met only while the latest initial residual of every solved
    #: field is at most this (:data:`cfd_cases.stopping.RESIDUAL_CEILING`,
    #: measured on the ``ci`` cases).
    residual_ceiling: float = RESIDUAL_CEILING
    #: Wake box: from ``wake_upstream`` D before the body to ``wake_downstream``
    #: D behind it, ``wake_half_width`` D to each side of its centre.
    wake_upstream: float = 0.4
    wake_downstream: float = 3.0
    wake_half_width: float = 0.8
    #: Tunnel clearances, metres (absolute, as published).
    side_clearance_m: float = 0.150
    upstream_m: float = 0.100
    downstream_m: float = 0.200
    #: Inlet turbulence: intensity and eddy-viscosity ratio nu_t / nu.
    turbulence_intensity: float = 0.01
    viscosity_ratio: float = 10.0
    #: Buffer cells between refinement levels (snappyHexMesh).
    cells_between_levels: int = 2
    #: The RAS model (:data:`TURBULENCE_MODELS`); every preset sets kOmegaSST.
    turbulence_model: str = "realizableKE"
    #: SIMPLEC under-relaxation of the U and of the k and epsilon equations,
    #: below 2; values above 1 over-relax and, as a rule, diverge.
    relaxation_u: float = 0.9
    relaxation_turbulence: float = 0.7
    #: Near-wall cell layers snappyHexMesh adds on the body (0: none); only with
    #: k-omega SST, whose wall treatment holds at any y+.
    wall_layers: int = 0
    #: The solver (:data:`SOLVERS`).
    solver: str = "simpleFoam"
    #: Courant number of the transient solver's fixed time step, on the
    #: smallest cell at :data:`PEAK_SPEED_RATIO` times the inlet speed.
    courant: float = 1.0
    #: ``auto``: cut the tunnel at the body's mirror planes through the flow
    #: axis (:mod:`cfd_cases.symmetry`); ``off``: the whole tunnel.
    symmetry: str = "off"

    def __post_init__(self):
        for item in fields(self):
            value = getattr(self, item.name)
            if item.type in ("str", str):
                continue
            low, high = SETTING_RANGES[item.name]
            if item.type in ("int", int):
                require_count(item.name, value, item.name, low, high)
            else:
                require_positive(item.name, value, item.name)
                if item.name in _BELOW_HIGH and not value < high:
                    raise InvalidDesign(item.name, f"{item.name} must be below {high:g} (above 1 it over-relaxes "
                                                   f"and, as a rule, diverges), got {value!r}")
                if not low <= value <= high:
                    raise InvalidDesign(item.name, f"{item.name} must be from {low:g} to {high:g}, got {value!r}")
        if not isinstance(self.turbulence_model, str) or self.turbulence_model not in TURBULENCE_MODELS:
            raise InvalidDesign("turbulence_model", f"unknown turbulence model {self.turbulence_model!r}; "
                                f"choose one of {', '.join(TURBULENCE_MODELS)}")
        if not isinstance(self.solver, str) or self.solver not in SOLVERS:
            raise InvalidDesign("solver", f"unknown solver {self.solver!r}; choose one of {', '.join(SOLVERS)}")
        if not isinstance(self.symmetry, str) or self.symmetry not in SYMMETRY_SETTINGS:
            raise InvalidDesign("symmetry", f"symmetry must be one of {', '.join(SYMMETRY_SETTINGS)}, "
                                f"got {self.symmetry!r}")
        if self.wall_layers and self.turbulence_model not in OMEGA_MODELS:
            raise InvalidDesign("wall_layers", f"wall_layers {self.wall_layers} needs a wall treatment valid at "
                                f"any y+: use turbulence_model kOmegaSST (the {self.turbulence_model} wall "
                                "functions assume the first cell in the log layer)")
        if self.max_iterations <= self.cd_rule_start + self.cd_window:
            raise InvalidDesign("max_iterations", f"max_iterations {self.max_iterations} must exceed the "
                                f"stopping rule's start {self.cd_rule_start} plus its window {self.cd_window}")

    def cell_sizes(self, ref_length_m: float) -> dict:
        """Base, surface and wake cell sizes for a body of reference length D, metres."""
        base = ref_length_m / self.base_cells_per_length
        return {"base_cell_m": base, "surface_cell_m": base / 2 ** self.surface_level,
                "wake_cell_m": base / 2 ** self.wake_level}

    @property
    def transient(self) -> bool:
        return self.solver == "pimpleFoam"

    def time_step_s(self, ref_length_m: float, speed_m_per_s: float) -> float | None:
        """The transient solver's fixed time step (None for the steady solver).

        ``courant`` times the smallest cell over :data:`PEAK_SPEED_RATIO` times
        the inlet speed.
        """
        if not self.transient:
            return None
        sizes = self.cell_sizes(ref_length_m)
        smallest = min(sizes["surface_cell_m"], sizes["wake_cell_m"])
        return self.courant * smallest / (PEAK_SPEED_RATIO * speed_m_per_s)

    def refined(self, factor: float) -> "MeshPreset":
        """The same preset with every cell ``factor`` times smaller (for a mesh study).

        Raises
        ------
        InvalidDesign
            On ``base_cells_per_length`` when the result leaves its range.
        """
        return replace(self, base_cells_per_length=self.base_cells_per_length * factor)


#: ``ci``: D/2 base cells, D/16 at the body and in the wake: about 15 k
#: cells for the hemisphere's quarter tunnel.  ``standard``: D/4 base, D/32
#: at the body and in the wake.  ``accurate``: D/4 base, D/32 at the body,
#: D/64 in the wake (the wake matters more than the body surface).
#:
#: Every preset cuts the tunnel at the body's mirror planes (``symmetry
#: auto``) and solves k-omega SST on Spalding's wall law (module notes: the
#: set-up nearest the wind tunnel on both validation bodies).
PRESETS = {
    "ci": MeshPreset(base_cells_per_length=2.0, surface_level=3, wake_level=3, max_iterations=600,
                     symmetry="auto", turbulence_model="kOmegaSST"),
    "standard": MeshPreset(base_cells_per_length=4.0, surface_level=3, wake_level=3, max_iterations=1000,
                           symmetry="auto", turbulence_model="kOmegaSST"),
    "accurate": MeshPreset(base_cells_per_length=4.0, surface_level=3, wake_level=4, max_iterations=1500,
                           symmetry="auto", turbulence_model="kOmegaSST"),
}


def parse_setting(name: str, text: str):
    """The value of setting ``name`` typed as text (``--set NAME=TEXT``), as its field's type.

    Whole-number settings take ``300`` or ``3e2``; the others any finite
    number; ``turbulence_model`` the text itself.  Ranges are checked by
    :class:`MeshPreset`.

    Raises
    ------
    InvalidDesign
        On field ``name``: an unknown setting, or text that is not a number
        of the setting's kind.
    """
    kinds = {item.name: item.type for item in fields(MeshPreset)}
    if name not in kinds:
        raise InvalidDesign(name, f"preset has no setting {name!r}; settings: {', '.join(sorted(kinds))}")
    kind = kinds[name]
    text = text.strip()
    if kind in ("str", str):
        return text
    whole = kind in ("int", int)
    try:
        number = float(text)
    except ValueError:
        number = math.nan
    if not math.isfinite(number) or (whole and not number.is_integer()):
        raise InvalidDesign(name, f"{name} must be {'a whole' if whole else 'a finite'} number, got {text!r}")
    return int(number) if whole else number


def preset(name: str, **overrides) -> MeshPreset:
    """A named preset with some numbers overridden (``preset("ci", max_iterations=300)``)."""
    if name not in PRESETS:
        raise InvalidDesign("preset", f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    known = {item.name for item in fields(MeshPreset)}
    for key in overrides:
        if key not in known:
            raise InvalidDesign(key, f"preset has no setting {key!r}; settings: {', '.join(sorted(known))}")
    model = overrides.get("turbulence_model")
    if isinstance(model, str) and model not in OMEGA_MODELS and "wall_layers" not in overrides:
        # The preset's layers go with its model: a k-epsilon model's wall
        # functions want the first cell in the log layer.
        overrides = {**overrides, "wall_layers": 0}
    return replace(PRESETS[name], **overrides)


def is_case_name(text) -> bool:
    """Whether ``text`` can name a case: a non-empty string of letters, digits and ``._-``."""
    return isinstance(text, str) and bool(text) and all(c.isalnum() or c in "._-" for c in text)


@dataclass(frozen=True)
class CfdCaseSpec:
    """One case: a closed body (metres, flow along +z into its open side) in the tunnel.

    Parameters
    ----------
    name : str
        Case name (letters, digits, ``._-``).
    frontal_area_m2 : float
        Reference area of C_d (the DI's frontal area).
    ref_length_m : float
        Reference length D: cell sizes and lRef.
    speed_m_per_s : float
        Inlet speed.
    mesh : MeshPreset
    preset_name : str
        Name of the preset ``mesh`` came from (recorded).
    n_procs : int
        Cores of the solver run (hierarchical decomposition).
    design : dict
        The design record the body came from, if any (recorded in case.json).
    """

    name: str
    frontal_area_m2: float
    ref_length_m: float
    speed_m_per_s: float = 16.0
    mesh: MeshPreset = field(default_factory=lambda: PRESETS["ci"])
    preset_name: str = "ci"
    n_procs: int = 1
    design: dict | None = None

    def __post_init__(self):
        if not is_case_name(self.name):
            raise InvalidDesign("name", f"case name {self.name!r} may hold only letters, digits and ._-")
        require_positive("frontal_area_m2", self.frontal_area_m2, "frontal area", "m^2")
        require_positive("ref_length_m", self.ref_length_m, "reference length", "m")
        require_positive("speed_m_per_s", self.speed_m_per_s, "flow speed", "m/s")
        low, high = SPEED_RANGE_M_PER_S
        if not low <= self.speed_m_per_s <= high:
            raise InvalidDesign("speed_m_per_s", f"flow speed must be from {low:g} to {high:g} m/s (incompressible "
                                f"and turbulent round a small body), got {self.speed_m_per_s:g} m/s")
        require_count("n_procs", self.n_procs, "core count", *N_PROCS_RANGE)

    @property
    def inlet_k_m2_per_s2(self) -> float:
        """k = 1.5 (I U)^2."""
        return 1.5 * (self.mesh.turbulence_intensity * self.speed_m_per_s) ** 2

    @property
    def inlet_epsilon_m2_per_s3(self) -> float:
        """epsilon = C_mu k^2 / nu_t with nu_t = ratio * nu, C_mu = 0.09."""
        return 0.09 * self.inlet_k_m2_per_s2 ** 2 / (self.mesh.viscosity_ratio * NU_AIR_M2_PER_S)

    @property
    def reynolds_number(self) -> float:
        return self.speed_m_per_s * self.ref_length_m / NU_AIR_M2_PER_S

    def to_record(self) -> dict:
        return {"name": self.name, "frontal_area_m2": self.frontal_area_m2, "ref_length_m": self.ref_length_m,
                "speed_m_per_s": self.speed_m_per_s, "preset": self.preset_name, "mesh": asdict(self.mesh),
                "n_procs": self.n_procs, "rho_kg_per_m3": RHO_AIR_KG_PER_M3, "nu_m2_per_s": NU_AIR_M2_PER_S,
                "inlet_k_m2_per_s2": self.inlet_k_m2_per_s2,
                "inlet_epsilon_m2_per_s3": self.inlet_epsilon_m2_per_s3,
                "reynolds_number": self.reynolds_number,
                "cell_sizes": self.mesh.cell_sizes(self.ref_length_m),
                "time_step_s": self.time_step_s}

    @property
    def time_step_s(self) -> float | None:
        """The transient solver's time step (None for the steady solver)."""
        return self.mesh.time_step_s(self.ref_length_m, self.speed_m_per_s)

    @property
    def inlet_omega_per_s(self) -> float:
        """omega = epsilon / (C_mu k), the same inlet turbulence as epsilon."""
        return self.inlet_epsilon_m2_per_s3 / (0.09 * self.inlet_k_m2_per_s2)


def decomposition(n_procs: int) -> tuple[int, int, int]:
    """Hierarchical split (nx, ny, nz) of ``n_procs``, most cuts along the flow (z)."""
    factors = []
    rest = n_procs
    for p in range(2, n_procs + 1):
        while rest % p == 0:
            factors.append(p)
            rest //= p
    split = [1, 1, 1]
    for p in sorted(factors, reverse=True):
        smallest = min(range(3), key=lambda i: (split[i], -i))
        split[smallest] *= p
    return split[0], split[1], split[2]


#: Numerical uncertainty of a C_d computed on each preset's mesh, as a
#: fraction of C_d: the band a case carries when no mesh study of its own
#: gives it a grid convergence index (:func:`cfd_cases.results.case_result`).
#: Measured by ``python benchmarks/cfd_candidates.py --symmetry auto`` (see
#: docs/cfd-validation.md) for the presets' set-up (k-omega SST, Spalding's
#: law): the studies' levels are D/2.6, D/2 (the ci mesh) and D/1.54 base
#: cells, and a level's band is the safety factor 1.25 times its distance
#: from the Richardson extrapolate where the study converged monotonically
#: (hemisphere cup: 1.4635 against 1.5172, 4.42 % for ci; 1.98 % for
#: D/1.54), and 1.25 times half the range of the three levels where it
#: oscillated (plate: 1.2162, 1.1908, 1.2327, so 2.20 % of the ci level and
#: 2.15 % of the finest; that study meshed the plate turned by a fitted
#: 2e-6 degrees, before the mirror-plane search kept it square, and was not
#: run again).  ``ci`` takes the larger of its two; ``standard`` and
#: ``accurate`` are finer than any level measured and take the finest
#: level's larger band, 2.15 %, not a band of their own.
PRESET_CD_UNCERTAINTY = {
    "ci": 0.044,
    "standard": 0.022,
    "accurate": 0.022,
}

#: Error of each set-up's C_d against the wind tunnel on the validation
#: bodies, as a fraction of C_d, at the ``ci`` sizes: the larger of the
#: hemisphere cup's gap to its 1.42 and the 2 x 2 cm plate's gap to the
#: nearer end of its 1.17 to 1.20.  Keyed by model and whether near-wall
#: layers are added.  Measured on this code's ci meshes, serial, v1912 (see
#: docs/cfd-validation.md): k-omega SST on Spalding's law, cup 1.4681
#: (+3.4 %), plate 1.2592 (+4.9 %); with three layers, cup 1.4660 (+3.2 %),
#: plate 1.2873 (+7.3 %); realizable k-epsilon, cup 1.3150 (-7.4 %), plate
#: 1.1653 (-0.4 %).  The presets were chosen by this figure, so on these two
#: bodies it is no independent test; it is the model's part of every C_d and
#: torque uncertainty.  The standard and RNG k-epsilon models were not
#: measured.
MODEL_CD_ERROR = {
    ("kOmegaSST", False): 0.049,
    ("kOmegaSST", True): 0.073,
    ("realizableKE", False): 0.074,
}


def model_cd_error(mesh: "MeshPreset", layers: bool | None = None) -> float | None:
    """The measured error of ``mesh``'s set-up on the validation bodies
    (:data:`MODEL_CD_ERROR`), or None when it was not measured; ``layers``
    says whether the case has wall layers when it is not ``mesh``'s own
    count (a rotor case adds none)."""
    return MODEL_CD_ERROR.get((mesh.turbulence_model, mesh.wall_layers > 0 if layers is None else layers))


def model_error_text(mesh: "MeshPreset", layers: bool | None = None) -> str:
    """How an uncertainty's source names the model's part."""
    has_layers = mesh.wall_layers > 0 if layers is None else layers
    shown = f"{mesh.wall_layers} wall layers" if has_layers else "no wall layers"
    error = model_cd_error(mesh, layers)
    if error is None:
        return f"model {mesh.turbulence_model} ({shown}): its error is not measured and not included"
    return f"model {mesh.turbulence_model} ({shown}) {error:.1%} on the validation bodies"


def preset_cd_uncertainty(name: str) -> float:
    """The relative C_d uncertainty of preset ``name`` (0.05 is 5 % of C_d).

    Raises
    ------
    InvalidDesign
        On field ``preset``: a name that is not a preset, or a preset with
        no measured band in :data:`PRESET_CD_UNCERTAINTY`.
    """
    if name not in PRESETS:
        raise InvalidDesign("preset", f"unknown preset {name!r}; choose one of {', '.join(PRESETS)}")
    if name not in PRESET_CD_UNCERTAINTY:
        raise InvalidDesign("preset", f"preset {name!r} has no measured C_d uncertainty; presets with one: "
                                      f"{', '.join(PRESET_CD_UNCERTAINTY)}")
    return PRESET_CD_UNCERTAINTY[name]
