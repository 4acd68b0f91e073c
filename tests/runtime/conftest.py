"""Runtime fixtures: every test must leave no shared-memory segment and no child process."""

from __future__ import annotations

import multiprocessing
import os
import time
from multiprocessing import resource_tracker
from pathlib import Path

import pytest

SHM = Path("/dev/shm")


def _ours(name: str) -> bool:
    """A ring whose writer is this process, one of its children, or dead (a leak) — not one
    of another process's on a machine shared with other test runs."""
    try:
        pid = int(name.split("_")[2])
    except (IndexError, ValueError):
        return True
    if pid == os.getpid():
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True  # the writer is gone: a leftover
    while pid > 1:
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            return False
        if pid == os.getpid():
            return True
    return stat.rsplit(")", 1)[1].split()[0] == "Z"


def feeler_segments() -> set[str]:
    """Names of the feeler sample rings of this test run currently in /dev/shm."""
    if not SHM.is_dir():
        return set()
    return {p.name for p in SHM.glob("feeler_ring_*") if _ours(p.name)}


@pytest.fixture(autouse=True, scope="session")
def shared_resource_tracker():
    """Start this process's resource tracker before any fork, so that forked writers share it
    (a killed writer's segment then stays until its owner discards it, deterministically)."""
    resource_tracker.ensure_running()


def _children(before: set[int]) -> list[multiprocessing.Process]:
    """Child processes started since ``before`` (pids): joblib's reusable worker pool, kept
    alive by earlier tests of the suite, is not this test's."""
    return [p for p in multiprocessing.active_children() if p.pid not in before]


@pytest.fixture(autouse=True)
def no_leftovers():
    """Fail a test that leaves a ring segment or a live child process behind."""
    before = feeler_segments()
    pids = {p.pid for p in multiprocessing.active_children()}
    yield
    deadline = time.monotonic() + 5.0
    while _children(pids) and time.monotonic() < deadline:
        time.sleep(0.02)
    children = _children(pids)
    for p in children:
        p.kill()
    assert not children, f"child processes left running: {children}"
    left = feeler_segments() - before
    assert not left, f"shared memory left in /dev/shm: {sorted(left)}"
