"""The one-cycle planner: request -> bounds and parameters -> warm-started IPOPT -> Plan.

Warm starts, in order: the solution library (one primal-dual solution per (previous, incoming, next)
throw and preset, solved from the nominal takeoff state and cached on disk), else an LQ guess
(the equality-constrained minimum-acceleration trajectory through the nominal IK configurations:
one precomputed linear solve; facts.md: a zero-jerk start made IPOPT fail). A failed warm solve is
retried from the LQ guess.
"""

from __future__ import annotations

import functools
import math
import os
import threading
import time
from dataclasses import replace

import casadi as ca
import numpy as np

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner import approach, between_knots
from juggling_studio.planner.constraints import (
    CHOICE_NAMES, CONSTRAINTS, D_NEAR, N_BALL_SLOTS, CycleContext, constraint_names, descent_deg,
)
from juggling_studio.planner.compile import build_in_background, compiled_library, library_path, note_ready
from juggling_studio.planner.hand import HandModel, from_robot
from juggling_studio.planner.errors import PlanningError
from juggling_studio.planner.library_store import WarmStartStore, start_distance2
from juggling_studio.planner.lq_guess import LQGuess
from juggling_studio.planner.warm_starts import Solution, bounds_hash, is_sync_key, problem_hash
from juggling_studio.planner.plan import ConstraintRecord, Plan
from juggling_studio.planner.problem import BLOCKS, NP, NZ, P_DIR, P_NOMINAL, Problem
from juggling_studio.planner.sqp import Buffered, Sqp
from juggling_studio.planner.timing import (
    ALL_THROWS, BEAT, DEFAULT_GRID, GRAVITY, H, KNOT_TIMES, THROW_HEIGHTS, T_TD, VACANT_KNOTS, Grid,
)

_Solution = Solution        # the name checkpoints written before warm_starts.py pickled it under
VALID_THROWS = ALL_THROWS   # 0, 2..9, the crossing evens "2x".."8x" of sync patterns, the straight odds "5s"
SQP_STAGES = 5              # SQPs of the start-state continuation that comes before any IPOPT fallback
CONTINUATION_STEPS = 4      # solves of the start-state continuation fallback (3 intermediate + final)
TOL = 1e-6                  # largest constraint violation of a successful plan (m, m/s, rad, ...)
# The SQP (sqp.py) is tried first from the solutions of the same triple (the previous one, then the
# library's), whose active set is (nearly) the one sought; the fallbacks are IPOPT's. False: IPOPT only.
SQP_ENABLED = True
RECENT_KEPT = 4             # solutions kept per triple as warm starts (the newest first)
EXACT_FIRST_NEAR = 0.15     # scaled start-state distance below which a stored solution's own multipliers start the
                            # SQP (walks' nearest recent: median 0.06; the library's nominal starts: ~0.4, where the
                            # exact first iteration's Hessian costs more than it saves, docs/planner.md)
OTHERS_RADIUS = 1.0         # other balls farther than this from the hand's region all cycle are ignored

SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
IPOPT_OPTS = {
    "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
    "ipopt.tol": 1e-8, "ipopt.constr_viol_tol": 1e-8, "ipopt.acceptable_iter": 0,
    "ipopt.max_iter": 300, "ipopt.mu_strategy": "adaptive",
    "ipopt.linear_solver": "mumps", "ipopt.bound_relax_factor": 0.0,
}
WARM_OPTS = {
    "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-5,
    "ipopt.warm_start_bound_push": 1e-8, "ipopt.warm_start_bound_frac": 1e-8,
    "ipopt.warm_start_slack_bound_push": 1e-8, "ipopt.warm_start_slack_bound_frac": 1e-8,
    "ipopt.warm_start_mult_bound_push": 1e-8,
}


COMPILE_MODES = ("wait", "background", "never")
_compile_mode = [os.environ.get("JUGGLING_STUDIO_PLANNER_COMPILE", "wait")]


def compile_mode() -> str:
    """How new planners get their compiled library (`Planner`'s `compiled`): from the environment
    variable JUGGLING_STUDIO_PLANNER_COMPILE, default "wait" (scripted runs stay compiled from their first
    plan); the live view switches its process to "background"."""
    return _compile_mode[0]


def set_compile_mode(mode: str) -> None:
    if mode not in COMPILE_MODES:
        raise ValueError(f"compile mode must be one of {COMPILE_MODES}, got {mode!r}")
    _compile_mode[0] = mode


def _vec(name: str, v, n: int) -> np.ndarray:
    a = np.asarray(v, dtype=float).ravel()
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise PlanningError(f"{name} must be {n} finite numbers, got {np.asarray(v).shape}")
    return a


class Planner(WarmStartStore):
    """One hand's planner: the compiled solver, the LQ guess and the warm-start library."""

    def __init__(self, side: str, hand: HandModel | None = None, compiled: bool | str | None = None,
                 extra_constraints: tuple = (), grid: Grid = DEFAULT_GRID):
        """grid: the knot grid of the cycles it plans (timing.LONG_GRID: a switch's 0.72 s cycle, its own
        compiled solver and library, whose triples are solved from the LQ guess on first use and saved).
        compiled: "wait" (or True) loads the compiled library, compiling it first if needed;
        "never" (or False) solves SX-evaluated; "background" loads the library if it is on disk, else
        solves SX-evaluated at once while it compiles in the background, then switches to it (a fresh
        machine juggles within seconds instead of after a minute of gcc). None: `compile_mode()`."""
        if side not in ("left", "right"):
            raise PlanningError(f"side must be 'left' or 'right', got {side!r}")
        mode = {True: "wait", False: "never", None: compile_mode()}.get(compiled, compiled)
        if mode not in COMPILE_MODES:
            raise PlanningError(f"compiled must be one of {COMPILE_MODES}, got {compiled!r}")
        self.side = side
        self.hand = hand or from_robot(side)
        if mode != "background":
            # the IK postures are solved on first use (~0.1 s each, 18 per hand): a run solves them all
            # now, so that no plan of it waits for one; the live view juggles a cascade without them
            # (the crossing evens' postures only when a sync pattern first throws one)
            for throw in THROW_HEIGHTS:
                self.hand.q_touchdown[throw], self.hand.q_takeoff[throw]
            # and the scenarios' incoming balls (`_scenario_ball`, a continuation's): made on first use, their
            # search took 1.4 s inside a walk's first continuation plan (once a process: every resumed segment)
            from juggling_studio.planner.scenarios import scenarios

            if grid.is_default:
                scenarios()
        # issue 12: optional constraints (dynamics_constraints.limit_constraints) make a separate problem
        self.problem = Problem(self.hand, CONSTRAINTS + tuple(extra_constraints), grid)
        self._names = frozenset(c.name for c in self.problem.constraints)
        nlp = self.problem.nlp()
        self._name = name = (f"planner_{side}" + ("_limits" if extra_constraints else "")
                             + ("" if grid.is_default else f"_k{grid.n_steps}"))
        self._lock = threading.Lock()
        if mode == "wait" or (mode == "background" and library_path(name, "ipopt", nlp).exists()):
            self._set_solvers(compiled_library(name, "ipopt", nlp, IPOPT_OPTS))
            note_ready(name)
        else:
            self._set_solvers(None)
            if mode == "background":
                build_in_background(name, "ipopt", nlp, IPOPT_OPTS, self._set_solvers)
        self._lq = LQGuess(self.problem)
        self._fk_approach = approach.kinematics(self.hand)
        self._library: dict[tuple, Solution] = {}
        self.failed: dict[tuple, str] = {}   # library keys a build found no solution for -> status
        self.recent: dict[tuple, list[Solution]] = {}   # the newest RECENT_KEPT solutions of each triple
        self._scenario_balls: dict[tuple, np.ndarray | None] = {}
        self._is_robot_hand: bool | None = None
        self._eval_buf: tuple | None = None
        self._library_key = f"{side}_{self.hand.fingerprint()}_{problem_hash(self.problem)}_{bounds_hash()}"
        # build the whole library when a cycle fails with no neighbour to seed from (scene hands only).
        # Not under limit constraints: most triples are beyond the motors there (docs/robot.md), so the
        # build was 422 long failing solves inside the first refused cycle (`run 423 --torque-limits` sat
        # in it for minutes), and it left later runs a different warm-start library than the first had
        self.auto_library = hand is None and not extra_constraints and grid.is_default
        self._load_library()

    def _set_solvers(self, library) -> None:
        """IPOPT on the compiled library (a path) or, for None, on the SX-evaluated problem."""
        name = self._name
        source = self.problem.nlp() if library is None else str(library)
        cold = ca.nlpsol(name, "ipopt", source, IPOPT_OPTS)
        warm = ca.nlpsol(name, "ipopt", source, {**IPOPT_OPTS, **WARM_OPTS})
        sqp = Sqp(self.problem, warm)   # IPOPT's own derivative functions, compiled or not
        with self._lock:
            self._cold, self._warm, self._sqp, self.compiled = cold, warm, sqp, library is not None

    # ---- request -> numbers --------------------------------------------------------------
    def incoming_throw_of(self, arc: BallArc) -> int:
        """Infer the throw height of an incoming ball from its fall speed at the nominal touchdown."""
        _, v = arc.at(T_TD)
        dz = self.hand.b_touchdown[2] - self.hand.b_takeoff[2]
        # z(T) = dz at flight time T: v_z(T) = (dz - g T^2 / 2) / T + g T, solved for T > 0
        g = -GRAVITY[2]
        vz = float(v[2])
        # g T^2 / 2 + vz T + dz = 0 ... from dz = v0 T - g T^2/2 and vz = v0 - g T
        disc = vz * vz + 2 * g * dz
        flight = (-vz + math.sqrt(max(disc, 0.0))) / g
        return int(round(flight / BEAT + 1))   # flight of an a-throw: (a - 1) beats (r = 0.5)

    def context(self, req: CycleRequest) -> tuple[CycleContext, np.ndarray, int | None]:
        """Validate a request; return the bounds context, the parameter vector and the incoming throw."""
        if req.side != self.side:
            raise PlanningError(f"request for the {req.side} hand sent to the {self.side} planner")
        for nm in ("prev_throw", "next_throw"):
            if getattr(req, nm) not in VALID_THROWS:
                raise PlanningError(f"{nm} must be one of {VALID_THROWS}, got {getattr(req, nm)!r}")
        if (req.incoming is None) != (req.next_throw == 0):
            raise PlanningError("incoming must be None exactly when next_throw == 0 "
                                "(a caught ball is always thrown again; an empty hand throws a 0)")
        try:
            missing = constraint_names(req.preset, req.disabled) - self._names - CHOICE_NAMES
        except ValueError as exc:
            raise PlanningError(str(exc)) from None
        if missing:   # issue 12
            raise PlanningError(f"preset {req.preset!r} enforces {sorted(missing)}, which this planner was built "
                                "without: use planner.dynamics_constraints.planner_for_preset(side, preset)")
        q0, qd0, qdd0 = _vec("q0", req.q0, 4), _vec("qd0", req.qd0, 4), _vec("qdd0", req.qdd0, 4)
        x0 = self.hand.fk(q0)[0]
        inc_throw = getattr(req, "incoming_throw", None)
        if req.incoming is not None and inc_throw is None:
            inc_throw = self.incoming_throw_of(req.incoming)
        arcs: list[BallArc | None] = [req.incoming]
        arcs += self._nearest_others(req.others, x0)
        arcs += [None] * (N_BALL_SLOTS - len(arcs))
        p = np.zeros(NP)
        p[:NZ] = np.concatenate([q0, qd0, qdd0])
        active = np.zeros(N_BALL_SLOTS, bool)
        in_hand = np.zeros(N_BALL_SLOTS, bool)
        for s, arc in enumerate(arcs):
            if arc is None:
                continue
            b0, v0 = arc.at(0.0)
            p[NZ + 6 * s:NZ + 6 * s + 6] = np.concatenate([b0, v0])
            active[s] = True
            in_hand[s] = np.linalg.norm(b0 - x0) < D_NEAR
        b_to, v_to = self.hand.takeoff_of(req.next_throw), np.asarray(self.hand.takeoff_velocity(req.next_throw), float)
        takeoff = getattr(req, "takeoff", None)
        if takeoff is not None and req.next_throw:   # a placed throw (planner/avoidance.py)
            b_to, v_to = _vec("takeoff.p", takeoff.p, 3), _vec("takeoff.v", takeoff.v, 3)
        p[P_DIR:P_DIR + 3] = v_to / np.linalg.norm(v_to) if req.next_throw else np.array([0, 0, 1.0])
        p[P_NOMINAL:P_NOMINAL + NZ] = np.concatenate(self.nominal_start(req.next_throw, takeoff))
        speed, descent = 0.0, 0.0
        if req.incoming is not None:
            b_d = np.asarray(req.incoming.at(T_TD)[1], float)
            speed = float(np.linalg.norm(b_d))
            descent = descent_deg(b_d)
        ctx = CycleContext(req.prev_throw, inc_throw, req.next_throw, b_to, v_to, active,
                           in_hand, self.hand.q_lower, self.hand.q_upper, speed, descent)
        return ctx, p, inc_throw

    def _nearest_others(self, others: list[BallArc], x0: np.ndarray) -> list[BallArc]:
        """The N_BALL_SLOTS - 1 other balls that come nearest to the hand's region in the vacant time."""
        ts = KNOT_TIMES[list(VACANT_KNOTS)]
        refs = np.stack([x0, self.hand.b_touchdown, self.hand.b_takeoff])
        scored = []
        for arc in others:
            if not isinstance(arc, BallArc):
                raise PlanningError("others must be a list of BallArc")
            b, _ = arc.at(ts)
            d = float(np.min(np.linalg.norm(b[:, None, :] - refs[None], axis=2)))
            if d < OTHERS_RADIUS:
                scored.append((d, len(scored), arc))
        scored.sort(key=lambda s: (s[0], s[1]))
        return [a for _, _, a in scored[:N_BALL_SLOTS - 1]]

    # ---- solving ---------------------------------------------------------------------------
    def plan(self, req: CycleRequest, warm: str = "auto", hint: Solution | None = None) -> Plan:
        """Solve one cycle. warm: "auto" (library, else LQ), "lq" (cold), or "library". `hint`: a solution of
        nearly this problem (the same start and ball), tried first by the SQP (an approach repair's first plan)."""
        ctx, p, inc = self.context(req)
        with self._lock:
            cold, warm_solver, sqp = self._cold, self._warm, self._sqp
        enforced = constraint_names(req.preset, req.disabled)
        lbg, ubg, lbx, ubx = self.problem.bounds(ctx, enforced)
        lbg = between_knots.tightened(self.problem, lbg)   # a between-knots repair's (9) bounds, if any
        key = (req.prev_throw, inc or 0, req.next_throw, req.preset, tuple(sorted(req.disabled)))
        if warm == "auto" and key not in self.library and not self.problem.grid.is_default:
            self._seed_triple(req, inc)   # the long cycle's library: each triple once, from its nominal start
        total_ms, cpu_ms, eval_ms, attempts = 0.0, 0.0, 0.0, 0
        start = self.library.get(key) if warm != "lq" else None
        if start is None and warm != "lq":   # the same triple under another preset: closer than LQ
            start = next((s for k, s in self.library.items() if k[:3] == key[:3]), None)
        recent = self._nearest_recent(key, p[:NZ]) if warm == "auto" else None
        # the SQP from each stored solution first (a few ms each), then IPOPT: from the previous one,
        # else cold from the LQ guess (where the library's start state is far from this one, cold IPOPT
        # beat warm IPOPT from the library: walk requests, 24 against 78 ms CPU median, the same optima)
        # a near start (a hint, the nearest recent solution) first with its own multipliers from the first
        # iteration, then with the cost's Hessian first (each converges where the other fails, docs/planner.md)
        tries = [("hint-sqp=", hint), ("hint-sqp", hint)] if hint is not None else []
        if recent is not None:
            near = start_distance2(recent, p[:NZ]) < EXACT_FIRST_NEAR ** 2
            # near: the start's own multipliers first; far: the cost's Hessian first (cheaper where both converge)
            tries += [("previous-sqp=", recent), ("previous-sqp", recent)] if near else \
                [("previous-sqp", recent), ("previous-sqp=", recent)]
        tries += [("library-sqp", start), ("continuation-sqp", start)] if start is not None else []
        tries += [("previous", recent)] if recent is not None else []
        if start is not None:
            tries += [("lq", None), ("library", start), ("continuation", start)]
        else:
            tries += [("lq", None)]
        tries += [("neighbour", None)]
        for how, sol in tries:
            if how == "continuation":
                # a start state far from the stored one: walk the start state over from the stored
                # one in CONTINUATION_STEPS - 1 intermediate solves, each from the previous one
                for i in range(1, CONTINUATION_STEPS):
                    p_mid = p.copy()
                    p_mid[:NZ] = sol.z0 + (p[:NZ] - sol.z0) / (CONTINUATION_STEPS - i + 1)   # equal steps
                    attempts += 1
                    out = self._run(warm_solver, p_mid, (lbg, ubg, lbx, ubx), self._warm_args(sol, p_mid))
                    total_ms, cpu_ms, eval_ms = total_ms + out[1], cpu_ms + out[2], eval_ms + out[3]
                    if warm_solver.stats()["return_status"] not in SUCCESS_STATUSES:
                        sol = None
                        break
                    sol = Solution(np.asarray(out[0]["x"]).ravel(), np.asarray(out[0]["lam_g"]).ravel(),
                                    np.asarray(out[0]["lam_x"]).ravel(), p_mid[:NZ].copy())
                if sol is None:
                    continue
            if how == "neighbour":   # homotopy seeds, only when everything else failed
                # not while uncompiled: 422 SX-evaluated solves would stall the juggling for minutes
                # (never for a key with switches off: the build solves the preset's own keys only, and a repair's
                # empty chain once spent 47 s of a million-catch walk's plan on it)
                if not self._neighbours(key, start) and self.auto_library and self.compiled and not key[4]:
                    self._build_library(req.preset, is_sync_key(key))   # once: seeds for the hard triples (2-then-8)
                own = self.library.get(key)
                tries += [("library*", own)] if own is not None and own is not start else []
                tries += [("neighbour*", s) for s in self._neighbours(key, start)]
                continue
            how = how.rstrip("*")
            exact_first = how.endswith("=")
            how = how.rstrip("=")
            sqp_only = how.endswith("-sqp")
            how = how.removesuffix("-sqp")
            if sqp_only and not SQP_ENABLED:
                continue
            if sol is not None and sqp_only:
                attempts += 1
                stages = SQP_STAGES if how == "continuation" else 1
                if stages > 1 and sol.ball is None and inc:
                    sol = replace(sol, ball=self._scenario_ball(key))
                fast = self._try_sqp(sqp, p, (lbg, ubg, lbx, ubx), sol, stages, exact_first)
                total_ms, cpu_ms = total_ms + fast[1], cpu_ms + fast[2]
                if fast[0] is not None:
                    out, stats, w, evaluated, viol = fast[0]
                    ok = True
                    break
            if sqp_only:
                continue
            attempts += 1
            if sol is None:
                args = dict(x0=self._lq.guess(self.hand, p, ctx))
                solver = cold
            else:
                args = self._warm_args(sol, p)
                solver = warm_solver
            out, ms, cms, ems = self._run(solver, p, (lbg, ubg, lbx, ubx), args)
            total_ms, cpu_ms, eval_ms = total_ms + ms, cpu_ms + cms, eval_ms + ems
            stats = solver.stats()
            w = np.asarray(out["x"]).ravel()
            evaluated = self._evaluate(w, p)
            viol = self._violation(w, evaluated[0].ravel(), lbg, ubg, lbx, ubx)
            ok = stats["return_status"] in SUCCESS_STATUSES and viol <= TOL
            if ok:
                break
        sol = None
        if ok:
            sol = Solution(w, np.asarray(out["lam_g"]).ravel(), np.asarray(out["lam_x"]).ravel(), p[:NZ].copy(),
                            p[NZ:NZ + 6].copy() if inc else None)
            with self._lock:
                # the newest solution of a triple is the best warm start for its next occurrence; the
                # library keeps its first (from the nominal start), so fallbacks do not depend on history
                self.recent[key] = [sol] + self.recent.get(key, [])[:RECENT_KEPT - 1]
                self.library.setdefault(key, sol)
        plan = self._make_plan(req, ctx, inc, enforced, p, w, evaluated, stats, total_ms, viol, ok, how, attempts)
        plan.solve_cpu_ms, plan.eval_ms = cpu_ms, eval_ms
        if ok and inc:
            plan = approach.check_and_repair(self, req, plan, sol, enforced)   # the ball vs the seat between knots
        plan = between_knots.check_and_repair(self, req, plan)   # every ball vs the funnel between knots
        return plan

    def _evaluate(self, w: np.ndarray, p: np.ndarray) -> list[np.ndarray]:
        """The problem's rows and hand trajectory at w (`Problem.evaluate`), through CasADi's buffers: a
        third of the time of its DM outputs (every output is dense)."""
        if self._eval_buf is None:
            f = self.problem.evaluate
            self._eval_buf = (Buffered(f), [f.sparsity_out(i).size() for i in range(f.n_out())])
        buf, shapes = self._eval_buf
        return [o.reshape(shape, order="F").copy() for o, shape in zip(buf(w, p), shapes)]

    def _try_sqp(self, sqp: Sqp, p, bounds, sol: Solution, stages: int = 1, exact_first: bool = False) -> tuple:
        """The SQP from a stored solution: ((out, stats, w, evaluated, violation) or None, wall ms, CPU ms).
        None when it does not converge or its result breaks a row by more than TOL: IPOPT then
        starts from the same solution. With `stages` > 1 the start state is walked over from the
        stored one in equal steps, each SQP from the one before: a start far from the stored one
        (the first step of one SQP ~100 rad/s^2, its linearised rows infeasible) then costs a few
        SQPs of a few ms, where IPOPT took 40-250 ms."""
        t0, c0 = time.perf_counter(), time.process_time()
        res = None
        # the incoming ball is walked over too when both have one: a 9 launched 0.1 m/s off lands ~16 cm
        # from where the stored plan caught it (an empty hand's (0, 9, x) from the library diverged)
        ball = sol.ball if stages > 1 and sol.ball is not None and np.any(p[NZ:NZ + 6]) else None
        for i in range(1, stages + 1):
            p_i = p if i == stages else np.concatenate([sol.z0 + (p[:NZ] - sol.z0) / (stages - i + 1), p[NZ:]])
            ball_i = p[NZ:NZ + 6].copy() if ball is not None or sol.ball is not None else None
            if ball is not None and i < stages:
                ball_i = sol.ball + (p[NZ:NZ + 6] - sol.ball) / (stages - i + 1)
                p_i[NZ:NZ + 6] = ball_i
            args = self._warm_args(sol, p_i)
            res = sqp.solve(p_i, bounds, args["x0"], sol.lam_g, sol.lam_x, exact_first=exact_first)
            if res is None:
                break
            sol = Solution(res.w, res.lam_g, res.lam_x, p_i[:NZ].copy(), ball_i)
        found = None
        if res is not None:
            evaluated = self._evaluate(res.w, p)
            viol = self._violation(res.w, evaluated[0].ravel(), *bounds)
            if viol <= TOL:
                out = {"x": res.w, "lam_g": res.lam_g, "lam_x": res.lam_x}
                found = (out, {"return_status": "SQP_Converged", "iter_count": res.iterations}, res.w,
                         evaluated, viol)
        return found, (time.perf_counter() - t0) * 1e3, (time.process_time() - c0) * 1e3

    def _warm_args(self, sol: Solution, p: np.ndarray) -> dict:
        """Primal-dual warm start; the stored solution is shifted by the LQ response to the change of
        start state (the dynamics rows hold again, the first steps already bend towards it)."""
        return dict(x0=sol.w + self._lq.shift(p[:NZ] - sol.z0), lam_g0=sol.lam_g, lam_x0=sol.lam_x)

    @staticmethod
    def _run(solver, p, bounds, args) -> tuple[dict, float, float, float]:
        """One IPOPT call: (output, wall ms, CPU ms, ms in the compiled derivative evaluations)."""
        lbg, ubg, lbx, ubx = bounds
        t0, c0 = time.perf_counter(), time.process_time()
        out = solver(p=p, lbg=lbg, ubg=ubg, lbx=lbx, ubx=ubx, **args)
        ms, cms = (time.perf_counter() - t0) * 1e3, (time.process_time() - c0) * 1e3
        ems = 1e3 * sum(v for k, v in solver.stats().items() if k.startswith("t_wall_nlp_"))
        return out, ms, cms, ems

    def nominal_start(self, throw: int, takeoff: BallArc | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The joint state at the end of an ideal throw (or at rest for a 0-throw); `takeoff`: a placed
        throw's takeoff point and velocity (default: the hand's nominal ones)."""
        if takeoff is None or throw == 0:
            return self._lq.terminal(self.hand, throw)
        return self._lq.terminal_at(self.hand, throw, np.asarray(takeoff.p, float), np.asarray(takeoff.v, float))

    @staticmethod
    def _violation(w, g, lbg, ubg, lbx, ubx) -> float:
        v = max(np.max(np.maximum(lbg - g, 0.0)), np.max(np.maximum(g - ubg, 0.0)),
                np.max(np.maximum(lbx - w, 0.0)), np.max(np.maximum(w - ubx, 0.0)))
        return float(v)

    def _make_plan(self, req, ctx, inc, enforced, p, w, evaluated, stats, ms, viol, ok, how, attempts) -> Plan:
        g, x, xd, xdd, e, cost = evaluated
        g = g.ravel()
        grid = self.problem.grid
        zs = np.vstack([p[:NZ], w.reshape(grid.n_steps, NZ)])
        q, qd, qdd = zs[:, BLOCKS["q"]], zs[:, BLOCKS["qd"]], zs[:, BLOCKS["qdd"]]
        return Plan(
            side=self.side, prev_throw=req.prev_throw, incoming_throw=inc, next_throw=req.next_throw,
            preset=req.preset, success=bool(ok), status=str(stats["return_status"]),
            iterations=int(stats.get("iter_count", -1)), solve_ms=ms, cost=float(cost.ravel()[0]), max_violation=viol,
            t=grid.knot_times.copy(), q=q, qd=qd, qdd=qdd, jerk=np.diff(qdd, axis=0) / H,
            x=x, xd=xd, xdd=xdd, e_h=e, warm_start=how, attempts=attempts, t_end=grid.duration,
            records_fn=lambda: self._records(ctx, enforced, g, w),
        )

    def _records(self, ctx: CycleContext, enforced: frozenset[str], g: np.ndarray, w: np.ndarray):
        """Margins of every applicable constraint (enforced or not) at every knot of its window."""
        by_name: dict[str, ConstraintRecord] = {}
        for blocks, values in ((self.problem.blocks, g), (self.problem.xblocks, w)):
            for b in blocks:
                c = b.constraint
                if b.mid:   # the timelines are per knot; midpoint rows are enforced only
                    continue
                bb = c.bounds(ctx, b.k)
                if bb is None:
                    continue
                r = values[b.start:b.start + c.dim]
                m = c.margin(r, bb[0], bb[1])
                rec = by_name.setdefault(c.name, ConstraintRecord(c.name, c.label, [], [], c.name in enforced,
                                                                  c.units, c.window))
                rec.steps.append(b.k)
                rec.margins.append(m)
        return [by_name[c.name] for c in self.problem.constraints if c.name in by_name]

@functools.lru_cache(maxsize=2)
def default_planner(side: str) -> Planner:
    return Planner(side)


def plan_cycle(request: CycleRequest) -> Plan:
    """Plan one cycle with the shared planner of the request's hand."""
    if request.side not in ("left", "right"):
        raise PlanningError(f"side must be 'left' or 'right', got {request.side!r}")
    return default_planner(request.side).plan(request)
