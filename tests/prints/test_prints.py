"""The package's public surface (prints/__init__.py)."""

from __future__ import annotations

import pytest

import prints


@pytest.mark.parametrize("name", prints.__all__)
def test_prints_public_names_resolve(name):
    assert getattr(prints, name) is not None
