"""A rotor case's torque: the moment about the axis from the moment tables, and its sign."""

import numpy as np
import pytest

from cfd_cases.rotor_results import moment_history, opposing_torque
from cfd_cases.tables import ForceFileError, read_function_object
from foam_output import REAL, write_text


def test_moment_about_the_axis_is_the_total_moment_projected():
    table = read_function_object(REAL, "forces", table="moment")
    time, about_z = moment_history(REAL, "forces", (0.0, 0.0, 1.0))
    np.testing.assert_array_equal(time, table.time)
    np.testing.assert_allclose(about_z, table.column("total_z"), rtol=1e-12)
    _, tilted = moment_history(REAL, "forces", (0.6, 0.0, 0.8))
    np.testing.assert_allclose(tilted, 0.6 * table.column("total_x") + 0.8 * table.column("total_z"), rtol=1e-12)


def test_without_a_total_the_parts_are_summed(tmp_path):
    write_text(tmp_path / "postProcessing/forces/0/moment.dat",
               "# Time (pressure_x pressure_y pressure_z) (viscous_x viscous_y viscous_z)\n"
               "1 (1 2 3) (0.1 0.2 0.3)\n2 (2 4 6) (0.2 0.4 0.6)\n")
    time, moment = moment_history(tmp_path, "forces", (0.0, 1.0, 0.0))
    np.testing.assert_array_equal(time, [1.0, 2.0])
    np.testing.assert_allclose(moment, [2.2, 4.4], rtol=1e-12)


def test_a_forces_object_without_output_is_refused(tmp_path):
    with pytest.raises(ForceFileError, match="no output of this forces object"):
        moment_history(tmp_path, "forces", (0.0, 0.0, 1.0))


def test_a_drag_torque_is_positive_whatever_the_spin():
    assert opposing_torque(-0.013, 150.0) == pytest.approx(0.013, abs=1e-15)
    assert opposing_torque(0.013, -150.0) == pytest.approx(0.013, abs=1e-15)
    np.testing.assert_allclose(opposing_torque([-0.01, 0.02], 10.0), [0.01, -0.02], rtol=1e-15)
