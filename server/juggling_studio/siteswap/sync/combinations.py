"""Which (previous throw, incoming throw, next throw) a hand meets in sync siteswaps: the planner's inputs.

The sync counterpart of `siteswap.combinations` (paper Fig. 6). A hand throws at throw pairs j and j + 1;
between them it catches the ball due at (j + 1, this hand), thrown a/2 pairs earlier with throw a by this
hand (straight) or by the other one (crossing). No ball due: the next throw is a 0. Throws are robot
throws (`siteswap.throws`): straight evens as ints, crossing evens as "4x". Derived exactly, as in vanilla,
by propagating sets of states through the sync state graphs of every ball count (their edges on cycles).
The set is the same for both hands (mirror symmetry), so it is computed for the left hand.
"""

from __future__ import annotations

from functools import lru_cache

import networkx as nx

from juggling_studio.siteswap.errors import SiteswapLimitError
from juggling_studio.siteswap.sync.graph import sync_state_masks
from juggling_studio.siteswap.sync.states import LEFT_HAND, SyncBeat, SyncThrow, legal_sync_beats, sync_throw_from
from juggling_studio.siteswap.throws import RobotThrow, robot_throw

SYNC_COMBINATION_HEIGHT = 8
"""The robot's highest even throw."""

Edges = dict[int, list[tuple[SyncBeat, int]]]


def _cyclic_edges(max_height: int) -> Edges:
    graph = nx.DiGraph()
    for balls in range(2 * (max_height // 2) + 1):
        for state in sync_state_masks(balls, max_height):
            graph.add_node(state)
            for beat in legal_sync_beats(state, max_height):
                graph.add_edge(state, sync_throw_from(state, beat))
    component = {n: i for i, nodes in enumerate(nx.strongly_connected_components(graph)) for n in nodes}
    edges: Edges = {}
    for state in graph.nodes:
        for beat in legal_sync_beats(state, max_height):
            nxt = sync_throw_from(state, beat)
            if component[state] == component[nxt]:
                edges.setdefault(state, []).append((beat, nxt))
    return edges


def _step(edges: Edges, states: set[int], hand: int | None = None, throw: SyncThrow | None = None) -> set[int]:
    """States after one throw pair: any pair, or one where `hand` throws `throw`."""
    return {nxt for s in states for beat, nxt in edges.get(s, ()) if throw is None or beat[hand] == throw}


def _by_throw(edges: Edges, states: set[int], hand: int) -> dict[SyncThrow, set[int]]:
    """This hand's throws from `states`, each with the states it can lead to."""
    out: dict[SyncThrow, set[int]] = {}
    for s in states:
        for beat, nxt in edges.get(s, ()):
            out.setdefault(beat[hand], set()).add(nxt)
    return out


@lru_cache(maxsize=4)
def _combinations(max_height: int) -> frozenset[tuple[RobotThrow, RobotThrow, RobotThrow]]:
    edges = _cyclic_edges(max_height)
    everywhere = set(edges)
    h, other = LEFT_HAND, 1 - LEFT_HAND
    found: set[tuple[RobotThrow, RobotThrow, RobotThrow]] = set()

    def add(incoming: RobotThrow, before_j: set[int], only_p: SyncThrow | None = None,
            other_throw: SyncThrow | None = None) -> None:
        """From the states before pair j: this hand throws p (and the other `other_throw`), then any next."""
        for p, after in _by_throw(edges, before_j, h).items():
            if only_p is not None and p != only_p:
                continue
            if other_throw is not None:
                after = {nxt for s in before_j for beat, nxt in edges.get(s, ()) if beat == (p, other_throw)}
            if incoming == 0:
                after = {s for s in after if not s >> h & 1}
            found.update((robot_throw(p), incoming, robot_throw(n)) for n in _by_throw(edges, after, h))

    add(0, everywhere)
    add(2, everywhere, only_p=SyncThrow(2))
    add("2x", everywhere, other_throw=SyncThrow(2, True))
    for value in range(4, max_height + 1, 2):
        for cross in (False, True):
            throw = SyncThrow(value, cross)
            states = _step(edges, everywhere, other if cross else h, throw)   # at pair j + 1 - value / 2
            for _ in range(value // 2 - 2):
                states = _step(edges, states)
            add(robot_throw(throw), states)
    return frozenset(found)


def sync_throw_combinations(max_height: int = SYNC_COMBINATION_HEIGHT) -> frozenset[tuple[RobotThrow, RobotThrow, RobotThrow]]:
    """All (previous throw of a hand, incoming throw it catches, its next throw) of sync siteswaps up to
    `max_height` (default the robot's 8): 422 triples at 8, 375 of them with a crossing even."""
    if not 2 <= max_height <= 12:
        raise SiteswapLimitError("sync throw combinations are computed for max heights 2 to 12")
    return _combinations(max_height - max_height % 2)
