"""Balls that collide (issue 12 item 1): ball-ball contacts on, and the avoidance that places each throw so
that planned arcs keep a ball diameter and a margin apart (planner/avoidance.py, preset full+avoid).

Real MuJoCo and IPOPT, tens of catches at most; the clearance figures come from `juggling-studio clearance`."""

from __future__ import annotations

import json

import numpy as np
import pytest

from juggling_studio.cli import main
from juggling_studio.planner.avoidance import CLEARANCE, ThrowPlacer
from juggling_studio.planner.clearance import Arc, arc_pair, closest_matrix
from juggling_studio.sim.clearance_report import planned_arcs, planned_throws, report
from juggling_studio.sim.juggler import Juggler
from juggling_studio.sim.runs import RunConfig, execute_run, make_stream_factory, check_config


def test_closest_approach_is_exact_against_dense_sampling() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        a = Arc(0.1, 0.1 + rng.uniform(0.2, 1.5), rng.normal(size=3), rng.normal(size=3) * 3)
        b = Arc(rng.uniform(0, 1), 0.0, rng.normal(size=3), rng.normal(size=3) * 3)
        b = Arc(b.t0, b.t0 + rng.uniform(0.2, 1.5), b.p, b.v)
        lo, hi = max(a.t0, b.t0), min(a.t1, b.t1)
        d, t = arc_pair(a, b)
        if hi <= lo:
            assert d == np.inf
            continue
        ts = np.linspace(lo, hi, 200_001)
        sampled = np.linalg.norm(a.at(ts) - b.at(ts), axis=1)
        assert abs(sampled.min() - d) < 1e-6 and lo - 1e-12 <= t <= hi + 1e-12
        m = closest_matrix(a.t0, a.t1, a.p[None], a.v[None], np.array([b.t0]), np.array([b.t1]), b.p[None], b.v[None])
        assert abs(m[0, 0] - d) < 1e-9


def test_the_clearance_tool_shows_423_passing_too_close_and_the_avoidance_keeping_the_margin(capsys) -> None:
    assert main(["clearance", "423", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    before, after = out["before"], out["after"]
    assert before["pairs"] == after["pairs"] > 0
    # the incoming 3 over the hand that has just thrown a 4: 15.7 mm centre to centre (docs/robot.md: 16 mm)
    assert 10.0 < before["closest_mm"] < 20.0 and before["below_diameter"] > 0
    worst = before["closest"][0]
    assert sorted(worst["throws"]) == [3, 4] and worst["hands"][0] != worst["hands"][1]
    assert after["closest_mm"] >= 1000 * CLEARANCE - 0.5 and after["below_diameter"] == 0
    # the uniform 5 cascade keeps a ball diameter without any help
    assert report(RunConfig("pattern", ("5",)))["before"]["below_diameter"] == 0


def test_the_clearance_tool_refuses_bad_input_with_the_reason(capsys) -> None:
    assert main(["clearance", "531"]) == 2
    assert "1-throw" in capsys.readouterr().err
    assert main(["clearance"]) == 2
    assert "give one pattern" in capsys.readouterr().err
    assert main(["clearance", "--walk", "--balls", "5", "--beats", "0"]) == 2
    assert "--beats" in capsys.readouterr().err


def test_the_placer_is_a_function_of_the_throws_and_its_state() -> None:
    throws = [5, 3, 4, 9, 7, 5, 3, 6, 2, 8, 4, 4]
    whole, first = ThrowPlacer(), ThrowPlacer()
    for k, a in enumerate(throws):
        whole.place(k, a)
        if k < 6:
            first.place(k, a)
    resumed = ThrowPlacer()
    resumed.restore(first.state())
    for k, a in enumerate(throws[6:], start=6):
        assert resumed.place(k, a) == whole.placement(k)
    with pytest.raises(ValueError, match="beat order"):
        whole.place(3, 5)


def test_placed_throws_keep_the_arms_plane_and_reach() -> None:
    """Every placed arc stays in the switch points' plane (moved back they met the arms, docs/planner.md)
    and every placed velocity is eq. (1) between its two points."""
    placer = ThrowPlacer()
    for k, a in enumerate([4, 2, 3] * 6):
        pl = placer.place(k, a)
        nominal_x = placer.cands.points["right"][0][0]
        assert pl.takeoff[0] == pytest.approx(nominal_x) and pl.touchdown[0] == pytest.approx(nominal_x)
        arc = placer.arc(k)
        assert np.allclose(arc.at(arc.t1), pl.touchdown, atol=1e-9)


@pytest.mark.parametrize("pattern", ["423", "534"])
def test_with_contacts_on_the_avoidance_juggles_what_dropped_before(pattern: str) -> None:
    before = execute_run(RunConfig("pattern", (pattern,), catches=30, ball_collisions=True), write=False)
    assert before.drops == 1 and before.catches < 5 and before.ball_contacts >= 1   # dropped within its first beats
    after = execute_run(RunConfig("pattern", (pattern,), catches=30, preset="full+avoid", ball_collisions=True),
                        write=False)
    assert after.completed and after.catches == 30 and after.drops == 0
    assert after.ball_contacts == 0 and after.planning_failures == 0


def test_a_run_throws_the_placements_the_tool_shows() -> None:
    """The juggler's placements are the clearance tool's (one source: the throws and the placer), and the
    balls really fly the placed arcs: one beat after each takeoff a ball is within a few cm of its arc."""
    config = RunConfig("pattern", ("534",), catches=12, preset="full+avoid", ball_collisions=True)
    tool = planned_arcs(planned_throws(config, 40), avoid=True, max_height=9)
    j = Juggler(preset=config.preset, ball_collisions=True)
    j.start_stream(make_stream_factory(config, check_config(config)), config.label)
    worst = 0.0
    while j.catches < 12 and not j.drops:
        j.advance(0.24)
        for ball, fl in j.flights.items():
            if fl.thrown == j.beat - 1 and fl.thrown >= 0 and fl.thrown in tool:
                p, _ = j._ball_state(ball)
                worst = max(worst, float(np.linalg.norm(p - tool[fl.thrown].at(j.time))))
    assert not j.drops
    for beat, (throw, pl) in j.placer.placed.items():
        if beat in tool:
            assert np.allclose(tool[beat].p, pl.takeoff) and np.allclose(tool[beat].v, pl.velocity(throw))
    assert 0.0 < worst < 0.03, worst


def test_without_the_avoidance_nothing_is_placed() -> None:
    j = Juggler(preset="full")
    j.start("423")
    assert j.placer is None and j._takeoff_arc(2) is None


def test_an_avoided_run_stopped_and_resumed_ends_like_the_straight_run(tmp_path, monkeypatch) -> None:
    """Checkpoints carry the placer: a 4-ball walk with contacts on and the avoidance, stopped at catch 12
    and resumed, places, plans and ends exactly as the run made straight through."""
    from juggling_studio.evaluation.executors import prepare_planners
    from juggling_studio.sim.runs import resume_run

    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path))
    prepare_planners(["full+avoid"])   # complete warm-start libraries: both runs start from the same ones
    config = RunConfig(kind="walk", balls=4, max_height=7, catches=24, seed=2, preset="full+avoid",
                       ball_collisions=True)
    straight = execute_run(config, write=False)
    seen = {"n": 0}
    first = execute_run(config, write=False, run_id="avoid-a", checkpoint_every=10,
                        progress=lambda done, total: seen.__setitem__("n", done), should_stop=lambda: seen["n"] >= 12)
    assert first.stopped and 12 <= first.catches < straight.catches
    resumed = resume_run("avoid-a", write=False)
    assert resumed.extra["final_state_sha256"] == straight.extra["final_state_sha256"]
    assert resumed.deterministic_part() == straight.deterministic_part()
