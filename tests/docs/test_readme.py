"""The README and docs/ keep their contract (readme_blocks says it), and the tour runs as written.

The tour (the README's section with "tour" in its heading, or docs/tour.md)
runs in one fresh folder, in order, as a reader pastes it; every output it
shows must agree with the real run's within the stated tolerance.  The
commands of ``sh long`` blocks are not run, but each must name a real
``aerotail`` command and the scripts it names must exist.  The other
sections run in tests/docs/test_readme_sections.py and _2.py.  Refresh the outputs
with ``.venv/bin/python scripts/readme_outputs.py``.
"""

import re

import pytest
from readme_blocks import LONG_TAG, SETUP_RE
from readme_runs import aerotail_version, long_block_problems, pages, section_failure, section_id

PAGES = pages()
README = PAGES[0]
TOURS = [(p, s) for p in PAGES for s in p.sections if s.tour and s.runnable]
SHOWING = [p for p in PAGES if any(b.output for b in p.blocks)]
LONG = [p for p in PAGES if any(b.long for b in p.blocks)]


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_block_of_a_page_is_marked_by_the_contract(page):
    if page.problems:
        pytest.fail("\n".join(page.problems), pytrace=False)


def test_the_readme_has_commands_the_test_runs_and_its_set_up_is_marked_long():
    assert any(s.runnable for s in README.sections), "README.md has no `sh` block: the README test runs nothing"
    setup = [c for b in README.blocks if b.long for c in b.commands if SETUP_RE.search(c.text)]
    assert setup, f"README.md names no `bash scripts/setup.sh` in a `{LONG_TAG}` block"


@pytest.mark.parametrize("page", SHOWING or [None], ids=[p.name for p in SHOWING] or ["none"])
def test_a_page_that_shows_outputs_names_the_version_that_made_them(page):
    assert page is not None, "neither README.md nor docs/ shows a `text output` block"
    assert len(page.version_lines) == 1, (f"{page.name}: {len(page.version_lines)} version lines "
                                          "(one, under the tour's heading)")
    (named,) = page.version_lines
    assert re.fullmatch(r"[0-9a-f]{7,40}", named.commit), f"{page.name}:{named.line}: commit {named.commit!r}"
    assert named.version == aerotail_version(), (f"{page.name}:{named.line}: outputs of aerotail {named.version}; "
                                                 "run scripts/readme_outputs.py")


@pytest.mark.parametrize("where", TOURS or [None], ids=[section_id(*w) for w in TOURS] or ["none"])
def test_the_tour_runs_as_written(where):
    assert where is not None, "no tour with `sh` blocks: README.md has no section titled with 'tour' and no docs/tour.md"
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
