"""Between the two worlds (issue 13 item 3): the slots, the held ball and the switch throws of a run that goes
back and forth between a vanilla and a sync pattern (sim/between.py, sim/timeline.py's BetweenTimeline), and
the planner's cycles next to a switch (0.48 s ones, with the switch's throws)."""

from __future__ import annotations

import numpy as np
import pytest

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.throws import (
    is_crossing_even, is_straight_odd, parse_robot_throw, throw_code, throw_crosses, throw_from_code, throw_height,
)
from juggling_studio.siteswap.timing import Timing, hand_of_beat
from juggling_studio.sim.between import BetweenThrowStream, check_between, sync_to_vanilla, vanilla_to_sync
from juggling_studio.sim.timeline import BetweenTimeline, SyncTimeline, VanillaTimeline

TIMING = Timing()
SPB = 240


def test_straight_odds_are_throws_that_return() -> None:
    assert throw_height("5s") == 5 and not throw_crosses("5s") and is_straight_odd("5s")
    assert not is_crossing_even("5s") and is_crossing_even("4x") and throw_crosses("4x") and throw_crosses(5)
    for t in (0, 4, 5, "4x", "5s", "3s", "8x"):
        assert throw_from_code(throw_code(t)) == t
        assert parse_robot_throw(str(t)) == t
    with pytest.raises(ValueError, match="straight odd"):
        throw_height("4s")


@pytest.mark.parametrize("sync_first", [False, True])
def test_between_timeline_without_switches_is_the_plain_one(sync_first: bool) -> None:
    plain = (SyncTimeline if sync_first else VanillaTimeline)(TIMING, SPB)
    mixed = BetweenTimeline(TIMING, SPB, sync_first, [])
    throws = [2, 3, 4, 5, 6, 7, 8, 9] if not sync_first else [2, 4, 6, 8, "2x", "4x", "6x", "8x"]
    for slot in range(-6, 40):
        assert mixed.time(slot) == plain.time(slot) and mixed.step(slot) == plain.step(slot)
        assert mixed.first_slot(slot) == plain.first_slot(slot)
        if plain.first_slot(slot) == slot:   # an instant is asked for by its first slot
            assert mixed.slots_at(slot) == plain.slots_at(slot)
        assert mixed.launch_slots(slot) == plain.launch_slots(slot)
        assert not mixed.is_hole(slot) and mixed.next_takeoff(slot) == slot + 2
        for a in throws:
            assert mixed.lands(slot, a) == plain.lands(slot, a)


def _dry_run(patterns: list[str], slots: int) -> dict:
    """Hand the stream's throws out slot by slot as the juggler does, with its bookkeeping (due balls by
    slot, landings asked of the timeline), and return what each hand did."""
    stream = BetweenThrowStream(patterns, 8)
    tl = BetweenTimeline(TIMING, SPB, stream.sync, stream.switches)
    due = {j: j for j in range(stream.balls)}
    thrown: dict[int, tuple[int, object]] = {}   # ball -> (slot, throw) of its current flight
    takeoffs: dict[str, list[float]] = {"left": [], "right": []}
    catches = []   # (hand, touchdown time, this takeoff time)
    for slot in range(slots):
        throw = stream.next_throw()
        if tl.is_hole(slot):
            assert throw == 0 and slot not in due, (slot, throw)
            continue
        hand, now = hand_of_beat(slot), tl.time(slot)
        takeoffs[hand].append(now)
        ball = due.pop(slot, None)
        assert (ball is None) == (throw == 0), (slot, throw, ball)
        if ball is None:
            continue
        if ball in thrown:
            t_slot, t_throw = thrown[ball]
            catches.append((hand, tl.touchdown_time(t_slot, slot, t_throw), now))
        lands = tl.lands(slot, throw)
        assert lands not in due and lands > slot
        due[lands] = ball
        thrown[ball] = (slot, throw)
    return {"stream": stream, "timeline": tl, "takeoffs": takeoffs, "catches": catches}


CASES = [["4", "(4,4)"], ["(4,4)", "4"], ["3", "(4,2x)*"], ["423", "(4,2)"], ["53", "(6x,2x)"],
         ["(4,2x)*", "522"]]


@pytest.mark.parametrize("patterns", CASES, ids=" ".join)
def test_every_switch_holds_one_ball_for_one_longer_cycle(patterns: list[str]) -> None:
    out = _dry_run(patterns, 240)
    switches = [s for s in out["stream"].switches if s + 4 < 240]   # (the stream decides some ahead)
    assert len(switches) >= 8   # 240 slots go back and forth several times
    cycles = {h: np.round(np.diff(t), 9) for h, t in out["takeoffs"].items()}
    assert set(cycles["right"]) == {0.48}                      # the right hand keeps its phase
    assert set(cycles["left"]) <= {0.48, 0.72}
    long_cycles = int(np.sum(cycles["left"] == 0.72))
    assert long_cycles == len(switches)   # one per switch
    for hand, touchdown, takeoff in out["catches"]:
        before = max(t for t in out["takeoffs"][hand] if t < takeoff)
        assert touchdown - before == pytest.approx(TIMING.beat)          # every catch 0.24 s into its cycle
        held = round(takeoff - touchdown, 9)
        assert held in (TIMING.dwell, 2 * TIMING.dwell)                  # 0.24 s, or held 0.48 s
        assert (held == 2 * TIMING.dwell) == (round(takeoff - before, 9) == 0.72)


def test_four_balls_switch_with_a_five_and_a_straight_five() -> None:
    """4 -> (4,4): the left hand's last vanilla throw is a 5 and the right's first sync one a 4x (one throw pair
    into (4,4), as with a straight 5 and a 4, but with throws the robot already makes); back, the left hand's
    last sync throw is a straight 5 ("5s") into the 4 cascade."""
    out = _dry_run(["4", "(4,4)"], 60)
    stream, tl = out["stream"], out["timeline"]
    forward, back = stream.switches[:2]
    again = BetweenThrowStream(["4", "(4,4)"], 8)
    throws = [again.next_throw() for _ in range(back + 4)]
    assert throws[forward] == 5 and throws[forward + 1] == "4x" and throws[forward + 2] == 0
    assert tl.is_hole(forward + 2) and tl.next_takeoff(forward) == forward + 4
    assert tl.time(forward + 4) - tl.time(forward) == pytest.approx(0.72)
    assert throws[back] == "5s" and throws[back - 1] == 4
    assert tl.time(back + 2) - tl.time(back) == pytest.approx(0.72)
    assert set(throws[forward + 3:back - 1]) == {4}   # (4,4) in between


def test_switch_options_follow_from_the_states() -> None:
    # vanilla ground of 4 at left slot 9: the ball due at 11 is held to 12; a 5 or a straight 5 land free
    opts = dict(vanilla_to_sync(4, 9))
    assert set(opts) == {5, 7, "5s", "7s"}   # a 9 lands 4 throw pairs on: above the sync graph's height 8
    # sync states at beat 10 (bit 2j + hand, left 0): a 5 leaves the right hand 3 balls and the left the held
    # one; a straight 5 two each (right: pairs 0, 1; left: the held ball at pair 1 and the 5 at pair 2)
    assert opts[5] == 0b101110 and opts["5s"] == 0b011110
    assert vanilla_to_sync(5, 9) == []   # a fifth ball would reach the left hand at its takeoff
    # sync ground of 4 at beat 20: the right's 4 and the left's straight 5 give the vanilla ground at 22
    pairs = {(r, t): m for r, t, m in sync_to_vanilla(0b1111, 20)}
    assert pairs[(4, "5s")] == 0b1111


@pytest.mark.parametrize("patterns, match", [
    (["5", "(6,4)"], "ground state"), (["330", "(4,0)"], "holds no ball"), (["3", "(4,4)"], "keeps the balls"), (["3", "423"], "a vanilla and a sync"),
])
def test_refused_with_the_reason(patterns: list[str], match: str) -> None:
    with pytest.raises(SiteswapError, match=match):
        check_between(patterns)


# ---- the planner's 0.48 s cycles next to a switch (the real compiled solver, from the LQ guess) ------------
@pytest.fixture(scope="module")
def planners() -> dict:
    from juggling_studio.planner import Planner

    out = {side: Planner(side) for side in ("left", "right")}
    for p in out.values():
        p.auto_library = False   # a failure must fail here, not build (and save) a library
    return out


@pytest.mark.parametrize("side, prev, thrower, incoming, nxt", [
    ("left", 4, "left", 4, "5s"),     # (4,4) -> 4: the left hand's last sync cycle ends with the straight 5
    ("left", 4, "left", "5s", 4),     # ... and its first vanilla cycle after the hold catches it
    ("right", "4x", "left", 5, 4),    # 4 -> (4,4): the right hand catches the left's last vanilla 5 after its 4x
])
def test_cycles_next_to_a_switch_solve(planners: dict, side: str, prev, thrower: str, incoming, nxt) -> None:
    from juggling_studio.planner import BallArc, CycleRequest
    from juggling_studio.robot import switches

    planner = planners[side]
    flight = TIMING.flight_time(throw_height(incoming))
    arc = BallArc(TIMING.beat - flight, switches.takeoff_pos(thrower, incoming),
                  switches.takeoff_velocity(thrower, incoming))   # touches down 0.24 s into the cycle
    q0, qd0, qdd0 = planner.nominal_start(prev)
    plan = planner.plan(CycleRequest(side=side, q0=q0, qd0=qd0, qdd0=qdd0, prev_throw=prev, next_throw=nxt,
                                     incoming=arc, incoming_throw=incoming), warm="lq")
    assert plan.success and plan.max_violation <= 1e-6, (plan.status, plan.max_violation)
    # it throws nxt: hand at the takeoff point with eq. (1)'s velocity for the catching hand's touchdown point
    np.testing.assert_allclose(plan.x[-1], switches.takeoff_pos(side, nxt), atol=1e-6)
    np.testing.assert_allclose(plan.xd[-1], switches.takeoff_velocity(side, nxt), atol=1e-6)
    # and caught the ball where its arc is at t = 0.24 s
    np.testing.assert_allclose(plan.x[12], arc.at(TIMING.beat)[0], atol=1e-6)


# ---- the 0.72 s cycle of a switch (its own 36-knot compiled solver, from the LQ guess) ----------------------
@pytest.mark.parametrize("prev", [5, "5s"])   # 4 -> (4,4): after the left's vanilla 5; (4,4) -> 4: its straight 5
def test_the_long_cycle_holds_its_ball_and_throws(prev) -> None:
    from juggling_studio.planner import BallArc, CycleRequest, Planner
    from juggling_studio.planner.timing import LONG_GRID, T_CYCLE
    from juggling_studio.robot import switches

    planner = Planner("left", grid=LONG_GRID)
    default = Planner("left")
    assert planner._name != default._name and planner._library_key != default._library_key   # its own cache
    flight = TIMING.flight_time(4)
    arc = BallArc(TIMING.beat - flight, switches.takeoff_pos("left", 4), switches.takeoff_velocity("left", 4))
    q0, qd0, qdd0 = planner.nominal_start(prev)
    plan = planner.plan(CycleRequest(side="left", q0=q0, qd0=qd0, qdd0=qdd0, prev_throw=prev, next_throw=4,
                                     incoming=arc, incoming_throw=4), warm="lq")
    assert plan.success and plan.max_violation <= 1e-6, (plan.status, plan.max_violation)
    assert len(plan.t) == 37 and plan.duration == pytest.approx(1.5 * T_CYCLE)
    np.testing.assert_allclose(plan.x[12], arc.at(TIMING.beat)[0], atol=1e-6)   # caught 0.24 s in
    np.testing.assert_allclose(plan.x[36], switches.takeoff_pos("left", 4), atol=1e-6)   # thrown at 0.72 s
    np.testing.assert_allclose(plan.xd[36], switches.takeoff_velocity("left", 4), atol=1e-6)
    rollout = plan.record("roll-out")
    assert rollout.steps == list(range(12, 36)) and min(rollout.margins) >= -1e-6   # held in the funnel 0.48 s
    q_end, _, _ = plan.sample(plan.duration)
    np.testing.assert_allclose(q_end, plan.q[-1], atol=1e-12)


# ---- the flight: 4 -> (4,4) -> 4 in MuJoCo with the real planners -----------------------------------------
def test_four_to_sync_and_back_is_juggled() -> None:
    """Through two switches and into the 4 again with no drop: every catch is a ball the physics put in the
    funnel, each switch's long cycle planned on the 0.72 s grid, the held ball caught 0.24 s into it."""
    from juggling_studio.sim.juggler import Juggler

    juggler = Juggler(sync=True)
    juggler.start_stream(lambda: BetweenThrowStream(["4", "(4,4)"], 8), "4 <-> (4,4)")
    tl = juggler.timeline
    assert isinstance(tl, BetweenTimeline) and tl.switches is juggler.stream.switches
    events = []

    def going() -> bool:
        events.extend(juggler.poll_events())
        return len(tl.switches) < 2 or juggler.beat < tl.switches[1] + 12

    juggler.run_until(going)
    events.extend(juggler.poll_events())
    assert not juggler.drops, juggler.drops
    forward, back = tl.switches[:2]
    catches = [e for e in events if e.kind == "catch"]
    assert len(catches) == juggler.catches >= 25   # (slot 33: 4 balls from slot 4 on, less the hole)
    thrown = {e.beat: e.throw for e in events if e.kind == "throw"}
    assert thrown[forward] == 5 and thrown[forward + 1] == "4x" and thrown[back] == "5s"
    assert forward + 2 not in thrown   # the hole: no takeoff
    # each long cycle ends in a takeoff of a ball it caught: the held ball, caught at the slot after it
    caught_at = {e.beat: e for e in catches}
    for switch in (forward, back):
        nxt = tl.next_takeoff(switch)
        assert tl.time(nxt) - tl.time(switch) == pytest.approx(0.72)
        assert caught_at[nxt].hand == "left"
    long_plans = juggler.long_planners["left"].recent
    assert {k[:3] for k in long_plans} == {(5, 4, 4), ("5s", 4, 4)}


def test_runs_take_a_between_of_both_notations() -> None:
    from juggling_studio.sim.runs import RunConfig, RunConfigError, check_config, make_stream_factory

    config = RunConfig(kind="between", patterns=("4", "(4,4)"))
    assert config.between_notations and config.is_sync
    stream = make_stream_factory(config, check_config(config))()
    assert isinstance(stream, BetweenThrowStream) and not stream.sync   # starts in the 4
    with pytest.raises(RunConfigError, match="ground state"):
        check_config(RunConfig(kind="between", patterns=("5", "(6,4)")))
    with pytest.raises(RunConfigError, match="torque limits"):
        check_config(RunConfig(kind="between", patterns=("4", "(4,4)"), torque_limits=True))
    with pytest.raises(RunConfigError, match="share a notation"):   # a sequence of both: only between flies it
        check_config(RunConfig(kind="sequence", patterns=("4", "(4,4)", "4")))
