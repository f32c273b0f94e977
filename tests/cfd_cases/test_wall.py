"""y+ of the body patch, read back from the ``yPlus`` function object's table."""

import pytest

from cfd_cases.tables import ForceFileError
from cfd_cases.wall import y_plus
from foam_output import write_text

#: A yPlus table as v1912 writes it: the patch name is text among the numbers.
YPLUS_TABLE = ("# y+ ()\n# Time          \tpatch\tmin\tmax\taverage\n"
               "100\tdi\t2.5\t48.0\t17.25\n200\tdi\t3.0\t52.0\t18.5\n")


def test_y_plus_is_the_last_row_of_the_body_patch(tmp_path):
    write_text(tmp_path / "postProcessing/yPlus/0/yPlus.dat", YPLUS_TABLE)
    assert y_plus(tmp_path) == {"min": 3.0, "mean": 18.5, "max": 52.0}


def test_a_case_without_y_plus_figures_gives_none(tmp_path):
    assert y_plus(tmp_path) is None
    write_text(tmp_path / "postProcessing/yPlus/0/yPlus.dat", "# Time\tpatch\tmin\tmax\taverage\n")
    assert y_plus(tmp_path) is None


def test_a_malformed_y_plus_table_is_refused(tmp_path):
    path = write_text(tmp_path / "postProcessing/yPlus/0/yPlus.dat", "# Time\tpatch\tmin\tmax\taverage\n100\tdi\t2.5\n")
    with pytest.raises(ForceFileError, match="line 2: "):
        y_plus(tmp_path)
    assert path.is_file()


def test_a_y_plus_folder_with_no_time_folder_or_no_table_gives_none(tmp_path):
    (tmp_path / "postProcessing/yPlus").mkdir(parents=True)
    assert y_plus(tmp_path) is None
    (tmp_path / "postProcessing/yPlus/0").mkdir()
    assert y_plus(tmp_path) is None
