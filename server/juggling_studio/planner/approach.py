"""The approach check and its repair: does the planned incoming ball pass the seat between the knots before the
touchdown, and if so, is the cycle solved again without pre-touchdown (8)? Used by `Planner.plan` on every catch
plan; `between_knots.py` checks the other balls and the released one the same way."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner.plan import Plan
from juggling_studio.planner.timing import T_TD

# The approach check: the incoming ball's depth above the seat and the closing speed, sampled every
# 2 ms over (7')'s window. Rows act at the knots only (20 ms apart; a 9-ball falls 19 cm in that time),
# and some catch optima let the planned ball pass the seat between knots 10 and 12 and meet the hand
# again at the touchdown, velocity matched: in the sim such a ball lands early and bounces out
# (docs/simulation.md).
APPROACH_TIMES = np.arange(T_TD - 0.04, T_TD - 1e-9, 0.002)
# The repair of such a plan: solve the cycle again without pre-touchdown (8). With (8) the hand has to
# move along the ball's path at knots 10 and 11; where the funnel cannot also turn within (7')'s 10 deg
# of the ball's direction, the optimum escapes (7') by matching the ball's velocity (the cone's condition
# is void at zero relative speed), and that is the plan whose ball passes the seat. Without (8) the two
# recorded walk requests solve with 3.9-7.6 m/s closing speed and the ball above the seat (docs/planner.md).
# The paper keeps (8) "as long as the hand is roughly directed toward the ball": this is where it is not.
# Not in `baseline` and `baseline-paper` ([1]'s planner as it is), nor in `no-repair` (full without it).
REPAIR_DROPS = frozenset({"pre-touchdown"})
REPAIRED_PRESETS = frozenset({"full", "full+avoid", "no-rollout", "no-premature-contact", "no-takeoff-axis", "no-touchdown-axis"})


def kinematics(hand: Any) -> ca.Function:
    """The hand's kinematics mapped over the check's sample times (built once per planner)."""
    return hand.kinematics.map(len(APPROACH_TIMES))


def check(planner: Any, plan: Plan, incoming: BallArc) -> dict:
    """Depth of the incoming ball above the seat (m) and closing speed along the axis (m/s), their
    minima over (7')'s window sampled every 2 ms: a negative depth means the planned ball passes
    the seat before the touchdown."""
    q, qd, qdd = plan.sample_many(APPROACH_TIMES)
    x, xd, xdd, e = (np.asarray(o, float).T for o in planner._fk_approach(q.T, qd.T, qdd.T))
    b, bd = incoming.at(APPROACH_TIMES)
    depth = np.einsum("ij,ij->i", e, b - x)
    closing = np.einsum("ij,ij->i", e, xd - bd)
    return {"depth": float(depth.min()), "closing": float(closing.min()),
            "peak_acceleration": float(np.linalg.norm(xdd, axis=1).max())}


def check_and_repair(planner: Any, req: CycleRequest, plan: Plan, solution: Any, enforced: frozenset) -> Plan:
    """Check a converged catch plan (sets `plan.approach`); in the repaired presets a plan whose ball passes the
    seat is solved again without REPAIR_DROPS (`solution`: the first plan's, the repair's first warm start)."""
    plan.approach = check(planner, plan, req.incoming)
    if plan.approach["depth"] < 0.0 and req.preset in REPAIRED_PRESETS and REPAIR_DROPS <= enforced:
        return repair(planner, req, plan, solution)
    return plan


def repair(planner: Any, req: CycleRequest, first: Plan, solution: Any) -> Plan:
    """Solve again without REPAIR_DROPS; keep whichever plan keeps the ball higher above the seat. The first
    plan's solution is the SQP's first warm start: the same start and ball, fewer rows (a few iterations,
    where the chain from the library's start took up to ~400 ms of fallbacks in walks)."""
    fixed = planner.plan(replace(req, disabled=frozenset(req.disabled) | REPAIR_DROPS), hint=solution)
    first.approach["repaired"] = False
    if not fixed.success or fixed.approach["depth"] <= first.approach["depth"]:
        return first
    fixed.solve_ms += first.solve_ms
    fixed.solve_cpu_ms += first.solve_cpu_ms
    fixed.attempts += first.attempts
    fixed.approach = {**fixed.approach, "repaired": True, "first": first.approach}
    return fixed
