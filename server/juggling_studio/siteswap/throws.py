"""A throw as the robot makes it, in either notation: what the planner and the simulation key their work by.

A vanilla throw is its height, an int: an odd height crosses to the other hand, an even one returns (the
vanilla convention). A sync pattern adds the crossing evens, an even height that lands in the other hand,
written as text: "2x", "4x", "6x", "8x". A sync throw that does not cross is the vanilla throw of that height
(same flight time, same hand), so `(4,4)`'s throws are the vanilla 4s and a library solution of the 4 cascade
warm-starts them. Why text and not a new type: the throws are dictionary keys, JSON fields and file-name
parts everywhere, and an int subclass would make 4x equal to 4.
"""

from __future__ import annotations

from juggling_studio.siteswap.combinations import VANILLA_ROBOT_THROWS
from juggling_studio.siteswap.sync.states import SyncThrow

RobotThrow = int | str

CROSSING_EVENS = ("2x", "4x", "6x", "8x")
"""The crossing throws of sync patterns the robot makes (its highest even throw is 8)."""
SYNC_ROBOT_THROWS = frozenset({0, 2, 4, 6, 8, *CROSSING_EVENS})
ROBOT_THROWS = frozenset(VANILLA_ROBOT_THROWS | SYNC_ROBOT_THROWS)
"""Every throw of either notation the robot makes: 0, 2..9 and the crossing evens."""


def throw_height(throw: RobotThrow) -> int:
    """The height in beats: it sets the flight time, (a - 2r) T_cycle / 2."""
    if isinstance(throw, str):
        if throw in CROSSING_EVENS:
            return int(throw[:-1])
        raise ValueError(f"{throw!r} is not a robot throw: use a height 0-9 or a crossing even {', '.join(CROSSING_EVENS)}")
    return throw


def throw_crosses(throw: RobotThrow) -> bool:
    """Whether the ball lands in the other hand: a crossing even, or an odd vanilla height."""
    return isinstance(throw, str) or throw % 2 == 1


def is_crossing_even(throw: RobotThrow) -> bool:
    """The throws only sync patterns have (their geometry differs, see robot/switches.py)."""
    return isinstance(throw, str)


def robot_throw(throw: SyncThrow) -> RobotThrow:
    """The robot's throw for one hand's sync throw: the vanilla height unless it is a crossing even."""
    return f"{throw.value}x" if throw.cross else throw.value


def parse_robot_throw(text: str) -> RobotThrow:
    """Inverse of `str(throw)` (library keys, CLI input)."""
    throw: RobotThrow = text if text.endswith("x") else int(text)
    throw_height(throw)
    return throw


def throw_code(throw: RobotThrow) -> int:
    """An int for arrays (a recording's events): the height, negative for a crossing even (-4 = "4x")."""
    return -throw_height(throw) if is_crossing_even(throw) else throw


def throw_from_code(code: int) -> RobotThrow:
    return f"{-code}x" if code < 0 else code


def throw_order(throw: RobotThrow) -> tuple[int, bool]:
    """Sort key: by height, a crossing even after the straight one (ints sort as before)."""
    return throw_height(throw), is_crossing_even(throw)


def triple_order(triple: tuple[RobotThrow, ...]) -> tuple[tuple[int, bool], ...]:
    return tuple(throw_order(t) for t in triple)
