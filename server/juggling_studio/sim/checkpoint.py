"""Checkpoints of a run: everything the rest of the run depends on, written at a beat boundary.

What a run depends on, and where it is kept:
- the physics: MuJoCo's whole integration state (`mj_getState`, mjSTATE_INTEGRATION: the full
  physics state with the solver's warm start, plus the user inputs such as ctrl), the model's
  run-time changes (the parked balls, the contact bits) being made again by the start;
- the controller's reference of each hand (the sampled cycle), its largest tracking error;
- the planners' warm starts: the library and the recent solution of each triple, and whether the
  library may still be built (each planner is a pure function of its request and these);
- the schedule: the committed throws, which ball is due when, each flight's record, the counters
  and the measurements so far; the throw stream's position (its generators hold the random walk's
  generator and position: a resume rebuilds the stream and hands out as many throws again, then
  checks the state it reaches).
Restoring writes exactly what was saved, over the start state; nothing else writes the state.

A checkpoint names the code it was made with (`code_version`); a resume refuses other code.
Files are pickles of plain data, read back by an unpickler that only makes the types listed here.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickle
import re
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from juggling_studio.paths import _folder, studio_home

STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
RUN_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
FORMAT = 1
_PACKAGE = Path(__file__).resolve().parents[1]  # server/juggling_studio


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: the message says why and what to do."""


def checkpoints_dir() -> Path:
    return _folder(studio_home() / "checkpoints", "JUGGLING_STUDIO_HOME")


def checkpoint_path(run_id: str) -> Path:
    if not RUN_ID.match(run_id):
        raise CheckpointError(f"run id {run_id!r} is not valid: letters, digits, '-', '_' and '.', at most 64")
    return checkpoints_dir() / f"{run_id}.ckpt"


def code_version() -> dict[str, Any]:
    """The code a run runs on: the git commit of the checkout (None outside one), whether the package
    differs from it, and a hash of the package's files and the scene (what really runs)."""
    digest = hashlib.sha256()
    files = sorted(p for p in _PACKAGE.rglob("*") if p.suffix in (".py", ".xml") and "__pycache__" not in p.parts)
    scene = _PACKAGE.parents[1] / "assets" / "juggler.xml"
    for p in files + ([scene] if scene.exists() else []):
        digest.update(str(p.relative_to(_PACKAGE.parents[1])).encode())
        digest.update(p.read_bytes())
    commit, dirty = None, None
    try:
        top = _PACKAGE.parents[1]
        commit = subprocess.run(["git", "-C", str(top), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip() or None
        status = subprocess.run(["git", "-C", str(top), "status", "--porcelain", "--", "server", "assets"],
                                capture_output=True, text=True, timeout=10, check=True).stdout
        dirty = bool(status.strip())
    except (OSError, subprocess.SubprocessError):
        pass
    return {"commit": commit, "dirty": dirty, "files": digest.hexdigest()[:16]}


def code_mismatch(saved: dict[str, Any], now: dict[str, Any]) -> str | None:
    """Why code `now` may not continue a run started on `saved` (None if it may)."""
    if saved.get("files") != now.get("files") or saved.get("commit") != now.get("commit"):
        def name(v: dict) -> str:
            return f"commit {v.get('commit') or '(no git)'}{' with local changes' if v.get('dirty') else ''}, " \
                   f"files {v.get('files')}"
        return (f"the run started on {name(saved)}, this is {name(now)}: a resumed run must run the code it "
                "started on (check that commit out in a worktree to resume, or start the run again)")
    return None


# ---------------------------------------------------------------------------------------------- capture
def capture(juggler: Any) -> dict[str, Any]:
    """Everything the rest of the session depends on (at a beat boundary, between `advance` calls)."""
    m, d = juggler.model, juggler.data
    state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    mujoco.mj_getState(m, d, state, STATE_SPEC)
    planners = {side: _planner_fields(planner) for side, planner in juggler.planners.items()}
    # a switch's 0.72 s cycle planners (between the notations), once they have planned
    long = {side: _planner_fields(planner) for side, planner in getattr(juggler, "long_planners", {}).items()}
    return {
        "physics": state,
        "ball_count": juggler.stream.balls,
        "stream": {"handed_out": juggler.stream.handed_out, "state": juggler.stream.state},
        "juggler": {name: getattr(juggler, name) for name in
                    ("step", "beat", "catches", "drops", "throws", "due", "flights", "active", "ref",
                     "stats", "plan_wall", "_start_right")},
        "max_tracking_error": juggler.controller.max_error,
        "encounters": juggler.encounters.state(),
        "planners": planners,
        **({"long_planners": long} if long else {}),
        "world": juggler.world.state(),  # the tracker's filters, frames and noise generator (sim/world.py)
        **({"placer": juggler.placer.state()} if juggler.placer is not None else {}),  # ball-ball avoidance
    }


def restore(juggler: Any, saved: dict[str, Any]) -> None:
    """Write a capture back into a juggler whose session was started with the same stream factory."""
    m, d = juggler.model, juggler.data
    if saved["ball_count"] != juggler.stream.balls:
        raise CheckpointError("the checkpoint juggles another number of balls than this session")
    stream = juggler.stream
    stream.fast_forward(saved["stream"]["handed_out"])
    if stream.state != saved["stream"]["state"] or stream.handed_out != saved["stream"]["handed_out"]:
        raise CheckpointError("the throw stream does not reach the checkpoint's state: another configuration?")
    mujoco.mj_setState(m, d, saved["physics"], STATE_SPEC)
    mujoco.mj_kinematics(m, d)  # derived poses (hand sites) as the live run had them at this boundary
    for name, value in saved["juggler"].items():
        setattr(juggler, name, value)
    juggler.controller.max_error = saved["max_tracking_error"]
    juggler.encounters.restore(saved["encounters"])
    if "world" in saved:
        juggler.world.restore(saved["world"])
    if "placer" in saved:
        juggler.placer.restore(saved["placer"])
    juggler._events.clear()
    juggler.plans = {}  # the plans themselves are display only; the references drive the arms
    for side, fields in saved["planners"].items():
        _restore_planner(juggler.planners[side], fields)
    for side, fields in saved.get("long_planners", {}).items():
        if side not in juggler.long_planners:
            juggler.long_planners[side] = juggler._long_factory(side)
        _restore_planner(juggler.long_planners[side], fields)


def _planner_fields(planner: Any) -> dict[str, Any]:
    return {name: getattr(planner, name) for name in ("library", "recent", "auto_library") if hasattr(planner, name)}


def _restore_planner(planner: Any, fields: dict[str, Any]) -> None:
    if "library" in fields:
        planner.library = fields["library"]  # (the setter forgets the recent solutions: set them after)
    for name in ("recent", "auto_library"):
        if name in fields:
            setattr(planner, name, fields[name])


# ---------------------------------------------------------------------------------------------- files
def write_checkpoint(path: Path, payload: dict[str, Any]) -> None:
    """Atomically (tmp + fsync + os.replace): a kill while writing leaves the previous checkpoint."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump({"format": FORMAT, **payload}, f, protocol=pickle.HIGHEST_PROTOCOL)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


_ALLOWED = {
    ("builtins", "set"), ("builtins", "frozenset"), ("builtins", "list"), ("builtins", "dict"),
    ("builtins", "tuple"), ("builtins", "int"), ("builtins", "float"), ("builtins", "slice"), ("builtins", "complex"),
    ("collections", "Counter"), ("collections", "defaultdict"), ("collections", "OrderedDict"),
    ("numpy", "ndarray"), ("numpy", "dtype"), ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "scalar"), ("numpy._core.numeric", "_frombuffer"),
    ("numpy.core.numeric", "_frombuffer"),
    ("juggling_studio.sim.juggler", "Flight"), ("juggling_studio.sim.juggler", "Drop"),  # before the split
    ("juggling_studio.sim.events", "Flight"), ("juggling_studio.sim.events", "Drop"),
    ("juggling_studio.sim.stats", "RunStats"), ("juggling_studio.sim.stats", "Tally"),
    ("array", "array"), ("array", "_array_reconstructor"), ("juggling_studio.planner.solver", "_Solution"),
    ("juggling_studio.planner.warm_starts", "Solution"),
}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) not in _ALLOWED:
            raise CheckpointError(f"the checkpoint holds a {module}.{name}, which no checkpoint is made of")
        return super().find_class(module, name)


def read_checkpoint(path: Path) -> dict[str, Any]:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise CheckpointError(f"no checkpoint {path.name} in {path.parent}: was the run started with this "
                              "studio home (JUGGLING_STUDIO_HOME)?") from None
    try:
        payload = _Unpickler(io.BytesIO(data)).load()
    except CheckpointError:
        raise
    except Exception as exc:  # noqa: BLE001 - a damaged file gets a message, never a traceback
        raise CheckpointError(f"checkpoint {path.name} cannot be read ({type(exc).__name__}: {exc})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {path.name} has an unknown format")
    return payload


def state_digest(juggler: Any) -> str:
    """sha256 of the whole integration state: two runs in the same state have the same digest."""
    m, d = juggler.model, juggler.data
    state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    mujoco.mj_getState(m, d, state, STATE_SPEC)
    return hashlib.sha256(state.tobytes()).hexdigest()[:16]


def resident_mb() -> float:
    """This process's resident memory (MB) from /proc (Linux); 0 where there is none."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return 0.0


# ---------------------------------------------------------------------------------------------- a run's keeper
class RunCheckpoints:
    """The checkpoints of one run id: saves every `every` catches and at the end; resumes.

    Why per catches, not per beats: the run's target and its progress are catches (default every
    1000, about 4 minutes of simulated juggling); a stop writes one too, so a clean stop loses nothing."""

    def __init__(self, run_id: str, config: dict[str, Any], every: int) -> None:
        if every < 1:
            raise CheckpointError(f"checkpoint every {every} catches: use a positive number")
        self.run_id, self.config, self.every = run_id, config, every
        self.path = checkpoint_path(run_id)
        self.code = code_version()
        self.segments: list[dict[str, Any]] = []   # one per process that ran part of the run
        self.wall_before = 0.0
        self._saved_at = -1

    @classmethod
    def load(cls, run_id: str) -> tuple[RunCheckpoints, dict[str, Any]]:
        """The keeper and the last checkpoint of a run; refuses other code and finished runs."""
        payload = read_checkpoint(checkpoint_path(run_id))
        why = code_mismatch(payload["code"], code_version())
        if why:
            raise CheckpointError(f"cannot resume run {run_id}: {why}")
        if payload.get("finished"):
            raise CheckpointError(f"run {run_id} has ended ({payload['finished']}); nothing to resume")
        keeper = cls(run_id, payload["config"], payload["every"])
        keeper.segments = list(payload["segments"])
        keeper.wall_before = float(payload["wall_seconds"])
        keeper._saved_at = payload["session"]["juggler"]["catches"]
        return keeper, payload

    def begin_segment(self, juggler: Any) -> None:
        self.segments.append({"from_catch": juggler.catches, "from_time": round(juggler.time, 6),
                              "to_catch": juggler.catches, "wall_seconds": 0.0, "pid": os.getpid()})

    def maybe_save(self, juggler: Any, wall: float) -> None:
        if juggler.catches // self.every > max(self._saved_at, 0) // self.every and juggler.catches != self._saved_at:
            self.save(juggler, wall)

    def save(self, juggler: Any, wall: float, finished: str | None = None) -> None:
        """`wall`: seconds this segment has run so far; `finished`: why the run ended (no resume then).
        Each save also samples the process's resident memory (the soak's curve: segment `rss_mb`)."""
        seg = self.segments[-1]
        seg.update(to_catch=juggler.catches, to_time=round(juggler.time, 6), wall_seconds=wall)
        samples = seg.setdefault("rss_mb", [])
        if samples and samples[-1][0] == juggler.catches:   # the end's save right after a periodic one
            samples.pop()
        samples.append([juggler.catches, round(resident_mb(), 2)])
        write_checkpoint(self.path, {
            "run_id": self.run_id, "config": self.config, "every": self.every, "code": self.code,
            "segments": self.segments, "wall_seconds": self.wall_before + wall, "finished": finished,
            "session": capture(juggler),
        })
        self._saved_at = juggler.catches
