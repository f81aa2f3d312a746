"""Either notation: the CLI and the REST routes take a vanilla (`423`) or a sync (`(4,4)`) pattern wherever
they take a pattern, and answer with the same fields (sync answers add `sync: true`, throws as throw pairs).

One place decides which core answers, so `check` and /api/siteswaps, `transition` and /api/transitions
cannot disagree. A transition between the two notations is refused with the reason (`mixed_transition_problem`).
"""

from __future__ import annotations

from juggling_studio.siteswap.enumeration import enumerate_patterns, parse_int_set
from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.graph import graph_to_dict, state_graph
from juggling_studio.siteswap.notation import analyze, check
from juggling_studio.siteswap.sync.enumeration import enumerate_sync_patterns
from juggling_studio.siteswap.sync.graph import parse_sync_excludes, sync_graph_to_dict, sync_state_graph
from juggling_studio.siteswap.sync.notation import is_sync_text, throw_pair_texts
from juggling_studio.siteswap.sync.pattern import SyncSiteswap, analyze_sync, check_sync
from juggling_studio.siteswap.sync.transitions import sync_transition
from juggling_studio.siteswap.transitions import transition

def check_either(text: str) -> dict:
    """`check` or `check_sync` by the notation: the pattern's fields, `valid: false` and `error` when invalid."""
    return check_sync(text) if is_sync_text(text) else check(text)


def analyze_either(text: str) -> dict:
    """The fields of a valid pattern of either notation; raises SiteswapError with the explanation."""
    return analyze_sync(text).to_dict() if is_sync_text(text) else analyze(text).to_dict()


def _notation(text: str) -> str:
    return "a sync pattern" if is_sync_text(text) else "a vanilla (asynchronous) pattern"


def mixed_transition_problem(source: str, target: str) -> str | None:
    """Why no transition is computed between a vanilla and a sync endpoint (None: both in one notation)."""
    if is_sync_text(source) == is_sync_text(target):
        return None
    return (
        f"{source.strip()} is {_notation(source)} and {target.strip()} is {_notation(target)}: transitions between "
        "vanilla and sync patterns are not supported yet. In vanilla the hands throw in turn, half a hand cycle "
        "(0.24 s) apart; in sync both throw at the same instant. Going from one to the other moves one hand's "
        "throws by half a cycle (a ball held for 1.5 cycles, or one cycle of another length), which has no "
        "siteswap notation and which the robot's planner cannot fly yet (issue 13 item 3). Give two vanilla "
        "endpoints (3 -> 423) or two sync ones ((4,4) -> (6x,2x))"
    )


def transition_both_ways(source: str, target: str, max_height: int | None, exclude: str | None) -> dict:
    """The shortest transition there (its fields) and the one back (`back`, `back_states`), in either notation;
    `exclude` as the CLI and REST spell it ("1", "0,1" in vanilla; "2,4x" in sync)."""
    problem = mixed_transition_problem(source, target)
    if problem:
        raise SiteswapError(problem)
    if is_sync_text(source):
        sync_excluded = parse_sync_excludes(exclude or "")
        there = sync_transition(source, target, max_height, sync_excluded)
        back = sync_transition(target, source, there.max_height, sync_excluded)
        return {**there.to_dict(), "back": throw_pair_texts(back.throws), "back_states": back.states}
    excluded = parse_int_set(exclude, "exclude")
    vanilla_there = transition(source, target, max_height, excluded)
    vanilla_back = transition(target, source, vanilla_there.max_height, excluded)
    return {**vanilla_there.to_dict(), "back": vanilla_back.throws, "back_states": vanilla_back.states}


def graph_either(balls: int, max_height: int, exclude: str | None, sync: bool) -> dict:
    """The state graph as JSON, sync (two-hand states, throw pairs) or vanilla."""
    if sync:
        return sync_graph_to_dict(sync_state_graph(balls, max_height, parse_sync_excludes(exclude or "")))
    return graph_to_dict(state_graph(balls, max_height, parse_int_set(exclude, "exclude")))


def patterns_either(counts: str | list[int], max_height: int, max_period: int, exclude: str | None, sync: bool,
                    prime: bool = False, ground: bool = False, excited: bool = False) -> list[str]:
    """The generator of either notation (periods count throw pairs in sync), one pattern per rotation."""
    balls = parse_int_set(counts, "balls")
    if sync:
        return enumerate_sync_patterns(balls, max_height, max_period, parse_sync_excludes(exclude or ""),
                                       prime=prime, ground=ground, excited=excited)
    return enumerate_patterns(balls, max_height, max_period, exclude=parse_int_set(exclude, "exclude"),
                              prime=prime, ground=ground, excited=excited)
