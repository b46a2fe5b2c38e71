"""Workers die with their parent: a SIGKILLed `coto bench` or `coto dataset` must not leave
a worker running queued units and writing files that no manifest records."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading

#: How often a worker checks that its parent is still alive (seconds).
PARENT_POLL_S = 1.0
_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int | None = None) -> None:
    """Call first thing in a worker. On Linux the kernel sends SIGKILL when the parent dies
    (prctl PR_SET_PDEATHSIG); everywhere a daemon thread also polls the parent pid.
    parent: the pid the worker was started by, when the caller knows it (a worker that
    imports for seconds first may already have been orphaned when it gets here)."""
    parent = os.getppid() if parent is None else parent
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the poll below still covers it
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            threading.Event().wait(PARENT_POLL_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def die_with_process(pid: int) -> None:
    """For Ray actors on this machine: exit when process `pid` (the driver) is gone. (Ray also
    kills a dead driver's actors itself; this covers the seconds before it notices.)"""
    def alive() -> bool:
        try:
            os.kill(pid, 0)
            return True
        except ProcessLookupError:
            return False
        except PermissionError:
            return True

    def watch() -> None:
        while alive():
            threading.Event().wait(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="driver-watch", daemon=True).start()
