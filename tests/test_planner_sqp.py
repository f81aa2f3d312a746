"""The SQP fast path (sqp.py) against IPOPT on the real scene, and the background compile of the planner."""

from __future__ import annotations

import threading
from pathlib import Path
import time

import casadi as ca
import numpy as np
import pytest

import juggling_studio.planner.compile as compile_mod
from juggling_studio.planner import CycleRequest
from juggling_studio.planner.hand import from_robot
from juggling_studio.planner.constraints import constraint_names
from juggling_studio.planner.problem import N_DYN, NZ
from juggling_studio.planner.scenarios import ball_arcs, scenarios
from juggling_studio.planner.solver import Planner, default_planner

TRIPLES = [(3, 3, 3), (4, 4, 4), (5, 3, 4), (7, 5, 3), (9, 9, 9)]


@pytest.fixture(scope="module")
def hands() -> dict:
    return {s: from_robot(s) for s in ("left", "right")}


@pytest.fixture(scope="module")
def planner(hands) -> Planner:
    return default_planner("right")


def _request(planner: Planner, hands, key, start=None) -> CycleRequest:
    sc = scenarios()[key]
    inc, others = ball_arcs(sc, hands, "right")
    q0, qd0, qdd0 = start if start is not None else planner.nominal_start(sc.prev)
    return CycleRequest("right", q0, qd0, qdd0, sc.prev, sc.next, inc, others, incoming_throw=sc.incoming or None)


def _ipopt_alone(planner: Planner, req: CycleRequest):
    """The plan IPOPT makes of `req` with the SQP switched off (from the same warm starts)."""
    saved = planner._sqp.solve
    try:
        planner._sqp.solve = lambda *a, **k: None
        planner.recent.clear()
        return planner.plan(req)
    finally:
        planner._sqp.solve = saved


@pytest.mark.slow
@pytest.mark.parametrize("key", TRIPLES)
def test_sqp_finds_ipopts_optimum_from_a_moved_start(planner, hands, key) -> None:
    """From the library solution with the start state moved (as a predecessor cycle leaves it), the SQP
    converges to a point that meets every row within 1e-6, with the cost IPOPT finds from the same start."""
    lib = planner.library.get((*key, "full", ()))
    if lib is None:
        planner.plan(_request(planner, hands, key), warm="lq")
        lib = planner.library[(*key, "full", ())]
    z = lib.z0 + np.concatenate([np.full(4, 0.01), np.full(4, 0.05), np.full(4, 1.0)])
    req = _request(planner, hands, key, (z[:4], z[4:8], z[8:]))
    planner.recent.clear()
    fast = planner.plan(req)
    assert fast.success and fast.max_violation <= 1e-6
    assert fast.status == "SQP_Converged", (key, fast.status, fast.attempts)
    ref = _ipopt_alone(planner, req)
    assert ref.success and ref.status != "SQP_Converged"
    assert fast.cost == pytest.approx(ref.cost, rel=1e-5)
    assert np.max(np.abs(fast.qdd - ref.qdd)) < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("key", TRIPLES)
def test_a_near_start_with_its_own_multipliers_converges_in_fewer_iterations(planner, hands, key) -> None:
    """exact_first: from a solution of nearly this problem (the start moved by a takeoff's tracking error,
    ~1e-3 rad), the first iteration with the start's own multipliers and active set reaches the optimum
    of the cost's-Hessian first iteration, in fewer or as many iterations (walks: mean 4.4 -> 3.8)."""
    lib = planner.library.get((*key, "full", ()))
    if lib is None:
        planner.plan(_request(planner, hands, key), warm="lq")
        lib = planner.library[(*key, "full", ())]
    z = lib.z0 + np.concatenate([np.full(4, 1e-3), np.full(4, 5e-3), np.full(4, 0.1)])
    req = _request(planner, hands, key, (z[:4], z[4:8], z[8:]))
    ctx, p, _ = planner.context(req)
    bounds = planner.problem.bounds(ctx, constraint_names("full"))
    args = planner._warm_args(lib, p)
    runs = {}
    for exact in (False, True):
        res = planner._sqp.solve(p, bounds, args["x0"], lib.lam_g, lib.lam_x, exact_first=exact)
        assert res is not None, (key, exact, planner._sqp.why)
        runs[exact] = res
    assert runs[True].iterations <= runs[False].iterations, (key, runs[True].iterations, runs[False].iterations)
    assert np.max(np.abs(runs[True].w - runs[False].w)) < 1e-4
    fast = planner._try_sqp(planner._sqp, p, bounds, lib, exact_first=True)[0]
    assert fast is not None and fast[4] <= 1e-6


@pytest.mark.slow
@pytest.mark.parametrize("pred", [(8, 8, 2), (7, 7, 2)])
def test_sqp_continuation_reaches_a_far_start(planner, hands, pred) -> None:
    """A 2-then-7 from where a high cycle ending in a 2 leaves the arm: one SQP from the library solution
    fails (its first QP is infeasible), the SQP walked over in stages converges, to IPOPT's optimum."""
    key = (2, 2, 7)
    for k in (pred, key):
        if (*k, "full", ()) not in planner.library:
            planner.plan(_request(planner, hands, k), warm="lq")
    z = planner.library[(*pred, "full", ())].w[-12:]
    req = _request(planner, hands, key, (z[:4], z[4:8], z[8:]))
    ctx, p, _ = planner.context(req)
    bounds = planner.problem.bounds(ctx, constraint_names("full"))
    lib = planner.library[(*key, "full", ())]
    assert planner._try_sqp(planner._sqp, p, bounds, lib)[0] is None
    planner.recent.clear()
    fast = planner.plan(req)
    assert fast.success and fast.status == "SQP_Converged" and fast.warm_start == "continuation", fast.status
    ref = _ipopt_alone(planner, req)
    assert ref.success and ref.status != "SQP_Converged"
    assert fast.cost == pytest.approx(ref.cost, rel=1e-5)


@pytest.mark.slow
def test_sqp_multipliers_are_stationary(planner, hands) -> None:
    """The stored multipliers (dynamics rows recovered from stationarity) make the lifted Lagrangian's
    gradient vanish: IPOPT warm-started from an SQP solution starts at a KKT point."""
    key = (5, 5, 5)
    req = _request(planner, hands, key)
    planner.recent.clear()
    plan = planner.plan(req)
    assert plan.status == "SQP_Converged"
    sol = planner.recent[(*key, "full", ())][0]   # the newest of the kept solutions
    w, p = planner.problem.w, planner.problem.p
    grad_l = ca.Function("gl", [w, p], [ca.gradient(planner.problem.f, w), ca.jacobian(planner.problem.g, w)])
    _, pv, _ = planner.context(req)
    gf, jac = grad_l(sol.w, pv)
    r = np.asarray(gf).ravel() + np.asarray(jac).T @ sol.lam_g + sol.lam_x
    assert np.max(np.abs(r)) < 1e-6 * max(1.0, float(np.max(np.abs(np.asarray(gf)))))
    assert np.max(np.abs(sol.lam_g[:N_DYN])) > 0     # the dynamics rows do carry multipliers


def test_background_build_reports_and_calls_back(tmp_path, monkeypatch) -> None:
    """A build in the background: the status says building until the library exists, then ready, and
    every planner waiting for it is called with its path (once, however many asked)."""
    monkeypatch.setenv("JUGGLING_STUDIO_CACHE", str(tmp_path))
    x, p = ca.SX.sym("x", 2), ca.SX.sym("p", 1)
    nlp = {"x": x, "p": p, "f": ca.dot(x, x) + p, "g": x[0] + x[1]}
    release = threading.Event()
    calls = []

    def slow_compile(name, plugin, nlp, opts, so_file, verbose):
        calls.append(name)
        release.wait(10)
        so_file.write_bytes(b"lib")

    monkeypatch.setattr(compile_mod, "_compile", slow_compile)
    got = []
    compile_mod.build_in_background("bg_test", "ipopt", nlp, {}, got.append)
    compile_mod.build_in_background("bg_test", "ipopt", nlp, {}, got.append)
    assert compile_mod.build_status()["libraries"]["bg_test"]["state"] in ("queued", "building")
    assert compile_mod.build_status()["state"] == "building"
    release.set()
    assert compile_mod.wait_for_builds(timeout=10)
    assert calls == ["bg_test"]
    assert len(got) == 2 and got[0] == got[1] and got[0].read_bytes() == b"lib"
    assert compile_mod.build_status()["libraries"]["bg_test"]["state"] == "ready"


@pytest.mark.slow
def test_uncompiled_planner_plans_at_once(tmp_path, monkeypatch, hands) -> None:
    """With no compiled library (an empty cache), a planner in "never" mode solves SX-evaluated, SQP
    fast path included, and needs no gcc."""
    monkeypatch.setenv("JUGGLING_STUDIO_CACHE", str(tmp_path))
    monkeypatch.setattr(compile_mod, "_compile", lambda *a, **k: pytest.fail("compiled although told not to"))
    t0 = time.perf_counter()
    pl = Planner("right", hand=hands["right"], compiled="never")
    assert not pl.compiled and time.perf_counter() - t0 < 120
    req = _request(pl, hands, (3, 3, 3))
    first = pl.plan(req)
    assert first.success and first.max_violation <= 1e-6
    again = pl.plan(req)            # the previous solution of the same triple: the SQP's start
    assert again.success and again.status == "SQP_Converged"
    assert again.x[-1] == pytest.approx(first.x[-1], abs=1e-6)
    assert pl.library and NZ == 12


RECORDED_222 = Path(__file__).parent / "data" / "walk_seed77_2_2_2_first_qp_infeasible.json"


def _first_qp_feasible(planner: Planner, req: CycleRequest, sol, leave_out: str | None = None) -> bool:
    """Whether the SQP's first QP from `sol` (the cost's Hessian, every row linearised) has a solution,
    optionally with one constraint's rows left out."""
    import daqp

    ctx, p, _ = planner.context(req)
    lbg, ubg, lbx, ubx = planner.problem.bounds(ctx, constraint_names(req.preset, req.disabled))
    s, c = planner._sqp, planner._sqp.c
    u = planner._warm_args(sol, p)["x0"][c.uidx]
    w = c.w_of(u, p[:NZ])
    g, jt = s._jacobian(w, p)
    grad_u = c.St @ s._grad(w, p)[1].copy()
    lbt, ubt = lbg[s.n_dyn:], ubg[s.n_dyn:]
    rows = np.flatnonzero(np.isfinite(lbt) | np.isfinite(ubt))
    yrows = np.flatnonzero(np.isfinite(lbx) | np.isfinite(ubx))
    name = {b.start - s.n_dyn + j: b.constraint.name for b in planner.problem.blocks for j in range(b.constraint.dim)}
    keep = np.array([name.get(r) != leave_out for r in rows] + [True] * len(yrows))
    a = np.vstack([(jt @ c.S)[rows], c.S[yrows]])[keep]
    lo = np.concatenate([lbt[rows] - g[rows], lbx[yrows] - w[yrows]])[keep]
    hi = np.concatenate([ubt[rows] - g[rows], ubx[yrows] - w[yrows]])[keep]
    lo[~np.isfinite(lo)], hi[~np.isfinite(hi)] = -1e30, 1e30
    sense = np.where(lo == hi, 5, 0).astype(np.int32)
    return daqp.solve(c.hf_u, grad_u, np.ascontiguousarray(a), hi, lo, sense)[2] >= 1


@pytest.mark.slow
def test_recorded_2_2_2_is_planned_and_its_first_qp_conflict_is_9_against_the_catch(hands) -> None:
    """A recorded (2, 2, 2) from a walk (the mode behind most IPOPT plans of walks, docs/planner.md): the chain
    plans it within 1e-6. From the library's solution the first QP is infeasible, and only leaving out
    premature-contact (9) or the catch rows makes it feasible: the just-released 2 is also the incoming ball.
    A fix of that mode changes the second half of this test on purpose."""
    import json

    from juggling_studio.planner import BallArc

    d = json.loads(RECORDED_222.read_text())
    arc = lambda a: BallArc(a["t"], np.array(a["p"]), np.array(a["v"]))  # noqa: E731
    req = CycleRequest(d["side"], np.array(d["q0"]), np.array(d["qd0"]), np.array(d["qdd0"]), d["prev_throw"],
                       d["next_throw"], arc(d["incoming"]), [arc(a) for a in d["others"]],
                       incoming_throw=d["incoming_throw"])
    planner = default_planner(d["side"])
    if (2, 2, 2, "full", ()) not in planner.library:   # the library's entry: solved from the nominal start
        sc = scenarios()[(2, 2, 2)]
        inc, others = ball_arcs(sc, hands, d["side"])
        planner.plan(CycleRequest(d["side"], *planner.nominal_start(2), 2, 2, inc, others, incoming_throw=2), warm="lq")
    lib = planner.library[(2, 2, 2, "full", ())]
    assert not _first_qp_feasible(planner, req, lib)
    assert _first_qp_feasible(planner, req, lib, leave_out="premature-contact")
    assert not _first_qp_feasible(planner, req, lib, leave_out="roll-out")
    planner.recent.clear()
    plan = planner.plan(req)
    assert plan.success and plan.max_violation <= 1e-6, (plan.status, plan.max_violation)
