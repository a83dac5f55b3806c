"""An interrupted or killed multirun takes its workers with it."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time
from pathlib import Path

from eeslam.cli.processes import descendants, exit_when_orphaned

FORK = mp.get_context("fork")


def _worker(pid_file: str) -> None:
    assert exit_when_orphaned(poll_s=0.05)
    assert not exit_when_orphaned(poll_s=0.05)  # one watchdog per process
    Path(pid_file).write_text(str(os.getpid()))
    time.sleep(30)


def _driver(pid_file: str) -> None:
    p = FORK.Process(target=_worker, args=(pid_file,))
    p.start()
    p.join()


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_worker_ends_when_its_driver_is_killed(tmp_path: Path) -> None:
    pid_file = tmp_path / "worker.pid"
    driver = FORK.Process(target=_driver, args=(str(pid_file),))
    driver.start()
    deadline = time.monotonic() + 30
    while not pid_file.is_file() and time.monotonic() < deadline:
        time.sleep(0.02)
    worker = int(pid_file.read_text())
    assert worker in descendants(driver.pid)
    os.kill(driver.pid, signal.SIGKILL)  # no handler runs: only the watchdog can help
    driver.join(10)
    deadline = time.monotonic() + 10
    while _alive(worker) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(worker)


def test_no_watchdog_without_a_parent_process() -> None:
    assert exit_when_orphaned() is False  # the test runner itself is nobody's worker
