"""Runs: a configuration juggled in MuJoCo until N consecutive catches or the first drop.

Kinds (paper III-B, III-C):
- "pattern": one pattern, entered from the ground state by its shortest transition;
- "sequence": the patterns in turn, each for BEATS_EACH beats (whole periods), then the shortest
  transition to the next, round and round;
- "between": back and forth between two patterns (a sequence of two);
- "walk": a seeded random walk on the (balls, max_height) state graph, 1-throws excluded, or with `sync`
  on the sync state graph (both hands throw at once; max height 8, the robot's highest even throw).

Patterns of either notation: sync ones (`(4,4)`, `(6x,4)*`) are told apart by their text; the patterns of
one run share a notation, except a "between" run of a vanilla and a sync pattern of 3 or 4 balls (`4` and
`(4,4)`): the left hand moves its phase by half a cycle at each switch (sim/between.py).

A run stops at its first drop: `catches` is then the consecutive count the paper reports. The
result is written atomically (tmp + os.replace) to `results_dir()/run-ID.json`, one file per run. Everything in it except the
wall-clock fields (`wall_seconds`, planning times) is a function of the configuration and seed.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
import uuid
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from juggling_studio.paths import results_dir
from juggling_studio.planner import PRESETS
from juggling_studio.planner.constraints import places_throws
from juggling_studio.siteswap.errors import SiteswapError, quote_input
from juggling_studio.siteswap.notation import Siteswap
from juggling_studio.siteswap.sync.notation import is_sync_text
from juggling_studio.siteswap.sync.pattern import SyncSiteswap
from juggling_studio.sim.schedule import EXCLUDED, MAX_HEIGHT, ThrowStream
from juggling_studio.sim.sync_schedule import SYNC_MAX_HEIGHT, SyncThrowStream

KINDS = ("pattern", "sequence", "between", "walk")
PRESET_NAMES = tuple(PRESETS)  # the planner's presets, not a copy that could miss a new one
MAX_CATCHES = 1_000_000  # choice: ~67 h of simulated juggling (a catch a beat, 0.24 s); beyond it a typo, not a plan (REST caps lower)
CHECKPOINT_EVERY = 1000  # catches between checkpoints of a run with a run id (issue 16)
BEATS_EACH = 8  # choice: each pattern of a sequence is juggled for >= 8 beats before the next transition


WORLD_DEFAULTS: dict[str, Any] = {"tracker_noise_mm": 0.0, "tracker_latency_ms": 0.0, "camera_hz": None,
                                   "planning_latency": 0.0, "torque_limits": False, "sync": False}
MAX_TRACKER_NOISE_MM, MAX_TRACKER_LATENCY_MS, MAX_CAMERA_HZ, MAX_PLANNING_LATENCY_MS = 100.0, 500.0, 1000.0, 200.0


class RunConfigError(ValueError):
    """A configuration the robot cannot do or that makes no sense: the message says why and what to do."""


@dataclass(frozen=True)
class RunConfig:
    kind: str = "pattern"
    patterns: tuple[str, ...] = ("3",)
    balls: int | None = None  # walk only (others take it from the patterns)
    max_height: int = MAX_HEIGHT
    catches: int = 1000
    preset: str = "full"
    seed: int = 0
    ball_collisions: bool = False  # choice: off like the paper's ball schedule (docs/simulation.md)
    # issue 12, "beyond the idealized world" (sim/world.py); each off by default, and left out of to_dict()
    # while off, so the results and file names of the idealized runs stay exactly what they were
    tracker_noise_mm: float = 0.0  # camera noise, sigma per coordinate
    tracker_latency_ms: float = 0.0  # frame taken -> frame seen by the filter
    camera_hz: float | None = None  # camera rate (150 Hz when noise or latency is set without it)
    planning_latency: float | str = 0.0  # ms before a new plan acts, or "measured" (wall time: not reproducible)
    torque_limits: bool = False  # the WAM's motor limits: scene ctrlrange and the full+limits planner
    sync: bool = False  # a walk on the sync graph (issue 13); left out of to_dict() while off, as the options above

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["patterns"] = list(self.patterns)
        for name, off in WORLD_DEFAULTS.items():
            if d[name] == off:
                del d[name]
        return d

    def world_options(self):
        """The session's issue-12 options (sim/world.py)."""
        from juggling_studio.sim.world import WorldOptions

        return WorldOptions.from_run(self.tracker_noise_mm, self.tracker_latency_ms, self.camera_hz,
                                     self.planning_latency, self.torque_limits, self.seed)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunConfig:
        known = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        if "patterns" in known:
            known["patterns"] = tuple(str(p) for p in known["patterns"])
        return cls(**known)

    @property
    def is_sync(self) -> bool:
        """Sync patterns (by their text) or a sync walk."""
        return self.sync or any(is_sync_text(p) for p in self.patterns)

    @property
    def between_notations(self) -> bool:
        """A "between" run of a vanilla and a sync pattern (sim/between.py)."""
        return self.kind == "between" and len({is_sync_text(p) for p in self.patterns}) == 2

    @property
    def label(self) -> str:
        if self.kind == "walk":
            return f"{'sync ' if self.sync else ''}walk b={self.balls} h={self.max_height}"
        if self.kind == "between":
            return " <-> ".join(self.patterns)
        return " -> ".join(self.patterns)


@dataclass
class RunResult:
    config: dict[str, Any]
    seed: int
    catches: int  # consecutive catches before the first drop (or the end)
    drops: int  # how many (0 or 1: a run stops at its first drop); a count, as in /api/live
    drop_events: list[dict[str, Any]]  # each drop: time, beat, ball, throw, hand, reason
    completed: bool  # reached config.catches without a drop
    stopped: bool  # ended early by should_stop
    sim_seconds: float
    wall_seconds: float
    plan_seconds: float
    realtime_factor: float
    preset: str
    throws_made: int
    planning_ms: dict[str, float]
    touchdown_error_mm: dict[str, dict[str, float]]  # predicted (from the sim) vs nominal touchdown point
    catch_offset_mm: dict[str, dict[str, float]]  # ball centre to hand site at the nominal touchdown time
    combos: list[dict[str, int]]
    catches_by_throw: dict[str, int]
    max_tracking_error_rad: float
    file: str = ""  # the result file's name in the results folder (answers hold no absolute server paths)
    run_id: str = ""  # names the result file and the checkpoints (--resume RUN_ID)
    extra: dict[str, Any] = field(default_factory=dict)
    # added (issue 10 items 5 and 7, issue 16): kept after the old fields so old readers still work
    ball_drops: int = 0  # drops of a ball (what ended the run), apart from
    planning_failures: int = 0  # a cycle that could not be planned (also in `drops`, with kind "planning")
    touches_in_flight: dict[str, Any] = field(default_factory=dict)  # arm contacts in flight: never a catch
    ball_contacts: int = 0  # ball-ball encounters: contacts (--ball-collisions) or balls passing through each other
    code: dict[str, Any] = field(default_factory=dict)  # commit and file hash the run ran on

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def deterministic_part(self) -> dict[str, Any]:
        """The fields a rerun with the same config and seed must reproduce exactly."""
        d = self.to_dict()
        for key in ("wall_seconds", "plan_seconds", "realtime_factor", "planning_ms", "file", "run_id"):
            d.pop(key)
        d["extra"] = {k: v for k, v in d["extra"].items() if k not in ("segments", "replay", "replay_from_catch")}
        return d


def robot_throw_problem(throws: tuple[int, ...], what: str, max_height: int = MAX_HEIGHT) -> str | None:
    """Why the arms cannot make these throws (a 1, or above `max_height`), or None; the one check
    runs, the CLI and the live view share."""
    if 1 in throws:
        return (f"{what} has a 1-throw, which this robot cannot make (paper III-A: it would need an "
                "actuated wrist and a dwell ratio below 0.5); pick a pattern without 1s")
    high = max(throws)
    if high > max_height:
        return (f"{what} throws a {high}, above the highest throw {max_height} the arms can make; "
                f"use throws up to {max_height}")
    return None


@lru_cache(maxsize=1)
def scene_ball_count() -> int:
    """Balls the scene holds (loading it costs a quarter second: once per process)."""
    from juggling_studio.sim.scene import load_scene

    return load_scene().n_balls


def robot_problem(pattern: Siteswap, max_height: int = MAX_HEIGHT, scene_balls: int | None = None) -> str | None:
    """Why the robot cannot juggle `pattern` on its own (None: it can); what `check`, `patterns`,
    /api/patterns and run submissions all say, so that none calls valid what a run refuses."""
    return robot_throw_problem(pattern.throws, str(pattern), max_height) or _ball_problem(pattern, scene_balls)


def _ball_problem(pattern: Siteswap | SyncSiteswap, scene_balls: int | None) -> str | None:
    if pattern.balls < 1:
        return f"{pattern} juggles no ball"
    balls = scene_ball_count() if scene_balls is None else scene_balls
    if pattern.balls > balls:
        return f"{pattern} needs {pattern.balls} balls, but the scene has only {balls}"
    return None


def sync_robot_problem(pattern: SyncSiteswap, max_height: int = MAX_HEIGHT, scene_balls: int | None = None) -> str | None:
    """Why the robot cannot juggle a sync pattern (None: it can): its throws are even, the highest it makes 8."""
    top = min(max_height, SYNC_MAX_HEIGHT) // 2 * 2
    if pattern.max_throw > top:
        return (f"{pattern} throws a {pattern.max_throw}, above the highest sync throw {top} the arms can make "
                f"(an even throw up to the max height, at most {SYNC_MAX_HEIGHT}); use throws up to {top}")
    return _ball_problem(pattern, scene_balls)


def robot_fields(pattern: Siteswap | SyncSiteswap | None) -> dict[str, Any]:
    """`robot_juggles` and `robot_problem`, the fields `check --json`, `patterns --json` and the REST
    answers add to a pattern of either notation (both None for an invalid pattern)."""
    if pattern is None:
        return {"robot_juggles": None, "robot_problem": None}
    problem = sync_robot_problem(pattern) if isinstance(pattern, SyncSiteswap) else robot_problem(pattern)
    return {"robot_juggles": problem is None, "robot_problem": problem}


def _same_balls(config: RunConfig, parsed: list) -> None:
    if len({s.balls for s in parsed}) > 1:
        counts = ", ".join(f"{s} has {s.balls}" for s in parsed)
        raise RunConfigError(f"patterns of a {config.kind} must have the same number of balls ({counts}): "
                             "a transition cannot add or remove a ball")


def check_config(config: RunConfig, scene_balls: int | None = None) -> list[Siteswap]:
    """Refuse, before anything runs, what the robot cannot do. Returns the parsed patterns."""
    if config.kind not in KINDS:
        raise RunConfigError(f"unknown run kind {config.kind!r}: use one of {', '.join(KINDS)}")
    if config.preset not in PRESET_NAMES:
        raise RunConfigError(f"unknown preset {config.preset!r}: use one of {', '.join(PRESET_NAMES)}")
    if not isinstance(config.catches, int) or config.catches < 1:
        raise RunConfigError(f"catches must be a positive whole number, got {config.catches!r}")
    if config.catches > MAX_CATCHES:
        raise RunConfigError(f"catches {config.catches} is above the limit of {MAX_CATCHES}; ask for fewer catches")
    if not 2 <= config.max_height <= MAX_HEIGHT:
        raise RunConfigError(f"max height must be between 2 and {MAX_HEIGHT} (the robot's highest throw), "
                             f"got {config.max_height}")
    check_world(config)
    if scene_balls is None:
        scene_balls = scene_ball_count()
    parsed: list[Siteswap] = []
    if not isinstance(config.sync, bool):
        raise RunConfigError(f"sync must be true or false, got {config.sync!r}")
    if config.sync and config.kind != "walk" and not all(is_sync_text(p) for p in config.patterns):
        raise RunConfigError("sync takes sync patterns, written with both hands' throws in brackets, e.g. (4,4) "
                             "or (6x,4)*; drop sync for vanilla patterns")
    if config.is_sync and places_throws(config.preset):
        raise RunConfigError(f"preset {config.preset!r} places throws for ball-ball avoidance, which is made for vanilla "
                             "patterns only: juggle sync patterns with a preset without '+avoid', e.g. 'full'")
    if config.kind == "walk":
        if config.patterns and config.patterns != ("3",) and config.balls is None:
            raise RunConfigError("a walk takes --balls, not patterns")
        b = config.balls
        if b is None or b < 1:
            raise RunConfigError("a walk needs the number of balls (--balls N, N >= 1)")
        if b > scene_balls:
            raise RunConfigError(f"{b} balls, but the scene has only {scene_balls}; use at most {scene_balls}")
        if config.sync:
            top = min(config.max_height, SYNC_MAX_HEIGHT) // 2 * 2
            if b >= top:
                raise RunConfigError(f"{b} balls need a sync max height above {b} for a walk to have choices (sync "
                                     f"throws are even, the highest {SYNC_MAX_HEIGHT}); raise --max-height or use fewer balls")
        elif b >= config.max_height:
            raise RunConfigError(f"{b} balls need a max height above {b} for a walk to have choices; "
                                 f"raise --max-height or use fewer balls")
        return parsed
    need = {"pattern": 1, "between": 2}.get(config.kind)
    if need is not None and len(config.patterns) != need:
        raise RunConfigError(f"a {config.kind} run takes {need} pattern{'s' * (need > 1)}, "
                             f"got {len(config.patterns)}")
    if config.kind == "sequence" and len(config.patterns) < 2:
        raise RunConfigError("a sequence takes at least two patterns")
    return _check_patterns(config, scene_balls)


def _check_patterns(config: RunConfig, scene_balls: int) -> list:
    """The run's patterns, all of one notation, each one the robot can juggle, with every transition
    between them (vanilla: without 1-throws within the height limit; sync: within the even height <= 8)."""
    from juggling_studio.siteswap.sync.transitions import sync_transition
    from juggling_studio.siteswap.transitions import transition

    if config.between_notations:
        return _check_between_notations(config, scene_balls)
    sync = config.is_sync
    parse, problem_of = (SyncSiteswap.parse, sync_robot_problem) if sync else (Siteswap.parse, robot_problem)
    parsed = []
    for text in config.patterns:
        if is_sync_text(text) != sync:
            other = next(p for p in config.patterns if is_sync_text(p))
            raise RunConfigError(f"{quote_input(text)} is a vanilla pattern and {quote_input(other)} a sync one: the "
                                 "patterns of one run share a notation, but for a between run of a vanilla and a sync "
                                 "pattern (--between 4 \"(4,4)\"): each switch moves the left hand's throws by half a cycle")
        try:
            s = parse(text)
        except SiteswapError as exc:
            raise RunConfigError(f"{quote_input(text)}: {exc}") from exc
        problem = problem_of(s, config.max_height, scene_balls)
        if problem:
            raise RunConfigError(problem)
        parsed.append(s)
    _same_balls(config, parsed)
    for a in parsed:
        for b in parsed:
            if a is not b:
                try:
                    if sync:
                        sync_transition(a, b, min(config.max_height, SYNC_MAX_HEIGHT) // 2 * 2)
                    else:
                        transition(a, b, config.max_height, EXCLUDED)
                except SiteswapError as exc:
                    raise RunConfigError(str(exc)) from exc
    return parsed


def _check_between_notations(config: RunConfig, scene_balls: int) -> list:
    """A vanilla and a sync pattern, each one the robot juggles, that the between stream can fly."""
    from juggling_studio.sim.between import check_between

    if config.torque_limits:
        raise RunConfigError("torque limits are not flown between the notations (the 0.72 s cycle of a switch is "
                             "planned without the limit rows): drop --torque-limits")
    parsed = []
    for text in config.patterns:
        try:
            s = (SyncSiteswap.parse if is_sync_text(text) else Siteswap.parse)(text)
        except SiteswapError as exc:
            raise RunConfigError(f"{quote_input(text)}: {exc}") from exc
        problem = (sync_robot_problem(s, config.max_height, scene_balls) if isinstance(s, SyncSiteswap)
                   else robot_problem(s, config.max_height, scene_balls))
        if problem:
            raise RunConfigError(problem)
        parsed.append(s)
    try:
        check_between([str(p) for p in parsed])
    except SiteswapError as exc:
        raise RunConfigError(f"{' and '.join(map(quote_input, config.patterns))}: {exc}") from exc
    return parsed


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value == value


def check_world(config: RunConfig) -> None:
    """The issue-12 options: in range, and a preset that can keep to the torque limits."""
    for name, top, unit in (("tracker_noise_mm", MAX_TRACKER_NOISE_MM, "mm"),
                            ("tracker_latency_ms", MAX_TRACKER_LATENCY_MS, "ms")):
        v = getattr(config, name)
        if not _number(v) or not 0 <= v <= top:
            raise RunConfigError(f"{name.replace('_', ' ')} must be between 0 and {top:g} {unit}, got {v!r}")
    hz = config.camera_hz
    if hz is not None and (not _number(hz) or not 1 <= hz <= MAX_CAMERA_HZ):
        raise RunConfigError(f"camera rate must be between 1 and {MAX_CAMERA_HZ:g} Hz (the physics runs at "
                             f"1 kHz), got {hz!r}")
    lat = config.planning_latency
    if lat != "measured" and (not _number(lat) or not 0 <= lat <= MAX_PLANNING_LATENCY_MS):
        raise RunConfigError(f"planning latency must be a number of ms between 0 and {MAX_PLANNING_LATENCY_MS:g} "
                             f"(the plan must act before its catch) or 'measured', got {lat!r}")
    if not isinstance(config.torque_limits, bool):
        raise RunConfigError(f"torque limits must be true or false, got {config.torque_limits!r}")
    if config.torque_limits and config.preset not in ("full", "full+limits", "full+avoid", "full+limits+avoid"):
        raise RunConfigError(f"torque limits need the full+limits planner, which extends the full preset, not "
                             f"{config.preset!r}: use --preset full (or drop --torque-limits)")


def make_stream_factory(config: RunConfig, parsed: list[Siteswap]) -> Callable[[], ThrowStream]:
    stream_class = SyncThrowStream if config.is_sync else ThrowStream

    def make() -> ThrowStream:
        if config.between_notations:
            from juggling_studio.sim.between import BetweenThrowStream

            return BetweenThrowStream([str(p) for p in parsed], BEATS_EACH)  # type: ignore[return-value]
        if config.kind == "walk":
            stream = stream_class(int(config.balls), config.max_height)  # type: ignore[arg-type]
            stream.request_walk(config.seed)
        else:
            stream = stream_class(parsed[0].balls, config.max_height)
            if config.kind == "pattern":
                stream.request_pattern(str(parsed[0]))
            else:
                stream.request_sequence([str(p) for p in parsed], BEATS_EACH)
        return stream

    return make


RUN_ID_CHARS = frozenset("0123456789abcdef")


def new_run_id() -> str:
    """The id that names a run and its result file (the REST queue's ids have the same form)."""
    return uuid.uuid4().hex[:12]


def result_path(run_id: str) -> Path:
    """One file per run, named by its id: two runs of one configuration never share a file, and the
    name stays short whatever the configuration (a long sequence made it too long for the file system)."""
    if not 8 <= len(run_id) <= 32 or not set(run_id) <= RUN_ID_CHARS:
        raise ValueError(f"run id {run_id[:40]!r} is not 8-32 hex digits")
    return results_dir() / f"run-{run_id}.json"


def write_atomic(path: Path, payload: dict[str, Any]) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(payload, f, indent=1)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def execute_run(config: RunConfig, progress: Callable[[int, int], None] | None = None,
                should_stop: Callable[[], bool] | None = None, planner_factory: Callable[[str], Any] | None = None,
                write: bool = True, run_id: str | None = None, checkpoint_every: int = CHECKPOINT_EVERY,
                resume: bool = False) -> RunResult:
    """Juggle `config` until config.catches consecutive catches, the first drop, or should_stop().

    With a `run_id` the run writes a checkpoint every `checkpoint_every` catches and when it ends;
    `resume=True` continues that run from its last checkpoint (use `resume_run`). The result is written
    to `result_path(run_id)` (a new id when none is given: such a run writes no checkpoints)."""
    from juggling_studio.sim.checkpoint import RunCheckpoints, code_version, restore, state_digest

    parsed = check_config(config)
    from juggling_studio.sim.juggler import TIMING, Juggler

    keeper, saved = None, None
    if resume:
        keeper, saved = RunCheckpoints.load(str(run_id))
    elif run_id is not None:
        keeper = RunCheckpoints(run_id, config.to_dict(), checkpoint_every)
    run_id = run_id or new_run_id()
    path = result_path(run_id) if write else None
    juggler = Juggler(preset=config.preset, seed=config.seed, planner_factory=planner_factory,
                      ball_collisions=config.ball_collisions, world=config.world_options(), sync=config.is_sync)
    juggler.start_stream(make_stream_factory(config, parsed), config.label)
    if saved is not None:
        restore(juggler, saved["session"])  # over the start state: the only state write after it
    if keeper is not None:
        keeper.begin_segment(juggler)
    if write:  # every written run can be watched again (GET /api/runs/{id}/replay); a resumed run's
        # recording starts where it was resumed (the checkpoint does not carry the frames before it)
        from juggling_studio.sim.recorder import Recorder

        juggler.recorder = Recorder(juggler)
        if saved is not None:
            juggler.recorder.catches_before = int(saved["session"]["juggler"]["catches"])
    wall0 = time.perf_counter()
    stopped = False
    last = -1
    while juggler.catches < config.catches and not juggler.drops:
        if should_stop is not None and should_stop():
            stopped = True
            break
        juggler.advance(TIMING.beat)
        if keeper is not None:
            keeper.maybe_save(juggler, time.perf_counter() - wall0)
        if progress is not None and juggler.catches != last:
            last = juggler.catches
            progress(min(last, config.catches), config.catches)
    wall = time.perf_counter() - wall0
    if keeper is not None:
        ended = None if stopped else "drop" if juggler.drops else "completed"
        keeper.save(juggler, wall, finished=ended)
        wall += keeper.wall_before
    summary = juggler.stats.summary()
    kinds = [d.kind for d in juggler.drops]
    result = RunResult(
        config=config.to_dict(), seed=config.seed, catches=juggler.catches,
        drops=len(juggler.drops), drop_events=[asdict(d) for d in juggler.drops],
        completed=juggler.catches >= config.catches and not juggler.drops, stopped=stopped,
        sim_seconds=round(juggler.time, 6), wall_seconds=wall, plan_seconds=juggler.plan_wall,
        realtime_factor=juggler.time / wall if wall > 0 else 0.0, preset=config.preset,
        throws_made=juggler.beat, planning_ms=summary["planning_ms"],
        touchdown_error_mm=summary["touchdown_error_mm"], catch_offset_mm=summary["catch_offset_mm"],
        combos=summary["combos"],
        catches_by_throw=summary["catches_by_throw"], max_tracking_error_rad=juggler.controller.max_error,
        extra={"launch_error_mm_s": summary["launch_error_mm_s"], "approach_check": summary["approach_check"],
               "between_knots_check": summary["between_knots_check"],
               "final_state_sha256": state_digest(juggler), **juggler.world.summary(),
               **({"segments": keeper.segments} if keeper is not None else {})},
        ball_drops=kinds.count("drop"), planning_failures=kinds.count("planning"),
        touches_in_flight=summary["touches_in_flight"], ball_contacts=juggler.encounters.count,
        run_id=run_id, code=keeper.code if keeper is not None else code_version(),
    )
    if path is not None:
        result.file = path.name
        from juggling_studio.sim.recorder import replay_path

        juggler.recorder.finish(juggler)
        result.extra["replay"] = juggler.recorder.save(replay_path(path)).name
        if saved is not None:
            result.extra["replay_from_catch"] = saved["session"]["juggler"]["catches"]
        write_atomic(path, result.to_dict())
    return result


def resume_run(run_id: str, progress: Callable[[int, int], None] | None = None,
               should_stop: Callable[[], bool] | None = None, write: bool = True) -> RunResult:
    """Continue a run from its last checkpoint (same code required); its configuration comes from there."""
    from juggling_studio.sim.checkpoint import RunCheckpoints

    _, saved = RunCheckpoints.load(run_id)
    config = RunConfig.from_dict(saved["config"])
    return execute_run(config, progress=progress, should_stop=should_stop, write=write, run_id=run_id,
                       checkpoint_every=saved["every"], resume=True)
