"""Realistic planning inputs per sync (previous, incoming, next) throw: the balls in flight, and where.

The sync counterpart of `scenarios.py`. A labelled sync state gives each (throw pair, hand) site the robot
throw that put its ball there (None: empty); throw pair j is at t = j * T_cycle, both hands at once. A hand's
cycle starts at the takeoff of pair j (t = 0) and ends at pair j + 1 (t = 0.48 s); every ball due later is a
ballistic arc from its thrower's takeoff point (a crossing even's shifted one, robot/switches.py) with the
eq. (1) velocity. Unlike vanilla, the other hand's incoming ball flies during the whole vacant time (both hands
catch at t = 0.24 s), and the other hand's ball thrown at t = 0 leaves beside this one. The set of triples is
the siteswap core's (`sync_throw_combinations`); this module picks the first juggling state that meets each in
a breadth-first search from the ground states of 8..1 balls (the most balls in flight).
"""

from __future__ import annotations

import functools
from collections import deque

from juggling_studio.planner import BallArc
from juggling_studio.planner.hand import HandModel
from juggling_studio.planner.scenarios import Scenario
from juggling_studio.planner.timing import T_CYCLE
from juggling_studio.siteswap.sync.combinations import SYNC_COMBINATION_HEIGHT
from juggling_studio.siteswap.sync.states import LEFT_HAND, legal_sync_beats, sync_ground_states, sync_throw_from
from juggling_studio.siteswap.throws import RobotThrow, robot_throw, throw_crosses, throw_height

SIDE_INDEX = {"left": 0, "right": 1}
WIDTH = SYNC_COMBINATION_HEIGHT // 2   # throw pairs a state looks ahead
Labelled = tuple[RobotThrow | None, ...]   # site 2j + h


def _mask(s: Labelled) -> int:
    return sum(1 << i for i, v in enumerate(s) if v is not None)


def _step(s: Labelled, beat) -> Labelled:
    """Throw the pair `beat` from labelled state s (it must be legal)."""
    nxt: list[RobotThrow | None] = list(s[2:]) + [None, None]
    for hand, throw in enumerate(beat):
        if throw.value:
            nxt[2 * (throw.value // 2 - 1) + throw.target_hand(hand)] = robot_throw(throw)
    return tuple(nxt)


def _mirror(s: Labelled) -> Labelled:
    return tuple(s[i ^ 1] for i in range(len(s)))


@functools.lru_cache(maxsize=1)
def _left_scenarios() -> dict[tuple, Labelled]:
    """Triple -> labelled state right after the left hand's takeoff (the first met)."""
    from juggling_studio.siteswap.sync.combinations import sync_throw_combinations

    wanted = set(sync_throw_combinations())
    found: dict[tuple, Labelled] = {}
    seen: set[Labelled] = set()
    starts = []
    for balls in range(2 * WIDTH, 0, -1):
        for mask in sync_ground_states(balls):
            label = 2 * (-(-balls // 2))   # as if thrown as the (b, b) of its row length
            starts.append(tuple(label if mask >> i & 1 else None for i in range(2 * WIDTH)))
    queue = deque(starts)
    while queue and len(found) < len(wanted):
        s = queue.popleft()
        if s in seen:
            continue
        seen.add(s)
        for beat in legal_sync_beats(_mask(s), SYNC_COMBINATION_HEIGHT):
            s1 = _step(s, beat)
            queue.append(s1)
            incoming = s1[LEFT_HAND] if s1[LEFT_HAND] is not None else 0
            for beat1 in legal_sync_beats(_mask(s1), SYNC_COMBINATION_HEIGHT):
                key = (robot_throw(beat[LEFT_HAND]), incoming, robot_throw(beat1[LEFT_HAND]))
                if key in wanted and key not in found:
                    found[key] = s1
    missing = wanted - set(found)
    if missing:
        raise RuntimeError(f"no sync juggling state found for the throw triples {sorted(map(str, missing))[:5]}")
    return found


def sync_scenarios(side: str = "right") -> dict[tuple, Scenario]:
    """One scenario per sync triple for `side` (the left hand's states mirrored for the right), sorted."""
    from juggling_studio.siteswap.throws import triple_order

    table = _left_scenarios()
    out = {k: Scenario(*k, s if side == "left" else _mirror(s)) for k, s in table.items()}
    return {k: out[k] for k in sorted(out, key=triple_order)}


def sync_ball_arcs(sc: Scenario, hands: dict[str, HandModel], side: str) -> tuple[BallArc | None, list[BallArc]]:
    """(incoming, others) of `side`'s cycle in a sync scenario, all throws ideal."""
    me = SIDE_INDEX[side]
    incoming, others = None, []
    for site, throw in enumerate(sc.after_takeoff):
        if throw is None:
            continue
        pair, hand = divmod(site, 2)   # due at throw pair j + 1 + pair
        thrower = hand ^ throw_crosses(throw)
        h = hands[("left", "right")[thrower]]
        t0 = (1 + pair - throw_height(throw) // 2) * T_CYCLE   # its takeoff, in this cycle's time
        arc = BallArc(t0, h.takeoff_of(throw).copy(), h.takeoff_velocity(throw))
        if pair == 0 and hand == me:
            incoming = arc
        else:
            others.append(arc)
    return incoming, others
