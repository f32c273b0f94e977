"""Half of the README's and docs/' sections outside the tour run as written, each in its own fresh folder.

The first, third, fifth ... such section is here, the others in
test_readme_sections_2.py, so that two workers share them.  A section's
``sh`` blocks run in order (tests/readme_runs.py says how) and every ``text
output`` must agree with the run within the stated tolerance.
"""

import pytest
from readme_runs import pages, section_failure, section_id, sections_outside_tours

PAGES = pages()
SECTIONS = sections_outside_tours(PAGES, 0, 2)


@pytest.mark.parametrize("where", SECTIONS or [None], ids=[section_id(*w) for w in SECTIONS] or ["none"])
def test_a_section_runs_as_written(where):
    assert where is not None, "no section outside the tour has a `sh` block in README.md or docs/"
    failure = section_failure(where[0].name, where[1])
    if failure:
        pytest.fail(failure, pytrace=False)
