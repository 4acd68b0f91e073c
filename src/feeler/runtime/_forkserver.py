"""What the supervisor's fork server preloads: the runtime, and a fast exit.

Children fork from a server that has imported the runtime once, so a restart takes
milliseconds, not the seconds of importing scikit-learn again. The server exits when the
process that started it dies (multiprocessing watches a pipe for that); tearing down the
modules it imported would then take half a second or more, so it leaves with
:func:`os._exit` instead (it holds no file, socket or segment of its own: nothing is lost) —
only there: imported in any other process the module registers nothing, or that process's
exit status would become 0.
Forked children are not affected: multiprocessing ends them with :func:`os._exit` after their
target returns, without running exit handlers.
"""

from __future__ import annotations

import atexit
import os
import sys

import feeler.runtime.supervisor  # noqa: F401  (the preload itself)


def _in_fork_server() -> bool:
    """Whether this import is the fork server's preload: multiprocessing's
    ``forkserver.main`` is on the call stack. Imported anywhere else (a test collector, a
    user) the module must not change how the process exits."""
    fs = sys.modules.get("multiprocessing.forkserver")
    main = getattr(fs, "main", None)
    frame = sys._getframe(1)
    while main is not None and frame is not None:
        if frame.f_code is main.__code__:
            return True
        frame = frame.f_back
    return False


if _in_fork_server():
    atexit.register(os._exit, 0)
