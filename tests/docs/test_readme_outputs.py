"""scripts/readme_outputs.py rewrites a page's outputs and version line from a real run, or only checks them."""

import re
import subprocess
from pathlib import Path

from readme_runs import REPO, VENV_BIN, aerotail_version

FENCE = "```"
PAGE = """\
# A page

## A tour

Outputs below are from aerotail VERSION (commit SHORTHASH), made by scripts/readme_outputs.py; numbers agree within 0.1 %.

'''sh
# the speed, then how long it took
printf 'speed 16.04 m/s\\nsolved in 3.2 s\\n'
'''

'''text output
speed 16.00 m/s
solved in 99 s
'''

Words between.

'''sh
printf 'a\\n\\n'
'''

'''text output
a
'''
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "page.md"
    path.write_text(text.replace("'''", FENCE))
    return path


def script(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(VENV_BIN / "python"), str(REPO / "scripts" / "readme_outputs.py"), *args],
                          cwd=REPO, capture_output=True, text=True, timeout=300)


def test_check_names_each_difference_and_writes_nothing_then_a_run_rewrites_and_check_passes(tmp_path):
    page = write(tmp_path, PAGE)
    before = page.read_text()
    checked = script("--check", str(page))
    assert checked.returncode == 1, checked.stderr
    assert f"{page}:12: the output shown for `printf 'speed 16.04 m/s\\nsolved in 3.2 s\\n'` (line 9)" in checked.stdout
    assert "line 1: shown 'speed 16.00 m/s', got 'speed 16.04 m/s'" in checked.stdout
    assert "solved" not in checked.stdout.split("got 'speed 16.04 m/s'")[1]     # the seconds are not compared
    assert f"{page}:5: the outputs are said to be from aerotail VERSION, this is {aerotail_version()}" in checked.stdout
    assert page.read_text() == before

    written = script(str(page))
    assert written.returncode == 0, written.stderr
    after = page.read_text().splitlines()
    assert after[12:14] == ["speed 16.04 m/s", "solved in 3.2 s"]
    named = re.fullmatch(r"Outputs below are from aerotail (\S+) \(commit ([0-9a-f]+)\), made by "
                         r"scripts/readme_outputs\.py; numbers agree within 0\.1 %\.", after[4])
    assert named and named[1] == aerotail_version()
    assert subprocess.run(["git", "cat-file", "-e", f"{named[2]}^{{commit}}"], cwd=REPO).returncode == 0
    # everything else is as it was (the second output agreed to the letter: not touched)
    unchanged = before.splitlines()
    assert after[:4] == unchanged[:4] and after[5:12] == unchanged[5:12] and after[14:] == unchanged[14:]
    assert f"{page}:23:" not in written.stdout

    again = script("--check", str(page))
    assert again.returncode == 0, again.stdout + again.stderr


def test_a_failing_command_stops_the_script_naming_its_line_and_nothing_is_written(tmp_path):
    page = write(tmp_path, PAGE.replace("printf 'a\\n\\n'", "ls no-such-file"))
    before = page.read_text()
    ran = script(str(page))
    assert ran.returncode == 1
    assert f"{page}:20: `ls no-such-file` exited 2" in ran.stderr and "No such file" in ran.stderr
    assert page.read_text() == before


def test_a_page_that_breaks_the_contract_or_lacks_its_version_line_fails(tmp_path):
    page = write(tmp_path, PAGE.replace("'''sh\nprintf 'a", "'''bash\nprintf 'a"))
    ran = script("--check", str(page))
    assert ran.returncode == 1 and f"{page}:19: a block tagged `bash`" in ran.stderr
    page = write(tmp_path, PAGE.replace("Outputs below are from", "Outputs are from"))
    ran = script(str(page))
    assert ran.returncode == 1 and f"{page}: no version line; put this line under the tour's heading" in ran.stdout
