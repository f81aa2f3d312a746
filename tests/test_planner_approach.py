"""The solver's approach check: does the planned ball pass the seat between the knots before the touchdown?

Why it exists: the rows act at the knots only, 20 ms apart, and a 9-ball falls 19 cm in that time.
Every remaining drop of the 5-ball walks is a 9-catch whose plan lets the ball pass the seat between
knots 10 and 12 and meets it again, velocity matched, at the touchdown (docs/simulation.md). The check
samples that window every 2 ms and reports it with each catch plan, and such a plan is solved again
without pre-touchdown (8), whose exact parallel velocities pushed the optimum to match the ball's
velocity. These tests show that a request recorded from a walk is found and repaired, that the check
agrees with an independent fine sampling, that the baseline is left as it is, and that the nominal plan
of the same throw triple passes.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner import approach
from juggling_studio.planner.approach import APPROACH_TIMES
from juggling_studio.planner.solver import default_planner
from test_planner_core import hands, request  # noqa: F401 - shared module fixtures

pytestmark = pytest.mark.slow

RECORDED = Path(__file__).parent / "data" / "walk_seed2_beat439_5_9_2.json"


def recorded_request() -> CycleRequest:
    d = json.loads(RECORDED.read_text())
    arc = lambda a: BallArc(a["t"], np.array(a["p"]), np.array(a["v"]))  # noqa: E731
    return CycleRequest(d["side"], np.array(d["q0"]), np.array(d["qd0"]), np.array(d["qdd0"]), d["prev_throw"],
                        d["next_throw"], arc(d["incoming"]), [arc(a) for a in d["others"]],
                        incoming_throw=d["incoming_throw"])


def fine_depth(planner, plan, incoming: BallArc, step: float = 0.0005) -> float:
    """Smallest depth of the ball above the seat over the check's window, sampled at 0.5 ms, one fk at a time."""
    ts = np.arange(APPROACH_TIMES[0], APPROACH_TIMES[-1] + 1e-9, step)
    out = []
    for t, q, qd, qdd in zip(ts, *plan.sample_many(ts)):
        x, _, _, e = planner.hand.fk(q, qd, qdd)
        b, _ = incoming.at(t)
        out.append(float(e @ (b - x)))
    return min(out)


def test_recorded_pass_through_is_found_and_repaired_without_pre_touchdown() -> None:
    planner = default_planner("left")
    req = recorded_request()
    plan = planner.plan(req)
    assert plan.success
    check = plan.approach
    first = check["first"]
    assert first["depth"] < -0.005 and first["closing"] < 0.0   # ~12 mm past the seat, the hand ahead of the ball
    assert check["repaired"] and check["depth"] >= 0.0 and check["closing"] > 1.0, check
    assert not plan.record("pre-touchdown").enforced and plan.record("touchdown-axis").enforced
    assert abs(fine_depth(planner, plan, req.incoming) - check["depth"]) < 0.002


def test_repair_starts_from_the_first_plan_and_finds_the_same_optimum() -> None:
    """The repair's SQP starts from the first plan's solution (same start, same ball, one row fewer); solved
    without that hint, from the planner's own chain, the repaired problem has the same optimum."""
    planner = default_planner("left")
    req = recorded_request()
    plan = planner.plan(req)
    assert plan.approach["repaired"] and plan.warm_start == "hint", plan.warm_start
    fresh = default_planner("left")
    alone = fresh.plan(replace(req, disabled=frozenset({"pre-touchdown"})))
    assert alone.success and alone.warm_start != "hint"
    assert np.max(np.abs(alone.jerk - plan.jerk)) < 1e-3 * max(1.0, float(np.max(np.abs(plan.jerk))))


def test_check_agrees_with_fine_sampling_on_the_unrepaired_plan(monkeypatch) -> None:
    monkeypatch.setattr(approach, "REPAIRED_PRESETS", frozenset())
    planner = default_planner("left")
    req = recorded_request()
    plan = planner.plan(req)
    assert plan.success and "repaired" not in plan.approach
    assert plan.record("pre-touchdown").enforced
    fine = fine_depth(planner, plan, req.incoming)
    assert fine < -0.005 and abs(fine - plan.approach["depth"]) < 0.002


def test_baseline_and_an_explicit_switch_are_not_repaired() -> None:
    planner = default_planner("left")
    req = recorded_request()
    base = planner.plan(replace(req, preset="baseline"))
    assert base.success and "repaired" not in base.approach
    off = planner.plan(replace(req, disabled=frozenset({"pre-touchdown"})))
    assert off.success and "repaired" not in off.approach and off.approach["depth"] >= 0.0


def test_nominal_plan_of_the_same_triple_keeps_the_ball_above_the_seat(hands) -> None:  # noqa: F811
    planner = default_planner("right")
    req = request(planner, hands, 5, 9, 2)
    plan = planner.plan(req)
    assert plan.success and plan.approach is not None
    assert plan.approach["depth"] >= 0.0 and plan.approach["closing"] > 0.0, plan.approach


def test_empty_hand_plans_carry_no_check(hands) -> None:  # noqa: F811
    planner = default_planner("right")
    plan = planner.plan(request(planner, hands, 3, 0, 0))
    assert plan.success and plan.approach is None


def test_a_repair_key_seeds_from_the_presets_library() -> None:
    """A key with pre-touchdown off has next to no library entries of its own: its homotopy seeds are the
    preset's nearest triples (its own switches first), and it never triggers the whole-library build."""
    planner = default_planner("left")
    key = (0, 9, 7, "full", ("pre-touchdown",))
    planner.library = {k: v for k, v in planner.library.items() if not k[4]}   # the library as a build makes it
    near = planner._neighbours(key, None)
    assert len(near) == 3
    by_id = {id(v): k for k, v in planner.library.items()}
    keys = [by_id[id(s)] for s in near]
    assert keys[0] == (0, 9, 7, "full", ()), keys   # the same triple with every switch on: the nearest seed
    assert all(k[3] == "full" and k[1] > 0 for k in keys), keys
