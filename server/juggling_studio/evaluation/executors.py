"""Where a campaign's runs execute: local worker processes, or the tasks of a Ray cluster.

Both call the same `execute_payload` and hand its answer (the run's result as a dict, or the error)
back to the driver, which alone writes result files and the ledger. So a run's result does not
depend on the executor (MuJoCo and IPOPT are deterministic, and each run starts from the same
warm-start library snapshot: `prepare_planners`), and a killed worker loses only its current run.
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import signal
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

PROGRESS_EVERY_S = 1.0  # a worker reports its run's catches at most this often
# One thread per worker, whatever the executor (Ray sets OMP_NUM_THREADS=1 in its workers): threaded BLAS
# sums in another order, and the results of one configuration then differ in the 11th digit.
ONE_THREAD = {v: "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
_ENV_LOCK = threading.Lock()


@dataclass
class Event:
    """From an executor: a run's catches so far ("progress") or its end ("done", with the payload)."""

    kind: str
    run_id: str
    catches: int = 0
    payload: dict[str, Any] | None = None


def execute_payload(run_id: str, config: dict[str, Any], report: Callable[[int], None] | None = None,
                    parent_alive: Callable[[], bool] | None = None) -> dict[str, Any]:
    """Execute one run where this is called (a worker) and answer what the driver records."""
    from juggling_studio.evaluation.provenance import code_commit, host
    from juggling_studio.sim.runs import RunConfig, execute_run

    last = [0.0]

    def progress(done: int, _total: int) -> None:
        now = time.monotonic()
        if report is not None and now - last[0] >= PROGRESS_EVERY_S:
            last[0] = now
            report(done)

    stop = None if parent_alive is None else (lambda: not parent_alive())
    out: dict[str, Any] = {"run_id": run_id, "commit": code_commit(), "worker": f"{host()}:{os.getpid()}",
                           "result": None, "error": None}
    try:
        out["result"] = execute_run(RunConfig.from_dict(config), progress, stop, write=False).to_dict()
    except Exception as exc:  # noqa: BLE001 - the run failed: the campaign records why and goes on
        out["error"] = f"{type(exc).__name__}: {exc}"
    return out


def prepare_planners(presets: Iterable[str], sync: bool = False) -> dict[str, int]:
    """Make sure both hands' warm-start libraries hold every throw triple of each preset, on disk,
    before any run starts. A run that meets a triple it cannot solve otherwise builds the missing
    library and saves it, and every run started after that would begin from a different snapshot:
    building them first keeps each run a function of its configuration alone. Answers the triples
    solved per preset (0 when the libraries were complete). `sync`: the sync triples' too."""
    from juggling_studio.planner import Planner
    from juggling_studio.planner.bench import build_library

    planners = {side: Planner(side) for side in ("left", "right")}
    hands = {side: p.hand for side, p in planners.items()}
    solved: dict[str, int] = {}
    for preset in presets:
        solved[preset] = 0
        for planner in planners.values():
            before = len(planner.library)
            build_library(planner, hands, preset)
            if sync:
                build_library(planner, hands, preset, sync=True)
            solved[preset] += len(planner.library) - before
    return solved


# ---- local processes ------------------------------------------------------------------------
def _worker_main(inbox: Any, outbox: Any, parent: int, nice: int, env: dict[str, str]) -> None:
    """A local worker: runs tasks from its inbox until told to end or its driver is gone."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the driver's: it ends the workers itself
    os.environ.update(env)
    if nice:
        try:
            os.nice(nice)
        except OSError:
            pass

    def parent_alive() -> bool:
        return os.getppid() == parent

    while parent_alive():
        try:
            task = inbox.get(timeout=1.0)
        except queue.Empty:
            continue
        if task is None:
            return
        kind, run_id, arg = task
        if kind == "prepare":
            try:
                outbox.put(Event("done", run_id, payload={"prepared": prepare_planners(arg), "error": None}))
            except Exception as exc:  # noqa: BLE001
                outbox.put(Event("done", run_id, payload={"prepared": None, "error": f"{type(exc).__name__}: {exc}"}))
            continue
        payload = execute_payload(run_id, arg, lambda n, r=run_id: outbox.put(Event("progress", r, n)), parent_alive)
        outbox.put(Event("done", run_id, payload=payload))


class LocalExecutor:
    """`workers` spawned processes, each kept for the whole campaign (its planners load once)."""

    name = "local"

    def __init__(self, workers: int, nice: int = 0) -> None:
        self.workers = max(1, int(workers))
        self._ctx = multiprocessing.get_context("spawn")
        self._outbox = self._ctx.Queue()
        self._nice = nice
        self._procs: list[Any] = []
        self._inboxes: list[Any] = []
        self._busy: dict[int, str] = {}  # worker slot -> run id
        for slot in range(self.workers):
            self._start(slot)

    def _start(self, slot: int) -> None:
        env = {**ONE_THREAD, **{k: v for k, v in os.environ.items() if k.startswith("JUGGLING_STUDIO_")}}
        inbox = self._ctx.Queue()
        proc = self._ctx.Process(target=_worker_main, args=(inbox, self._outbox, os.getpid(), self._nice, env),
                                 name=f"campaign-worker-{slot}", daemon=True)
        with _ENV_LOCK:  # a spawned child takes the environment of the moment (and may import numpy early)
            saved = {k: os.environ.get(k) for k in ONE_THREAD}
            os.environ.update(ONE_THREAD)
            try:
                proc.start()
            finally:
                for k, v in saved.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
        if slot < len(self._procs):
            self._procs[slot], self._inboxes[slot] = proc, inbox
        else:
            self._procs.append(proc)
            self._inboxes.append(inbox)

    @property
    def free(self) -> int:
        return self.workers - len(self._busy)

    def submit(self, run_id: str, config: dict[str, Any], kind: str = "run") -> None:
        slot = next(s for s in range(self.workers) if s not in self._busy)
        self._busy[slot] = run_id
        self._inboxes[slot].put((kind, run_id, config))

    def prepare(self, presets: list[str], stop: Callable[[], Any]) -> Any:
        """`prepare_planners` on one worker; answers stop()'s value if it asks to stop first, else None."""
        self.submit("prepare", presets, kind="prepare")  # type: ignore[arg-type]
        while True:
            asked = stop()
            if asked is not None:
                self.cancel_all()
                return asked
            for ev in self.poll(0.5):
                if ev.kind == "done" and ev.run_id == "prepare":
                    if ev.payload and ev.payload.get("error"):
                        raise RuntimeError(f"preparing the planners failed: {ev.payload['error']}")
                    return None

    def poll(self, timeout: float) -> list[Event]:
        events: list[Event] = []
        try:
            events.append(self._outbox.get(timeout=timeout))
            while True:
                events.append(self._outbox.get_nowait())
        except queue.Empty:
            pass
        for ev in events:
            if ev.kind == "done":
                self._busy = {s: r for s, r in self._busy.items() if r != ev.run_id}
        for slot, run_id in list(self._busy.items()):
            proc = self._procs[slot]
            if not proc.is_alive():  # it died without answering (killed, out of memory, a crash in C)
                del self._busy[slot]
                events.append(Event("done", run_id, payload={
                    "run_id": run_id, "result": None, "commit": "", "worker": f"pid {proc.pid}",
                    "error": f"the worker process ended with exit code {proc.exitcode}"}))
                self._start(slot)
        return events

    def cancel_all(self) -> list[str]:
        """End the busy workers now (their runs are lost and will run again); answers their run ids."""
        lost = list(self._busy.values())
        for slot in list(self._busy):
            self._procs[slot].terminate()
        self._busy.clear()
        return lost

    def close(self) -> None:
        self.cancel_all()
        for inbox in self._inboxes:
            inbox.put(None)
        for proc in self._procs:
            proc.join(timeout=5)
            if proc.is_alive():
                proc.kill()
                proc.join(timeout=5)
