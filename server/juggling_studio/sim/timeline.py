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


def timeline_for(sync: bool, timing: Timing, steps_per_beat: int) -> VanillaTimeline:
    return (SyncTimeline if sync else VanillaTimeline)(timing, steps_per_beat)
