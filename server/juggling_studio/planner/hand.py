"""What the planner needs from the robot for one hand: kinematics, joint ranges and contact switches."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np

from juggling_studio.siteswap.throws import RobotThrow


@dataclass
class HandModel:
    """One hand. `kinematics(q, qd, qdd) -> (x, xd, xdd, e_h)` is a CasADi function (SX or MX)."""

    side: str
    kinematics: ca.Function
    q_lower: np.ndarray
    q_upper: np.ndarray
    b_touchdown: np.ndarray
    b_takeoff: np.ndarray
    takeoff_velocity: Callable[[RobotThrow], np.ndarray]    # per throw (eq. 1); zero for a 0-throw
    q_touchdown: dict[RobotThrow, np.ndarray]               # per incoming throw (0: none): nominal IK, initial guesses
    q_takeoff: dict[RobotThrow, np.ndarray]                 # per throw: the funnel along its takeoff velocity
    # where a throw leaves / an incoming throw arrives, when not at b_takeoff / b_touchdown: the crossing
    # evens of sync patterns fly in front of or behind the switch points (robot/switches.py); None: never
    takeoff_point: Callable[[RobotThrow], np.ndarray] | None = None
    touchdown_point: Callable[[RobotThrow], np.ndarray] | None = None
    # IK for a throw placed elsewhere (planner/avoidance.py): (point, funnel axis, seed posture) -> q
    pose_at: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None = None

    def takeoff_of(self, throw: RobotThrow) -> np.ndarray:
        """The takeoff point of `throw` (the throw-position row's target)."""
        return self.b_takeoff if self.takeoff_point is None else self.takeoff_point(throw)

    def touchdown_of(self, throw: RobotThrow) -> np.ndarray:
        """The nominal touchdown point of an incoming `throw`."""
        return self.b_touchdown if self.touchdown_point is None else self.touchdown_point(throw)

    def fingerprint(self) -> str:
        """Hash of everything that enters the compiled problem (not the switches: they are bounds)."""
        h = hashlib.sha256()
        h.update(self.kinematics.expand().serialize().encode() if self.kinematics.is_a("MXFunction")
                 else self.kinematics.serialize().encode())
        return h.hexdigest()[:16]

    def fk(self, q, qd=None, qdd=None) -> tuple[np.ndarray, ...]:
        """Numeric x, xd, xdd, e_h at one joint state."""
        z = np.zeros(4)
        out = self.kinematics(q, z if qd is None else qd, z if qdd is None else qdd)
        return tuple(np.asarray(o, float).ravel() for o in out)


def from_robot(side: str) -> HandModel:
    """The hand of `juggling_studio.robot` (the MJCF scene's Pinocchio model and contact switches)."""
    from juggling_studio.planner import _robot_adapter

    return _robot_adapter.hand_model(side)
