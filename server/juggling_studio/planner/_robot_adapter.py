"""Builds the planner's HandModel from `juggling_studio.robot` (kinematics, ranges, contact switches, IK)."""

from __future__ import annotations

import functools
from typing import Callable

import casadi as ca
import numpy as np

from juggling_studio.planner.hand import HandModel
from juggling_studio.planner.timing import ALL_THROWS as THROWS
from juggling_studio.siteswap.throws import RobotThrow, throw_height
Points = tuple[tuple[float, ...], tuple[float, ...]]   # (touchdown, takeoff) of one hand


def hand_model(side: str, points: tuple[tuple[str, Points], ...] | None = None) -> HandModel:
    """The hand of the scene; `points` ((side, (touchdown, takeoff)), ...) overrides the switch points
    of both hands (a what-if layout; eq. (1) and the IK follow)."""
    return _hand_model(side, points)


@functools.lru_cache(maxsize=8)
def _hand_model(side: str, points) -> HandModel:
    from juggling_studio.robot import switches as sw
    from juggling_studio.robot.kinematics import hand_kinematics
    from juggling_studio.siteswap.timing import Timing

    hk = hand_kinematics(side)
    q_sym = [ca.SX.sym(n, 4) for n in ("q", "qd", "qdd")]
    out = hk.fk_full(*q_sym)
    kin = ca.Function(f"{side}_hand", q_sym, list(out[:4]), ["q", "qd", "qdd"], ["x", "xd", "xdd", "e_h"])
    if points is None:
        td = {s: sw.touchdown_pos(s) for s in ("left", "right")}
        to = {s: sw.takeoff_pos(s) for s in ("left", "right")}
    else:
        pts = dict(points)
        td = {s: np.asarray(pts[s][0], float) for s in pts}
        to = {s: np.asarray(pts[s][1], float) for s in pts}
    timing = Timing()

    def to_point(s: str, a: RobotThrow) -> np.ndarray:
        """Takeoff point of `a` from hand s (a crossing even's is shifted: robot/switches.py)."""
        return to[s] + sw.crossing_shift(s, a) if a in sw.CROSSING_EVENS else to[s]

    def td_point(s: str, a: RobotThrow) -> np.ndarray:
        """Touchdown point of an incoming `a` caught by hand s."""
        return td[s] + sw.crossing_shift(sw.thrower_side(s, a), a, "touchdown") if a in sw.CROSSING_EVENS else td[s]

    def v_takeoff(s: str, a: RobotThrow) -> np.ndarray:
        return timing.takeoff_velocity(throw_height(a), to_point(s, a), td_point(sw.catching_side(s, a), a))

    v_to = {a: v_takeoff(side, a) if a else np.zeros(3) for a in THROWS}

    def takeoff_pose(a: RobotThrow) -> np.ndarray:
        return sw.solve_ik(hk, to_point(side, a), v_to[a] if a else np.array([0.0, 0.0, 1.0])).q

    def touchdown_pose(a: RobotThrow) -> np.ndarray:
        thrower = sw.thrower_side(side, a) if a else side
        axis = (-(v_takeoff(thrower, a) + sw.GRAVITY * timing.flight_time(throw_height(a))) if a
                else np.array([0, 0, 1.0]))
        return sw.solve_ik(hk, td_point(side, a), axis).q

    def pose_at(point: np.ndarray, axis: np.ndarray, seed: np.ndarray) -> np.ndarray:
        return sw.solve_ik(hk, point, axis, seeds=[seed]).q

    return HandModel(side, kin, hk.q_min.copy(), hk.q_max.copy(), td[side], to[side],
                     lambda a: v_to[a].copy(), _PerThrow(touchdown_pose), _PerThrow(takeoff_pose),
                     lambda a: to_point(side, a), lambda a: td_point(side, a), pose_at)


class _PerThrow(dict):
    """Throw -> IK posture, solved on first use: all 18 of a hand cost seconds at start-up, and a
    cascade needs two of them (the studio's first juggle waits for them)."""

    def __init__(self, solve: Callable[[RobotThrow], np.ndarray]):
        super().__init__()
        self._solve = solve

    def __missing__(self, throw: RobotThrow) -> np.ndarray:
        if throw not in THROWS:
            raise KeyError(throw)
        self[throw] = q = self._solve(throw)
        return q
