"""What every child process of a live run shares: a stop request, a lifeline and a report pipe.

A child of :class:`~feeler.runtime.supervisor.Supervisor` receives a :class:`ChildContext` as
the last argument of its entry function and calls :meth:`ChildContext.enter` first. From then
on it stops when

- the shared ``stop`` event is set (the supervisor's orderly shutdown),
- it receives SIGTERM (SIGINT is ignored: a Ctrl-C in the terminal reaches the whole process
  group, and the parent orders the shutdown), or
- its parent dies, however it died (``kill -9``, the OOM killer, a crash).

The last is the *lifeline*: the read end of a pipe whose only write end the parent holds and
never writes to. When the parent's process ends the kernel closes that write end, and a thread
in every child, blocked reading the read end, wakes with end-of-file. The child then runs its
``on_parent_death`` callbacks at once (the base stops the wheels), asks its loop to stop, and
exits unconditionally after :attr:`ChildContext.exit_grace_s` if the loop has not returned
by then. A pipe was chosen over Linux's ``PR_SET_PDEATHSIG`` because the children are forked
by the ``forkserver`` process, not by the parent (the death signal would follow the fork
server's death, not the parent's); because it works on every POSIX system; and because it has
no race with process-id reuse.

The report pipe carries what a child tells its parent: the start-up reply (the hub's
endpoints, the ring's name) and, at any time, ``{"error": "..."}``, the one-line reason a
child gives up. :func:`run_child` turns any exception that escapes an entry into such a line
and exit status 3, so no traceback reaches the terminal.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from collections.abc import Callable
from typing import Any

__all__ = ["EXIT_CHILD_FAILED", "ChildContext", "run_child"]

logger = logging.getLogger(__name__)

EXIT_CHILD_FAILED = 3
"""Exit status of a child that gave up (it reported why on its report pipe)."""


class ChildContext:
    """A child's stop request, lifeline and report pipe (made by the supervisor).

    Parameters
    ----------
    stop : multiprocessing.Event
        Set by the parent to stop every child.
    lifeline : multiprocessing.connection.Connection
        Read end of the parent's lifeline pipe (end-of-file once the parent is gone).
    report : multiprocessing.connection.Connection, optional
        Write end of this child's report pipe.
    exit_grace_s : float, default=0.5
        How long a child whose parent died may take to stop before it exits regardless.

    Attributes
    ----------
    parent_died : bool
        True once the lifeline reported the parent's death.
    """

    def __init__(self, stop, lifeline, report=None, *, exit_grace_s: float = 0.5) -> None:
        self.stop = stop
        self.lifeline = lifeline
        self.report = report
        self.exit_grace_s = exit_grace_s
        self.parent_died = False
        self._term = False
        self._on_death: list[Callable[[], None]] = []

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_on_death"] = []
        return state

    # -- in the child ------------------------------------------------------------------------

    def enter(self) -> ChildContext:
        """Install the signal handlers and start watching the lifeline (call it first)."""
        _set_process_name(_name())
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, lambda *_: setattr(self, "_term", True))
        threading.Thread(target=self._watch, name="feeler-lifeline", daemon=True).start()
        return self

    def on_parent_death(self, callback: Callable[[], None]) -> None:
        """Run ``callback()`` (from the lifeline's thread) as soon as the parent dies."""
        self._on_death.append(callback)

    def _watch(self) -> None:
        try:
            self.lifeline.recv_bytes()  # the parent never writes: this returns only at EOF
        except (EOFError, OSError):
            pass
        if self.should_stop():  # an orderly shutdown closes the lifeline last: not a death
            return
        self.parent_died = True
        logger.warning("%s: the parent process is gone; stopping", _name())
        for callback in self._on_death:
            try:
                callback()
            except Exception as exc:  # a failing callback must not keep the child alive
                logger.error("%s: %s while stopping: %s", _name(), type(exc).__name__, exc)
        timer = threading.Timer(self.exit_grace_s, os._exit, (EXIT_CHILD_FAILED,))
        timer.daemon = True
        timer.start()

    def should_stop(self) -> bool:
        """True once the stop event is set, SIGTERM arrived or the parent died."""
        return self._term or self.parent_died or self.stop.is_set()

    def send(self, msg: dict[str, Any]) -> None:
        """Send ``msg`` to the parent on the report pipe (dropped if the parent is gone)."""
        if self.report is not None:
            with contextlib.suppress(OSError, ValueError):
                self.report.send(msg)

    def fail(self, message: str) -> None:
        """Tell the parent why this child gives up (one line)."""
        self.send({"error": message})


def _set_process_name(name: str) -> None:
    """Show ``name`` (``feeler-hub``, ``feeler-base``...) in ``ps`` and ``top`` (Linux)."""
    import ctypes
    import sys

    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None).prctl(15, name.encode()[:15], 0, 0, 0)  # PR_SET_NAME


def _name() -> str:
    import multiprocessing

    return multiprocessing.current_process().name


def run_child(entry: Callable[..., Any], args: tuple, ctx: ChildContext) -> None:
    """Process target: ``entry(*args, ctx)``; an exception becomes one reported line and exit
    status :data:`EXIT_CHILD_FAILED` (never a traceback on the terminal)."""
    ctx.enter()
    try:
        entry(*args, ctx)
    except Exception as exc:
        from feeler.errors import FeelerError

        message = str(exc) if isinstance(exc, FeelerError) else f"{type(exc).__name__}: {exc}"
        logger.info("%s failed: %s", _name(), message)
        ctx.fail(message)
        raise SystemExit(EXIT_CHILD_FAILED) from None
