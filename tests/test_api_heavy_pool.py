"""The API's computing process ends with the server: no worker outlives `HeavyPool.shutdown`."""

from __future__ import annotations

import asyncio
import multiprocessing
import signal
import time
from multiprocessing.connection import wait
from pathlib import Path

from juggling_studio.api.heavy import HeavyPool, stop_processes
from juggling_studio.siteswap.notation import Siteswap


def _balls(text: str) -> dict:
    return {"balls": Siteswap.parse(text).balls}


def _running(pid: int) -> bool:
    """True while `pid` is a live process (not gone, not a zombie waiting to be reaped)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state not in ("Z", "X")


def test_shutdown_stops_the_worker_process() -> None:
    pool = HeavyPool()
    answer = asyncio.run(pool.json(_balls, ("531",)))
    assert answer.status_code == 200 and b'"balls":3' in answer.body.replace(b" ", b"")
    workers = list(pool._pool()._processes.values())
    assert workers and all(_running(w.pid) for w in workers)
    pool.shutdown()
    # the sentinel is ready once the process has exited, whichever thread reaped it
    assert len(wait([w.sentinel for w in workers], timeout=0)) == len(workers)
    assert not any(_running(w.pid) for w in workers)
    assert pool._executor is None   # a later request starts a new worker


def _deaf_to_sigterm(ready) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    ready.set()
    while True:
        time.sleep(0.05)


def test_a_worker_that_ignores_sigterm_is_killed() -> None:
    context = multiprocessing.get_context("fork")
    ready = context.Event()
    worker = context.Process(target=_deaf_to_sigterm, args=(ready,), daemon=True)
    worker.start()
    assert ready.wait(10)
    left = stop_processes([worker], grace=0.2)
    assert left == []
    worker.join(5)
    assert worker.exitcode == -signal.SIGKILL   # neither the grace nor SIGTERM ended it: SIGKILL did
