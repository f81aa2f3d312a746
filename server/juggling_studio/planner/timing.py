"""The fixed time grid of one hand cycle (paper II-B, III-A): takeoff at knot 0, touchdown at knot 12,
the next takeoff at knot 24, 0.02 s apart. Every constraint window is a set of these knots."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from juggling_studio.siteswap.combinations import VANILLA_ROBOT_THROWS
from juggling_studio.siteswap.throws import CROSSING_EVENS, STRAIGHT_ODDS
from juggling_studio.siteswap.timing import GRAVITY, Timing

THROW_HEIGHTS = tuple(sorted(VANILLA_ROBOT_THROWS))   # 0, 2..9: what a planned vanilla cycle can end with
ALL_THROWS = THROW_HEIGHTS + CROSSING_EVENS + STRAIGHT_ODDS   # and sync patterns' crossing evens ("4x"), the
# straight odds of a switch between the notations ("5s", sim/between.py)
_TIMING = Timing()
T_CYCLE = _TIMING.t_cycle    # one hand cycle: takeoff to takeoff (0.48 s)
BEAT = _TIMING.beat
DWELL_RATIO = _TIMING.dwell_ratio
N_STEPS = 24             # piecewise-constant jerk steps
H = T_CYCLE / N_STEPS    # 0.02 s
K_TD = round(N_STEPS * (1.0 - DWELL_RATIO))  # nominal touchdown knot (t = 0.24 s)
T_TD = K_TD * H
K_TO = N_STEPS           # the next takeoff closes the cycle
KNOT_TIMES = np.arange(N_STEPS + 1) * H

# Activation windows, in knots (paper Fig. 3). The pre-touchdown window is 2 steps, as in the group's
# earlier cascade planner (facts.md). The post-takeoff window is 3 steps (choice, measured): with 2 the
# hand was free to swerve sideways from t = 0.04 s with the released ball still 40-50 mm up the funnel
# axis, and in a random walk the rim knocked a 5-ball 65 ms after its takeoff (it landed 1.74 m off:
# seed 1, beat 22); with 4 steps the 9 cascade dropped after 38 catches (docs/planner.md).
POST_TAKEOFF_KNOTS = (1, 2, 3)                    # (t_TO, t_TO + 0.06]
PRE_TOUCHDOWN_KNOTS = (K_TD - 2, K_TD - 1)        # [t_TD - 0.04, t_TD)
# The approach-axis form of (7) adds the touchdown knot itself: the relative velocity is continuous, so
# a condition on [t_TD - 0.04, t_TD) holds at t_TD too, and t_TD is where the ball meets the rim.
TOUCHDOWN_AXIS_KNOTS = (K_TD - 2, K_TD - 1, K_TD)  # [t_TD - 0.04, t_TD]
VACANT_KNOTS = tuple(range(1, K_TD))              # (t_TO, t_TD): knot 0 is given, knot 12 is the catch
DWELL_KNOTS = tuple(range(K_TD, K_TO))            # [t_TD, t_TO): at t_TO the hand accelerates at g


@dataclass(frozen=True)
class Grid:
    """A cycle's knot grid: takeoff at knot 0, touchdown at `k_td`, the next takeoff at `n_steps`, H apart.
    The default is the 0.48 s cycle above (its windows are the module's constants); the 0.72 s cycle of a
    switch between the notations (sim/between.py) is 36 steps: vacant time as usual, the ball held 0.48 s."""

    n_steps: int = N_STEPS

    @property
    def k_td(self) -> int:   # every cycle catches 0.24 s in: the vacant windows above hold on every grid
        return K_TD

    @property
    def k_to(self) -> int:
        return self.n_steps

    @property
    def duration(self) -> float:
        return T_CYCLE if self.n_steps == N_STEPS else self.n_steps * H

    @property
    def knot_times(self) -> np.ndarray:
        return KNOT_TIMES if self.n_steps == N_STEPS else np.arange(self.n_steps + 1) * H

    @property
    def dwell_knots(self) -> tuple[int, ...]:
        return tuple(range(self.k_td, self.k_to))

    @property
    def all_knots(self) -> tuple[int, ...]:
        return tuple(range(1, self.n_steps + 1))

    @property
    def is_default(self) -> bool:
        return self == DEFAULT_GRID


DEFAULT_GRID = Grid()
LONG_GRID = Grid(n_steps=36)   # 0.72 s: a switch's left-hand cycle (touchdown at 0.24 s, held 0.48 s)
assert abs(LONG_GRID.duration - 1.5 * T_CYCLE) < 1e-12


def ballistic(p: np.ndarray, v: np.ndarray, t0: float, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Position and velocity at time(s) t of a ball that is at p with velocity v at time t0."""
    dt = np.asarray(t, dtype=float) - t0
    dt_ = dt[..., None]
    return p + v * dt_ + 0.5 * GRAVITY * dt_**2, v + GRAVITY * dt_
