"""The README contract's parts on hand-made pages: reading blocks, comparing outputs, running commands."""

import re
import time
from pathlib import Path

import pytest
from readme_blocks import read_page
from readme_compare import lines_agree, numbers_agree, output_differences
from readme_runs import (REPO, VENV_BIN, CommandFailed, aerotail_command_names, fresh_folder,
                         long_block_problems, run_differences, run_section, section_failure)

FIXTURE = Path(__file__).with_name("fixture_tour.md")
FENCE = "```"


def page_of(tmp_path: Path, text: str, whole: bool = False):
    """A page read from ``text`` written to a file (each fence written as ''' in ``text``)."""
    path = tmp_path / "page.md"
    path.write_text(text.replace("'''", FENCE))
    return read_page(path, "page.md", whole=whole)


# ---------------------------------------------------------------- reading


def test_the_fixture_reads_into_sections_blocks_commands_and_outputs():
    page = read_page(FIXTURE, "fixture_tour.md")
    assert page.problems == ()
    tour, other = page.sections
    assert (tour.title, tour.tour, other.title, other.tour) == ("A short tour", True, "A section of its own", False)
    budget, spur, later, study = tour.blocks
    assert budget.commands[0].text == ("aerotail frame budget --balancer-mass 5g --fraction 0.1 "
                                       "--section-diameter 2mm --density 1.11g/cm3")
    assert page.lines[budget.commands[0].line - 1].startswith("aerotail frame budget")
    assert [c.text for c in spur.commands][1] == "ls tour/spur"
    assert spur.output.text.splitlines() == list(page.lines[spur.output.start:spur.output.end - 1])
    # the output's fences are the lines the script rewrites between
    assert page.lines[spur.output.start - 1] == "```text output" and page.lines[spur.output.end - 1] == "```"
    assert later.output is None and not later.long
    assert study.long and tour.runnable == (budget, spur, later) and tour.long_blocks == (study,)
    assert [v.line for v in page.version_lines] == [8]


def test_a_comment_of_a_block_starts_no_section_and_an_indented_fence_is_read(tmp_path):
    page = page_of(tmp_path, "# Title\n\n## One\n\n'''sh\n# not a heading\necho a\n'''\n\n"
                             "1. a step\n\n   '''sh\n   echo b \\\n       c\n   '''\n\n"
                             "   '''text output\n   b c\n   '''\n")
    assert page.problems == ()
    (section,) = page.sections
    assert section.title == "One" and [c.text for b in section.blocks for c in b.commands] == ["echo a", "echo b c"]
    assert section.blocks[1].output.text == "b c" and section.blocks[1].output.indent == "   "


def test_a_whole_page_is_one_tour(tmp_path):
    page = page_of(tmp_path, "# The tour page\n\n## Step 1\n\n'''sh\necho a\n'''\n\n## Step 2\n\n'''sh\necho b\n'''\n",
                   whole=True)
    (section,) = page.sections
    assert section.tour and len(section.blocks) == 2


@pytest.mark.parametrize("text, line, words", [
    ("'''bash\necho a\n'''\n", 1, "tagged `bash`"),
    ("'''console\n$ aerotail frame\n'''\n", 1, "tagged `console`"),
    ("'''shell\necho a\n'''\n", 1, "tagged `shell`"),
    ("'''sh slow\necho a\n'''\n", 1, "tagged `sh slow`"),
    ("'''\naerotail frame budget\n'''\n", 1, "no tag"),
    ("'''text outputs\nx\n'''\n", 1, "unknown tag"),
    ("text\n\n'''text output\nx\n'''\n", 3, "must follow"),
    ("'''sh long\naerotail study run\n'''\n\n'''text output\nx\n'''\n", 5, "must follow"),
    ("'''sh\necho a\n'''\nsome words\n'''text output\na\n'''\n", 5, "must follow"),
    ("'''sh\nbash scripts/setup.sh --geometry-only\n'''\n", 2, "set-up"),
    ("'''sh\n# only a comment\n'''\n", 1, "no command"),
    ("'''sh\necho a \\\n'''\n", 2, "continued"),
    ("'''sh\necho a\n", 1, "never closed"),
    ("'''sh\ncd tour\n'''\n", 2, "would not reach the next line"),
    ("'''sh\nexport OUT=tour\n'''\n", 2, "would not reach the next line"),
    ("'''sh\nOUT=tour\n'''\n", 2, "would not reach the next line"),
])
def test_a_block_that_would_escape_the_test_is_a_problem_naming_its_line(tmp_path, text, line, words):
    page = page_of(tmp_path, text)
    assert len(page.problems) == 1, page.problems
    assert page.problems[0].startswith(f"page.md:{line}:") and words in page.problems[0]


def test_blocks_of_other_languages_are_ignored(tmp_path):
    page = page_of(tmp_path, "'''toml\n[frame]\n'''\n\n'''python\nimport aerotail\n'''\n\n'''json\n{}\n'''\n\n"
                             "'''text\nanything\n'''\n")
    assert page.problems == () and page.sections == ()


# ---------------------------------------------------------------- comparing


TABLE = """\
                 Frame material budget
┏━━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━┓
┃ quantity           ┃     value ┃
┡━━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━┩
│ max frame length l │  14.34 cm │
└────────────────────┴───────────┘
"""


def test_an_output_agrees_with_itself_and_with_a_wider_table_of_the_same_words():
    assert output_differences(TABLE, TABLE) == []
    wider = TABLE.replace("━━━━┓", "━━━━━━━┓").replace("     value", "        value").replace("───┘", "──────┘")
    assert output_differences(TABLE, "\n\n" + wider + "\n\n") == []


@pytest.mark.parametrize("shown, got", [
    ("1000.4", "1000.9"),          # 0.05 %: within 1e-3
    ("14.34", "14.35"),            # one unit of the last digit shown
    ("0.5", "0.6"),                # a unit of the last digit, though 20 %
    ("3.14159e-06", "3.1416e-06"),
    ("26,734", "26,740"),
    ("-0.306", "-0.3063"),
    ("209", "209.2"),
])
def test_numbers_within_the_tolerance_agree(shown, got):
    assert numbers_agree(shown, got)


@pytest.mark.parametrize("shown, got", [
    ("1.420", "1.407"),            # c.2's C_d of an old README against a fresh run
    ("0.5", "0.7"),
    ("14.34", "14.37"),
    ("3.14159e-06", "3.2e-06"),
    ("26,734", "27,734"),
    ("-0.306", "0.306"),
    ("1000", "1002"),
])
def test_numbers_outside_the_tolerance_differ(shown, got):
    assert not numbers_agree(shown, got)


@pytest.mark.parametrize("shown, got", [
    ("converged in 219 s", "converged in 3.5 s"),
    ("aerotail: [     0.1 s] design built", "aerotail: [  12.0 s] design built"),
    ("written: /tmp/readme-ab12/tour/x.stl", "written: /tmp/pytest-of-u/x/tour/x.stl"),
    ("cases (\"/tmp/a\", 2)", "cases (\"/tmp/b/c\", 2)"),
    ("C_d   1.462,   501 iterations", "C_d 1.4625, 501 iterations"),
])
def test_seconds_and_tmp_paths_are_not_compared(shown, got):
    assert lines_agree(shown, got)


@pytest.mark.parametrize("shown, got", [
    ("3.2 ms", "45 ms"),           # milliseconds are not a run time in seconds
    ("/home/a/x.stl", "/home/b/x.stl"),
    ("area 3.142 mm2", "area 3.142 mm3"),
    ("design a.2", "design a.3"),
    ("design c2", "design c3"),
    ("aerotail, version 0.1.0", "aerotail, version 0.2.0"),
    ("verdict: meshes", "verdict: does not mesh"),
    ("2 ribs", "2 ribs 3"),
    ("ribs 2", "ribs two"),
])
def test_words_names_and_versions_are_compared_exactly(shown, got):
    assert not lines_agree(shown, got)


def test_an_extra_or_a_missing_line_differs_and_is_named():
    shown = "a 1\nb 2\n"
    extra = output_differences(shown, "a 1\nb 2\nc 3\n")
    assert extra[0] == "2 lines shown, the run printed 3" and "line 3: not shown, got 'c 3'" in extra
    missing = output_differences(shown, "a 1\n")
    assert "line 2: shown 'b 2', not printed" in missing
    assert output_differences(shown, "a 1\n\nb 2\n") != []     # a blank line inside counts
    assert output_differences(shown, "a 1\nb 9\n") == ["line 2: shown 'b 2', got 'b 9'"]


# ---------------------------------------------------------------- running


def test_a_section_runs_in_order_in_a_fresh_folder_with_the_venv_first(tmp_path, monkeypatch):
    monkeypatch.setenv("AEROTAIL_EXAMPLES", "/nowhere")
    page = page_of(tmp_path, "## Part\n\n'''sh\nls\n'''\n\n"
                             "'''sh\nprintf 'made\\n' > made.txt\ncat made.txt\n'''\n\n'''text output\nmade\n'''\n\n"
                             "'''sh\ncommand -v aerotail\n'''\n\n"
                             "'''sh\necho \"[$AEROTAIL_EXAMPLES]\" $COLUMNS; readlink examples\n'''\n")
    with fresh_folder() as folder:
        listing, made, where, env = run_section("page.md", page.sections[0], folder)
    assert listing.stdout == "examples\n"
    assert made.stdout == "made\n" and run_differences("page.md", [made]) == []
    assert where.stdout == f"{VENV_BIN / 'aerotail'}\n"
    assert env.stdout == f"[] 80\n{REPO / 'examples'}\n"


def test_a_failing_command_names_its_page_line_and_command_with_its_stderr_and_ends_the_run(tmp_path):
    page = page_of(tmp_path, "## Part\n\n'''sh\necho fine\n# then\necho 'no such input' >&2; exit 3\n"
                             "touch after\n'''\n")
    with fresh_folder() as folder:
        with pytest.raises(CommandFailed) as failed:
            run_section("page.md", page.sections[0], folder)
        assert not (folder / "after").exists()
    message = str(failed.value)
    assert message.startswith("page.md:6: `echo 'no such input' >&2; exit 3` exited 3 after")
    assert message.endswith("its stderr ends:\nno such input")


def test_a_command_past_its_timeout_is_stopped_with_its_children(tmp_path):
    page = page_of(tmp_path, "'''sh\nsleep 60 & sleep 60; echo never\n'''\n")
    start = time.monotonic()
    with fresh_folder() as folder:
        with pytest.raises(CommandFailed, match=r"page.md:2: .* ran past its 0.5 s and was stopped"):
            run_section("page.md", page.sections[0], folder, timeout_s=0.5)
    assert time.monotonic() - start < 10


@pytest.mark.parametrize("line, names", [
    ("aerotail cfd run cases/hemisphere --np 2", [["cfd", "run", "cases/hemisphere"]]),
    ("bash scripts/setup.sh && .venv/bin/aerotail study run --out study-out", [["study", "run"]]),
    ("aerotail study run > study.log 2>&1", [["study", "run"]]),
    ("AEROTAIL_EXAMPLES=x time aerotail rank a.csv --omega 1 | tee log", [["rank", "a.csv"]]),
    ("aerotail cfd submit cases/* --slurm; aerotail cfd status cases  # and so on",
     [["cfd", "submit", "cases/*"], ["cfd", "status", "cases"]]),
    ("python benchmarks/tail_cfd.py --out x", []),
    ("echo aerotail", []),
])
def test_the_aerotail_commands_of_a_line_are_named(line, names):
    assert aerotail_command_names(line) == names


def test_a_long_block_must_name_real_commands_and_scripts(tmp_path):
    page = page_of(tmp_path, "'''sh long\naerotail frame budget --mass 3g\naerotail frame nosuch --x 1\n"
                             "bash scripts/setup.sh; python benchmarks/none_such.py\n'''\n\n"
                             "'''sh long\naerotail frame budget\naerotail nosuch\n'''\n")
    problems = long_block_problems("page.md", page.blocks)
    assert len(problems) == 3, problems
    assert problems[0].startswith("page.md:3: `aerotail frame nosuch --help` fails (status 2: aerotail: error: ")
    assert problems[1] == "page.md:4: `benchmarks/none_such.py` is not in the repository"
    assert problems[2].startswith("page.md:9: `aerotail nosuch --help` fails (status 2:")


def test_the_set_up_is_never_run_from_a_sh_block(tmp_path):
    page = page_of(tmp_path, "'''sh\necho first > first.txt\nbash scripts/setup.sh\n'''\n")
    with fresh_folder() as folder:
        with pytest.raises(CommandFailed, match=r"^page.md:3: `bash scripts/setup.sh` is not run: the set-up"):
            run_section("page.md", page.sections[0], folder)
        assert not (folder / "first.txt").exists()


def test_two_runs_of_the_fixture_tour_agree_and_a_number_moved_by_1_percent_is_caught():
    page = read_page(FIXTURE, "fixture_tour.md")
    tour = page.sections[0]
    with fresh_folder() as folder:
        first = run_section(page.name, tour, folder)
        assert (folder / "tour" / "spur" / "gear.stl").is_file()
    with fresh_folder() as folder:
        second = run_section(page.name, tour, folder)
    assert [r.block for r in first] == list(tour.runnable)
    for one, other in zip(first, second):
        assert output_differences(one.stdout, other.stdout) == []
    table = first[0].stdout
    number = re.search(r"(?<![\w.])\d+\.\d+(?![\w.])", table)
    moved = table[:number.start()] + f"{float(number[0]) * 1.01:.6g}" + table[number.end():]
    (difference,) = output_differences(moved, table)
    assert difference.startswith(f"line {table[:number.start()].count(chr(10)) + 1}: shown ")
    # the next section starts in a folder of its own: the tour's tour/ is not there
    assert section_failure(page.name, page.sections[1]) is None
