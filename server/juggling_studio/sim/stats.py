"""What a run measures besides catches and drops, beat by beat, summarized JSON-ready."""

from __future__ import annotations

from array import array
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from juggling_studio.siteswap.throws import throw_order, triple_order


class PlanLike(Protocol):
    success: bool
    solve_ms: float
    jerk: np.ndarray

    def sample_many(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass
class Tally:
    """Count, mean and maximum of a stream of figures in constant memory (a million-catch run would
    otherwise keep millions of Python floats, and pickle them into every checkpoint)."""

    count: int = 0
    total: float = 0.0
    largest: float = float("-inf")

    def add(self, value: float) -> None:
        self.count += 1
        self.total += value
        self.largest = max(self.largest, value)

    def summary(self) -> dict:
        return {"count": self.count, "mean": self.total / self.count if self.count else 0.0,
                "max": self.largest if self.count else 0.0}


def _by_throw(item: tuple) -> tuple:
    """Sort per-throw figures by throw: vanilla heights as ints sort, a sync crossing even after its straight one."""
    return throw_order(item[0])


def _plan_times() -> array:
    return array("f")   # 4 bytes a plan (float32: ms to 7 digits), percentiles over any run length


@dataclass
class RunStats:
    """What a run measures besides catches and drops (JSON-ready via `summary`), in memory that
    grows by 4 bytes a plan at most: a long walk's resident memory stays flat."""

    plan_ms: array = field(default_factory=_plan_times)
    plan_failures: int = 0
    combos: Counter = field(default_factory=Counter)
    touchdown_mm: dict[int, Tally] = field(default_factory=lambda: defaultdict(Tally))
    catches_by_throw: Counter = field(default_factory=Counter)
    catch_mm: dict[int, Tally] = field(default_factory=lambda: defaultdict(Tally))
    launch_mm_s: dict[int, Tally] = field(default_factory=lambda: defaultdict(Tally))
    approach: Counter = field(default_factory=Counter)   # catch plans / ball past the seat / repaired
    touches: Counter = field(default_factory=Counter)    # balls touched by an arm in flight: caught / dropped
    between: Counter = field(default_factory=Counter)    # plans checked / a ball meets the funnel / repaired
    # how each plan was found: "<warm start>:sqp" or "<warm start>:ipopt" (planner/solver.py's tries):
    # the counts say where planning time goes whatever the machine's load
    plan_paths: Counter = field(default_factory=Counter)

    def __setstate__(self, state: dict) -> None:
        # a checkpoint written before a field was added resumes with that field empty
        self.__dict__.update({"plan_paths": Counter(), **state})

    def touched(self, throw: int, caught: bool) -> None:
        self.touches["caught" if caught else "dropped"] += 1
        self.touches[f"throw_{throw}"] += 1

    def plan(self, plan: PlanLike) -> None:
        self.plan_ms.append(float(plan.solve_ms))
        self.plan_failures += 0 if plan.success else 1
        how = getattr(plan, "warm_start", None)
        if how is not None:
            solver = "sqp" if getattr(plan, "status", "") == "SQP_Converged" else "ipopt"
            self.plan_paths[f"{how}:{solver}" if plan.success else f"{how}:failed"] += 1
        check = getattr(plan, "approach", None)
        if check:
            self.approach["catch_plans"] += 1
            first = check.get("first", check)
            self.approach["ball_past_seat"] += first["depth"] < 0.0
            self.approach["repaired"] += bool(check.get("repaired"))
        between = getattr(plan, "between", None)
        if between:
            self.between["plans"] += 1
            self.between["ball_meets_funnel"] += bool(between.get("first", between)["failures"])
            self.between["repaired"] += bool(between.get("repaired"))
            self.between["repair_solves"] += int(between.get("rounds", 0))

    def combo(self, prev: int, incoming: int, nxt: int) -> None:
        self.combos[(prev, incoming, nxt)] += 1

    def touchdown(self, throw: int, err_m: float) -> None:
        self.touchdown_mm[throw].add(1000.0 * err_m)

    def catch(self, throw: int) -> None:
        self.catches_by_throw[throw] += 1

    def catch_offset(self, throw: int, dist_m: float) -> None:
        self.catch_mm[throw].add(1000.0 * dist_m)

    def launch(self, throw: int, err_ms: float) -> None:
        self.launch_mm_s[throw].add(1000.0 * err_ms)

    def summary(self) -> dict:
        ms = np.asarray(self.plan_ms, dtype=np.float64) if len(self.plan_ms) else np.zeros(1)
        return {
            "planning_ms": {"count": len(self.plan_ms), "mean": float(ms.mean()), "median": float(np.median(ms)),
                            "p95": float(np.percentile(ms, 95)), "max": float(ms.max()),
                            "failures": self.plan_failures,
                            "paths": dict(sorted(self.plan_paths.items(), key=lambda kv: -kv[1]))},
            "combos": [{"prev": p, "incoming": i, "next": n, "count": c}
                       for (p, i, n), c in sorted(self.combos.items(), key=lambda kv: triple_order(kv[0]))],
            "touchdown_error_mm": {str(a): v.summary()
                                   for a, v in sorted(self.touchdown_mm.items(), key=_by_throw)},
            "catches_by_throw": {str(a): c for a, c in sorted(self.catches_by_throw.items(), key=_by_throw)},
            "catch_offset_mm": {str(a): v.summary()
                                for a, v in sorted(self.catch_mm.items(), key=_by_throw)},
            # |launch velocity - nominal v_TO| per throw height (mm/s), measured one beat after the takeoff
            "launch_error_mm_s": {str(a): v.summary()
                                  for a, v in sorted(self.launch_mm_s.items(), key=_by_throw)},
            # catch plans, those whose first plan had the ball pass the seat between the knots before
            # the touchdown (the solver's approach check, sampled every 2 ms), and those repaired
            # balls touched by an arm between takeoff + 40 ms and touchdown - 60 ms: never a clean catch
            "touches_in_flight": {"count": self.touches["caught"] + self.touches["dropped"],
                                  "then_in_the_funnel": self.touches["caught"], "dropped": self.touches["dropped"],
                                  "by_throw": {k.removeprefix("throw_"): v for k, v in sorted(self.touches.items())
                                               if k.startswith("throw_")}},
            "approach_check": {"catch_plans": self.approach["catch_plans"],
                               "ball_past_seat": self.approach["ball_past_seat"],
                               "repaired": self.approach["repaired"]},
            # converged plans, those whose first plan had a ball in flight meet the funnel between the knots
            # of the vacant time (planner/between_knots.py, sampled every 1 ms), those repaired, the solves
            "between_knots_check": {k: self.between[k] for k in ("plans", "ball_meets_funnel", "repaired",
                                                                 "repair_solves")},
        }
