"""The live view's parts without a browser: model drawing, graph layout, timelines, rate meter."""

from __future__ import annotations

import contextlib
import io
import re
from math import comb

import mujoco
import numpy as np
import viser

from juggling_studio.viewer.graph_view import excitation, graph_layout
from juggling_studio.viewer.live import RateMeter
from juggling_studio.viewer.scene import ModelScene
from juggling_studio.viewer.timelines import constraint_rows, timeline_svg

MJCF = """
<mujoco>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="arm" pos="0 0 1">
      <joint name="j" type="hinge" axis="0 0 1"/>
      <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.04"/>
      <geom type="box" pos="0.5 0 0" size="0.05 0.05 0.05" rgba="1 0 0 1"/>
      <geom type="cylinder" pos="0 0 -0.2" size="0.03 0.1"/>
      <geom type="sphere" size="0.01" rgba="0 0 0 0"/>
    </body>
    <body name="ball0" pos="1 0 1"><freejoint/><geom type="sphere" size="0.0375"/></body>
  </worldbody>
</mujoco>
"""


def test_model_is_drawn_from_its_geoms_and_moves_with_data() -> None:
    model = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        drawn = ModelScene.build(server.scene, model, data, skip_body_prefixes=("ball",))
        # plane + capsule + box + cylinder; the invisible sphere and the ball are left out
        assert len(drawn.geoms) == 4 and set(drawn.frames) == {0, 1}
        data.qpos[0] = np.pi / 2
        mujoco.mj_forward(model, data)
        drawn.update(data)
        assert np.allclose(drawn.frames[1].wxyz, data.xquat[1]) and not np.allclose(data.xquat[1], [1, 0, 0, 0])
    finally:
        server.stop()


def test_graph_layout_is_complete_and_ground_state_first() -> None:
    for balls in (3, 5):
        g = graph_layout(balls)
        assert len(g["nodes"]) == comb(9, balls)
        assert all(0 <= n["x"] <= 1 and 0 < n["y"] < 1 for n in g["nodes"])
        ground = "1" * balls + "0" * (9 - balls)
        assert {n["state"]: n["x"] for n in g["nodes"]}[ground] == 0.0
        assert all(e["throw"] != 1 for e in g["edges"])  # the robot never throws a 1
        positions = {(n["x"], n["y"]) for n in g["nodes"]}
        assert len(positions) == len(g["nodes"])  # no two states drawn on top of each other
    assert excitation("111000000") == 0 and excitation("110100000") == 1


def test_timeline_marks_active_steps_by_margin() -> None:
    rows = [
        {"name": "catch", "label": "(2)", "steps": [12], "margins": [0.0], "enforced": True},
        {"name": "roll-out", "label": "(12)", "steps": [12, 13, 14], "margins": [0.3, 0.1, -0.2], "enforced": True},
        {"name": "premature-contact", "label": "(9)", "steps": [0, 1], "margins": [0.05, 0.07], "enforced": False},
    ]
    svg = timeline_svg("right hand", rows, cursor=13.5)
    cells = re.findall(r'<rect x="[^"]+" y="[^"]+" width="[^"]+" height="11" fill="([^"]+)">', svg)
    assert len(cells) == 6
    assert cells[0] == "#1e88e5" and cells[3] == "#e53935" and cells[4:] == ["#b0b0b0"] * 2
    assert "not enforced" in svg and 'stroke="#1565c0"' in svg  # the cursor
    assert "no plan yet" in timeline_svg("left hand", [])


def test_constraint_rows_read_the_cycle_records() -> None:
    from types import SimpleNamespace

    from juggling_studio.planner.plan import ConstraintRecord

    plan = SimpleNamespace(constraints=[ConstraintRecord("catch", "(2)", [12], [0.0], True, "m"),
                                        ConstraintRecord("roll-out", "(12)", [12, 13], [0.3], False)])
    rows = constraint_rows(plan)
    assert [r["name"] for r in rows] == ["catch", "roll-out"]
    assert rows[0] == {"name": "catch", "label": "(2)", "steps": [12], "margins": [0.0], "enforced": True, "units": "m"}
    assert rows[1]["margins"][0] == 0.3 and np.isnan(rows[1]["margins"][1]) and rows[1]["enforced"] is False


def test_rate_meter_counts_per_second() -> None:
    meter = RateMeter(window_s=2.0)
    for k in range(101):
        meter.tick(k * 0.02)
    assert abs(meter.rate() - 50.0) < 1e-6


def test_ladder_log_marks_catches_and_drops_across_a_restart() -> None:
    from types import SimpleNamespace as E

    from juggling_studio.viewer.ladder import RESTART_GAP, LadderLog

    log = LadderLog()
    log.note([E(kind="throw", time=0.0, beat=0, hand="right", ball=0, throw=3, reason=None),
              E(kind="throw", time=0.24, beat=1, hand="left", ball=1, throw=4, reason=None),
              E(kind="catch", time=0.72, beat=3, hand="left", ball=0, throw=3, reason=None),
              E(kind="catch", time=0.0, beat=0, hand="left", ball=2, throw=3, reason=None)])  # a start ball
    view = log.view(0.8, [(4, "right", 3)])
    assert [t["end"] for t in view["throws"]] == ["caught", None]
    assert view["committed"] == [{"beat": 4, "hand": "right", "throw": 3, "lands": 7, "to": "left"}]
    assert [m["kind"] for m in view["marks"]] == ["catch"]
    log.note([E(kind="drop", time=1.3, beat=5, hand="left", ball=1, throw=4, reason="hit the floor")])
    dropped = log.view(1.3, [])["throws"][1]
    assert dropped["end"] == "dropped" and dropped["reason"] == "hit the floor" and abs(dropped["at"] - 1.3 / 0.24) < 1e-3
    log.restart(1.3)  # the next session's beat 0 comes after the old one, with a gap
    assert log.offset == int(1.3 / 0.24) + RESTART_GAP
    log.note([E(kind="throw", time=0.0, beat=0, hand="right", ball=0, throw=3, reason=None)])
    view = log.view(0.1, [])
    assert view["throws"][-1]["beat"] == log.offset and view["marks"][-1]["kind"] == "restart"
    assert view["throws"][1]["end"] == "dropped"  # the drop stays on the diagram after the restart


def test_goal_names_a_state_loop_and_its_transition() -> None:
    from juggling_studio.viewer.goal import Goal, loop_states

    goal = Goal("state", "110001000", loop=(2, 2, 2, 6))
    assert goal.name == "2226 through [110001000]"
    assert goal.states() == loop_states("110001000", (2, 2, 2, 6)) and goal.states()[-1] == "110001000"
    goal.planned("3", [6], first_beat=10, asked=None)
    assert goal.transition_text == "3 -> 6 -> [110001000] (2226)" and goal.end_beat == 11
    assert not goal.watch(10) and goal.status(10)["transition"]["thrown"] == 0
    assert goal.watch(11) and not goal.watch(12)  # reached once, at the beat after the last transition throw
    status = goal.status(12)
    assert status["reached"] and status["juggling"] == "juggling 2226 through [110001000]"
    pattern = Goal("pattern", "423", loop=(4, 2, 3))
    pattern.planned("3", [], first_beat=4, asked=None)
    assert pattern.transition_text == "3 -> 423" and pattern.goal_states() == {"111000000", "110100000"}


def test_recorder_round_trip_is_exact_to_the_quantum(tmp_path) -> None:
    from types import SimpleNamespace as NS

    from juggling_studio.sim.recorder import BALL_UNIT, JOINT_UNIT, Recorder, Replay
    from juggling_studio.sim.timeline import VanillaTimeline
    from juggling_studio.siteswap.timing import Timing

    qpos = np.zeros(8 + 7 * 2)
    scene = NS(arm_qpos=np.arange(8), ball_qpos=[8, 15])
    flights = {0: NS(throw=3, thrown=-2, due=1), 1: NS(throw=3, thrown=-1, due=2)}
    juggler = NS(stream=NS(balls=2), scene=scene, pattern="2-ball test", data=NS(qpos=qpos), time=0.0,
                 flights=flights, drops=[], timeline=VanillaTimeline(Timing(), 240))
    rec = Recorder(juggler)
    rng = np.random.default_rng(0)
    truth = []
    for k in range(200):
        juggler.time = 0.02 * k
        qpos[:8] = np.sin(0.1 * k + np.arange(8)) * 2.5
        qpos[8:11] = (0.8, -0.25, 1.0 + 0.5 * np.sin(0.05 * k))
        qpos[15:18] = rng.normal(size=3)
        if k == 50:  # ball 0 caught at beat 1 and thrown again
            flights[0] = NS(throw=4, thrown=1, due=5)
        truth.append((qpos[:8].copy(), np.array([qpos[8:11], qpos[15:18]])))
        rec.sample(juggler)
    rec.finish(juggler)
    path = rec.save(tmp_path / "r.replay.npz")
    replay = Replay(path)
    assert replay.balls == 2 and len(replay.t) == 200 and replay.duration == 0.02 * 199
    for k in (0, 77, 199):
        q, b = replay.frame(0.02 * k)
        assert np.max(np.abs(q - truth[k][0])) <= JOINT_UNIT / 2 + 1e-12
        assert np.max(np.abs(b - truth[k][1])) <= BALL_UNIT / 2 + 1e-12
    assert replay.throws.tolist() == [[0.24, 1.0, 0.0, 4.0]]
    assert replay.catches.tolist() == [[0.24, 1.0, 0.0, 0.0]]  # a catch of the start's virtual throw: not counted
    assert replay.catches_until(10.0) == 0
