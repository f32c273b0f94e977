"""What the cfd commands say of a case written but never run.

``cfd forces`` refuses it in one line that says how to run it, and a dry run
of ``cfd submit`` offers no command that cannot work yet (``cfd status``
needs a batch a real submission records).  In process, through
:func:`aerotail.cli.main`; no OpenFOAM or Slurm is needed.
"""

import contextlib
import io
import shutil

import pytest

from aerotail.cli import main
from cfd_cases.records import CaseState, CaseStatus


def invoke(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in args])
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    root = tmp_path_factory.mktemp("unrun")
    assert invoke(["di", "shape", "plate", "--perimeter", "8cm", "--no-preview", "--out", root / "plate",
                   "--json"])[0] == 0
    assert invoke(["cfd", "case", "--design", root / "plate" / "design.json", "--out", root / "c1",
                   "--json"])[0] == 0
    return root / "c1"


@pytest.mark.parametrize("json_out", [[], ["--json"]])
def test_forces_of_a_case_never_run_exits_2_saying_how_to_run_it(case, json_out):
    status, out, err = invoke(["cfd", "forces", case, *json_out])
    assert status == 2 and out == ""
    assert err.splitlines() == [f"aerotail: error: CASE '{case}': has not run yet: no forces to report; "
                                f"run it with 'aerotail cfd run {case}'"]


def test_forces_of_a_case_still_running_exits_2_saying_so(case, tmp_path):
    running = tmp_path / "running"
    shutil.copytree(case, running)
    CaseStatus(state=CaseState.RUNNING, step="simpleFoam").write(running)
    status, out, err = invoke(["cfd", "forces", running])
    assert status == 2 and out == ""
    assert err.splitlines() == [f"aerotail: error: CASE '{running}': is still running: its forces are reported "
                                f"when it has finished"]


def test_a_dry_run_offers_the_status_command_only_for_after_a_submission(case, tmp_path):
    batch = tmp_path / "batch"
    status, out, err = invoke(["cfd", "submit", "--slurm", "--dry-run", "--batch-dir", batch, case])
    assert status == 0, err
    assert "would run: c1" in out
    assert " ".join(out.split()).endswith(
        f"batch folder: {batch.resolve()}, no batch recorded yet: the same command without --dry-run submits "
        f"it, and then 'aerotail cfd status {batch.resolve()}' follows it")
    # Offered as it is, the status command would fail: the dry run recorded no batch.
    status, _, err = invoke(["cfd", "status", batch])
    assert status == 2 and "not a submitted batch" in err
