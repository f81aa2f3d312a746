"""The API's computing process ends with the server: no worker outlives `HeavyPool.shutdown`."""

from __future__ import annotations

import asyncio

from juggling_studio.api.heavy import HeavyPool
from juggling_studio.siteswap.notation import Siteswap


def _balls(text: str) -> dict:
    return {"balls": Siteswap.parse(text).balls}


def test_shutdown_stops_the_worker_process() -> None:
    pool = HeavyPool()
    answer = asyncio.run(pool.json(_balls, ("531",)))
    assert answer.status_code == 200 and b'"balls":3' in answer.body.replace(b" ", b"")
    workers = list(pool._pool()._processes.values())
    assert workers and all(w.is_alive() for w in workers)
    pool.shutdown()
    assert not any(w.is_alive() for w in workers)
    assert pool._executor is None   # a later request starts a new worker
