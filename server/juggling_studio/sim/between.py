"""Back and forth between a vanilla and a sync pattern (issue 13 item 3): one session whose left hand moves its
phase by half a cycle at each switch.

The stream hands out one throw per slot (sim/timeline.py's `BetweenTimeline`: right hand even slots, left odd;
the left hand's slots are a beat earlier in sync). It juggles the first pattern for `beats_each` beats (whole
periods), flies the shortest transition to the ground state, switches, flies the shortest transition into the
other pattern, and so on, forever. A switch is the left hand's last throw of one notation:

- **vanilla to sync**, at a left slot L (beat L, odd) from the vanilla ground state: the left hand's next
  takeoff is at beat L + 3, with the right hand (the slot in between is a hole). The ball due at beat L + 2 is
  caught then and **held** to L + 3: that left cycle lasts 0.72 s (vacant 0.24 s, dwell 0.48 s). The throw
  at L lands on an even beat: an odd height into the right hand (vanilla 3, 5...) or a **straight odd** back
  into the left ("5s").
- **sync to vanilla**, at the throw pair of beat 2m from the sync ground state: the left hand's next takeoff
  is at beat 2m + 3; the ball due at 2m + 2 is held to 2m + 3 (0.72 s again). The left throw lands on an odd
  beat: a straight odd into the left, or a crossing even into the right ("4x").

Of the throws that land on free slots, the stream takes the one after which the other notation's shortest
transition into its pattern is shortest (then the lowest throw, a vanilla one before a straight odd), and whose
long cycle catches at 0.24 s, as every cycle does (so a straight 3 never ends a run: it would touch down 0.48 s
into the long cycle). For `4 -> (4,4)` that is a 5 and then the right hand's 4x (as short as the design's
straight 5 and 4, with throws the robot already makes), back a straight 5 ("5s"). A ball due to the left hand later than the held one would
touch down at a takeoff: from the ground state that is a fifth ball or more, which is refused; with two balls
no ball is held through the switch (refused too: a 2x could then land 0.48 s into the longer cycle). The switches
are decided LOOKAHEAD slots before they are handed out, so that every landing the juggler asks for is known.
"""

from __future__ import annotations

import functools

from collections import deque
from collections.abc import Iterator

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.notation import Siteswap
from juggling_studio.siteswap.states import ground_state, state_to_str, throw_from
from juggling_studio.siteswap.sync.notation import is_sync_text
from juggling_studio.siteswap.sync.pattern import SyncSiteswap
from juggling_studio.siteswap.sync.states import LEFT_HAND, RIGHT_HAND, SyncBeat, sync_state_to_str, sync_throw_from
from juggling_studio.siteswap.sync.transitions import sync_transition
from juggling_studio.siteswap.throws import (
    CROSSING_EVENS, STRAIGHT_ODDS, RobotThrow, throw_crosses, throw_height, throw_order,
)
from juggling_studio.siteswap.transitions import transition
from juggling_studio.siteswap.timing import Timing
from juggling_studio.sim.schedule import EXCLUDED, MAX_HEIGHT
from juggling_studio.sim.sync_schedule import SYNC_MAX_HEIGHT, pair_slots, right_heavy_ground
from juggling_studio.sim.timeline import BetweenTimeline

LOOKAHEAD = 2 * MAX_HEIGHT + 4   # slots decided before they are handed out (> any flight plus the commit)
MAX_BALLS = 4                    # from the ground state a fifth ball would reach the left hand at a takeoff
MIN_BALLS = 3                    # the ball held through the switch (fewer: none, and a 2x could land late)
VANILLA_SWITCH_THROWS: tuple[RobotThrow, ...] = (3, 5, 7, 9, *STRAIGHT_ODDS)
SYNC_SWITCH_THROWS: tuple[RobotThrow, ...] = (*STRAIGHT_ODDS, *CROSSING_EVENS)
SYNC_RIGHT_THROWS: tuple[RobotThrow, ...] = (2, 4, 6, 8, *CROSSING_EVENS)
_WIDTH = SYNC_MAX_HEIGHT // 2


Due = set[tuple[int, bool]]   # (beat, caught by the left hand) of each ball in flight or in a hand


def _lands_left(throw: RobotThrow, thrower_left: bool) -> bool:
    return thrower_left != throw_crosses(throw)


def _add(due: Due, beat: int, left: bool) -> bool:
    """Put a ball due at (beat, hand); False when that takeoff already has one."""
    if (beat, left) in due:
        return False
    due.add((beat, left))
    return True


def _sync_mask(due: Due, beat: int) -> int | None:
    """Due balls as a sync state at `beat` (even), or None when one is off the sync beats or too high."""
    mask = 0
    for d, left in due:
        j, odd = divmod(d - beat, 2)
        if odd or j < 0 or j >= _WIDTH:
            return None
        mask |= 1 << (2 * j + (LEFT_HAND if left else RIGHT_HAND))
    return mask


def _vanilla_mask(due: Due, slot: int) -> int | None:
    """Due balls as a vanilla state at `slot`, or None when one would reach a hand off its beats."""
    mask = 0
    for d, left in due:
        if d % 2 != left or d < slot or d - slot >= MAX_HEIGHT:
            return None
        mask |= 1 << (d - slot)
    return mask


def vanilla_to_sync(balls: int, switch: int) -> list[tuple[RobotThrow, int]]:
    """The left hand's possible last vanilla throws at odd slot `switch` from the vanilla ground state, each
    with the sync state at beat switch + 1 (the left hand empty at its pair 0: the hole)."""
    due: Due = set()
    for d in range(switch + 1, switch + balls):   # ground: a ball due at each beat switch .. switch + balls - 1
        left = d % 2 == 1
        if left and d > switch + 2:
            return []   # it would touch down at the left hand's first sync takeoff
        _add(due, d + 1 if left else d, left)   # the ball due at L + 2 is held to L + 3
    out = []
    for throw in VANILLA_SWITCH_THROWS:
        after, d, left = set(due), switch + throw_height(throw), _lands_left(throw, True)
        ok = not (left and d == switch + 3) and _add(after, d, left)   # the long cycle catches at 0.24 s only
        mask = _sync_mask(after, switch + 1) if ok else None
        if mask is not None:
            out.append((throw, mask))
    return out


def sync_to_vanilla(mask: int, beat: int) -> list[tuple[RobotThrow, RobotThrow, int]]:
    """The throw pairs (right, left) at `beat` that end the sync run from sync state `mask`, each with the
    vanilla state at slot beat + 2 (the left hand's ball due at beat + 2 held to beat + 3)."""
    due: Due = set()
    for site in range(2, 2 * _WIDTH):   # the balls not thrown at this pair
        if mask >> site & 1:
            left, d = site % 2 == LEFT_HAND, beat + 2 * (site // 2)
            if left and d > beat + 2:
                return []
            _add(due, d + left, left)
    rights = SYNC_RIGHT_THROWS if mask >> RIGHT_HAND & 1 else (0,)
    lefts = SYNC_SWITCH_THROWS if mask >> LEFT_HAND & 1 else (0,)
    out = []
    for r in rights:
        for t in lefts:
            after, ok = set(due), True
            for throw, thrower_left in ((r, False), (t, True)):
                if throw:
                    left = _lands_left(throw, thrower_left)
                    d = beat + throw_height(throw)
                    if left and d == beat + 3:   # it would touch down 0.48 s into the long cycle: not its shape
                        ok = False
                    ok = ok and _add(after, d + (left and d == beat + 2), left)   # a 2x into the left: held
            vanilla = _vanilla_mask(after, beat + 2) if ok else None
            if vanilla is not None:
                out.append((r, t, vanilla))
    return out


def _parse(text: str) -> Siteswap | SyncSiteswap:
    return SyncSiteswap.parse(text) if is_sync_text(text) else Siteswap.parse(text)


def check_between(patterns: list[str]) -> None:
    """Refuse what the stream cannot fly, with the reason (a run's validation calls this)."""
    parsed = [_parse(p) for p in patterns]
    if len({isinstance(p, SyncSiteswap) for p in parsed}) != 2:
        raise SiteswapError("a run between the notations takes a vanilla and a sync pattern")
    balls = {p.balls for p in parsed}
    if len(balls) != 1:
        raise SiteswapError(f"{' and '.join(map(str, parsed))} have {' and '.join(str(p.balls) for p in parsed)} balls: "
                            "a transition between the notations keeps the balls")
    b = balls.pop()
    if not MIN_BALLS <= b <= MAX_BALLS:
        why = ("a ball would reach the left hand at a takeoff" if b > MAX_BALLS else
               "the left hand holds no ball through the switch, and a ball it caught then would land 0.48 s into "
               "its longer cycle (every cycle catches at 0.24 s)")
        raise SiteswapError(f"a switch between vanilla and sync passes through the ground state, and with {b} balls "
                            f"{why}: juggle {MIN_BALLS} to {MAX_BALLS} balls")


class BetweenThrowStream:
    """Throws slot by slot, back and forth between a vanilla and a sync pattern of the same balls."""

    def __init__(self, patterns: list[str], beats_each: int) -> None:
        check_between(patterns)
        self.patterns = [_parse(p) for p in patterns]
        self.balls = self.patterns[0].balls
        self.sync = isinstance(self.patterns[0], SyncSiteswap)   # the start's notation (the juggler's _begin)
        self.max_height = SYNC_MAX_HEIGHT if self.sync else MAX_HEIGHT
        self.width = _WIDTH
        self.beats_each = beats_each
        self.switches: list[int] = []   # the left hand's last slot of each notation run (BetweenTimeline)
        self.target = " -> ".join(map(str, self.patterns))
        self.handed_out = 0
        self._buffer: deque[RobotThrow] = deque()
        self._slots = self._generate()

    @property
    def state(self) -> str:
        """For checkpoints: the stream's position is `handed_out` (a resumed run replays the generator)."""
        return f"{self.handed_out}"

    def next_throw(self) -> RobotThrow:
        while len(self._buffer) < LOOKAHEAD:
            self._buffer.append(next(self._slots))
        self.handed_out += 1
        return self._buffer.popleft()

    def fast_forward(self, throws: int) -> None:
        while self.handed_out < throws:
            self.next_throw()

    def request_pattern(self, text: str) -> list:
        raise SiteswapError("a run between the notations follows its two patterns; start a new run for another")

    request_state = request_pattern

    def timeline(self, timing: Timing, steps_per_beat: int) -> BetweenTimeline:
        """The session's timeline: its switches are the ones this stream decides (the juggler asks for it)."""
        return BetweenTimeline(timing, steps_per_beat, self.sync, self.switches)

    # ---- the generator: one throw per slot, from slot 0 ------------------------------------------
    def _generate(self) -> Iterator[RobotThrow]:
        slot = 0
        vanilla_mask = ground_state(self.balls)
        sync_mask = right_heavy_ground(self.balls)
        i = 0
        while True:
            pattern = self.patterns[i % len(self.patterns)]
            nxt = self.patterns[(i + 1) % len(self.patterns)]
            if isinstance(pattern, SyncSiteswap):
                for throw in self._sync_run(pattern, nxt, sync_mask, slot):
                    yield throw
                    slot += 1
                vanilla_mask = self._vanilla_mask
            else:
                for throw in self._vanilla_run(pattern, nxt, vanilla_mask, slot):
                    yield throw
                    slot += 1
                sync_mask = self._sync_mask
            i += 1

    def _vanilla_run(self, pattern: Siteswap, nxt: SyncSiteswap, mask: int, slot: int) -> Iterator[RobotThrow]:
        """From vanilla state `mask` at `slot`: into the pattern, its loop, to the ground state at a left
        slot, and the switch throw (whose sync state is left in `_sync_mask`)."""
        text = lambda m: f"[{state_to_str(m, MAX_HEIGHT)}]"   # noqa: E731
        tr = list(transition(text(mask), pattern, MAX_HEIGHT, EXCLUDED).throws)
        start = pattern.state_masks.index(self._vanilla_after(mask, tr))
        period = len(pattern.loop_throws)
        throws = tr + [pattern.loop_throws[(start + j) % period] for j in range(-(-self.beats_each // period) * period)]
        throws += transition(text(self._vanilla_after(mask, throws)), text(ground_state(self.balls)),
                             MAX_HEIGHT, EXCLUDED).throws
        if (slot + len(throws)) % 2 == 0:   # the switch is the left hand's: one more ground throw (the b-cascade's)
            throws.append(self.balls)
        yield from throws
        slot += len(throws)
        options = vanilla_to_sync(self.balls, slot)
        best = min(options, key=lambda o: (len(sync_transition(self._sync_text(o[1]), nxt, SYNC_MAX_HEIGHT).throws),
                                           throw_order(o[0])))
        self.switches.append(slot)
        self._sync_mask = best[1]
        yield best[0]

    @staticmethod
    def _vanilla_after(mask: int, throws: list[int]) -> int:
        return functools.reduce(throw_from, throws, mask)  # type: ignore[arg-type]

    def _sync_run(self, pattern: SyncSiteswap, nxt: Siteswap, mask: int, slot: int) -> Iterator[RobotThrow]:
        """From sync state `mask` at `slot` (even): into the pattern, its loop, to the right-heavy ground
        state, and the switch pair (whose vanilla state is left in `_vanilla_mask`)."""
        tr = list(sync_transition(self._sync_text(mask), pattern, SYNC_MAX_HEIGHT).throws)
        start = pattern.state_masks.index(self._after(mask, tr))
        period = len(pattern.loop_beats)
        pairs_each = -(-self.beats_each // 2)
        pairs = tr + [pattern.loop_beats[(start + j) % period] for j in range(-(-pairs_each // period) * period)]
        ground = self._sync_text(right_heavy_ground(self.balls))
        pairs += sync_transition(self._sync_text(self._after(mask, pairs)), ground, SYNC_MAX_HEIGHT).throws
        for beat in pairs:
            yield from pair_slots(beat)
            mask, slot = self._after(mask, [beat]), slot + 2
        text = lambda m: f"[{state_to_str(m, MAX_HEIGHT)}]"   # noqa: E731
        options = sync_to_vanilla(mask, slot)
        best = min(options, key=lambda o: (len(transition(text(o[2]), nxt, MAX_HEIGHT, EXCLUDED).throws),
                                           throw_order(o[1]), throw_order(o[0])))
        self.switches.append(slot + 1)
        self._vanilla_mask = best[2]
        yield best[0]
        yield best[1]

    @staticmethod
    def _after(mask: int, beats: list[SyncBeat]) -> int:
        return functools.reduce(sync_throw_from, beats, mask)  # type: ignore[arg-type]

    @staticmethod
    def _sync_text(mask: int) -> str:
        return f"[{sync_state_to_str(mask, _WIDTH)}]"


__all__ = ["BetweenThrowStream", "check_between", "vanilla_to_sync", "sync_to_vanilla"]
