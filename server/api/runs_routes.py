"""REST for scripted runs: submit (answers an id at once), read, list, cancel."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, HTTPException, Request
from pydantic import BaseModel, ConfigDict, Field

from server.siteswap.notation import analyze
from server.viewer.graph_view import MAX_HEIGHT
from server.viewer.patterns import validate_pattern

router = APIRouter(prefix="/api/runs", tags=["runs"])


class RunRequest(BaseModel):
    """A scripted run; the fields of `server.sim.runs.RunConfig`."""

    model_config = ConfigDict(extra="forbid")
    kind: Literal["pattern", "sequence", "between", "walk"] = Field(
        description="pattern: one siteswap; sequence: several in turn; between: back and forth between two; "
        "walk: a random walk on the state graph of `balls` balls"
    )
    patterns: list[str] = Field(default_factory=list, max_length=50, examples=[["423"]])
    balls: int | None = Field(None, ge=1, le=MAX_HEIGHT, description="for a walk")
    max_height: int = Field(MAX_HEIGHT, ge=2, le=MAX_HEIGHT)
    catches: int = Field(100, ge=1, le=100_000, description="stop after this many catches (or at the first drop)")
    preset: str | None = Field(None, max_length=40, description="constraint preset of the planner")
    seed: int = Field(0, ge=0, le=2**31 - 1)


def _check(body: RunRequest) -> dict[str, Any]:
    """The config to store, or ValueError naming the problem and the fix."""
    need = {"pattern": (1, 1), "sequence": (2, 50), "between": (2, 2), "walk": (0, 0)}[body.kind]
    if not need[0] <= len(body.patterns) <= need[1]:
        want = {"pattern": "exactly one pattern", "sequence": "two or more patterns",
                "between": "exactly two patterns", "walk": "no patterns (give balls instead)"}[body.kind]
        raise ValueError(f"a {body.kind} run takes {want} in 'patterns', got {len(body.patterns)}")
    patterns = [validate_pattern(p) for p in body.patterns]
    for p in patterns:
        if max(analyze(p).throws) > body.max_height:
            raise ValueError(f"{p} throws higher than max_height {body.max_height}; raise max_height")
    if body.kind == "between" and analyze(patterns[0]).balls != analyze(patterns[1]).balls:
        raise ValueError(
            f"{patterns[0]} and {patterns[1]} juggle different numbers of balls; "
            "a transition needs patterns of the same ball count"
        )
    if body.kind == "walk" and body.balls is None:
        raise ValueError("a walk run needs 'balls' (e.g. 5, as in the paper)")
    config = body.model_dump()
    config["patterns"] = patterns
    try:  # the simulation's own checks, where it has them (presets, limits)
        from server.sim.runs import RunConfig

        RunConfig(**config)
    except ImportError:
        pass
    except TypeError as exc:
        raise ValueError(f"run config not accepted: {exc}") from None
    return config


@router.post("", status_code=202)
def submit_run(body: RunRequest, request: Request) -> dict[str, Any]:
    try:
        config = _check(body)
    except ValueError as exc:
        raise HTTPException(422, str(exc)) from None
    run = request.app.state.runs.submit(config)
    request.app.state.pool.wake()
    return run


@router.get("")
def list_runs(request: Request, status: str | None = None, limit: int = 100) -> dict[str, Any]:
    store = request.app.state.runs
    return {"runs": store.list(status, max(1, min(limit, 1000))), "counts": store.counts(),
            "workers": request.app.state.pool.workers, "active": request.app.state.pool.active}


@router.get("/{run_id}")
def get_run(run_id: str, request: Request) -> dict[str, Any]:
    run = request.app.state.runs.get(run_id)
    if run is None:
        raise HTTPException(404, f"no run {run_id!r}: GET /api/runs lists them")
    return run


@router.delete("/{run_id}")
def cancel_run(run_id: str, request: Request) -> dict[str, Any]:
    run = request.app.state.runs.cancel(run_id)
    if run is None:
        raise HTTPException(404, f"no run {run_id!r}: GET /api/runs lists them")
    request.app.state.pool.wake()
    return run
