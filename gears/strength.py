"""Root bending strength of cut teeth, tooth by tooth, along the turn.

Lewis' form factor, measured on the cut outline
------------------------------------------------
Each tooth is read in its own frame: origin at the tooth centre's point on
the pitch curve, ``y`` along the curve's outward normal there (the tooth
centreline), ``x`` along its tangent (the direction of increasing arc
length).  The outline vertices of the tooth are those within half a pitch
of its centre along the curve (:func:`gears.toothcheck.locate` gives their
arc length and outward distance), from the middle of the space on one side
to the middle of the space on the other.

Lewis (1892) treats the tooth as a cantilever loaded at its tip and
inscribes in it the parabola of uniform bending strength, apex at the
load's point on the centreline, tangent to the root fillets.  The tangent
points mark the critical section, of thickness ``t`` at depth ``l`` below
the apex; with ``x = t^2 / (4 l)`` the root stress is
``6 F l / (b t^2) = 3 F / (2 b x)``.  A parabola ``w^2 = c h`` with apex at
the load point is tangent to the outline exactly where ``w(h)^2 / h`` is
smallest, so on the cut outline

    x = min over h of t(h)^2 / (4 h),

``t(h)`` being the tooth's thickness across the centreline at depth ``h``
below the apex (from the outline crossings nearest the centreline on both
sides, so an undercut neck counts).

Where the load acts.  Lewis' construction is used, not the simpler apex at
the tip: the whole load is taken at the tip corner of the loaded flank,
along the flank's normal there (the line of action of a tip contact); it is
slid along that line to the centreline, which it crosses below the tip, and
the parabola's apex is put there.  Only the load's component across the
centreline, ``F_n cos(alpha_L)``, bends the tooth (``alpha_L`` is the
angle of the load to the perpendicular of the centreline); its radial
component, which compresses the root, is left out as Lewis did.  The
normal load follows from the torque on the gear: about the gear's axis it
acts at the distance ``d_L`` of its line, ``F_n = T / d_L``, and for a spur
gear ``d_L`` is the base radius, so ``F_n = F_t / cos(alpha)`` with ``F_t``
the tangential load at the pitch circle.  Then

    sigma = 6 F_n cos(alpha_L) l / (b t^2) = F_t / (b m Y),
    Y = (2 x / (3 m)) cos(alpha) / cos(alpha_L)

(module form).  On a non-circular gear the same torque balance gives
``F_n = F_t r / d_L`` with ``r`` the gear's pitch radius at the pitch point,
so the stress carries one more factor, ``r cos(alpha) / d_L``
(:attr:`ToothForm.load_arm_m`), which is 1 for a spur gear: it is the
working pressure angle of a non-circular pair (the pitch curves tilt to
the radius) lengthening or shortening the load's lever about the axis.

Measured against Lewis' table.  Shigley's *Mechanical Engineering Design*
(Budynas and Nisbett, Table 14-2, "Values of the Lewis form factor Y",
20 degree full-depth teeth, load at the tip; its ``Y = 2 x P / 3`` for
``sigma = W_t P / (F Y)`` is the module form above with ``P = 1 / m``)
gives 0.245, 0.322 and 0.409 for 12, 20 and 50 teeth.  Spur gears cut by this toolkit's default rack (``ha = 1``,
``c = 0.25``, tip radius ``0.25 m``) measure 0.254, 0.328 and 0.410: 3.8 %,
1.9 % and 0.3 % above the table.  Nothing is fitted.  The 12-tooth miss
comes from the root, which the table leaves unstated: that gear is
undercut, its critical section lies in the fillet, and the fillet is set by
the cutter's tip radius (a sharp-cornered rack cuts 12 teeth to ``Y = 0.227``,
the largest radius this rack takes, ``0.379 m``, to 0.269).  Without the
``cos(alpha) / cos(alpha_L)`` of the torque balance (taking the bending
component itself as ``F_t``) the same teeth measure 8 %, 6 % and 3 % under
the table; with the apex at the tip as well, 18 %, 15 % and 12 % under.

Root stress concentration
-------------------------
Dolan and Broghamer's photoelastic study of gear-tooth fillets (University
of Illinois Engineering Experiment Station Bulletin 335, 1942), in the form
Shigley's *Mechanical Engineering Design* gives it beside the Lewis equation
in its earlier editions (Shigley and Mischke):

    K_f = H + (t / r)^L (t / l)^M,
    H = 0.34 - 0.4583662 phi,  L = 0.316 - 0.4583662 phi,  M = 0.290 + 0.4583662 phi,

``phi`` the pressure angle in radians (0.22, 0.20, 0.41 at 14.5 degrees;
0.18, 0.16, 0.45 at 20 degrees; measured there, extrapolated beyond), ``t``
and ``l`` Lewis' critical thickness and depth, ``r`` the fillet radius.
Shigley computes ``r`` for a generating rack; here it is measured on the
cut outline: the smallest radius of curvature of the concave stretch of
the loaded side below the critical section (circles fitted to the outline
over :attr:`StrengthTolerances.fillet_window_rel` of the module either
side).  For a rack-cut spur gear the trochoid of the cutter's corner centre
(depth ``e = b - rho`` below the pitch line, ``b`` the dedendum, ``rho`` the
corner radius) has radius ``e^2 / (R + e)`` at its root vertex (rolling the
line on the pitch circle ``R``: the point traces ``y = (R - e) +
(R + e) x^2 / (2 e^2)``), so the fillet's smallest radius is
``rho + e^2 / (R + e)``; the test suite checks the measurement against it.
``K_f`` multiplies the stress, never ``Y``.

Along the turn
--------------
At every driving angle ``theta`` of the meshing check's working range the
tangential load at the pitch point is ``F_t = T(theta) / r1(theta)``; the
driven gear, whose torque is ``F_t r2``, sees the same ``F_t``.  On each
gear the one tooth whose centre lies within half a pitch (along its pitch
curve) of the pitch point carries the whole load, at its tip: Lewis' worst
case, which ignores the share a second tooth in contact takes.  Its root
stress is

    sigma = K_f F_t / (b m Y) * r cos(alpha) / d_L,

with ``b`` the body's face width.  Each tooth is loaded on its drive flank:
the driving gear turns counter-clockwise and pushes with the flank on the
counter-clockwise side of each tooth; the driven gear, pushed clockwise, is
loaded on the flank on its teeth's counter-clockwise side too (in each
gear's own frame).

Allowable stress and print orientation.  The allowable stress is the
material's bending strength (:attr:`geomtools.materials.Material.bending_strength_Pa`),
times its :attr:`~geomtools.materials.Material.layer_knockdown` when the
root stress runs across the layers: a gear printed lying flat
(``layers="flat"``, the usual way, axis vertical) has every root stress in
the layer plane; one printed standing on its edge (``"edge"``, axis
horizontal) has some teeth whose roots are loaded across the layers, and
as every tooth is loaded in turn, the knockdown applies to all.
"""

from __future__ import annotations

import enum
import math
import numbers
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gears.teeth import ToothedProfile, single_contour
from gears.toothcheck import TOOTH_TOL, arc_offset, locate
from geomtools.errors import GeometryError, InfeasibleDesign, InvalidDesign
from geomtools.materials import MATERIALS, Material, get_material
from geomtools.validate import require_finite, require_positive

__all__ = ["STRENGTH_TOL", "PrintLayers", "SpringTorque", "StrengthReport", "StrengthTolerances",
           "ToothForm", "ToothStrength", "dolan_broghamer", "lewis_form_factor", "pair_strength",
           "spring_torque", "strength_plot", "tooth_forms"]


@dataclass(frozen=True)
class StrengthTolerances:
    """How finely the Lewis construction reads a cut outline.

    Lengths are shares of the module, so a tooth reads the same at any size.
    """

    #: Stretch of flank below the tip corner fitted (a quadratic in height)
    #: for the load's direction: long enough to average the facets of the
    #: cut, short enough to follow the flank's curvature.
    normal_fit_rel: float = 0.3
    #: Heights at which the tooth thickness ``t(h)`` is measured, from the
    #: root up to the apex (a step of about a thousandth of the module).
    levels: int = 2400
    #: The highest level stays this far below the apex, where ``t^2 / 4 h``
    #: is singular.
    apex_gap_rel: float = 1e-3
    #: Half length, along the outline, of the stretch a circle is fitted to
    #: when the fillet's radius of curvature is measured: it spans several
    #: rack placements, so the scallops they leave average out.
    fillet_window_rel: float = 0.1
    #: A fillet vertex this far above the critical section still counts as
    #: fillet (the tangent point falls between vertices).
    fillet_margin_rel: float = 0.05
    #: A pitch point this share of a pitch beyond half a pitch from a tooth
    #: centre still falls to that tooth: the meshing check samples land on the
    #: boundaries between teeth, give or take the rounding of arc lengths.
    pitch_edge_rel: float = 1e-6


STRENGTH_TOL = StrengthTolerances()


class PrintLayers(enum.StrEnum):
    """How a gear lies on the print bed (module notes)."""

    #: Lying flat, axis vertical: root stress along the layers.
    FLAT = "flat"
    #: Standing on its edge, axis horizontal: root stress across the layers.
    EDGE = "edge"


# ---------------------------------------------------------------------------
# One tooth


@dataclass(frozen=True)
class ToothForm:
    """Lewis' construction on one tooth's loaded flank (SI units).

    Attributes
    ----------
    index : int
        Tooth index on its profile.
    form_factor : float
        Lewis' ``Y``, module form (``sigma = F_t / (b m Y)``), with the
        ``cos(alpha) / cos(alpha_L)`` of the tip load (module notes).
    stress_factor : float
        Dolan-Broghamer ``K_f``.
    thickness_m, depth_m : float, m
        Critical section thickness ``t`` and its depth ``l`` below the apex.
    fillet_radius_m : float, m
        Smallest radius of curvature of the loaded side's fillet.
    load_angle_rad : float, rad
        ``alpha_L``: the tip load's angle to the perpendicular of the centreline.
    apex_height_m, critical_height_m : float, m
        Heights above the pitch curve, along the centreline, of the load
        point and of the critical section (negative below the curve).
    load_arm_m : float, m
        ``d_L``: distance from the gear's axis to the tip load's line.
    """

    index: int
    form_factor: float
    stress_factor: float
    thickness_m: float
    depth_m: float
    fillet_radius_m: float
    load_angle_rad: float
    apex_height_m: float
    critical_height_m: float
    load_arm_m: float

    def to_record(self) -> dict:
        return {
            "index": self.index,
            "form_factor": self.form_factor,
            "stress_factor": self.stress_factor,
            "critical_thickness_m": self.thickness_m,
            "critical_depth_m": self.depth_m,
            "fillet_radius_m": self.fillet_radius_m,
            "load_angle_rad": self.load_angle_rad,
            "apex_height_m": self.apex_height_m,
            "critical_height_m": self.critical_height_m,
            "load_arm_m": self.load_arm_m,
        }


def dolan_broghamer(thickness_m: float, depth_m: float, fillet_radius_m: float,
                    pressure_angle_rad: float) -> float:
    """Root stress-concentration factor ``K_f = H + (t/r)^L (t/l)^M`` (module notes)."""
    phi = float(pressure_angle_rad)
    h = 0.34 - 0.4583662 * phi
    big_l = 0.316 - 0.4583662 * phi
    big_m = 0.290 + 0.4583662 * phi
    return h + (thickness_m / fillet_radius_m) ** big_l * (thickness_m / depth_m) ** big_m


def _widths(x: np.ndarray, y: np.ndarray, seg: np.ndarray, nxt: np.ndarray,
            levels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from the centreline to the nearest outline crossing on each
    side (``x < 0``, ``x > 0``) at every height of the evenly spaced
    ``levels`` (inf: none)."""
    x0, y0 = x[seg], y[seg]
    x1, y1 = x[nxt[seg]], y[nxt[seg]]
    lo, hi = np.minimum(y0, y1), np.maximum(y0, y1)
    rising = hi > lo
    x0, y0, x1, y1, lo, hi = (v[rising] for v in (x0, y0, x1, y1, lo, hi))
    # Each edge crosses the levels from k0 to k1: one (edge, level) pair each.
    step = (levels[-1] - levels[0]) / (len(levels) - 1)
    k0 = np.clip(np.ceil((lo - levels[0]) / step), 0, len(levels)).astype(int)
    k1 = np.clip(np.floor((hi - levels[0]) / step), -1, len(levels) - 1).astype(int)
    count = np.maximum(k1 - k0 + 1, 0)
    edge = np.repeat(np.arange(len(count)), count)
    level = k0[edge] + np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
    share = (levels[level] - y0[edge]) / (y1[edge] - y0[edge])
    cross = x0[edge] + share * (x1[edge] - x0[edge])
    right = np.full(len(levels), np.inf)
    left = np.full(len(levels), np.inf)
    np.minimum.at(right, level[cross >= 0.0], cross[cross >= 0.0])
    np.minimum.at(left, level[cross <= 0.0], -cross[cross <= 0.0])
    return left, right


def _fillet_radius(points: np.ndarray, chain: np.ndarray, judged: np.ndarray,
                   window_m: float) -> float:
    """Smallest radius of the concave stretch of ``points[chain]`` (an ordered
    run of a counter-clockwise outline: material on the left), judged at the
    vertices flagged in ``judged`` whose window lies wholly on the run.

    At each judged vertex a circle is fitted (least squares on the algebraic
    distance, ``x^2 + y^2 - 2 a x - 2 b y - c``) to the run's vertices within
    ``window_m`` along it, in coordinates centred on the vertex.
    """
    run = points[chain]
    if len(run) < 3:
        return math.inf
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(run, axis=0), axis=1))])
    centres = np.flatnonzero(judged & (s >= window_m) & (s <= s[-1] - window_m))
    if centres.size == 0:
        return math.inf
    first = np.searchsorted(s, s[centres] - window_m, side="left")
    last = np.searchsorted(s, s[centres] + window_m, side="right") - 1
    width = int((last - first).max()) + 1
    index = first[:, None] + np.arange(width)[None, :]
    used = index <= last[:, None]
    rel = run[np.minimum(index, len(run) - 1)] - run[centres][:, None, :]
    w = used.astype(float)
    px, py = rel[..., 0], rel[..., 1]
    z = px ** 2 + py ** 2
    sums = {name: (value * w).sum(axis=1) for name, value in
            (("x", px), ("y", py), ("xx", px * px), ("xy", px * py), ("yy", py * py),
             ("xz", px * z), ("yz", py * z), ("z", z), ("n", np.ones_like(px)))}
    matrix = np.stack([np.stack([4 * sums["xx"], 4 * sums["xy"], 2 * sums["x"]], -1),
                       np.stack([4 * sums["xy"], 4 * sums["yy"], 2 * sums["y"]], -1),
                       np.stack([2 * sums["x"], 2 * sums["y"], sums["n"]], -1)], -2)
    rhs = np.stack([2 * sums["xz"], 2 * sums["yz"], sums["z"]], -1)
    enough = (sums["n"] >= 3) & (np.abs(np.linalg.det(matrix)) > 0.0)
    if not np.any(enough):
        return math.inf
    sol = np.linalg.solve(matrix[enough], rhs[enough][..., None])[..., 0]
    a, b, c = sol[:, 0], sol[:, 1], sol[:, 2]
    radius = np.sqrt(np.maximum(c + a * a + b * b, 0.0))
    at = centres[enough]
    tangent = run[np.minimum(at + 1, len(run) - 1)] - run[np.maximum(at - 1, 0)]
    # Concave: the centre of curvature (a, b) lies on the right, outside the material.
    concave = tangent[:, 0] * b - tangent[:, 1] * a < 0.0
    return float(radius[concave].min()) if np.any(concave) else math.inf


def _tooth_form(profile: ToothedProfile, outline: np.ndarray, s: np.ndarray, d: np.ndarray,
                index: int, side: float) -> ToothForm:
    cutter = profile.cutter
    curve = profile.curve
    m = cutter.module_m
    p = profile.pitch_m
    tol = STRENGTH_TOL
    centre = float(profile.tooth_centres_m[index])
    offset = s - centre
    if curve.closed:
        offset = (offset + curve.length_m / 2.0) % curve.length_m - curve.length_m / 2.0
    inside = (np.abs(offset) <= p / 2.0) & (d >= -1.5 * cutter.dedendum_m)
    if inside.sum() < 8:
        raise GeometryError(f"tooth {index}: only {int(inside.sum())} outline vertices lie within "
                            f"half a pitch of its centre")
    point, tangent, normal = curve.frame(np.array([centre]))
    rel = outline - point[0]
    x = side * (rel @ tangent[0])  # the loaded flank on x > 0
    y = rel @ normal[0]
    count = len(outline)
    nxt = (np.arange(count) + 1) % count
    seg = inside & inside[nxt]

    # The tip corner of the loaded flank: its outermost vertex on the
    # addendum curve (the highest vertex of that side on a pointed tooth).
    land = inside & (d >= cutter.addendum_m - TOOTH_TOL.land_depth_rel * m)
    flank_side = inside & (x > 0.0)
    top = np.flatnonzero(land & flank_side)
    if top.size:
        corner = int(top[np.argmax(x[top])])
    else:
        ids = np.flatnonzero(flank_side)
        corner = int(ids[np.argmax(y[ids])])
    cx, cy = x[corner], y[corner]
    fit = flank_side & ~land & (y <= cy) & (y >= cy - tol.normal_fit_rel * m)
    fit[corner] = True
    if fit.sum() >= 4:
        slope = float(np.polyval(np.polyder(np.polyfit(y[fit], x[fit], 2)), cy))
    elif fit.sum() >= 2:
        slope = float(np.polyfit(y[fit], x[fit], 1)[0])
    else:
        raise GeometryError(f"tooth {index}: too few flank vertices below its tip to find the "
                            f"load's direction")
    # Flank tangent (dx/dy, 1); its outward normal (1, -dx/dy), normalised.
    n_local = np.array([1.0, -slope]) / math.hypot(1.0, slope)
    load_angle = math.atan2(abs(n_local[1]), abs(n_local[0]))
    apex = cy - cx * n_local[1] / n_local[0]

    # Lewis' parabola: the smallest t(h)^2 / 4h between the root and the apex.
    low = max(float(y[inside & (x > 0.0)].min()), float(y[inside & (x < 0.0)].min()))
    high = apex - tol.apex_gap_rel * m
    if not high > low:
        raise GeometryError(f"tooth {index}: the load point ({apex / m:.3g} m above the pitch "
                            f"curve) lies below its root")
    levels = np.linspace(low, high, tol.levels)
    left, right = _widths(x, y, seg, nxt, levels)
    t = left + right
    depth = apex - levels
    q = np.where(np.isfinite(t), t ** 2 / (4.0 * depth), np.inf)
    k = int(np.argmin(q))
    if not math.isfinite(q[k]):
        raise GeometryError(f"tooth {index}: no section across its centreline found")
    x_lewis = float(q[k])
    alpha = cutter.pressure_angle_rad
    form = 2.0 * x_lewis / (3.0 * m) * math.cos(alpha) / math.cos(load_angle)
    thickness, lever, critical = float(t[k]), float(depth[k]), float(levels[k])

    # The fillet: the loaded side's run of outline below the critical section.
    # Circles are fitted over a window either side, so the run reaches a
    # window above the stretch that is judged.
    window = tol.fillet_window_rel * m
    top = critical + tol.fillet_margin_rel * m
    chain = np.flatnonzero(inside & (x > 0.0) & (y <= top + window))
    radius = _fillet_radius(outline, chain, y[chain] <= top, window) if chain.size else math.inf
    if not math.isfinite(radius):
        # No concave stretch below the section (never seen on a rack-cut
        # tooth): the cutter's corner radius, the smallest the fillet can be
        # (a sharp corner: the shortest radius the fit can resolve).
        radius = max(cutter.tip_radius_coef, tol.fillet_window_rel) * m
    kf = dolan_broghamer(thickness, lever, radius, alpha)

    # The load's line in the gear frame: through the corner along the normal.
    corner_xy = outline[corner]
    direction = side * n_local[0] * tangent[0] + n_local[1] * normal[0]
    arm = abs(corner_xy[0] * direction[1] - corner_xy[1] * direction[0])
    return ToothForm(index=index, form_factor=float(form), stress_factor=float(kf),
                     thickness_m=thickness, depth_m=lever, fillet_radius_m=float(radius),
                     load_angle_rad=float(load_angle), apex_height_m=float(apex),
                     critical_height_m=critical, load_arm_m=float(arm))


def tooth_forms(profile: ToothedProfile, outline=None, indices=None) -> list[ToothForm]:
    """Lewis' construction on every tooth of ``profile`` (or those in ``indices``).

    Parameters
    ----------
    profile : ToothedProfile
    outline : (n, 2) float or None, m
        Outline to measure (by default the profile's own); a body outline
        that adds a hub inside the roots measures the same.
    indices : iterable of int or None
        Teeth to measure, by default all.

    Returns
    -------
    list of ToothForm
        Loaded on the flank on each tooth's counter-clockwise side (module notes).

    Raises
    ------
    GeometryError
        For a tooth whose outline does not allow the construction.
    """
    poly = profile.outline() if outline is None else np.asarray(outline, float)
    if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 8:
        raise ValueError(f"outline must be (n >= 8, 2), got shape {poly.shape}")
    wanted = range(len(profile.tooth_centres_m)) if indices is None else [int(i) for i in indices]
    side = 1.0 if profile.curve.counter_clockwise else -1.0
    s, d = locate(profile, poly)
    return [_tooth_form(profile, poly, s, d, i, side) for i in wanted]


#: Forms already measured, per profile, with the outline section they were
#: measured on: a design search rates one cut pair at several face widths,
#: and the teeth in 2D are the same each time.
_FORMS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _forms_of(profile: ToothedProfile, section, what: str) -> list[ToothForm]:
    known = _FORMS.get(profile)
    if known is not None and known[0] is section:
        return known[1]
    forms = tooth_forms(profile, single_contour(section, what))
    _FORMS[profile] = (section, forms)
    return forms


def lewis_form_factor(profile: ToothedProfile, outline=None, index: int = 0) -> float:
    """Lewis' ``Y`` (module form) of tooth ``index`` of ``profile`` (module notes)."""
    return tooth_forms(profile, outline, [index])[0].form_factor


# ---------------------------------------------------------------------------
# The load along the turn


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
    try:
        layers = PrintLayers(layers)
    except ValueError:
        raise InvalidDesign("layers", f"layers must be one of {', '.join(PrintLayers)}, got "
                                      f"{layers!r}") from None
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
        forms = _forms_of(profile, outline, f"{gear} gear outline")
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
