"""Gears and outline helpers several gear test modules use."""

import functools
import math

import numpy as np

from gears.rack import RackCutter
from gears.spur import spur_gear

DEG = math.pi / 180.0


@functools.cache
def cut(teeth, module_m, alpha_deg, backlash_m=0.0, placements=32, **cutter_kw):
    """Spur gears are cut once per session (about 0.2-0.5 s each)."""
    cutter = RackCutter(module_m, alpha_deg * DEG, backlash_m=backlash_m, **cutter_kw)
    return spur_gear(teeth, cutter, placements_per_pitch=placements)


def turned(section, angle_rad, centre_x):
    """``section`` turned counter-clockwise by ``angle_rad`` about ``(centre_x, 0)``."""
    return section.translate((-centre_x, 0.0)).rotate(math.degrees(angle_rad)).translate((centre_x, 0.0))


def centroid(contour):
    x, y = np.asarray(contour, float).T
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = cross.sum() / 2.0
    if area == 0.0:
        return 0.0, np.array([x.mean(), y.mean()])
    return abs(area), np.array([((x + xn) * cross).sum(), ((y + yn) * cross).sum()]) / (6.0 * area)
