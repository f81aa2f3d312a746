"""`bench sim`: the whole loop's real-time factor against raw MuJoCo stepping of the same scene.

For each cascade (3, 5, 9 balls) the juggler runs `seconds` of simulated time after a one-second
warm-up; the torques of every step are recorded, and the same steps are then replayed from the
same start state open-loop with `mujoco.rollout` (C, no Python per step): the raw physics cost of
exactly those contacts. The ratio says what control and planning add.
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

PATTERNS = ("3", "5", "9")


def bench_sim(seconds: float = 6.0, patterns: tuple[str, ...] = PATTERNS, warmup: float = 1.0,
              planner_factory: Any = None) -> list[dict[str, Any]]:
    from server.sim.juggler import Juggler

    rows = []
    juggler = None
    for pattern in patterns:
        if juggler is None:
            juggler = Juggler(planner_factory=planner_factory)
        juggler.start(pattern)
        juggler.advance(warmup)
        m, d = juggler.model, juggler.data
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state0 = np.zeros(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state0, spec)
        t0_sim, plan0, catches0 = juggler.time, juggler.plan_wall, juggler.catches
        juggler.controller.record = []
        wall0 = time.perf_counter()
        juggler.advance(seconds)
        wall = time.perf_counter() - wall0
        ctrl = np.array(juggler.controller.record)
        juggler.controller.record = None
        sim = juggler.time - t0_sim
        plan = juggler.plan_wall - plan0
        steps = len(ctrl)
        data = mujoco.MjData(m)
        raw0 = time.perf_counter()
        rollout.rollout(m, data, state0, ctrl[None], initial_warmstart=np.asarray(d.qfrc_warmstart)[None] * 0)
        raw = time.perf_counter() - raw0
        plans = juggler.stats.plan_ms
        rows.append({
            "pattern": pattern, "balls": int(pattern), "sim_seconds": sim, "wall_seconds": wall,
            "loop_rtf": sim / wall, "raw_rtf": sim / raw if raw > 0 else float("inf"),
            "ratio": (sim / wall) / (sim / raw) if raw > 0 else 0.0,
            "plan_seconds": plan, "plan_ms_mean": float(np.mean(plans)) if plans else 0.0,
            "step_us": 1e6 * (wall - plan) / max(steps, 1), "raw_step_us": 1e6 * raw / max(steps, 1),
            "loop_rtf_without_planning": sim / (wall - plan) if wall > plan else float("inf"),
            "catches": juggler.catches - catches0, "dropped": bool(juggler.drops),
        })
    return rows
