"""One writer per output folder: an advisory lock held for the writing process's life.

``with output_lock(out):`` takes an exclusive ``fcntl.flock`` on ``out/.lock`` and writes
the holder (pid, host, command, start time) into it. A second writer gets
:class:`OutputLocked` naming the holder at once, or, with ``wait=True``, blocks until the
holder is done. The kernel drops the lock when the holder's process ends, however it ends
(SIGKILL included), so a stale lock file never blocks anyone: only a live process holds
the lock. The file itself is never removed (removing it would let a waiter lock an
unlinked file while a newcomer locks a fresh one); it is emptied on release.

Within one process the lock is re-entrant (``uavbench run`` holds its folder while the
sweep inside it takes the same lock again); flock itself is per open file, so a second
``open`` in the same process would otherwise deadlock against itself.

``flock`` is advisory and local: on NFS it is emulated by byte-range locks, which works
between hosts on NFSv4 but not everywhere; the output folder of a cluster sweep lives on
the client's machine, so this is rarely a concern (docs/harness.md).
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["LOCK_NAME", "OutputLocked", "check_unlocked", "lock_holder", "output_lock"]

LOCK_NAME = ".lock"

#: folders this process holds: resolved path -> (open file, depth)
_held: dict[Path, tuple[object, int]] = {}
_held_guard = threading.Lock()


class OutputLocked(ValueError):
    """The output folder is being written by another process (names the holder)."""


def lock_holder(out: str | os.PathLike) -> dict | None:
    """What ``out/.lock`` says about its holder (None if empty or unreadable)."""
    try:
        text = (Path(out) / LOCK_NAME).read_text()
        return json.loads(text) if text.strip() else None
    except (OSError, json.JSONDecodeError):
        return None


def _describe(holder: dict | None) -> str:
    if not holder:
        return "another process"
    cmd = " ".join(holder.get("command") or [])
    return (
        f"pid {holder.get('pid')} on {holder.get('host')}"
        + (f" ({cmd})" if cmd else "")
        + (f", since {holder['since']}" if holder.get("since") else "")
    )


def _locked_message(out, holder: dict | None) -> str:
    return f"--out {out}: in use by {_describe(holder)}; wait with --wait or choose another folder"


def check_unlocked(out: str | os.PathLike, *, wait: bool = False, on_wait=None) -> None:
    """Raise :class:`OutputLocked` now if another process holds ``out`` (writes nothing).

    A cheap early check, so a second writer fails (or waits, with ``wait=True``) before it
    starts a cluster; the lock itself is taken by :func:`output_lock`.
    """
    path = Path(out).resolve()
    with _held_guard:
        if path in _held:
            return
    try:
        fd = os.open(path / LOCK_NAME, os.O_RDONLY)
    except OSError:
        return  # no lock file (or unreadable: output_lock will say so)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        if not wait:
            raise OutputLocked(_locked_message(out, lock_holder(path))) from None
        if on_wait is not None:
            on_wait(f"waiting for {out}: in use by {_describe(lock_holder(path))}")
        fcntl.flock(fd, fcntl.LOCK_EX)
    finally:
        os.close(fd)  # releases the probe's lock


@contextmanager
def output_lock(
    out: str | os.PathLike,
    *,
    wait: bool = False,
    command: list[str] | None = None,
    on_wait=None,
) -> Iterator[Path]:
    """Hold the exclusive writer lock of folder ``out`` (created if missing).

    Parameters
    ----------
    out
        The output folder.
    wait
        Block until the current holder releases the lock instead of raising.
    command
        The holder's command line, written into the lock file (default ``sys.argv``).
    on_wait
        Called once with a one-line description of the holder before blocking.

    Raises
    ------
    OutputLocked
        ``out`` is locked by another process and ``wait`` is false.
    OSError
        The folder or its lock file cannot be created.
    """
    path = Path(out).resolve()
    with _held_guard:
        if path in _held:
            fh, depth = _held[path]
            _held[path] = (fh, depth + 1)
            reentered = True
        else:
            reentered = False
    if reentered:
        try:
            yield path
        finally:
            with _held_guard:
                fh, depth = _held[path]
                if depth > 1:
                    _held[path] = (fh, depth - 1)
        return
    path.mkdir(parents=True, exist_ok=True)
    fd = os.open(path / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    fh = os.fdopen(fd, "r+")
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = lock_holder(path)
            if not wait:
                raise OutputLocked(_locked_message(out, holder)) from None
            if on_wait is not None:
                on_wait(f"waiting for {out}: in use by {_describe(holder)}")
            fcntl.flock(fd, fcntl.LOCK_EX)
        fh.seek(0)
        fh.truncate()
        fh.write(
            json.dumps(
                {
                    "pid": os.getpid(),
                    "host": socket.gethostname(),
                    "command": list(sys.argv if command is None else command),
                    "since": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                }
            )
            + "\n"
        )
        fh.flush()
        with _held_guard:
            _held[path] = (fh, 1)
        try:
            yield path
        finally:
            with _held_guard:
                _held.pop(path, None)
            fh.seek(0)
            fh.truncate()
            fh.flush()
    finally:
        fh.close()  # closing the file releases the flock
