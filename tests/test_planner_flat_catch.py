"""Flat catches (the sync 2x): the dwell must pull a ball that rebounds off the seat back into it.

Why: a 2x flies level (65-75 deg from the vertical at its touchdown), so its catching funnel is tilted ~60 deg,
where gravity alone pulls a ball down the lower wall at ~1 m/s^2, and the plans held roll-out (12) at its edge
(1 m/s^2) all dwell. A ball caught at 3.6-4 m/s rebounds off the seat at ~0.6 m/s: in MuJoCo it climbed
38-40 mm up the wall, was still moving at the release and left 0.17-0.47 m/s off; the three sync walks that
ended early (seeds 1, 3, 7) each began with one such catch (docs/simulation.md). These tests take the three
recorded requests, integrate a 0.6 m/s rebound along the planned hand's worst wall, and show that it is back
in the seat before the takeoff with the flat margin and not without it; and that the flat margin meets the
2x only: no vanilla library triple arrives flat, so the vanilla library keeps its key and plans.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from juggling_studio.planner import BallArc, CycleRequest, constraints
from juggling_studio.planner.constraints import ALPHA, FLAT_CATCH_DEG, descent_deg
from juggling_studio.planner.hand import from_robot
from juggling_studio.planner.scenarios import ball_arcs, scenarios
from juggling_studio.planner.solver import default_planner
from juggling_studio.planner.sync_scenarios import sync_ball_arcs, sync_scenarios
from juggling_studio.planner.timing import K_TO, KNOT_TIMES, T_TD
from juggling_studio.siteswap.timing import GRAVITY

pytestmark = pytest.mark.slow

DATA = Path(__file__).parent / "data"
RECORDED = sorted(DATA.glob("sync_walk_seed*_flat_catch_*.json"))
REBOUND = 0.6      # m/s off the seat: the largest measured in MuJoCo after a flat catch (3.6-4 m/s closing)
STEP = 0.001       # s: the physics step


def recorded_request(path: Path) -> CycleRequest:
    d = json.loads(path.read_text())
    arc = lambda a: BallArc(a["t"], np.array(a["p"]), np.array(a["v"]))  # noqa: E731
    return CycleRequest(d["side"], np.array(d["q0"]), np.array(d["qd0"]), np.array(d["qdd0"]), d["prev_throw"],
                        d["next_throw"], arc(d["incoming"]), [arc(a) for a in d["others"]],
                        incoming_throw=d["incoming_throw"])


def wall_pull(planner, plan, ts: np.ndarray) -> np.ndarray:
    """Acceleration (m/s^2) that pulls a ball down the funnel's worst wall (20 deg off the axis) at each time:
    the apparent gravity g - x_dd split along the axis and across it, as a free ball in the hand feels it."""
    out = []
    for q, qd, qdd in zip(*plan.sample_many(ts)):
        _, _, xdd, e = planner.hand.fk(q, qd, qdd)
        w = GRAVITY - xdd
        axial = float(e @ w)
        lateral = float(np.linalg.norm(w - axial * e))
        out.append(-axial * math.cos(ALPHA) - lateral * math.sin(ALPHA))
    return np.array(out)


def rebound_return(pull: np.ndarray, v0: float = REBOUND) -> tuple[float | None, float]:
    """(time after the touchdown when a ball leaving the seat at v0 is back on it, or None; its highest climb)."""
    s, v, top = 0.0, v0, 0.0
    for i, a in enumerate(pull):
        v -= a * STEP
        s += v * STEP
        top = max(top, s)
        if s <= 0.0:
            return (i + 1) * STEP, top
    return None, top


@pytest.fixture(scope="module")
def planners():
    return {s: default_planner(s) for s in ("left", "right")}


@pytest.mark.parametrize("path", RECORDED, ids=[p.stem for p in RECORDED])
def test_a_rebound_off_a_recorded_flat_catch_is_back_in_the_seat_before_the_takeoff(planners, path, monkeypatch) -> None:
    req = recorded_request(path)
    planner = planners[req.side]
    ts = np.arange(T_TD, KNOT_TIMES[K_TO] - 1e-9, STEP)
    dwell = KNOT_TIMES[K_TO] - T_TD
    plan = planner.plan(req)
    assert plan.success, plan.status
    back, top = rebound_return(wall_pull(planner, plan, ts))
    assert back is not None and back < dwell - 0.03 and top < 0.03, (back, top)   # seated 30 ms before the release
    # the cause, recorded: at the seated ball's margin the rebound is still climbing at the release
    monkeypatch.setattr(constraints, "FLAT_ROLLOUT_MARGIN", constraints.ROLLOUT_MARGIN)
    before = planner.plan(req, warm="lq")
    assert before.success, before.status
    back, top = rebound_return(wall_pull(planner, before, ts))
    assert back is None or back > dwell - 0.03, (back, top)


def test_only_the_sync_2x_arrives_flat_no_vanilla_library_triple_does() -> None:
    hands = {s: from_robot(s) for s in ("left", "right")}
    for side in hands:
        for key, sc in scenarios().items():
            incoming, _ = ball_arcs(sc, hands, side)
            if incoming is not None:
                assert descent_deg(incoming.at(T_TD)[1]) < FLAT_CATCH_DEG - 10, (side, key)   # a 2: 44 deg
        for key, sc in sync_scenarios(side).items():
            incoming, _ = sync_ball_arcs(sc, hands, side)
            if incoming is not None:
                flat = descent_deg(incoming.at(T_TD)[1]) >= FLAT_CATCH_DEG
                assert flat == (key[1] == "2x"), (side, key)
