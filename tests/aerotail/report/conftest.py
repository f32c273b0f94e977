"""Fixtures shared by the report's tests."""

import pytest

from aerotail.report import write_report
from report_cases import make_study


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    summary, pictures = make_study(out)
    paths = write_report(summary, out)
    return out, summary, pictures, paths
