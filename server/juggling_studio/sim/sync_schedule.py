"""The throw stream of a sync session: throw pairs from the sync core, handed out slot by slot.

The sync counterpart of `schedule.ThrowStream`, with the same interface, so the juggler and the runs
treat both alike. Its state is a sync state (bit 2j + h: hand h, j throw pairs on); each throw pair is
handed out as two robot throws (`siteswap.throws`), the right hand's (even slot) first, then the left
hand's (odd slot, the same instant: sim/timeline.py). A session starts in the right-heavy ground state:
in slots it is the vanilla ground state (balls due at slots 0..b-1), so the running start of a vanilla
session serves a sync one.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterator

import networkx as nx

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.sync.graph import cached_sync_state_graph
from juggling_studio.siteswap.sync.notation import beats_to_str
from juggling_studio.siteswap.sync.pattern import SyncSiteswap
from juggling_studio.siteswap.sync.states import (
    LEFT_HAND, RIGHT_HAND, SyncBeat, mirror_state, parse_sync_state, sync_ground_states, sync_state_to_str,
    sync_throw_from,
)
from juggling_studio.siteswap.sync.transitions import random_sync_throws, sync_transition
from juggling_studio.siteswap.throws import RobotThrow, robot_throw

SYNC_MAX_HEIGHT = 8
"""The robot's highest even throw: the sync graph a session moves on."""


def _cycle(beats: tuple[SyncBeat, ...], start: int) -> Iterator[SyncBeat]:
    i = start
    while True:
        yield beats[i % len(beats)]
        i += 1


def right_heavy_ground(balls: int) -> int:
    """The ground state with the right hand's row the longer one for odd counts (in slots: 0..b-1)."""
    return mirror_state(sync_ground_states(balls)[0])


def sync_ground_loop(balls: int, max_height: int = SYNC_MAX_HEIGHT) -> tuple[SyncBeat, ...]:
    """The shortest loop of throw pairs through the right-heavy ground state, starting there ((4,4), (0,2)...)."""
    graph = cached_sync_state_graph(balls, max_height)
    width = max_height // 2
    node = sync_state_to_str(right_heavy_ground(balls), width)
    best: list[str] | None = None
    for nxt in graph.successors(node):
        path = [node] + nx.shortest_path(graph, nxt, node)
        if best is None or len(path) < len(best):
            best = path
    if best is None:
        raise SiteswapError(f"no sync loop passes through state {node}")
    return tuple(graph.edges[a, b]["beat"] for a, b in zip(best, best[1:]))


def pair_slots(beat: SyncBeat) -> tuple[RobotThrow, RobotThrow]:
    """A throw pair as the robot throws of its two slots: the right hand's, then the left hand's."""
    return robot_throw(beat[RIGHT_HAND]), robot_throw(beat[LEFT_HAND])


class SyncThrowStream:
    """Throw pairs from a sync state, following requests (pattern, state, walk, sequence), slot by slot."""

    sync = True

    def __init__(self, balls: int, max_height: int = SYNC_MAX_HEIGHT) -> None:
        self.balls = balls
        self.max_height = min(max_height, SYNC_MAX_HEIGHT) // 2 * 2
        self.width = self.max_height // 2
        self.state = right_heavy_ground(balls)
        self.handed_out = 0  # robot throws (slots) handed out: a checkpoint's stream position
        self._left: RobotThrow | None = None  # the left throw of the pair whose right throw went out
        self._pending: deque[SyncBeat] = deque()
        loop = sync_ground_loop(balls, self.max_height)
        self._then: Iterator[SyncBeat] = _cycle(loop, 0)
        self.target = beats_to_str(loop)

    def _state_text(self, mask: int | None = None) -> str:
        return f"[{sync_state_to_str(self.state if mask is None else mask, self.width)}]"

    def _parse(self, text: str) -> SyncSiteswap:
        pattern = SyncSiteswap.parse(text)
        if pattern.balls != self.balls:
            raise SiteswapError(f"{pattern} has {pattern.balls} balls, the session juggles {self.balls}")
        return pattern

    def _loop_from(self, pattern: SyncSiteswap, mask: int) -> Iterator[SyncBeat]:
        return _cycle(pattern.loop_beats, pattern.state_masks.index(mask))

    @staticmethod
    def _mask_after(mask: int, beats: list[SyncBeat]) -> int:
        for beat in beats:
            mask = sync_throw_from(mask, beat)  # type: ignore[assignment]
        return mask

    def request_pattern(self, text: str) -> list[SyncBeat]:
        """Shortest transition from the current state into the pattern's loop, then the loop."""
        pattern = self._parse(text)
        tr = sync_transition(self._state_text(), pattern, self.max_height)
        self._pending = deque(tr.throws)
        self._then = self._loop_from(pattern, self._mask_after(self.state, tr.throws))
        self.target = str(pattern)
        return list(tr.throws)

    def request_state(self, text: str) -> list[SyncBeat]:
        """Fly the shortest path to a sync state, then a shortest loop through it."""
        mask, _ = parse_sync_state(text)
        if mask.bit_count() != self.balls or mask.bit_length() > 2 * self.width:
            raise SiteswapError(f"state {text} does not hold {self.balls} balls within height {self.max_height}")
        tr = sync_transition(self._state_text(), self._state_text(mask), self.max_height)
        graph = cached_sync_state_graph(self.balls, self.max_height)
        node = sync_state_to_str(mask, self.width)
        loop = min(([node] + nx.shortest_path(graph, n, node) for n in graph.successors(node)), key=len)
        self._pending = deque(tr.throws)
        self._then = _cycle(tuple(graph.edges[a, b]["beat"] for a, b in zip(loop, loop[1:])), 0)
        self.target = self._state_text(mask)
        return list(tr.throws)

    def request_walk(self, seed: int) -> None:
        """A seeded random walk from the current state (each throw pair uniform among the allowed)."""
        self._pending.clear()
        self._then = random_sync_throws(self.balls, self.max_height, seed, start=self._state_text())
        self.target = f"random sync walk (seed {seed})"

    def request_sequence(self, patterns: list[str], beats_each: int) -> None:
        """Visit the patterns in turn, each for at least `beats_each` beats (whole periods), forever."""
        parsed = [self._parse(p) for p in patterns]
        self._pending.clear()
        self._then = self._sequence(parsed, -(-beats_each // 2))
        self.target = " -> ".join(map(str, parsed))

    def _sequence(self, parsed: list[SyncSiteswap], pairs_each: int) -> Iterator[SyncBeat]:
        i = 0
        while True:
            pattern = parsed[i % len(parsed)]
            mask = self.state  # _then only runs once the pending throw pairs are used up
            tr = sync_transition(self._state_text(mask), pattern, self.max_height)
            yield from tr.throws
            loop = self._loop_from(pattern, self._mask_after(mask, tr.throws))
            period = len(pattern.loop_beats)
            for _ in range(-(-pairs_each // period) * period):
                yield next(loop)
            i += 1

    def next_throw(self) -> RobotThrow:
        """The next slot's throw: a new pair's right throw, or the left throw of the pair handed out."""
        if self.handed_out % 2:
            out, self._left = self._left, None
        else:
            beat = self._pending.popleft() if self._pending else next(self._then)
            nxt = sync_throw_from(self.state, beat)
            if nxt is None:  # a bug in a generator, never user input
                raise RuntimeError(f"throw pair {beats_to_str([beat])} is not allowed from state {self._state_text()}")
            self.state = nxt
            out, self._left = pair_slots(beat)
        self.handed_out += 1
        return out  # type: ignore[return-value]

    def fast_forward(self, throws: int) -> None:
        """Hand out throws until `throws` were handed out (a resumed run rebuilds its stream so)."""
        while self.handed_out < throws:
            self.next_throw()
