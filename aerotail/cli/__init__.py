"""The ``aerotail`` command.

:func:`main` runs the root group :data:`cli` and owns the exit statuses:

- 0: success, and ``--help`` / ``--version``;
- 2: bad input of any sort (a missing or unknown option, a bad choice, a
  value of the wrong kind or out of range, an infeasible design), reported as
  one line ``aerotail: error: ...`` on stderr, without a usage block;
- 1: any other :class:`~geomtools.errors.AerotailError`, also as one line;
  and an internal error (a bug): one line naming the exception and the log
  file that holds its traceback, never a bare traceback;
- 130 and 143: interrupted by SIGINT (Ctrl-C) or SIGTERM (a batch system),
  one line ``aerotail: error: interrupted by SIGINT``; every program the
  command started (OpenFOAM, MPI, the slicer) is ended first
  (:mod:`geomtools.processes`).

A file the system refuses (permission denied, a name too long, a full disk)
is the user's to fix: exit 2, one line naming the file.  Library warnings
(trimesh's, numpy's) are not printed on the way.
"""

from __future__ import annotations

import datetime
import errno
import logging
import os
import signal
import sys
import tempfile
import threading
import traceback
import warnings
from collections.abc import Sequence
from pathlib import Path

import click

from aerotail import __version__
from aerotail.cli._common import PROG, UsageFailure, error_line, option_label
from geomtools import processes
from geomtools.signals import import_held
from geomtools.errors import AerotailError

__all__ = ["cli", "main"]


#: Each command of the root group and the module and name that define it.
COMMANDS = {
    "frame": ("aerotail.cli.frame", "frame_group"),
    "di": ("aerotail.cli.di", "di_group"),
    "study": ("aerotail.cli.study", "study_group"),
    "cfd": ("aerotail.cli.cfd", "cfd_group"),
    "gears": ("aerotail.cli.gears", "gears_group"),
    "prints": ("aerotail.cli.prints", "prints_command"),
    "rank": ("aerotail.cli.rank", "rank_command"),
}


class _LazyGroup(click.Group):
    """The root group: a command's module is imported when it is asked for,
    so ``aerotail gears ...`` does not pay for the CFD or the ranking code."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(set(COMMANDS) | set(self.commands))

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name in self.commands or name not in COMMANDS:
            return super().get_command(ctx, name)
        module, attribute = COMMANDS[name]
        command = getattr(import_held(module), attribute)
        self.add_command(command, name)
        return command


@click.group(
    PROG,
    cls=_LazyGroup,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)
@click.version_option(__version__, "--version", prog_name=PROG)
def cli() -> None:
    """Design drag-inducer tails, gears and their CFD cases for small jumping robots.

    Quantities take a unit (12cm, 120mm, 1.11g/cm3); a bare number is in the
    unit each option's help states.  --json prints one JSON object in SI.
    """




def _subcommand_path(ctx: click.Context | None) -> str:
    """``frame budget`` for the context of ``aerotail frame budget``."""
    if ctx is None:
        return PROG
    return ctx.command_path


def _clean(message: str) -> str:
    """A click message as a clause: no trailing full stop."""
    return message.strip().rstrip(".")


def _usage_message(exc: click.UsageError) -> str:
    """One line for a click usage error: the option first, then the rule."""
    path = _subcommand_path(exc.ctx)
    if isinstance(exc, click.MissingParameter):
        name = option_label(exc.param) or exc.param_hint or "a parameter"
        what = exc.param_type or "option"
        return f"{name}: required {what} not given (see '{path} --help')"
    if isinstance(exc, click.NoSuchOption):
        line = f"{exc.option_name}: no such option for '{path}'"
        if exc.possibilities:
            line += f" (did you mean {', '.join(sorted(exc.possibilities))}?)"
        return line
    no_such_command = getattr(click.exceptions, "NoSuchCommand", None)  # click >= 8.4
    if no_such_command is not None and isinstance(exc, no_such_command):
        commands = exc.ctx.command.list_commands(exc.ctx) if exc.ctx else []
        known = f" (commands: {', '.join(commands)})" if commands else ""
        return f"'{exc.command_name}': no such command of '{path}'{known}"
    if isinstance(exc, click.BadParameter):
        name = option_label(exc.param) or exc.param_hint
        return f"{name}: {_clean(exc.message)}" if name else _clean(exc.message)
    if isinstance(exc, click.BadOptionUsage):
        if "requires an argument" in exc.message:
            return f"{exc.option_name}: needs a value"
        return f"{exc.option_name}: {_clean(exc.message)}"
    return f"{path}: {_clean(exc.message)}"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``aerotail`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments after the program name; ``sys.argv[1:]`` by default.

    Returns
    -------
    int
        The exit status (0, 1, 2, 3, 130 or 143; see the module docstring).
    """
    warnings.simplefilter("ignore")
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)
    handlers = threading.current_thread() is threading.main_thread() and processes.install_interrupt_handlers()
    try:
        status = _run(argv)
        signum = processes.interrupt_signal()
        if signum is not None and status != 128 + signum:  # an interrupt a library swallowed (trimesh's imports)
            return _interrupted(None)
        return status
    except KeyboardInterrupt as exc:  # arrived outside the command (while an error was reported)
        return _interrupted(exc)
    finally:
        processes.end_all()
        if handlers:
            processes.restore_interrupt_handlers()


def _interrupted(exc: BaseException | None) -> int:
    """Report an interrupt in one line; its exit status (128 + the signal)."""
    signum = exc.signum if isinstance(exc, processes.Interrupted) else processes.interrupt_signal()
    interrupt = processes.Interrupted(signum or signal.SIGINT)
    processes.end_all()
    click.echo(error_line(str(interrupt)), err=True)
    return interrupt.exit_status


def _run(argv: Sequence[str] | None) -> int:
    try:
        result = cli.main(
            args=list(argv) if argv is not None else None,
            prog_name=PROG,
            standalone_mode=False,
        )
    except click.Abort as exc:  # click's name for an interrupt (KeyboardInterrupt, EOF at a prompt)
        if isinstance(exc.__context__, KeyboardInterrupt) or processes.interrupt_signal() is not None:
            return _interrupted(exc.__context__)
        click.echo(error_line("aborted"), err=True)
        return 1
    except KeyboardInterrupt as exc:
        return _interrupted(exc)
    except Exception as exc:
        if processes.interrupt_signal() is not None:
            # After an interrupt, an error is its doing: a library that catches
            # every exception (trimesh's) turns the interrupt into a wrong value
            # that fails later.  The user asked to stop, and it stopped.
            return _interrupted(None)
        return _failure(exc)
    return result if isinstance(result, int) else 0


def _failure(exc: Exception) -> int:
    """Report a command's failure in one line (a usage error, the user's file, a design, a bug)."""
    if isinstance(exc, click.exceptions.NoArgsIsHelpError):
        # "aerotail" or "aerotail frame" alone: the help is the message.
        click.echo(exc.ctx.get_help(), err=True)
        return 2
    if isinstance(exc, UsageFailure):
        exc.show()
        return exc.exit_code
    if isinstance(exc, click.UsageError):
        click.echo(error_line(_usage_message(exc)), err=True)
        return 2
    if isinstance(exc, click.ClickException):
        click.echo(error_line(exc.format_message()), err=True)
        return exc.exit_code
    if isinstance(exc, AerotailError):
        click.echo(error_line(str(exc) or type(exc).__name__), err=True)
        return 1
    if isinstance(exc, OSError) and exc.errno not in _INTERNAL_ERRNO:
        click.echo(error_line(_os_message(exc)), err=True)
        return 2
    return _internal_error(exc)  # a bug: one line and the traceback in a log


#: OS errors that are not the user's doing (a bug in how a call was made).
_INTERNAL_ERRNO = {errno.EINVAL, errno.EBADF, errno.EFAULT}


def _os_message(exc: OSError) -> str:
    """One clause for an OS error on a user's file: the file, then the reason."""
    reason = exc.strerror or str(exc)
    names = [name for name in (exc.filename, exc.filename2) if name]
    return f"{' -> '.join(map(str, names))}: {reason.lower()}" if names else reason.lower()


def crash_log_folder() -> Path:
    """Where the tracebacks of internal errors go: ``$AEROTAIL_LOG_DIR`` or the temp folder."""
    return Path(os.environ.get("AEROTAIL_LOG_DIR") or tempfile.gettempdir())


def _internal_error(exc: BaseException) -> int:
    """Report a bug as one line and write its traceback to a log file; exit 1."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    text = "".join(traceback.format_exception(exc))
    summary = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
    try:
        folder = crash_log_folder()
        folder.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(prefix=f"aerotail-crash-{stamp}-", suffix=".log", dir=folder)
        with os.fdopen(handle, "w") as log:
            log.write(f"aerotail {__version__} {' '.join(sys.argv)}\n{text}")
        where = f"the traceback is in {name}"
    except OSError as log_error:
        where = f"no log could be written ({log_error.strerror or log_error})"
    click.echo(error_line(f"internal error ({summary}); {where}; please report it"), err=True)
    return 1


if __name__ == "__main__":  # pragma: no cover - python -m aerotail.cli runs __main__
    sys.exit(main())
