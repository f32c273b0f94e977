"""The checked study holds resolved objects: the material, the limits, the enums."""

from dataclasses import replace

import pytest

from aerotail.study_spec import CfdMode, CfdSettings, Executor, PrintSettings
from aerotail.studyfile import default_study
from drag_inducers.optimise import FrameLimits
from geomtools.errors import InvalidDesign
from geomtools.materials import Material


def test_the_default_study_holds_objects_not_names():
    spec = default_study()
    assert isinstance(spec.limits, FrameLimits)
    assert isinstance(spec.prints.material, Material) and spec.prints.material.name == "pla"
    assert spec.cfd.mode is CfdMode.UNIFORM and spec.cfd.executor is Executor.LOCAL
    assert spec.to_record()["prints"]["material"] == "pla"


def test_the_modes_say_which_cases_run():
    assert (CfdMode.UNIFORM.uniform, CfdMode.UNIFORM.tails) == (True, False)
    assert (CfdMode.TAIL.uniform, CfdMode.TAIL.tails) == (False, True)
    assert (CfdMode.BOTH.uniform, CfdMode.BOTH.tails) == (True, True)


def test_text_naming_a_choice_becomes_the_enum_and_anything_else_is_refused():
    spec = default_study()
    assert replace(spec.cfd, mode="tail").mode is CfdMode.TAIL
    with pytest.raises(ValueError, match="sideways"):
        CfdSettings(mode="sideways")
    with pytest.raises(ValueError, match="cloud"):
        CfdSettings(executor="cloud")
    assert PrintSettings(material="PETG").material.name == "petg"
    with pytest.raises(InvalidDesign, match="unobtainium"):
        PrintSettings(material="unobtainium")
