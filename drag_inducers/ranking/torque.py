"""Drag torque of DIs spun on the tail: the models of spec section 6.

A DI at radius ``l`` from the rotation axis, spinning at ``omega``, meets
air at the local speed ``U = omega l``.  Every model below gives the torque
of ``count`` identical DIs (two by default, one at each end of the tail):

* point model, drag at the DI centre ``L``:
  ``tau_point = N 0.5 rho Cd (omega L)^2 A L``;
* distributed model, strips ``dA = w(l) dl`` of the frontal polygon:
  ``tau_dist = N 0.5 rho Cd omega^2 int_{L1}^{L0} l^3 w(l) dl``;
* mass-averaged velocity: ``U_avg = int U^2 dA / int U dA``, lever arm
  ``R = U_avg / omega``, ``tau_amv = N 0.5 rho Cd U_avg^2 A R``;
* effective coefficient, the inverse of the point model:
  ``Cd_E = tau_e / (N 0.5 rho (omega L)^2 A L)``;
* balancing capability: ``theta_max = asin(tau / M_g)``.

The width ``w(l)`` and its moments are exact for the polygon (see
``geomtools.chords``), so no model integrates numerically.  SI throughout.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from enum import StrEnum

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import placed_polygon as _placed_polygon
from drag_inducers.layout import radial_extent_m as _radial_extent_m
from drag_inducers.limits import MAX_DI_COUNT
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.chords import chord_moment, chord_profile
from geomtools.errors import InvalidDesign
from geomtools.validate import MAX_CD, require_cd, require_positive

__all__ = [
    "MEASURED_KEY",
    "TorqueModel",
    "TorqueResult",
    "tail_torques",
    "polygon_torques",
    "effective_cd",
    "max_balance_angle_deg",
    "point_factor_Nm",
    "require_di_count",
]


class TorqueModel(StrEnum):
    """The torque models of spec section 6.

    The value is the model's key in records (``max_balance_angle_by_model_deg``);
    :attr:`metric` is its name as a ranking metric (``--metric``, a study
    file's ``metric``) and the stem of its torque's key (``tau_amv_Nm``).
    """

    POINT = "point"
    DISTRIBUTED = "distributed"
    AMV = "amv"

    @property
    def metric(self) -> str:
        """``"tau_<model>"``: the ranking metric of this model."""
        return f"tau_{self.value}"

    @property
    def torque_key(self) -> str:
        """``"tau_<model>_Nm"``: the key of this model's torque in records."""
        return f"{self.metric}_Nm"

    @property
    def words(self) -> str:
        """The model's name in words ("mass-averaged velocity")."""
        return "mass-averaged velocity" if self is TorqueModel.AMV else self.value

    @classmethod
    def from_metric(cls, metric) -> TorqueModel:
        """The model whose :attr:`metric` is ``metric`` (a metric string or a model).

        Raises
        ------
        InvalidDesign
            ``metric``, listing the metrics, for any other value.
        """
        if isinstance(metric, cls):
            return metric
        for model in cls:
            if metric == model.metric:
                return model
        raise InvalidDesign("metric", f"ranking metric must be one of "
                                      f"{', '.join(m.metric for m in cls)}, got {metric!r}")


#: Key of a measured torque's balancing angle beside the models' in
#: ``max_balance_angle_by_model_deg``.
MEASURED_KEY = "measured"


def require_di_count(count) -> int:
    """``count`` as an int if it is a whole number of DIs from 1 to :data:`MAX_DI_COUNT`.

    Raises
    ------
    InvalidDesign
        ``count``, quoting the value.
    """
    if isinstance(count, bool) or not isinstance(count, numbers.Integral) or not 1 <= count <= MAX_DI_COUNT:
        raise InvalidDesign("count", f"DI count must be an integer from 1 to {MAX_DI_COUNT}, got {count!r}")
    return int(count)


def max_balance_angle_deg(torque_Nm: float, pendulum_moment_Nm: float) -> float:
    """Largest tilt from which a torque rights a pendulum, degrees.

    A pendulum whose gravity moment is ``M_g`` when horizontal has the moment
    ``M_g sin(theta)`` at tilt ``theta``; the torque holds it up to
    ``theta_max = asin(tau / M_g)`` (spec section 6).  When ``tau >= M_g``
    it rights the pendulum from any tilt, and 90 is returned.
    """
    tau = require_positive("torque_Nm", torque_Nm, "torque", "N m")
    moment = require_positive("pendulum_moment_Nm", pendulum_moment_Nm, "pendulum gravity moment", "N m")
    if tau >= moment:
        return 90.0
    return math.degrees(math.asin(tau / moment))


def point_factor_Nm(area_m2, omega, tail_radius_m, count, rho) -> float:
    """``N 0.5 rho (omega L)^2 A L``: the point-model torque per unit Cd, N m.

    Unchecked: the callers have checked their inputs (:func:`effective_cd`
    one design at a time, a ranking once for all its designs).
    """
    return count * 0.5 * rho * (omega * tail_radius_m) ** 2 * area_m2 * tail_radius_m


def effective_cd(measured_torque_Nm: float, area_m2: float, omega: float, tail_radius_m: float,
                 count: int = 2, rho: float = RHO_AIR_KG_PER_M3) -> float:
    """Drag coefficient that makes the point model reproduce a measured torque.

    ``Cd_E = tau_e / (N 0.5 rho (omega L)^2 A L)`` (spec section 6).

    Parameters
    ----------
    measured_torque_Nm : float
        Torque of all ``count`` DIs together, N m.
    area_m2 : float
        Frontal area of one DI, m^2.
    omega : float
        Tail speed, rad/s.
    tail_radius_m : float
        Distance ``L`` of each DI centre from the rotation axis, m.
    count : int
    rho : float
        Air density, kg/m^3.
    """
    tau = require_positive("measured_torque_Nm", measured_torque_Nm, "measured torque", "N m")
    area = require_positive("area_m2", area_m2, "frontal area", "m^2")
    omega = require_positive("omega_rad_per_s", omega, "tail speed omega", "rad/s")
    L = require_positive("tail_radius_m", tail_radius_m, "tail radius L", "m")
    rho = require_positive("rho_kg_per_m3", rho, "air density", "kg/m^3")
    return tau / point_factor_Nm(area, omega, L, require_di_count(count), rho)


@dataclass(frozen=True)
class TorqueResult:
    """Torques of ``count`` DIs on a spinning tail by every model (SI).

    Attributes
    ----------
    area_m2 : float
        Frontal area ``A`` of one DI.
    radial_extent_m : (float, float)
        ``(L1, L0)``, inner and outer radius of the outline.
    cd, omega_rad_per_s, tail_radius_m, count, rho_kg_per_m3
        The inputs.
    tau_point_Nm, tau_distributed_Nm, tau_amv_Nm : float
        Point, distributed and mass-averaged-velocity torques.
    u_mass_avg_m_per_s : float
        ``U_avg``.
    lever_arm_m : float
        ``R = U_avg / omega``, from the rotation axis.
    lever_arm_from_inner_edge_m : float
        ``R - L1``, the lever arm as the published closed form measures it.
    width_profile : ((k,) float, (k,) float)
        Knots ``l`` and chords ``w(l)`` of the outline, metres.
    measured_torque_Nm, cd_effective : float or None
        A measured torque and its effective coefficient.
    pendulum_moment_Nm : float or None
        Gravity moment ``M_g`` of the pendulum at horizontal.
    max_balance_angle_deg : float or None
        ``theta_max`` for the mass-averaged-velocity torque (the headline).
    max_balance_angle_by_model_deg : dict or None
        ``theta_max`` per model: ``point``, ``distributed``, ``amv`` and,
        with a measured torque, ``measured``.
    rights_from_any_angle : bool or None
        The headline torque is at least ``M_g``: the angle is capped at 90.
    """

    area_m2: float
    radial_extent_m: tuple[float, float]
    cd: float
    omega_rad_per_s: float
    tail_radius_m: float
    count: int
    rho_kg_per_m3: float
    tau_point_Nm: float
    tau_distributed_Nm: float
    u_mass_avg_m_per_s: float
    lever_arm_m: float
    lever_arm_from_inner_edge_m: float
    tau_amv_Nm: float
    width_profile: tuple[tuple[float, ...], tuple[float, ...]]
    measured_torque_Nm: float | None = None
    cd_effective: float | None = None
    pendulum_moment_Nm: float | None = None
    max_balance_angle_deg: float | None = None
    max_balance_angle_by_model_deg: dict | None = field(default=None, compare=False)
    rights_from_any_angle: bool | None = None

    def to_record(self) -> dict:
        """Plain-data record (SI, unit in the key names)."""
        record = {
            "area_m2": self.area_m2,
            "radial_extent_m": [self.radial_extent_m[0], self.radial_extent_m[1]],
            "cd": self.cd,
            "omega_rad_per_s": self.omega_rad_per_s,
            "tail_radius_m": self.tail_radius_m,
            "count": self.count,
            "rho_kg_per_m3": self.rho_kg_per_m3,
            "tau_point_Nm": self.tau_point_Nm,
            "tau_distributed_Nm": self.tau_distributed_Nm,
            "u_mass_avg_m_per_s": self.u_mass_avg_m_per_s,
            "lever_arm_m": self.lever_arm_m,
            "lever_arm_from_inner_edge_m": self.lever_arm_from_inner_edge_m,
            "tau_amv_Nm": self.tau_amv_Nm,
        }
        if self.measured_torque_Nm is not None:
            record["measured_torque_Nm"] = self.measured_torque_Nm
            record["cd_effective"] = self.cd_effective
        if self.pendulum_moment_Nm is not None:
            record["pendulum_moment_Nm"] = self.pendulum_moment_Nm
            record["max_balance_angle_deg"] = self.max_balance_angle_deg
            record["max_balance_angle_by_model_deg"] = dict(self.max_balance_angle_by_model_deg)
            record["rights_from_any_angle"] = self.rights_from_any_angle
        record["width_profile"] = {"radius_m": list(self.width_profile[0]),
                                   "chord_m": list(self.width_profile[1])}
        return record


def polygon_torques(placed_polygon, *, cd: float, omega_rad_per_s: float, tail_radius_m: float,
                    count: int = 2, rho_kg_per_m3: float = RHO_AIR_KG_PER_M3,
                    measured_torque_Nm: float | None = None,
                    pendulum_moment_Nm: float | None = None) -> TorqueResult:
    """Torques of any convex frontal outline already placed on the tail.

    Parameters
    ----------
    placed_polygon : (m, 2) float, metres
        Convex outline in tail coordinates: ``x`` is the radius from the
        rotation axis, ``y`` runs across the tail (``drag_inducers.layout``).
        It must lie at ``x > 0``.
    cd : float
        Drag coefficient of the DI.
    omega_rad_per_s : float
        Tail speed.
    tail_radius_m : float
        Radius ``L`` of the DI centre, where the point model puts the drag;
        it must lie within the outline's radial extent.
    count : int
        Number of identical DIs on the tail.
    rho_kg_per_m3 : float
    measured_torque_Nm : float, optional
        Measured torque of all DIs; adds ``cd_effective``.
    pendulum_moment_Nm : float, optional
        Gravity moment ``M_g`` of the pendulum; adds the balance angles.

    Raises
    ------
    InvalidDesign
        For a non-positive ``cd``, ``omega_rad_per_s``, ``rho_kg_per_m3``,
        ``tail_radius_m`` or torque, a ``count`` that is not an integer >= 1,
        an outline that is not convex or crosses the rotation axis
        (``placed_polygon``), a DI centre outside the outline
        (``tail_radius_m``), or a measured torque whose effective C_d is above
        :data:`~geomtools.validate.MAX_CD` (``measured_torque_Nm``).
    """
    cd = require_cd("cd", cd, "drag coefficient Cd")
    omega = require_positive("omega_rad_per_s", omega_rad_per_s, "tail speed omega", "rad/s")
    L = require_positive("tail_radius_m", tail_radius_m, "tail radius L", "m")
    n = require_di_count(count)
    rho = require_positive("rho_kg_per_m3", rho_kg_per_m3, "air density", "kg/m^3")
    if measured_torque_Nm is not None:
        measured_torque_Nm = require_positive("measured_torque_Nm", measured_torque_Nm, "measured torque", "N m")
    if pendulum_moment_Nm is not None:
        pendulum_moment_Nm = require_positive("pendulum_moment_Nm", pendulum_moment_Nm,
                                       "pendulum gravity moment", "N m")

    try:
        radius, chord = chord_profile(placed_polygon)
    except ValueError as exc:
        raise InvalidDesign("placed_polygon", str(exc)) from exc
    inner, outer = float(radius[0]), float(radius[-1])
    if inner <= 0:
        raise InvalidDesign(
            "placed_polygon",
            f"outline reaches radius {inner * 1e3:.4g} mm, across the rotation axis (must stay > 0)")
    if not inner <= L <= outer:
        raise InvalidDesign(
            "tail_radius_m",
            f"DI centre L = {L * 1e3:.4g} mm lies outside the outline's radial extent "
            f"[{inner * 1e3:.4g}, {outer * 1e3:.4g}] mm")

    # Moments M_k = int l^k w(l) dl: M0 is the area, M1 = int U dA / omega,
    # M2 = int U^2 dA / omega^2, M3 the lever-weighted strip drag.
    m0, m1, m2, m3 = (chord_moment(placed_polygon, k) for k in range(4))
    area = m0
    q = n * 0.5 * rho * cd  # torque per (speed^2 x area x lever) of all DIs

    # Point model: F = 0.5 rho Cd (omega L)^2 A per DI, acting at L.
    tau_point = q * (omega * L) ** 2 * area * L
    # Distributed: the strip w dl at radius l carries 0.5 rho Cd (omega l)^2 w dl
    # with lever l, so the torque is the l^3 moment of w.
    tau_dist = q * omega ** 2 * m3
    # Mass-averaged velocity: U weighted by the volume flux U dA through each
    # strip, U_avg = int U^2 dA / int U dA = omega M2 / M1; its radius
    # R = U_avg / omega is where the point model would put the drag.
    u_avg = omega * m2 / m1
    lever = m2 / m1
    tau_amv = q * u_avg ** 2 * area * lever

    cd_e = None
    if measured_torque_Nm is not None:
        cd_e = effective_cd(measured_torque_Nm, area, omega, L, n, rho)
        if not cd_e <= MAX_CD:
            # No drag the DIs can give at this operating point: most often a
            # torque in N m typed as mN m, or one measured at another speed.
            raise InvalidDesign(
                "measured_torque_Nm",
                f"a measured torque of {measured_torque_Nm:g} N m ({measured_torque_Nm * 1e3:g} mN m) implies an "
                f"effective C_d of {cd_e:.4g} for {n} DI(s) of {area * 1e4:.4g} cm^2 at omega = {omega:g} rad/s, "
                f"L = {L * 100:g} cm: above {MAX_CD:g}, beyond any drag coefficient (a torque in N m given as "
                f"mN m, or measured at another speed?)")

    angle = by_model = rights = None
    if pendulum_moment_Nm is not None:
        torques = {TorqueModel.POINT: tau_point, TorqueModel.DISTRIBUTED: tau_dist, TorqueModel.AMV: tau_amv}
        if measured_torque_Nm is not None:
            torques[MEASURED_KEY] = measured_torque_Nm
        by_model = {str(name): max_balance_angle_deg(tau, pendulum_moment_Nm)
                    for name, tau in torques.items()}
        angle = by_model[TorqueModel.AMV]
        rights = bool(tau_amv >= pendulum_moment_Nm)

    return TorqueResult(
        area_m2=float(area),
        radial_extent_m=(inner, outer),
        cd=cd,
        omega_rad_per_s=omega,
        tail_radius_m=L,
        count=n,
        rho_kg_per_m3=rho,
        tau_point_Nm=float(tau_point),
        tau_distributed_Nm=float(tau_dist),
        u_mass_avg_m_per_s=float(u_avg),
        lever_arm_m=float(lever),
        lever_arm_from_inner_edge_m=float(lever - inner),
        tau_amv_Nm=float(tau_amv),
        width_profile=(tuple(float(v) for v in radius), tuple(float(v) for v in chord)),
        measured_torque_Nm=measured_torque_Nm,
        cd_effective=None if cd_e is None else float(cd_e),
        pendulum_moment_Nm=pendulum_moment_Nm,
        max_balance_angle_deg=angle,
        max_balance_angle_by_model_deg=by_model,
        rights_from_any_angle=rights,
    )


def tail_torques(frame: FrameDesign, style, *, cd: float, omega_rad_per_s: float,
                 tail_radius_m: float = 0.05, count: int = 2,
                 rho_kg_per_m3: float = RHO_AIR_KG_PER_M3,
                 measured_torque_Nm: float | None = None,
                 pendulum_moment_Nm: float | None = None) -> TorqueResult:
    """Torques of ``count`` DIs with a T frame, placed in a connection style.

    Parameters
    ----------
    frame : FrameDesign
    style : ConnectionStyle or anything ``ConnectionStyle.parse`` reads
    tail_radius_m : float
        Radius ``L`` of each DI centre, metres (5 cm on the published rig).
    cd, omega_rad_per_s, count, rho_kg_per_m3, measured_torque_Nm, pendulum_moment_Nm
        As for :func:`polygon_torques`.

    Raises
    ------
    InvalidDesign
        As :func:`polygon_torques`; ``tail_radius_m`` also when the DI's inner
        edge would cross the rotation axis, ``style`` for an unknown style.
    """
    L = require_positive("tail_radius_m", tail_radius_m, "tail radius L", "m")
    _radial_extent_m(frame, style, L)
    return polygon_torques(
        _placed_polygon(frame, style, L), cd=cd, omega_rad_per_s=omega_rad_per_s,
        tail_radius_m=L, count=count, rho_kg_per_m3=rho_kg_per_m3,
        measured_torque_Nm=measured_torque_Nm, pendulum_moment_Nm=pendulum_moment_Nm)
