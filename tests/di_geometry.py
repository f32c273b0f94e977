"""Analytic values and rig designs the drag-inducer geometry tests share.

Analytic values are those of the facetted constructions (spec,
drag_inducers sections 3 to 5, and the docstrings of ``drag_inducers.films``
and ``drag_inducers.parts``):

- an arch of ``k`` facets over a half circle of radius ``r`` is half of an
  inscribed 2k-gon, area ``(k/2) r^2 sin(pi/k)``;
- a dome is a stack of scaled copies of its outline, joined by planar
  trapezoids, so between two rings it is a frustum of a pyramid:
  ``V = A * sum dz (s0^2 + s0 s1 + s1^2) / 3``;
- the mitred inward offset by ``t`` of a convex polygon of perimeter ``P``
  and exterior angles ``alpha_i`` has area ``A - P t + t^2 sum tan(alpha_i/2)``
  (each edge moves in by ``t``; each corner's two strips overlap by a kite of
  area ``t^2 tan(alpha_i/2)``).

Cross-section coordinates are snapped by manifold3d to a few nanometres, so
volumes of extruded shells are checked to ``SNAP_M`` times their boundary
length, offsets to ``OFFSET_SNAP_M``; solids built vertex by vertex from
given outlines (the ring stacks) to ``EXACT_REL``.
"""

import functools
import math

import numpy as np
import pytest

from drag_inducers.films import FilmDesign
from drag_inducers.frame import FrameDesign
from geomtools import profiles


FRAME_LENGTH_M = 0.12


T = 0.001  # film thickness, m


SNAP_M = 1e-8


#: An inward offset is snapped on the way in and out of integer arithmetic:
#: edges move by up to ~8 nm (measured), so thrice SNAP_M.
OFFSET_SNAP_M = 3 * SNAP_M


EXACT_REL = 1e-9


MM = 1000.0  # file scale of the printed STLs


#: Design c is the n = 3 optimum, on the bound w = 5 cm.  For n = 3 the
#: spec's width is w = 2 sin(pi/3) a + cos(pi/3) b = sqrt(3) a + b/2 with
#: a = l/3 - b = 4 cm - b, so w = 5 cm gives b = (4 sqrt 3 - 5) / (sqrt 3 - 1/2) cm.
B_N3_M = (4 * math.sqrt(3) - 5) / (math.sqrt(3) - 0.5) * 0.01


#: The rig designs of spec section 7: n, b, film, arch.
RIG = {
    "a": (2, 0.035, "semi-cylinder", "short"),
    "b": (2, 0.035, "semi-cylinder", "long"),
    "c": (3, B_N3_M, "dome", "short"),
    "d": (4, 0.005, "dome", "short"),
    "e": (5, 0.002, "dome", "short"),
}


#: Facets of a round rod in the DI part sets (DIDesign's default).
ROD_SEGMENTS = 24


def spec_area(n: int, a: float, b: float) -> float:
    """The spec's hull area A(n, b), section 3, typed from the spec."""
    return n * (0.5 * math.sin(2 * math.pi / n) * (a * a - b * b / 4)
                + 2 * math.sin(math.pi / n) ** 2 * a * b / 2)


def half_polygon_area(r: float, k: int) -> float:
    """Half of a 2k-gon inscribed in a circle of radius r: (k/2) r^2 sin(pi/k)."""
    return 0.5 * k * r * r * math.sin(math.pi / k)


def semi_cylinder_volume(r, length, k, t=T, depth_scale=1.0, closed_ends=True) -> float:
    """Film of the facetted semi-cylinder: outer half-polygon times the length
    minus the cavity (inner half-polygon of radius r - t, depth
    depth_scale r - t); closed ends leave end caps t thick."""
    outer = depth_scale * half_polygon_area(r, k)
    inner = half_polygon_area(r - t, k) * (depth_scale * r - t) / (r - t)
    cavity_length = length - 2 * t if closed_ends else length
    return outer * length - inner * cavity_length


def ring_stack_share(rings: int) -> float:
    """V / (A H) of a dome of ``rings`` rings: outline scaled by cos(phi) at
    height H sin(phi), phi from 0 to pi/2; a frustum between rings."""
    phi = np.linspace(0.0, np.pi / 2, rings + 1)
    s, z = np.cos(phi), np.sin(phi)
    s[-1] = 0.0
    return float(np.sum(np.diff(z) * (s[:-1] ** 2 + s[:-1] * s[1:] + s[1:] ** 2) / 3))


def mitred_inward_area(polygon, t: float) -> float:
    """Area of a convex polygon's inward offset by t with mitred corners."""
    p = profiles.as_polygon(polygon)
    if not profiles.is_counter_clockwise(p):
        p = p[::-1]
    edges = np.roll(p, -1, axis=0) - p
    heading = np.arctan2(edges[:, 1], edges[:, 0])
    exterior = np.mod(np.roll(heading, -1) - heading, 2 * np.pi)
    keep = exterior > 1e-12  # collinear vertices make no corner
    return profiles.area(p) - profiles.perimeter(p) * t + t * t * float(np.sum(np.tan(exterior[keep] / 2)))


def dome_film_volume(polygon, inner_polygon, depth_m: float, rings: int, t: float = T) -> float:
    """Film of a dome: the outer ring stack over ``polygon`` minus the inner
    one, ``t`` shallower, over ``inner_polygon``."""
    share = ring_stack_share(rings)
    return share * (profiles.area(polygon) * depth_m - profiles.area(inner_polygon) * (depth_m - t))


def assert_mitred_offset(polygon, inner_polygon, t: float = T) -> None:
    """``inner_polygon`` is ``polygon`` offset inward by t with mitred corners."""
    assert len(inner_polygon) == len(polygon)
    tol = profiles.perimeter(polygon) * OFFSET_SNAP_M
    assert profiles.area(inner_polygon) == pytest.approx(mitred_inward_area(polygon, t), abs=tol)


def same_outline(p, q) -> bool:
    """Two polygons with the same vertex set (order and start aside)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    if p.shape != q.shape:
        return False

    def ordered(a):
        return a[np.lexsort(np.round(a, 12).T[::-1])]

    return bool(np.allclose(ordered(p), ordered(q), atol=1e-12))


@functools.lru_cache(maxsize=None)
def rig_frame(key: str) -> FrameDesign:
    n, b, _, _ = RIG[key]
    return FrameDesign(n, b, FRAME_LENGTH_M)


@functools.lru_cache(maxsize=None)
def rig_film(key: str) -> FilmDesign:
    _, _, film, arch = RIG[key]
    return FilmDesign(film, arch)


def sweep_frame(n: int) -> FrameDesign:
    """A frame feasible in both styles for every n: b = l / (4n), so a = 3b,
    but the smallest rim (2 mm) for n = 8, whose tips at b = l/32 would be
    5.2 mm apart, too close for a style-1 socket (5 mm) between their tubes."""
    rim = FRAME_LENGTH_M / (4 * n) if n < 8 else 0.002
    return FrameDesign(n, rim, FRAME_LENGTH_M)
