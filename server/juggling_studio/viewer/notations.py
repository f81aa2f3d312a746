"""The live view in both notations: what a vanilla (`423`) or a sync (`(6x,4)*`, `[1100|1100]`) goal means.

The live juggler juggles one notation at a time (a session is vanilla or sync, sim/timeline.py); a goal in
the other notation starts a new session, as another ball count does. Everything the live view, its goal
and its graph ask of a pattern or a state that depends on the notation is answered here, so that
live.py and goal.py read the same for both. Sync states are written as the juggler writes them: two rows
of SYNC_WIDTH throw pairs, left|right, on the robot's sync graph (throws up to 8).
"""

from __future__ import annotations

from functools import lru_cache

import networkx as nx

from juggling_studio.sim.sync_schedule import SYNC_MAX_HEIGHT, sync_ground_loop
from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.notation import analyze, throws_to_str
from juggling_studio.siteswap.states import parse_state, state_to_str
from juggling_studio.siteswap.sync.graph import cached_sync_state_graph
from juggling_studio.siteswap.sync.notation import is_sync_text, parse_sync
from juggling_studio.siteswap.sync.pattern import analyze_sync
from juggling_studio.siteswap.sync.states import (
    beat_to_str, beats_to_str, parse_sync_state, str_to_sync_state, sync_state_to_str, sync_throw_from,
)
from juggling_studio.viewer.graph_view import MAX_HEIGHT

SYNC_WIDTH = SYNC_MAX_HEIGHT // 2
"""Throw pairs a row of a live sync state has (the juggler's sync stream moves on the height-8 graph)."""


def is_sync_goal(value: str) -> bool:
    """A sync pattern `(4,4)` or a sync state `1100|1100` (vanilla: `423`, `110001000`)."""
    return is_sync_text(value) or "|" in value


def analyze_either(text: str):
    """The core's parsed pattern of either notation (raises SiteswapError with the explanation)."""
    return analyze_sync(text) if is_sync_text(text) else analyze(text)


def ground_pattern(balls: int, sync: bool) -> str:
    """The running start's pattern: the cascade or fountain, or the shortest sync loop through the ground state."""
    return beats_to_str(sync_ground_loop(balls)) if sync else str(balls)


def pattern_loop(text: str) -> tuple:
    """One period of a pattern: vanilla throws (ints), or sync throw pairs as texts ("(6x,4)", "(4,6x)")."""
    pattern = analyze_either(text)
    if is_sync_text(text):
        return tuple(beat_to_str(b) for b in pattern.loop_beats)
    return pattern.loop_throws


def loop_text(loop: tuple) -> str:
    """"52" for vanilla throws, "(6x,4)(4,6x)" for throw pairs."""
    return "".join(loop) if loop and isinstance(loop[0], str) else throws_to_str(loop)


def pattern_states(text: str) -> list[str]:
    """The loop's states as the juggler writes them (MAX_HEIGHT beats, or SYNC_WIDTH throw pairs a row)."""
    pattern = analyze_either(text)
    return pattern.states(SYNC_WIDTH) if is_sync_text(text) else pattern.states(MAX_HEIGHT)


def throw_texts(throws: list) -> list:
    """A transition's throws for the page: vanilla ints as they are, throw pairs as texts."""
    return [beat_to_str(t) if isinstance(t, tuple) else t for t in throws]


def validate_state(state: str, balls: int) -> str:
    """A state of the live graph of `balls` balls, as the juggler writes it; SiteswapError with the fix otherwise."""
    sync = "|" in state
    if sync:
        mask, width = parse_sync_state(state)
        fits = width <= SYNC_WIDTH or mask >> 2 * SYNC_WIDTH == 0
        limit = f"{SYNC_WIDTH} throw pairs a row (sync throws up to {SYNC_MAX_HEIGHT})"
    else:
        mask, width = parse_state(state)
        fits = width <= MAX_HEIGHT
        limit = f"the max height {MAX_HEIGHT}"
    if not fits:
        raise SiteswapError(f"state {state!r} is longer than {limit}")
    if mask.bit_count() != balls:
        raise SiteswapError(
            f"state {state!r} holds {mask.bit_count()} balls but the juggler juggles {balls}; "
            f"click a state of the {balls}-ball graph"
        )
    return sync_state_to_str(mask, SYNC_WIDTH) if sync else state_to_str(mask, MAX_HEIGHT)


@lru_cache(maxsize=64)
def sync_loop_through(state: str) -> tuple[str, ...]:
    """The throw pairs of the shortest loop through a sync state, as the sync stream juggles it there
    (sim/sync_schedule.py `request_state`: the shortest path back from the successor that gives the shortest)."""
    graph = cached_sync_state_graph(str_to_sync_state(state).bit_count(), SYNC_MAX_HEIGHT)
    loop = min(([state] + nx.shortest_path(graph, n, state) for n in graph.successors(state)), key=len)
    return tuple(graph.edges[a, b]["throw"] for a, b in zip(loop, loop[1:]))


def sync_states_along(start: str, pairs: list[str] | tuple[str, ...]) -> list[str]:
    """The sync states a sequence of throw-pair texts passes through from `start` (start included)."""
    states, mask = [start], str_to_sync_state(start)
    for text in pairs:
        (beat,) = parse_sync(text).beats
        nxt = sync_throw_from(mask, beat)
        if nxt is None:
            raise ValueError(f"throw pair {text} is not possible from [{states[-1]}]")
        mask = nxt
        states.append(sync_state_to_str(mask, SYNC_WIDTH))
    return states

