"""A readable 2D layout of the state graph for the page's clickable graph panel.

Columns by excitation (how far the balls sit above the ground state: sum of occupied slots minus
that of the ground state), so the ground state is the leftmost node and each throw higher than the
ball count moves right; within a column, states are ordered by their binary value. Edges into a
column to the left are the throws that bring the pattern back down. A sync graph (two rows, left|right,
throw pairs up to 8) is laid out the same way, its excitation counted over both rows.
"""

from __future__ import annotations

from functools import lru_cache

from juggling_studio.sim.schedule import EXCLUDED, MAX_HEIGHT  # the robot's throws: the simulation's, not a copy
from juggling_studio.sim.sync_schedule import SYNC_MAX_HEIGHT
from juggling_studio.siteswap.graph import state_graph
from juggling_studio.siteswap.sync.graph import cached_sync_state_graph


def excitation(state: str) -> int:
    """How far the balls sit above the ground state: beats (vanilla) or throw pairs (sync, both rows)."""
    balls = state.count("1")
    places = [i for row in state.split("|") for i, c in enumerate(row) if c == "1"]
    per_place = 2 if "|" in state else 1  # sync: two hands share each throw pair
    return sum(places) - sum(i // per_place for i in range(balls))


@lru_cache(maxsize=16)
def graph_layout(balls: int, max_height: int = MAX_HEIGHT) -> dict:
    """Nodes with x, y in [0, 1] and the edges (throw labels) of the b-ball graph."""
    graph = state_graph(balls, max_height, exclude=EXCLUDED)
    return {"balls": balls, "max_height": max_height, "exclude": list(EXCLUDED), **_layout(graph)}


@lru_cache(maxsize=16)
def sync_graph_layout(balls: int) -> dict:
    """The same for the robot's sync graph (throw pairs up to 8); edges carry the throw pair with the fewest
    crossings, as transitions use it."""
    graph = cached_sync_state_graph(balls, SYNC_MAX_HEIGHT)
    return {"balls": balls, "max_height": SYNC_MAX_HEIGHT, "exclude": [], "sync": True, **_layout(graph)}


def _layout(graph) -> dict:
    columns: dict[int, list[str]] = {}
    for node in graph.nodes:
        columns.setdefault(excitation(node), []).append(node)
    span = max(columns) or 1
    tallest = max(len(c) for c in columns.values())
    nodes = []
    for ex, states in sorted(columns.items()):
        states.sort(key=lambda s: int(s.replace("|", "")[::-1], 2))
        for i, s in enumerate(states):
            # Centre each column vertically so the picture reads as a band, not a staircase.
            y = (i + 0.5 + (tallest - len(states)) / 2) / tallest
            nodes.append({"state": s, "x": ex / span, "y": y, "excitation": ex})
    edges = [{"from": a, "to": b, "throw": d["throw"]} for a, b, d in graph.edges(data=True)]
    return {"nodes": nodes, "edges": edges}
