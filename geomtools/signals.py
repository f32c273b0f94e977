"""SIGINT and SIGTERM held back over a block that must not be cut short.

Python runs a signal's handler in the main thread between two bytecodes, so
an interrupt can land anywhere, and a few places cannot take it:

- the two renames of a staged output folder's swap (:mod:`geomtools.outdir`):
  an exception between them would leave the folder absent;
- ``import pyvista``: VTK's modules do not survive an exception raised while
  they load (a segmentation fault, or the interrupt turned into an
  ``ImportError`` "Failed to load vtkRenderingContextOpenGL2");
- the import of a command's modules (:func:`import_held`): trimesh catches
  ``BaseException`` round its optional imports, so an interrupt landing
  there is swallowed and comes back later as a TypeError.

:func:`held_signals` installs a handler that only notes the signals for the
block, puts the earlier handlers back after it and then delivers what
arrived, once each, so that the earlier handler (Python's KeyboardInterrupt,
:mod:`geomtools.processes`' interrupt) acts as soon as the block is over.
"""

from __future__ import annotations

import importlib
import signal
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from types import ModuleType

__all__ = ["held_signals", "import_held"]


@contextmanager
def held_signals(signums: Iterable[int] = (signal.SIGINT, signal.SIGTERM)) -> Iterator[None]:
    """Hold ``signums`` back for the block, then deliver those that arrived.

    In a thread other than the main one there is nothing to hold: Python
    runs handlers in the main thread only.  A handler installed outside
    Python (``signal.getsignal`` gives None) is left in place, as it could
    not be put back.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    arrived: list[int] = []
    previous = {}
    for signum in signums:
        if signal.getsignal(signum) is not None:
            previous[signum] = signal.signal(signum, lambda received, frame: arrived.append(received))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        for signum in dict.fromkeys(arrived):
            signal.raise_signal(signum)


def import_held(module: str) -> ModuleType:
    """``importlib.import_module(module)`` with SIGINT and SIGTERM held
    (:func:`held_signals`): an interrupt during the import acts when it ends."""
    with held_signals():
        return importlib.import_module(module)
