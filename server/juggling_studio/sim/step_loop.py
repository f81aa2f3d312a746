"""The controller's step loop compiled from step_loop.c (ctypes), with the Python loop as the fallback.

Why: the loop around MuJoCo's steps is the one per-step Python left (~9 us a step, ~2 ms a beat). The C
file is built once per machine with the gcc that the planner's compiled solvers use, cached beside them
(key: the source, MuJoCo's version, the flags), and linked against the libmujoco.so the bindings loaded.
Without a compiler the Python loop runs, with the same numbers (the C does the same operations).
`JUGGLING_STUDIO_STEP_LOOP=python` forces the fallback (tests compare the two).
"""

from __future__ import annotations

import ctypes
import fcntl
import hashlib
import logging
import os
import subprocess
from pathlib import Path

import mujoco
import numpy as np

from juggling_studio.paths import cache_dir

SOURCE = Path(__file__).with_name("step_loop.c")
CFLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off")
_LOG = logging.getLogger(__name__)
_LOADED: dict[str, object] = {}     # "lib": the ctypes function, or None once a build failed


def _mujoco_dir() -> Path:
    return Path(mujoco.__file__).parent


def _libmujoco() -> Path:
    libs = sorted(_mujoco_dir().glob("libmujoco.so*"))
    if not libs:
        raise FileNotFoundError(f"no libmujoco.so in {_mujoco_dir()}")
    return libs[0]


def library_path() -> Path:
    key = hashlib.sha256(SOURCE.read_bytes() + mujoco.__version__.encode() + " ".join(CFLAGS).encode()
                         ).hexdigest()[:16]
    return cache_dir() / "sim" / f"step_loop_{key}.so"


def _build(so_file: Path) -> None:
    lib = _libmujoco()
    tmp = so_file.with_suffix(f".{os.getpid()}.tmp.so")
    cmd = ["gcc", *CFLAGS, f"-I{_mujoco_dir() / 'include'}", str(SOURCE), "-o", str(tmp),
           f"-L{lib.parent}", f"-l:{lib.name}", f"-Wl,-rpath,{lib.parent}", "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"gcc failed on {SOURCE}: {res.stderr[-1500:]}")
    os.replace(tmp, so_file)


def run_block_fn():
    """The compiled js_run_block, or None (no compiler, or forced off): the caller then loops in Python."""
    if os.environ.get("JUGGLING_STUDIO_STEP_LOOP", "c") == "python":
        return None
    if "lib" in _LOADED:
        return _LOADED["lib"]
    fn = None
    try:
        so_file = library_path()
        if not so_file.exists():
            so_file.parent.mkdir(parents=True, exist_ok=True)
            with open(so_file.with_suffix(".lock"), "w") as lock:   # processes starting together build once
                fcntl.flock(lock, fcntl.LOCK_EX)
                if not so_file.exists():
                    _build(so_file)
        fn = ctypes.CDLL(str(so_file)).js_run_block
        dp, ip, dbl, vp = ctypes.POINTER(ctypes.c_double), ctypes.c_int, ctypes.c_double, ctypes.c_void_p
        fn.argtypes = [vp, vp, dp, dp, ip, ip, dbl, dbl, ip, ip, ip, dp, dp, dp, ip, dp]
        fn.restype = ip
    except Exception as exc:  # noqa: BLE001 - the Python loop is a correct fallback, only slower
        _LOG.warning("the compiled step loop is unavailable (%s): the controller loops in Python", exc)
        fn = None
    _LOADED["lib"] = fn
    return fn


def as_ptr(a: np.ndarray | None):
    """A C double* of a C-contiguous float64 array (None: NULL)."""
    if a is None:
        return None
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
