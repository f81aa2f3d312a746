"""What the planner needs from the robot for one hand: kinematics, joint ranges and contact switches."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np


@dataclass
class HandModel:
    """One hand. `kinematics(q, qd, qdd) -> (x, xd, xdd, e_h)` is a CasADi function (SX or MX)."""

    side: str
    kinematics: ca.Function
    q_lower: np.ndarray
    q_upper: np.ndarray
    b_touchdown: np.ndarray
    b_takeoff: np.ndarray
    takeoff_velocity: Callable[[int], np.ndarray]    # per throw (eq. 1); zero for a 0-throw
    q_touchdown: dict[int, np.ndarray]               # per incoming throw (0: none): nominal IK, initial guesses
    q_takeoff: dict[int, np.ndarray]                 # per throw: the funnel along its takeoff velocity
    # IK for a throw placed elsewhere (planner/avoidance.py): (point, funnel axis, seed posture) -> q
    pose_at: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None = None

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
