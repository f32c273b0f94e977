"""Lewis' construction on a cut tooth: its form factor and root stress concentration.

Each tooth is read in its own frame: origin at the tooth centre's point on
the pitch curve, ``y`` along the curve's outward normal (the centreline),
``x`` along its tangent; its vertices are those within half a pitch of its
centre along the curve (:func:`gears.toothcheck.locate`).

- The whole load acts at the tip corner of the loaded flank, along the
  flank's normal there; slid along that line to the centreline it sets the
  apex of Lewis' parabola.  With ``t(h)`` the thickness across the
  centreline at depth ``h`` below the apex, ``x = min_h t(h)^2 / (4 h)`` and
  ``Y = (2 x / (3 m)) cos(alpha) / cos(alpha_L)`` (module form), ``alpha_L``
  the load's angle to the perpendicular of the centreline (Lewis 1892, as in
  Shigley's *Mechanical Engineering Design*, Table 14-2).
- Root stress concentration after Dolan and Broghamer (1942, in Shigley and
  Mischke's form): ``K_f = H + (t / r)^L (t / l)^M`` with ``t`` and ``l`` the
  critical section's thickness and depth and ``r`` the smallest radius of
  curvature of the loaded side's fillet below it, measured on the outline.
- ``d_L``, the distance from the gear's axis to the load's line, turns a
  torque into the load: ``F_n = T / d_L``.

The derivation, and the factors measured against Lewis' table, are in
``docs/gear_strength.md``.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np

from gears.teeth import ToothedProfile, single_contour
from gears.toothcheck import TOOTH_TOL, arc_offset, measured_outline
from geomtools.errors import GeometryError

__all__ = ["STRENGTH_TOL", "StrengthTolerances", "ToothForm", "cached_tooth_forms", "dolan_broghamer",
           "lewis_form_factor", "tooth_forms"]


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
    offset = arc_offset(s, centre, curve.length_m, curve.closed)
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
        As for :func:`gears.toothcheck.measured_outline`.
    indices : iterable of int or None
        Teeth to measure, by default all.

    Returns
    -------
    list of ToothForm
        Loaded on the flank on each tooth's counter-clockwise side (:mod:`gears.strength`).

    Raises
    ------
    ValueError
        For an outline that is not ``(n >= 8, 2)``.
    GeometryError
        For a tooth whose outline does not allow the construction.
    """
    poly, s, d = measured_outline(profile, outline)
    wanted = range(len(profile.tooth_centres_m)) if indices is None else [int(i) for i in indices]
    side = 1.0 if profile.curve.counter_clockwise else -1.0
    return [_tooth_form(profile, poly, s, d, i, side) for i in wanted]


#: Forms already measured, per profile, with the outline section they were
#: measured on: a design search rates one cut pair at several face widths,
#: and the teeth in 2D are the same each time.
_FORMS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def cached_tooth_forms(profile: ToothedProfile, section, what: str) -> list[ToothForm]:
    """:func:`tooth_forms` of ``profile`` on the outline of ``section`` (a
    manifold3d CrossSection of one contour, ``what`` naming it in errors),
    measured once per profile and section."""
    known = _FORMS.get(profile)
    if known is not None and known[0] is section:
        return known[1]
    forms = tooth_forms(profile, single_contour(section, what))
    _FORMS[profile] = (section, forms)
    return forms


def lewis_form_factor(profile: ToothedProfile, outline=None, index: int = 0) -> float:
    """Lewis' ``Y`` (module form) of tooth ``index`` of ``profile`` (module notes)."""
    return tooth_forms(profile, outline, [index])[0].form_factor
