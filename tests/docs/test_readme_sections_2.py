"""The other half of the README's and docs/' sections outside the tour (see test_readme_sections.py)."""

import pytest
from readme_runs import pages, section_failure, section_id, sections_outside_tours

PAGES = pages()
SECTIONS = sections_outside_tours(PAGES, 1, 2)


@pytest.mark.parametrize("where", SECTIONS or [None], ids=[section_id(*w) for w in SECTIONS] or ["none"])
def test_a_section_runs_as_written(where):
    assert where is not None, "fewer than two sections outside the tour have a `sh` block in README.md or docs/"
    failure = section_failure(where[0].name, where[1])
    if failure:
        pytest.fail(failure, pytrace=False)
