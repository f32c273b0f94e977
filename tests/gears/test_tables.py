"""Ratio tables read and pitch curves written as CSV (gears.tables)."""

import numpy as np
import pytest

from gears.tables import read_ratio_table
from geomtools.errors import InvalidDesign

def test_read_ratio_table_good_file(tmp_path):
    path = tmp_path / "ratio.csv"
    path.write_text("# a comment\ntheta_rad, ratio\n0, 1.5\n\n0.5,1.25\n1.0,1e0\n")
    theta, ratio = read_ratio_table(path)
    np.testing.assert_array_equal(theta, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(ratio, [1.5, 1.25, 1.0])


def test_read_ratio_table_bad_header(tmp_path):
    path = tmp_path / "ratio.csv"
    path.write_text("# made by hand\ntheta,ratio\n0,1\n1,1\n")
    with pytest.raises(InvalidDesign, match="header must be theta_rad,ratio") as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert f"{path}:2:" in str(info.value)  # the header's own line


@pytest.mark.parametrize("row", ["0.5,abc", "0.5,1,2", "0.5", "nan,1"])
def test_read_ratio_table_bad_row_quotes_file_and_line(tmp_path, row):
    path = tmp_path / "ratio.csv"
    path.write_text(f"theta_rad,ratio\n0,1\n\n{row}\n1,1\n")
    with pytest.raises(InvalidDesign) as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert f"{path}:4:" in str(info.value)
    assert repr(row) in str(info.value)


def test_read_ratio_table_missing_file(tmp_path):
    path = tmp_path / "missing.csv"
    with pytest.raises(InvalidDesign, match="cannot read ratio table") as info:
        read_ratio_table(path)
    assert info.value.field == "ratio_table"
    assert str(path) in str(info.value)
