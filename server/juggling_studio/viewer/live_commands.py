"""What changes the live view's juggler: requests (checked in the caller's thread, any thread) and the
commands they queue (applied by the simulation thread between two frames, see live.py)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.states import str_to_state
from juggling_studio.viewer.goal import Goal
from juggling_studio.viewer.notations import (
    analyze_either, ground_pattern, pattern_loop, sync_loop_through, throw_texts, validate_state,
)
from juggling_studio.viewer.patterns import validate_pattern
from juggling_studio.viewer.replay_view import ReplayPlayer


class LiveCommands:
    """The request and command half of `LiveView` (a mixin: the state it reads and writes is LiveView's)."""

    @staticmethod
    def _presets() -> list[str]:
        from juggling_studio.planner import PRESETS

        return list(PRESETS)

    # ----- requests (any thread) --------------------------------------------------------------

    def request(
        self,
        pattern: str | None = None,
        state: str | None = None,
        playing: bool | None = None,
        speed: float | None = None,
        preset: str | None = None,
        restart: bool = False,
    ) -> dict[str, Any]:
        """Change what the juggler does; raises SiteswapError/ValueError (the explanation) and changes nothing."""
        if pattern is not None and state is not None:
            raise ValueError("give a pattern or a state, not both")
        if pattern is not None:
            pattern = validate_pattern(pattern)
        if state is not None:
            state = self._validate_state(state)
        if speed is not None and not 0.05 <= float(speed) <= 2.0:
            raise ValueError(f"speed {speed} is out of range: use 0.05 (slow motion) to 2 (twice real time)")
        if preset is not None and preset not in self._presets():
            raise ValueError(f"unknown preset {preset!r}: use one of {', '.join(self._presets())}")
        asked = time.monotonic()
        if playing is not None:
            self.playing = bool(playing)
        if speed is not None:
            self.speed = float(speed)
        if preset is not None and preset != self.preset:
            self._commands.put(lambda: self._apply_preset(preset))
        if restart:
            self._commands.put(self._restart)
        if pattern is not None:
            self._commands.put(lambda: self._apply_pattern(pattern, asked))
        if state is not None:
            self._commands.put(lambda: self._apply_state(state, asked))
        if pattern is not None or state is not None:
            self.error = None
            self.message = f"going to {pattern or '[' + state + ']'}"  # type: ignore[operator]
            if self.player is not None:  # a new goal for the live juggler ends the replay
                self._commands.put(self._end_replay)
        return self.snapshot()

    def replay(self, run_id: str | None = None, path: Path | None = None, playing: bool | None = None,
               speed: float | None = None, t: float | None = None, drop: int | None = None,
               stop: bool = False) -> dict[str, Any]:
        """Play a recorded run in the view (the live juggler waits), or control the one playing.

        Checked here, applied by the simulation thread between two frames (as every change is)."""
        player = self.player
        if path is not None and run_id is not None:
            assert self.model is not None
            player = ReplayPlayer.open(run_id, path, self.model)  # a bad file raises here, nothing changes
        elif player is None and not stop:
            raise ValueError("no replay is open: give the run to replay")
        if speed is not None and not 0.05 <= float(speed) <= 4.0:
            raise ValueError(f"replay speed {speed} is out of range: use 0.05 to 4")
        start, end = (player.replay.start, player.replay.duration) if player else (0.0, 0.0)
        if t is not None and not start - 1e-6 <= float(t) <= end + 1e-6:
            raise ValueError(f"time {t} s is outside the recording ({start:.2f} to {end:.2f} s)")
        if drop is not None and player is not None:
            player.check_drop(drop)

        def apply() -> None:
            if stop:
                self._end_replay()
                return
            if player is not self.player:
                self.player = player
                self.scene.clear_traces()
            assert self.player is not None
            if playing is not None:
                self.player.playing = bool(playing)
            if speed is not None:
                self.player.speed = float(speed)
            if t is not None:
                self.player.seek(float(t))
                self.player.focus = None
                self.scene.clear_traces()
            if drop is not None:
                self.player.jump_to_drop(drop)
                self.player.playing = True if playing is None else bool(playing)
                self.scene.clear_traces()

        self._commands.put(apply)
        return self.snapshot()

    def _end_replay(self) -> None:
        """Back to the live juggler, where it was."""
        self.player = None
        self.scene.clear_traces()
        with self._lock:
            self._status = self._make_status()

    def _validate_state(self, state: str) -> str:
        """The core's reading of a state ([1101], 1,1,0,1 or 1101; sync [1100|1100]), of the balls juggled."""
        return validate_state(state, self._balls_in_play())

    # ----- commands (simulation thread only) --------------------------------------------------

    def _apply_pattern(self, pattern: str, asked: float) -> None:
        """Juggle `pattern` next; another ball count or notation starts over (a running start, see _restart)."""
        balls = analyze_either(pattern).balls
        new_balls = balls != self._balls_in_play()
        self.pattern, self.goal, self.target_state = pattern, Goal("pattern", pattern), None
        self.message = f"going to {pattern}"
        if self.juggler is None:
            return
        if new_balls:
            self._restart(reason=f"{balls} balls")
        elif self.goal.sync != self._session_sync():
            self._restart(reason="sync: both hands at once" if self.goal.sync else "vanilla: the hands alternate")
        elif self._ready_for_goal():
            self._apply_goal(asked)

    def _apply_state(self, state: str, asked: float) -> None:
        """Fly to `state`, then loop through it; kept as the goal, so a restart flies there again.
        A state of the other notation starts over in it (the running start, then the flight)."""
        self.goal, self.target_state, self.target_visits = Goal("state", state), state, 0
        self.message = f"flying to [{state}], then a loop through it"
        if self.juggler is not None and self.goal.sync != self._session_sync():
            self._restart(reason="a sync state" if self.goal.sync else "a vanilla state")
        elif self.juggler is not None and self._ready_for_goal():
            self._apply_goal(asked)

    def _ready_for_goal(self) -> bool:
        """Not while a drop is shown or the running start is on: the goal is applied after those."""
        return not self.juggler.drops and not self._resume_goal

    def _apply_goal(self, asked: float | None = None) -> None:
        goal = self.goal
        first_beat = self._first_new_beat()
        try:
            if goal.kind == "pattern":
                throws = throw_texts(self.juggler.request_pattern(goal.value))
                goal.loop = pattern_loop(goal.value)
            else:
                throws = throw_texts(self.juggler.request_state(f"[{goal.value}]"))
                # the stream's own loop through the state (what it will juggle there), not a guess
                goal.loop = sync_loop_through(goal.value) if goal.sync else \
                    tuple(self.juggler.stream._loop_through(str_to_state(goal.value)))
        except (SiteswapError, ValueError) as exc:
            self._show_error(str(exc))
            return
        goal.planned(self.juggling, throws, first_beat, asked)
        if asked is not None:
            self._pending_transition = {"asked": asked, "beat": first_beat}
        self.message = f"{goal.transition_text}: on the way"
        self._set_path(throws, goal.goal_states())
        self._watch_goal()

    def _apply_preset(self, preset: str) -> None:
        """The preset goes with every cycle request, so the same juggler restarts under the new one."""
        self.preset = preset
        if self.juggler is not None:
            self.juggler.preset = preset
            self._restart(reason=f"preset {preset}")

    def _restart(self, reason: str = "") -> None:
        """Start over from rest. A running start: the ground pattern (cascade/fountain) first, then,
        after a few catches, the shortest transition to the goal (the pattern or the clicked state),
        which the juggler flies more reliably than a pattern's entry straight from rest.

        Every kind of restart (drop, ball count, preset, the restart button, a simulation error)
        comes here, so the session's catches and drops are added to the totals here and only here."""
        if self.juggler is not None:
            catches, drops = self._counts()
            self._catches_total += catches
            self._drops_total += drops
            self._restarts += self._ladder_started  # the first start is not a restart
            self.ladder.restart(self._sim_time_now() if self._ladder_started else None)
            self._ladder_started = True
            ground = ground_pattern(self._balls_in_play(), self.goal.sync)
            if self.goal.sync:
                self._sync_planners()
            self.juggler.start(ground)
            self.juggling = ground
            self._resume_goal = (self.goal.kind, self.goal.value) != ("pattern", ground)
            if not self._resume_goal:
                self.goal.planned(ground, [], 0, None)
        self._transition_path, self._path_goal = [], set()
        self._pending_transition = None
        self._last_drop_wall = None
        doing = f"juggling {self.goal.name}" if self.goal.kind == "pattern" else f"flying to [{self.goal.value}]"
        self.message = f"{reason or 'restarted'}: {doing}"
