"""Solids of a T-frame drag inducer and of the tail that carries two of them.

Frames in the DI's own frame: the frame centre line lies in z = 0, rib 0 along
+x, the film opening in the same plane, the cup bulging to +z.

The tail (spec section 5) lies along x with the rotation axis along y through
the origin.  Spinning about +y at omega, a point at (x, 0, 0) moves with
velocity -omega x z_hat: the DI at +L moves towards -z and meets air flowing
to +z, into its open side; the DI at -L is the first one turned by pi about y,
so it opens towards +z and moves towards +z.  Both drag torques add.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from manifold3d import Manifold

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle, placement_angle_rad
from geomtools.errors import InvalidDesign
from geomtools.solids import (
    JOINT_BALL_SCALE,
    JOINT_INSET,
    ball,
    rod_network,
    difference,
    placed,
    rod,
    rotation_y,
    rotation_z,
    union,
)
from geomtools.validate import require_positive


@dataclass(frozen=True)
class TailDesign:
    """The printed tail body and the mount on each frame.

    Parameters
    ----------
    tail_radius_m : float
        L, rotation axis to each DI centre (the tail's half length).
    rod_diameter_m : float
        Round tail rod, also the rod a separately printed frame's socket takes.
    hub_diameter_m, hub_length_m : float
        Hub on the rotation axis (its axis along y).
    shaft_diameter_m : float
        Bore of the hub for the motor shaft.
    socket_length_m : float
        Length of the mount socket at a frame's centre, along the tail.
    fit_clearance_m : float
        Radial clearance of the socket bore over the rod.
    socket_wall_m : float
        Wall of the socket round its bore.
    """

    tail_radius_m: float = 0.05
    rod_diameter_m: float = 0.003
    hub_diameter_m: float = 0.008
    hub_length_m: float = 0.006
    shaft_diameter_m: float = 0.0015
    socket_length_m: float = 0.008
    fit_clearance_m: float = 0.0002
    socket_wall_m: float = 0.0008

    def __post_init__(self):
        for name, value in asdict(self).items():
            require_positive(name, value, name, "m")
        if self.shaft_diameter_m >= self.hub_diameter_m:
            raise InvalidDesign("shaft_diameter_m", f"shaft bore {self.shaft_diameter_m * 1e3:.3g} mm must be "
                                f"smaller than the hub {self.hub_diameter_m * 1e3:.3g} mm")
        if self.rod_diameter_m >= self.hub_diameter_m:
            raise InvalidDesign("rod_diameter_m", f"tail rod {self.rod_diameter_m * 1e3:.3g} mm must be thinner "
                                f"than the hub {self.hub_diameter_m * 1e3:.3g} mm")

    @property
    def socket_outer_radius_m(self) -> float:
        return self.rod_diameter_m / 2 + self.fit_clearance_m + self.socket_wall_m

    def check_frame(self, frame: FrameDesign, style: ConnectionStyle) -> None:
        """The tail must clear the hub and the DIs must not cross the axis."""
        inner = inner_reach_m(frame, style)
        if self.tail_radius_m - inner <= self.hub_diameter_m / 2:
            raise InvalidDesign(
                "tail_radius_m",
                f"tail radius L = {self.tail_radius_m * 1e3:.4g} mm puts the DI's inner edge at "
                f"{(self.tail_radius_m - inner) * 1e3:.4g} mm from the axis, inside the hub "
                f"(radius {self.hub_diameter_m / 2 * 1e3:.3g} mm)")
        free_gap = frame.tip_gap_m - frame.section_diameter_m
        if style is ConnectionStyle.BETWEEN_RIBS and frame.n_ribs > 2 and free_gap < 2 * self.socket_outer_radius_m:
            room = (f"leave only {free_gap * 1e3:.3g} mm free" if free_gap >= 0
                    else f"overlap by {-free_gap * 1e3:.3g} mm")
            raise InvalidDesign(
                "style",
                f"connection style 1 runs the tail between two neighbouring rim tips, but their tubes "
                f"{room} (tip gap {frame.tip_gap_m * 1e3:.3g} mm, section {frame.section_diameter_m * 1e3:.3g} mm); "
                f"the socket needs {2 * self.socket_outer_radius_m * 1e3:.3g} mm: use style 2")
        if self.socket_length_m >= self.tail_radius_m - self.hub_diameter_m / 2:
            raise InvalidDesign("socket_length_m", f"socket {self.socket_length_m * 1e3:.3g} mm is longer than "
                                "the free tail between hub and DI")


def inner_reach_m(frame: FrameDesign, style: ConnectionStyle) -> float:
    """How far the frame polygon reaches from its centre towards the axis."""
    angle = placement_angle_rad(frame.n_ribs, style)
    poly = frame.polygon()
    x = np.cos(angle) * poly[:, 0] - np.sin(angle) * poly[:, 1]
    return float(-x.min())


def mount_direction(frame: FrameDesign, style: ConnectionStyle) -> np.ndarray:
    """Unit vector (3,) in the DI's frame pointing at the rotation axis."""
    angle = placement_angle_rad(frame.n_ribs, style)
    # The placement turns the DI by `angle`; the axis is along -x after it.
    return np.array([-math.cos(angle), math.sin(angle), 0.0])


@dataclass(frozen=True)
class JointTolerances:
    """When two joints of a frame's rod network are one."""

    #: Joint coordinates, metres, are compared rounded to this many decimals
    #: (1 pm): a rim tip moved onto its neighbour's is then the same joint.
    merge_decimals: int = 12


JOINT_TOL = JointTolerances()


#: Neighbouring rim tips closer than this share of the section radius, centre
#: line to centre line, fuse in print: the frame bridges them with a rod of
#: its section (closer than TIP_MERGE_SHARE, too short for a rod, they meet at
#: their midpoint).  Left apart, two tubes almost touching, or just touching,
#: make sliver facets and tangencies no boolean resolves reliably.
TIP_FUSE_SHARE = 2.5
TIP_MERGE_SHARE = 2 * JOINT_INSET + 0.1


def rim_tips_fused(frame: FrameDesign) -> bool:
    """Whether the printed frame joins neighbouring rim tips (see TIP_FUSE_SHARE)."""
    return frame.n_ribs > 2 and frame.tip_gap_m < TIP_FUSE_SHARE * frame.section_diameter_m / 2


def socket_length_m(frame: FrameDesign, style: ConnectionStyle, tail: TailDesign) -> float:
    """Length of the mount socket from the DI centre towards the axis.

    In style 2 the tail runs along rib 0, so the socket swallows that rib and
    runs through rim 0: the bore then splits the rim into two halves held by
    the socket wall (a shorter socket would sever the rest of rib 0).  In
    style 1 the socket sits between two ribs and has the design's length.
    """
    if style is ConnectionStyle.ALONG_RIB:
        return frame.rib_m + tail.socket_outer_radius_m
    return tail.socket_length_m


def frame_network(frame: FrameDesign) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """The joints and rods of a T frame's centre lines, in the DI's frame.

    Joint 0 is the centre, then per rib its tip, P(-) and P(+); rim tips
    that fuse in print (:func:`rim_tips_fused`) are bridged by a rod, or
    moved onto their midpoint when too close for one.  Joints that coincide
    (to :data:`JOINT_TOL`) are one.

    Returns
    -------
    points : (p, 3) float, metres
        In z = 0.
    edges : list of (int, int)
        Pairs of joint indices, one per rod.
    """
    r = frame.section_diameter_m / 2
    ends = frame.rim_endpoints()
    n = frame.n_ribs
    joints = [np.zeros(2)]
    edges = []
    for k in range(n):
        base = 1 + 3 * k
        joints += [ends[k].mean(axis=0), ends[k, 0], ends[k, 1]]
        edges += [(0, base), (base + 1, base), (base, base + 2)]
    joints = np.asarray(joints)
    fused = rim_tips_fused(frame)
    for k in range(n if fused else 0):
        plus, minus = 1 + 3 * k + 2, 1 + 3 * ((k + 1) % n) + 1
        if frame.tip_gap_m < TIP_MERGE_SHARE * r:
            # Too close for a rod between them: both tips move to their
            # midpoint, by less than TIP_MERGE_SHARE / 2 of the radius.
            mid = 0.5 * (joints[plus] + joints[minus])
            joints[plus] = joints[minus] = mid
        else:
            edges.append((plus, minus))
    points = np.column_stack([joints, np.zeros(len(joints))])
    points, inverse = np.unique(np.round(points, JOINT_TOL.merge_decimals), axis=0, return_inverse=True)
    return points, [(int(inverse[i]), int(inverse[j])) for i, j in edges]


@dataclass(frozen=True)
class Socket:
    """The mount socket at a frame's centre, in the DI's frame (metres).

    Attributes
    ----------
    direction : (3,) float
        Unit vector from the DI centre towards the rotation axis.
    start, end : (3,) float
        The socket tube's axis: it starts inset in the centre ball and ends
        where the tail leaves the frame.
    radius_m, ball_radius_m : float
        The tube's outer radius and that of the ball at the centre.
    bore_start, bore_end : (3,) float
        The bore's axis (separately printed frames): it runs out through
        the socket's end.
    bore_radius_m : float
    """

    direction: np.ndarray
    start: np.ndarray
    end: np.ndarray
    radius_m: float
    ball_radius_m: float
    bore_start: np.ndarray
    bore_end: np.ndarray
    bore_radius_m: float


def socket(frame: FrameDesign, style: ConnectionStyle, tail: TailDesign) -> Socket:
    """The mount socket of a frame on ``tail`` (see :func:`socket_length_m`)."""
    direction = mount_direction(frame, style)
    outer_r = tail.socket_outer_radius_m
    length = socket_length_m(frame, style, tail)
    end = direction * length
    bore_depth = length - outer_r
    return Socket(direction=direction, start=direction * JOINT_INSET * outer_r, end=end, radius_m=outer_r,
                  ball_radius_m=JOINT_BALL_SCALE * outer_r, bore_start=end - direction * bore_depth,
                  bore_end=end + direction * outer_r, bore_radius_m=tail.rod_diameter_m / 2 + tail.fit_clearance_m)


def frame_solid(frame: FrameDesign, style: ConnectionStyle, tail: TailDesign, bore: bool,
                segments: int = 24) -> Manifold:
    """The T frame with its mount socket, in the DI's frame.

    Ribs and rims are round rods of the section diameter, joined by balls so
    every joint is smooth and closed (:func:`frame_network`).  The socket is
    a tube along the tail, from the centre towards the axis; with ``bore`` it
    takes the tail rod (a separately printed frame), without it the socket is
    solid (a frame printed in one piece with the tail, or the CFD body).
    """
    r = frame.section_diameter_m / 2
    points, edges = frame_network(frame)
    parts = [rod_network(points, edges, r, segments, f"T frame of {frame.n_ribs} ribs")]
    mount = socket(frame, style, tail)
    parts += [rod(mount.start, mount.end, mount.radius_m, segments),
              ball(np.zeros(3), mount.ball_radius_m, segments)]
    body = union(parts, f"frame of {frame.n_ribs} ribs, a = {frame.rib_m * 1e3:.3g} mm")
    return bored_frame(body, frame, style, tail, segments) if bore else body


def bored_frame(plain: Manifold, frame: FrameDesign, style: ConnectionStyle, tail: TailDesign,
                segments: int = 24) -> Manifold:
    """The frame without a bore (``frame_solid(..., bore=False)``) with the
    socket bored for the tail rod: ``frame_solid(..., bore=True)`` without
    building the frame again."""
    mount = socket(frame, style, tail)
    cutter = rod(mount.bore_start, mount.bore_end, mount.bore_radius_m, segments)
    return difference(plain, cutter, "socket bore")


def di_placements(frame: FrameDesign, style: ConnectionStyle, tail: TailDesign):
    """The two rigid motions (rotation (3, 3), offset (3,)) from the DI's frame to the tail's."""
    turn = rotation_z(placement_angle_rad(frame.n_ribs, style))
    first = (turn, np.array([tail.tail_radius_m, 0.0, 0.0]))
    flip = rotation_y(math.pi)
    second = (flip @ turn, flip @ first[1])
    return [first, second]


def tail_body(frame_for_tail: Manifold, frame: FrameDesign, style: ConnectionStyle,
              tail: TailDesign, segments: int = 24) -> Manifold:
    """Hub, rod and two frames as one printed solid, in the tail's frame.

    Parameters
    ----------
    frame_for_tail : Manifold
        The frame solid without a bore (``frame_solid(..., bore=False)``).
    """
    tail.check_frame(frame, style)
    half = tail.tail_radius_m
    hub_r = tail.hub_diameter_m / 2
    parts = [rod((-half, 0, 0), (half, 0, 0), tail.rod_diameter_m / 2, segments),
             rod((0, -tail.hub_length_m / 2, 0), (0, tail.hub_length_m / 2, 0), hub_r, segments)]
    for rotation, offset in di_placements(frame, style, tail):
        parts.append(placed(frame_for_tail, rotation, offset, "frame on the tail"))
    body = union(parts, "tail body")
    shaft = rod((0, -tail.hub_length_m, 0), (0, tail.hub_length_m, 0), tail.shaft_diameter_m / 2, segments)
    return difference(body, shaft, "hub shaft bore")


def spinning_tail(frame_for_tail: Manifold, film: Manifold, frame: FrameDesign, style: ConnectionStyle,
                  tail: TailDesign, segments: int = 24) -> Manifold:
    """The tail as it spins on the rig, one solid in the tail's frame: hub and
    rod (the motor shaft fills the hub's bore), both frames and both films.

    Parameters
    ----------
    frame_for_tail, film : Manifold
        The frame solid without a bore and the film, in the DI's frame.
    """
    tail.check_frame(frame, style)
    half = tail.tail_radius_m
    parts = [rod((-half, 0, 0), (half, 0, 0), tail.rod_diameter_m / 2, segments),
             rod((0, -tail.hub_length_m / 2, 0), (0, tail.hub_length_m / 2, 0), tail.hub_diameter_m / 2, segments)]
    for rotation, offset in di_placements(frame, style, tail):
        parts.append(placed(frame_for_tail, rotation, offset, "frame on the tail"))
        parts.append(placed(film, rotation, offset, "film on the tail"))
    return union(parts, "spinning tail")


def on_tail(solid: Manifold, frame: FrameDesign, style: ConnectionStyle, tail: TailDesign) -> list[Manifold]:
    """Copies of a DI-frame solid (a film, say) at both ends of the tail."""
    return [placed(solid, rotation, offset, "part on the tail")
            for rotation, offset in di_placements(frame, style, tail)]
