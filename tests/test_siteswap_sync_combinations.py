"""The sync (previous, incoming, next) throw set against what random sync walks meet, and its rules."""

from __future__ import annotations

from juggling_studio.siteswap.combinations import throw_combinations
from juggling_studio.siteswap.sync import random_sync_walk
from juggling_studio.siteswap.sync.combinations import sync_throw_combinations
from juggling_studio.siteswap.throws import CROSSING_EVENS, robot_throw, throw_crosses, throw_height


def _walk_triples(balls: int, steps: int, seed: int) -> set:
    """Each hand's triples along a walk, the incoming throw found by who lands where (an independent count)."""
    walk = random_sync_walk(balls, 8, steps, seed=seed)
    seen = set()
    for j in range(4, len(walk) - 1):
        for hand in (0, 1):
            incoming = 0
            for m in range(j - 3, j + 1):
                for thrower, throw in enumerate(walk[m]):
                    if throw.value and m + throw.value // 2 == j + 1 and throw.target_hand(thrower) == hand:
                        incoming = robot_throw(throw)
            seen.add((robot_throw(walk[j][hand]), incoming, robot_throw(walk[j + 1][hand])))
    return seen


def test_sync_combinations_equal_what_random_walks_meet() -> None:
    seen: set = set()
    for balls in range(0, 9):
        seen |= _walk_triples(balls, 20_000, seed=balls)
    assert seen == set(sync_throw_combinations())


def test_sync_combinations_counts_and_rules() -> None:
    combos = sync_throw_combinations()
    assert len(combos) == 422
    plain = {c for c in combos if not any(isinstance(t, str) for t in c)}
    # the triples without a crossing even are the vanilla ones of even throws: physically the same motions
    assert plain == {c for c in throw_combinations() if all(t % 2 == 0 for t in c)}
    assert all((a == 0) == (n == 0) for p, a, n in combos)
    assert all(p == 2 for p, a, n in combos if a == 2)   # a straight 2 is the hand's own previous throw
    for incoming in (4, 6, 8, *CROSSING_EVENS):
        assert sum(1 for c in combos if c[1] == incoming) == 58
    assert {throw_height(t) for c in combos for t in c} == {0, 2, 4, 6, 8}
    assert ("4x", "4x", "4x") in combos and (8, "8x", 8) in combos and ("2x", "2x", "2x") in combos
    assert all(throw_crosses(t) for t in CROSSING_EVENS)
