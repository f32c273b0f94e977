"""Helpers shared by the command-line tests."""

from aerotail.cli import main


def run_error(capsys, args: list[str]) -> str:
    """Run ``aerotail ARGS`` in process; it must refuse with one error line and status 2."""
    status = main(args)
    captured = capsys.readouterr()
    assert status == 2
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("aerotail: error: ")
    return lines[0]
