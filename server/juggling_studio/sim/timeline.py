"""When each hand throws, and where a throw lands: the one place the simulation asks, for either notation.

The simulation numbers a hand's takeoffs by **slots**: the right hand's are the even slots, the left hand's the
odd ones, and a hand's next takeoff is two slots on (so `siteswap.timing.hand_of_beat` names the hand of a
slot in both notations). In vanilla a slot is a beat: slot k at k * 0.24 s, and a throw a lands a slots on.
In sync both hands throw at once: slots 2i (right) and 2i + 1 (left) are both at beat 2i, t = 2i * 0.24 s, so
the left hand throws half a cycle earlier than in vanilla; a throw lands in the hand its `x` says (not its
parity) at beat 2i + height, i.e. at that beat's slot of the catching hand. Either way the siteswap state of
the stream is a set of slots, so the simulation's bookkeeping (due balls, flights, committed throws) is the
vanilla one; what differs is asked here.
"""

from __future__ import annotations

from juggling_studio.robot.switches import catching_side
from juggling_studio.siteswap.throws import RobotThrow, throw_height
from juggling_studio.siteswap.timing import Timing, hand_of_beat


class VanillaTimeline:
    """The hands alternate: slot k is beat k, thrown by the right hand on even beats, the left on odd."""

    sync = False

    def __init__(self, timing: Timing, steps_per_beat: int) -> None:
        self.timing, self.spb = timing, steps_per_beat

    def time(self, slot: int) -> float:
        return self.timing.time_of_beat(slot)

    def step(self, slot: int) -> int:
        """The physics step of a slot's takeoff."""
        return slot * self.spb

    def lands(self, slot: int, throw: RobotThrow) -> int:
        """The slot at which a ball thrown at `slot` is thrown again."""
        return slot + throw

    def slots_at(self, slot: int) -> list[int]:
        """The slots whose takeoffs are at the same instant as `slot` (the first of them)."""
        return [slot]

    def first_slot(self, slot: int) -> int:
        """The first slot of `slot`'s instant."""
        return slot

    def launch_slots(self, slot: int) -> list[int]:
        """The slots whose balls have their launch measured at `slot`'s takeoff: thrown one beat before."""
        return [slot - 1]

    def sync_at(self, slot: int) -> bool:
        """Whether the left hand throws with the right (sync) around `slot`."""
        return self.sync

    def is_hole(self, slot: int) -> bool:
        """A slot without a takeoff (only a switch from vanilla to sync makes one, BetweenTimeline)."""
        return False

    def next_takeoff(self, slot: int) -> int:
        """The slot of the same hand's next takeoff: its cycle ends there."""
        return slot + 2

    def touchdown_time(self, thrown: int, due: int, throw: RobotThrow) -> float:
        """When a ball thrown at slot `thrown`, due at slot `due`, reaches its catching hand: one dwell
        before its next takeoff."""
        return self.time(due) - self.timing.dwell


class SyncTimeline(VanillaTimeline):
    """Both hands throw at once: slots 2i (right) and 2i + 1 (left) at beat 2i."""

    sync = True

    def time(self, slot: int) -> float:
        return self.timing.time_of_beat(slot - slot % 2)

    def step(self, slot: int) -> int:
        return (slot - slot % 2) * self.spb

    def lands(self, slot: int, throw: RobotThrow) -> int:
        beat = slot - slot % 2 + throw_height(throw)
        return beat + (catching_side(hand_of_beat(slot), throw) == "left")

    def slots_at(self, slot: int) -> list[int]:
        return [slot, slot + 1]

    def first_slot(self, slot: int) -> int:
        return slot - slot % 2

    def launch_slots(self, slot: int) -> list[int]:
        """Thrown at the previous instant, a cycle (0.48 s) earlier: no takeoff lies between."""
        return [slot - 2, slot - 1] if slot % 2 == 0 else []


class BetweenTimeline(VanillaTimeline):
    """Vanilla and sync in one session: at each switch the left hand's phase moves by half a cycle.

    The right hand keeps slot k at beat k. The left hand's slot k is at beat k in vanilla and at beat k - 1 in
    sync (with the right hand's slot k - 1, as in SyncTimeline). `switches` (shared with the stream that
    decides them, sim/between.py) are the left hand's last slots before each switch, ascending; the first
    notation is `sync_first`. Each switch gives one left-hand cycle of 0.72 s (a vacant 0.24 s, then the ball
    it caught held 0.48 s): vanilla to sync, the left slot after the switch slot would be at the switch's beat
    + 1 (a 0.24 s cycle), so it is a **hole** (no takeoff) and the hand's next takeoff is two slots later;
    sync to vanilla, the next left slot is at the switch's beat + 3. A ball lands at the catching hand's
    first takeoff at or after its nominal beat (thrown beat + height): one beat later for the held ball.
    """

    def __init__(self, timing: Timing, steps_per_beat: int, sync_first: bool, switches: list[int]) -> None:
        super().__init__(timing, steps_per_beat)
        self.sync, self.switches = sync_first, switches

    def sync_at(self, slot: int) -> bool:
        return self.sync ^ (sum(1 for s in self.switches if s < slot) % 2 == 1)

    def is_hole(self, slot: int) -> bool:
        return slot % 2 == 1 and slot - 2 in self.switches and self.sync_at(slot)

    def beat_of(self, slot: int) -> int:
        """The beat of a slot's takeoff (a hole's: where the sync left slot would be)."""
        return slot - (slot % 2 == 1 and self.sync_at(slot))

    def time(self, slot: int) -> float:
        return self.timing.time_of_beat(self.beat_of(slot))

    def step(self, slot: int) -> int:
        return self.beat_of(slot) * self.spb

    def lands(self, slot: int, throw: RobotThrow) -> int:
        nominal = self.beat_of(slot) + throw_height(throw)
        if catching_side(hand_of_beat(slot), throw) == "right":
            if nominal % 2:
                raise ValueError(f"a {throw} from slot {slot} would reach the right hand at odd beat {nominal}")
            return nominal
        j = nominal - 3 | 1   # the first odd slot that can be at or after the nominal beat
        while self.beat_of(j) < nominal or self.is_hole(j):
            j += 2
        if self.beat_of(j) - nominal > 1:   # a stream's bug, never user input
            raise ValueError(f"a {throw} from slot {slot} would be held {self.beat_of(j) - nominal} beats")
        return j

    def slots_at(self, slot: int) -> list[int]:
        return [slot, slot + 1] if slot % 2 == 0 and self.beat_of(slot + 1) == slot else [slot]

    def first_slot(self, slot: int) -> int:
        return slot - 1 if slot % 2 == 1 and self.beat_of(slot) == slot - 1 else slot

    def launch_slots(self, slot: int) -> list[int]:
        """The previous instant's slots (a beat ago in vanilla, a cycle in sync), for an instant's first slot."""
        if self.first_slot(slot) != slot:
            return []
        before = self.first_slot(slot - 1)
        return [s for s in self.slots_at(before) if not self.is_hole(s)]

    def next_takeoff(self, slot: int) -> int:
        return slot + 4 if self.is_hole(slot + 2) else slot + 2

    def touchdown_time(self, thrown: int, due: int, throw: RobotThrow) -> float:
        """One dwell before the nominal beat: a held ball's touchdown is not its due slot's dwell before."""
        return self.timing.time_of_beat(self.beat_of(thrown) + throw_height(throw)) - self.timing.dwell


def timeline_for(sync: bool, timing: Timing, steps_per_beat: int) -> VanillaTimeline:
    return (SyncTimeline if sync else VanillaTimeline)(timing, steps_per_beat)
