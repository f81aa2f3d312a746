"""The warm starts' store: a solution with the start state (and ball) it was solved for, the library's
keys (throw triple, preset, disabled rows), their distance, and the library files (npz, written
atomically; a corrupt one reads as empty and is rebuilt). A file also names the triples a build tried and
found no solution for (with IPOPT's status), so that a stopped build resumes where it was."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from juggling_studio.planner.problem import Problem
from juggling_studio.siteswap.throws import parse_robot_throw, throw_crosses, throw_height


@dataclass
class Solution:
    w: np.ndarray
    lam_g: np.ndarray
    lam_x: np.ndarray
    z0: np.ndarray          # the start state it was solved from
    ball: np.ndarray | None = None   # the incoming ball's state (b, v) at t = 0 it was solved for (None: none
                                     # or not known: a library file written before it was stored)


def is_sync_key(key: tuple) -> bool:
    """A library key whose triple has a throw outside vanilla (a crossing even, a straight odd)."""
    return any(isinstance(t, str) for t in key[:3])   # crossing evens, and a notation switch's straight odds


def triple_distance(a: tuple, b: tuple) -> int:
    """How far two triples are apart: heights, plus one per throw that crosses in one and not the other
    (for vanilla triples, whose crossing follows the height, the sum of the height differences as before)."""
    if not (is_sync_key(a) or is_sync_key(b)):
        return abs(a[0] - b[0]) + abs(a[1] - b[1]) + abs(a[2] - b[2])
    return sum(abs(throw_height(x) - throw_height(y)) + (throw_crosses(x) != throw_crosses(y))
               for x, y in zip(a[:3], b[:3]))


def key_name(key: tuple) -> str:
    prev, inc, nxt, preset, disabled = key
    return "k_" + "_".join([str(prev), str(inc), str(nxt), preset.replace("-", "~")] + list(disabled)).replace("-", "~")


def parse_key(base: str) -> tuple:
    parts = base[2:].split("_")
    return (parse_robot_throw(parts[0]), parse_robot_throw(parts[1]), parse_robot_throw(parts[2]), parts[3].replace("~", "-"),
            tuple(s.replace("~", "-") for s in parts[4:]))


def bounds_hash(sync_only: bool = False) -> str:
    """The constants the rows' bounds are made of (constraints.py: distances, angles, margins). They
    are not in the compiled problem, but the library's solutions depend on them: a change of one (the
    released ball's 0.09 -> 0.10 m) must not leave runs warm-started from the old optima. `sync_only`: the
    hash of the constants only sync triples meet (constraints.SYNC_ONLY_BOUNDS), which the other leaves out."""
    import hashlib
    import json

    from juggling_studio.planner import constraints

    values = {k: v for k, v in vars(constraints).items() if k.isupper() and isinstance(v, (int, float))
              and (k in constraints.SYNC_ONLY_BOUNDS) == sync_only}
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()[:8]


def problem_hash(problem: Problem) -> str:
    import hashlib

    f = ca.Function("h", [problem.w, problem.p], [problem.f, problem.g])
    return hashlib.sha256(f.serialize().encode()).hexdigest()[:12]


FAILED = "failed_"   # the prefix of a failure record's array name (not ending in "_w": older readers skip it)


def load_entries(f: Path) -> dict[tuple, Solution]:
    """The solutions of a library file (none if it is missing or unreadable: a corrupt cache is rebuilt)."""
    entries: dict[tuple, Solution] = {}
    if not f.exists():
        return entries
    try:
        data = np.load(f, allow_pickle=False)
        for name in data.files:
            if name.endswith("_w"):
                base = name[:-2]
                entries[parse_key(base)] = Solution(
                    data[base + "_w"], data[base + "_g"], data[base + "_x"], data[base + "_z"],
                    data[base + "_b"] if base + "_b" in data.files else None)
    except Exception:  # never fatal
        return {}
    return entries


def load_failures(f: Path) -> dict[tuple, str]:
    """The triples a build found no solution for -> the solver's status (none if missing or unreadable)."""
    if not f.exists():
        return {}
    try:
        data = np.load(f, allow_pickle=False)
        return {parse_key(name[len(FAILED):]): str(data[name]) for name in data.files if name.startswith(FAILED)}
    except Exception:  # never fatal
        return {}


def save_entries(f: Path, entries: dict[tuple, Solution], failures: dict[tuple, str] | None = None) -> None:
    """Write `entries` (and the build's `failures`, but for keys that have a solution) to `f` atomically."""
    f.parent.mkdir(parents=True, exist_ok=True)
    arrays = {FAILED + key_name(key): np.array(status) for key, status in (failures or {}).items()
              if key not in entries}
    for key, sol in entries.items():
        base = key_name(key)
        arrays[base + "_w"], arrays[base + "_g"], arrays[base + "_x"] = sol.w, sol.lam_g, sol.lam_x
        arrays[base + "_z"] = sol.z0
        if sol.ball is not None:
            arrays[base + "_b"] = sol.ball
    fd, tmp = tempfile.mkstemp(dir=f.parent, suffix=".npz")
    os.close(fd)
    try:
        np.savez(tmp, **arrays)
        os.replace(tmp, f)
    except BaseException:   # a build stopped mid-write keeps the last whole file, and no stray one
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
