"""Signals held back over blocks that must not be cut short (``geomtools.signals``)."""

import signal
import subprocess
import sys
import textwrap
import threading

import pytest

from geomtools.signals import held_signals


@pytest.fixture(autouse=True)
def python_sigint_handler():
    """Python's own SIGINT handler for each test: a run started in the
    background (CI, ``nohup``, ``&``) inherits SIGINT ignored, and Python then
    leaves it so."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_a_signal_arriving_in_the_block_is_delivered_after_it():
    reached = False
    with pytest.raises(KeyboardInterrupt):
        with held_signals():
            signal.raise_signal(signal.SIGINT)
            reached = True  # not raised inside the block
    assert reached
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_nothing_is_held_or_delivered_without_a_signal():
    with held_signals():
        pass
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_outside_the_main_thread_the_handlers_are_left_alone():
    seen = []

    def work():
        with held_signals():
            seen.append(signal.getsignal(signal.SIGINT))

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert seen == [signal.default_int_handler]


#: A child that renders a picture and is sent SIGINT DELAY seconds in, while
#: pyvista (VTK) loads; it reports how the interrupt came out.
RENDER_CHILD = textwrap.dedent("""
    import os, signal, sys, threading
    signal.signal(signal.SIGINT, signal.default_int_handler)  # not inherited ignored from a background run
    import trimesh
    from geomtools.errors import MissingComponent
    from geomtools.render import Shown, render_parts
    threading.Timer(float(sys.argv[1]), os.kill, (os.getpid(), signal.SIGINT)).start()
    try:
        render_parts([Shown("box", trimesh.creation.box((0.01, 0.01, 0.01)))], sys.argv[2])
    except KeyboardInterrupt:
        print("interrupted")
    except MissingComponent as exc:
        print("missing:", exc)
    else:
        print("rendered")
""")


@pytest.mark.parametrize("delay_s", [0.1, 0.4, 0.8])
def test_an_interrupt_while_vtk_loads_is_an_interrupt(tmp_path, delay_s):
    """Raised in VTK's loading, it crashed the process (SIGSEGV) or became an
    ImportError, reported as rendering's component missing."""
    done = subprocess.run([sys.executable, "-c", RENDER_CHILD, str(delay_s), str(tmp_path / "p.png")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"status {done.returncode}: {done.stderr[-2000:]}"
    assert done.stdout.strip() in ("interrupted", "rendered"), done.stdout


def test_an_interrupt_during_an_import_that_swallows_it_acts_after_the_import(tmp_path, monkeypatch):
    """A library that catches BaseException round its imports (trimesh does)
    would swallow an interrupt landing there; imported held, the module loads
    whole and the interrupt acts when the import ends."""
    from geomtools.signals import import_held

    (tmp_path / "swallows_interrupts.py").write_text(textwrap.dedent("""
        import signal
        try:
            signal.raise_signal(signal.SIGINT)
            SWALLOWED = False
        except BaseException:
            SWALLOWED = True
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(KeyboardInterrupt):
        import_held("swallows_interrupts")
    assert sys.modules["swallows_interrupts"].SWALLOWED is False
