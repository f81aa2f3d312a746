"""The live juggle as a ladder diagram's data: the throws of the last seconds, each with how it ended.

Beats are counted on one axis across restarts (a restart leaves a gap of `RESTART_GAP` beats), so a
drop stays on the diagram after the juggler has started over. A throw is an arc from (beat, hand)
to (`lands`, the hand `to`): beat + height, in the other hand for an odd throw or a sync crossing even
("4x"), in the same one otherwise; the physics says whether it was caught there (a catch event of that
ball at that beat) or dropped (a drop event, at the time it happened). Beats are times (0.24 s each),
not the juggler's slots: in sync both hands throw on the same beat (sim/timeline.py).
"""

from __future__ import annotations

import collections
from typing import Any, Iterable

from juggling_studio.robot.switches import catching_side
from juggling_studio.siteswap.throws import RobotThrow, throw_height
from juggling_studio.siteswap.timing import Timing

BEAT_S = Timing().beat
KEEP_BEATS = 40
"""History kept (the page draws about the last 25 beats, 6 s)."""
RESTART_GAP = 2


def ladder_throw(beat: int, hand: str, throw: RobotThrow, **more: Any) -> dict[str, Any]:
    """One arc of the diagram: from (beat, hand) to (lands, to); `throw` as the robot makes it (4, "4x")."""
    return {"beat": beat, "hand": hand, "throw": throw, "lands": beat + throw_height(throw),
            "to": catching_side(hand, throw), **more}


class LadderLog:
    """Fed with the juggler's events by the simulation thread; `view` is read under the caller's lock."""

    def __init__(self) -> None:
        self.offset = 0  # global beat of the current session's beat 0
        self.throws: collections.deque[dict[str, Any]] = collections.deque()
        self.marks: collections.deque[dict[str, Any]] = collections.deque()  # catches of start balls, restarts
        self._last_beat = 0.0

    def restart(self, session_time: float | None) -> None:
        """A new session starts at beat 0: continue the axis after the old one (and say so on it)."""
        if session_time is not None:
            end = self.offset + session_time / BEAT_S
            self.offset = int(end) + RESTART_GAP
            self.marks.append({"kind": "restart", "beat": self.offset - RESTART_GAP / 2})

    def note(self, events: Iterable[Any]) -> None:
        for e in events:
            beat = self.offset + round(float(e.time) / BEAT_S)  # a slot's takeoff is on a whole beat
            if e.kind == "throw" and e.throw is not None:
                self.throws.append(ladder_throw(beat, e.hand, e.throw, ball=e.ball, end=None, reason=None))
            elif e.kind == "catch":
                thrown = self._landing(e.ball, beat)
                if thrown is not None:
                    thrown["end"] = "caught"
                else:  # a ball of the running start (thrown before beat 0): a catch with no arc drawn
                    self.marks.append({"kind": "catch", "beat": beat, "hand": e.hand})
            elif e.kind == "drop":
                at = self.offset + float(e.time) / BEAT_S
                thrown = self._landing(e.ball, None)
                if thrown is not None:
                    thrown.update(end="dropped", reason=e.reason, at=round(at, 3))
                else:
                    self.marks.append({"kind": "drop", "beat": round(at, 3), "hand": e.hand, "reason": e.reason})
        self._trim()

    def _landing(self, ball: int | None, beat: int | None) -> dict[str, Any] | None:
        """The last open throw of `ball` (landing at `beat`, when given)."""
        for t in reversed(self.throws):
            if t["ball"] == ball and t["end"] is None and (beat is None or t["lands"] == beat):
                return t
        return None

    def _trim(self) -> None:
        newest = self.throws[-1]["beat"] if self.throws else self.offset
        while self.throws and self.throws[0]["lands"] < newest - KEEP_BEATS:
            self.throws.popleft()
        while self.marks and self.marks[0]["beat"] < newest - KEEP_BEATS:
            self.marks.popleft()

    def view(self, session_time: float, upcoming: list[tuple[int, str, RobotThrow]]) -> dict[str, Any]:
        """JSON for the page: beats on one axis, `now` fractional; committed throws (beat, hand, throw) not yet made."""
        return {
            "beat_s": BEAT_S,
            "now": round(self.offset + session_time / BEAT_S, 3),
            "throws": list(self.throws),
            "committed": [ladder_throw(self.offset + b, h, a) for b, h, a in upcoming],
            "marks": list(self.marks),
        }
