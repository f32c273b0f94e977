"""Shapes the layout, chord and torque tests share: the rig frames, a
feasible frame of n ribs, and the area and moments of a polygon by Green's
theorem (independent of the chords)."""

import math

import numpy as np

from drag_inducers.frame import FrameDesign
from drag_inducers.layout import ConnectionStyle

CM = 1e-2
L_RIG = 5 * CM
STYLES = list(ConnectionStyle)

# Optimised frames of spec section 3 as built on the rig (section 7).  Designs
# a and b share the n = 2 frame and differ only in their film.
RIG_FRAMES = {
    "a": FrameDesign(2, 3.5 * CM, 12 * CM),
    "c": FrameDesign(3, 1.55 * CM, 12 * CM),
    "d": FrameDesign(4, 0.5 * CM, 12 * CM),
    "e": FrameDesign(5, 0.2 * CM, 12 * CM),
}


def frame_for(n):
    """A feasible frame of n ribs for n = 2..8 that fits on L = 5 cm (l = 12 cm).

    b = 3 mm for n >= 3; n = 2 takes b = 2 cm so that its rib a = 4 cm < L.
    """
    return FrameDesign(n, (2.0 if n == 2 else 0.3) * CM, 12 * CM)


def rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def signed_area(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def green_moment(p, k):
    """int x^k dA by Green's theorem over the edges (independent of chords)."""
    if signed_area(p) < 0:
        p = p[::-1]
    xa, ya = p[:, 0], p[:, 1]
    xb, yb = np.roll(xa, -1), np.roll(ya, -1)
    cross = xa * yb - xb * ya
    poly = sum(xa ** (k - j) * xb ** j for j in range(k + 1))
    return float(np.sum(cross * poly)) / ((k + 1) * (k + 2))
