"""What a juggling session reports and tracks per ball: events for pollers, drops, and each ball's current flight."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SimEvent:
    kind: str  # "throw" | "catch" | "drop"
    time: float
    beat: int
    hand: str
    ball: int | None
    throw: int | None
    reason: str | None = None


@dataclass
class Drop:
    time: float
    beat: int
    ball: int
    throw: int  # the height of the throw that failed to arrive
    thrown_beat: int
    hand: str  # the hand that should have caught it
    reason: str
    kind: str = "drop"  # "drop" (a ball's), "planning" (no plan for a cycle) or "physics" (diverged)


@dataclass
class Flight:
    """A ball's current throw: from slot `thrown` to slot `due` (touchdown one dwell earlier; a slot is a
    beat in vanilla, sim/timeline.py)."""

    ball: int
    throw: int | str   # a robot throw: a vanilla height, or a sync crossing even "4x"
    thrown: int
    due: int
    seen_in_hand: bool = False
    closest: float = float("inf")
    last_rel: np.ndarray | None = None  # ball minus catching-hand position at the previous check
    hit: tuple[float, str] | None = None  # first arm/funnel contact in mid-flight: (time, side)
    left_hand: bool = False  # seen out of its thrower's funnel, touching no arm (it flew)


__all__ = ["SimEvent", "Drop", "Flight"]
