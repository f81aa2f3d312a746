"""REST routes of the siteswap core, with the same fields as the CLI's `--json` output.

Every route that takes a pattern takes both notations, vanilla (`423`) and sync (`(4,4)`, `(6x,4)*`), as the
CLI does (`siteswap.sync.either` decides); /api/patterns and /api/graph take `sync=true`. Sync answers carry
`sync: true` and write throws as throw pairs (`"(4x,6)"`).

Every SiteswapError (bad input, or a request above a limit) answers 422 with the explanation. Text
inputs are bounded in length before any parsing (the schema says how long), and every route that
computes runs on the bounded pool of `heavy.py`, so a burst of large requests cannot starve the rest.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, Path, Query, Request
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field

from juggling_studio.api.heavy import accepts_gzip
from juggling_studio.api.problems import BAD_INPUT, GUARDED, problem
from juggling_studio.siteswap import TABLE_I, analyze, analyze_sync
from juggling_studio.siteswap.limits import MAX_HEIGHT, MAX_INPUT_CHARS, MAX_PERIOD
from juggling_studio.siteswap.sync import is_sync_text
from juggling_studio.siteswap.sync.either import graph_either, patterns_either, transition_both_ways
from juggling_studio.siteswap.sync.limits import MAX_SYNC_PERIOD

BUSY = {503: problem("the studio is busy with many computations: retry after the Retry-After seconds")}
router = APIRouter(prefix="/api", tags=["siteswap"], responses={**BAD_INPUT, **BUSY, **GUARDED})

PatternText = Annotated[str, Path(max_length=MAX_INPUT_CHARS, description="throws 0-9 and a-z (10-35), e.g. 423, or "
                                  "sync throw pairs (left,right) with x for a crossing throw, e.g. (4,4) or (6x,4)*")]
ExcludeText = Query("", max_length=100, pattern=r"^[0-9x ,\-]*$",
                    description="throws not to use, e.g. 1 or 0,1; in sync 2 (2 and 2x) or 4x (the crossing 4 only)")
SyncFlag = Query(False, description="synchronous siteswaps: both hands throw at once, (4,4), (6x,4)*")


class RobotFields(BaseModel):
    robot_juggles: bool | None = Field(description="the simulated robot can juggle it (None: not a valid pattern)")
    robot_problem: str | None = Field(description="why the robot cannot (a 1-throw, a throw above 9, ...)")


class SiteswapInfo(RobotFields):
    pattern: str
    valid: bool
    balls: int
    period: int = Field(description="minimal period")
    max_throw: int
    ground: bool = Field(description="the loop passes through the ground state")
    prime: bool = Field(description="the loop visits no state twice")
    states: list[str] = Field(description="state before each throw, leftmost = this beat")
    canonical: str = Field(description="highest rotation, as Table I writes it")
    entry: list[int] | None = Field(description="shortest throws from the ground state (None: graph above the limit)")
    exit: list[int] | None = Field(description="shortest throws back to the ground state")
    error: None = None


class SyncSiteswapInfo(SiteswapInfo):
    """A sync pattern's answer: the vanilla fields, throws as throw-pair texts, periods in throw pairs."""

    sync: Literal[True]
    period: int = Field(description="minimal period in throw pairs")
    states: list[str] = Field(description="two-hand state (left|right) before each throw pair, leftmost = now")
    canonical: str = Field(description="highest form over rotations and the mirror image")
    throw_pairs: list[str] = Field(description="the throw pairs of one period, e.g. (6x,4)")
    entry: list[str] | None = Field(description="shortest throw pairs from a ground state (None: graph too large)")
    exit: list[str] | None = Field(description="shortest throw pairs back to a ground state")


class PatternInfo(RobotFields):
    pattern: str
    sync: bool | None = Field(None, description="true for a sync pattern (absent for vanilla ones)")


class Edge(BaseModel):
    model_config = ConfigDict(populate_by_name=True)
    source: str = Field(alias="from")
    target: str = Field(alias="to")
    throw: int


class Graph(BaseModel):
    balls: int
    max_height: int
    exclude: list[int]
    nodes: list[str] = Field(description="states, max_height characters each, the ground state first")
    edges: list[Edge]


class TransitionInfo(BaseModel):
    model_config = ConfigDict(populate_by_name=True)
    source: str = Field(alias="from")
    target: str = Field(alias="to")
    max_height: int
    throws: list[int]
    notation: str
    from_state: str
    to_state: str
    states: list[str]
    exit_index: int | None = Field(description="beat of the source pattern the transition leaves from")
    entry_index: int | None = Field(description="beat of the target pattern to continue with")
    back: list[int] = Field(description="the shortest throws back")
    back_states: list[str]


class SyncEdge(Edge):
    throw: str = Field(description="the throw pair with the fewest crossings, e.g. (4,4)")
    throws: list[str] = Field(description="every throw pair from this state to that one")


class SyncGraph(Graph):
    sync: Literal[True]
    exclude: list[str]
    nodes: list[str] = Field(description="two-hand states left|right, max_height // 2 places a row, ground first")
    edges: list[SyncEdge]


class SyncTransitionInfo(TransitionInfo):
    sync: Literal[True]
    throws: list[str] = Field(description="throw pairs, e.g. (4x,6)")
    exit_index: int | None = Field(description="throw pair of the source pattern the transition leaves from")
    entry_index: int | None = Field(description="throw pair of the target pattern to continue with")
    back: list[str] = Field(description="the shortest throw pairs back")


async def _answer(request: Request, func, *args: Any) -> Response:
    """`func(*args)` on the app's bounded pool (heavy.py), gzipped for clients that accept it."""
    return await request.app.state.heavy.json(func, args, accepts_gzip(request.headers))


def _robot_fields(pattern: str, sync: bool) -> dict[str, Any]:
    """What the robot makes of a valid pattern: the simulation's check, as a run applies it (either notation)."""
    from juggling_studio.sim.runs import robot_fields

    return robot_fields(analyze_sync(pattern) if sync else analyze(pattern))


def _siteswap_info(pattern: str) -> dict[str, Any]:
    sync = is_sync_text(pattern)
    siteswap = analyze_sync(pattern) if sync else analyze(pattern)
    return {**siteswap.to_dict(), **_robot_fields(siteswap.pattern, sync)}


@router.get("/siteswaps/{pattern}", summary="Validate a siteswap (vanilla or sync) and give its properties",
            response_model=SiteswapInfo | SyncSiteswapInfo)
async def get_siteswap(pattern: PatternText, request: Request) -> Response:
    return await _answer(request, _siteswap_info, pattern)


def _patterns(counts: str, max_height: int, max_period: int, exclude: str, robot: bool, prime: bool, ground: bool,
              excited: bool, sync: bool = False) -> list[dict]:
    found = patterns_either(counts, max_height, max_period, exclude, sync, prime=prime, ground=ground,
                            excited=excited)
    extra = {"sync": True} if sync else {}
    rows = [{"pattern": p, **extra, **_robot_fields(p, sync)} for p in found]
    return [r for r in rows if r["robot_juggles"]] if robot else rows


@router.get("/patterns", summary="Enumerate siteswaps (vanilla or sync), one per rotation, each with whether the "
            "robot juggles it", response_model=list[PatternInfo])
async def get_patterns(
    request: Request,
    balls: str = Query(..., max_length=100, pattern=r"^[0-9 ,\-]+$",
                       description="a count, a range like 3-9, or a list like 3,5"),
    max_height: int = Query(9, ge=0, le=MAX_HEIGHT, description=f"highest throw (0-{MAX_HEIGHT})"),
    max_period: int = Query(3, ge=1, le=MAX_PERIOD, description=f"longest (minimal) period (1-{MAX_PERIOD}; in "
                            f"sync, throw pairs, 1-{MAX_SYNC_PERIOD})"),
    exclude: str = ExcludeText,
    prime: bool = False,
    ground: bool = False,
    excited: bool = False,
    robot: bool = Query(False, description="only patterns the robot juggles"),
    sync: bool = SyncFlag,
) -> Response:
    return await _answer(request, _patterns, balls, max_height, max_period, exclude, robot, prime, ground, excited,
                         sync)


@router.get("/graph", summary="The state graph (vanilla or sync) for a number of balls and a max height",
            response_model=Graph | SyncGraph)
async def get_graph(
    request: Request,
    balls: int = Query(ge=0, le=MAX_HEIGHT),
    max_height: int = Query(ge=0, le=MAX_HEIGHT, description=f"highest throw (0-{MAX_HEIGHT})"),
    exclude: str = ExcludeText,
    sync: bool = SyncFlag,
) -> Response:
    return await _answer(request, graph_either, balls, max_height, exclude, sync)


@router.get("/transitions", summary="Shortest throws between two patterns or [states], both ways (both vanilla or "
            "both sync)", response_model=TransitionInfo | SyncTransitionInfo)
async def get_transition(
    request: Request,
    source: str = Query(..., alias="from", max_length=MAX_INPUT_CHARS,
                        description="a pattern (423) or a state in brackets ([11010]); sync: (4,4) or [1100|1100]"),
    target: str = Query(..., alias="to", max_length=MAX_INPUT_CHARS),
    max_height: int | None = Query(None, ge=0, le=MAX_HEIGHT,
                                   description="highest throw (default 9, 8 in sync, or the patterns' highest)"),
    exclude: str = ExcludeText,
) -> Response:
    return await _answer(request, transition_both_ways, source, target, max_height, exclude)


@router.get("/table1", summary="The paper's Table I, by number of balls")
async def get_table_i() -> dict[str, list[str]]:
    return {str(balls): list(patterns) for balls, patterns in TABLE_I.items()}
