"""Issue 12's run options (sim/world.py): a noisy, late camera, planning latency, the WAM's torque limits.

Each is off by default and then changes no number; on, each does what it says. Tens of catches at most."""

from __future__ import annotations

import numpy as np
import pytest

from juggling_studio.sim.runs import RunConfig, RunConfigError, check_config, execute_run
from juggling_studio.sim.world import World, WorldOptions

OFF = {"tracker_noise_mm": 0.0, "tracker_latency_ms": 0, "camera_hz": None, "planning_latency": 0,
       "torque_limits": False}


def _run(**kw):
    return execute_run(RunConfig.from_dict({"kind": "pattern", "patterns": ["423"], "catches": 8, **kw}), write=False)


def _same(a, b) -> bool:
    da, db = a.deterministic_part(), b.deterministic_part()
    return da == db


def test_options_off_change_nothing():
    absent, off = _run(), _run(**OFF)
    assert absent.catches == 8 and _same(absent, off)
    assert absent.config == off.config and not set(OFF) & set(off.config)   # saved configs as before the options
    assert RunConfig().to_dict() == RunConfig.from_dict(OFF).to_dict()   # so are the configs stored by the queue
    assert not {"tracker_fallbacks", "planning_latency_ms", "torque_saturated_checks"} & set(off.extra)


@pytest.mark.parametrize("bad, words", [
    ({"tracker_noise_mm": -1}, "tracker noise"), ({"tracker_latency_ms": 1e4}, "tracker latency"),
    ({"camera_hz": 5000}, "camera rate"), ({"planning_latency": 300}, "planning latency"),
    ({"planning_latency": "soon"}, "'measured'"), ({"torque_limits": True, "preset": "baseline"}, "use --preset full"),
])
def test_bad_world_options_are_refused_with_the_reason(bad, words):
    with pytest.raises(RunConfigError, match=words):
        check_config(RunConfig.from_dict({"patterns": ["3"], **bad}), scene_balls=12)


def test_rest_body_takes_the_options():
    from juggling_studio.api.runs_routes import RunRequest, _check

    stored = _check(RunRequest.model_validate({"kind": "pattern", "patterns": ["423"], "tracker_noise_mm": 2.0,
                                               "planning_latency": "measured", "torque_limits": True}))
    assert stored["tracker_noise_mm"] == 2.0 and stored["planning_latency"] == "measured" and stored["torque_limits"]
    plain = _check(RunRequest.model_validate({"kind": "pattern", "patterns": ["423"]}))
    assert plain == RunConfig(patterns=("423",), catches=100).to_dict()   # no option keys when off
    with pytest.raises(RunConfigError, match="camera rate"):
        _check(RunRequest.model_validate({"kind": "pattern", "patterns": ["3"], "camera_hz": 0.5}))


def test_camera_frames_fall_on_the_camera_grid():
    w = World(WorldOptions.from_run(2, 0, 150, 0, False, 0), 0.001)
    steps, s = [], 0
    while s < 1000:
        s = w.next_frame_step(s)
        steps.append(s)
    assert len(steps) == 150 and all(0 <= st * 0.001 - n / 150 < 0.001 for n, st in enumerate(steps, 1))


def test_tracker_runs_plan_from_estimates_and_are_reproducible(monkeypatch):
    """The planner sees estimates a few mm off the exact state, frames come at the camera rate, and a
    rerun with the seed is the same run (a new seed another)."""
    from juggling_studio.sim import juggler as jmod

    seen, frames = [], []
    real_seen, real_observe = jmod.Juggler._seen, World.observe

    def spy(self, ball, now, exact=None):
        est = real_seen(self, ball, now, exact)
        seen.append(float(np.linalg.norm(est[0] - self._ball_state(ball)[0])))
        return est

    monkeypatch.setattr(jmod.Juggler, "_seen", spy)
    monkeypatch.setattr(World, "observe", lambda self, t, b, p: (frames.append((t, b)), real_observe(self, t, b, p)))
    a = _run(tracker_noise_mm=2, tracker_latency_ms=30, catches=10)
    assert a.catches == 10 and a.extra["tracker_fallbacks"] == 0
    assert 0.0005 < np.median(seen) < 0.02, np.median(seen)    # millimetres off: the filter, not the exact state
    per_ball = {}
    for t, b in frames:
        per_ball.setdefault(b, []).append(t)
    gaps = np.diff(per_ball[0])
    assert np.median(gaps) == pytest.approx(1 / 150, abs=0.0011)
    monkeypatch.undo()
    b, c = _run(tracker_noise_mm=2, tracker_latency_ms=30, catches=10), _run(tracker_noise_mm=2, tracker_latency_ms=30,
                                                                            catches=10, seed=1)
    assert _same(a, b) and b.extra["final_state_sha256"] != c.extra["final_state_sha256"]


def test_planning_latency_holds_the_previous_reference_until_the_plan_is_ready():
    from juggling_studio.sim.juggler import TIMING, Juggler

    j = Juggler(world=WorldOptions(planning_latency=0.03))
    j.start("3")
    j.advance(2 * TIMING.beat)                     # the left hand has planned beat 1 with a previous reference
    old = j.ref["left"]
    j.advance(2 * TIMING.beat)                     # ... and beat 3
    start, rq, _, _ = j.ref["left"]
    assert start == 3 * j.spb
    lat = 30
    np.testing.assert_array_equal(rq[:lat], old[1][start - old[0]:start - old[0] + lat])
    plan = j.plans["left"]
    q, _, _ = plan.sample_many(np.array([lat * j.h]))
    assert np.max(np.abs(rq[lat] - q[0])) < 1e-9                # from then on: the new plan
    assert np.max(np.abs(rq[lat - 1] - plan.sample_many(np.array([(lat - 1) * j.h]))[0][0])) > 1e-7
    r = _run(planning_latency=10, catches=10)
    assert r.catches == 10 and r.extra["planning_latency_ms"]["max"] == 10.0
    assert _same(r, _run(planning_latency=10, catches=10))      # a fixed latency is reproducible


_LIMIT_PLANNERS: dict = {}


def _uncompiled(preset):
    """Limits planners without the C compile (minutes on a cold cache), one per hand, library reset per run."""
    from juggling_studio.planner.dynamics_constraints import planner_for_preset

    def make(side):
        if side not in _LIMIT_PLANNERS:
            p = planner_for_preset(side, preset, compiled=False)
            _LIMIT_PLANNERS[side] = (p, dict(p.library))
        p, lib = _LIMIT_PLANNERS[side]
        p.library = dict(lib)
        return p
    return make


def test_torque_limits_in_the_scene_match_the_mjcf_option():
    import mujoco

    from juggling_studio.robot.dynamics import WamLimits
    from juggling_studio.sim.juggler import Juggler

    j = Juggler(world=WorldOptions(torque_limits=True), planner_factory=lambda side: None)
    box = WamLimits().joint_torque_box()
    rng = j.model.actuator_ctrlrange[j.scene.arm_act]
    np.testing.assert_allclose(rng[:, 1], np.tile(box, 2)) and np.testing.assert_allclose(rng[:, 0], -np.tile(box, 2))
    assert j.preset == "full+limits" and all(j.model.actuator_ctrllimited[j.scene.arm_act])
    # what MuJoCo does with it: a torque asked beyond the range is clamped
    j.data.ctrl[j.scene.act_slice] = 1e4
    mujoco.mj_forward(j.model, j.data)
    np.testing.assert_allclose(j.data.actuator_force[j.scene.act_slice], np.tile(box, 2))


def test_torque_limited_runs_plan_within_the_robot_or_refuse():
    """3 re-plans within the WAM's ratings and juggles; a 4 cascade cannot and is refused before it moves."""
    three = execute_run(RunConfig(patterns=("3",), catches=2, torque_limits=True), write=False,
                        planner_factory=_uncompiled("full+limits"))
    assert three.catches == 2, three.drops
    assert three.config["torque_limits"] and "torque_saturated_checks" in three.extra
    four = execute_run(RunConfig(patterns=("4",), catches=4, torque_limits=True), write=False,
                       planner_factory=_uncompiled("full+limits"))
    assert four.catches == 0 and four.planning_failures == 1 and "planning failed" in four.drop_events[0]["reason"]
