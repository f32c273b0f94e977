"""Openings of the exploratory catalogue at a given perimeter, in the DI's own frame.

Every outline is counter-clockwise, centred on its area centroid at the
origin, in metres.  Straight outlines have exactly their nominal sides;
curved ones (circle, stadium) put their vertices on the smooth curve and are
then scaled about the centre so that the enclosed area equals the smooth
shape's (:func:`area_matched`): the frontal area, which C_d is referred to,
is exact, and the perimeter exceeds the nominal one by a factor of at most
``sqrt((n / pi) tan(pi / n))`` for ``n`` facets per turn.
"""

from __future__ import annotations

import math

import numpy as np

from geomtools import profiles

__all__ = [
    "area_matched",
    "circle",
    "long_triangle",
    "rhombus",
    "rhombus_inradius",
    "semi_rectangle",
    "square",
    "stadium",
    "triangle",
]


def area_matched(polygon: np.ndarray, smooth_area_m2: float) -> np.ndarray:
    """Scale a facetted outline about the origin so it encloses ``smooth_area_m2``."""
    return polygon * math.sqrt(smooth_area_m2 / profiles.area(polygon))


def circle(perimeter_m: float, segments: int) -> np.ndarray:
    """Circle of circumference ``perimeter_m``, ``segments`` facets, area-matched."""
    radius = perimeter_m / (2 * math.pi)
    return area_matched(profiles.circle(radius, segments), math.pi * radius ** 2)


def triangle(side_m: float) -> np.ndarray:
    """Equilateral triangle, a vertex on +y, centroid at the origin."""
    tri = profiles.regular_polygon(3, side_m / math.sqrt(3), math.pi / 2)
    return tri - profiles.centroid(tri)


def square(side_m: float) -> np.ndarray:
    """Square of side ``side_m``, edges along the axes."""
    return profiles.rectangle(side_m, side_m)


def long_triangle(perimeter_m: float) -> np.ndarray:
    """Isosceles triangle, base P/6 across y, legs 5P/12, apex on +x, centroid at the origin."""
    base, leg = perimeter_m / 6, 5 * perimeter_m / 12
    height = math.sqrt(leg ** 2 - (base / 2) ** 2)
    return np.array([[-height / 3, -base / 2], [2 * height / 3, 0.0], [-height / 3, base / 2]])


def stadium(perimeter_m: float, radius_ratio: float, segments: int) -> np.ndarray:
    """Half discs of radius ``radius_ratio * P`` on a straight part along x, area-matched."""
    radius = radius_ratio * perimeter_m
    straight = perimeter_m / 2 - math.pi * radius
    return area_matched(profiles.stadium(straight, radius, segments // 2),
                         2 * radius * straight + math.pi * radius ** 2)


def rhombus(side_m: float) -> np.ndarray:
    """Rhombus with 60 degree corners on x (long diagonal s sqrt 3) and 120 degree ones on y."""
    hx, hy = side_m * math.sqrt(3) / 2, side_m / 2
    return np.array([[hx, 0.0], [0.0, hy], [-hx, 0.0], [0.0, -hy]])


def rhombus_inradius(side_m: float) -> float:
    """Inradius of :func:`rhombus`: its area s^2 sin 60 over half its perimeter 2 s."""
    return side_m * math.sqrt(3) / 4


def semi_rectangle(perimeter_m: float, height_ratio: float) -> tuple[float, float]:
    """(length along x, height along y) of a semi-cylinder opening, h + l = P/2."""
    height = height_ratio * perimeter_m / 2
    return perimeter_m / 2 - height, height
