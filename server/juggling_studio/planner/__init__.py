"""The catch-and-throw trajectory optimizer (paper II-B to II-D): one hand cycle, takeoff to takeoff.

Contract (the sim and viewer code against this; keep it stable):

- `BallArc(t, p, v)`: a ballistic ball, at position p with velocity v at time t. Times are measured from
  the start of the cycle being planned, i.e. from the takeoff just done.
- `CycleRequest(side, q0, qd0, qdd0, prev_throw, next_throw, incoming, others, preset, disabled)`:
  the measured joint state at the takeoff, the throw just done (`prev_throw`), the throw that closes
  this cycle (`next_throw`), the ball this hand catches in this cycle (`incoming`, None iff
  next_throw == 0), and the other balls in flight (`others`, for premature-contact avoidance (9); the
  ball just released may be among them, it is handled). Timing: 24 steps of 0.02 s from the takeoff
  (t = 0) to the next takeoff (t = 0.48 s); the catch is at the nominal touchdown t = 0.24 s, at the
  point where the ballistic `incoming` ball is at that time (a fixed catch time keeps the problem's
  structure fixed, so one compiled solver serves every cycle).
- `plan_cycle(request) -> Plan`, or `Planner(side).plan(request)` (one per hand: it holds the compiled
  solver and the warm-start library).
- `Plan`: success, status, iterations, solve_ms, cost, max_violation; t (25,), q/qd/qdd (25, 4),
  jerk (24, 4); `sample(t)`, `sample_many(ts)` (exact for piecewise-constant jerk); hand x, xd, xdd,
  e_h (25, 3) at the knots; `constraints`: `ConstraintRecord`s (name, equation label, active steps,
  margin per active step, positive = satisfied, equality margins are -|residual|).
  Catch plans also carry `approach`: the solver's check between the knots (smallest depth of the ball
  above the seat, closing speed) and whether the plan was repaired without pre-touchdown (8).
- Constraints are named objects (`juggling_studio.planner.constraints.CONSTRAINTS`); presets (`PRESETS`) switch
  them by name, `disabled` removes more names.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SIDES = ("left", "right")


@dataclass(frozen=True)
class BallArc:
    """A ballistic ball: position p and velocity v (world frame, m and m/s) at time t (s, cycle time)."""

    t: float
    p: np.ndarray
    v: np.ndarray

    def at(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity at cycle time(s) t (zero air drag, as the planner assumes)."""
        from juggling_studio.planner.timing import ballistic

        return ballistic(np.asarray(self.p, float), np.asarray(self.v, float), self.t, t)


@dataclass
class CycleRequest:
    """One hand cycle to plan, from the takeoff just done (t = 0) to the next takeoff (t = 0.48 s)."""

    side: str
    q0: np.ndarray
    qd0: np.ndarray
    qdd0: np.ndarray
    prev_throw: int
    next_throw: int
    incoming: BallArc | None
    others: list[BallArc] = field(default_factory=list)
    preset: str = "full"
    disabled: frozenset[str] = frozenset()
    incoming_throw: int | None = None   # optional: else inferred from the incoming arc's fall speed
    # optional: the takeoff of next_throw as placed (planner/avoidance.py), its point p and velocity v at
    # t = 0.48 s; None: the hand's nominal takeoff point and eq. (1) velocity
    takeoff: BallArc | None = None


from juggling_studio.planner.constraints import CONSTRAINTS, PRESETS, constraint_names  # noqa: E402
from juggling_studio.planner.plan import ConstraintRecord, Plan  # noqa: E402
from juggling_studio.planner.solver import Planner, PlanningError, plan_cycle  # noqa: E402

__all__ = [
    "BallArc", "CycleRequest", "Plan", "ConstraintRecord", "Planner", "PlanningError", "plan_cycle",
    "CONSTRAINTS", "PRESETS", "constraint_names", "SIDES",
]
