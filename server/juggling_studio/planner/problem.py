"""The one-cycle NLP in lifted form: joint states at the knots are the variables, the dynamics are linear.

Variables w = (z_1 .. z_24), z_k = (q_k, qd_k, qdd_k) (the measured z_0 is a parameter). The jerk of
step k is (qdd_{k+1} - qdd_k) / h, so "piecewise-constant jerk" is exact: two linear rows per joint
and step tie q and qd to the triple integrator. Every task-space row then depends on one knot only,
so the constraint Jacobian and the Lagrangian Hessian are block sparse and cheap (facts.md: single
shooting with the exact Hessian took 310 ms a solve, the lifted form 10-40 ms).

Parameters p = (z_0 (12), 5 ball slots x (p0, v0) (30), unit takeoff velocity (3)). Everything else a
request changes (targets, schedules d(t), which constraints act) enters as bounds, so the structure,
and the compiled code, never change.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from juggling_studio.planner.constraints import CONSTRAINTS, N_BALL_SLOTS, Constraint, CycleContext, KnotSymbols, retimed
from juggling_studio.planner.hand import HandModel
from juggling_studio.planner.timing import DEFAULT_GRID, H, N_STEPS, Grid

NZ = 12                      # q, qd, qdd of 4 joints
NW = N_STEPS * NZ            # 288 variables (of the default grid; a Problem's own: `nw`)
P_DIR = NZ + 6 * N_BALL_SLOTS           # unit takeoff velocity (3)
P_NOMINAL = P_DIR + 3                     # nominal joint state at the takeoff (12)
NP = P_NOMINAL + NZ
# Takeoff-posture regularisation: the task rows (3)-(5) leave the arm's redundancy free at the
# takeoff (one direction each in q, qd and qdd), so end states, and with them the next cycle's start,
# wandered by tens of rad/s^2 between throw triples and the warm starts met starts far from their
# own. A weak pull towards the nominal takeoff state (scales 0.1 rad, 1 rad/s, 20 rad/s^2) pins that
# redundancy; it only acts along it, where the cost is otherwise flat.
TAKEOFF_POSTURE_WEIGHT = 10.0
TAKEOFF_POSTURE_SCALE = np.array([0.1] * 4 + [1.0] * 4 + [20.0] * 4)
BLOCKS = {"q": slice(0, 4), "qd": slice(4, 8), "qdd": slice(8, 12)}
N_DYN = N_STEPS * 8          # q and qd continuity rows (the default grid's; a Problem's own: `n_dyn`)


@dataclass(frozen=True)
class RowBlock:
    """Where one constraint's rows at one knot sit in g (kind "g") or in w (kind "x")."""

    constraint: Constraint
    k: int
    start: int
    mid: bool = False   # at the midpoint of step (k, k + 1), not at knot k


def step_cost(a: ca.SX, b: ca.SX) -> ca.SX:
    """Exact integral over one step of |qdd|^2 for qdd linear from a to b."""
    return H * (ca.dot(a, a) + ca.dot(a, b) + ca.dot(b, b)) / 3.0


class Problem:
    """The symbolic NLP of one hand on a knot grid (the 0.48 s cycle, or a switch's 0.72 s one) and the
    index maps from constraints to rows."""

    def __init__(self, hand: HandModel, constraints: tuple[Constraint, ...] = CONSTRAINTS, grid: Grid = DEFAULT_GRID):
        self.hand = hand
        self.grid = grid
        self.constraints = retimed(constraints, grid)   # issue 12: the default problem, or it plus the limit rows
        n_steps = self.n_steps = grid.n_steps
        self.nw, self.n_dyn = n_steps * NZ, n_steps * 8
        knot_times = grid.knot_times
        w = ca.SX.sym("w", self.nw)
        p = ca.SX.sym("p", NP)
        z = [p[:NZ]] + [w[NZ * (k - 1):NZ * k] for k in range(1, n_steps + 1)]
        balls = [(p[NZ + 6 * s:NZ + 6 * s + 3], p[NZ + 6 * s + 3:NZ + 6 * s + 6]) for s in range(N_BALL_SLOTS)]
        takeoff_dir = p[P_DIR:P_DIR + 3]

        kin = hand.kinematics
        knots: list[KnotSymbols] = []
        for k in range(n_steps + 1):
            q, qd, qdd = z[k][0:4], z[k][4:8], z[k][8:12]
            out = kin(q=q, qd=qd, qdd=qdd)
            knots.append(KnotSymbols(k, float(knot_times[k]), q, qd, qdd, out["x"], out["xd"], out["xdd"],
                                     out["e_h"], balls, takeoff_dir))

        dyn, cost = [], 0
        for k in range(n_steps):
            a, b = knots[k], knots[k + 1]
            jerk = (b.qdd - a.qdd) / H
            dyn.append(b.q - (a.q + H * a.qd + H**2 / 2 * a.qdd + H**3 / 6 * jerk))
            dyn.append(b.qd - (a.qd + H * a.qdd + H**2 / 2 * jerk))
            cost = cost + step_cost(a.qdd, b.qdd)

        dev = (z[n_steps] - p[P_NOMINAL:P_NOMINAL + NZ]) / ca.DM(TAKEOFF_POSTURE_SCALE)
        cost = cost + TAKEOFF_POSTURE_WEIGHT * ca.dot(dev, dev)

        mids: dict[int, KnotSymbols] = {}

        def midpoint(k: int) -> KnotSymbols:
            """The exact state half a step after knot k (cubic q under the step's constant jerk)."""
            if k not in mids:
                a, b, h = knots[k], knots[k + 1], H / 2
                jerk = (b.qdd - a.qdd) / H
                q = a.q + h * a.qd + h**2 / 2 * a.qdd + h**3 / 6 * jerk
                qd = a.qd + h * a.qdd + h**2 / 2 * jerk
                qdd = (a.qdd + b.qdd) / 2
                out = kin(q=q, qd=qd, qdd=qdd)
                mids[k] = KnotSymbols(k, float(knot_times[k]) + h, q, qd, qdd, out["x"], out["xd"], out["xdd"],
                                      out["e_h"], balls, takeoff_dir)
            return mids[k]

        rows, self.blocks, self.xblocks = [], [], []
        n = self.n_dyn
        for c in self.constraints:
            for k in c.knots:
                if c.kind == "x":
                    self.xblocks.append(RowBlock(c, k, NZ * (k - 1) + BLOCKS[c.block].start))
                    continue
                points = [(knots[k], False)]
                if c.midpoints and k + 1 in c.knots:
                    points.append((midpoint(k), True))
                for sym, mid in points:
                    r = c.residual(sym)
                    assert r.shape == (c.dim, 1), (c.name, r.shape)
                    rows.append(r)
                    self.blocks.append(RowBlock(c, k, n, mid))
                    n += c.dim
        self.ng = n
        self.w, self.p = w, p
        self.f = cost
        self.g = ca.vertcat(*dyn, *rows)
        x = ca.horzcat(*[s.x for s in knots]).T
        xd = ca.horzcat(*[s.xd for s in knots]).T
        xdd = ca.horzcat(*[s.xdd for s in knots]).T
        e = ca.horzcat(*[s.e for s in knots]).T
        # Residuals and hand trajectory at a solution (margins for the browser's timelines).
        self.evaluate = ca.Function("planner_eval", [w, p], [self.g, x, xd, xdd, e, cost],
                                    ["w", "p"], ["g", "x", "xd", "xdd", "e_h", "cost"])

    def nlp(self) -> dict:
        return {"x": self.w, "p": self.p, "f": self.f, "g": self.g}

    def bounds(self, ctx: CycleContext, enforced: frozenset[str]) -> tuple[np.ndarray, ...]:
        """lbg, ubg, lbx, ubx of one request: enforced and applicable rows get their bounds, all
        other rows (-inf, inf)."""
        lbg = np.full(self.ng, -np.inf)
        ubg = np.full(self.ng, np.inf)
        lbg[:self.n_dyn] = 0.0
        ubg[:self.n_dyn] = 0.0
        lbx = np.full(self.nw, -np.inf)
        ubx = np.full(self.nw, np.inf)
        for blocks, lo, hi in ((self.blocks, lbg, ubg), (self.xblocks, lbx, ubx)):
            for b in blocks:
                if b.constraint.name not in enforced:
                    continue
                bb = b.constraint.bounds(ctx, b.k)
                if bb is None:
                    continue
                lo[b.start:b.start + b.constraint.dim] = bb[0]
                hi[b.start:b.start + b.constraint.dim] = bb[1]
        return lbg, ubg, lbx, ubx
