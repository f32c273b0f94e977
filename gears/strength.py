"""Root bending strength of a built pair's teeth along its turn.

At every driving angle ``theta`` of the meshing check's working range the
tangential load at the pitch point is ``F_t = T(theta) / r1(theta)``, the
same on both gears.  On each gear the one tooth whose centre lies within
half a pitch (along its pitch curve) of the pitch point carries the whole
load at its tip, Lewis' worst case, and its root stress is

    sigma = K_f F_t / (b m Y) * r cos(alpha) / d_L,

``Y``, ``K_f`` and ``d_L`` from :mod:`gears.toothform`, ``b`` the face
width, ``r`` the gear's pitch radius at the pitch point.  Each tooth is
loaded on the flank on its counter-clockwise side (in its gear's frame), on
both gears.

The allowable stress is the material's bending strength
(:attr:`geomtools.materials.Material.bending_strength_Pa`), times its
:attr:`~geomtools.materials.Material.layer_knockdown` for a gear printed
standing on its edge (``layers="edge"``: some roots are loaded across the
layers, and every tooth is loaded in turn); lying flat (``"flat"``) every
root stress runs along the layers.  The derivation is in
``docs/gear_strength.md``.
"""

from __future__ import annotations

import enum
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gears.teeth import ToothedProfile
from gears.toothcheck import arc_offset
from gears.toothform import STRENGTH_TOL, ToothForm, cached_tooth_forms
from geomtools.errors import InfeasibleDesign, InvalidDesign
from geomtools.materials import MATERIALS, Material, get_material
from geomtools.validate import require_finite, require_positive

__all__ = ["PrintLayers", "SpringTorque", "StrengthReport", "ToothStrength", "pair_strength",
           "print_layers", "spring_torque", "strength_plot"]


class PrintLayers(enum.StrEnum):
    """How a gear lies on the print bed (module notes)."""

    #: Lying flat, axis vertical: root stress along the layers.
    FLAT = "flat"
    #: Standing on its edge, axis horizontal: root stress across the layers.
    EDGE = "edge"


def print_layers(layers) -> PrintLayers:
    """``layers`` as a :class:`PrintLayers`.

    Raises
    ------
    InvalidDesign
        On ``layers`` for a value that names none.
    """
    try:
        return PrintLayers(layers)
    except ValueError:
        raise InvalidDesign("layers", f"layers must be one of {', '.join(PrintLayers)}, got "
                                      f"{layers!r}") from None



@dataclass(frozen=True)
class SpringTorque:
    """A torsion spring unwinding linearly over the driving turn, as a torque of the angle.

    ``T(theta) = T_full (1 - (theta - start) / turn)`` for ``theta`` in
    ``[start, start + turn]``; ``T_full`` before the start and 0 after the
    end (the spring is at full charge, then spent).
    """

    full_torque_N_m: float
    start_rad: float
    turn_rad: float

    def __call__(self, theta_rad):
        share = (np.asarray(theta_rad, float) - self.start_rad) / self.turn_rad
        return self.full_torque_N_m * (1.0 - np.clip(share, 0.0, 1.0))

    @property
    def energy_J(self) -> float:
        """Energy the spring gives over the turn, ``T_full turn / 2``, J."""
        return self.full_torque_N_m * self.turn_rad / 2.0

    def to_record(self) -> dict:
        return {"kind": "spring", "full_torque_N_m": self.full_torque_N_m,
                "start_rad": self.start_rad, "turn_rad": self.turn_rad, "energy_J": self.energy_J}


def spring_torque(requirements, turn_rad: float, start_rad: float = 0.0) -> SpringTorque:
    """The spring of a jump, unwinding linearly over the driving turn.

    The spring stores the jump's energy ``E = m g h`` (``= k x_max^2 / 2``)
    and gives it up while the driving gear turns through ``turn_rad``, its
    torque falling linearly to zero (the unwinding of ``torque.png``), so
    ``E = T_full turn / 2`` and ``T_full = 2 E / turn``: 0.312 N m for the
    published 100 g, 1 m jump over one turn.

    Parameters
    ----------
    requirements : gears.requirements.JumpRequirements
    turn_rad : float, rad
        Driving turn over which the spring unwinds.
    start_rad : float, rad
        Driving angle at which it starts.

    Raises
    ------
    InvalidDesign
        On ``turn_rad`` unless positive and finite, on ``start_rad`` unless finite.
    """
    turn = require_positive("turn_rad", turn_rad, "driving turn", "rad")
    start = require_finite("start_rad", start_rad, "start angle")
    energy = requirements.body_mass_kg * requirements.g * requirements.jump_height_m
    return SpringTorque(full_torque_N_m=2.0 * energy / turn, start_rad=start, turn_rad=turn)


def _torque_of(torque) -> tuple[Callable, dict]:
    if isinstance(torque, numbers.Real) and not isinstance(torque, bool):
        value = require_positive("torque_N_m", torque, "driving torque", "N m")
        return (lambda theta: np.full(np.shape(theta), value)), {"kind": "constant",
                                                                 "torque_N_m": value}
    if isinstance(torque, SpringTorque):
        return torque, torque.to_record()
    if callable(torque):
        return torque, {"kind": "function"}
    raise InvalidDesign("torque_N_m", f"the torque must be a number of N m or a function of the "
                                      f"driving angle, got {type(torque).__name__}")


@dataclass(frozen=True)
class ToothStrength:
    """One tooth's worst root stress over the turn (SI units).

    ``max_stress_Pa`` is 0 and ``theta_at_max_rad`` and ``safety_factor``
    None for a tooth that never carries the load in the working range.
    """

    gear: str
    index: int
    form: ToothForm
    max_stress_Pa: float
    theta_at_max_rad: float | None
    safety_factor: float | None

    @property
    def form_factor(self) -> float:
        return self.form.form_factor

    @property
    def stress_factor(self) -> float:
        return self.form.stress_factor

    def to_record(self) -> dict:
        return {"gear": self.gear, "index": self.index, "form_factor": self.form.form_factor,
                "stress_factor": self.form.stress_factor, "max_stress_Pa": self.max_stress_Pa,
                "theta_at_max_rad": self.theta_at_max_rad, "safety_factor": self.safety_factor,
                "loaded": self.theta_at_max_rad is not None,
                "critical_thickness_m": self.form.thickness_m,
                "critical_depth_m": self.form.depth_m,
                "fillet_radius_m": self.form.fillet_radius_m,
                "load_angle_rad": self.form.load_angle_rad, "load_arm_m": self.form.load_arm_m}


@dataclass(frozen=True, eq=False)
class StrengthReport:
    """Root bending stress of both gears of a pair along the turn (SI units).

    Attributes
    ----------
    material : str
    layers : PrintLayers
    bending_strength_Pa, layer_knockdown : float
        The material's values.
    allowable_Pa : float, Pa
        Bending strength, times the knockdown when the stress runs across layers.
    face_width_m : float, m
    torque : dict
        How the driving torque was given (``kind`` and its values).
    meshes : bool
        The meshing check's verdict on the pair.
    teeth : tuple of ToothStrength
        Every tooth of both gears, driving first.
    theta_rad, torque_N_m, tangential_load_N : (k,) float
        Driving angles rated (the meshing check's samples in its working range),
        the driving torque and the tangential load at the pitch point there.
    driving_stress_Pa, driven_stress_Pa : (k,) float, Pa
        Root stress of the loaded tooth of each gear (0 where none is).
    driving_tooth, driven_tooth : (k,) int
        Index of the loaded tooth (-1: none).
    """

    material: str
    layers: PrintLayers
    bending_strength_Pa: float
    layer_knockdown: float
    allowable_Pa: float
    face_width_m: float
    torque: dict
    meshes: bool
    teeth: tuple
    theta_rad: np.ndarray
    torque_N_m: np.ndarray
    tangential_load_N: np.ndarray
    driving_stress_Pa: np.ndarray
    driven_stress_Pa: np.ndarray
    driving_tooth: np.ndarray
    driven_tooth: np.ndarray

    def _weakest(self) -> ToothStrength | None:
        loaded = [t for t in self.teeth if t.safety_factor is not None]
        return min(loaded, key=lambda t: t.safety_factor) if loaded else None

    @property
    def min_safety_factor(self) -> float | None:
        """Allowable over the highest root stress of any tooth (None: no load)."""
        weakest = self._weakest()
        return None if weakest is None else weakest.safety_factor

    @property
    def weakest_tooth(self) -> dict | None:
        """``{"gear": "driving" or "driven", "index": k}`` of the highest stress."""
        weakest = self._weakest()
        return None if weakest is None else {"gear": weakest.gear, "index": weakest.index}

    @property
    def weakest_theta_rad(self) -> float | None:
        """Driving angle of the highest stress, rad."""
        weakest = self._weakest()
        return None if weakest is None else weakest.theta_at_max_rad

    @property
    def max_stress_Pa(self) -> float:
        return float(max(np.max(self.driving_stress_Pa, initial=0.0),
                         np.max(self.driven_stress_Pa, initial=0.0)))

    def to_record(self) -> dict:
        return {
            "min_safety_factor": self.min_safety_factor,
            "weakest_tooth": self.weakest_tooth,
            "weakest_theta_rad": self.weakest_theta_rad,
            "max_stress_Pa": self.max_stress_Pa,
            "material": self.material,
            "layers": str(self.layers),
            "bending_strength_Pa": self.bending_strength_Pa,
            "layer_knockdown": self.layer_knockdown,
            "allowable_stress_Pa": self.allowable_Pa,
            "face_width_m": self.face_width_m,
            "torque": dict(self.torque),
            "meshes": self.meshes,
            "load_model": ("Lewis: one tooth per gear carries the whole load at its tip; "
                           "Dolan-Broghamer root stress concentration"),
            "driving_teeth": [t.to_record() for t in self.teeth if t.gear == "driving"],
            "driven_teeth": [t.to_record() for t in self.teeth if t.gear == "driven"],
            "series": {
                "theta_rad": self.theta_rad.tolist(),
                "torque_N_m": self.torque_N_m.tolist(),
                "tangential_load_N": self.tangential_load_N.tolist(),
                "driving_stress_Pa": self.driving_stress_Pa.tolist(),
                "driven_stress_Pa": self.driven_stress_Pa.tolist(),
                "driving_tooth": self.driving_tooth.tolist(),
                "driven_tooth": self.driven_tooth.tolist(),
            },
        }


def _loaded_tooth(profile: ToothedProfile, s: np.ndarray) -> np.ndarray:
    """Index of the tooth centred within half a pitch of arc length ``s`` (-1: none)."""
    centres = np.asarray(profile.tooth_centres_m, float)
    gap = arc_offset(s[:, None], centres[None, :], profile.curve.length_m, profile.curve.closed)
    nearest = np.argmin(np.abs(gap), axis=1)
    reach = profile.pitch_m / 2.0 * (1.0 + STRENGTH_TOL.pitch_edge_rel)
    close = np.abs(gap[np.arange(len(s)), nearest]) <= reach
    return np.where(close, nearest, -1)


def _allowable(material: Material, layers) -> tuple[Material, PrintLayers, float]:
    material = get_material(material)
    layers = print_layers(layers)
    if material.bending_strength_Pa is None:
        raise InvalidDesign("material", f"material {material.name!r} has no bending strength on "
                                        f"record (no printed-specimen data-sheet value); the presets that "
                                        f"carry one: {', '.join(n for n, m in MATERIALS.items() if m.bending_strength_Pa is not None)}")
    allowable = material.bending_strength_Pa
    if layers is PrintLayers.EDGE:
        allowable *= material.layer_knockdown
    return material, layers, allowable


def pair_strength(built, torque, material, layers: str = "flat") -> StrengthReport:
    """Root bending stress of every tooth of a built pair along its working range.

    Parameters
    ----------
    built : gears.pair.GearPair
    torque : float or callable
        Driving torque, N m: a constant, or a function of the driving angle
        (vectorised, e.g. :func:`spring_torque`).
    material : Material or str
        With a bending strength (:mod:`geomtools.materials`).
    layers : {"flat", "edge"}
        How the gears lie on the print bed (module notes).

    Returns
    -------
    StrengthReport

    Raises
    ------
    InvalidDesign
        For a torque that is not a positive number or a function, an unknown
        material or one without a bending strength, unknown ``layers``.
    InfeasibleDesign
        When the pair has no working range (it never drives).
    """
    torque_fn, torque_record = _torque_of(torque)
    material, layers, allowable = _allowable(material, layers)
    mesh = built.mesh
    samples = mesh.in_range()
    if not samples:
        raise InfeasibleDesign("the pair never drives (the mesh check finds no working range), so "
                               "no tooth load can be rated")
    theta = np.array([sample.theta_rad for sample in samples], float)
    pitch = built.pitch
    r2 = np.asarray(built.r2_of(theta), float)
    r1 = pitch.centre_distance_m - r2
    torque_values = np.asarray(torque_fn(theta), float) * np.ones_like(theta)
    if not np.all(np.isfinite(torque_values)) or np.any(torque_values < 0.0):
        raise InvalidDesign("torque_N_m", "the torque must be finite and not negative over the "
                                          "working range")
    load = torque_values / r1
    width = built.design.body.thickness_m
    module = built.cutter.module_m
    alpha = built.cutter.pressure_angle_rad

    teeth, series, index_series = [], {}, {}
    for gear, profile, outline, radius in (
            ("driving", built.driving, built.driving_outline, r1),
            ("driven", built.driven, built.driven_outline, r2)):
        forms = cached_tooth_forms(profile, outline, f"{gear} gear outline")
        # Both curves are parametrised by the driving angle and roll without
        # slip, so the pitch point sits at the curve's own arc length there.
        lo, hi = float(profile.curve.param[0]), float(profile.curve.param[-1])
        param = lo + np.mod(theta - lo, hi - lo) if profile.curve.closed else np.clip(theta, lo, hi)
        loaded = _loaded_tooth(profile, np.asarray(profile.curve.arc_length_at(param), float))
        stress = np.zeros_like(theta)
        for k in np.unique(loaded[loaded >= 0]):
            form = forms[k]
            at = loaded == k
            stress[at] = (form.stress_factor * load[at] / (width * module * form.form_factor)
                          * radius[at] * math.cos(alpha) / form.load_arm_m)
        for form in forms:
            at = np.flatnonzero(loaded == form.index)
            if at.size:
                j = at[int(np.argmax(stress[at]))]
                peak = float(stress[j])
                teeth.append(ToothStrength(gear, form.index, form, peak, float(theta[j]),
                                           allowable / peak if peak > 0.0 else None))
            else:
                teeth.append(ToothStrength(gear, form.index, form, 0.0, None, None))
        series[gear] = stress
        index_series[gear] = loaded.astype(int)
    return StrengthReport(
        material=material.name, layers=layers, bending_strength_Pa=material.bending_strength_Pa,
        layer_knockdown=material.layer_knockdown, allowable_Pa=float(allowable),
        face_width_m=float(width), torque=torque_record, meshes=bool(mesh.meshes),
        teeth=tuple(teeth), theta_rad=theta, torque_N_m=torque_values, tangential_load_N=load,
        driving_stress_Pa=series["driving"], driven_stress_Pa=series["driven"],
        driving_tooth=index_series["driving"], driven_tooth=index_series["driven"])


def strength_plot(report: StrengthReport, path) -> None:
    """Root stress (MPa) of both gears against the driving angle (deg), with
    the allowable stress, as an image at ``path`` (format from its suffix)."""
    # Deferred: matplotlib is loaded only when a plot is asked for.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    figure = Figure(figsize=(8, 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    theta_deg = np.degrees(report.theta_rad)
    for name, stress, colour in (("driving", report.driving_stress_Pa, "C0"),
                                 ("driven", report.driven_stress_Pa, "C1")):
        shown = np.where(stress > 0.0, stress / 1e6, np.nan)
        axes.plot(theta_deg, shown, color=colour, label=f"{name} gear: loaded tooth's root stress")
    axes.axhline(report.allowable_Pa / 1e6, color="C3", linestyle="--",
                 label=f"allowable, {report.material} ({report.layers}): "
                       f"{report.allowable_Pa / 1e6:.3g} MPa")
    if report.weakest_theta_rad is not None:
        weakest = report.weakest_tooth
        axes.plot([math.degrees(report.weakest_theta_rad)], [report.max_stress_Pa / 1e6], "kx",
                  label=f"weakest: {weakest['gear']} tooth {weakest['index']}, safety factor "
                        f"{report.min_safety_factor:.3g}")
    axes.set_xlabel("driving angle theta (deg)")
    axes.set_ylabel("root bending stress (MPa)")
    axes.set_ylim(bottom=0.0)
    axes.grid(alpha=0.3)
    axes.legend(fontsize="small")
    figure.savefig(path, format=path.suffix[1:].lower() or "png", dpi=110)
