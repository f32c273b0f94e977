"""The lock file against pyproject.toml, and the installed set against the lock.

``pyproject.toml`` states loose, honest bounds; ``requirements.lock`` pins the
exact set the set-up installs.  These tests keep the two in agreement and
check that the environment running the suite is the locked one.
"""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s\\;]+)")


def parse_lock(text: str) -> dict[str, dict]:
    """``{canonical name: {"version": Version, "hashes": [..]}}`` of a lock text."""
    pins: dict[str, dict] = {}
    current = None
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        match = PIN.match(line)
        if match:
            name = canonicalize_name(match.group(1))
            if name in pins:
                raise ValueError(f"line {number}: {name} is pinned twice")
            current = pins[name] = {"version": Version(match.group(2)), "hashes": []}
        elif line.startswith("--hash=sha256:") and current is not None:
            current["hashes"].append(line.split(":", 1)[1].rstrip(" \\"))
        else:
            raise ValueError(f"line {number}: not a pin or a hash: {raw!r}")
    return pins


def declared_requirements() -> list[tuple[str, Requirement]]:
    """Every requirement the lock must cover, with where it is declared."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    out = [("dependencies", Requirement(text)) for text in project["dependencies"]]
    for extra, texts in project.get("optional-dependencies", {}).items():
        out += [(f"optional-dependencies.{extra}", Requirement(text)) for text in texts]
    tools = ROOT / "scripts" / "build-tools.in"
    for line in tools.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            out.append(("scripts/build-tools.in", Requirement(line)))
    return out


def lock_problems(pins: dict[str, dict], requirements) -> list[str]:
    """What is wrong between a parsed lock and the declared requirements."""
    problems = []
    for where, req in requirements:
        name = canonicalize_name(req.name)
        if name not in pins:
            problems.append(f"{req} ({where}) is not in the lock")
        elif not req.specifier.contains(pins[name]["version"], prereleases=True):
            problems.append(f"{req} ({where}): the lock has {name}=={pins[name]['version']}")
    for name, pin in pins.items():
        if not pin["hashes"]:
            problems.append(f"{name}=={pin['version']} has no hash")
    return problems


def test_every_declared_dependency_is_locked_inside_its_bounds():
    pins = parse_lock(LOCK.read_text())
    assert lock_problems(pins, declared_requirements()) == []
    # The package the last fresh machine broke on is held to the ported major version.
    assert pins["manifold3d"]["version"].major == 4


def test_the_agreement_check_catches_a_missing_pin_a_pin_out_of_bounds_and_a_missing_hash():
    pins = parse_lock("numpy==2.0.0 \\\n    --hash=sha256:ab\nscipy==1.1\n")
    reqs = [("dependencies", Requirement("numpy>=2.1")), ("dependencies", Requirement("click>=8")),
            ("dependencies", Requirement("scipy"))]
    problems = lock_problems(pins, reqs)
    assert problems == ["numpy>=2.1 (dependencies): the lock has numpy==2.0.0",
                        "click>=8 (dependencies) is not in the lock",
                        "scipy==1.1 has no hash"]


def test_a_malformed_lock_line_is_refused():
    with pytest.raises(ValueError, match="line 2: not a pin"):
        parse_lock("numpy==2.0.0 \\\n  numpy>=2\n")
    with pytest.raises(ValueError, match="pinned twice"):
        parse_lock("numpy==2.0.0\nNumPy==2.0.1\n")


def test_the_installed_packages_are_exactly_the_locked_ones():
    """The environment running the suite is the locked set, nothing more or less
    (aerotail itself aside).  ``scripts/check-latest.sh`` deselects this test:
    its scratch environment is the newest releases on purpose."""
    pins = parse_lock(LOCK.read_text())
    installed = {}
    for dist in metadata.distributions():
        name = canonicalize_name(dist.metadata["Name"])
        if name != "aerotail":
            installed[name] = Version(dist.version)
    locked = {name: pin["version"] for name, pin in pins.items()}
    extra = sorted(f"{n}=={v}" for n, v in installed.items() if n not in locked)
    missing = sorted(f"{n}=={v}" for n, v in locked.items() if n not in installed)
    moved = sorted(f"{n}: installed {installed[n]}, locked {locked[n]}"
                   for n in locked.keys() & installed.keys() if installed[n] != locked[n])
    assert (extra, missing, moved) == ([], [], [])
