"""The ``aerotail`` console script.

Interrupts are noted from this module's first line on: SIGINT and SIGTERM
that arrive while the command's heavy imports (numpy, click, rich...) load
end it with status 130 or 143 and one line, as they do later, and not with a
traceback.  From :func:`main` on, :mod:`geomtools.processes` owns them.  (A
signal in the interpreter's own start-up, before this module runs, gets
Python's default: a traceback, and the process ends by the signal.)
"""

import signal
import sys

_early: list[int] = []


def _note(signum, frame) -> None:
    _early.append(signum)  # nothing to unwind yet: main() reports it


for _signum in (signal.SIGINT, signal.SIGTERM):
    signal.signal(_signum, _note)

__all__ = ["main"]


def _early_exit() -> int:
    name = signal.Signals(_early[0]).name
    sys.stderr.write(f"aerotail: error: interrupted by {name}\n")
    return 128 + _early[0]


def main() -> int:
    """Run ``aerotail`` with the arguments of ``sys.argv``; its exit status."""
    from geomtools import processes

    installed = processes.install_interrupt_handlers()  # it keeps _note as the handler to put back
    try:
        if _early:
            return _early_exit()
        try:
            from aerotail.cli import main as command
        except KeyboardInterrupt as exc:
            signum = exc.signum if isinstance(exc, processes.Interrupted) else processes.interrupt_signal()
            interrupt = processes.Interrupted(signum or signal.SIGINT)
            sys.stderr.write(f"aerotail: error: {interrupt}\n")
            return interrupt.exit_status
        return command()
    finally:
        if installed:
            processes.restore_interrupt_handlers()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
