"""Keeping the live viewer's server from outliving the command that started it.

The Meshcat server runs in its own process and session (so a Ctrl-C at the
terminal reaches only ``replay``, which then closes it in order). Whatever
else ends ``replay`` must close it too:

* SIGTERM and SIGHUP would kill Python without running ``finally`` blocks, so
  while serving they raise :class:`StopSignal` instead, which unwinds through
  the viewer's ``close``;
* SIGINT is set back to Python's handler: a shell starts background jobs with
  SIGINT ignored, and a process that inherits "ignored" stays deaf to it;
* the death of a parent sends no signal at all, so on Linux each process asks
  the kernel for one (``prctl(PR_SET_PDEATHSIG)``): ``replay`` gets SIGTERM when
  its parent dies, the server gets SIGTERM when ``replay`` dies, even by SIGKILL.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
from contextlib import contextmanager

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class StopSignal(KeyboardInterrupt):
    """A stop signal turned into an exception (a KeyboardInterrupt, so no ``except Exception`` swallows it)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def die_with_parent(signum: int) -> bool:
    """Ask Linux to send ``signum`` to this process when its parent dies; False where that is not available."""
    if not sys.platform.startswith("linux"):
        return False
    libc = ctypes.CDLL(None, use_errno=True)
    return libc.prctl(_PR_SET_PDEATHSIG, int(signum), 0, 0, 0) == 0


def _raise_stop(signum, frame):
    raise StopSignal(signum)


@contextmanager
def stopped_by_any_signal():
    """While inside: SIGINT, SIGTERM, SIGHUP and the parent's death raise in the main thread; restored after."""
    parent = os.getppid()
    previous = {s: signal.signal(s, _raise_stop) for s in STOP_SIGNALS}
    previous[signal.SIGINT] = signal.signal(signal.SIGINT, signal.default_int_handler)
    watching_parent = die_with_parent(signal.SIGTERM)
    try:
        if os.getppid() != parent:  # the parent died before the kernel was asked to tell us
            raise StopSignal(signal.SIGTERM)
        yield
    finally:
        if watching_parent:
            die_with_parent(0)
        for signum, handler in previous.items():
            signal.signal(signum, handler)
