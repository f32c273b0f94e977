"""Drag and C_d histories from OpenFOAM force and coefficient output, and their window statistics.

Golden files: see ``foam_output``.
"""

import shutil

import numpy as np
import pytest

from cfd_cases.forces import force_history, window_stats
from cfd_cases.tables import ForceFileError, read_function_object
from foam_output import DATA, REAL


#: rhoInf of the real case's forces objects (it is not in the file headers).
RHO_REAL = 1.225


# --------------------------------------------------------------------------
# every layout: Cd and drag by header name
# --------------------------------------------------------------------------


LAYOUTS = {
    # layout: (drag_dir, times, Cd or None, drag_N)
    "esi_v1912": ((0, 0, 1), [1, 2, 3, 5], [2.1, 2.2, 2.3, 3.5], [0.11, 0.22, 0.33, 0.55]),
    "esi_v2206": ((1, 0, 0), [10, 20, 30], [0.81, 0.82, 0.83], [42.0, 43.0, 44.0]),
    "org_v8": ((1, 0, 0), [1, 2, 3], [1.31, 1.32, 1.33], [0.55, 1.10, 1.65]),
    "org_v12": ((2, 0, 0), [1, 2, 3, 4], None, [1.01, 2.02, 30.3, 40.4]),
}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_force_history_of_every_layout(layout):
    drag_dir, times, cd, drag = LAYOUTS[layout]
    history = force_history(DATA / layout, drag_dir=drag_dir)
    np.testing.assert_allclose(history.time, times, rtol=0, atol=1e-12)
    if cd is None:
        assert history.cd is None
    else:
        np.testing.assert_allclose(history.cd, cd, rtol=1e-12)
    np.testing.assert_allclose(history.drag_N, drag, rtol=1e-9)


# --------------------------------------------------------------------------
# the real v1912 run: Cd against the force
# --------------------------------------------------------------------------


def test_real_v1912_cd_matches_projected_force():
    coeffs = read_function_object(REAL, "forceCoeffs")
    area = coeffs.header_number("Aref")
    speed = coeffs.header_number("magUInf")
    drag_dir = coeffs.header_number("dragDir")
    assert (area, speed) == (5.76e-4, 16.0)
    history = force_history(REAL, drag_dir=drag_dir)
    np.testing.assert_array_equal(history.time, np.arange(1.0, 7.0))
    # Cd = F . d / (0.5 rho U^2 A); both files hold 9 significant digits
    np.testing.assert_allclose(history.cd, 2 * history.drag_N / (RHO_REAL * speed ** 2 * area), rtol=1e-7)
    assert 1.0 < history.cd[-1] < 1.2   # a cube, Cd about 1.05, still settling


# --------------------------------------------------------------------------
# force_history edge cases, window_stats
# --------------------------------------------------------------------------


def test_force_history_needs_some_output_and_a_direction(tmp_path):
    with pytest.raises(ForceFileError, match="neither forces/ nor forceCoeffs/"):
        force_history(tmp_path)
    with pytest.raises(ValueError, match="drag_dir"):
        force_history(REAL, drag_dir=(0, 0, 0))
    with pytest.raises(ValueError, match="drag_dir"):
        force_history(REAL, drag_dir=(1, 0))


def test_force_history_only_coefficients(tmp_path):
    shutil.copytree(REAL / "postProcessing/forceCoeffs", tmp_path / "postProcessing/forceCoeffs")
    history = force_history(tmp_path)
    assert history.drag_N is None
    assert len(history.cd) == len(history.time) == 6


def test_window_stats():
    values = np.array([5.0, 1.0, 2.0, 3.0, 4.0])
    mean, std = window_stats(values, 4)
    assert mean == pytest.approx(2.5, abs=1e-15)
    assert std == pytest.approx(np.sqrt(1.25), abs=1e-15)
    assert window_stats(values, 1) == (4.0, 0.0)
    with pytest.raises(ValueError, match="at least 6 values, got 5"):
        window_stats(values, 6)
    with pytest.raises(ValueError, match="window"):
        window_stats(values, 0)
