"""Public names loaded on first use (geomtools.lazy)."""

import sys

import pytest

from geomtools.lazy import lazy_public


@pytest.fixture
def probe(tmp_path, monkeypatch):
    """A package ``lazy_probe`` whose submodule ``heavy`` defines ``VALUE``."""
    package = tmp_path / "lazy_probe"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "heavy.py").write_text("VALUE = 42\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "lazy_probe"
    for name in ("lazy_probe.heavy", "lazy_probe"):
        sys.modules.pop(name, None)


def test_a_name_loads_its_submodule_only_when_asked_for(probe):
    names, getattr_ = lazy_public(probe, {"VALUE": "heavy", "OTHER": "heavy"})
    assert names == ["OTHER", "VALUE"]
    assert "lazy_probe.heavy" not in sys.modules
    assert getattr_("VALUE") == 42
    assert "lazy_probe.heavy" in sys.modules


def test_an_unknown_name_is_an_attribute_error_naming_the_package(probe):
    _, getattr_ = lazy_public(probe, {"VALUE": "heavy"})
    with pytest.raises(AttributeError, match="module 'lazy_probe' has no attribute 'value'"):
        getattr_("value")
    assert "lazy_probe.heavy" not in sys.modules
