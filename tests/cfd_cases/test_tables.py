"""Reading OpenFOAM function-object tables by column header: every layout, restart
merging, one table's brackets, names and malformed rows.

Golden files: see ``foam_output``.
"""

from pathlib import Path

import numpy as np
import pytest

from cfd_cases.tables import ColumnNotFound, ForceFileError, read_function_object, read_table
from foam_output import DATA, REAL, VECTOR
from foam_output import vector_names as _names
from foam_output import write_text as _write
from geomtools.errors import AerotailError

# --------------------------------------------------------------------------
# every layout: columns by header name
# --------------------------------------------------------------------------

def test_v1912_columns_and_bracketed_vectors():
    force = read_function_object(REAL, "forces")
    assert force.columns == ("Time", *_names("", ("total", "pressure", "viscous")))
    moment = read_function_object(REAL, "forces", table="moment")
    assert moment.columns == force.columns
    assert moment.data.shape == (6, 10)
    # total = pressure + viscous, to the 9 digits written
    for c in VECTOR:
        np.testing.assert_allclose(force.column(f"total_{c}"),
                                   force.column(f"pressure_{c}") + force.column(f"viscous_{c}"),
                                   rtol=1e-6, atol=1e-12)
    coeffs = read_function_object(REAL, "forceCoeffs")
    assert coeffs.columns == ("Time", "Cd", "Cs", "Cl", "CmRoll", "CmPitch", "CmYaw",
                              "Cd(f)", "Cd(r)", "Cs(f)", "Cs(r)", "Cl(f)", "Cl(r)")


def test_newer_esi_coefficient_order_and_plain_force_rows():
    coeffs = read_function_object(DATA / "esi_v2206", "forceCoeffs")
    assert coeffs.columns == ("Time", "Cd", "Cd(f)", "Cd(r)", "Cl", "Cl(f)", "Cl(r)",
                              "CmPitch", "CmRoll", "CmYaw", "Cs", "Cs(f)", "Cs(r)")
    np.testing.assert_allclose(coeffs.column("CmPitch"), 0.01)
    force = read_function_object(DATA / "esi_v2206", "forces")
    assert force.columns == ("Time", *_names("", ("total", "pressure", "viscous")))
    np.testing.assert_allclose(force.column("pressure_x"), [41.0, 42.0, 43.0])


def test_org_v8_nested_groups_get_prefixed_names():
    forces = read_function_object(DATA / "org_v8", "forces")
    assert forces.columns == ("Time", *_names("", ("pressure", "viscous", "porous")),
                              *_names("moment_", ("pressure", "viscous", "porous")))
    np.testing.assert_allclose(forces.column("pressure_x"), [0.5, 1.0, 1.5])
    np.testing.assert_allclose(forces.column("moment_viscous_z"), [0.0003, 0.0006, 0.0009])
    coeffs = read_function_object(DATA / "org_v8", "forceCoeffs")
    assert coeffs.columns == ("Time", "Cm", "Cd", "Cl", "Cl(f)", "Cl(r)")
    assert coeffs.header_number("Aref") == 0.25
    np.testing.assert_array_equal(coeffs.header_number("dragDir"), [1, 0, 0])


def test_org_v12_moments_group_without_porous():
    forces = read_function_object(DATA / "org_v12", "forces")
    assert forces.columns == ("Time", *_names("", ("pressure", "viscous")),
                              *_names("moment_", ("pressure", "viscous")))
    # forces_0.dat restarts at t = 3 and replaces forces.dat's row there
    np.testing.assert_allclose(forces.column("moment_pressure_z"), [0.5, 1.0, 15.0, 20.0])


# --------------------------------------------------------------------------
# restart merging
# --------------------------------------------------------------------------


def test_real_v1912_restart_parts_merge_in_time():
    force = read_function_object(REAL, "forces")
    assert [Path(s).relative_to(REAL / "postProcessing/forces").as_posix() for s in force.sources] == [
        "0/force.dat", "0/force_0.dat", "2/force.dat"]
    np.testing.assert_array_equal(force.time, [1, 2, 3, 4, 5, 6])
    # iterations 3 and 4 come from the run restarted at time 2 (folder 2),
    # which differs from the first run in the last digits
    assert force.column("total_x")[2] == pytest.approx(2.19085252e-03, abs=0)
    assert read_table(REAL / "postProcessing/forces/0/force.dat").column("total_x")[2] == 2.19085240e-03


def test_restart_parts_and_time_folders_merge_monotonic():
    coeffs = read_function_object(DATA / "esi_v1912", "forceCoeffs")
    # 0/coefficient.dat t 1-5, then 0/coefficient_0.dat restarts at 1 (t 1-3),
    # then 4/coefficient.dat at 5 (t 5-7)
    np.testing.assert_array_equal(coeffs.time, [1, 2, 3, 5, 6, 7])
    np.testing.assert_allclose(coeffs.column("Cd"), [2.1, 2.2, 2.3, 3.5, 3.6, 3.7])
    np.testing.assert_allclose(coeffs.column("Cd(f)"), coeffs.column("Cd") / 2)


def test_time_folders_are_ordered_numerically(tmp_path):
    header = "# Time  Cd\n"
    _write(tmp_path / "postProcessing/fc/9/coefficient.dat", header + "10 1.0\n11 1.1\n12 1.2\n")
    _write(tmp_path / "postProcessing/fc/10/coefficient.dat", header + "11 2.1\n12 2.2\n13 2.3\n")
    _write(tmp_path / "postProcessing/fc/2.5/coefficient.dat", header + "3 0.3\n4 0.4\n")
    series = read_function_object(tmp_path, "fc")
    np.testing.assert_array_equal(series.time, [3, 4, 10, 11, 12, 13])
    np.testing.assert_allclose(series.column("Cd"), [0.3, 0.4, 1.0, 2.1, 2.2, 2.3])


def test_parts_of_a_folder_follow_their_suffix(tmp_path):
    header = "# Time  Cd\n"
    folder = tmp_path / "postProcessing/fc/0"
    _write(folder / "coefficient_10.dat", header + "11 3.0\n")
    _write(folder / "coefficient.dat", header + "1 1.0\n2 1.0\n")
    _write(folder / "coefficient_2.dat", header + "2 2.0\n3 2.0\n")
    series = read_function_object(tmp_path, "fc")
    np.testing.assert_array_equal(series.time, [1, 2, 3, 11])
    np.testing.assert_allclose(series.column("Cd"), [1.0, 2.0, 2.0, 3.0])


def test_parts_with_different_columns_are_refused(tmp_path):
    _write(tmp_path / "postProcessing/fc/0/coefficient.dat", "# Time Cd\n1 1.0\n")
    _write(tmp_path / "postProcessing/fc/0/coefficient_0.dat", "# Time Cd Cl\n2 1.0 0.1\n")
    with pytest.raises(ForceFileError, match=r"coefficient_0\.dat.*differ"):
        read_function_object(tmp_path, "fc")


def test_table_choice(tmp_path):
    with pytest.raises(ForceFileError, match="no lift.dat"):
        read_function_object(REAL, "forces", table="lift")
    with pytest.raises(ForceFileError, match="no function object output folder"):
        read_function_object(REAL, "nothingHere")
    _write(tmp_path / "postProcessing/misc/0/a.dat", "# Time v\n1 1\n")
    _write(tmp_path / "postProcessing/misc/0/b.dat", "# Time v\n1 2\n")
    with pytest.raises(ForceFileError, match=r"several tables \(a, b\)"):
        read_function_object(tmp_path, "misc")
    assert read_function_object(tmp_path, "misc", table="b").column("v")[0] == 2


# --------------------------------------------------------------------------
# one table: brackets, names, malformed rows
# --------------------------------------------------------------------------


BRACKET_VARIANTS = {
    # header as some documentation gives it, rows with brackets
    "flat header, bracketed rows":
        "# Time total_x total_y total_z pressure_x pressure_y pressure_z viscous_x viscous_y viscous_z\n"
        "1  (1.0 2.0 3.0) (0.9 1.9 2.9) (0.1 0.1 0.1)\n",
    "bracketed header and rows":
        "# Time\t(total_x total_y total_z)\t(pressure_x pressure_y pressure_z)\t(viscous_x viscous_y viscous_z)\n"
        "1\t(1.0 2.0 3.0)\t(0.9 1.9 2.9)\t(0.1 0.1 0.1)\n",
    "plain header and rows":
        "# Time total_x total_y total_z pressure_x pressure_y pressure_z viscous_x viscous_y viscous_z\n"
        "1 1.0 2.0 3.0 0.9 1.9 2.9 0.1 0.1 0.1\n",
}


@pytest.mark.parametrize("variant", sorted(BRACKET_VARIANTS))
def test_bracket_variants_give_the_same_table(tmp_path, variant):
    series = read_table(_write(tmp_path / "force.dat", BRACKET_VARIANTS[variant]))
    assert series.columns == ("Time", *_names("", ("total", "pressure", "viscous")))
    np.testing.assert_allclose(series.data, [[1, 1, 2, 3, 0.9, 1.9, 2.9, 0.1, 0.1, 0.1]])


def test_last_comment_line_names_the_columns_and_pairs_fill_the_header(tmp_path):
    text = ("# Force coefficients\n# magUInf       : 1.6e+01\n# Aref : 5.0e-4\n#\n"
            "# Time  Cd  Cl(f)  Cl(r)\n1 0.5 0.1 0.2\n# a comment after the data is ignored\n2 0.6 0.1 0.2\n")
    series = read_table(_write(tmp_path / "coefficient.dat", text))
    assert series.columns == ("Time", "Cd", "Cl(f)", "Cl(r)")
    assert series.header == {"magUInf": "1.6e+01", "Aref": "5.0e-4"}
    np.testing.assert_allclose(series.column("Cd"), [0.5, 0.6])


def test_labelled_groups_with_commas_and_tensors(tmp_path):
    text = ("# Time localForces(pressure,viscous) stress\n"
            "1 ((1 2 3) (4 5 6)) (1 2 3 4 5 6)\n")
    series = read_table(_write(tmp_path / "x.dat", text))
    assert series.columns == ("Time", *_names("localForces_", ("pressure", "viscous")),
                              "stress_xx", "stress_xy", "stress_xz", "stress_yy", "stress_yz", "stress_zz")


def test_header_only_file_reads_as_empty(tmp_path):
    series = read_table(_write(tmp_path / "coefficient.dat", "# Force coefficients\n# Time Cd Cl\n"))
    assert series.columns == ("Time", "Cd", "Cl")
    assert series.data.shape == (0, 3)


MALFORMED = {
    "too few values": ("# Time Cd Cl\n1 0.5 0.1\n2 0.6\n", 3, "2 values where the header names 3"),
    "too many values": ("# c\n# Time (a b c)\n1 (1 2 3)\n\n2 (1 2 3) 4\n", 5, "5 values where the header names 4"),
    "not a number": ("# Time Cd\n1 0.5\n2 0.5x\n", 3, "'0.5x' is not a number"),
    "unbalanced bracket": ("# Time (a b c)\n1 (1 2 3\n", 2, "unbalanced brackets"),
    "header does not fit": ("# Time forces(pressure viscous)\n1 ((1 2 3) (4 5 6) (7 8 9))\n", 2,
                            "do not fit the header of line 1"),
    "data before a header": ("1 0.5\n", 1, "data before any column header"),
    "header without Time": ("# Cd Cl\n0.5 0.1\n", 1, "must start with 'Time'"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_rows_name_file_and_line(tmp_path, case):
    text, line, message = MALFORMED[case]
    path = _write(tmp_path / "coefficient.dat", text)
    with pytest.raises(ForceFileError) as caught:
        read_table(path)
    assert str(caught.value).startswith(f"{path}, line {line}: ")
    assert message in str(caught.value)
    assert (caught.value.path, caught.value.line) == (path, line)


def test_missing_file_and_empty_file(tmp_path):
    with pytest.raises(ForceFileError, match="cannot be read"):
        read_table(tmp_path / "absent.dat")
    with pytest.raises(ForceFileError, match="no column header"):
        read_table(_write(tmp_path / "empty.dat", "\n"))


def test_missing_column_is_a_key_error_listing_the_columns():
    coeffs = read_function_object(REAL, "forceCoeffs")
    with pytest.raises(ColumnNotFound) as caught:
        coeffs.column("Cx")
    assert isinstance(caught.value, KeyError) and isinstance(caught.value, AerotailError)
    assert "no column 'Cx'; columns are: Time, Cd, Cs, Cl," in str(caught.value)
    assert str(caught.value).startswith(f"{REAL / 'postProcessing/forceCoeffs'}: ")  # parts merged
    single = read_table(REAL / "postProcessing/forceCoeffs/2/coefficient.dat")
    with pytest.raises(ColumnNotFound, match=r"^.*2/coefficient\.dat: no column 'Cx'"):
        single.column("Cx")
    with pytest.raises(ForceFileError, match="no header entry 'rhoInf'"):
        coeffs.header_number("rhoInf")


def test_a_function_object_that_wrote_nothing_says_so_apart_from_a_broken_file(tmp_path):
    root = tmp_path / "postProcessing" / "forces"
    cases = [("no function object output folder", None), ("no time folder", root), ("no table in any time folder",
                                                                                      root / "0")]
    for words, folder in cases:
        if folder is not None:
            folder.mkdir(parents=True)
        with pytest.raises(ForceFileError, match=words) as err:
            read_function_object(tmp_path, "forces")
        assert err.value.nothing_written
    (root / "0" / "force.dat").write_text("100 1 2\n")
    with pytest.raises(ForceFileError) as err:
        read_function_object(tmp_path, "forces")
    assert not err.value.nothing_written
