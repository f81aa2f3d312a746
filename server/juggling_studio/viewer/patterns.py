"""What the robot can juggle live: a valid vanilla siteswap with throws 0 and 2-9 (facts: 1 is excluded),
or a valid sync one with even throws up to 8 (`(4,4)`, `(6x,4)*`)."""

from __future__ import annotations

from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.notation import analyze
from juggling_studio.siteswap.sync.notation import is_sync_text
from juggling_studio.siteswap.sync.pattern import analyze_sync
from juggling_studio.sim.runs import robot_throw_problem, sync_robot_problem


def validate_pattern(text: str) -> str:
    """The siteswap as the core writes it, or SiteswapError with the explanation (and the fix).

    The robot's limits are the simulation's (`robot_throw_problem`, `sync_robot_problem`), so the live view
    refuses what a run refuses.
    """
    if is_sync_text(text):
        siteswap = analyze_sync(text)
        problem = sync_robot_problem(siteswap)
    else:
        siteswap = analyze(text)
        problem = robot_throw_problem(siteswap.throws, str(siteswap))
    if problem:
        raise SiteswapError(problem)
    if siteswap.balls < 1:
        raise SiteswapError(f"{siteswap} juggles no ball; pick a pattern with at least one ball")
    return siteswap.pattern
