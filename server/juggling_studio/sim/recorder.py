"""A compact trajectory of a run, for watching it again: arm joints and ball positions at 50 Hz.

Why this format: a 10,000-catch run is 40-50 minutes of simulated time, 120,000-150,000 frames.
Quantized (joints in 0.2 mrad, balls in 0.5 mm) and stored as second differences, one signal after
the other, the smooth signals become small integers (a ball in flight: gravity's constant, a few
counts) that `np.savez_compressed` packs to about 15 bytes a frame for 5 balls (first differences,
frame by frame, took twice that); the reconstruction (two cumulative sums) is exact to the quantum.
Events (throws, catches, drops with their reasons) go in as small arrays and one JSON string.

The juggler calls `sample` after each 20-step chunk of physics (its `recorder` hook); a run calls
`finish` once at the end (a drop found at a takeoff happens outside the physics chunks).
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from juggling_studio.siteswap.throws import throw_code

FRAME_S = 0.02
"""50 Hz: the juggler's physics chunk (CHECK_EVERY steps of 1 ms)."""
JOINT_UNIT = 2e-4  # rad per count: +-6.5 rad fits int16, 0.2 mm at a 1 m arm
BALL_UNIT = 5e-4  # m per count: +-16 m fits int16
FORMAT = 1
REPLAY_SUFFIX = ".replay.npz"


def _slot_time(juggler: Any, slot: int) -> float:
    """The time of a takeoff slot (a beat in vanilla; in sync both hands' slots of a beat: sim/timeline.py)."""
    return round(juggler.timeline.time(slot), 6)


def replay_path(result_file: str | Path) -> Path:
    """The replay sits next to its run's result file: run-....json -> run-....replay.npz."""
    path = Path(result_file)
    return path.with_name(path.stem + REPLAY_SUFFIX)


def _second_differences(x: np.ndarray) -> np.ndarray:
    """(frames, signals) int counts -> (signals, frames) second differences, int16 when they fit."""
    d2 = np.diff(x.astype(np.int64), n=2, axis=0, prepend=np.zeros((2, x.shape[1]), np.int64)).T
    fits = d2.size == 0 or np.abs(d2).max() <= np.iinfo(np.int16).max
    return np.ascontiguousarray(d2.astype(np.int16 if fits else np.int32))


def _events_ms(rows: list[tuple]) -> np.ndarray:
    """(time s, ints...) rows -> int32 (time ms, ints...): exact, since events fall on whole steps."""
    out = np.asarray(rows, dtype=np.float64).reshape(len(rows), 4)
    out[:, 0] = np.round(out[:, 0] * 1000)
    return out.astype(np.int32)


def _from_ms(events: np.ndarray) -> np.ndarray:
    out = events.astype(np.float64)
    out[:, 0] /= 1000.0
    return out


def _undo_second_differences(d2: np.ndarray) -> np.ndarray:
    return np.cumsum(np.cumsum(d2.astype(np.int64), axis=1), axis=1).T.astype(np.float64)


BLOCK_FRAMES = 4096
MAX_FRAMES = 180_000
"""The recording keeps the last hour of simulated time (about 12,000 5-ball catches, 16 MB in memory):
a million-catch walk is 85 hours, and keeping all of it grew the process by 6 GB."""


class Recorder:
    """Collects frames and events while a juggler runs (attach it as `juggler.recorder`).

    Frames are quantized as they come, into fixed blocks of int32 counts; past `max_frames` the
    oldest block goes, with the events before the first frame kept, so memory stays bounded."""

    def __init__(self, juggler: Any, frame_s: float = FRAME_S, max_frames: int | None = None) -> None:
        self.frame_s = frame_s
        self.block = BLOCK_FRAMES
        self.max_frames = max(int(MAX_FRAMES if max_frames is None else max_frames), self.block)
        self.balls = int(juggler.stream.balls)
        self.arm_qpos = np.asarray(juggler.scene.arm_qpos, dtype=int)
        self.ball_qpos = [int(juggler.scene.ball_qpos[b]) for b in range(self.balls)]
        self._ball_index = np.concatenate([np.arange(a, a + 3) for a in self.ball_qpos]).astype(int)
        self.label = str(juggler.pattern)
        self.sync = bool(juggler.timeline.sync)   # slots, not beats: both hands' slots of a beat (sim/timeline.py)
        self._width = len(self.arm_qpos) + 3 * self.balls
        self._blocks: list[np.ndarray] = []   # (block, 1 + width) int64: time in ms, then counts
        self._fill = self.block               # frames in the last block (full: a new block is due)
        self._next_t = 0.0
        self._flights: dict[int, Any] = {}
        self.throws: list[tuple[float, int, int, int]] = []  # (time, beat, ball, throw)
        self.catches: list[tuple[float, int, int, int]] = []  # (time, beat, ball, 1 = of a real throw)
        self.drops: list[dict[str, Any]] = []
        self.dropped_frames = 0                # frames before the window (a long run's start)
        self.catches_before = 0                # counted catches before the first frame kept (or resumed)

    @property
    def frames(self) -> int:
        return len(self._blocks) * self.block - (self.block - self._fill)

    def sample(self, juggler: Any) -> None:
        """A frame when one is due (the hook runs every 20 ms of simulated time) and new throws."""
        now = float(juggler.time)
        if now + 1e-9 >= self._next_t:
            if self._fill == self.block:
                self._new_block()
            qpos = juggler.data.qpos
            row = self._blocks[-1][self._fill]
            row[0] = round(now * 1000)
            n = len(self.arm_qpos)
            row[1:1 + n] = np.clip(np.round(qpos[self.arm_qpos] / JOINT_UNIT), -32767, 32767)
            row[1 + n:] = np.clip(np.round(qpos[self._ball_index] / BALL_UNIT), -32767, 32767)
            self._fill += 1
            self._next_t = now + self.frame_s - 1e-9
        self._note_flights(juggler)

    def _new_block(self) -> None:
        if self.frames >= self.max_frames and len(self._blocks) > 1:
            self._blocks.pop(0)
            self.dropped_frames += self.block
            first = self._blocks[0][0, 0] / 1000.0
            self.catches_before += sum(1 for e in self.catches if e[0] < first and e[3])
            self.throws = [e for e in self.throws if e[0] >= first]
            self.catches = [e for e in self.catches if e[0] >= first]
        self._blocks.append(np.zeros((self.block, 1 + self._width), np.int64))
        self._fill = 0

    def _note_flights(self, juggler: Any) -> None:
        """A ball's flight replaced by a new one: the old one was caught, the new one thrown."""
        for ball, flight in juggler.flights.items():
            old = self._flights.get(ball)
            if old is flight:
                continue
            if old is not None:  # the running start's virtual throws (thrown < 0) are not counted catches
                self.catches.append((_slot_time(juggler, old.due), int(old.due), int(ball), int(old.thrown >= 0)))
            if flight.thrown >= 0:   # (a sync crossing even as its negative height: throw_code)
                self.throws.append((_slot_time(juggler, flight.thrown), int(flight.thrown), int(ball),
                                    throw_code(flight.throw)))
            self._flights[ball] = flight

    def finish(self, juggler: Any) -> None:
        self.sample(juggler)
        self.drops = [asdict(d) for d in juggler.drops]

    # ----- file ---------------------------------------------------------------------------------

    def arrays(self) -> dict[str, np.ndarray]:
        rows = (np.concatenate(self._blocks)[:self.frames] if self._blocks
                else np.zeros((0, 1 + self._width), np.int64))
        n = len(self.arm_qpos)
        q, b = rows[:, 1:1 + n], rows[:, 1 + n:]
        meta = {"format": FORMAT, "frame_s": self.frame_s, "balls": self.balls, "label": self.label,
                "joint_unit": JOINT_UNIT, "ball_unit": BALL_UNIT, "frames": len(rows),
                "frames_before": self.dropped_frames, "catches_before": self.catches_before,
                "arm_qpos": self.arm_qpos.tolist(), "ball_qpos": self.ball_qpos, "drops": self.drops}
        if self.sync:
            meta["sync"] = True
        return {
            "meta": np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
            # times in whole ms (the physics step), as differences: a constant 20, packed to nothing;
            # the first is the absolute time of the first frame (a resumed or windowed recording's start)
            "dt_ms": np.diff(rows[:, 0], prepend=0).astype(np.int32),
            "q2": _second_differences(q),
            "b2": _second_differences(b),
            "throws_ms": _events_ms(self.throws),
            "catches_ms": _events_ms(self.catches),
        }

    def save(self, path: Path) -> Path:
        """Written atomically (tmp + os.replace), like the result next to it."""
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
        os.close(fd)
        try:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **self.arrays())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path


class Replay:
    """A recorded run, decoded: `frame(t)` answers joint angles and ball positions at time t."""

    def __init__(self, path: Path) -> None:
        with np.load(path, allow_pickle=False) as z:
            self.meta: dict[str, Any] = json.loads(bytes(z["meta"]).decode())
            if self.meta.get("format") != FORMAT:
                raise ValueError(f"replay {path.name} has format {self.meta.get('format')}, expected {FORMAT}")
            self.t = np.cumsum(z["dt_ms"].astype(np.int64)) / 1000.0
            self.q = _undo_second_differences(z["q2"]) * self.meta["joint_unit"]
            self.b = (_undo_second_differences(z["b2"]) * self.meta["ball_unit"]).reshape(len(self.t), -1, 3)
            self.throws = _from_ms(z["throws_ms"])
            self.catches = _from_ms(z["catches_ms"])
        self._real_catch_times = self.catches[self.catches[:, 3] > 0, 0] if len(self.catches) else np.zeros(0)
        self.path = path
        self.balls = int(self.meta["balls"])
        self.drops: list[dict[str, Any]] = self.meta.get("drops", [])

    @property
    def duration(self) -> float:
        """The time of the last frame (the recording's end, in the run's simulated time)."""
        return float(self.t[-1]) if len(self.t) else 0.0

    @property
    def start(self) -> float:
        """The time of the first frame: 0, or later for a resumed run or a run longer than the window."""
        return float(self.t[0]) if len(self.t) else 0.0

    def index(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, max(0, len(self.t) - 1)))

    def frame(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(joint angles (8,), ball positions (balls, 3)) of the frame at or just before t."""
        i = self.index(t)
        return self.q[i], self.b[i]

    def catches_until(self, t: float) -> int:
        """Catches counted as the run counts them (of real throws) up to time t."""
        before = int(self.meta.get("catches_before", 0))
        return before + int(np.searchsorted(self._real_catch_times, t + 1e-9, side="right"))

    def summary(self) -> dict[str, Any]:
        return {
            "label": self.meta.get("label"), "balls": self.balls, "frames": len(self.t),
            "frame_s": self.meta["frame_s"], "duration_s": round(self.duration, 3), "start_s": round(self.start, 3),
            "bytes": self.path.stat().st_size, "throws": len(self.throws),
            "catches": self.catches_until(float("inf")), "drops": self.drops,
        }
