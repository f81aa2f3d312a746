"""Playing a recorded run back in the live 3D view: a clock over the recording and its poses.

The live juggler pauses while a replay plays (the view shows one thing at a time, to every
browser watching); leaving the replay resumes it where it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from juggling_studio.sim.recorder import Replay
from juggling_studio.sim.timeline import SyncTimeline, VanillaTimeline
from juggling_studio.siteswap.throws import throw_from_code
from juggling_studio.siteswap.timing import Timing, hand_of_beat
from juggling_studio.viewer.ladder import BEAT_S, KEEP_BEATS, ladder_throw

DROP_LEAD_S = 1.5
"""A jump to a drop starts this long before it, so the throw that failed is seen on its way."""


@dataclass
class ReplayPlayer:
    run_id: str
    replay: Replay
    data: mujoco.MjData
    t: float = 0.0
    playing: bool = True
    speed: float = 1.0
    focus: dict[str, Any] | None = field(default=None)  # the drop jumped to, with its reason
    _caught: dict[tuple[int, int], float] | None = field(default=None, repr=False)

    @classmethod
    def open(cls, run_id: str, path: Path, model: mujoco.MjModel) -> "ReplayPlayer":
        replay = Replay(path)
        return cls(run_id, replay, mujoco.MjData(model), t=replay.start)

    def advance(self, wall_s: float) -> None:
        if self.playing:
            self.t = min(self.t + wall_s * self.speed, self.replay.duration)
            if self.t >= self.replay.duration:
                self.playing = False

    def seek(self, t: float) -> None:
        self.t = float(np.clip(t, self.replay.start, self.replay.duration))

    def check_drop(self, index: int) -> None:
        drops = self.replay.drops
        if not drops:
            raise ValueError(f"run {self.run_id} has no drop to jump to (it ended without one)")
        if not 0 <= index < len(drops):
            raise ValueError(f"run {self.run_id} has {len(drops)} drop(s): use drop 0 to {len(drops) - 1}")

    def jump_to_drop(self, index: int) -> dict[str, Any]:
        self.check_drop(index)
        drops = self.replay.drops
        self.focus = dict(drops[index], index=index)
        self.seek(float(drops[index]["time"]) - DROP_LEAD_S)
        return self.focus

    def pose(self, model: mujoco.MjModel) -> mujoco.MjData:
        """The recorded arms and balls at the current time, in `data` (kinematics done)."""
        q, balls = self.replay.frame(self.t)
        qpos = self.data.qpos
        qpos[np.asarray(self.replay.meta["arm_qpos"], dtype=int)] = q
        for addr, p in zip(self.replay.meta["ball_qpos"], balls):
            qpos[addr:addr + 3] = p
            qpos[addr + 3:addr + 7] = (1.0, 0.0, 0.0, 0.0)
        mujoco.mj_kinematics(model, self.data)
        return self.data

    def ladder_view(self) -> dict[str, Any]:
        """The recording's throws up to now as the live ladder has them (the same drawing serves both)."""
        r, now = self.replay, self.t + 1e-9
        if self._caught is None:  # once per recording: when each (ball, landing beat) was caught
            self._caught = {(int(ball), int(beat)): time_ for time_, beat, ball, _real in r.catches}
        dropped = {(int(d["ball"]), int(d["thrown_beat"])): d for d in r.drops if d["time"] <= now}
        # the throws of the window only: thrown at most KEEP_BEATS + the highest throw ago
        lo, hi = np.searchsorted(r.throws[:, 0], [now - (KEEP_BEATS + 10) * BEAT_S, now], side="right") \
            if len(r.throws) else (0, 0)
        throws = []
        timeline = (SyncTimeline if r.meta.get("sync") else VanillaTimeline)(Timing(), 1)
        beat_of = timeline.step  # one physics step a beat: a slot's step is the beat of its takeoff
        for _time, slot, ball, code in r.throws[lo:hi]:
            # a recording counts slots (sim/timeline.py) and writes a crossing even as its negative height
            slot, ball, throw = int(slot), int(ball), throw_from_code(int(code))
            t = ladder_throw(beat_of(slot), hand_of_beat(slot), throw, ball=ball, end=None, reason=None)
            if self._caught.get((ball, timeline.lands(slot, throw)), np.inf) <= now:
                t["end"] = "caught"
            elif (ball, slot) in dropped:
                d = dropped[(ball, slot)]
                t.update(end="dropped", reason=d["reason"], at=round(d["time"] / BEAT_S, 3))
            throws.append(t)
        start_catches = r.catches[(r.catches[:, 3] == 0) & (r.catches[:, 0] <= now)] if len(r.catches) else []
        marks = [{"kind": "catch", "beat": beat_of(int(slot)), "hand": hand_of_beat(int(slot))}
                 for _t, slot, _b, _r in start_catches]
        marks += [{"kind": "drop", "beat": round(d["time"] / BEAT_S, 3), "hand": d["hand"], "reason": d["reason"]}
                  for d in r.drops if d["ball"] < 0 and d["time"] <= now]
        return {"beat_s": BEAT_S, "now": round(self.t / BEAT_S, 3), "throws": throws, "committed": [],
                "marks": marks, "replay": self.run_id}

    def status(self) -> dict[str, Any]:
        r = self.replay
        return {
            "run_id": self.run_id, "label": r.meta.get("label"), "t": round(self.t, 3),
            "duration_s": round(r.duration, 3), "start_s": round(r.start, 3), "playing": self.playing, "speed": self.speed,
            "balls": r.balls, "catches_so_far": r.catches_until(self.t), "drops": r.drops, "focus": self.focus,
        }
