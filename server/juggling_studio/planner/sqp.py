"""A warm-started SQP on the condensed cycle problem, DAQP as its QP solver; IPOPT stays the fallback.

Why: IPOPT re-converges its barrier from every warm start (5-10 iterations of ~1.5 ms, mostly its own
linear algebra around MUMPS). Here the dynamics are linear and fixed, so the joint states are an affine
map of the 96 knot accelerations u (w = S u + T z_0): each QP is dense and small (96 variables; the
task rows and the joint limits as rows) and DAQP's dual active set solves it in a fraction of a ms.
The derivatives are IPOPT's own functions (`nlp_jac_g`, `nlp_hess_l`, compiled or SX-evaluated),
called through CasADi's buffers (no conversion per call).

- Hessian: the exact Lagrangian Hessian at the current multipliers, made convex by penalising the rows
  expected active (the equalities and the previous QP's active set): rho |A_act d - r_act|^2 leaves a
  QP solution with those rows active unchanged, and at the optima the reduced Hessian is positive
  definite (its smallest eigenvalue is the cost's). The first iteration uses the cost's Hessian only:
  the warm start's multipliers belong to another start state, and with them the first steps went astray.
- No line search: the start is a solution of the same throw triple. A run that does not converge within
  MAX_ITER, or meets an infeasible QP, returns None and the caller falls back to IPOPT.
- Converged: the step is below STEP_TOL, the linearised rows hold, and the QP's active set contains the
  expected one (so the penalty did not bias the step). The caller re-checks the violation.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import daqp
import numpy as np
import scipy.sparse as sp
from scipy.linalg import solve_triangular

from juggling_studio.planner.problem import NZ, Problem

MAX_ITER = 10
MAX_ITER_CONVERGING = 24    # iterations allowed while the steps still shrink (contracting, not wandering)
CONTRACTING = 0.7           # each of the last steps at most this fraction of the one before
WINDOW, WINDOW_RATE = 4, 0.5   # or: the step shrank by half over the last 4 iterations, the linearised violation
                               # with it (a linear rate with one step up now and then: walk requests from the
                               # library converged in 12-13 iterations, 4-6x cheaper than the IPOPT after them)
STEP_TOL = 1e-5             # largest change of a knot acceleration at convergence, relative to the largest
                            # one (at least 1 rad/s^2): a degenerate active set can make the steps cycle at
                            # ~2e-4 rad/s^2 on accelerations of ~50, where an absolute 1e-5 never ends
STALL_TOL = 1e-4            # two steps in a row below this, relative to the largest acceleration (at least
                            # 1 rad/s^2), end a run that cycles between two active sets (a degenerate row:
                            # the expected set never settles; walks cycled at 1e-4 to 1.3e-2 rad/s^2 on
                            # accelerations of ~100) where its rows hold within STALL_VIOL
STALL_VIOL = 5e-7           # the caller's check is 1e-6
LIN_TOL = 1e-7              # largest violation of the rows at convergence (the caller checks 1e-6)
DUAL_TOL = 1e-7             # stationarity, relative to the largest gradient component
COMPL_TOL = 1e-7            # |multiplier| x slack
RHO = (0.0, 1e-2, 1.0, 1e2, 1e4)   # penalties tried in turn until the condensed Hessian is convex
BIG = 1e30                  # DAQP's infinity
ACTIVE = 1e-9               # |multiplier| above which a row counts as active
WARM_ACTIVE = 1e-6          # the same for a warm start's multipliers (relative; IPOPT's inactive rows: ~1e-8)
CLIP_FLOOR = 1e-2           # the cost's condensed Hessian's smallest eigenvalue is 0.0134
NEAR = 5.0                  # rad/s^2 (u units): rows farther from their bounds are left out of the QP
EQUALITY, INEQUALITY = 5, 0  # DAQP's constraint senses


@dataclass
class SqpResult:
    w: np.ndarray
    lam_g: np.ndarray       # every row of g (dynamics first), CasADi's sign convention
    lam_x: np.ndarray
    iterations: int


class Buffered:
    """A CasADi function evaluated into fixed numpy arrays (its outputs' nonzeros)."""

    def __init__(self, f: ca.Function):
        self._buf, self._trigger = f.buffer()
        self._f = f
        self.out = [np.zeros(f.sparsity_out(i).nnz()) for i in range(f.n_out())]
        for i, o in enumerate(self.out):
            self._buf.set_res(i, memoryview(o))
        self._args: list[np.ndarray] = []

    def __call__(self, *args: np.ndarray) -> list[np.ndarray]:
        self._args = [np.ascontiguousarray(a, dtype=float) for a in args]   # kept alive while evaluated
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, memoryview(a))
        self._trigger()
        return self.out


class Condensed:
    """The constant maps of the condensed problem: w = S u + T z_0."""

    def __init__(self, problem: Problem):
        w, p = problem.w, problem.p
        dyn = problem.g[:problem.n_dyn]
        a = np.asarray(ca.evalf(ca.jacobian(dyn, w)))
        b = np.asarray(ca.evalf(ca.jacobian(dyn, p)))[:, :NZ]
        self.nw = problem.nw
        self.uidx = np.array([NZ * k + 8 + j for k in range(problem.n_steps) for j in range(4)])   # qdd, knots 1..
        self.yidx = np.setdiff1d(np.arange(self.nw), self.uidx)                                  # q, qd
        a_y = a[:, self.yidx]
        self.ay_inv_t = np.linalg.inv(a_y).T
        s = np.zeros((self.nw, len(self.uidx)))
        s[self.uidx, np.arange(len(self.uidx))] = 1.0
        s[self.yidx] = -np.linalg.solve(a_y, a[:, self.uidx])
        t = np.zeros((self.nw, NZ))
        t[self.yidx] = -np.linalg.solve(a_y, b)
        self.S, self.St, self.T = s, np.ascontiguousarray(s.T), t
        self.hf_u = s.T @ np.asarray(ca.evalf(ca.hessian(problem.f, w)[0])) @ s

    def w_of(self, u: np.ndarray, z0: np.ndarray) -> np.ndarray:
        return self.S @ u + self.T @ z0


class Sqp:
    """Solves one cycle from a primal-dual warm start; None when it does not converge."""

    def __init__(self, problem: Problem, nlpsol: ca.Function):
        self.c = Condensed(problem)
        self.ng, self.n_dyn, self.nw = problem.ng, problem.n_dyn, problem.nw
        self.set_solver(nlpsol)

    def set_solver(self, nlpsol: ca.Function) -> None:
        """Take the derivative functions of this IPOPT instance (SX-evaluated or compiled)."""
        jac, hess = nlpsol.get_function("nlp_jac_g"), nlpsol.get_function("nlp_hess_l")
        self._jac, self._hess = Buffered(jac), Buffered(hess)
        self._grad = Buffered(nlpsol.get_function("nlp_grad_f"))
        jr, jc = (np.asarray(v) for v in jac.sparsity_out(1).get_triplet())
        task = jr >= self.n_dyn
        self._j_sel, self._j_rows, self._j_cols = np.flatnonzero(task), jr[task] - self.n_dyn, jc[task]
        self._h_rows, self._h_cols = (np.asarray(v) for v in hess.sparsity_out(0).get_triplet())
        # the task rows' Jacobian as a CSR matrix of fixed structure: each call only refills its data
        n = len(self._j_sel)
        order = sp.csr_matrix((np.arange(1, n + 1, dtype=float), (self._j_rows, self._j_cols)),
                              shape=(self.ng - self.n_dyn, self.nw))
        self._j_perm = self._j_sel[order.data.astype(int) - 1]
        self._jt = order

    def _jacobian(self, w: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        g, jnz = self._jac(w, p)
        self._jt.data = jnz[self._j_perm]
        return g[self.n_dyn:].copy(), self._jt

    def _hessian_u(self, w: np.ndarray, p: np.ndarray, lam_t: np.ndarray) -> np.ndarray:
        """The cost's condensed Hessian plus S^T H_c S, H_c the task rows' curvature (nlp_hess_l with no
        cost term, upper triangle); only the rows of w where H_c is not zero take part (the knots with
        active curved rows: ~a third)."""
        lam = np.zeros(self.ng)
        lam[self.n_dyn:] = lam_t
        (hnz,) = self._hess(w, p, np.zeros(1), lam)
        nz = hnz != 0.0
        r, c, v = self._h_rows[nz], self._h_cols[nz], hnz[nz]
        idx = np.unique(np.concatenate([r, c]))
        if len(idx) == 0:
            return self.c.hf_u
        pos = np.full(self.nw, -1)
        pos[idx] = np.arange(len(idx))
        h = np.zeros((len(idx), len(idx)))
        h[pos[c], pos[r]] = v
        h[pos[r], pos[c]] = v
        s = self.c.S[idx]
        return self.c.hf_u + s.T @ (h @ s)

    def solve(self, p: np.ndarray, bounds, w0: np.ndarray, lam_g0: np.ndarray | None,
              lam_x0: np.ndarray | None, exact_first: bool = False) -> SqpResult | None:
        """`exact_first`: the first iteration too uses the Lagrangian Hessian at the warm start's multipliers
        and its active set (for a warm start of nearly this very problem, whose multipliers fit it)."""
        c = self.c
        self.why, self.trace = "", []   # diagnostics of the last solve: why it gave up, |step|, violation
        lbg, ubg, lbx, ubx = bounds
        z0 = p[:NZ]
        lbt, ubt = lbg[self.n_dyn:], ubg[self.n_dyn:]
        rows = np.flatnonzero(np.isfinite(lbt) | np.isfinite(ubt))
        # variable bounds of any w component (q and qd limits; a preset may bound others) as rows S[i] u
        yrows = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
        lby, uby = lbx, ubx
        nr = len(rows)
        a = np.empty((nr + len(yrows), c.S.shape[1]))
        a[nr:] = c.S[yrows]
        rho0 = 0
        u = w0[c.uidx].copy()
        lam_t = np.zeros(len(lbt)) if lam_g0 is None else lam_g0[self.n_dyn:].copy()
        lam_q = np.concatenate([lam_t[rows], np.zeros(len(yrows)) if lam_x0 is None else lam_x0[yrows]])
        if exact_first:
            # an interior-point start (IPOPT's) has small multipliers on every inactive row: they are no
            # active set (taken as one, the first steps were 20-150 rad/s^2 for a 1e-4 change of start)
            noise = WARM_ACTIVE * max(1.0, float(np.max(np.abs(lam_q), initial=0.0)))
            lam_q[np.abs(lam_q) <= noise] = 0.0
            lam_t[rows] = lam_q[:nr]
        for it in range(MAX_ITER_CONVERGING):
            if it >= MAX_ITER and not _contracting(self.trace):
                break
            w = c.w_of(u, z0)
            g, jt = self._jacobian(w, p)
            grad_w = self._grad(w, p)[1].copy()
            grad_u = c.St @ grad_w
            a[:nr] = (jt @ c.S)[rows]
            wy = w[yrows]
            lo = np.concatenate([lbt[rows] - g[rows], lby[yrows] - wy])
            hi = np.concatenate([ubt[rows] - g[rows], uby[yrows] - wy])
            lo[~np.isfinite(lo)] = -BIG
            hi[~np.isfinite(hi)] = BIG
            eq = lo == hi
            if it > 0 and self._kkt_ok(a, lo, hi, lam_q, grad_u):
                return self._result(u, p, lam_t, lam_q[nr:], yrows, it, (w, jt, grad_w))
            if it == 0 and not exact_first:
                hu, expect = c.hf_u, eq
            else:
                hu, expect = self._hessian_u(w, p, lam_t), eq | (np.abs(lam_q) > ACTIVE)
            target = np.where(lam_q > 0, hi, lo)
            h, f, rho0, chol = _convexify(hu, grad_u, a[expect], target[expect], rho0)
            step = _working_set_step(chol, f, a, lo, hi, expect, target, lam_q) if it > 0 or exact_first else None
            if step is None:
                step = _qp(h, f, a, lo, hi, eq | expect)
                if step is None:
                    self.why = f"qp failed at iteration {it}"
                    return None
            d, lam_q = step
            lam_t = np.zeros(len(lbt))
            lam_t[rows] = lam_q[:nr]
            u = u + d
            consistent = bool(np.all((eq | (np.abs(lam_q) > ACTIVE))[expect]))
            lin_viol = max(0.0, float(np.max(lo)), float(-np.min(hi)))
            self.trace.append((float(np.max(np.abs(d))), lin_viol, rho0))
            scale = max(1.0, float(np.max(np.abs(u))))
            small = np.max(np.abs(d)) < STEP_TOL * scale
            stalled = len(self.trace) >= 2 and max(t[0] for t in self.trace[-2:]) < STALL_TOL * scale
            if (small and consistent and lin_viol < LIN_TOL) or (stalled and lin_viol < STALL_VIOL):
                return self._result(u, p, lam_t, lam_q[nr:], yrows, it + 1)
        self.why = f"no convergence in {len(self.trace)} iterations"
        return None

    @staticmethod
    def _kkt_ok(a: np.ndarray, lo: np.ndarray, hi: np.ndarray, lam: np.ndarray, grad: np.ndarray) -> bool:
        """The current point with the last QP's multipliers is a KKT point: feasible rows, stationary
        (relative to the gradient), multipliers only on rows at the bound they push against. Checked
        before the next QP, so the last iteration needs no Hessian and no QP."""
        if max(float(np.max(lo)), float(-np.min(hi))) > LIN_TOL:
            return False
        stat = grad + a.T @ lam
        if np.max(np.abs(stat)) > DUAL_TOL * max(1.0, float(np.max(np.abs(grad)))):
            return False
        # complementarity: lam > 0 pushes against the upper bound (slack hi), lam < 0 the lower (slack -lo)
        slack = np.where(lam > 0, hi, np.where(lam < 0, -lo, 0.0))
        return bool(np.max(np.abs(lam) * np.minimum(slack, BIG)) <= COMPL_TOL)

    def _result(self, u, p, lam_t, lam_y, yrows, iterations, at=None) -> SqpResult:
        """Lifted multipliers: the task rows' from the QP, the dynamics' from stationarity in (q, qd).
        `at`: (w, task Jacobian, cost gradient) already evaluated at this u (the KKT exit)."""
        c = self.c
        lam_x = np.zeros(self.nw)
        lam_x[yrows] = lam_y
        if at is None:
            w = c.w_of(u, p[:NZ])
            _, jt = self._jacobian(w, p)
            grad_w = self._grad(w, p)[1]
        else:
            w, jt, grad_w = at
        r = grad_w + jt.T @ lam_t + lam_x
        mu = -c.ay_inv_t @ r[c.yidx]
        return SqpResult(w, np.concatenate([mu, lam_t]), lam_x, iterations)


def _contracting(trace: list[tuple[float, float, int]]) -> bool:
    """The last three steps shrank by CONTRACTING each, or the step by WINDOW_RATE over WINDOW iterations with the
    linearised violation: the iterates converge, only slowly (walk
    requests far from the warm start took 11-14 iterations; those that wander never contract)."""
    steps = [t[0] for t in trace[-3:]]
    if len(steps) == 3 and steps[2] <= CONTRACTING * steps[1] and steps[1] <= CONTRACTING * steps[0]:
        return True
    return (len(trace) > WINDOW and trace[-1][0] <= WINDOW_RATE * trace[-1 - WINDOW][0]
            and trace[-1][1] <= trace[-1 - WINDOW][1])


def _convexify(hu: np.ndarray, grad: np.ndarray, a_act: np.ndarray, r_act: np.ndarray, first: int = 0):
    """hu + rho A^T A (rows normalised) with the smallest rho of RHO[first:] that makes it positive
    definite, the gradient term that keeps a QP solution with A d = r unchanged, and rho's index (the
    next iteration starts there: one Cholesky instead of several). If none does, the eigenvalues of the
    most penalised one are clipped (at walks' 9-catches from the library, 35 of 40 SQPs gave up here)."""
    norms = np.linalg.norm(a_act, axis=1)
    norms[norms == 0] = 1.0
    an = a_act / norms[:, None]
    rn = r_act / norms
    ata = an.T @ an
    for i in range(first, len(RHO)):
        h = hu + RHO[i] * ata if RHO[i] else hu
        try:
            chol = np.linalg.cholesky(h)
        except np.linalg.LinAlgError:
            continue
        return h, grad - RHO[i] * (an.T @ rn), i, chol
    # indefinite beyond the expected rows' span (iterates far from the optimum): clip the eigenvalues
    # of the penalised Hessian at the cost's smallest (a modified Newton step; no longer exact there)
    h = hu + RHO[-1] * ata
    e, v = np.linalg.eigh(h)
    h = (v * np.maximum(e, CLIP_FLOOR)) @ v.T
    return h, grad - RHO[-1] * (an.T @ rn), len(RHO) - 1, np.linalg.cholesky(h)


def _working_set_step(chol, f, a, lo, hi, work, target, lam_prev):
    """The QP's solution if its active set is the working set `work` (the last QP's, which near the
    solution no longer changes): the KKT system solved through the Hessian's Cholesky factor L (the
    Schur complement Y^T Y, Y = L^-1 A_W^T: half the work of factoring the whole KKT matrix), accepted
    only if every other row holds and every multiplier pushes the right way (then it is the QP's unique
    solution). None otherwise (also when the working set's rows are dependent)."""
    aw = a[work]
    try:
        y = solve_triangular(chol, aw.T, lower=True, check_finite=False)
        z = solve_triangular(chol, -f, lower=True, check_finite=False)
        lam_w = np.linalg.solve(y.T @ y, y.T @ z - target[work]) if aw.shape[0] else np.zeros(0)
    except np.linalg.LinAlgError:
        return None
    d = solve_triangular(chol, z - y @ lam_w, lower=True, trans="T", check_finite=False)
    if not np.all(np.isfinite(d)):
        return None
    ineq = (lo != hi)[work]
    upper = (lam_prev > 0)[work]
    if np.any(ineq & upper & (lam_w < -ACTIVE)) or np.any(ineq & ~upper & (lam_w > ACTIVE)):
        return None
    ad = a @ d
    if np.any(ad < lo - LIN_TOL) or np.any(ad > hi + LIN_TOL):
        return None
    lam = np.zeros(a.shape[0])
    lam[work] = lam_w
    return d, lam


def _qp(h, f, a, lo, hi, keep):
    """DAQP on the rows that can matter: `keep` and those within NEAR (in u units) of a bound. Its set-up
    costs ~m n^2 and most of the 192 joint-limit rows are far from theirs; a row left out that the step
    breaks is added and the QP solved again. Returns (d, multipliers of all rows) or None."""
    norms = np.linalg.norm(a, axis=1)
    norms[norms == 0] = 1.0
    slack = np.minimum(hi, -lo) / norms
    use = keep | (slack < NEAR)
    for _ in range(3):
        idx = np.flatnonzero(use)
        sense = np.where(lo[idx] == hi[idx], EQUALITY, INEQUALITY).astype(np.int32)
        d, _, flag, info = daqp.solve(h, f, np.ascontiguousarray(a[idx]), hi[idx], lo[idx], sense)
        if flag < 1:
            return None
        ad = a @ d
        broken = ~use & ((ad < lo - LIN_TOL) | (ad > hi + LIN_TOL))
        if not broken.any():
            lam = np.zeros(a.shape[0])
            lam[idx] = info["lam"]
            return d, lam
        use |= broken
    return None
