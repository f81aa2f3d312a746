"""REST for scripted runs: submit (answers an id at once), read, list, cancel."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Path, Query, Request
from pydantic import BaseModel, ConfigDict, Field

from juggling_studio.api.problems import BAD_INPUT, problem
from juggling_studio.api.runs import CANCELLED, DONE, FAILED, QUEUED, RUNNING
from juggling_studio.siteswap.limits import MAX_INPUT_CHARS
from juggling_studio.viewer.graph_view import MAX_HEIGHT

STATUSES = (QUEUED, RUNNING, DONE, FAILED, CANCELLED)
NO_RUN = {404: problem("no run with this id")}
RunId = Annotated[str, Path(max_length=64, description="the id POST /api/runs answered")]

router = APIRouter(prefix="/api/runs", tags=["runs"], responses=BAD_INPUT)


class RunRequest(BaseModel):
    """A scripted run; the fields of `juggling_studio.sim.runs.RunConfig`."""

    model_config = ConfigDict(extra="forbid", strict=True)  # "5" or true is not a count: 422, not a guess
    kind: Literal["pattern", "sequence", "between", "walk"] = Field(
        description="pattern: one siteswap (vanilla 423 or sync (4,4)); sequence: several in turn; between: back "
        "and forth between two; walk: a random walk on the state graph of `balls` balls (sync: the sync graph)"
    )
    patterns: list[Annotated[str, Field(max_length=MAX_INPUT_CHARS)]] = Field(
        default_factory=list, max_length=50, examples=[["423"]])
    balls: int | None = Field(None, ge=1, le=MAX_HEIGHT, description="for a walk")
    max_height: int = Field(MAX_HEIGHT, ge=2, le=MAX_HEIGHT)
    catches: int = Field(100, ge=1, le=100_000, description="stop after this many catches (or at the first drop)")
    preset: str = Field("full", max_length=40, description="constraint preset of the planner (GET /api/live lists)")
    seed: int = Field(0, ge=0, le=2**31 - 1)
    # issue 12 (docs/simulation.md "Beyond the idealized world"); off by default; ranges checked by check_config
    tracker_noise_mm: float = Field(0.0, description="camera noise (sigma, mm): the planner sees filtered estimates")
    tracker_latency_ms: float = Field(0.0, description="camera frames reach the filter this late (ms)")
    camera_hz: float | None = Field(None, description="camera rate (150 Hz once the tracker is on)")
    planning_latency: float | Literal["measured"] = Field(
        0.0, description="ms before a new plan acts, or 'measured' (each solve's wall time: not reproducible)")
    torque_limits: bool = Field(False, description="the WAM's motor limits: scene ctrlrange and full+limits planner")
    sync: bool = Field(False, description="a walk on the sync state graph (both hands throw at once, max height "
                       "8); sync patterns, e.g. (4,4) or (6x,4)*, are told by their text")


def _check(body: RunRequest) -> dict[str, Any]:
    """The config to store, or RunConfigError (a ValueError) naming the problem and the fix.

    The simulation's own check (`check_config`: the siteswap core's validation plus what the robot
    can throw and the scene can hold) decides, so the REST API and the CLI refuse the same things.
    """
    from juggling_studio.sim.runs import RunConfig, RunConfigError, check_config

    if body.kind == "walk" and body.patterns:  # RunConfig's default patterns would hide them from check_config
        raise RunConfigError("a walk takes balls, not patterns: drop `patterns` or use kind 'pattern'")

    config = RunConfig.from_dict(body.model_dump(exclude_none=True))
    parsed = check_config(config)
    if body.kind != "walk":  # store the patterns as the core writes them
        config = RunConfig.from_dict({**config.to_dict(), "patterns": [str(s) for s in parsed]})
    return config.to_dict()


SUBMITTED = {202: {"description": "queued: its id, status and config", "links": {
    "GetRun": {"operationId": "get_run_api_runs__run_id__get", "parameters": {"run_id": "$response.body#/id"},
               "description": "the run's status, progress and result"},
    "CancelRun": {"operationId": "cancel_run_api_runs__run_id__delete", "parameters": {"run_id": "$response.body#/id"},
                  "description": "cancel it"},
}}}


@router.post("", status_code=202, responses=SUBMITTED)
def submit_run(body: RunRequest, request: Request) -> dict[str, Any]:
    try:
        config = _check(body)
    except ValueError as exc:
        raise HTTPException(422, str(exc)) from None
    run = request.app.state.runs.submit(config)
    request.app.state.pool.wake()
    return run


@router.get("")
def list_runs(request: Request, status: str | None = Query(None, max_length=20, description=", ".join(STATUSES)),
              limit: int = Query(100, ge=1, le=1000)) -> dict[str, Any]:
    if status is not None and status not in STATUSES:  # a typo would list nothing and look like an empty queue
        raise HTTPException(422, f"unknown status {status!r}: use one of {', '.join(STATUSES)}")
    store = request.app.state.runs
    return {"runs": store.list(status, limit), "counts": store.counts(),
            "workers": request.app.state.pool.workers, "active": request.app.state.pool.active}


@router.get("/{run_id}", responses=NO_RUN)
def get_run(run_id: RunId, request: Request) -> dict[str, Any]:
    run = request.app.state.runs.get(run_id)
    if run is None:
        raise HTTPException(404, f"no run {run_id!r}: GET /api/runs lists them")
    return run


@router.delete("/{run_id}", responses=NO_RUN, summary="Cancel a run (its record stays, with status cancelled)")
def cancel_run(run_id: RunId, request: Request) -> dict[str, Any]:
    run = request.app.state.runs.cancel(run_id)
    if run is None:
        raise HTTPException(404, f"no run {run_id!r}: GET /api/runs lists them")
    request.app.state.pool.wake()
    return run
