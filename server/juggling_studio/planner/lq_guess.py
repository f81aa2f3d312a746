"""The LQ guess: the minimum-acceleration trajectory through the nominal IK configurations (one
precomputed linear solve), the cold start of IPOPT and the posture target's takeoff states."""

from __future__ import annotations

import casadi as ca
import numpy as np

from juggling_studio.planner.constraints import CycleContext
from juggling_studio.planner.errors import PlanningError
from juggling_studio.planner.hand import HandModel
from juggling_studio.planner.problem import NZ, P_NOMINAL, Problem
from juggling_studio.planner.timing import GRAVITY, K_TD


class LQGuess:
    """Minimum-acceleration trajectory through the nominal IK configurations (a linear solve).

    Rows: the triple-integrator dynamics, q at the touchdown knot = the nominal catch configuration
    (if the hand catches), and the full joint state at the takeoff = the nominal throw state."""

    def __init__(self, problem: Problem):
        self._term: dict[int, tuple] = {}
        self._term_at: dict[tuple, tuple] = {}   # placed throws (planner/avoidance.py)
        w, p = problem.w, problem.p
        nw, n_steps = problem.nw, problem.n_steps
        z0 = p[:NZ]
        self.hess = np.asarray(ca.evalf(ca.hessian(problem.f, w)[0]))
        grad = ca.gradient(problem.f, w)
        dyn = problem.g[:problem.n_dyn]
        self._grad_expr = ca.substitute(grad, w, ca.DM.zeros(nw))
        self._dyn_expr = ca.substitute(dyn, w, ca.DM.zeros(nw))
        self._nw = nw
        self._z0, self._shift = z0, None
        self._grad0 = ca.Function("grad0", [p], [self._grad_expr])
        self._dyn0 = ca.Function("dyn0", [p], [self._dyn_expr])
        a_dyn = np.asarray(ca.evalf(ca.jacobian(dyn, w)))
        self._kkt = {}
        for catches in (False, True):
            sel = [NZ * (n_steps - 1) + i for i in range(NZ)]
            if catches:
                sel += [NZ * (K_TD - 1) + i for i in range(4)]
            a_sel = np.zeros((len(sel), nw))
            a_sel[np.arange(len(sel)), sel] = 1.0
            a = np.vstack([a_dyn, a_sel])
            kkt = np.block([[self.hess, a.T], [a, np.zeros((a.shape[0], a.shape[0]))]])
            self._kkt[catches] = (np.linalg.inv(kkt), a.shape[0])

    def _terminal_cached(self, hand: HandModel, throw: int):
        if throw in self._term:
            return self._term[throw]
        q = np.asarray(hand.q_takeoff[throw], float)
        if throw == 0:
            return q, np.zeros(4), np.zeros(4)
        self._term[throw] = takeoff_rates(hand, q, np.asarray(hand.takeoff_velocity(throw), float))
        return self._term[throw]

    def shift(self, dz0: np.ndarray) -> np.ndarray:
        """Change of the LQ trajectory for a change dz0 of the start state (all targets kept)."""
        if self._shift is None:
            inv, m = self._kkt[True]
            grad_map = np.asarray(ca.evalf(ca.jacobian(self._grad_expr, self._z0)))
            dyn_map = np.asarray(ca.evalf(ca.jacobian(self._dyn_expr, self._z0)))
            rhs = np.vstack([-grad_map, -dyn_map, np.zeros((m - dyn_map.shape[0], NZ))])
            self._shift = (inv @ rhs)[:self._nw]
        return self._shift @ dz0

    def terminal(self, hand: HandModel, throw: int):
        return tuple(a.copy() for a in self._terminal_cached(hand, throw))

    def terminal_at(self, hand: HandModel, throw: int, point: np.ndarray, velocity: np.ndarray):
        """The takeoff state of a throw placed elsewhere: IK at `point` with the funnel along `velocity`
        (seeded from the nominal takeoff posture), hand velocity `velocity`, acceleration g."""
        key = (throw, *np.round(point, 9), *np.round(velocity, 9))
        if key not in self._term_at:
            if hand.pose_at is None:
                raise PlanningError(f"the {hand.side} hand model has no IK (pose_at): it cannot throw from {point}")
            q = np.asarray(hand.pose_at(point, velocity, hand.q_takeoff[throw]), float)
            self._term_at[key] = takeoff_rates(hand, q, velocity)
        return tuple(a.copy() for a in self._term_at[key])

    def guess(self, hand: HandModel, p: np.ndarray, ctx: CycleContext) -> np.ndarray:
        # the takeoff state the request set as the posture target (the nominal one, or a placed throw's)
        rhs = [-np.asarray(self._dyn0(p)).ravel(), p[P_NOMINAL:P_NOMINAL + NZ].copy()]
        if ctx.catches:
            rhs.append(np.asarray(hand.q_touchdown[ctx.incoming_throw], float))
        inv, m = self._kkt[ctx.catches]
        b = np.concatenate([-np.asarray(self._grad0(p)).ravel(), *rhs])
        return (inv @ b)[:self._nw]


def takeoff_rates(hand: HandModel, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) at a takeoff posture q: minimum-norm rates for hand velocity v and acceleration g."""
    jac = numeric_jacobian(hand, q)
    qd = np.linalg.pinv(jac) @ v
    bias = hand.fk(q, qd, np.zeros(4))[2]
    return q, qd, np.linalg.pinv(jac) @ (GRAVITY - bias)


def numeric_jacobian(hand: HandModel, q: np.ndarray) -> np.ndarray:
    """dx/dq from the kinematics' velocity output (xd = J qd)."""
    return np.column_stack([hand.fk(q, np.eye(4)[i])[1] for i in range(4)])
