"""The between-knots check (planner/between_knots.py): balls in flight against the planned funnel.

Why it exists: the rows act at the knots only, and the one drop of 188,333 walk catches was a
just-released 4 held at (9)'s 90 mm bound at two knots and hit by its own funnel's rim between them.
These tests show the funnel geometry the check measures against, that a recorded request of that mode
is found (and agrees with an independent fine sampling), that it is repaired by (9) tightened around
the failure, that `baseline` is left as it is, and that a ball leaving from a panel it rests against
(as the sim measures released balls) is no failure.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner import between_knots as bk
from juggling_studio.planner.solver import default_planner
from juggling_studio.robot.scene import SceneParams
from test_planner_core import hands, request  # noqa: F401 - shared module fixtures

pytestmark = pytest.mark.slow

DATA = Path(__file__).parent / "data"
RIM_HIT = DATA / "rim_hit_right_4_9_4.json"


def load_request(path: Path) -> CycleRequest:
    d = json.loads(path.read_text())
    arc = lambda a: BallArc(a["t"], np.array(a["p"]), np.array(a["v"]))  # noqa: E731
    return CycleRequest(d["side"], np.array(d["q0"]), np.array(d["qd0"]), np.array(d["qdd0"]), d["prev_throw"],
                        d["next_throw"], arc(d["incoming"]) if d["incoming"] else None,
                        [arc(a) for a in d["others"]], incoming_throw=d["incoming_throw"])


def released(plan, req: CycleRequest) -> BallArc:
    return next(a for a in req.others if np.linalg.norm(a.at(0.0)[0] - plan.x[0]) < 0.1)


def fine_rim_clearance(planner, plan, arc: BallArc, step: float = 0.0002) -> float:
    """Smallest distance of the ball from the rim's top (the annulus from the panels' flats to their
    corners plus the wall, in the funnel's half plane) minus its radius over the vacant time, one fk at
    a time: independent of the check's vectorised polygon."""
    p = SceneParams()
    s_rim = p.rim_axial - p.ball_centre_axial
    a, t_wall = p.funnel_alpha, p.funnel_wall_thickness
    inner = np.array([s_rim, p.funnel_diameter / 2])
    outer = np.array([s_rim - t_wall * np.sin(a), p.funnel_diameter / 2 / np.cos(np.pi / p.funnel_panels)
                      + t_wall * np.cos(a)])
    out = np.inf
    for t in np.arange(step, 0.2, step):
        q, qd, qdd = plan.sample(t)
        x, _, _, e = planner.hand.fk(q, qd, qdd)
        rel = arc.at(t)[0] - x
        s = rel @ e
        pt = np.array([s, np.sqrt(max(rel @ rel - s * s, 0.0))])
        u = np.clip((pt - inner) @ (outer - inner) / ((outer - inner) @ (outer - inner)), 0.0, 1.0)
        out = min(out, float(np.linalg.norm(pt - inner - u * (outer - inner))) - p.ball_radius)
    return out


def test_funnel_profile_matches_the_scene() -> None:
    p = SceneParams()
    seat, _ = bk.FUNNEL.clearance(np.array([0.0]), np.array([0.0]))
    assert seat[0] == pytest.approx(p.funnel_gap, abs=1e-6)        # a resting ball clears the walls by the gap
    rim_edge = np.hypot(p.funnel_diameter / 2, p.rim_axial - p.ball_centre_axial)
    c, face = bk.FUNNEL.clearance(np.array([p.rim_axial - p.ball_centre_axial + 0.05]), np.array([0.0]))
    assert c[0] == pytest.approx(np.hypot(0.05, p.funnel_diameter / 2) - p.ball_radius, abs=1e-6) and not face[0]
    # a ball beside the rim, in the direction of its edge, at (9)'s 90 mm bound touches it
    u = np.array([p.rim_axial - p.ball_centre_axial, p.funnel_diameter / 2]) / rim_edge
    c, face = bk.FUNNEL.clearance(np.array([0.09 * u[0]]), np.array([0.09 * u[1]]))
    assert c[0] < 0.0 and not face[0]
    far, _ = bk.clearances(np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([[0.0, 0.5, 0.0]]))
    assert far[0] > 0.3


@pytest.fixture
def recorded_bound(monkeypatch):
    """(9)'s bound for the just-released ball as it was when the mode was recorded (0.09 m, below the rim's
    93.3 mm reach): the check and its repair are tested where the mode happens."""
    from juggling_studio.planner import constraints

    monkeypatch.setattr(constraints, "D_IN_HAND", 0.09)


def test_the_released_ball_bound_clears_the_rim_without_a_repair() -> None:
    """The cause fixed: at today's bound (rim reach + 6.7 mm) the recorded request plans clear of the rim."""
    from juggling_studio.planner.constraints import D_IN_HAND

    planner = default_planner("right")
    req = load_request(RIM_HIT)
    plan = planner.plan(req)
    assert D_IN_HAND >= 0.0933 + 0.005
    assert plan.success and not plan.between["failures"] and "repaired" not in plan.between
    assert fine_rim_clearance(planner, plan, released(plan, req)) > 0.005


def test_recorded_rim_hit_is_found_where_the_fine_sampling_finds_it(monkeypatch, recorded_bound) -> None:
    monkeypatch.setattr(bk, "REPAIRED_PRESETS", frozenset())
    planner = default_planner("right")
    req = load_request(RIM_HIT)
    plan = planner.plan(req)
    assert plan.success and "repaired" not in plan.between
    (fail,) = plan.between["failures"]
    assert fail["ball"] == "released" and 0.08 < fail["t"] < 0.12 and fail["clearance"] < -0.0005
    # at the knots (9) holds: the released ball is at or beyond its bound, the rim is met between them
    assert min(plan.record("premature-contact").margins) > -1e-6
    assert abs(fine_rim_clearance(planner, plan, released(plan, req)) - fail["clearance"]) < 0.0005


def test_recorded_rim_hit_is_repaired_by_tightening_premature_contact(recorded_bound) -> None:
    planner = default_planner("right")
    req = load_request(RIM_HIT)
    plan = planner.plan(req)
    b = plan.between
    assert plan.success and b["repaired"] and not b["failures"] and 1 <= b["rounds"] <= bk.MAX_ROUNDS, b
    assert b["first"]["failures"] and b["rim_clearance"] > 0.005
    assert fine_rim_clearance(planner, plan, released(plan, req)) > 0.005
    assert plan.record("premature-contact").enforced and plan.approach["depth"] >= 0.0


def test_baseline_is_not_repaired(recorded_bound) -> None:
    planner = default_planner("right")
    plan = planner.plan(replace(load_request(RIM_HIT), preset="baseline"))
    assert plan.success and plan.between is not None and "repaired" not in plan.between


def test_a_ball_leaving_from_the_panel_it_rests_on_passes(hands) -> None:  # noqa: F811
    """The sim measures released balls pressed 1-2 mm off the axis against a panel: starting there is
    no failure, nor is the wall contact it leaves along (counted as a face contact, not a rim hit)."""
    planner = default_planner("right")
    req = request(planner, hands, 9, 5, 9)
    x0, _, _, e0 = planner.hand.fk(req.q0)
    side = np.cross(e0, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    arc = next(a for a in req.others if np.linalg.norm(a.at(0.0)[0] - x0) < 0.1)
    b0, v0 = arc.at(0.0)
    req.others[req.others.index(arc)] = BallArc(0.0, b0 + 0.0015 * side, v0)
    plan = planner.plan(req)
    assert plan.success and plan.between["by_ball"]["released"] < 0.0    # it starts against the wall
    assert not plan.between["failures"], plan.between


def test_check_costs_one_fk_map_per_plan_and_skips_far_steps(hands) -> None:  # noqa: F811
    """Only steps where a ball passes within NEAR of the site are sampled (why the check is cheap)."""
    planner = default_planner("right")
    req = request(planner, hands, 5, 5, 5)
    plan = planner.plan(req)
    arcs = list(req.others) + [req.incoming]
    steps = bk._near_steps(plan, np.stack([a.at(plan.t[:13])[0] for a in arcs]))
    assert 0 < len(steps) < 12
    assert plan.between is not None and not plan.between["failures"]
