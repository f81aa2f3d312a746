"""Inverse-dynamics control with PD correction of the reference acceleration (paper III-A).

    tau = M(q) (qdd_ref + kP (q_ref - q) + kD (qd_ref - qd)) + bias(q, qd) - passive(q, qd)

Why this shape: the arms must move only through joint torques (writing joint states each step
corrupts the contact dynamics), and the high gains give sub-millimetre tracking.

Why cheap: each step is `mj_step1` (kinematics, M, bias, passive of the *current* state), a few
numpy ops on the 8 arm joints, one sparse `mj_mulM` and `mj_step2`. The mass matrix of the arms
is block-diagonal against the free balls, so multiplying a vector that is zero on the ball dofs
gives exactly the arm rows. Contact forces stay out of the feed-forward on purpose: `mj_inverse`
(which puts them in) threw resting balls out of the funnels at 1 ms in the prototype.
"""

from __future__ import annotations

import mujoco
import numpy as np

from server.sim.scene import Scene

KP = 2000.0
KD = 500.0


def discrete_reference(q: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-step (q, qd, qdd) rows from positions sampled at t = -h, 0, h, ..., N h.

    Why: MuJoCo's (semi-implicit) Euler step is v' = v + h a, q' = q + h v'. A reference whose
    velocity and acceleration are the analytic derivatives drifts from that discrete chain by
    about h a / 2 in velocity, which the slow PD pole (kP / kD = 4 1/s) turns into centimetres.
    Backward-difference velocity and central-difference acceleration make the reference an
    exact solution of the discrete dynamics, so the PD only corrects true disturbances.
    Returns N rows (steps 0..N-1).
    """
    qd = (q[1:-1] - q[:-2]) / h
    qdd = (q[2:] - 2.0 * q[1:-1] + q[:-2]) / (h * h)
    return q[1:-1], qd, qdd


class ComputedTorque:
    """Tracks a per-step joint reference block (q, qd, qdd of the 8 arm joints)."""

    def __init__(self, scene: Scene, data: mujoco.MjData, kp: float = KP, kd: float = KD) -> None:
        if scene.model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4:
            raise ValueError("the controller splits mj_step into step1/step2, which RK4 does not allow")
        self.scene, self.data, self.kp, self.kd = scene, data, kp, kd
        self._vec = np.zeros(scene.model.nv)
        self._res = np.zeros(scene.model.nv)
        self.max_error = 0.0  # largest joint tracking error seen since the last reset (rad)
        self.record: list[np.ndarray] | None = None  # bench: set to a list to keep every step's ctrl

    def run(self, q_ref: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray, track: bool = False) -> None:
        """Advance len(q_ref) physics steps, one reference row per step.

        The reference rows are the desired state at the *start* of each step.
        """
        m, d, sc = self.scene.model, self.data, self.scene
        kp, kd = self.kp, self.kd
        qs, ds, acts = sc.qpos_slice, sc.dof_slice, sc.act_slice
        # Folding the reference terms once per block leaves 2 multiplies per step.
        ff = qdd_ref + kp * q_ref + kd * qd_ref
        vec, res = self._vec, self._res
        qpos, qvel, bias, passive, ctrl = d.qpos, d.qvel, d.qfrc_bias, d.qfrc_passive, d.ctrl
        step1, step2, mulm = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_mulM
        worst = self.max_error
        for i in range(len(ff)):
            step1(m, d)
            q = qpos[qs]
            vec[ds] = ff[i] - kp * q - kd * qvel[ds]
            mulm(m, d, res, vec)
            ctrl[acts] = res[ds] + bias[ds] - passive[ds]
            if track:  # q is a view: compare before the step moves it
                worst = max(worst, float(np.max(np.abs(q - q_ref[i]))))
            if self.record is not None:
                self.record.append(ctrl.copy())
            step2(m, d)
        self.max_error = worst
