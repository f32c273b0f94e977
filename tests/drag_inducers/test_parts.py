"""Frame solids of a T-frame drag inducer: one watertight body within honest bounds
on its volume and its reach (spec, drag_inducers section 5)."""

import math

import numpy as np
import pytest

from di_geometry import MM, ROD_SEGMENTS, rig_frame, sweep_frame
from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle
from drag_inducers.parts import TailDesign, frame_solid, rim_tips_fused
from geomtools.meshcheck import check_mesh, to_trimesh
from geomtools.solids import JOINT_BALL_SCALE, JOINT_INSET, ball


def inscribed_area(r: float, m: int) -> float:
    return 0.5 * m * r * r * math.sin(2 * math.pi / m)


def ball_inscribed_ratio(segments: int) -> float:
    """Smallest face distance of a facetted ball over its radius."""
    mesh = to_trimesh(ball((0.0, 0.0, 0.0), 1.0, segments))
    offsets = mesh.vertices[mesh.faces[:, 0]]
    return float(np.min(np.einsum("ij,ij->i", offsets, mesh.face_normals)))


def t_network(frame: FrameDesign):
    """Joints and rods of a T frame from the spec: the centre O, for rib k
    its rim middle M_k = a u_k and the rim ends M_k -/+ (b/2) v_k."""
    n, a, b = frame.n_ribs, frame.rib_m, frame.rim_m
    theta = 2 * np.pi * np.arange(n) / n
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    v = np.column_stack([-u[:, 1], u[:, 0]])
    joints = [np.zeros(2)]
    rods = []
    for k in range(n):
        mid = a * u[k]
        joints += [mid, mid - b / 2 * v[k], mid + b / 2 * v[k]]
        centre, m, minus, plus = 0, len(joints) - 3, len(joints) - 2, len(joints) - 1
        rods += [(centre, m), (m, minus), (m, plus)]
    return np.array(joints), rods


def segment_distance(p0, p1, q0, q1) -> float:
    """Distance between two plane segments that do not cross."""
    def to_segment(x, s0, s1):
        d = s1 - s0
        h = np.clip(np.dot(x - s0, d) / np.dot(d, d), 0.0, 1.0)
        return np.linalg.norm(x - (s0 + h * d))

    return min(to_segment(p0, q0, q1), to_segment(p1, q0, q1), to_segment(q0, p0, p1), to_segment(q1, p0, p1))


def network_volume_bounds(frame: FrameDesign, segments: int) -> tuple[float, float]:
    """Honest bounds on the volume of the rod network alone.

    Upper: every rod (section of the inscribed m-gon, inset at both ends)
    and every joint ball (inside its sphere) counted in full.
    Lower: pieces of the rods that provably overlap nothing else.  A rod
    leaving a joint at angle theta from another rod there is disjoint from
    it beyond 2r / sin(theta) (theta < 90 deg) or 2r (theta >= 90 deg) from
    the joint, since axes further apart than 2r keep round rods apart;
    rods without a common joint are checked to be further apart than 2r.
    Neighbouring rim tips close enough to be fused by a bridging rod are
    outside this model (and outside the frames checked with it).
    """
    assert not rim_tips_fused(frame)
    r = frame.section_diameter_m / 2
    inset = JOINT_INSET * r
    joints, rods = t_network(frame)
    section = inscribed_area(r, segments)

    def cut_back(joint: int, rod: int) -> float:
        i, j = rods[rod]
        own = joints[j if i == joint else i] - joints[joint]
        cut = 0.0
        for other, (p, q) in enumerate(rods):
            if other == rod or joint not in (p, q):
                continue
            there = joints[q if p == joint else p] - joints[joint]
            cos_angle = np.dot(own, there) / (np.linalg.norm(own) * np.linalg.norm(there))
            angle = math.acos(np.clip(cos_angle, -1.0, 1.0))
            cut = max(cut, 2 * r / math.sin(angle) if angle < math.pi / 2 else 2 * r)
        return max(cut, inset)

    for x, (p, q) in enumerate(rods):
        for y, (s, t) in enumerate(rods[:x]):
            if {p, q} & {s, t}:
                continue
            gap = segment_distance(joints[p], joints[q], joints[s], joints[t])
            assert gap > 2 * r, f"rods {x} and {y} are {gap * 1e3:.3g} mm apart: the bound needs > 2r"
    lengths = np.array([np.linalg.norm(joints[q] - joints[p]) for p, q in rods])
    upper = section * float(np.sum(lengths - 2 * inset)) \
        + len(joints) * 4 / 3 * math.pi * (JOINT_BALL_SCALE * r) ** 3
    pieces = [length - cut_back(p, k) - cut_back(q, k)
              for k, ((p, q), length) in enumerate(zip(rods, lengths, strict=True))]
    lower = section * float(np.sum(np.clip(pieces, 0.0, None)))
    return lower, upper


def socket_geometry(frame: FrameDesign, style: ConnectionStyle, tail: TailDesign):
    """Unit direction (3,) to the rotation axis in the DI frame, socket
    length and outer radius (parts.frame_solid's socket).

    Style 2: along rib 0 (+x); the socket swallows the rib and runs through
    rim 0: a + R long.  Style 1: on the bisector between rib 0 and rib n-1
    (angle -pi/n), the tail design's socket length.
    """
    outer = tail.rod_diameter_m / 2 + tail.fit_clearance_m + tail.socket_wall_m
    if style is ConnectionStyle.ALONG_RIB:
        return np.array([1.0, 0.0, 0.0]), frame.rib_m + outer, outer
    angle = -math.pi / frame.n_ribs
    return np.array([math.cos(angle), math.sin(angle), 0.0]), tail.socket_length_m, outer


def frame_reach_bounds(frame, style, tail, direction, segments) -> tuple[float, float]:
    """Bounds on max(x . e) over the frame solid for a unit direction e.

    The network lies within JOINT_BALL_SCALE r of its centre line, which lies
    in the convex frontal polygon; the ball at the outermost vertex reaches
    at least its inscribed radius beyond it.  The socket is a prism of the
    inscribed m-gon of radius R from 0.3 R to its length along its axis, and
    a ball of 1.1 R at the centre.
    """
    e = np.asarray(direction, float)
    r = frame.section_diameter_m / 2
    rho = ball_inscribed_ratio(segments)
    corners = np.column_stack([frame.polygon(), np.zeros(2 * frame.n_ribs)])
    support = float(np.max(corners @ e))
    axis, length, outer = socket_geometry(frame, style, tail)
    ends = np.array([JOINT_INSET * outer, length])[:, None] * axis
    across = math.sqrt(max(0.0, 1.0 - float(np.dot(axis, e)) ** 2))
    socket_end = float(np.max(ends @ e))
    ball_scale = JOINT_BALL_SCALE
    lower = max(support + rho * ball_scale * r,
                socket_end + across * outer * math.cos(math.pi / segments),
                rho * ball_scale * outer)
    upper = max(support + ball_scale * r, socket_end + across * outer, ball_scale * outer)
    return lower, upper


#: Frames whose solids are checked: every n from 2 to 8 (``sweep_frame``) and
#: the rig's n = 3 and n = 5 optima (the n = 5 one at the smallest rim, 2 mm).
FRAME_CASES = {**{f"n={n}": (lambda n=n: sweep_frame(n)) for n in range(2, 9)},
               "rig c": lambda: rig_frame("c"), "rig e": lambda: rig_frame("e")}


DIRECTIONS = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


@pytest.mark.parametrize("style", list(ConnectionStyle))
@pytest.mark.parametrize("case", list(FRAME_CASES))
def test_frame_solid_is_one_watertight_body_within_its_bounds(case, style):
    frame = FRAME_CASES[case]()
    tail = TailDesign()
    plain = to_trimesh(frame_solid(frame, style, tail, bore=False, segments=ROD_SEGMENTS))
    bored = to_trimesh(frame_solid(frame, style, tail, bore=True, segments=ROD_SEGMENTS))
    plain_report = check_mesh(plain, "frame.stl", file_scale=MM)
    bored_report = check_mesh(bored, "frame.stl", file_scale=MM)
    assert plain_report.bodies == bored_report.bodies == 1

    # Volume: the union holds the network, so at least its disjoint pieces
    # (the centre-line estimate less the joint overlaps); at most every part.
    r = frame.section_diameter_m / 2
    centreline = math.pi * r * r * frame.frame_length_m
    net_lower, net_upper = network_volume_bounds(frame, ROD_SEGMENTS)
    assert net_lower < centreline < net_upper
    axis, length, outer = socket_geometry(frame, style, tail)
    socket = inscribed_area(outer, ROD_SEGMENTS) * (length - JOINT_INSET * outer) \
        + 4 / 3 * math.pi * (JOINT_BALL_SCALE * outer) ** 3
    assert net_lower < plain.volume < net_upper + socket

    # The bore takes the tail rod: its cylinder lies in the socket tube from
    # R to the socket's end and runs out beyond it, so it removes exactly
    # its section times that depth.
    bore_radius = tail.rod_diameter_m / 2 + tail.fit_clearance_m
    removed = inscribed_area(bore_radius, ROD_SEGMENTS) * (length - outer)
    assert bored.volume < plain.volume
    assert plain.volume - bored.volume == pytest.approx(removed, rel=1e-6)

    # Bounding box: the polygon padded by the section radius (joint balls),
    # or the socket where it sticks out.
    for e in DIRECTIONS:
        lower, upper = frame_reach_bounds(frame, style, tail, e, ROD_SEGMENTS)
        reach = float(np.max(plain.vertices @ np.asarray(e, float)))
        assert lower - 1e-12 <= reach <= upper + 1e-12, (e, lower, reach, upper)


@pytest.mark.parametrize("style", list(ConnectionStyle))
def test_two_rib_frame_box_is_the_rectangle_plus_the_joint_balls(style):
    """Along the rectangle's sides where the socket does not reach, the frame
    ends within the joint balls: (2a + 2 * 1.1 r) x (b + 2 * 1.1 r) at most."""
    frame = rig_frame("a")
    r = frame.section_diameter_m / 2
    mesh = to_trimesh(frame_solid(frame, style, TailDesign(), bore=True, segments=ROD_SEGMENTS))
    rho = ball_inscribed_ratio(ROD_SEGMENTS)
    a, b = frame.rib_m, frame.rim_m
    assert a + rho * 1.1 * r <= -mesh.bounds[0, 0] <= a + 1.1 * r + 1e-12
    assert b / 2 + rho * 1.1 * r <= mesh.bounds[1, 1] <= b / 2 + 1.1 * r + 1e-12
    assert b / 2 + rho * 1.1 * r <= -mesh.bounds[0, 1] <= b / 2 + 1.1 * r + 1e-12
