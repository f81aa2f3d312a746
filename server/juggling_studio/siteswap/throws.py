"""A throw as the robot makes it, in either notation: what the planner and the simulation key their work by.

A vanilla throw is its height, an int: an odd height crosses to the other hand, an even one returns (the
vanilla convention). A sync pattern adds the crossing evens, an even height that lands in the other hand,
written as text: "2x", "4x", "6x", "8x". A sync throw that does not cross is the vanilla throw of that height
(same flight time, same hand), so `(4,4)`'s throws are the vanilla 4s and a library solution of the 4 cascade
warm-starts them. Why text and not a new type: the throws are dictionary keys, JSON fields and file-name
parts everywhere, and an int subclass would make 4x equal to 4.

A switch between the notations adds the **straight odds**, an odd height that returns to the thrower's hand,
written "3s", "5s", "7s", "9s": the left hand's last throw before its phase moves by half a cycle (a vanilla
odd beat to a sync even one, or back) lands in its own hand on a beat of the other parity (sim/between.py).
"""

from __future__ import annotations

from juggling_studio.siteswap.combinations import VANILLA_ROBOT_THROWS
from juggling_studio.siteswap.sync.states import SyncThrow

RobotThrow = int | str

CROSSING_EVENS = ("2x", "4x", "6x", "8x")
"""The crossing throws of sync patterns the robot makes (its highest even throw is 8)."""
STRAIGHT_ODDS = ("3s", "5s", "7s", "9s")
"""The odd heights that return to the thrower: only a switch between vanilla and sync throws them."""
SYNC_ROBOT_THROWS = frozenset({0, 2, 4, 6, 8, *CROSSING_EVENS})
ROBOT_THROWS = frozenset(VANILLA_ROBOT_THROWS | SYNC_ROBOT_THROWS)
"""Every throw of either notation the robot makes: 0, 2..9 and the crossing evens."""


def throw_height(throw: RobotThrow) -> int:
    """The height in beats: it sets the flight time, (a - 2r) T_cycle / 2."""
    if isinstance(throw, str):
        if throw in CROSSING_EVENS or throw in STRAIGHT_ODDS:
            return int(throw[:-1])
        raise ValueError(f"{throw!r} is not a robot throw: use a height 0-9, a crossing even {', '.join(CROSSING_EVENS)} "
                         f"or a straight odd {', '.join(STRAIGHT_ODDS)}")
    return throw


def throw_crosses(throw: RobotThrow) -> bool:
    """Whether the ball lands in the other hand: a crossing even, or an odd vanilla height (not a straight odd)."""
    if isinstance(throw, str):
        return throw in CROSSING_EVENS
    return throw % 2 == 1


def is_crossing_even(throw: RobotThrow) -> bool:
    """The throws only sync patterns have (their geometry differs, see robot/switches.py)."""
    return throw in CROSSING_EVENS


def is_straight_odd(throw: RobotThrow) -> bool:
    """An odd height back into the thrower's hand: the switch between the notations (sim/between.py)."""
    return throw in STRAIGHT_ODDS


def robot_throw(throw: SyncThrow) -> RobotThrow:
    """The robot's throw for one hand's sync throw: the vanilla height unless it is a crossing even."""
    return f"{throw.value}x" if throw.cross else throw.value


def parse_robot_throw(text: str) -> RobotThrow:
    """Inverse of `str(throw)` (library keys, CLI input)."""
    throw: RobotThrow = text if text.endswith(("x", "s")) else int(text)
    throw_height(throw)
    return throw


def throw_code(throw: RobotThrow) -> int:
    """An int for arrays (a recording's events): the height, negative where the hand is not the vanilla one's:
    a crossing even (-4 = "4x") or a straight odd (-5 = "5s"); the parity tells them apart."""
    return -throw_height(throw) if isinstance(throw, str) else throw


def throw_from_code(code: int) -> RobotThrow:
    if code >= 0:
        return code
    return f"{-code}x" if code % 2 == 0 else f"{-code}s"


def throw_order(throw: RobotThrow) -> tuple[int, bool]:
    """Sort key: by height, a crossing even after the straight one (ints sort as before)."""
    return throw_height(throw), is_crossing_even(throw)


def triple_order(triple: tuple[RobotThrow, ...]) -> tuple[tuple[int, bool], ...]:
    return tuple(throw_order(t) for t in triple)
