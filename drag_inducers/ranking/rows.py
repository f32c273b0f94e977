"""What goes into a ranking: the operating point, one row per design, the metric.

An :class:`OperatingPoint` says where the tail runs; a :class:`RankRow`
gives one design (its frame, connection style and C_d, where the C_d came
from, and the status of the stage that made it).  Both check their values
on construction, so :func:`drag_inducers.ranking.rank.rank_designs` never meets
a bad one.

Choices, stated once:

* The metrics are the torques of the models of spec section 6
  (:class:`~drag_inducers.ranking.torque.TorqueModel`, :data:`METRICS`) and
  ``tau_cfd`` (:data:`CFD_METRIC`), the torque a CFD case of the design's
  tail spinning in still air gives (:class:`TailTorque`, from a tail case of
  ``aerotail cfd tail-case``).  The default, ``tau_amv``, is the
  mass-averaged-velocity torque: the spec reports it cut the mean error of
  the analytical estimates against the rig from 14.4 % to 6.6 %, so it is
  the best stand-in among the models for the torque a design really gives.
* A row's C_d gives the models' torques; its tail case, when it has one,
  gives ``tau_cfd`` beside them.  A row may have either or both: ranked by a
  model it needs a C_d, ranked by ``tau_cfd`` a finished tail case.
* Rows whose status is not one of :data:`RANKABLE_STATUSES` (a failed or
  unfinished CFD case, a row without C_d) keep their status and get no torque
  and no rank.  ``not_converged`` is ranked: the case reached its iteration
  cap and its C_d is the mean of the last window.
* A C_d must be a finite number in (0, 10] (``geomtools.validate.MAX_CD``),
  referred to the frame's frontal area within :data:`AREA_REL_TOL`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.ranking.torque import TorqueModel, require_di_count
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.errors import InvalidDesign
from geomtools.validate import require_cd, require_finite, require_positive

__all__ = [
    "AREA_REL_TOL",
    "CFD_METRIC",
    "CFD_WORDS",
    "DEFAULT_METRIC",
    "FINISHED_TAIL_STATUSES",
    "METRICS",
    "RANKABLE_STATUSES",
    "RANK_METRICS",
    "OperatingPoint",
    "RankRow",
    "TailTorque",
    "check_metric",
    "metric_words",
]

#: The models' metrics: the torque of each model of spec section 6.
METRICS = tuple(model.metric for model in TorqueModel)
#: The metric of the CFD torque of a design's spinning tail (a tail case).
CFD_METRIC = "tau_cfd"
#: How a text names the CFD's torque.
CFD_WORDS = "CFD of the spinning tail"
#: Every metric a ranking may be by: the models', then the CFD's.
RANK_METRICS = (*METRICS, CFD_METRIC)
#: The metric a ranking is by unless told (see the module notes).
DEFAULT_METRIC = TorqueModel.AMV.metric

#: Statuses of a tail case that give a torque: it ran to the stopping rule
#: or to its iteration cap (``cfd_cases.records.CaseState``).
FINISHED_TAIL_STATUSES = frozenset({"converged", "not_converged"})

#: Statuses whose C_d is ranked: a C_d given by hand or from a table (``ok``)
#: and CFD cases that finished (``converged``, ``not_converged``).
RANKABLE_STATUSES = frozenset({"ok", "converged", "not_converged"})

#: Largest relative difference allowed between the area a C_d refers to and
#: the frame's frontal area, which the torque models use.  A CFD case or a
#: table rounds the area; a C_d referred to another area would need a
#: rescaling the user should decide on, so it is refused rather than guessed.
AREA_REL_TOL = 0.01


def check_metric(metric) -> str:
    """``metric`` as the metric string if it is one of :data:`RANK_METRICS`
    (a :class:`~drag_inducers.ranking.torque.TorqueModel` stands for its metric).

    Raises
    ------
    InvalidDesign
        ``metric``, listing the metrics.
    """
    # A dictionary look-up: a ranking checks its metric once per design and record.
    if isinstance(metric, TorqueModel):
        return metric.metric
    if isinstance(metric, str) and metric in _KNOWN_METRICS:
        return _KNOWN_METRICS[metric]
    raise InvalidDesign("metric", f"ranking metric must be one of {', '.join(RANK_METRICS)}, got {metric!r}")


_KNOWN_METRICS = {metric: metric for metric in RANK_METRICS}


def metric_words(metric) -> str:
    """How a text names the torque of ``metric``: ``"mass-averaged velocity
    model"``, ``"point model"``, ..., or ``"CFD of the spinning tail"``."""
    metric = check_metric(metric)
    if metric == CFD_METRIC:
        return CFD_WORDS
    return f"{TorqueModel.from_metric(metric).words} model"


@dataclass(frozen=True)
class OperatingPoint:
    """Where the tail runs: speed, DI radius, DI count, air, and the pendulum.

    Parameters
    ----------
    omega_rad_per_s : float
        Tail speed, rad/s.
    tail_radius_m : float
        Distance ``L`` of each DI centre from the rotation axis, m.
    count : int
        Number of identical DIs on the tail (two on the rig).
    rho_kg_per_m3 : float
        Air density.
    pendulum_moment_Nm : float, optional
        Gravity moment ``M_g`` of the pendulum at horizontal; adds the
        balancing angle ``asin(tau / M_g)`` to every ranked design.

    Raises
    ------
    InvalidDesign
        For a value that is not a positive finite number (a count that is
        not an integer from 1 to ``drag_inducers.ranking.torque.MAX_DI_COUNT``), the
        field named as here.
    """

    omega_rad_per_s: float
    tail_radius_m: float = 0.05
    count: int = 2
    rho_kg_per_m3: float = RHO_AIR_KG_PER_M3
    pendulum_moment_Nm: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "omega_rad_per_s",
             require_positive("omega_rad_per_s", self.omega_rad_per_s, "tail speed omega", "rad/s"))
        set_(self, "tail_radius_m", require_positive("tail_radius_m", self.tail_radius_m, "tail radius L", "m"))
        set_(self, "count", require_di_count(self.count))
        set_(self, "rho_kg_per_m3", require_positive("rho_kg_per_m3", self.rho_kg_per_m3, "air density", "kg/m^3"))
        if self.pendulum_moment_Nm is not None:
            set_(self, "pendulum_moment_Nm",
                 require_positive("pendulum_moment_Nm", self.pendulum_moment_Nm, "pendulum gravity moment", "N m"))

    def to_record(self) -> dict:
        return {"omega_rad_per_s": self.omega_rad_per_s, "tail_radius_m": self.tail_radius_m,
                "count": self.count, "rho_kg_per_m3": self.rho_kg_per_m3,
                "pendulum_moment_Nm": self.pendulum_moment_Nm}


@dataclass(frozen=True)
class TailTorque:
    """The CFD torque of a design's tail spinning in still air: what a tail
    case (``cfd_cases.rotor_results.rotor_result``) gives the ranking.

    Parameters
    ----------
    status : str
        The tail case's state (``converged``, ``not_converged``, ``failed``,
        ``pending``, ``running``) or another word for one that gave no torque
        (``submitted``).
    torque_Nm : float or None
        Drag torque of the whole tail (both DIs, rod and hub), positive when
        it opposes the spin, N m: the mean over the case's stopping window.
        Required, and only allowed, when ``status`` is one of
        :data:`FINISHED_TAIL_STATUSES`.
    uncertainty_Nm : float, optional
        Its numerical uncertainty, N m (``torque_uncertainty_Nm``), >= 0.
    uncertainty_source : str, optional
        Where that came from (``torque_uncertainty_source``).
    parts_Nm : dict of str to float, optional
        The torque by part (``"di"``, ``"rod_hub"``), N m, on the same window.
    omega_rad_per_s : float, optional
        The spin the case ran at (its sign is the sense; the ranking compares
        ``|omega|`` with its operating point).
    di_radius_m : float, optional
        Distance of the DI centres from the axis, m.
    di_count : int, optional
        How many DIs the tail carries.
    origin : str, optional
        The tail case folder.
    reason : str, optional
        Why a failed case gave no torque.
    preset : str, optional
        The case's mesh preset.
    rho_kg_per_m3 : float, optional
        Density of the air the case ran in, kg/m^3.

    Raises
    ------
    InvalidDesign
        ``tail_case``, quoting the value: an empty status, a finished case
        without a positive finite torque (a torque that does not oppose the
        spin is no drag torque) or an unfinished one with a torque, an
        uncertainty that is negative, not finite or without a torque, a part
        torque that is not finite, an omega that is zero or not finite, a DI
        radius that is not positive or a DI count that is not a whole number
        from 1 to 16.
    """

    status: str
    torque_Nm: float | None = None
    uncertainty_Nm: float | None = None
    uncertainty_source: str | None = None
    parts_Nm: dict = field(default_factory=dict)
    omega_rad_per_s: float | None = None
    di_radius_m: float | None = None
    di_count: int | None = None
    origin: str | None = None
    reason: str | None = None
    preset: str | None = None
    rho_kg_per_m3: float | None = None

    def __post_init__(self):
        where = f"tail case {self.origin}" if self.origin else "tail case"

        def refuse(message):
            raise InvalidDesign("tail_case", f"{where}: {message}")

        if not isinstance(self.status, str) or not self.status.strip():
            refuse(f"status must be a non-empty string, got {self.status!r}")
        if self.finished:
            if self.torque_Nm is None:
                refuse(f"status {self.status!r} is finished and needs a torque, got none")
            try:
                torque = require_finite("torque_Nm", self.torque_Nm, "tail torque")
            except InvalidDesign as exc:
                refuse(str(exc))
            if torque <= 0:
                refuse(f"its torque {torque:g} N m does not oppose the spin; a drag torque is positive")
            object.__setattr__(self, "torque_Nm", torque)
        elif self.torque_Nm is not None:
            refuse(f"status {self.status!r} gives no torque, got {self.torque_Nm!r}")
        if self.uncertainty_Nm is not None:
            if self.torque_Nm is None:
                refuse(f"a torque uncertainty of {self.uncertainty_Nm!r} is given but no torque")
            try:
                spread = require_finite("uncertainty_Nm", self.uncertainty_Nm, "tail torque uncertainty")
            except InvalidDesign as exc:
                refuse(str(exc))
            if spread < 0:
                refuse(f"the torque uncertainty must not be negative, got {spread:g} N m")
            object.__setattr__(self, "uncertainty_Nm", spread)
        parts = {}
        for name, value in dict(self.parts_Nm or {}).items():
            try:
                parts[str(name)] = require_finite("parts_Nm", value, f"torque of part {name}")
            except InvalidDesign as exc:
                refuse(str(exc))
        object.__setattr__(self, "parts_Nm", parts)
        if self.omega_rad_per_s is not None:
            try:
                omega = require_finite("omega_rad_per_s", self.omega_rad_per_s, "tail case omega")
            except InvalidDesign as exc:
                refuse(str(exc))
            if omega == 0:
                refuse("its omega is 0 rad/s")
            object.__setattr__(self, "omega_rad_per_s", omega)
        if self.di_radius_m is not None:
            try:
                object.__setattr__(self, "di_radius_m",
                                   require_positive("di_radius_m", self.di_radius_m, "DI radius", "m"))
            except InvalidDesign as exc:
                refuse(str(exc))
        if self.di_count is not None:
            try:
                object.__setattr__(self, "di_count", require_di_count(self.di_count))
            except InvalidDesign as exc:
                refuse(str(exc))
        if self.rho_kg_per_m3 is not None:
            try:
                object.__setattr__(self, "rho_kg_per_m3",
                                   require_positive("rho_kg_per_m3", self.rho_kg_per_m3, "air density", "kg/m^3"))
            except InvalidDesign as exc:
                refuse(str(exc))

    @property
    def finished(self) -> bool:
        """The tail case ran to its end: it gives a torque."""
        return self.status in FINISHED_TAIL_STATUSES

    def to_record(self) -> dict:
        return {"status": self.status, "torque_Nm": self.torque_Nm, "uncertainty_Nm": self.uncertainty_Nm,
                "uncertainty_source": self.uncertainty_source, "parts_Nm": dict(self.parts_Nm),
                "omega_rad_per_s": self.omega_rad_per_s, "di_radius_m": self.di_radius_m,
                "di_count": self.di_count, "origin": self.origin, "reason": self.reason, "preset": self.preset,
                "rho_kg_per_m3": self.rho_kg_per_m3}


@dataclass(frozen=True)
class RankRow:
    """One design going into the ranking.

    Parameters
    ----------
    design : str
        Design name, unique in a ranking (``"a.1"``).
    frame : FrameDesign
    style : ConnectionStyle or anything ``ConnectionStyle.parse`` reads
    cd : float or None
        Drag coefficient referred to the frame's frontal area, in
        ``(0, MAX_CD]``; required when ``status`` is rankable.
    cd_source : str
        Where the C_d came from (``"cfd (ci preset)"``, ``"csv"``).
    status : str
        ``"ok"``, a CFD case state (``converged``, ``not_converged``,
        ``failed``, ``pending``, ``running``) or another word for a row
        that is not ranked (``"no_cd"``).
    reference_area_m2 : float, optional
        Area the C_d refers to, if the source states it; it must agree with
        the frame's frontal area within :data:`AREA_REL_TOL`.
    reason : str, optional
        Why the row is not ranked (a failed case's reason).
    origin : str, optional
        Where the row was read (a case folder, ``file.csv:3``).
    cd_uncertainty : float, optional
        Uncertainty of ``cd``, in its units (``cfd_cases.results``'s
        ``cd_uncertainty``); None when it is not known (a catalogue C_d, one
        typed into a study file): the row is then neither separated from the
        others nor not (``drag_inducers.ranking.separation``).
    cd_uncertainty_source : str, optional
        Where the uncertainty came from (``"preset ci"``, ``"gci ..."``).
    tail : TailTorque, optional
        The design's tail case: its CFD torque (metric ``tau_cfd``), shown
        beside the models' torques.  A row with a tail case and no C_d
        (status ``"no_cd"``) is ranked by ``tau_cfd`` only.

    Raises
    ------
    InvalidDesign
        ``design`` for an empty name, ``frame`` for a frame that is not a
        ``FrameDesign``, ``style`` for an unknown style, ``status`` for an
        empty status, ``cd`` for a rankable row without a C_d or a C_d
        that is not a finite number in ``(0, MAX_CD]``,
        ``frontal_area_m2`` for a reference area that is not the frame's,
        ``cd_uncertainty`` for one that is not a finite number >= 0 or is
        given without a C_d, ``tail_case`` for a tail that is not a
        :class:`TailTorque`.  Each message names the design.
    """

    design: str
    frame: FrameDesign
    style: ConnectionStyle
    cd: float | None
    cd_source: str
    status: str = "ok"
    reference_area_m2: float | None = None
    reason: str | None = None
    origin: str | None = None
    cd_uncertainty: float | None = None
    cd_uncertainty_source: str | None = None
    tail: TailTorque | None = None

    def __post_init__(self):
        if not isinstance(self.design, str) or not self.design.strip():
            raise InvalidDesign("design", f"design name must be a non-empty string, got {self.design!r}")
        object.__setattr__(self, "design", self.design.strip())
        who = f"design {self.design}"
        if not isinstance(self.frame, FrameDesign):
            raise InvalidDesign("frame", f"{who}: frame must be a FrameDesign, got {type(self.frame).__name__}")
        try:
            object.__setattr__(self, "style", ConnectionStyle.parse(self.style))
        except InvalidDesign as exc:
            raise InvalidDesign("style", f"{who}: {exc}") from exc
        if not isinstance(self.status, str) or not self.status.strip():
            raise InvalidDesign("status", f"{who}: status must be a non-empty string, got {self.status!r}")
        if self.cd is None:
            if self.rankable:
                raise InvalidDesign("cd", f"{who}: status {self.status!r} is ranked and needs a C_d, got none")
        else:
            try:
                object.__setattr__(self, "cd", require_cd("cd", self.cd, "drag coefficient C_d"))
            except InvalidDesign as exc:
                raise InvalidDesign("cd", f"{who}: {exc}") from exc
        if self.reference_area_m2 is not None:
            try:
                area = require_positive("frontal_area_m2", self.reference_area_m2, "reference area", "m^2")
            except InvalidDesign as exc:
                raise InvalidDesign("frontal_area_m2", f"{who}: {exc}") from exc
            frame_area = self.frame.frontal_area_m2
            if abs(area - frame_area) > AREA_REL_TOL * frame_area:
                raise InvalidDesign(
                    "frontal_area_m2",
                    f"{who}: its C_d refers to an area of {area * 1e4:.4g} cm^2 but the frame's frontal area "
                    f"is {frame_area * 1e4:.4g} cm^2 (they must agree within {AREA_REL_TOL:.0%}); "
                    "rescale the C_d to the frame's area or fix the area")
            object.__setattr__(self, "reference_area_m2", area)
        if self.cd_uncertainty is not None:
            if self.cd is None:
                raise InvalidDesign("cd_uncertainty", f"{who}: a C_d uncertainty of {self.cd_uncertainty!r} "
                                                      "is given but no C_d")
            try:
                spread = require_finite("cd_uncertainty", self.cd_uncertainty, "C_d uncertainty")
            except InvalidDesign as exc:
                raise InvalidDesign("cd_uncertainty", f"{who}: {exc}") from exc
            if spread < 0:
                raise InvalidDesign("cd_uncertainty", f"{who}: the C_d uncertainty must not be negative, "
                                                      f"got {spread:g}")
            object.__setattr__(self, "cd_uncertainty", spread)
        if self.cd_uncertainty_source is not None and not isinstance(self.cd_uncertainty_source, str):
            raise InvalidDesign("cd_uncertainty_source", f"{who}: the source of the C_d uncertainty must be text, "
                                                         f"got {self.cd_uncertainty_source!r}")
        if self.tail is not None and not isinstance(self.tail, TailTorque):
            raise InvalidDesign("tail_case", f"{who}: a tail case must be a TailTorque, got "
                                             f"{type(self.tail).__name__}")

    @property
    def rankable(self) -> bool:
        """The row's status is one whose C_d is ranked (by the models)."""
        return self.status in RANKABLE_STATUSES

    @property
    def tail_torque_Nm(self) -> float | None:
        """The CFD torque of the row's tail case, N m; None without a finished one."""
        return None if self.tail is None else self.tail.torque_Nm

    def rankable_by(self, metric) -> bool:
        """The row has what ``metric`` ranks: a ranked C_d for a model, a
        finished tail case for ``tau_cfd``."""
        if check_metric(metric) == CFD_METRIC:
            return self.tail_torque_Nm is not None
        return self.rankable
