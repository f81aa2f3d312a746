"""`bench sim`: the whole loop's real-time factor against raw MuJoCo stepping of the same scene.

For each cascade (3, 5, 9 balls) the juggler runs `seconds` of simulated time after a short
warm-up (restarting after a drop, so a pattern that drops is still measured); the torques of
every step are recorded, and the same steps are replayed from the same start states open-loop
with `mujoco.rollout` (C, no Python per step): the raw physics cost of those very contacts.
The ratio says what control and planning add. `cpu_ratio` is the same ratio in this process's CPU time
(wall time counts the other processes of a loaded machine; CPU time mostly does not), and the per-beat
figures say where the loop's CPU goes: the physics replayed raw, planning, and the rest (control and checks).
"""

from __future__ import annotations

import time
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

PATTERNS = ("3", "5", "9")
SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _state(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    s = np.zeros(mujoco.mj_stateSize(m, SPEC))
    mujoco.mj_getState(m, d, s, SPEC)
    return s


def bench_sim(seconds: float = 6.0, patterns: tuple[str, ...] = PATTERNS, warmup: float = 0.48,
              planner_factory: Any = None) -> list[dict[str, Any]]:
    from juggling_studio.sim.juggler import Juggler

    rows = []
    juggler = Juggler(planner_factory=planner_factory)
    for pattern in patterns:
        juggler.start(pattern)
        juggler.advance(warmup)
        m, d = juggler.model, juggler.data
        segments: list[tuple[np.ndarray, list]] = []
        sim = wall = plan = cpu = plan_cpu = 0.0
        catches = drops = 0
        plan_ms: list[float] = []
        while sim < seconds - 1e-9:
            if juggler.drops:
                drops += 1
                catches += juggler.catches
                plan_ms += juggler.stats.plan_ms
                juggler.restart()
            juggler.controller.record = []
            segments.append((_state(m, d), juggler.controller.record))
            t_sim, t_plan, n_plans = juggler.time, juggler.plan_wall, len(juggler.stats.plan_ms)
            p_cpu = juggler.plan_cpu
            w0, c0 = time.perf_counter(), time.process_time()
            juggler.advance(seconds - sim)
            wall += time.perf_counter() - w0
            cpu += time.process_time() - c0
            plan_cpu += juggler.plan_cpu - p_cpu
            sim += juggler.time - t_sim
            plan += juggler.plan_wall - t_plan
            plan_ms += juggler.stats.plan_ms[n_plans:]
        catches += juggler.catches
        juggler.controller.record = None
        beats = sim / (juggler.spb * juggler.h)   # the scene's beat, not a typed 0.24
        raw = raw_cpu = 0.0
        steps = 0
        for state0, ctrl in segments:
            if not ctrl:
                continue
            steps += len(ctrl)
            data = mujoco.MjData(m)
            r0, c0 = time.perf_counter(), time.process_time()
            rollout.rollout(m, data, state0, np.array(ctrl)[None])
            raw += time.perf_counter() - r0
            raw_cpu += time.process_time() - c0
        rows.append({
            "pattern": pattern, "balls": int(pattern), "sim_seconds": sim, "wall_seconds": wall,
            "loop_rtf": sim / wall, "raw_rtf": sim / raw if raw > 0 else float("inf"),
            "ratio": raw / wall if wall > 0 else 0.0,
            "plan_seconds": plan, "plan_ms_mean": float(np.mean(plan_ms)) if plan_ms else 0.0,
            "step_us": 1e6 * (wall - plan) / max(steps, 1), "raw_step_us": 1e6 * raw / max(steps, 1),
            "loop_rtf_without_planning": sim / (wall - plan) if wall > plan else float("inf"),
            "catches": catches, "drops": drops,
            "cpu_ratio": raw_cpu / cpu if cpu > 0 else 0.0,
            # CPU ms per beat (0.24 s): the raw physics, planning, and everything else of the loop
            "beat_cpu_ms": {"raw_physics": 1e3 * raw_cpu / beats, "planning": 1e3 * plan_cpu / beats,
                            "control_and_checks": 1e3 * max(cpu - plan_cpu - raw_cpu, 0.0) / beats},
        })
    return rows
