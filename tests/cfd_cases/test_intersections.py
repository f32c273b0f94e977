"""The self-crossing check of a body's triangles: folds are found, slivers of a sound body are not."""

import numpy as np

from cfd_cases.intersections import crossing_faces
from stl_bodies import box_triangles


def test_the_self_crossing_check_sees_folds_but_not_slivers():
    from drag_inducers.build import ShapeDesign, build_shape_set
    from geomtools.meshcheck import as_stored

    folded = box_triangles()
    folded[np.all(folded == [10.0, 10.0, 1.0], axis=2)] = [10.0, 10.0, -0.5]
    vertices, inverse = np.unique(folded.reshape(-1, 3), axis=0, return_inverse=True)
    assert len(crossing_faces(vertices, inverse.reshape(-1, 3))) > 0
    vertices, inverse = np.unique(box_triangles().reshape(-1, 3), axis=0, return_inverse=True)
    assert len(crossing_faces(vertices, inverse.reshape(-1, 3))) == 0
    for shape in ("hemisphere", "capsule", "semi-cylinder"):
        stored = as_stored(build_shape_set(ShapeDesign(shape)).parts["di"], 1.0)
        assert len(crossing_faces(stored.vertices, stored.faces, depth=1e-7)) == 0, shape
