"""The live view: a viser server showing the juggler as it juggles, in real time or slow motion.

One background thread owns the simulation: it advances the juggler by the wall time elapsed
(times the speed), then pushes the new poses to viser, about `fps` times a second. Everything that
changes what the juggler does (the siteswap box, the library, REST `POST /api/live`, a click on the
graph) is validated in the caller's thread, so a bad siteswap is answered at once with its
explanation, and then queued as a command that the simulation thread applies between two frames:
the juggler is never touched from two threads.
"""

from __future__ import annotations

import collections
import contextlib
import io
import queue
import threading
import time
from typing import Any, Callable

import mujoco
import viser

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.states import state_to_str, str_to_state, throw_from
from juggling_studio.siteswap.sync.states import sync_state_to_str
from juggling_studio.siteswap.timing import Timing
from juggling_studio.viewer.goal import Goal
from juggling_studio.viewer.graph_view import MAX_HEIGHT
from juggling_studio.viewer.ladder import BEAT_S, LadderLog
from juggling_studio.viewer.notations import SYNC_WIDTH, analyze_either, pattern_loop, sync_states_along
from juggling_studio.viewer.patterns import validate_pattern
from juggling_studio.viewer.replay_view import ReplayPlayer
from juggling_studio.viewer.live_commands import LiveCommands
from juggling_studio.viewer.live_scene import LiveScene
from juggling_studio.viewer.timelines import STEPS, constraint_rows, timeline_svg

CYCLE_S = Timing().t_cycle  # one hand's cycle, takeoff to takeoff (0.48 s): the core's timing
SIM_CHUNK_S = 0.02
RUNNING_START_CATCHES = 4
"""Catches of the ground pattern after a restart before the juggler turns into the chosen pattern."""
DROP_PAUSE_S = 1.0
"""Wall time a drop stays visible before the juggler restarts."""


def _planner_build() -> dict[str, Any]:
    """The planner's compile state: "building" while the live view juggles on the uncompiled planner."""
    from juggling_studio.planner.compile import build_status

    return build_status()


class RateMeter:
    """Events per second over a sliding window (the view's update rate, measured, not assumed)."""

    def __init__(self, window_s: float = 2.0) -> None:
        self.window_s = window_s
        self._times: collections.deque[float] = collections.deque()

    def tick(self, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        self._times.append(now)
        while self._times and now - self._times[0] > self.window_s:
            self._times.popleft()

    def rate(self) -> float:
        if len(self._times) < 2:
            return 0.0
        span = self._times[-1] - self._times[0]
        return (len(self._times) - 1) / span if span > 0 else 0.0


HINT_PATTERNS = ("3", "423", "645", "744", "97522")
"""The Siteswap box's examples: patterns the robot juggles (no 1-throws, throws up to 9; tested)."""


class LiveView(LiveCommands):
    """The viser server plus the simulation thread behind it."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 0,
        pattern: str = "3",
        speed: float = 1.0,
        fps: float = 50.0,
        preset: str | None = None,
        seed: int = 0,
    ) -> None:
        self.host, self.requested_port, self.fps = host, port, fps
        self.pattern = validate_pattern(pattern)
        self.speed = speed
        self.preset = preset
        self.seed = seed
        self.playing = True
        self.server: viser.ViserServer | None = None
        self.juggler: Any = None
        self.model: mujoco.MjModel | None = None
        self.data: mujoco.MjData | None = None
        self._commands: queue.Queue[Callable[[], None]] = queue.Queue()
        self._lock = threading.Lock()  # guards the snapshot dict only
        self._status: dict[str, Any] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._rate = RateMeter()
        self._sim_rate = RateMeter()
        self._drops_total = 0
        self._catches_total = 0
        self._last_drop_wall: float | None = None
        self._pending_transition: dict[str, Any] | None = None
        self._cycle_start: dict[str, float] = {}
        self.target_visits = 0
        self._last_state: str | None = None
        self._resume_goal = False
        self.goal = Goal("pattern", self.pattern, pattern_loop(self.pattern))
        self.juggling = self.pattern  # the name of what is juggled now (a pattern, or a loop through a state)
        self.ladder = LadderLog()
        self._ladder_started = False
        self._restarts = 0
        self._timelines: dict[str, str] = {}
        self._timeline_key: dict[str, Any] = {}
        self.player: ReplayPlayer | None = None
        self._transition_path: list[str] = []
        self._path_goal: set[str] = set()
        self.transition_latencies: list[float] = []
        self.message = ""
        self.error: str | None = None
        self.target_state: str | None = None
        self._sim_time = 0.0
        self._wall_start = time.monotonic()
        self._rt_window: collections.deque[tuple[float, float]] = collections.deque(maxlen=200)

    # ----- life cycle -------------------------------------------------------------------------

    def start(self) -> None:
        """Serve the model at once; the juggler (planner set-up takes seconds) starts in the thread."""
        # viser prints its own address box unconditionally; the studio prints the one address to open.
        with contextlib.redirect_stdout(io.StringIO()):
            self.server = viser.ViserServer(host=self.host, port=self.requested_port, verbose=False)
        self.server.gui.configure_theme(control_width="large", show_logo=False, show_share_button=False)
        from juggling_studio.sim.scene import load_scene

        self.model = load_scene().model
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        self._build_scene()
        self._build_gui()
        self.message = "starting the juggler (setting up the planner)"
        self._status = self._make_status()  # every field from the first answer on (zeros until it juggles)
        self._thread = threading.Thread(target=self._loop, name="live-view", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread:
            self._thread.join(timeout=5)
        if self.server:
            self.server.stop()

    @property
    def port(self) -> int | None:
        return self.server.get_port() if self.server else None

    # ----- engine: the juggler of server.sim, or the bare model until it exists --------------

    def _build_engine(self) -> None:
        """The juggler of server.sim; its model is the scene file's, so the drawn geometry matches."""
        from juggling_studio.sim.juggler import Juggler, default_planner_factory

        preset = self.preset or "full"
        # Juggle at once (SX-evaluated) while the compiled planner builds: for this view's planners only,
        # never as a process-wide mode (runs in this process would then differ in the last bits).
        self.juggler = Juggler(preset=preset, seed=self.seed,
                               planner_factory=default_planner_factory(preset, compiled="background"))
        self.data = self.juggler.data
        self._restart(reason="started")

    def _sync_planners(self) -> None:
        """Before a sync session: the planners hold the sync triples' warm starts of the preset (read with the
        planner from the shared cache, or built here once, ~40 s a hand); vanilla sessions never wait for them."""
        from juggling_studio.sim.juggler import SIDES, default_planner_factory

        preset = self.juggler.preset
        if all(getattr(p, "has_sync_library", lambda _p: True)(preset) for p in self.juggler.planners.values()):
            return
        self.message = "building the sync planners' warm starts (once, ~40 s a hand)"
        make = default_planner_factory(preset, compiled="background", sync=True)
        self.juggler.planners = {side: make(side) for side in SIDES}

    def _session_sync(self) -> bool:
        """The notation of the session juggled now (the goal's until a session exists)."""
        stream = self.juggler.stream if self.juggler is not None else None
        return bool(getattr(stream, "sync", False)) if stream is not None else self.goal.sync

    def _counts(self) -> tuple[int, int]:
        if self.juggler is None or self.juggler.stream is None:  # no session yet
            return 0, 0
        return int(self.juggler.catches), len(self.juggler.drops)

    def _current_state(self) -> str | None:
        if self.juggler is None or self.juggler.stream is None:
            return None
        return self.juggler.current_state.strip("[]")

    def _balls_in_play(self) -> int:
        try:
            return analyze_either(self.pattern).balls
        except SiteswapError:
            return 0

    # ----- scene ------------------------------------------------------------------------------

    def _build_scene(self) -> None:
        assert self.server and self.model is not None and self.data is not None
        self.scene = LiveScene.build(self.server, self.model, self.data)

    def _update_scene(self, now: float, data: mujoco.MjData, balls: int, arcs: bool = True) -> None:
        arcs_now = self.juggler.ball_arcs() if arcs and self.juggler is not None else {}
        self.scene.update(now, data, balls, arcs_now)

    # ----- controls: the page's (web/), over REST; viser's own panel stays folded away ---------

    def _build_gui(self) -> None:
        """No controls in viser's panel: they would cover the robot. The page has them beside the view."""
        assert self.server
        self.server.gui.main_panel.minimize()

    def _show_error(self, text: str) -> None:
        self.error = text

    # ----- the loop ---------------------------------------------------------------------------

    def _loop(self) -> None:
        period = 1.0 / self.fps
        last = time.monotonic()
        next_frame = last
        slow_every = max(1, int(self.fps / 4))  # status and timelines at ~4 Hz
        owed = 0.0
        frame = 0
        try:
            self._build_engine()
        except Exception as exc:  # noqa: BLE001 - show the model at rest and say why nothing moves
            self._show_error(f"the juggler could not start: {type(exc).__name__}: {exc}")
        while not self._stop.is_set():
            while True:
                try:
                    self._commands.get_nowait()()
                except queue.Empty:
                    break
                except Exception as exc:  # noqa: BLE001 - a failed command is shown, the view goes on
                    self._show_error(f"{type(exc).__name__}: {exc}")
            now = time.monotonic()
            elapsed = min(now - last, 0.1)  # after a stall, slow down rather than jump
            last = now
            player = self.player
            if player is not None:  # a recorded run plays; the live juggler waits where it was
                player.advance(elapsed)
                self._update_scene(now, player.pose(self.model), player.replay.balls, arcs=False)
            else:
                if self.playing and self.juggler is not None:
                    owed = self._advance(elapsed, owed, now)
                self._update_scene(now, self.data, self._balls_in_play())
            self._rate.tick(now)
            if frame % slow_every == 0:
                self._update_panels()
            frame += 1
            next_frame += period
            delay = next_frame - time.monotonic()
            if delay > 0:
                self._stop.wait(delay)
            else:
                next_frame = time.monotonic()

    def _advance(self, elapsed: float, owed: float, now: float) -> float:
        """Simulate the wall time elapsed (times the speed); answers the time still owed."""
        # Whole 20 ms chunks (20 physics steps): Juggler._run_steps fails on a remainder of one step.
        owed += elapsed * self.speed
        step = int(owed / SIM_CHUNK_S) * SIM_CHUNK_S
        owed -= step
        try:
            if step > 0:
                self.juggler.advance(step)
        except Exception as exc:  # noqa: BLE001 - the sim broke: say so and start over
            self._show_error(f"simulation error, restarting: {type(exc).__name__}: {exc}")
            self._restart(reason="simulation error")
        self._sim_time += step
        self._rt_window.append((now, self._sim_time))
        events = self.juggler.poll_events()
        self._watch_events(events, time.monotonic())
        with self._lock:
            self.ladder.note(events)
        self._watch_state()
        if self._resume_goal and self.juggler.catches >= RUNNING_START_CATCHES:
            self._resume_goal = False
            self._apply_goal()
        self._watch_drops(now)
        return owed

    def _watch_drops(self, now: float) -> None:
        _catches, drops = self._counts()
        if drops and self._last_drop_wall is None:
            self._last_drop_wall = now
            self.message = f"drop: {self.juggler.drops[-1].reason}; restarting"
        if self._last_drop_wall is not None and now - self._last_drop_wall > DROP_PAUSE_S:
            self._restart(reason="after a drop")

    def _watch_state(self) -> None:
        """Count the beats spent in a clicked target state (polling /api/live may miss a short visit)."""
        state = self._current_state()
        if state != self._last_state:
            self._last_state = state
            if state is not None and state == self.target_state:
                self.target_visits += 1
            if state in self._path_goal:  # arrived: the path is flown
                self._transition_path, self._path_goal = [], set()
        self._watch_goal()

    def _watch_goal(self) -> None:
        """Say when the goal is reached, at the beat it is (the transition's last throw is made)."""
        if self.juggler is not None and not self._resume_goal and self.goal.watch(int(self.juggler.beat)):
            self.juggling = self.goal.name
            after = f" {self.goal.reached_after_s:.1f} s after the request" if self.goal.asked else ""
            where = f"[{self.goal.value}]" if self.goal.kind == "state" else self.goal.value
            self.message = f"reached {where}{after}: juggling {self.goal.name}"

    def _watch_events(self, events: list[Any], now: float) -> None:
        """Note each side's cycle start (for the timeline cursor) and the first throw after a request."""
        for event in events:
            if event.kind != "throw":
                continue
            self._cycle_start[event.hand] = event.time
            if self._pending_transition is not None and event.beat >= self._pending_transition["beat"]:
                # The wall time from the request to the first throw that the request decided: the
                # transition (or, for loops that share a state, the new pattern) has started.
                self.transition_latencies.append(now - self._pending_transition["asked"])
                self._pending_transition = None

    def _update_panels(self) -> None:
        if self.player is None:
            self._update_timelines()
        with self._lock:
            self._status = self._make_status()

    def _update_timelines(self) -> None:
        plans = self.juggler.current_plans if self.juggler is not None else {}
        for side in ("right", "left"):
            plan = plans.get(side)
            t0 = self._cycle_start.get(side)
            cursor = None if t0 is None else (self._sim_time_now() - float(t0)) / CYCLE_S * STEPS
            key = (id(plan), None if cursor is None else round(cursor))
            if self._timeline_key.get(side) != key:
                self._timeline_key[side] = key
                rows = constraint_rows(plan) if plan is not None else []
                svg = timeline_svg(f"{side} hand: active constraints per step (margin)", rows, cursor)
                with self._lock:
                    self._timelines[side] = svg

    def timelines(self) -> dict[str, str]:
        with self._lock:
            return dict(self._timelines)

    def ladder_view(self) -> dict[str, Any]:
        player = self.player
        if player is not None:  # the recording's ladder, at the replay's time
            return player.ladder_view()
        upcoming = self.juggler.upcoming_throws if self.juggler is not None and self.juggler.stream else []
        timeline = self.juggler.timeline if self.juggler is not None else None
        # slots to beats (in sync both hands' slots of a throw pair are one beat: sim/timeline.py)
        upcoming = [(round(timeline.time(slot) / BEAT_S), hand, a) for slot, hand, a in upcoming] if timeline else []
        with self._lock:
            return self.ladder.view(self._sim_time_now(), upcoming)

    def _sim_time_now(self) -> float:
        return float(self.juggler.time) if self.juggler is not None and self.juggler.stream is not None else 0.0

    def real_time_factor(self) -> float:
        if len(self._rt_window) < 2:
            return 0.0
        (w0, s0), (w1, s1) = self._rt_window[0], self._rt_window[-1]
        return (s1 - s0) / (w1 - w0) if w1 > w0 else 0.0

    def _make_status(self) -> dict[str, Any]:
        catches, drops = self._counts()
        upcoming = self.juggler.upcoming_throws if self.juggler is not None else None
        path = self._transition_path
        beat = int(self.juggler.beat) if self.juggler is not None else None
        return {
            "pattern": self.pattern,
            "sync": self._session_sync(),
            "balls": self._balls_in_play(),
            "state": self._current_state(),
            "juggling": self.juggling,
            "goal": self.goal.status(beat),
            "target_state": self.target_state,
            "target_visits": self.target_visits,
            "loop_states": self.goal.states(),
            "path": list(path) if path else [],
            "upcoming_throws": list(upcoming) if upcoming is not None else [],
            "catches": self._catches_total + catches,
            "drops": self._drops_total + drops,
            "catches_since_restart": catches,
            "restarts": self._restarts,
            "playing": self.playing,
            "speed": self.speed,
            "preset": self.preset or self._presets()[0],
            "presets": self._presets(),
            "sim_time": round(self._sim_time_now(), 4),
            "view_updates_per_s": round(self._rate.rate(), 1),
            "real_time_factor": round(self.real_time_factor(), 3),
            "transition_latency_s": self.transition_latencies[-1] if self.transition_latencies else None,
            "message": self.message,
            "error": self.error,
            "clients": len(self.server.get_clients()) if self.server else 0,
            "simulating": self.juggler is not None,
            "planner_build": _planner_build(),
            "replay": self.player.status() if self.player is not None else None,
        }

    def _first_new_beat(self) -> int:
        """The first beat whose throw the request decides: the ones already committed (the juggler
        plans two beats ahead) are made as planned; a fresh start begins at beat 0."""
        upcoming = self.juggler.upcoming_throws
        first = max(b for b, _h, _a in upcoming) + 1 if upcoming and self.juggler.beat > 0 else 0
        # sync: a committed right-hand throw brings its pair's left one with it; the next pair starts on an even slot
        return first + first % 2 if self._session_sync() else first

    def _set_path(self, throws: list, goal: set[str]) -> None:
        """The states the juggler will pass through: from now along the committed throws, then the
        transition's throws, until the goal (the pattern's loop or the clicked state)."""
        state = self._current_state()
        self._transition_path, self._path_goal = [], goal
        if not state:
            return
        if self._session_sync():  # from the stream's state (after the committed throw pairs), pair by pair
            path = sync_states_along(sync_state_to_str(self.juggler.stream.state, SYNC_WIDTH), throws)
            cut = next((i for i, s in enumerate(path) if s in goal), len(path) - 1)
            self._transition_path = path[:cut + 1] if cut else []
            return
        path, mask = [state], str_to_state(state)
        for throw in [a for _b, _h, a in self.juggler.upcoming_throws] + list(throws):
            if path[-1] in goal:
                break
            mask = throw_from(mask, throw)
            if mask is None or mask >> MAX_HEIGHT:
                break
            path.append(state_to_str(mask, MAX_HEIGHT))
        self._transition_path = path if len(path) > 1 else []

    def snapshot(self) -> dict[str, Any]:
        with self._lock:
            status = dict(self._status) if self._status else {}
        if not status:
            status = {"pattern": self.pattern, "balls": self._balls_in_play(), "simulating": self.juggler is not None}
        status.update(playing=self.playing, speed=self.speed, error=self.error, message=self.message)
        return status
