"""Every section of the README and docs/ outside the tour runs as written, each in its own fresh folder.

Its ``sh`` blocks run in order (tests/readme_runs.py says how) and every
``text output`` agrees with the run within the stated tolerance; the
commands of its ``sh long`` blocks are not run, but each must name a real
``aerotail`` command and the scripts it names must exist.
"""

import pytest
from readme_runs import long_block_problems, pages, section_failure, section_id

PAGES = pages()
README = PAGES[0]
SECTIONS = [(p, s) for p in PAGES for s in p.sections if s.runnable and not s.tour]
LONG = [p for p in PAGES if any(b.long for b in p.blocks)]


@pytest.mark.parametrize("where", SECTIONS or [None], ids=[section_id(*w) for w in SECTIONS] or ["none"])
def test_a_section_runs_as_written(where):
    if where is None:
        assert any(s.runnable for s in README.sections), "README.md has no `sh` block: the README test runs nothing"
        return
    page, section = where
    failure = section_failure(page.name, section)
    if failure:
        pytest.fail(failure, pytrace=False)


@pytest.mark.parametrize("page", LONG or [None], ids=[p.name for p in LONG] or ["none"])
def test_the_long_commands_name_real_commands_and_scripts(page):
    assert page is not None, "README.md has no `sh long` block (the set-up and the whole study are)"
    problems = long_block_problems(page.name, [b for b in page.blocks if b.long])
    if problems:
        pytest.fail("\n".join(problems), pytrace=False)
