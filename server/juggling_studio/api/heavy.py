"""A bounded pool for the requests that compute (graphs, transitions, enumerations, analyses).

Each such request may take a few hundred milliseconds of pure Python. Run in FastAPI's threadpool,
fifty at once held the interpreter lock in forty threads and the event loop waited its turn behind
all of them: /api/health took up to 30 s. A thread of our own was not enough either: on a loaded
machine the thread holding the lock is descheduled with it, and the event loop waits for it.

So the computing runs in one worker process (its own interpreter lock), one request at a time.
Identical requests in flight share one computation, answers are kept (up to CACHE_BYTES) because
every one of them is a pure function of its parameters, large answers are gzipped there for
clients that accept it (a maximum-size graph is 7 MB of JSON, 0.6 MB gzipped), and at most
MAX_WAITING requests wait: beyond that the answer is 503 with Retry-After, at once.
"""

from __future__ import annotations

import asyncio
import gzip
import json
import multiprocessing
import logging
import os
import threading
import time
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.connection import wait
from typing import Any, Callable, NamedTuple

from fastapi import HTTPException
from fastapi.responses import Response

from juggling_studio.siteswap.errors import SiteswapError

log = logging.getLogger(__name__)

MAX_WAITING = 256
"""Distinct computations that may wait for the pool; more are answered 503 (a burst of 50 fits)."""
GZIP_ABOVE = 32 * 1024
"""Answers larger than this are gzipped for clients that accept it."""
CACHE_BYTES = 64 * 1024 * 1024
"""Encoded answers kept, most recently used first."""


class Encoded(NamedTuple):
    """An answer as it is sent: JSON bytes, maybe gzipped."""

    body: bytes
    encoding: str | None = None


def encode_json(value: Any, gzip_ok: bool) -> Encoded:
    raw = json.dumps(value, separators=(",", ":")).encode()
    if gzip_ok and len(raw) > GZIP_ABOVE:
        return Encoded(gzip.compress(raw, 5), "gzip")
    return Encoded(raw)


def accepts_gzip(headers: Any) -> bool:
    return "gzip" in headers.get("accept-encoding", "").lower()


def _warm() -> None:
    """Import what the computing routes use (the planner's presets, the scene) before the first request."""
    from juggling_studio.sim.runs import scene_ball_count

    scene_ball_count()


def _compute(func: Callable[..., Any], args: tuple, gzip_ok: bool) -> Encoded | SiteswapError:
    """In the worker process: the answer encoded, or the explanation of the bad input."""
    try:
        return encode_json(func(*args), gzip_ok)
    except SiteswapError as exc:
        return SiteswapError(str(exc))


class HeavyPool:
    def __init__(self, max_waiting: int = MAX_WAITING, cache_bytes: int = CACHE_BYTES) -> None:
        self.max_waiting, self.cache_bytes = max_waiting, cache_bytes
        self._executor: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()
        self._in_flight: dict[tuple, asyncio.Future] = {}
        self._cache: OrderedDict[tuple, Encoded] = OrderedDict()
        self._cached_bytes = 0

    def _pool(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._executor is None:
                self._executor = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))
            return self._executor

    def start(self) -> None:
        """Start the worker process now (its imports take a second or more) instead of at the first request."""
        self._pool().submit(_warm)

    async def json(self, func: Callable[..., Any], args: tuple, gzip_ok: bool = False) -> Response:
        """`func(*args)` (a module-level function: it is sent to the worker process) answered as JSON,
        gzipped when large and `gzip_ok`; a SiteswapError is a 422 with its explanation."""
        key = (func.__module__, func.__qualname__, args, gzip_ok)
        answer = self._cache.get(key)
        if answer is not None:
            self._cache.move_to_end(key)
        else:
            answer = await self._shared(key, func, args, gzip_ok)
        headers = {"vary": "accept-encoding"}
        if answer.encoding:
            headers["content-encoding"] = answer.encoding
        return Response(content=answer.body, media_type="application/json", headers=headers)

    async def _shared(self, key: tuple, func: Callable[..., Any], args: tuple, gzip_ok: bool) -> Encoded:
        future = self._in_flight.get(key)
        if future is None:
            if len(self._in_flight) >= self.max_waiting:
                raise HTTPException(503, f"the studio is busy with {len(self._in_flight)} computations; "
                                         "retry in a few seconds", headers={"Retry-After": "2"})
            future = asyncio.ensure_future(self._run(key, func, args, gzip_ok))
            self._in_flight[key] = future
            future.add_done_callback(lambda _: self._in_flight.pop(key, None))
        result = await asyncio.shield(future)  # one client going away does not cancel the others' answer
        if isinstance(result, SiteswapError):
            raise HTTPException(422, str(result))
        return result

    async def _run(self, key: tuple, func: Callable[..., Any], args: tuple, gzip_ok: bool) -> Encoded | SiteswapError:
        loop = asyncio.get_running_loop()
        try:
            result = await loop.run_in_executor(self._pool(), _compute, func, args, gzip_ok)
        except BrokenProcessPool:  # the worker died (killed, out of memory): a new one next time
            with self._lock:
                self._executor = None
            raise HTTPException(503, "the computing process stopped; retry", headers={"Retry-After": "1"}) from None
        if isinstance(result, Encoded):
            self._keep(key, result)
        return result

    def _keep(self, key: tuple, answer: Encoded) -> None:
        if len(answer.body) > self.cache_bytes // 4:
            return
        self._cache[key] = answer
        self._cached_bytes += len(answer.body)
        while self._cached_bytes > self.cache_bytes:
            _, old = self._cache.popitem(last=False)
            self._cached_bytes -= len(old.body)

    def shutdown(self) -> None:
        """Stop the worker with the server: a SIGTERM-ed `serve` left its idle worker behind, ~200 MB each, for
        good (the executor's shutdown without waiting does not reach a worker once the server has exited)."""
        with self._lock:
            executor, self._executor = self._executor, None
        if executor is None:
            return
        workers = list(getattr(executor, "_processes", {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        stop_processes(workers)


def stop_processes(workers: list, grace: float = 5.0) -> list:
    """Let `workers` exit, then SIGTERM, then SIGKILL what is left; returns the ones still running (none unless
    the kernel cannot kill them). `Process.is_alive` can answer True for a process the executor's own thread has
    just reaped, and a worker closes its sentinel before it has unloaded its libraries (seconds on a loaded
    machine), so each step waits on pidfds: readable once the process has ended, whoever reaps it."""
    handles = {id(w): _exit_handle(w) for w in workers}
    pending = [w for w in workers if handles[id(w)] is not None]
    try:
        for step, patience in ((None, grace), ("terminate", 3.0), ("kill", 5.0)):
            for worker in pending if step else ():
                getattr(worker, step)()
            deadline = time.monotonic() + patience
            while pending and (left := deadline - time.monotonic()) > 0:
                ready = set(wait([handles[id(w)] for w in pending], left))
                pending = [w for w in pending if handles[id(w)] not in ready]
            if not pending:
                break
            log.warning("the computing process did not stop %s; %s", "by itself" if step is None else f"after {step}",
                        "killing it" if step != "kill" else "giving up")
    finally:
        for handle in handles.values():
            if isinstance(handle, int):
                os.close(handle)
    return pending


def _exit_handle(worker: Any) -> Any:
    """What `wait` can wait on for the end of `worker`: a pidfd, the sentinel where there are none (not Linux),
    None if the process is already gone."""
    if not hasattr(os, "pidfd_open"):
        return worker.sentinel
    try:
        return os.pidfd_open(worker.pid)
    except ProcessLookupError:
        return None
