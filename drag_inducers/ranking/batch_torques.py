"""Every torque model's torque of many designs at one operating point, at once.

:func:`batch_torques` gives what ``drag_inducers.ranking.torque.tail_torques``
gives one design at a time (spec section 6), for thousands of designs in a
few numpy passes: the outlines of all frames with the same rib count and
connection style are built together, and their moments ``int l^k w(l) dl``
come from Green's theorem (:func:`outline_moments`), the closed forms of
``drag_inducers.ranking.torque.polygon_torques``.  Nothing here is quadratic in the
number of designs.  SI throughout; torques in N m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drag_inducers.frame import rim_vertex_coefficients
from drag_inducers.layout import ConnectionStyle, placement_angle_rad, radial_extent_m
from drag_inducers.ranking.rows import OperatingPoint, RankRow
from drag_inducers.ranking.torque import TorqueModel, max_balance_angle_deg, tail_torques
from geomtools.errors import InvalidDesign

__all__ = ["DesignTorques", "batch_torques", "outline_moments"]


@dataclass(frozen=True)
class DesignTorques:
    """Every model's torque of one design at the operating point (SI).

    The figures of ``drag_inducers.ranking.torque.TorqueResult`` that a ranking
    needs, without the width profile.

    Attributes
    ----------
    area_m2 : float
        Frontal area of one DI, from its placed outline.
    radial_extent_m : (float, float)
        ``(L1, L0)``, inner and outer radius of the outline.
    tau_point_Nm, tau_distributed_Nm, tau_amv_Nm : float
        Point, distributed and mass-averaged-velocity torques of all DIs.
    u_mass_avg_m_per_s : float
        ``U_avg``.
    lever_arm_m : float
        ``R = U_avg / omega``, from the rotation axis.
    lever_arm_from_inner_edge_m : float
        ``R - L1``.
    max_balance_angle_by_model_deg : dict or None
        ``theta_max`` per model (``point``, ``distributed``, ``amv``), with a
        pendulum moment.
    """

    area_m2: float
    radial_extent_m: tuple[float, float]
    tau_point_Nm: float
    tau_distributed_Nm: float
    tau_amv_Nm: float
    u_mass_avg_m_per_s: float
    lever_arm_m: float
    lever_arm_from_inner_edge_m: float
    max_balance_angle_by_model_deg: dict | None = field(default=None, compare=False)

    def torque_Nm(self, metric) -> float:
        """The torque of one model, given as a metric (``"tau_amv"``) or a
        :class:`~drag_inducers.ranking.torque.TorqueModel`, N m."""
        if isinstance(metric, TorqueModel):
            return getattr(self, metric.torque_key)
        key = _TORQUE_KEYS.get(metric) if type(metric) is str else None
        return getattr(self, key if key is not None else TorqueModel.from_metric(metric).torque_key)


#: Metric -> the attribute of its torque: a ranking of 10,000 designs asks for
#: some 200,000 torques, and ``TorqueModel.from_metric`` walks the enum.  Keyed
#: by plain strings only (a model, a ``StrEnum``, equals its value ``"amv"``,
#: which is no metric).
_TORQUE_KEYS = {model.metric: model.torque_key for model in TorqueModel}


def outline_moments(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Moments ``int x^j dA``, ``j = 0..3``, of counter-clockwise polygons.

    Parameters
    ----------
    x, y : (g, m) float
        Vertices of ``g`` polygons of ``m`` vertices each.

    Returns
    -------
    (g, 4) float

    Notes
    -----
    By Green's theorem ``int x^j dA = (1/(j+1)) oint x^(j+1) dy``; along an
    edge from ``(x0, y0)`` to ``(x1, y1)``,
    ``int_0^1 ((1-t) x0 + t x1)^p dt = sum_{i=0}^{p} x0^i x1^(p-i) / (p+1)``,
    so each moment is a sum over the edges, exact for the polygon.  The
    polygons are given about their DI centre, where the terms are small, and
    moved to the tail radius by the binomial theorem (:func:`batch_torques`).
    """
    x1 = np.roll(x, -1, axis=1)
    dy = np.roll(y, -1, axis=1) - y
    moments = np.empty((x.shape[0], 4))
    for j in range(4):
        p = j + 1
        powers = sum(x ** i * x1 ** (p - i) for i in range(p + 1))
        moments[:, j] = np.sum(dy * powers, axis=1) / ((j + 1) * (j + 2))
    return moments


def batch_torques(rows: list[RankRow], point: OperatingPoint) -> list[DesignTorques]:
    """Every model's torque of each (rankable) row at ``point``, all at once.

    The same closed forms as ``drag_inducers.ranking.torque.tail_torques``, which
    takes one design at a time: with the moments ``M_k = int l^k w(l) dl``
    of the outline placed at the tail radius ``L``,
    ``tau_point = q (omega L)^2 M_0 L``, ``tau_dist = q omega^2 M_3`` and
    ``tau_amv = q U_avg^2 M_0 R`` with ``U_avg = omega M_2 / M_1``,
    ``R = M_2 / M_1`` and ``q = N 0.5 rho C_d``.  The outlines of all frames
    with the same rib count and style are built together from
    ``rim_vertex_coefficients`` (the end points ``(l/n) u + b (-u +/- v/2)``
    are linear in the centre-line length ``l`` and the rim ``b``) and turned
    by ``placement_angle_rad``, as ``placed_polygon`` places one.

    Raises
    ------
    InvalidDesign
        ``tail_radius_m`` (from ``radial_extent_m``) for a DI that reaches
        across the rotation axis; ``operating_point`` for torques that are
        not positive finite numbers (an overflow or underflow at an extreme
        operating point); each naming the design.
    """
    count = len(rows)
    if not count:
        return []
    # numpy scalars, so that an overflow gives inf (refused below), not an exception.
    L = np.float64(point.tail_radius_m)
    omega = np.float64(point.omega_rad_per_s)
    groups: dict[tuple[int, ConnectionStyle], list[int]] = {}
    for i, row in enumerate(rows):
        groups.setdefault((int(row.frame.n_ribs), row.style), []).append(i)
    mu = np.empty((count, 4))
    inner = np.empty(count)
    outer = np.empty(count)
    for (n_ribs, style), members in groups.items():
        c0, c1 = rim_vertex_coefficients(n_ribs, 1.0)
        length = np.array([rows[i].frame.frame_length_m for i in members], float)
        rim = np.array([rows[i].frame.rim_m for i in members], float)
        own = length[:, None, None] * c0[None] + rim[:, None, None] * c1[None]
        theta = placement_angle_rad(n_ribs, style)
        c, s = math.cos(theta), math.sin(theta)
        x = own[..., 0] * c - own[..., 1] * s
        y = own[..., 0] * s + own[..., 1] * c
        inner[members] = L + x.min(axis=1)
        outer[members] = L + x.max(axis=1)
        mu[members] = outline_moments(x, y)
    for i in np.flatnonzero(~(inner > 0)).tolist()[:1]:
        row = rows[i]
        try:
            radial_extent_m(row.frame, row.style, L)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.field, f"design {row.design}: {exc}") from exc
        raise InvalidDesign("tail_radius_m", f"design {row.design}: its inner edge at "
                                             f"{inner[i] * 1e3:.4g} mm is not off the rotation axis")
    for i in np.flatnonzero(~((inner <= L) & (L <= outer))).tolist()[:1]:
        row = rows[i]  # the outline misses its own centre: let the one-design models say why
        try:
            tail_torques(row.frame, row.style, cd=row.cd, omega_rad_per_s=omega, tail_radius_m=L,
                         count=point.count, rho_kg_per_m3=point.rho_kg_per_m3)
        except InvalidDesign as exc:
            raise InvalidDesign(exc.field, f"design {row.design}: {exc}") from exc
    cd = np.array([row.cd for row in rows], float)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        m0 = mu[:, 0]
        m1 = L * mu[:, 0] + mu[:, 1]
        m2 = L * L * mu[:, 0] + 2.0 * L * mu[:, 1] + mu[:, 2]
        m3 = L ** 3 * mu[:, 0] + 3.0 * L * L * mu[:, 1] + 3.0 * L * mu[:, 2] + mu[:, 3]
        q = point.count * 0.5 * point.rho_kg_per_m3 * cd
        tau_point = q * (omega * L) ** 2 * m0 * L
        tau_dist = q * omega ** 2 * m3
        u_avg = omega * m2 / m1
        lever = m2 / m1
        tau_amv = q * u_avg ** 2 * m0 * lever
        table = np.column_stack([tau_point, tau_dist, tau_amv, u_avg, lever, m0])
        good = np.all(np.isfinite(table) & (table > 0), axis=1)
    for i in np.flatnonzero(~good).tolist()[:1]:
        raise InvalidDesign(
            "operating_point",
            f"design {rows[i].design}: at omega = {omega:g} rad/s, L = {L:g} m, rho = "
            f"{point.rho_kg_per_m3:g} kg/m^3 and C_d {cd[i]:g} the torque models give "
            f"{tau_point[i]:g}, {tau_dist[i]:g} and {tau_amv[i]:g} N m, not positive finite torques; "
            "the operating point is beyond any the models can represent")
    results = []
    for i, row in enumerate(rows):
        by_model = None
        if point.pendulum_moment_Nm is not None:
            by_model = {str(model): max_balance_angle_deg(float(tau[i]), point.pendulum_moment_Nm)
                        for model, tau in ((TorqueModel.POINT, tau_point), (TorqueModel.DISTRIBUTED, tau_dist),
                                           (TorqueModel.AMV, tau_amv))}
        results.append(DesignTorques(
            area_m2=float(m0[i]), radial_extent_m=(float(inner[i]), float(outer[i])),
            tau_point_Nm=float(tau_point[i]), tau_distributed_Nm=float(tau_dist[i]),
            tau_amv_Nm=float(tau_amv[i]), u_mass_avg_m_per_s=float(u_avg[i]), lever_arm_m=float(lever[i]),
            lever_arm_from_inner_edge_m=float(lever[i] - inner[i]), max_balance_angle_by_model_deg=by_model))
    return results

