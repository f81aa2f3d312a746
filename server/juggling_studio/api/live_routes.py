"""`GET/POST /api/live`: read and change what the live juggler does, as typing in the view does."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, HTTPException, Query
from pydantic import BaseModel, ConfigDict, Field

from juggling_studio.api.problems import BAD_INPUT, problem
from juggling_studio.api.studio import live_view
from juggling_studio.viewer.graph_view import MAX_HEIGHT, graph_layout, sync_graph_layout

router = APIRouter(prefix="/api/live", tags=["live"], responses={
    **BAD_INPUT, 503: problem("the live view is not running (the studio was started with --no-live)")})


class LiveRequest(BaseModel):
    """Every field is optional; only those given change."""

    model_config = ConfigDict(extra="forbid", strict=True)  # "5" or true is not a count: 422, not a guess
    pattern: str | None = Field(None, max_length=100, description="a siteswap, vanilla (423) or sync ((4,4), (6x,4)*); "
                                "another notation or ball count than the one juggled starts over", examples=["423"])
    state: str | None = Field(
        None, max_length=40, description="a state of the current graph (0/1, leftmost = now; sync: left|right rows, "
        "e.g. 1100|1100): fly there and loop through it"
    )
    playing: bool | None = None
    speed: float | None = Field(None, description="1 = real time, below 1 = slow motion")
    preset: str | None = Field(None, max_length=40)
    restart: bool = False


@router.get("")
def get_live(live=Depends(live_view)) -> dict[str, Any]:
    return live.snapshot()


@router.post("")
def post_live(body: LiveRequest, live=Depends(live_view)) -> dict[str, Any]:
    try:
        return live.request(**body.model_dump())
    except ValueError as exc:  # SiteswapError is a ValueError: the explanation goes back as is
        raise HTTPException(422, str(exc)) from None


@router.get("/graph")
def get_live_graph(
    live=Depends(live_view),
    sync: bool | None = Query(None, description="the sync graph (throw pairs up to 8) or the vanilla one; default: "
                              "the notation juggled now"),
) -> dict[str, Any]:
    """The state graph of the ball count juggled now, laid out for the page (x, y in [0, 1])."""
    status = live.snapshot()
    balls = int(status.get("balls") or 3)
    if status.get("sync") if sync is None else sync:
        return sync_graph_layout(balls)
    return graph_layout(balls, MAX_HEIGHT)


@router.get("/ladder")
def get_live_ladder(live=Depends(live_view)) -> dict[str, Any]:
    """The last seconds of throws (caught, dropped) and the committed ones, for the ladder diagram."""
    return live.ladder_view()


@router.get("/timelines")
def get_live_timelines(live=Depends(live_view)) -> dict[str, str]:
    """Each hand's constraint timeline of its current cycle, as SVG."""
    return live.timelines()
