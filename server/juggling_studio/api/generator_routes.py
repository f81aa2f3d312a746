"""The page's generator and its suggestions while typing: what the robot can juggle, a click away.

`GET /api/generator` lists the siteswaps of the core's enumeration that the robot can throw (no
1s, throws up to 9, balls the scene holds), each with what a juggler wants to know (ground or
excited, prime, in the paper's Table I). `GET /api/suggest?text=...` completes a half-typed
siteswap: the patterns that start with it, each with the transition from the live juggler's
current state (as juggle-suggest does for jugglers), the shortest first. Both take sync patterns:
`/api/generator?sync=true`, and text starting with `(` (api/sync_generator.py).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from fastapi import APIRouter, HTTPException, Query, Request

from juggling_studio.siteswap import TABLE_I, SiteswapError, analyze, enumerate_patterns, parse_int_set, transition
from juggling_studio.sim.runs import robot_throw_problem
from juggling_studio.sim.schedule import EXCLUDED, MAX_HEIGHT
from juggling_studio.siteswap.notation import parse

from juggling_studio.api.problems import BAD_INPUT
from juggling_studio.api.sync_generator import describe_sync, sync_generator, sync_suggest
from juggling_studio.siteswap.sync.notation import is_sync_text

router = APIRouter(prefix="/api", tags=["generator"], responses=BAD_INPUT)

SUGGEST_PERIOD = 5
"""Longest period of a suggestion (enumerating 5 balls to period 5 takes milliseconds)."""
SUGGEST_LIMIT = 12
IN_TABLE_I = {p for patterns in TABLE_I.values() for p in patterns}


@lru_cache(maxsize=1)
def _scene_balls() -> int:
    from juggling_studio.sim.scene import load_scene

    return load_scene().n_balls


def _describe(pattern: str) -> dict[str, Any]:
    s = analyze(pattern)
    return {"pattern": s.pattern, "balls": s.balls, "period": s.period, "max_throw": s.max_throw,
            "ground": s.is_ground, "state": s.states()[0], "prime": s.is_prime, "table_i": s.pattern in IN_TABLE_I
            or any(r in IN_TABLE_I for r in _rotations(s.pattern))}


def _rotations(text: str) -> list[str]:
    return [text[i:] + text[:i] for i in range(len(text))]


@lru_cache(maxsize=64)
def _robot_patterns(balls: tuple[int, ...], max_height: int, max_period: int) -> tuple[str, ...]:
    return tuple(enumerate_patterns(list(balls), max_height, max_period, exclude=list(EXCLUDED)))


@router.get("/generator", summary="Siteswaps the robot can juggle, with their properties")
def generator(
    balls: str = Query("3", description="a count, a range like 3-5, or a list like 3,5"),
    max_height: int = Query(MAX_HEIGHT, description=f"highest throw (the robot's: {MAX_HEIGHT})"),
    max_period: int = Query(3, description="longest (minimal) period (sync: in throw pairs)"),
    prime: bool = False,
    ground: bool = False,
    excited: bool = False,
    limit: int = Query(300, ge=1, le=2000),
    sync: bool = Query(False, description="sync patterns: both hands throw at once, (4,4), (6x,4)*"),
) -> dict[str, Any]:
    try:
        counts = parse_int_set(balls, "balls")
        if not counts:
            raise SiteswapError("balls is empty: give a count, e.g. 3")
        most = _scene_balls()
        if max(counts) > most:
            raise SiteswapError(f"the scene holds {most} balls: ask for {most} balls or fewer")
        if sync:
            found = sync_generator(counts, max_height, max_period, prime, ground, excited)
        elif not 2 <= max_height <= MAX_HEIGHT:
            raise SiteswapError(f"max height {max_height}: the robot throws 2 to {MAX_HEIGHT} (and 0)")
        else:
            found = enumerate_patterns(counts, max_height, max_period, exclude=list(EXCLUDED),
                                       prime=prime, ground=ground, excited=excited)
    except SiteswapError as exc:
        raise HTTPException(422, str(exc)) from None
    describe = describe_sync if sync else _describe
    return {"count": len(found), "shown": min(len(found), limit), "sync": sync,
            "patterns": [describe(p) for p in found[:limit]]}


def _prefix_matches(text: str, balls: int) -> list[str]:
    """Patterns of `balls` balls (any rotation, written from the typed start) beginning with `text`."""
    out: list[str] = []
    for canonical in _robot_patterns((balls,), MAX_HEIGHT, SUGGEST_PERIOD):
        for rotation in dict.fromkeys(_rotations(canonical)):
            if rotation.startswith(text):
                out.append(rotation)
                break
    return out


@router.get("/suggest", summary="Completions of a half-typed siteswap, from the live juggler's state")
def suggest(request: Request, text: str = Query("", max_length=40, description="what is typed so far")) -> dict[str, Any]:
    live = getattr(request.app.state, "live", None)
    status = live.snapshot() if live is not None else {}
    balls = int(status.get("balls") or 3)
    state = status.get("state")
    text = text.strip()
    if is_sync_text(text):
        return _shortlist(sync_suggest(text, status), "".join(text.split()))
    try:
        typed = parse(text) if text else ()
    except SiteswapError as exc:  # not even throws: say why, suggest nothing
        return {"text": text, "state": state, "balls": balls, "problem": str(exc), "suggestions": []}
    problem = None
    if typed:
        try:
            analyze(text)
        except SiteswapError as exc:
            problem = str(exc)
    written = "".join(text.split())
    candidates = _prefix_matches(written, balls) if 1 not in typed else []
    rows = []
    for pattern in candidates:
        row = _describe(pattern)
        if status.get("sync"):  # from a sync state no vanilla transition leads: a new session
            row["restart"] = "vanilla: the juggler starts over with the hands alternating"
        elif state:
            try:  # from the state after the committed throws is what the juggler will fly; from now reads simpler
                row["transition"] = transition(f"[{state}]", pattern, MAX_HEIGHT, EXCLUDED).throws
            except SiteswapError:
                continue  # not reachable without 1s: not a suggestion
        rows.append(row)
    if typed and problem is None and analyze(text).balls != balls and not robot_throw_problem(typed, text) \
            and analyze(text).balls <= _scene_balls():
        rows.append(dict(_describe(text), restart=f"{analyze(text).balls} balls: the juggler starts over"))
    return _shortlist({"text": text, "state": state, "balls": balls, "problem": problem, "suggestions": rows}, written)


def _shortlist(answer: dict[str, Any], written: str) -> dict[str, Any]:
    """The typed pattern first, then the shortest transitions; at most SUGGEST_LIMIT, with how many more."""
    rows = sorted(answer["suggestions"],
                  key=lambda r: (r["pattern"] != written, len(r.get("transition", ())), r["period"], r["pattern"]))
    return {**answer, "suggestions": rows[:SUGGEST_LIMIT], "more": max(0, len(rows) - SUGGEST_LIMIT)}
