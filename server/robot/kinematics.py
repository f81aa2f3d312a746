"""Symbolic hand kinematics (CasADi SX) built from the Pinocchio model's joint placements and axes.

pip's `pin` has no `pinocchio.casadi`, so the chain world <- base <- M_1 Rz(q1) <- ... <- M_4 Rz(q4) <- hand
is rebuilt here with one cos/sin pair per joint: the expression graph stays small, and the
optimizer's derivatives (it calls these 24 times per solve) stay cheap. Velocities and
accelerations come from forward-mode directional derivatives (`jtimes`), not full Jacobians.
"""

from __future__ import annotations

import functools
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin

from server.robot.model import N_JOINTS, ArmModel, check_side, load_arm
from server.robot.scene import ASSET_PATH

_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}


def _rot(axis: int, c: ca.SX, s: ca.SX) -> ca.SX:
    """Rotation about a principal axis from (cos, sin)."""
    if axis == 0:
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == 1:
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _const(m: np.ndarray) -> ca.DM:
    """Constant matrix with exact zeros/ones kept structural (smaller graphs)."""
    m = np.where(np.abs(m) < 1e-15, 0.0, m)
    return ca.DM(m)


def chain_pose(arm: ArmModel, q: ca.SX) -> tuple[ca.SX, ca.SX]:
    """World rotation and position of the hand site as SX expressions of q (4x1)."""
    r = _const(arm.base.rotation)
    p = _const(arm.base.translation)
    for j in range(1, N_JOINTS + 1):
        joint = arm.model.joints[j]
        name = joint.shortname()
        if name not in _AXES:
            raise ValueError(f"joint {j} of {arm.side} is {name}: only revolute x/y/z joints are supported")
        placement: pin.SE3 = arm.model.jointPlacements[j]
        p = p + r @ _const(placement.translation)
        r = r @ _const(placement.rotation)
        qi = q[joint.idx_q]
        r = r @ _rot(_AXES[name], ca.cos(qi), ca.sin(qi))
    p = p + r @ _const(arm.hand_in_j4.translation)
    r = r @ _const(arm.hand_in_j4.rotation)
    return r, p


class HandKinematics:
    """CasADi functions of one hand.

    - `fk(q) -> (x, e_h)`: hand position (the resting ball centre) and funnel axis, world frame.
    - `fk_full(q, qd, qdd) -> (x, xd, xdd, e_h, e_h_d)`.
    - `jac(q) -> (dx/dq, de_h/dq)`.
    - `q_min`, `q_max`: joint ranges (from the scene).
    """

    def __init__(self, side: str, path: str | Path = ASSET_PATH):
        self.side = check_side(side)
        self.arm = load_arm(side, path)
        self.q_min = self.arm.q_min.copy()
        self.q_max = self.arm.q_max.copy()
        q, qd, qdd = (ca.SX.sym(n, N_JOINTS) for n in ("q", "qd", "qdd"))
        r, x = chain_pose(self.arm, q)
        e = r[:, 2]
        xd = ca.jtimes(x, q, qd)
        ed = ca.jtimes(e, q, qd)
        xdd = ca.jtimes(xd, q, qd) + ca.jtimes(xd, qd, qdd)
        self.fk = ca.Function(f"{side}_fk", [q], [x, e], ["q"], ["x", "e_h"])
        self.fk_full = ca.Function(f"{side}_fk_full", [q, qd, qdd], [x, xd, xdd, e, ed],
                                   ["q", "qd", "qdd"], ["x", "xd", "xdd", "e_h", "e_h_d"])
        self.jac = ca.Function(f"{side}_jac", [q], [ca.jacobian(x, q), ca.jacobian(e, q)],
                               ["q"], ["J_x", "J_e"])
        self.pose = ca.Function(f"{side}_pose", [q], [r, x], ["q"], ["R", "x"])

    # numpy conveniences ------------------------------------------------------------------
    def position(self, q) -> np.ndarray:
        return np.array(self.fk(q)[0]).ravel()

    def axis(self, q) -> np.ndarray:
        return np.array(self.fk(q)[1]).ravel()

    def full(self, q, qd, qdd) -> dict[str, np.ndarray]:
        """Numeric x, xd, xdd, e_h, e_h_d as flat numpy arrays."""
        out = self.fk_full(q, qd, qdd)
        return {k: np.array(v).ravel() for k, v in zip(("x", "xd", "xdd", "e_h", "e_h_d"), out)}

    def within_limits(self, q, tol: float = 0.0) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= self.q_min - tol) and np.all(q <= self.q_max + tol))


@functools.lru_cache(maxsize=2)
def hand_kinematics(side: str) -> HandKinematics:
    """Shared instance per side (building the SX graphs takes a few ms)."""
    return HandKinematics(side)
