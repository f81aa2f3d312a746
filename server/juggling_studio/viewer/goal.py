"""What the live juggler is heading for and juggling, in words a juggler reads.

A goal is a pattern (423, or sync (6x,4)*) or a clicked state ([110001000], then the shortest loop
through it: 52; or a sync state [1100|1100]). A sync goal counts its transition in throw pairs, two
slots of the juggler each (viewer/notations.py says what else differs).
Once requested, its transition is known as throws: from what was juggled, the transition's throws,
into the loop ("3 -> 5 2 -> 423"). The transition's throws start at a known beat (the juggler has
committed two throws ahead), so the beat at which the goal is reached is known too: the page can
say "reached" exactly when the juggler gets there, not when a poll happens to see the state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from juggling_studio.siteswap.states import state_to_str, str_to_state, throw_from
from juggling_studio.viewer.graph_view import MAX_HEIGHT
from juggling_studio.viewer.notations import is_sync_goal, loop_text, pattern_states, sync_states_along


def loop_states(start: str, throws: list[int] | tuple[int, ...]) -> list[str]:
    """The states a loop of throws passes through from `start`, back to `start` (closed)."""
    states, mask = [start], str_to_state(start)
    for a in throws:
        mask = throw_from(mask, a)
        if mask is None:
            raise ValueError(f"throw {a} is not possible from [{states[-1]}]")
        states.append(state_to_str(mask, MAX_HEIGHT))
    return states


@dataclass
class Goal:
    kind: str  # "pattern" | "state"
    value: str  # the pattern as the core writes it, or the state (0/1, MAX_HEIGHT wide; sync: left|right)
    loop: tuple = ()  # the throws juggled once there (a state's: the shortest loop through it); sync: pair texts
    came_from: str = ""  # the name of what was juggled when it was requested
    throws: list = field(default_factory=list)  # the transition's throws (sync: throw-pair texts)
    first_beat: int | None = None  # the session slot of the transition's first throw (a beat in vanilla)
    asked: float | None = None  # wall time of the request (monotonic)
    reached_after_s: float | None = None
    reached_beat: int | None = None

    @property
    def sync(self) -> bool:
        return is_sync_goal(self.value)

    @property
    def pace(self) -> int:
        """Juggler slots a transition throw takes: a throw pair is both hands' slots."""
        return 2 if self.sync else 1

    @property
    def loop_text(self) -> str:
        return loop_text(self.loop) if self.loop else self.value

    @property
    def name(self) -> str:
        """"423", or "52 through [110001000]" (a state's loop, named by its throws)."""
        if self.kind == "pattern":
            return self.value
        return f"{self.loop_text} through [{self.value}]"

    def states(self) -> list[str]:
        """The loop's states (closed: the first again at the end), as the graph highlights them."""
        if self.kind == "pattern":
            return pattern_states(self.value)
        if not self.loop:
            return [self.value]
        return sync_states_along(self.value, self.loop) if self.sync else loop_states(self.value, self.loop)

    def goal_states(self) -> set[str]:
        return set(self.states()) if self.kind == "pattern" else {self.value}

    @property
    def end_beat(self) -> int | None:
        """The beat before whose throw the juggler is on the goal's loop."""
        return None if self.first_beat is None else self.first_beat + self.pace * len(self.throws)

    def planned(self, came_from: str, throws: list, first_beat: int, asked: float | None) -> None:
        self.came_from, self.throws, self.first_beat = came_from, list(throws), first_beat
        self.asked = asked  # None: not asked by a person (a restart resumes the goal)
        self.reached_after_s = self.reached_beat = None

    def watch(self, beat: int) -> bool:
        """Note the arrival; True once, at the beat it happens."""
        end = self.end_beat
        if end is None or self.reached_beat is not None or beat < end:
            return False
        self.reached_beat = beat
        self.reached_after_s = None if self.asked is None else round(time.monotonic() - self.asked, 2)
        return True

    @property
    def transition_text(self) -> str:
        """"3 -> 5 2 -> 423" (no throws: "3 -> 423", the loops share a state)."""
        middle = " ".join(str(a) for a in self.throws)
        if not middle and self.came_from == self.name:
            return self.name  # juggled from the start (or asked again): no transition
        target = self.value if self.kind == "pattern" else f"[{self.value}] ({self.loop_text})"
        return " -> ".join(x for x in (self.came_from, middle, target) if x)

    def status(self, beat: int | None) -> dict[str, Any]:
        reached = self.reached_beat is not None
        done = 0 if beat is None or self.first_beat is None else \
            max(0, min(len(self.throws), (beat - self.first_beat) // self.pace))
        return {
            "kind": self.kind, "value": self.value, "sync": self.sync, "name": self.name, "loop": self.loop_text,
            "transition": {"from": self.came_from, "throws": self.throws, "to": self.name, "text": self.transition_text,
                           "thrown": done, "first_beat": self.first_beat},
            "reached": reached, "reached_after_s": self.reached_after_s,
            "juggling": f"juggling {self.name}" if reached else None,
        }
