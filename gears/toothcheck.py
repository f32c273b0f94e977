"""Tooth by tooth: thickness, tip land, undercut of a cut profile.

Every outline vertex is located against the pitch curve by its arc length
``s`` and its signed distance ``d`` outward of the curve (nearest sample of
a dense table, refined by projection on the local tangent).  For tooth ``k``
centred at ``s_k`` the vertices with ``|s - s_k| <= p / 2`` give:

- the tooth thickness at the pitch curve: the arc length between the two
  outline crossings of ``d = 0`` (``p / 2 - j / 2`` for a correct cut);
- the tip land: the stretch of outline lying on the addendum curve
  (``d >= ha m`` within :attr:`ToothCheckTolerances.land_depth_rel` of the
  module), measured along the addendum curve.  A tooth without one is
  *pointed*: its flanks meet below the addendum;
- undercut, by the local form of the classic rack criterion: a rack of
  addendum ``ha m`` generating a curve whose radius of curvature is ``rho``
  undercuts the flank when ``ha m > rho sin^2(alpha)`` (for a circle of
  radius ``r = z m / 2`` this is the familiar ``z < 2 ha / sin^2(alpha)``:
  17.1 at 20 deg, so 18 teeth are free of it, and 31.9 at 14.5 deg).  The smallest ``rho`` over the tooth's
  pitch is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from gears.teeth import ToothedProfile

__all__ = ["TOOTH_TOL", "ToothCheckTolerances", "ToothReport", "arc_offset", "check_teeth", "locate",
           "measured_outline"]


@dataclass(frozen=True)
class ToothCheckTolerances:
    """What the tooth check counts as tip land, a pointed tooth and a whole count.

    The lengths are shares of the module, so a check reads the same at any
    size of gear.
    """

    #: Vertices within this share of the module of the addendum count as tip
    #: land: the cut leaves the tips faceted, not exactly on the curve.
    land_depth_rel: float = 1e-3
    #: A tip land shorter than this share of the module makes a tooth
    #: pointed: too thin a tip breaks off a print.
    pointed_land_rel: float = 0.1
    #: Spacing of the pitch-curve table used to locate vertices, over the
    #: module: fine enough that the projection on the tangent is exact.
    table_spacing_rel: float = 0.01
    #: A tooth count this little above a whole number rounds down (the
    #: fewest teeth free of undercut, ``2 ha / sin^2(alpha)``, is a whole
    #: number for some systems but computed with rounding).
    whole_count: float = 1e-9


TOOTH_TOL = ToothCheckTolerances()


@dataclass(frozen=True)
class ToothReport:
    """Measured and judged facts about one tooth (SI units)."""

    index: int
    centre_s_m: float
    param: float
    thickness_m: float
    tip_land_m: float
    min_curvature_radius_m: float
    undercut: bool
    pointed: bool

    def to_record(self) -> dict:
        rho = self.min_curvature_radius_m
        return {
            "index": self.index,
            "centre_arc_length_m": self.centre_s_m,
            "centre_theta_rad": self.param,
            "thickness_at_pitch_m": self.thickness_m,
            "tip_land_m": self.tip_land_m,
            "min_pitch_curvature_radius_m": rho if math.isfinite(rho) else None,
            "undercut": self.undercut,
            "pointed": self.pointed,
        }


def locate(profile: ToothedProfile, points) -> tuple[np.ndarray, np.ndarray]:
    """Arc length ``s`` and signed outward distance ``d`` of ``points`` ((n, 2) m)
    relative to ``profile.curve`` (module notes)."""
    curve = profile.curve
    spacing = TOOTH_TOL.table_spacing_rel * profile.cutter.module_m
    count = max(256, int(math.ceil(curve.length_m / spacing)))
    s_table = np.linspace(0.0, curve.length_m, count + 1)
    if curve.closed:
        s_table = s_table[:-1]
    p_table, t_table, n_table = curve.frame(s_table)
    pts = np.asarray(points, float)
    _, nearest = cKDTree(p_table).query(pts)
    delta = pts - p_table[nearest]
    s = s_table[nearest] + np.einsum("ij,ij->i", delta, t_table[nearest])
    d = np.einsum("ij,ij->i", delta, n_table[nearest])
    if curve.closed:
        s = np.mod(s, curve.length_m)
    return s, d


def arc_offset(s, centre, length: float, closed: bool) -> np.ndarray:
    """``s - centre`` along a curve of ``length``; on a closed one the shorter way round."""
    offset = s - centre
    if closed:
        offset = (offset + length / 2.0) % length - length / 2.0
    return offset


def measured_outline(profile: ToothedProfile, outline=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The outline a tooth is measured on, with its vertices located on the pitch curve.

    Parameters
    ----------
    profile : ToothedProfile
    outline : (n, 2) float or None, m
        Outline to measure (by default the profile's own); a body outline
        that adds a hub inside the roots measures the same.

    Returns
    -------
    points : (n, 2) float, m
    s, d : (n,) float, m
        Each vertex's arc length and signed outward distance (:func:`locate`).

    Raises
    ------
    ValueError
        For an outline that is not ``(n >= 8, 2)``.
    """
    points = profile.outline() if outline is None else np.asarray(outline, float)
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 8:
        raise ValueError(f"outline must be (n >= 8, 2), got shape {points.shape}")
    s, d = locate(profile, points)
    return points, s, d


def check_teeth(profile: ToothedProfile, outline=None) -> list[ToothReport]:
    """One :class:`ToothReport` per tooth of ``profile``.

    Parameters
    ----------
    profile : ToothedProfile
    outline : (n, 2) float or None, m
        As for :func:`measured_outline`.
    """
    cutter = profile.cutter
    curve = profile.curve
    m = cutter.module_m
    p = profile.pitch_m
    poly, s, d = measured_outline(profile, outline)
    s_next, d_next = np.roll(s, -1), np.roll(d, -1)
    seg_len = np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1)
    near = np.abs(d) <= cutter.dedendum_m * 1.5
    land_floor = cutter.addendum_m - TOOTH_TOL.land_depth_rel * m
    alpha = cutter.pressure_angle_rad
    reports = []
    for index, centre in enumerate(profile.tooth_centres_m):
        offset = arc_offset(s, centre, curve.length_m, curve.closed)
        offset_next = arc_offset(s_next, centre, curve.length_m, curve.closed)
        inside = near & (np.abs(offset) <= p / 2.0)
        # Crossings of the pitch curve by outline edges within this tooth.
        crossing = inside & (np.abs(offset_next) <= p / 2.0) & (np.sign(d) != np.sign(d_next))
        idx = np.flatnonzero(crossing)
        if idx.size >= 2:
            frac = d[idx] / (d[idx] - d_next[idx])
            s_cross = offset[idx] + frac * (offset_next[idx] - offset[idx])
            thickness = float(s_cross.max() - s_cross.min())
        else:
            thickness = 0.0
        land = inside & (d >= land_floor) & (np.abs(offset_next) <= p / 2.0) & (d_next >= land_floor)
        # Edges with both ends on the addendum: their lengths add up to the land.
        tip_land = float(seg_len[land].sum())
        window = centre + np.linspace(-p / 2.0, p / 2.0, 9)
        if not curve.closed:
            window = np.clip(window, 0.0, curve.length_m)
        kappa = float(np.max(curve.curvature(window)))
        rho = 1.0 / kappa if kappa > 0.0 else math.inf
        undercut = cutter.addendum_m > rho * math.sin(alpha) ** 2
        pointed = tip_land < TOOTH_TOL.pointed_land_rel * m
        reports.append(ToothReport(
            index=index, centre_s_m=float(centre),
            param=float(curve.param_at(np.array([centre]))[0]),
            thickness_m=thickness, tip_land_m=tip_land, min_curvature_radius_m=rho,
            undercut=bool(undercut), pointed=bool(pointed)))
    return reports
