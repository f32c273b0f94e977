"""Study files: the format is checked key by key, and no input ends in a traceback."""

import math
import os
import string
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aerotail.studyfile import StudyFileError, default_study, load_study, parse_study

GOOD = """
name = "two sweeps"

[limits]
frame_length = "12cm"
max_width = "5cm"
max_reach = "50mm"
min_rim = "2mm"
max_ribs = 6

[operating]
speed = "16m/s"
omega = "150rad/s"
tail_radius = "5cm"
pendulum_moment = "48mNm"
metric = "tau_point"

[[design]]
name = "wide-dome"
ribs = 3
film = "dome"
style = 2
rim = "1.8cm"

[[family]]
name = "sweep"
ribs = [2, 3]
films = ["dome", "semi-cylinder"]
arches = ["short", "long"]
styles = [1, 2]

[cfd]
run = false
preset = "ci"
np = 1
set = { max_iterations = 300 }
cd = { "wide-dome" = 1.41 }

[measured]
torques = { "wide-dome" = "12mNm" }

[gears]
ellipse = 0.3
centre_distance = "5cm"
teeth = 21
pressure_angle = "20deg"

[prints]
material = "pla"
slice = false
"""


def test_a_full_study_file_reads_in_si(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(GOOD)
    spec = load_study(path)
    assert spec.name == "two sweeps"
    assert spec.to_record()["limits"] == pytest.approx({"frame_length_m": 0.12, "max_width_m": 0.05,
                                         "max_reach_m": 0.05, "min_rim_m": 0.002, "max_ribs": 6})
    assert spec.operating.pendulum_moment_Nm == pytest.approx(0.048)
    assert spec.operating.omega_rad_per_s == pytest.approx(150.0)
    assert spec.operating.metric == "tau_point"
    names = [d.name for d in spec.designs]
    # Dome for n = 2 and 3 (arch irrelevant: once), semi-cylinder for n = 2 only
    # with both arches; each in both styles: (2 + 2) * 2 = 8, plus the single one.
    assert names[0] == "wide-dome" and spec.designs[0].rim_m == pytest.approx(0.018)
    assert len(names) == 9
    assert "sweep-n2-semi-cylinder-long-s1" in names
    assert not any("n3-semi-cylinder" in n for n in names)
    assert dict(spec.cfd.settings) == {"max_iterations": 300}
    assert dict(spec.cfd.supplied_cd) == {"wide-dome": 1.41}
    assert dict(spec.measured_Nm) == {"wide-dome": pytest.approx(0.012)}
    assert spec.gears.eccentricity == pytest.approx(0.3) and spec.gears.g0 is None
    assert spec.gears.pressure_angle_rad == pytest.approx(math.radians(20))
    assert spec.prints.slice is False


def test_the_default_study_is_the_published_one():
    spec = default_study()
    record = spec.to_record()
    assert record["rig_designs"] is True and record["designs"] == []
    assert record["limits"]["frame_length_m"] == pytest.approx(0.12)
    assert record["operating"]["speed_m_per_s"] == pytest.approx(16.0)
    assert record["operating"]["omega_rad_per_s"] == pytest.approx(150.0)
    assert len(record["measured_torques_Nm"]) == 10
    assert record["gears"]["g0"] == pytest.approx(1.96)
    assert record["gears"]["slope_per_rad"] == pytest.approx(0.306)


@pytest.mark.parametrize("text, words", [
    ("rig_designs = true\n[limits]\nframe_lenght = '12cm'\n", ["[limits]", "frame_lenght"]),
    ("rig_designs = true\n[limits]\nframe_length = '12kg'\n", ["frame_length"]),
    ("rig_designs = true\n[limits]\nframe_length = -3\n", ["frame_length", "positive"]),
    ("rig_designs = true\n[operating]\nmetric = 'torque'\n", ["metric", "tau_amv"]),
    ("[[design]]\nname = 'x'\nribs = 2\nfilm = 'glass'\n", ["film", "glass"]),
    ("[[design]]\nname = 'bad name!'\nribs = 2\nfilm = 'dome'\n", ["name"]),
    ("[[design]]\nname = 'x'\nribs = 2.5\nfilm = 'dome'\n", ["ribs", "whole number"]),
    ("name = 'empty'\n", ["no designs"]),
    ("rig_designs = true\n[[design]]\nname = 'a.1'\nribs = 2\nfilm = 'dome'\n", ["unique", "a.1"]),
    ("rig_designs = true\n[cfd]\ncd = { 'zz' = 1.2 }\n", ["zz", "not a design"]),
    ("rig_designs = true\n[cfd]\nset = { no_such_setting = 3 }\n", ["no_such_setting"]),
    ("rig_designs = true\n[measured]\ntorques = { 'a.1' = '3m/s' }\n", ["a.1"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nslope = '0.3/rad'\n", ["one ratio source"]),
    ("rig_designs = true\nsurprise = 1\n", ["unknown key", "surprise"]),
    ("rig_designs = true\n[cfd]\nexecutor = 'pbs'\n", ["executor", "slurm"]),
    ("rig_designs = true\n[cfd]\npartition = 'a b'\n", ["partition"]),
    ("[[family]]\nribs = [3]\nfilms = ['semi-cylinder']\n", ["no valid combination"]),
    ("rig_designs = true\n[limits\n", ["not valid TOML"]),
])
def test_bad_study_files_name_the_key(tmp_path, text, words):
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, message


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(StudyFileError, match="cannot read"):
        load_study(tmp_path / "nope.toml")
    path = tmp_path / "bin.toml"
    path.write_bytes(b"\xff\xfe\x00name")
    with pytest.raises(StudyFileError, match="UTF-8"):
        load_study(path)


# Fuzzing: random TOML-like data, mostly near the real keys, must end either in
# a StudySpec or in a StudyFileError with a message; nothing else escapes.
KEYS = ["name", "rig_designs", "limits", "operating", "design", "family", "cfd", "measured", "gears",
        "prints", "frame_length", "max_width", "max_reach", "min_rim", "max_ribs", "speed", "omega",
        "tail_radius", "pendulum_moment", "metric", "ribs", "film", "films", "arch", "arches",
        "style", "styles", "rim", "run", "preset", "np", "set", "cd", "torques", "g0", "slope",
        "ellipse", "teeth", "bore", "material", "slice", "max_iterations", "a.1", "x"]
scalars = st.one_of(
    st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["12cm", "5", "-2mm", "150rad/s", "dome", "semi-cylinder", "short", "ci",
                     "tau_amv", "hex:5.5mm", "0.306/rad", "14.5deg", "pla", "nan", "1e999", "",
                     "a.1", "48mNm", "3kg"]),
    st.text(string.printable, max_size=12),
)
values = st.recursive(scalars, lambda children: st.one_of(
    st.lists(children, max_size=4),
    st.dictionaries(st.sampled_from(KEYS), children, max_size=5)), max_leaves=25)
documents = st.dictionaries(st.sampled_from(KEYS), values, max_size=8)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_fuzzed_study_data_never_escapes_as_a_traceback(data):
    try:
        spec = parse_study(data, source="fuzz.toml")
    except StudyFileError as exc:
        assert str(exc).startswith("fuzz.toml"), str(exc)
    else:
        assert spec.to_record()["name"]


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=200))
def test_fuzzed_study_text_never_escapes_as_a_traceback(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("fuzz") / "study.toml"
    path.write_bytes(text.encode("utf-8", errors="replace"))
    try:
        load_study(path)
    except StudyFileError as exc:
        assert str(path) in str(exc)


@pytest.mark.parametrize("text, words", [
    ("rig_designs = true\n[limits]\nmax_ribs = 1\n", ["[limits.max_ribs]", "between"]),
    ("rig_designs = true\n[gears]\ng0 = 1.96\nslope = '0.33/rad'\n", ["[gears]", "zero"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nteeth = 3\n", ["[gears]", "too few"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nbore = 'square:3mm'\n", ["[gears]", "square"]),
    ("rig_designs = true\n[gears]\nratio_table = 'missing.csv'\n", ["[gears]", "missing.csv"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nbody_mass = '1mg'\n", ["[gears]", "body mass"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nstroke = '-2cm'\n", ["[gears.stroke]"]),
    ("rig_designs = true\n[gears]\nellipse = 0.3\nchoose = 'yes'\n", ["[gears.choose]", "true or false"]),
])
def test_limits_and_gears_are_checked_when_read(tmp_path, text, words):
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_the_cfd_mode_defaults_to_uniform_and_reads_tail_and_both(tmp_path):
    assert default_study().cfd.mode == "uniform"
    assert default_study().to_record()["cfd"]["mode"] == "uniform"
    for mode in ("uniform", "tail", "both"):
        path = tmp_path / f"{mode}.toml"
        path.write_text(f"rig_designs = true\n[cfd]\nmode = '{mode}'\n")
        assert load_study(path).cfd.mode == mode
    path = tmp_path / "cfd.toml"
    path.write_text("rig_designs = true\n[operating]\nmetric = 'tau_cfd'\n[cfd]\nmode = 'both'\n")
    assert load_study(path).operating.metric == "tau_cfd"


@pytest.mark.parametrize("text, words", [
    ("rig_designs = true\n[cfd]\nmode = 'spin'\n", ["[cfd.mode]", "uniform, tail, both", "'spin'"]),
    ("rig_designs = true\n[operating]\nmetric = 'tau_cfd'\n", ["[cfd.mode]", "tau_cfd", "runs no tail case"]),
    ("rig_designs = true\n[operating]\nmetric = 'tau_cfd'\n[cfd]\nmode = 'tail'\nrun = false\n",
     ["tau_cfd", "run = false"]),
    ("rig_designs = true\n[operating]\ntail_radius = '4cm'\n[cfd]\nmode = 'tail'\n",
     ["[cfd.mode]", "5 cm", "tail_radius is 4 cm"]),
])
def test_a_bad_cfd_mode_is_refused_naming_the_key(tmp_path, text, words):
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_the_gear_jump_and_the_design_search_are_read(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("rig_designs = true\n[gears]\ng0 = 1.96\nslope = '0.306/rad'\n"
                    "body_mass = '150g'\njump_height = '0.8m'\n"
                    "stroke = '15cm'\nchoose = true\n")
    gears = load_study(path).gears
    assert (gears.body_mass_kg, gears.jump_height_m, gears.stroke_m) == pytest.approx((0.15, 0.8, 0.15))
    assert gears.choose is True
    published = default_study().gears
    assert (published.body_mass_kg, published.jump_height_m, published.stroke_m, published.choose) == (
        pytest.approx(0.1), pytest.approx(1.0), pytest.approx(0.2), False)



@pytest.mark.parametrize("time", ["1e9h", "9000h", "30s", "0.5min"])
def test_a_cfd_time_limit_outside_a_minute_to_a_year_is_refused(tmp_path, time):
    path = tmp_path / "study.toml"
    path.write_text(f"rig_designs = true\n[cfd]\ntime = '{time}'\n")
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    message = str(info.value)
    for word in ("[cfd.time]", repr(time), "a minute", "365 days", "cfd submit --time"):
        assert word in message, message


@pytest.mark.parametrize("time, seconds", [("1min", 60.0), ("36h", 129600.0), ("8760h", 365 * 86400.0)])
def test_a_cfd_time_limit_within_the_range_is_read(tmp_path, time, seconds):
    path = tmp_path / "study.toml"
    path.write_text(f"rig_designs = true\n[cfd]\ntime = '{time}'\n")
    assert load_study(path).cfd.time_limit_s == pytest.approx(seconds)


@pytest.mark.parametrize("body, words", [
    ("teeth = 20\n", ["[gears]", "no ratio source", "g0 with slope", "ellipse", "ratio_table", "expression"]),
    ("", ["[gears]", "no ratio source"]),
    ("slope = '0.3/rad'\nteeth = 20\n", ["[gears.g0]", "needs both g0 and slope", "g0 is missing"]),
    ("g0 = 1.5\n", ["[gears.slope]", "slope is missing"]),
    ("g0 = 1.5\nellipse = 0.3\n", ["one ratio source", "g0, ellipse"]),
])
def test_an_explicit_gears_table_must_name_its_ratio_source(tmp_path, body, words):
    path = tmp_path / "study.toml"
    path.write_text("rig_designs = true\n[gears]\n" + body)
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_the_built_in_study_names_the_published_ratio():
    gears = default_study().gears
    assert (gears.g0, gears.slope_per_rad) == (pytest.approx(1.96), pytest.approx(0.306))
    assert default_study().raw["gears"] == {"g0": 1.96, "slope": "0.306/rad"}


@pytest.mark.parametrize("special", ["/dev/zero", "fifo"])
def test_a_study_file_that_is_no_regular_file_is_refused_at_once(tmp_path, special):
    path = Path(special)
    if special == "fifo":
        path = tmp_path / "study.toml"
        os.mkfifo(path)
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    assert "not a regular file" in str(info.value) and str(path) in str(info.value)


def test_a_study_file_over_the_size_bound_is_refused(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("rig_designs = true\n" + "# padding\n" * 200_000)
    with pytest.raises(StudyFileError, match="bytes long, more than the 1,000,000 bytes"):
        load_study(path)


def test_the_print_formats_are_read_and_stl_stays_first(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("rig_designs = true\n[prints]\nformats = ['3mf', 'step']\n")
    assert [f.value for f in load_study(path).prints.formats] == ["stl", "step", "3mf"]
    assert [f.value for f in default_study().prints.formats] == ["stl"]


@pytest.mark.parametrize("value, words", [("['iges']", ["[prints.formats]", "'iges' is not a file format",
                                                        "stl,step,dxf,3mf"]),
                                          ("3", ["[prints.formats]", "a list of format names"])])
def test_a_bad_print_format_is_refused_naming_the_key(tmp_path, value, words):
    path = tmp_path / "study.toml"
    path.write_text(f"rig_designs = true\n[prints]\nformats = {value}\n")
    with pytest.raises(StudyFileError) as info:
        load_study(path)
    for word in words:
        assert word in str(info.value), str(info.value)


def test_the_gear_search_trials_are_read_and_bounded(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text("rig_designs = true\n[gears]\ng0 = 1.96\nslope = '0.306/rad'\nchoose = true\ntrials = 12\n")
    assert load_study(path).gears.trials == 12
    path.write_text("rig_designs = true\n[gears]\ng0 = 1.96\nslope = '0.306/rad'\nchoose = true\ntrials = 0\n")
    with pytest.raises(StudyFileError, match=r"\[gears.trials\].*between 1 and 1000, got 0"):
        load_study(path)
