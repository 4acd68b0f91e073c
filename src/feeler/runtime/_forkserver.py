"""What the supervisor's fork server preloads: the runtime, and a fast exit.

Children fork from a server that has imported the runtime once, so a restart takes
milliseconds, not the seconds of importing scikit-learn again. The server exits when the
process that started it dies (multiprocessing watches a pipe for that); tearing down the
modules it imported would then take half a second or more, so it leaves with
:func:`os._exit` instead (it holds no file, socket or segment of its own: nothing is lost).
Forked children are not affected: multiprocessing ends them with :func:`os._exit` after their
target returns, without running exit handlers.
"""

from __future__ import annotations

import atexit
import os

import feeler.runtime.supervisor  # noqa: F401  (the preload itself)

atexit.register(os._exit, 0)
