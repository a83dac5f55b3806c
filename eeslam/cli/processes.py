"""Stop a command's worker processes with it (Ctrl-C, SIGTERM).

A Hydra launcher (joblib/loky) starts worker processes that outlive their parent when it is
interrupted; :func:`terminate_descendants` ends every descendant of this process, found through
``/proc`` (Linux; elsewhere it finds none), so that an interrupted ``eeslam-run -m`` leaves no
run going on in the background. Runs in flight are left without ``DONE`` and are redone by the
next multirun.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path


def descendants(pid: int | None = None) -> list[int]:
    """Every descendant process id of ``pid`` (default: this process), children first."""
    root = os.getpid() if pid is None else pid
    parent: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
            # "pid (comm) state ppid ..." — comm may hold spaces and parentheses
            ppid = int(text.rsplit(")", 1)[1].split()[1])
            parent[int(stat.parent.name)] = ppid
        except (OSError, ValueError, IndexError):
            continue
    out: list[int] = []
    frontier = [root]
    while frontier:
        nxt = [p for p, pp in parent.items() if pp in frontier]
        out += nxt
        frontier = nxt
    return out


def terminate_descendants(grace_s: float = 3.0) -> int:
    """SIGTERM every descendant, then SIGKILL those still alive after ``grace_s``; returns how
    many there were."""
    pids = descendants()
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for p in pids:
            try:
                os.kill(p, sig)
            except (ProcessLookupError, PermissionError):
                pass
        deadline = time.monotonic() + grace_s
        while sig == signal.SIGTERM and time.monotonic() < deadline and any(
                Path(f"/proc/{p}").exists() for p in pids):
            time.sleep(0.05)
    return len(pids)


def _raise_exit(signum: int, frame: object) -> None:
    raise SystemExit(128 + signum)


def exit_on_sigterm() -> None:
    """Turn SIGTERM into ``SystemExit(143)`` so that ``finally`` blocks (and
    :func:`terminate_descendants`) run."""
    signal.signal(signal.SIGTERM, _raise_exit)


WATCHDOG = "eeslam-orphan-watchdog"


def exit_when_orphaned(poll_s: float = 1.0) -> bool:
    """In a launcher's worker process: end this process as soon as its parent is gone (the
    ``eeslam-run -m`` that started it was killed, even by SIGKILL, which no handler sees), so no
    orphaned worker goes on writing run folders beside a restarted multirun. The run it was in
    stays unfinished and is redone. Returns whether a watchdog thread was started (one per
    process; none where the process has no parent process, e.g. the basic launcher)."""
    import multiprocessing
    import threading

    if multiprocessing.parent_process() is None:
        return False
    if any(t.name == WATCHDOG for t in threading.enumerate()):
        return False
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(poll_s)
        os._exit(128 + signal.SIGTERM)

    threading.Thread(target=watch, name=WATCHDOG, daemon=True).start()
    return True
