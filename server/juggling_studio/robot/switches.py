"""Contact switches of each hand (paper II-A): constant touchdown and takeoff points, eq. (1) velocities,
and a nominal joint configuration per switch (IK) that the optimizer uses as its initial guess.

The points are the sites `{side}_touchdown` / `{side}_takeoff` of `assets/juggler.xml` (the scene is the
single source; `server/juggling_studio/robot/scene.py` generates them). A throw that crosses (an odd vanilla
height, or a sync pattern's crossing even "4x") goes to the other hand's touchdown point, the others return to
the thrower's own.

Crossing evens ("2x".."8x") are released off the takeoff point: the left hand's CROSSING_LIFT above it, the
right hand's as far below, and land at the usual touchdown points. Why: in sync both hands throw at once,
and two equal crossing throws from the mirror-image points meet at y = 0 at the same instant (`(4x,4x)`:
0.23 s after the takeoff, 0.56 m up; closest approach 0.3 mm). Released 2 * CROSSING_LIFT apart in height,
the two parabolas stay 2 * CROSSING_LIFT * (1 - t / T_flight) apart vertically, 100.8 mm where they cross
(for every height 2x-8x), with 26 mm between the 75 mm balls. One rule for every sync pattern and seed, and
none for vanilla throws. Why height, not depth: the arms can turn their funnels towards a flat incoming
2x only in front of the touchdown points; with the planes apart in depth (+-5 cm, takeoff and touchdown)
23 of the left hand's 422 sync cycles (incoming 2x caught 5 cm behind its point) had no plan, with the
releases apart in height all 844 solve from the LQ guess.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import mujoco
import numpy as np
from scipy.optimize import least_squares

from juggling_studio.robot.kinematics import HandKinematics, hand_kinematics
from juggling_studio.robot.model import check_side, load_mujoco
from juggling_studio.siteswap.combinations import VANILLA_ROBOT_THROWS
from juggling_studio.siteswap.throws import (
    CROSSING_EVENS, STRAIGHT_ODDS, RobotThrow, is_crossing_even, throw_crosses, throw_height,
)
from juggling_studio.siteswap.timing import GRAVITY, Timing

ROBOT_THROWS = tuple(sorted(VANILLA_ROBOT_THROWS - {0}))  # vanilla throws with a flight: 2..9, from the siteswap core
FLYING_THROWS = ROBOT_THROWS + CROSSING_EVENS + STRAIGHT_ODDS   # sync's crossing evens, a notation switch's "5s"
AXIS_TOLERANCE_DEG = 15.0   # funnel axis within this of the takeoff velocity (facts.md pitfalls)
CROSSING_LIFT = 0.075      # m: a crossing even's release above (left hand) or below (right) the takeoff point
# Where a crossing even leaves and arrives relative to the switch points, by its thrower (see the docstring)
CROSSING_TAKEOFF_SHIFT = {"left": (0.0, 0.0, CROSSING_LIFT), "right": (0.0, 0.0, -CROSSING_LIFT)}
CROSSING_TOUCHDOWN_SHIFT = {"left": (0.0, 0.0, 0.0), "right": (0.0, 0.0, 0.0)}


def other_side(side: str) -> str:
    return "right" if check_side(side) == "left" else "left"


def catching_side(side: str, throw: RobotThrow) -> str:
    """The hand that catches a `throw` thrown by `side`: odd heights and crossing evens cross, the rest return."""
    return other_side(side) if throw_crosses(throw) else check_side(side)


def crossing_shift(thrower: str, throw: RobotThrow, at: str = "takeoff") -> np.ndarray:
    """How far a throw's takeoff (or touchdown) point lies from the switch points: zero but for crossing evens."""
    if not is_crossing_even(throw):
        return np.zeros(3)
    table = CROSSING_TAKEOFF_SHIFT if at == "takeoff" else CROSSING_TOUCHDOWN_SHIFT
    return np.array(table[check_side(thrower)], dtype=float)


def crossing_geometry_key() -> str:
    """Names the crossing geometry (a library of sync plans is only valid for the geometry it was made for)."""
    import hashlib

    return hashlib.sha256(repr((CROSSING_TAKEOFF_SHIFT, CROSSING_TOUCHDOWN_SHIFT)).encode()).hexdigest()[:8]


@functools.lru_cache(maxsize=4)
def switch_points(side: str) -> tuple[np.ndarray, np.ndarray]:
    """(touchdown, takeoff) world positions of a hand, read from the scene's sites."""
    m = load_mujoco()
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    try:
        td = d.site(f"{check_side(side)}_touchdown").xpos.copy()
        to = d.site(f"{side}_takeoff").xpos.copy()
    except KeyError as exc:
        raise ValueError(f"scene lacks the {side} switch sites: regenerate it with `python -m server.robot.scene`") from exc
    return td, to


def touchdown_pos(side: str, throw: RobotThrow | None = None) -> np.ndarray:
    """Where `side` catches an incoming `throw` (None or any vanilla throw: its touchdown point)."""
    td = switch_points(side)[0].copy()
    return td if throw is None or not is_crossing_even(throw) else td + crossing_shift(thrower_side(side, throw), throw, "touchdown")


def takeoff_pos(side: str, throw: RobotThrow | None = None) -> np.ndarray:
    """Where `side` releases a `throw` (None or any vanilla throw: its takeoff point)."""
    to = switch_points(side)[1].copy()
    return to if throw is None or not is_crossing_even(throw) else to + crossing_shift(side, throw)


def takeoff_velocity(side: str, throw: RobotThrow, timing: Timing = Timing()) -> np.ndarray:
    """Eq. (1) for a `throw` leaving `side`'s takeoff point for the catching hand's touchdown point."""
    catcher = catching_side(side, throw)
    return timing.takeoff_velocity(throw_height(throw), takeoff_pos(side, throw), touchdown_pos(catcher, throw))


def touchdown_velocity(side: str, throw: RobotThrow, timing: Timing = Timing()) -> np.ndarray:
    """Ball velocity when a `throw` thrown by `side` reaches the catching hand: v_TO + g T_flight."""
    return takeoff_velocity(side, throw, timing) + GRAVITY * timing.flight_time(throw_height(throw))


def thrower_side(side: str, throw: RobotThrow) -> str:
    """The hand that threw an incoming `throw` now caught by `side` (the same crossing rule)."""
    return catching_side(side, throw)


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = float(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


@dataclass(frozen=True)
class IkSolution:
    q: np.ndarray
    position_error: float     # m
    axis_angle_deg: float     # angle between the funnel axis and the requested direction
    limit_margin: float       # rad, smallest distance to a joint limit (negative: outside)

    @property
    def ok(self) -> bool:
        return self.position_error < 1e-6 and self.limit_margin > 0


def nominal_posture(side: str) -> np.ndarray:
    """Elbow-up posture with the hand in front of its shoulder near the switch points: the IK's first seed."""
    check_side(side)
    return np.array([0.0, 1.0, 0.0, 1.45])


@functools.lru_cache(maxsize=8)
def _ik_function(hk: HandKinematics) -> ca.Function:
    """(q, position, axis) -> (residual, Jacobian) in one call: the least-squares loop is call-bound."""
    q, p, a = ca.SX.sym("q", 4), ca.SX.sym("p", 3), ca.SX.sym("a", 3)
    x, e = hk.fk(q)
    mid, half = 0.5 * (hk.q_min + hk.q_max), 0.5 * (hk.q_max - hk.q_min)
    r = ca.vertcat(1e3 * (x - p), e - a, 1e-3 * (q - mid) / half)
    return ca.Function("ik", [q, p, a], [r, ca.jacobian(r, q)])


def _polish_position(hk: HandKinematics, q: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Minimum-norm Newton steps on the position alone: the weighted fit leaves ~1e-6 m, this 1e-12."""
    q = q.copy()
    for _ in range(8):
        err = hk.position(q) - position
        if np.linalg.norm(err) < 1e-13:
            break
        q = q - np.linalg.pinv(np.array(hk.jac(q)[0])) @ err
    return q


def solve_ik(hk: HandKinematics, position: np.ndarray, axis: np.ndarray,
             seeds: list[np.ndarray] | None = None, min_margin: float = 0.2) -> IkSolution:
    """Hand at `position` exactly, funnel axis as close to `axis` as the 4 DoF allow.

    A weak pull to the centre of the joint ranges picks, among the one-parameter family of postures
    that reach the point (the elbow's circle), the one with margin. Seeds are tried in order (the
    given ones, then the nominal posture, then three random perturbations of it); the first solution
    that is exact, inside the ranges by `min_margin` and within 0.01 deg of the previous best wins early.
    """
    position = np.asarray(position, dtype=float)
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    fun = _ik_function(hk)
    lo, hi = hk.q_min + 1e-9, hk.q_max - 1e-9
    nominal = nominal_posture(hk.side)
    seeds = list(seeds or []) + [nominal] + [
        np.clip(nominal + d, lo, hi) for d in np.random.default_rng(0).normal(0, 0.6, (3, 4))]
    best = None
    for q0 in seeds:
        r = least_squares(lambda q: np.array(fun(q, position, axis)[0]).ravel(), np.clip(q0, lo, hi),
                          jac=lambda q: np.array(fun(q, position, axis)[1]), bounds=(hk.q_min, hk.q_max),
                          xtol=1e-12, ftol=1e-12, gtol=1e-12)
        q = _polish_position(hk, r.x, position)
        x, e = hk.fk(q)
        sol = IkSolution(q, float(np.linalg.norm(np.array(x).ravel() - position)),
                         angle_deg(np.array(e).ravel(), axis),
                         float(np.min(np.minimum(q - hk.q_min, hk.q_max - q))))
        key = (sol.position_error > 1e-6, sol.axis_angle_deg - 10 * sol.limit_margin)
        if best is not None and sol.ok and sol.limit_margin > min_margin and best[1].ok \
                and abs(sol.axis_angle_deg - best[1].axis_angle_deg) < 0.01:
            return sol if key < best[0] else best[1]
        if best is None or key < best[0]:
            best = (key, sol)
    return best[1]


@functools.lru_cache(maxsize=64)
def _takeoff_ik(side: str, throw: RobotThrow) -> IkSolution:
    return solve_ik(hand_kinematics(side), takeoff_pos(side, throw), takeoff_velocity(side, throw))


@functools.lru_cache(maxsize=64)
def _touchdown_ik(side: str, throw: RobotThrow | None) -> IkSolution:
    """Funnel axis pointing back along the incoming ball (vertical for no ball)."""
    axis = np.array([0.0, 0.0, 1.0]) if throw is None else -touchdown_velocity(thrower_side(side, throw), throw)
    return solve_ik(hand_kinematics(side), touchdown_pos(side, throw), axis)


def takeoff_configuration(side: str, throw: RobotThrow) -> IkSolution:
    """Nominal joints at the takeoff of `throw` (axis along the takeoff velocity as far as reachable)."""
    if throw not in FLYING_THROWS:
        raise ValueError(f"no takeoff for a {throw}-throw: the robot throws {FLYING_THROWS}")
    return _takeoff_ik(check_side(side), throw)


def touchdown_configuration(side: str, throw: RobotThrow | None = None) -> IkSolution:
    """Nominal joints at the touchdown of an incoming `throw` (None: an empty catch, axis vertical)."""
    if throw is not None and throw not in FLYING_THROWS:
        raise ValueError(f"no touchdown for a {throw}-throw: the robot throws {FLYING_THROWS}")
    return _touchdown_ik(check_side(side), throw)
