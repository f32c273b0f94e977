"""Triangle soups of simple bodies for the STL and mesh-check tests."""

import numpy as np


def box_triangles(lo=(-10.0, -10.0, 0.0), hi=(10.0, 10.0, 1.0)) -> np.ndarray:
    """The 12 outward triangles ``(12, 3, 3)`` of an axis-aligned box, millimetres."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    faces = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
             [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]]
    return v[np.array(faces)]
