"""The generator and the typing suggestions for sync patterns (`(4,4)`, `(6x,4)*`), beside the vanilla ones.

The robot juggles every sync pattern with even throws up to 8 and balls the scene holds (`sim.runs`'s
`sync_robot_problem`, as runs refuse). A typed sync pattern is analysed as the core does (balls, period, the
state of its first throw pair, ground or excited) or explained (which throws collide, on which beat and hand);
its transition is given from the live juggler's state when it juggles sync with as many balls, else the
suggestion says that the juggler starts over.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from juggling_studio.sim.runs import sync_robot_problem
from juggling_studio.sim.sync_schedule import SYNC_MAX_HEIGHT
from juggling_studio.siteswap import SiteswapError
from juggling_studio.siteswap.sync import analyze_sync, enumerate_sync_patterns, sync_transition, throw_pair_texts

SUGGEST_PERIOD = 2
"""Longest period (throw pairs) of a sync completion: 51 patterns of 4 balls, a few ms to list."""


def describe_sync(pattern: str) -> dict[str, Any]:
    """What the generator and the suggestions say of a valid sync pattern."""
    s = analyze_sync(pattern)
    return {"pattern": s.pattern, "sync": True, "balls": s.balls, "period": s.period, "max_throw": s.max_throw,
            "ground": s.is_ground, "prime": s.is_prime, "state": s.states()[0], "table_i": False}


def sync_generator(counts: list[int], max_height: int, max_period: int, prime: bool, ground: bool,
                   excited: bool) -> list[str]:
    """The sync patterns the robot juggles (raises SiteswapError with the reason for a bad request)."""
    if not 2 <= max_height <= SYNC_MAX_HEIGHT:
        raise SiteswapError(f"max height {max_height}: in sync the robot throws even heights 2 to {SYNC_MAX_HEIGHT} "
                            "(and 0)")
    found = enumerate_sync_patterns(counts, max_height, max_period, prime=prime, ground=ground, excited=excited)
    return [p for p in found if sync_robot_problem(analyze_sync(p)) is None]


@lru_cache(maxsize=16)
def _completions(balls: int) -> tuple[str, ...]:
    return tuple(enumerate_sync_patterns(balls, SYNC_MAX_HEIGHT, SUGGEST_PERIOD))


def sync_suggest(text: str, status: dict[str, Any]) -> dict[str, Any]:
    """The suggestions' answer for sync text: the analysis (or the explanation) and the completions."""
    balls, state = int(status.get("balls") or 3), status.get("state")
    from_here = bool(status.get("sync")) and state  # the juggler is on the sync graph: transitions from its state
    written = "".join(text.split())
    problem = None
    typed: dict[str, Any] | None = None
    try:
        typed = describe_sync(text)
        problem = sync_robot_problem(analyze_sync(text))
    except SiteswapError as exc:
        problem = str(exc)
    rows = [] if problem or typed is None else [typed]
    rows += [describe_sync(p) for p in _completions(balls) if p.startswith(written) and p != (typed or {}).get("pattern")]
    for row in rows:
        if row["balls"] != balls:
            row["restart"] = f"{row['balls']} balls: the juggler starts over"
        elif not from_here:
            row["restart"] = "sync: the juggler starts over with both hands at once"
        else:
            row["transition"] = throw_pair_texts(sync_transition(f"[{state}]", row["pattern"], SYNC_MAX_HEIGHT).throws)
    return {"text": text, "state": state, "balls": balls, "problem": problem, "suggestions": rows}
