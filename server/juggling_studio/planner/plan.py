"""A planned hand cycle: the joint trajectory (exact sampling for piecewise-constant jerk), the hand
trajectory at the knots, each constraint's window and margins, and the solve statistics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from juggling_studio.planner.timing import H, T_CYCLE


@dataclass
class ConstraintRecord:
    """One constraint's timeline: the knots where it acts in this cycle and its margin at each
    (positive = satisfied; an equality's margin is -|residual|). `enforced` is False where the preset
    switched it off: its margin is still reported, to show what the ablation gives up."""

    name: str
    label: str
    steps: list[int]
    margins: list[float]
    enforced: bool
    units: str = ""
    window: str = ""

    def to_dict(self) -> dict:
        return {"name": self.name, "label": self.label, "steps": self.steps,
                "margins": [float(m) for m in self.margins], "enforced": self.enforced,
                "units": self.units, "window": self.window}


@dataclass
class Plan:
    side: str
    prev_throw: int
    incoming_throw: int | None
    next_throw: int
    preset: str
    success: bool
    status: str
    iterations: int
    solve_ms: float
    cost: float
    max_violation: float
    t: np.ndarray          # (25,) knot times (37 on the 0.72 s grid)
    q: np.ndarray          # (25, 4)
    qd: np.ndarray
    qdd: np.ndarray
    jerk: np.ndarray       # (24, 4)
    x: np.ndarray          # (25, 3) hand position (resting ball centre)
    xd: np.ndarray
    xdd: np.ndarray
    e_h: np.ndarray        # (25, 3) funnel axis
    warm_start: str = ""   # the try that solved it: "previous", "library", "continuation", "hint", "lq", "neighbour"
    attempts: int = 1
    solve_cpu_ms: float = 0.0   # CPU time of the solver calls (wall time above includes waiting for a core)
    eval_ms: float = 0.0        # of solve_ms: the compiled derivative evaluations (the rest is IPOPT itself)
    approach: dict | None = None   # catch plans: the solver's approach check and whether it repaired the plan
    between: dict | None = None    # converged plans: the between-knots check (balls vs the funnel, between_knots.py)
    t_end: float = T_CYCLE         # the cycle's length: 0.48 s, or a switch's 0.72 s (timing.LONG_GRID)
    records_fn: Callable[[], list[ConstraintRecord]] | None = field(default=None, repr=False)
    _records: list[ConstraintRecord] | None = field(default=None, repr=False)

    @property
    def constraints(self) -> list[ConstraintRecord]:
        """Every applicable constraint's timeline (computed on first access: the 1 kHz loop never
        needs them, the browser does)."""
        if self._records is None:
            self._records = self.records_fn() if self.records_fn else []
        return self._records

    @property
    def duration(self) -> float:
        return self.t_end

    def sample_many(self, ts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint q, qd, qdd at cycle times ts (exact: cubic q per step). Before 0 the start state is
        held; after the end the last acceleration is held (zero jerk) until the next plan takes over."""
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        n_steps, t_end = len(self.jerk), self.t_end
        k = np.clip(np.floor(ts / H).astype(int), 0, n_steps - 1)
        tau = np.clip(ts, 0.0, None) - k * H
        j = self.jerk[k]
        after = ts > t_end
        j = np.where(after[:, None], 0.0, j)
        # past the end: continue from the last knot with zero jerk
        k = np.where(after, n_steps, k)
        tau = np.where(after, ts - t_end, tau)
        q0, qd0, a0 = self.q[k], self.qd[k], self.qdd[k]
        t1 = tau[:, None]
        q = q0 + qd0 * t1 + a0 * t1**2 / 2 + j * t1**3 / 6
        qd = qd0 + a0 * t1 + j * t1**2 / 2
        qdd = a0 + j * t1
        return q, qd, qdd

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qd, qdd at one cycle time (a 1 kHz controller calls this)."""
        q, qd, qdd = self.sample_many(np.array([t]))
        return q[0], qd[0], qdd[0]

    def record(self, name: str) -> ConstraintRecord:
        for r in self.constraints:
            if r.name == name:
                return r
        raise KeyError(f"no constraint record {name!r} in this plan")

    def to_dict(self) -> dict:
        """JSON-ready (lists), for the REST API and the browser."""
        arr = lambda a: np.asarray(a).round(7).tolist()  # noqa: E731
        return {
            "side": self.side, "prev_throw": self.prev_throw, "incoming_throw": self.incoming_throw,
            "next_throw": self.next_throw, "preset": self.preset, "success": self.success,
            "status": self.status, "iterations": self.iterations, "solve_ms": self.solve_ms,
            "cost": self.cost, "max_violation": self.max_violation, "warm_start": self.warm_start,
            "t": arr(self.t), "q": arr(self.q), "qd": arr(self.qd), "qdd": arr(self.qdd),
            "jerk": arr(self.jerk), "x": arr(self.x), "xd": arr(self.xd), "xdd": arr(self.xdd),
            "e_h": arr(self.e_h), "constraints": [r.to_dict() for r in self.constraints],
            "approach": self.approach, "between": self.between,
        }
