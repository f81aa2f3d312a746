"""The torque controller tracks a joint reference to sub-millimetre at the hand (paper III-A),
and the start places balls only once: afterwards nothing but physics moves them."""

from __future__ import annotations

import mujoco
import numpy as np

from juggling_studio.sim.controller import ComputedTorque, discrete_reference
from juggling_studio.sim.scene import load_scene
from juggling_studio.sim.start import ArmKinematics


def test_tracks_a_fast_reference_to_sub_millimetre() -> None:
    scene = load_scene()
    m, d = scene.model, mujoco.MjData(scene.model)
    h = m.opt.timestep
    n = 960  # two hand cycles
    t = (np.arange(n + 2) - 1) * h
    base = np.array([0.0, 1.6, 0.0, 0.3] * 2)
    amp = np.array([0.3, 0.25, 0.4, 0.5] * 2)  # ~0.4 m hand swings at 2 Hz: juggling speeds
    q_samples = base + amp * np.sin(2 * np.pi * 2.0 * t)[:, None]
    q, qd, qdd = discrete_reference(q_samples, h)
    d.qpos[scene.qpos_slice] = q[0]
    d.qvel[scene.dof_slice] = qd[0]
    ctrl = ComputedTorque(scene, d)
    kin = {s: ArmKinematics(scene, s) for s in scene.order}
    worst_mm = 0.0
    for k in range(0, n - 40, 40):
        ctrl.run(q[k:k + 40], qd[k:k + 40], qdd[k:k + 40])
        mujoco.mj_kinematics(m, d)
        i = k + 40  # the state after the block is the reference row of the next step
        for s in scene.order:
            want = kin[s].pose(q[i][scene.side_dofs(s)])[0]
            worst_mm = max(worst_mm, 1000 * float(np.linalg.norm(d.site_xpos[scene.hand_site[s]] - want)))
    assert worst_mm < 1.0, f"hand tracking error {worst_mm:.3f} mm"
    # and the motion was real: the hands travelled
    assert np.ptp(q[:, 1]) > 0.4


def test_analytic_derivatives_would_drift() -> None:
    """Why discrete_reference exists: with the analytic qd, qdd the slow PD pole lets the
    Euler-step mismatch grow to millimetres; the discrete reference does not."""
    scene = load_scene()
    m = scene.model
    h = m.opt.timestep
    n = 480
    t = (np.arange(n + 2) - 1) * h
    w = 2 * np.pi * 2.0
    amp = np.array([0.3, 0.25, 0.4, 0.5] * 2)
    base = np.array([0.0, 1.6, 0.0, 0.3] * 2)
    errs = []
    for analytic in (True, False):
        d = mujoco.MjData(m)
        qs = base + amp * np.sin(w * t)[:, None]
        q, qd, qdd = discrete_reference(qs, h)
        if analytic:
            qd = (amp * w * np.cos(w * t)[:, None])[1:-1]
            qdd = (-amp * w * w * np.sin(w * t)[:, None])[1:-1]
        d.qpos[scene.qpos_slice] = q[0]
        d.qvel[scene.dof_slice] = qd[0]
        ctrl = ComputedTorque(scene, d)
        ctrl.run(q, qd, qdd, track=True)
        errs.append(ctrl.max_error)
    assert errs[0] > 1e-3 > 1e-6 > errs[1], errs


def test_compiled_step_loop_is_bit_identical_to_the_python_loop(monkeypatch) -> None:
    """sim/step_loop.c does the Python loop's operations in its order: the same torques, the same states,
    to the last bit (runs, checkpoints and their hashes must not depend on which loop ran), and it does run
    here (the CI has gcc: a silent fallback would hide a broken build)."""
    from juggling_studio.sim import step_loop

    assert step_loop.run_block_fn() is not None, "the compiled step loop did not build"
    scene = load_scene()
    h = scene.model.opt.timestep
    t = (np.arange(402) - 1) * h
    qs = np.array([0.0, 1.6, 0.0, 0.3] * 2) + np.array([0.3, 0.25, 0.4, 0.5] * 2) * np.sin(12.0 * t)[:, None]
    q, qd, qdd = discrete_reference(qs, h)
    states, records, errors = [], [], []
    for loop in ("c", "python"):
        monkeypatch.setenv("JUGGLING_STUDIO_STEP_LOOP", loop)
        d = mujoco.MjData(scene.model)
        d.qpos[scene.qpos_slice] = q[0] + 1e-3   # start off the reference: the PD terms matter
        d.qvel[scene.dof_slice] = qd[0]
        ctrl = ComputedTorque(scene, d)
        assert (ctrl._c_loop is not None) == (loop == "c")
        ctrl.record = []
        for k in range(0, 400, 50):
            ctrl.run(q[k:k + 50], qd[k:k + 50], qdd[k:k + 50], track=True)
        states.append(np.concatenate([d.qpos, d.qvel, d.qacc, d.ctrl]))
        records.append(np.array(ctrl.record))
        errors.append(ctrl.max_error)
    assert records[0].shape == (400, scene.model.nu)
    assert np.array_equal(states[0], states[1])
    assert np.array_equal(records[0], records[1])
    assert errors[0] == errors[1] > 0.0
