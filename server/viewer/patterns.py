"""What the robot can juggle: a valid vanilla siteswap with throws 0 and 2-9 (facts: 1 is excluded)."""

from __future__ import annotations

from server.siteswap.errors import SiteswapError
from server.siteswap.notation import analyze
from server.viewer.graph_view import EXCLUDE, MAX_HEIGHT


def validate_pattern(text: str) -> str:
    """The siteswap as the core writes it, or SiteswapError with the explanation (and the fix)."""
    siteswap = analyze(text)
    if siteswap.max_throw > MAX_HEIGHT:
        raise SiteswapError(
            f"{siteswap}: throws above {MAX_HEIGHT} are out of the robot's reach; use throws 0 and 2-{MAX_HEIGHT}"
        )
    if set(siteswap.throws) & set(EXCLUDE):
        raise SiteswapError(
            f"{siteswap}: the robot cannot throw a 1 (its flight time would be zero at dwell ratio 0.5); "
            f"use throws 0 and 2-{MAX_HEIGHT}"
        )
    if siteswap.balls < 1:
        raise SiteswapError(f"{siteswap} juggles no ball; pick a pattern with at least one ball")
    return siteswap.pattern
