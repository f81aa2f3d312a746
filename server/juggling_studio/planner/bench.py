"""Planner benchmark: every (previous, incoming, next) triple of vanilla siteswaps with throws {0, 2..9}, or
with `sync` those of sync siteswaps with throws {0, 2, 4, 6, 8, 2x, 4x, 6x, 8x} (`sync_scenarios`).

Per triple: the balls in flight of a representative juggling state (`scenarios`), measured at the
planning time with small seeded errors (5 mm, 2 cm/s), and a start state that is the end of the
library plan of a randomly chosen predecessor cycle (so the warm start never sees its own start
state). The library itself (one solution per triple, from the nominal takeoff state) is built first and cached; building it is
not timed. Timing is the IPOPT call only, pinned to one core.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass

import numpy as np

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner.dynamics_constraints import planner_for_preset
from juggling_studio.planner.hand import HandModel, from_robot
from juggling_studio.planner.scenarios import Scenario, ball_arcs, scenarios
from juggling_studio.planner.solver import Planner
from juggling_studio.planner.sync_scenarios import sync_ball_arcs, sync_scenarios

POS_NOISE = 0.005
VEL_NOISE = 0.02


def pin_one_core() -> int | None:
    """Run on one CPU core (the paper's budget): returns the core, None where unsupported.
    Pinning, not OMP/OPENBLAS variables (numpy is loaded before a command runs, so they would come
    too late); any helper threads of BLAS then share that one core."""
    try:
        core = min(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {core})
        return core
    except (AttributeError, OSError):
        return None


def _noisy(arc: BallArc | None, rng: np.random.Generator) -> BallArc | None:
    """The ball as measured at the planning time (t = 0), with errors: as the sim passes it. (Applied
    at the throw time instead, 2 cm/s moves a 9's catch point by ~4 cm: a throw error, not the
    planner's input noise; with the 10 deg touchdown axis 3 of 422 triples then had no solution.)"""
    if arc is None:
        return None
    p, v = arc.at(0.0)
    return BallArc(0.0, p + rng.normal(0, POS_NOISE, 3), v + rng.normal(0, VEL_NOISE, 3))


@dataclass
class BenchResult:
    combos: int
    success_rate: float
    max_violation: float
    median_ms: float
    p95_ms: float
    max_ms: float
    preset: str
    side: str
    median_iterations: float
    median_overhead_ms: float
    median_cpu_ms: float
    median_eval_ms: float
    library_build_s: float
    warm_fallbacks: int
    failures: list
    sync: bool = False


    def to_dict(self) -> dict:
        return dict(self.__dict__)


def scenario_table(side: str, sync: bool = False) -> tuple[dict[tuple, Scenario], object]:
    """The triples' scenarios and their ball-arc function, vanilla or sync."""
    return (sync_scenarios(side), sync_ball_arcs) if sync else (scenarios(), ball_arcs)


SAVE_EVERY_S = 60.0   # seconds between a library build's saves (a file of 422 triples is ~20 MB; a `full` build
                      # takes ~15 s and saves once, a full+limits one ~10 s a triple)


def build_library(planner: Planner, hands: dict[str, HandModel], preset: str, progress=None,
                  sync: bool = False, keys=None, save_every_s: float = SAVE_EVERY_S) -> float:
    """Solve every missing triple (of `keys`, default all) from the nominal takeoff state (cold, LQ guess);
    seconds taken. Resumable: the library is saved every `save_every_s` seconds and when the build ends or
    is stopped, with the triples that found no solution (`planner.failed`), which a build does not try
    again; so a build stopped and started again makes the library one straight build makes."""
    t0 = time.perf_counter()
    table, arcs_of = scenario_table(planner.side, sync)
    unknown = [k for k in (keys or ()) if tuple(k) not in table]
    if unknown:
        raise ValueError(f"no scenario for the triple(s) {unknown}: a (prev, incoming, next) of "
                         f"{'sync' if sync else 'vanilla'} siteswaps")
    lib_keys = [(k[0], k[1], k[2], preset, ()) for k in (table if keys is None else keys)]
    todo = [k for k in lib_keys if k not in planner.library and k not in planner.failed]
    saved, unsaved = time.perf_counter(), 0
    try:
        for key in todo:
            sc = table[key[:3]]
            inc, others = arcs_of(sc, hands, planner.side)
            q0, qd0, qdd0 = planner.nominal_start(sc.prev)
            plan = planner.plan(CycleRequest(planner.side, q0, qd0, qdd0, sc.prev, sc.next, inc, others,
                                             preset=preset, incoming_throw=sc.incoming or None), warm="lq")
            if key not in planner.library:
                planner.failed[key] = plan.status
            unsaved += 1
            if time.perf_counter() - saved >= save_every_s:
                planner.save_library(sync=True if sync else None)
                saved, unsaved = time.perf_counter(), 0
            if progress:
                progress(1)
    finally:
        if unsaved:
            planner.save_library(sync=True if sync else None)
    return time.perf_counter() - t0


def run(preset: str = "full", side: str = "right", hands: dict[str, HandModel] | None = None,
        seed: int = 0, progress_factory=None, planner: Planner | None = None, sync: bool = False) -> BenchResult:
    pin_one_core()
    hands = hands or {s: from_robot(s) for s in ("left", "right")}
    # a preset with limit rows (full+limits) needs the planner built with them
    planner = planner or planner_for_preset(side, preset, hand=hands[side], compiled="wait")
    table, arcs_of = scenario_table(side, sync)
    bar = progress_factory(len(table), "library") if progress_factory else None
    lib_s = build_library(planner, hands, preset, bar.update if bar else None, sync=sync)
    if bar:
        bar.close()
    rng = np.random.default_rng(seed)
    by_next: dict[int, list] = {}
    for k in table:
        by_next.setdefault(k[2], []).append(k)
    ms, iters, overhead, viol, failures, cpu, evals = [], [], [], [], [], [], []
    fallbacks = 0
    bar = progress_factory(len(table), "bench") if progress_factory else None
    for key, sc in table.items():
        preds = [k for k in by_next.get(sc.prev, []) if (*k, preset, ()) in planner.library]
        pred = preds[rng.integers(len(preds))] if preds else None
        if pred is not None:
            w = planner.library[(*pred, preset, ())].w
            z = w[-12:]
            q0, qd0, qdd0 = z[0:4], z[4:8], z[8:12]
        else:
            q0, qd0, qdd0 = planner.nominal_start(sc.prev)
        inc, others = arcs_of(sc, hands, side)
        req = CycleRequest(side, q0, qd0, qdd0, sc.prev, sc.next, _noisy(inc, rng),
                           [_noisy(a, rng) for a in others], preset=preset, incoming_throw=sc.incoming or None)
        t0 = time.perf_counter()
        plan = planner.plan(req)
        wall = (time.perf_counter() - t0) * 1e3
        ms.append(plan.solve_ms)
        overhead.append(wall - plan.solve_ms)
        cpu.append(plan.solve_cpu_ms)
        evals.append(plan.eval_ms)
        iters.append(plan.iterations)
        viol.append(plan.max_violation)
        fallbacks += plan.attempts > 1
        if not plan.success:
            failures.append({"combo": list(key), "status": plan.status, "violation": plan.max_violation})
        if bar:
            bar.update(1)
    if bar:
        bar.close()
    a = np.asarray(ms)
    return BenchResult(
        combos=len(table), success_rate=1.0 - len(failures) / len(table), max_violation=float(max(viol)),
        median_ms=float(np.median(a)), p95_ms=float(np.percentile(a, 95)), max_ms=float(a.max()),
        preset=preset, side=side, median_iterations=float(np.median(iters)),
        median_overhead_ms=float(np.median(overhead)), median_cpu_ms=float(np.median(cpu)),
        median_eval_ms=float(np.median(evals)), library_build_s=lib_s, warm_fallbacks=fallbacks,
        failures=failures, sync=sync,
    )
