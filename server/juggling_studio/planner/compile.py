"""Compiled IPOPT solvers cached on disk, keyed by a hash of the generated C code.

CasADi's JIT of this problem takes tens of seconds (facts.md: ~60 s); the generated C is a pure
function of the problem definition, so its hash is the cache key: start-up loads the shared library
in milliseconds, and any change of a constraint, the kinematics or CasADi itself recompiles once.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import os
import platform
import queue
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Callable

import casadi as ca

from juggling_studio.paths import cache_dir

CFLAGS = ("-O1", "-fPIC", "-shared", "-march=native")


@functools.lru_cache(maxsize=1)
def cpu_key() -> str:
    """The instruction sets `-march=native` compiles for (the CPU's flags): a library built on one machine is
    never loaded on another whose CPU lacks them (an illegal instruction, on a cache shared by Ray nodes or
    copied between machines); and a run's last bits, which differ with them, are those of its own kind of CPU."""
    try:
        with open("/proc/cpuinfo") as f:
            flags = next((line.split(":", 1)[1] for line in f if line.startswith(("flags", "Features"))), "")
    except OSError:
        flags = ""
    return platform.machine() + " " + " ".join(sorted(flags.split()))


def _build(c_file: Path, so_file: Path) -> None:
    tmp = so_file.with_suffix(f".{os.getpid()}.tmp.so")
    cmd = ["gcc", *CFLAGS, str(c_file), "-o", str(tmp), "-lm"]
    # niced: a background build must not slow the juggling it runs beside (the live view's loop)
    res = subprocess.run(cmd, capture_output=True, text=True, preexec_fn=lambda: os.nice(10))
    if res.returncode != 0:
        raise RuntimeError(f"gcc failed on {c_file}: {res.stderr[-2000:]}")
    os.replace(tmp, so_file)


def _prune(folder: Path, name: str, keep: int = 3) -> None:
    """Keep the newest `keep` libraries of this name (each is ~2 MB; a loaded one may be unlinked)."""
    files = sorted(folder.glob(f"{name}_*.so"), key=lambda f: f.stat().st_mtime, reverse=True)
    for f in files[keep:] + list(folder.glob(f"{name}_*.c")):
        f.unlink(missing_ok=True)


def library_path(name: str, plugin: str, nlp: dict) -> Path:
    """Where the compiled library of this problem is (or will be). The key hashes the serialized problem
    (cheap: no Hessian is built), the plugin, CasADi's version, the compiler flags and the CPU's (`cpu_key`)."""
    fn = ca.Function("key", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])
    text = fn.serialize() + plugin + ca.__version__ + " ".join(CFLAGS) + cpu_key()
    key = hashlib.sha256(text.encode()).hexdigest()[:20]
    return cache_dir() / "planner" / f"{name}_{key}.so"


def compiled_library(name: str, plugin: str, nlp: dict, opts: dict, verbose: bool = False) -> Path:
    """Path of the shared library of the nlpsol's derivative functions (compiled on first use)."""
    so_file = library_path(name, plugin, nlp)
    if so_file.exists():
        return so_file
    folder = so_file.parent
    folder.mkdir(parents=True, exist_ok=True)
    # one compile per library: processes starting together (the run pool's workers, a test session and a
    # server) wait on the lock and then load what the first one built, instead of each spending a minute
    lock_file = folder / f"{so_file.stem}.lock"
    with open(lock_file, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            if not so_file.exists():
                _compile(name, plugin, nlp, opts, so_file, verbose)
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)
    lock_file.unlink(missing_ok=True)
    return so_file


# ---- builds in the background ---------------------------------------------------------------------
# A fresh machine has no compiled library: a planner then solves with CasADi's SX-evaluated functions
# at once (~5x slower, fast enough for real time) while one worker thread compiles the libraries one
# after the other (niced gcc), and each planner switches to its library when it is built.

_BUILDS: dict[str, dict] = {}          # library name -> {"state", "started", "seconds", "error"}
_WAITING: dict[str, list[Callable[[Path], None]]] = {}
_QUEUE: queue.Queue = queue.Queue()
_STATE_LOCK = threading.Lock()
_worker: threading.Thread | None = None


def build_in_background(name: str, plugin: str, nlp: dict, opts: dict, on_ready: Callable[[Path], None]) -> None:
    """Compile the library in the background and call on_ready(path) from the worker when it exists."""
    global _worker
    with _STATE_LOCK:
        _WAITING.setdefault(name, []).append(on_ready)
        if name in _BUILDS and _BUILDS[name]["state"] in ("queued", "building"):
            return
        _BUILDS[name] = {"state": "queued", "started": None, "seconds": None, "error": None}
        _QUEUE.put((name, plugin, nlp, opts))
        if _worker is None or not _worker.is_alive():
            _worker = threading.Thread(target=_work, name="planner-compile", daemon=True)
            _worker.start()


def _work() -> None:
    while True:
        name, plugin, nlp, opts = _QUEUE.get()
        with _STATE_LOCK:
            _BUILDS[name].update(state="building", started=time.time())
        t0 = time.perf_counter()
        try:
            path = compiled_library(name, plugin, nlp, opts)
        except Exception as exc:  # noqa: BLE001 - the planner goes on uncompiled; the status says why
            with _STATE_LOCK:
                _BUILDS[name].update(state="failed", error=f"{type(exc).__name__}: {exc}")
                _WAITING.pop(name, None)
            continue
        with _STATE_LOCK:
            callbacks = _WAITING.pop(name, [])
        for cb in callbacks:
            cb(path)
        with _STATE_LOCK:
            _BUILDS[name].update(state="ready", seconds=round(time.perf_counter() - t0, 1))


def note_ready(name: str) -> None:
    """A planner that found its library on disk: the status says so."""
    with _STATE_LOCK:
        _BUILDS.setdefault(name, {"state": "ready", "started": None, "seconds": 0.0, "error": None})


def build_status() -> dict:
    """{"state": "building" | "ready" | "failed" | "none", "libraries": {name: {...}}}: building while any
    library of this process is queued or compiling (the planners solve uncompiled meanwhile)."""
    with _STATE_LOCK:
        libs = {k: dict(v) for k, v in _BUILDS.items()}
    states = {v["state"] for v in libs.values()}
    state = ("building" if states & {"queued", "building"} else "failed" if "failed" in states
             else "ready" if states else "none")
    return {"state": state, "libraries": libs}


def wait_for_builds(timeout: float | None = None) -> bool:
    """Block until no build is queued or running (benchmarks time the compiled planner)."""
    t_end = None if timeout is None else time.monotonic() + timeout
    while build_status()["state"] == "building":
        if t_end is not None and time.monotonic() > t_end:
            return False
        time.sleep(0.2)
    return True


def _compile(name: str, plugin: str, nlp: dict, opts: dict, so_file: Path, verbose: bool) -> None:
    folder = so_file.parent
    t0 = time.perf_counter()
    proto = ca.nlpsol(name, plugin, nlp, {**opts, "expand": True})
    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        os.chdir(tmp)
        try:
            proto.generate_dependencies(f"{name}.c")
        finally:
            os.chdir(cwd)
        _build(Path(tmp, f"{name}.c"), so_file)
    _prune(folder, name)
    if verbose:
        print(f"compiled {so_file.name} in {time.perf_counter() - t0:.1f} s")
