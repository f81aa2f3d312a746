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

from collections.abc import Callable

import mujoco
import numpy as np

from juggling_studio.sim.scene import Scene
from juggling_studio.sim.step_loop import as_ptr, run_block_fn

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
        if not all(isinstance(x, slice) for x in (scene.qpos_slice, scene.dof_slice, scene.act_slice)):
            raise ValueError("the arm joints and motors must be consecutive in the model (the controller works "
                             "on views of MjData): put both arms before the balls in the MJCF")
        self.scene, self.data, self.kp, self.kd = scene, data, kp, kd
        self._vec = np.zeros(scene.model.nv)
        self._res = np.zeros(scene.model.nv)
        self.max_error = 0.0  # largest joint tracking error seen since the last reset (rad)
        self.record: list[np.ndarray] | None = None  # bench, replay test: set to a list to keep every step's ctrl
        self.after_step: Callable[[mujoco.MjData], None] | None = None  # called after each step (ball contacts)
        # the same loop compiled (sim/step_loop.c); None: loop in Python (no compiler, or forced)
        self._c_loop = run_block_fn()
        self._worst = np.zeros(1)
        # the fixed arguments of every call, converted once (a ctypes pointer costs microseconds)
        self._c_args = (scene.model._address, data._address)
        self._c_scratch = (as_ptr(self._vec), as_ptr(self._res))
        self._c_worst = as_ptr(self._worst)

    def run(self, q_ref: np.ndarray, qd_ref: np.ndarray, qdd_ref: np.ndarray, track: bool = False) -> None:
        """Advance len(q_ref) physics steps, one reference row per step.

        The reference rows are the desired state at the *start* of each step.
        """
        m, d, sc = self.scene.model, self.data, self.scene
        kp, kd = self.kp, self.kd
        # Folding the reference terms once per block leaves 2 multiplies per step.
        ff = qdd_ref + kp * q_ref + kd * qd_ref
        if self._c_loop is not None and self.after_step is None:
            self._run_c(np.ascontiguousarray(ff), np.ascontiguousarray(q_ref, dtype=float), track)
            return
        # Views into MjData made once: per step only ufuncs writing into preallocated memory
        # (each numpy call on 8 numbers costs about a microsecond; temporaries cost more).
        q, qd = d.qpos[sc.qpos_slice], d.qvel[sc.dof_slice]
        vec, res = self._vec[sc.dof_slice], self._res[sc.dof_slice]
        bias, passive, ctrl = d.qfrc_bias[sc.dof_slice], d.qfrc_passive[sc.dof_slice], d.ctrl[sc.act_slice]
        tmp = np.empty_like(vec)
        full_vec, full_res = self._vec, self._res
        step1, step2, mulm = mujoco.mj_step1, mujoco.mj_step2, mujoco.mj_mulM
        mul, sub, add = np.multiply, np.subtract, np.add
        worst = self.max_error
        record, after = self.record, self.after_step
        for i in range(len(ff)):
            step1(m, d)
            mul(q, kp, out=vec)
            mul(qd, kd, out=tmp)
            add(vec, tmp, out=vec)
            sub(ff[i], vec, out=vec)
            mulm(m, d, full_res, full_vec)
            add(res, bias, out=ctrl)
            sub(ctrl, passive, out=ctrl)
            if track:  # q is a view: compare before the step moves it
                worst = max(worst, float(np.max(np.abs(q - q_ref[i]))))
            if record is not None:
                record.append(d.ctrl.copy())
            step2(m, d)
            if after is not None:
                after(d)
        self.max_error = worst

    def _run_c(self, ff: np.ndarray, q_ref: np.ndarray, track: bool) -> None:
        """`run` in C: one call for the whole block (an after-step callback needs the Python loop)."""
        sc, n = self.scene, len(ff)
        rec = np.empty((n, sc.model.nu)) if self.record is not None else None
        self._worst[0] = self.max_error
        self._c_loop(*self._c_args, as_ptr(ff), as_ptr(q_ref), n, ff.shape[1], self.kp, self.kd,
                     sc.qpos_slice.start, sc.dof_slice.start, sc.act_slice.start, *self._c_scratch,
                     as_ptr(rec), int(track), self._c_worst)
        self.max_error = float(self._worst[0])
        if rec is not None:
            self.record.extend(rec)
