"""Contact switches (eq. 1), the reachability of every switch, and the funnel geometry in MuJoCo."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from juggling_studio.siteswap.timing import Timing
from juggling_studio.robot.kinematics import hand_kinematics
from juggling_studio.robot.model import load_mujoco, mujoco_joint_ids
from juggling_studio.robot.reachability import main as reachability_main, report
from juggling_studio.robot.scene import SIDES, SceneParams
from juggling_studio.robot.switches import (AXIS_TOLERANCE_DEG, CROSSING_EVENS, CROSSING_LIFT, ROBOT_THROWS, angle_deg,
                                   catching_side, takeoff_configuration,
                                   takeoff_pos, takeoff_velocity, touchdown_configuration, touchdown_pos,
                                   touchdown_velocity)


def test_switch_points_come_from_the_scene():
    p = SceneParams()
    for side in SIDES:
        assert np.allclose(touchdown_pos(side), p.touchdown_pos(side))
        assert np.allclose(takeoff_pos(side), p.takeoff_pos(side))
    # touchdown outboard of takeoff, the two hands mirror images
    assert touchdown_pos("left")[1] > takeoff_pos("left")[1] > 0 > takeoff_pos("right")[1] > touchdown_pos("right")[1]


@pytest.mark.parametrize("side", SIDES)
@pytest.mark.parametrize("throw", ROBOT_THROWS)
def test_eq1_ball_lands_on_the_catching_hand(side, throw):
    """Integrating the ballistic flight from v_TO reaches the catching hand's touchdown point at T_flight."""
    t = (throw - 1) * 0.24
    v = takeoff_velocity(side, throw)
    land = takeoff_pos(side) + v * t + 0.5 * np.array([0, 0, -9.81]) * t * t
    assert np.allclose(land, touchdown_pos(catching_side(side, throw)), atol=1e-12)
    assert catching_side(side, throw) == (side if throw % 2 == 0 else ({"left": "right", "right": "left"}[side]))
    assert np.allclose(touchdown_velocity(side, throw), v + np.array([0, 0, -9.81]) * t)


@pytest.mark.parametrize("side", SIDES)
@pytest.mark.parametrize("throw", CROSSING_EVENS)
def test_a_crossing_even_lands_in_the_other_hand(side, throw):
    """Sync's crossing evens ("4x"): the x, not the parity, sends them across, released off the takeoff point."""
    other = {"left": "right", "right": "left"}[side]
    t = (int(throw[:-1]) - 1) * 0.24
    land = takeoff_pos(side, throw) + takeoff_velocity(side, throw) * t + 0.5 * np.array([0, 0, -9.81]) * t * t
    assert catching_side(side, throw) == other
    assert np.allclose(land, touchdown_pos(other, throw), atol=1e-12)
    assert np.allclose(touchdown_pos(other, throw), touchdown_pos(other))      # caught at the usual point
    assert takeoff_pos(side, throw)[2] - takeoff_pos(side)[2] == pytest.approx(CROSSING_LIFT * (1 if side == "left" else -1))
    assert takeoff_configuration(side, throw).ok and touchdown_configuration(other, throw).ok


@pytest.mark.parametrize("throw", CROSSING_EVENS)
def test_equal_crossings_thrown_together_pass_each_other(throw):
    """(4x,4x): from mirror-image takeoff points the two balls would meet at y = 0 at the same instant;
    released 2 * CROSSING_LIFT apart in height they pass more than a ball's diameter (75 mm) apart."""
    ts = np.linspace(0.0, (int(throw[:-1]) - 1) * 0.24, 4001)[:, None]

    def path(side, start):
        return start + takeoff_velocity(side, throw) * ts + 0.5 * np.array([0, 0, -9.81]) * ts ** 2

    apart = np.linalg.norm(path("left", takeoff_pos("left", throw)) - path("right", takeoff_pos("right", throw)), axis=1)
    assert apart.min() > 0.1
    # thrown from the switch points themselves (eq. 1 to the other hand's touchdown point) they would meet
    timing, h = Timing(), int(throw[:-1])
    plain = [takeoff_pos(s) + timing.takeoff_velocity(h, takeoff_pos(s), touchdown_pos(o)) * ts
             + 0.5 * np.array([0, 0, -9.81]) * ts ** 2 for s, o in (("left", "right"), ("right", "left"))]
    assert np.linalg.norm(plain[0] - plain[1], axis=1).min() < 1e-3
    assert catching_side("left", 4) == "left" and catching_side("left", 5) == "right"   # vanilla: the parity


def test_nine_throw_speed_and_apex():
    v = takeoff_velocity("right", 9)
    assert v[2] == pytest.approx(9.4176, abs=1e-3)          # 0.5 * 9.81 * 1.92
    assert v[2] ** 2 / (2 * 9.81) == pytest.approx(4.52, abs=0.01)


def test_every_switch_reachable_inside_the_joint_ranges():
    rows = report()
    assert len(rows) == 2 * len(ROBOT_THROWS)
    for r in rows:
        assert r["reachable"], r
        assert r["takeoff_pos_err_m"] < 1e-9 and r["touchdown_pos_err_m"] < 1e-9
        assert r["takeoff_axis_deg"] <= AXIS_TOLERANCE_DEG
        assert r["takeoff_margin_rad"] > 0.3 and r["touchdown_margin_rad"] > 0.3
    assert reachability_main([]) == 0


def test_ik_solutions_are_what_they_claim():
    for side in SIDES:
        hk = hand_kinematics(side)
        for a in (2, 3, 9):
            sol = takeoff_configuration(side, a)
            assert hk.within_limits(sol.q)
            assert np.allclose(hk.position(sol.q), takeoff_pos(side), atol=1e-9)
            assert angle_deg(hk.axis(sol.q), takeoff_velocity(side, a)) == pytest.approx(sol.axis_angle_deg, abs=1e-6)
        empty = touchdown_configuration(side)
        assert np.allclose(hk.position(empty.q), touchdown_pos(side), atol=1e-9)
    with pytest.raises(ValueError, match="1-throw"):
        takeoff_configuration("left", 1)


def test_funnel_walls_make_a_20_degree_cone_about_the_axis():
    """alpha is measured from the funnel axis: each wall's inner face is 20 deg off the axis."""
    m = load_mujoco()
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    for side in SIDES:
        axis = d.site(f"{side}_hand").xmat.reshape(3, 3)[:, 2]
        walls = [g for g in range(m.ngeom) if m.geom(g).name.startswith(f"{side}_funnel_wall")]
        assert len(walls) == SceneParams().funnel_panels
        for g in walls:
            inward = d.geom_xmat[g].reshape(3, 3)[:, 1]            # box y axis: inward wall normal
            along = d.geom_xmat[g].reshape(3, 3)[:, 2]             # box z axis: up the slope
            assert angle_deg(along, axis) == pytest.approx(20.0, abs=1e-6)
            assert angle_deg(inward, axis) == pytest.approx(70.0, abs=1e-6)


def test_resting_ball_sits_at_the_hand_site_on_one_contact():
    """A ball dropped into a held funnel settles at the site within ~2 mm on the bottom plate.

    The 1 mm wall clearance lets a ball in a tilted funnel roll against the downhill wall(s), so a
    resting ball makes 1 to 3 contacts (not the 16 of a wall-only funnel).
    """
    m = load_mujoco()
    d = mujoco.MjData(m)
    q0 = {}
    for side in SIDES:
        qa, _ = mujoco_joint_ids(m, side)
        q0[side] = takeoff_configuration(side, 4).q
        d.qpos[qa] = q0[side]
    mujoco.mj_forward(m, d)
    for i, side in enumerate(SIDES):
        adr = m.jnt_qposadr[m.joint(f"ball{i}").id]
        d.qpos[adr:adr + 3] = d.site(f"{side}_hand").xpos + [0.004, -0.003, 0.02]
    acts = {s: [m.actuator(f"{s}_m{j}").id for j in range(1, 5)] for s in SIDES}
    for _ in range(1500):
        for side in SIDES:   # gravity-compensated PD hold (torques only: the contacts stay physical)
            qa, va = mujoco_joint_ids(m, side)
            d.ctrl[acts[side]] = d.qfrc_bias[va] + 400 * (q0[side] - d.qpos[qa]) - 20 * d.qvel[va]
        mujoco.mj_step(m, d)
    for i, side in enumerate(SIDES):
        adr = m.jnt_qposadr[m.joint(f"ball{i}").id]
        assert np.linalg.norm(d.qpos[adr:adr + 3] - d.site(f"{side}_hand").xpos) < 2e-3
        ball = m.geom(f"ball{i}_geom").id
        touching = {m.geom(c.geom1 if c.geom2 == ball else c.geom2).name for c in d.contact[:d.ncon]
                    if ball in (c.geom1, c.geom2)}
        assert f"{side}_funnel_floor" in touching and len(touching) <= 3, touching
        assert all(name.startswith(f"{side}_funnel_") for name in touching), touching


def test_flight_clearance_of_uniform_patterns_and_a_known_near_miss():
    """Uniform patterns keep a ball diameter between balls in flight; 534's 3 passes over the 4's takeoff."""
    from juggling_studio.robot.reachability import flight_clearance
    for a in range(3, 10):
        assert flight_clearance((a,)) > 0.075, a
    assert flight_clearance((5, 3, 4)) < 0.075


def test_scene_path_is_the_asset():
    from juggling_studio.robot import scene_path
    assert scene_path().name == "juggler.xml" and scene_path().exists()
