"""Sync patterns juggled in MuJoCo with the real planner (issue 13 item 2): both hands throw at the same
instants, the `x` decides the catching hand, and the issue's patterns juggle without a drop; a sync walk
resumes bit-identically; the CLI and REST run them. Plus the slot timeline and the sync throw stream."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from juggling_studio.robot.switches import catching_side
from juggling_studio.siteswap.sync import SyncSiteswap, random_sync_walk, sync_throw_from
from juggling_studio.siteswap.sync.states import str_to_sync_state
from juggling_studio.siteswap.throws import robot_throw
from juggling_studio.siteswap.timing import Timing
from juggling_studio.sim.runs import RunConfig, execute_run, resume_run
from juggling_studio.sim.sync_schedule import SyncThrowStream, pair_slots, right_heavy_ground
from juggling_studio.sim.timeline import SyncTimeline, VanillaTimeline

PATTERNS = ["(4,4)", "(6x,4)*", "(4,2x)*", "(6,4x)(4x,6)", "(8,8)", "(4x,4x)"]
WALK = RunConfig(kind="walk", patterns=(), balls=4, max_height=8, catches=30, seed=5, sync=True)


@pytest.fixture(autouse=True)
def _home(tmp_path, monkeypatch):
    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path))


@pytest.fixture(scope="module")
def libraries() -> None:
    """Both hands' warm-start libraries with the sync triples, on disk before any run (a library built
    by one run and not the next would give two runs of one configuration different warm starts)."""
    from juggling_studio.evaluation.executors import prepare_planners

    prepare_planners(["full"], sync=True)


# ---- the slot timeline and the stream (no physics) -------------------------------------------------

def test_sync_slots_share_their_instant_and_land_where_the_x_says() -> None:
    t = SyncTimeline(Timing(), 240)
    assert [t.time(s) for s in (4, 5)] == [0.96, 0.96] and t.step(5) == t.step(4) == 960
    assert t.lands(4, 4) == 8 and t.lands(5, 4) == 9          # straight: the same hand, 4 beats on
    assert t.lands(4, "4x") == 9 and t.lands(5, "4x") == 8    # crossed: the other hand at beat 8
    assert t.lands(5, "2x") == 6 and t.slots_at(4) == [4, 5]
    v = VanillaTimeline(Timing(), 240)                          # vanilla: a slot is a beat
    assert (v.time(5), v.step(5), v.lands(5, 3), v.slots_at(5)) == (1.2, 1200, 8, [5])


def test_the_sync_stream_hands_out_each_pair_right_then_left_along_the_sync_graph() -> None:
    stream = SyncThrowStream(4)
    stream.request_walk(7)
    walk = random_sync_walk(4, 8, 50, seed=7, start="[1100|1100]")
    state = right_heavy_ground(4)
    for beat in walk:
        assert (stream.next_throw(), stream.next_throw()) == pair_slots(beat)
        state = sync_throw_from(state, beat)
        assert stream.state == state
    stream = SyncThrowStream(3)
    assert stream.state == str_to_sync_state("1000|1100")      # right-heavy: slots 0, 1, 2 in vanilla terms
    entry = stream.request_pattern("(4,2x)*")
    pattern = SyncSiteswap.parse("(4,2x)*")
    for _ in range(2 * len(entry)):
        stream.next_throw()
    for _ in range(5):                                          # then the loop, pair after pair
        assert stream.state in pattern.state_masks
        stream.next_throw(), stream.next_throw()


# ---- juggling ------------------------------------------------------------------------------------

@pytest.mark.parametrize("pattern", PATTERNS)
def test_sync_patterns_juggle_tens_of_catches_without_a_drop(libraries, pattern: str) -> None:
    result = execute_run(RunConfig(patterns=(pattern,), catches=30), write=False)
    # (both hands catch at one instant: a run may end one catch past its target)
    assert result.completed and result.catches in (30, 31) and result.drops == 0, result.drop_events
    thrown = {str(robot_throw(t)) for beat in SyncSiteswap.parse(pattern).beats for t in beat if t.value}
    assert thrown <= set(result.catches_by_throw)              # the crossing evens caught as "4x", ...
    assert result.ball_contacts == 0                            # (4x,4x): released apart in height, no pass-through
    assert result.planning_failures == 0 and result.touches_in_flight["count"] == 0


def test_both_hands_throw_at_once_and_the_x_decides_the_catching_hand(libraries) -> None:
    from juggling_studio.sim.juggler import Juggler

    juggler = Juggler(sync=True)
    juggler.start("(6x,4)*")
    events = []
    while juggler.catches < 24 and not juggler.drops:
        juggler.advance(0.24)
        events += juggler.poll_events()
    assert not juggler.drops, juggler.drops
    times = {side: {round(e.time, 6) for e in events if e.kind == "throw" and e.hand == side} for side in ("left", "right")}
    assert times["left"] == times["right"] and len(times["left"]) >= 12
    assert all(abs(t / 0.48 - round(t / 0.48)) < 1e-9 for t in times["left"])   # every 0.48 s, both at once
    last: dict[int, tuple[str, object]] = {}
    checked = 0
    for e in events:
        if e.kind == "catch":
            hand, throw = last[e.ball]
            assert e.hand == catching_side(hand, throw), (e, hand, throw)
            checked += throw == "6x"
        if e.kind == "throw":
            last[e.ball] = (e.hand, e.throw)
    assert checked >= 6   # 6x from either hand, caught by the other; the 4s by the thrower


def test_a_sync_walk_juggles_on_through_its_flat_catches(libraries) -> None:
    """Seed 1's walk dropped after 15 catches: the left hand caught a 2x after its 8x, and in the ~60 deg
    tilted funnel (roll-out held at its 1 m/s^2 edge) the ball rebounded 40 mm up the wall, left 0.47 m/s off
    and hit the right funnel (170 mm from its touchdown point). A flat catch's dwell now pulls harder
    (tests/test_planner_flat_catch.py): the walk goes on and its 2x come down where they were aimed."""
    result = execute_run(RunConfig(kind="walk", patterns=(), balls=4, max_height=8, catches=30, seed=1, sync=True),
                         write=False)
    assert result.completed and result.drops == 0, result.drop_events
    assert result.catches_by_throw["2x"] >= 3
    assert result.touchdown_error_mm["2x"]["max"] < 30.0, result.touchdown_error_mm


def test_a_sync_walk_stopped_and_resumed_ends_in_the_state_of_the_straight_walk(libraries) -> None:
    straight = execute_run(WALK, write=False)
    assert straight.completed, straight.drop_events
    assert any(c["prev"] in ("2x", "4x", "6x", "8x") for c in straight.combos)
    seen = {"n": 0}
    first = execute_run(WALK, write=False, run_id="sync-walk", checkpoint_every=10,
                        progress=lambda done, total: seen.__setitem__("n", done), should_stop=lambda: seen["n"] >= 13)
    assert first.stopped and first.catches in (13, 14)
    resumed = resume_run("sync-walk", write=False)
    assert resumed.extra["final_state_sha256"] == straight.extra["final_state_sha256"]
    assert resumed.deterministic_part() == straight.deterministic_part()


# ---- the same runs through the CLI and REST ------------------------------------------------------

def test_the_cli_runs_a_sync_pattern(libraries, tmp_path) -> None:
    env = {**os.environ, "JUGGLING_STUDIO_HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "run", "(6,4x)(4x,6)", "--catches", "12", "--json",
                          "--no-progress"], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["catches"] in (12, 13) and result["drops"] == 0 and result["config"]["patterns"] == ["(6,4x)(4x,6)"]
    assert "4x" in result["catches_by_throw"]


def test_rest_runs_a_sync_pattern_and_a_sync_walk(libraries, start_studio) -> None:
    studio = start_studio("--no-live", "--workers", "1")
    ids = [studio.post("/api/runs", json=body).json()["id"] for body in (
        {"kind": "pattern", "patterns": ["(4,2x)*"], "catches": 10},
        {"kind": "walk", "balls": 4, "max_height": 8, "sync": True, "catches": 10, "seed": 1},
        {"kind": "between", "patterns": ["4", "(4,4)"], "catches": 14})]   # through the first switch's 0.72 s cycle
    bad = studio.post("/api/runs", json={"kind": "sequence", "patterns": ["(4,4)", "4"], "catches": 10})
    assert bad.status_code == 422 and "share a notation" in bad.json()["detail"]
    avoid = studio.post("/api/runs", json={"kind": "pattern", "patterns": ["(4,4)"], "preset": "full+avoid"})
    assert avoid.status_code == 422 and "vanilla patterns only" in avoid.json()["detail"]
    deadline, runs = time.monotonic() + 300, {}
    while time.monotonic() < deadline:
        runs = {i: studio.get(f"/api/runs/{i}").json() for i in ids}
        if all(r["status"] in ("done", "failed") for r in runs.values()):
            break
        time.sleep(0.5)
    for run in runs.values():
        asked = run["result"]["config"]["catches"]
        assert run["status"] == "done" and run["result"]["catches"] in (asked, asked + 1) and run["result"]["drops"] == 0, run
    assert runs[ids[1]]["result"]["config"]["sync"] is True
    assert {"5", "4x"} <= set(runs[ids[2]]["result"]["catches_by_throw"])   # the switch throws were caught
