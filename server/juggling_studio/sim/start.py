"""The physical start: arms and balls of a running ground-state pattern, set once at t = 0.

Why a running start: a juggling pattern has balls spread over time, so it cannot start from
rest with every ball at a standstill. At t = 0 the right hand is at the takeoff of beat 0, its
ball moving with the hand; the left hand is at the touchdown of its ball (beat 1's catch, one
dwell before its throw), on a cycle planned from the virtual takeoff at beat -1; every other ball
is on its ballistic arc from the virtual cascade throws of beats < 0. After this nothing writes
a ball's or an arm's state again: physics, torques and contacts do the rest.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np
from scipy.optimize import least_squares

from juggling_studio.sim.scene import Scene
from juggling_studio.siteswap.timing import GRAVITY
# Start guesses for the takeoff IK: forearm up, funnel in front of the shoulder (the robot's
# nominal configurations are close to these; several guesses guard against a bad local minimum).
_GUESSES = (np.array([0.0, 1.8, 0.0, -0.5]), np.array([0.0, 1.2, 0.0, 0.6]), np.array([0.0, 1.5, 0.0, 0.0]))


class ArmKinematics:
    """Hand site kinematics of one arm from MuJoCo, on a private MjData (never the live one)."""

    def __init__(self, scene: Scene, side: str) -> None:
        self.scene, self.side = scene, side
        self.data = mujoco.MjData(scene.model)
        self.qadr = scene.arm_qpos[scene.side_dofs(side)]
        self.dadr = scene.arm_dof[scene.side_dofs(side)]
        self.site = scene.hand_site[side]
        m = scene.model
        self.lo = m.jnt_range[[m.dof_jntid[d] for d in self.dadr], 0]
        self.hi = m.jnt_range[[m.dof_jntid[d] for d in self.dadr], 1]

    def _set(self, q: np.ndarray, qd: np.ndarray | None = None) -> None:
        d = self.data
        d.qpos[self.qadr] = q
        d.qvel[:] = 0.0
        if qd is not None:
            d.qvel[self.dadr] = qd
        mujoco.mj_kinematics(self.scene.model, d)
        mujoco.mj_comPos(self.scene.model, d)
        mujoco.mj_comVel(self.scene.model, d)

    def pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hand position and funnel axis e_h."""
        self._set(q)
        return self.data.site_xpos[self.site].copy(), self.data.site_xmat[self.site].reshape(3, 3)[:, 2].copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        self._set(q)
        jac = np.zeros((3, self.scene.model.nv))
        mujoco.mj_jacSite(self.scene.model, self.data, jac, None, self.site)
        return jac[:, self.dadr]

    def jacobian_dot(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        self._set(q, qd)
        jac = np.zeros((3, self.scene.model.nv))
        body = int(self.scene.model.site_bodyid[self.site])
        mujoco.mj_jacDot(self.scene.model, self.data, jac, None, self.data.site_xpos[self.site], body)
        return jac[:, self.dadr]

    def takeoff_state(self, p: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joints at a takeoff: hand at p, funnel axis as close to v as 4 DoF allow, hand velocity v,
        hand acceleration g (the ball leaves the funnel: eqs. 3-5). Minimum-norm rates."""
        vhat = v / np.linalg.norm(v)

        def residual(q: np.ndarray) -> np.ndarray:
            x, e = self.pose(q)
            return np.concatenate([10.0 * (x - p), np.cross(e, vhat)])

        best = None
        for guess in _GUESSES:
            r = least_squares(residual, guess, bounds=(self.lo + 0.05, self.hi - 0.05), xtol=1e-12, ftol=1e-12)
            if best is None or r.cost < best.cost:
                best = r
        q = best.x
        x, _ = self.pose(q)
        if np.linalg.norm(x - p) > 1e-4:
            raise RuntimeError(f"{self.side} hand cannot reach the takeoff point {p} (off by {np.linalg.norm(x - p):.4f} m)")
        jp = np.linalg.pinv(self.jacobian(q))
        qd = jp @ v
        qdd = jp @ (GRAVITY - self.jacobian_dot(q, qd) @ qd)
        return q, qd, qdd


def ballistic(p: np.ndarray, v: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    return p + v * dt + 0.5 * GRAVITY * dt * dt, v + GRAVITY * dt


class VirtualPast:
    """The throws of the beats before t = 0 that leave the ground state at beat 0: the shortest loop
    of robot throws through the ground state (schedule.ground_loop), repeated into the past. Why not
    the b-cascade: the 1-ball ground state's cascade is a 1, which the arms cannot make; its past is
    `20` (the ball thrown as a 2 at beat -2, the left hand empty at beat -1)."""

    def __init__(self, loop: tuple, lands: Callable[[int, Any], int] | None = None) -> None:
        """`loop`: the throws of consecutive slots (beats); `lands(slot, throw)`: where a throw lands
        (sim/timeline.py; None: the vanilla slot + throw)."""
        self.loop = loop
        self.lands = lands

    def at(self, beat: int) -> Any:
        """The virtual throw at a beat (slot) < 0."""
        return self.loop[beat % len(self.loop)]

    def thrown(self, due: int) -> int:
        """The beat (slot) < 0 whose throw lands at slot `due` >= 0."""
        if self.lands is None:
            for t in range(-1, -len(self.loop) - max(self.loop) - 1, -1):
                if t + self.at(t) == due:
                    return t
        else:
            for t in range(-1, -len(self.loop) - 20, -1):   # a sync throw flies at most 9 slots
                if self.at(t) != 0 and self.lands(t, self.at(t)) == due:
                    return t
        raise ValueError(f"no virtual throw lands at beat {due}")

    def throw_of(self, due: int) -> Any:
        return self.at(self.thrown(due))


def virtual_past(balls: int, max_height: int) -> VirtualPast:
    from juggling_studio.sim.schedule import ground_loop

    return VirtualPast(ground_loop(balls, max_height))


def sync_virtual_past(balls: int, max_height: int, lands: Callable[[int, Any], int]) -> VirtualPast:
    """The sync past: the shortest loop of throw pairs through the right-heavy ground state (`(4,4)`,
    `(2,4)`...), slot by slot (each pair's right throw, then its left one)."""
    from juggling_studio.sim.sync_schedule import pair_slots, sync_ground_loop

    return VirtualPast(tuple(t for beat in sync_ground_loop(balls, max_height) for t in pair_slots(beat)), lands)
