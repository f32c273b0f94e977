"""The packages' curated public surfaces resolve, and the layering holds."""

import ast
import importlib
from pathlib import Path

import pytest

import drag_inducers
import gears
import geomtools

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", drag_inducers.__all__)
def test_drag_inducers_public_names_resolve(name):
    assert getattr(drag_inducers, name) is not None


@pytest.mark.parametrize("name", gears.__all__)
def test_gears_public_names_resolve(name):
    assert getattr(gears, name) is not None


@pytest.mark.parametrize("name", geomtools.__all__)
def test_geomtools_public_names_resolve(name):
    assert getattr(geomtools, name) is not None


def _imported_modules(package: str) -> set[str]:
    found = set()
    for path in (ROOT / package).rglob("*.py"):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module.split(".")[0])
    return found


@pytest.mark.parametrize("package, forbidden", [
    ("geomtools", {"aerotail", "drag_inducers", "gears", "cfd_cases", "prints", "design_search"}),
    ("drag_inducers", {"aerotail", "cfd_cases", "prints", "design_search"}),
    ("gears", {"aerotail", "cfd_cases", "prints", "drag_inducers", "design_search"}),
    ("cfd_cases", {"aerotail", "design_search"}),
    ("prints", {"aerotail", "design_search"}),
    ("design_search", {"aerotail"}),
])
def test_domain_packages_import_only_downwards(package, forbidden):
    imported = _imported_modules(package)
    assert not (imported & forbidden), f"{package} imports {sorted(imported & forbidden)}"


def test_every_module_imports():
    for package in ("geomtools", "drag_inducers", "gears", "cfd_cases", "design_search", "aerotail"):
        for path in (ROOT / package).rglob("*.py"):
            module = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            if module.endswith("__main__"):
                continue
            importlib.import_module(module.removesuffix(".__init__"))
