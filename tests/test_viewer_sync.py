"""The live view's sync side without a browser: the sync graph's layout, the ladder of sync throws, sync
goals and states, the box's sync suggestions and the sync generator (issue 13 item 4)."""

from __future__ import annotations

from math import comb
from types import SimpleNamespace as E

import networkx as nx
import pytest

from juggling_studio.api.sync_generator import sync_generator, sync_suggest
from juggling_studio.siteswap.errors import SiteswapError
from juggling_studio.siteswap.sync import analyze_sync, cached_sync_state_graph, enumerate_sync_patterns
from juggling_studio.viewer.goal import Goal
from juggling_studio.viewer.graph_view import excitation, sync_graph_layout
from juggling_studio.viewer.ladder import LadderLog
from juggling_studio.viewer.notations import sync_loop_through, sync_states_along, validate_state
from juggling_studio.viewer.patterns import validate_pattern


def test_sync_graph_layout_is_the_robots_sync_graph_ground_states_left() -> None:
    for balls, grounds in ((4, {"1100|1100"}), (3, {"1100|1000", "1000|1100"})):
        layout = sync_graph_layout(balls)
        graph = cached_sync_state_graph(balls, 8)
        assert layout["sync"] and len(layout["nodes"]) == comb(8, balls) == graph.number_of_nodes()
        assert {(e["from"], e["to"], e["throw"]) for e in layout["edges"]} == {
            (a, b, d["throw"]) for a, b, d in graph.edges(data=True)}
        x = {n["state"]: n["x"] for n in layout["nodes"]}
        assert {s for s, v in x.items() if v == 0.0} == grounds
        assert all(excitation(s) > 0 for s in x if s not in grounds)
    assert excitation("1110|1000") == 1 and excitation("1000|0001") == 3  # throw pairs above the ground state


def test_ladder_puts_both_hands_of_a_throw_pair_on_one_beat() -> None:
    log = LadderLog()
    # (4x,4x)'s first pair: slots 0 (right) and 1 (left), both at t = 0; each lands in the other hand at beat 4
    log.note([E(kind="throw", time=0.0, beat=0, hand="right", ball=0, throw="4x", reason=None),
              E(kind="throw", time=0.0, beat=1, hand="left", ball=1, throw="4x", reason=None),
              E(kind="catch", time=0.96, beat=5, hand="left", ball=0, throw="4x", reason=None)])
    view = log.view(1.0, [(4, "right", 4), (4, "left", "2x")])
    right, left = view["throws"]
    assert (right["beat"], right["to"], right["lands"], right["end"]) == (0, "left", 4, "caught")
    assert (left["beat"], left["to"], left["lands"], left["end"]) == (0, "right", 4, None)
    assert [(c["to"], c["lands"]) for c in view["committed"]] == [("right", 8), ("right", 6)]


def test_sync_goal_counts_its_transition_in_throw_pairs() -> None:
    goal = Goal("pattern", "(6x,4)*", ("(6x,4)", "(4,6x)"))
    assert goal.sync and goal.pace == 2 and goal.states() == ["1110|1100", "1100|1110"]
    goal.planned("(4,4)", ["(4x,6)", "(6,4x)"], first_beat=10, asked=None)
    assert goal.end_beat == 14 and goal.transition_text == "(4,4) -> (4x,6) (6,4x) -> (6x,4)*"
    assert goal.status(12)["transition"]["thrown"] == 1 and not goal.watch(13) and goal.watch(14)
    state = Goal("state", "1110|1000", sync_loop_through("1110|1000"))
    assert state.name == "(6,2) through [1110|1000]" and state.states() == ["1110|1000", "1110|1000"]


def test_sync_loop_through_a_state_is_a_shortest_loop() -> None:
    graph = cached_sync_state_graph(4, 8)
    for state in list(graph.nodes)[::7]:
        loop = sync_loop_through(state)
        states = sync_states_along(state, loop)
        assert states[0] == states[-1] == state
        assert all(graph.has_edge(a, b) for a, b in zip(states, states[1:]))
        assert len(loop) == min(1 + nx.shortest_path_length(graph, n, state) for n in graph.successors(state))


def test_live_takes_sync_patterns_and_states_with_the_reasons() -> None:
    assert validate_pattern("(6x,4)(4,6x)") == str(analyze_sync("(6x,4)*"))
    with pytest.raises(SiteswapError, match="both land in the left hand at beat 4"):
        validate_pattern("(4,4x)")
    with pytest.raises(SiteswapError, match="above the highest sync throw 8"):
        validate_pattern("(a,a)")
    assert validate_state("[1100 | 1100]", 4) == "1100|1100" and validate_state("11|11", 4) == "1100|1100"
    with pytest.raises(SiteswapError, match="holds 3 balls but the juggler juggles 4"):
        validate_state("1100|1000", 4)
    with pytest.raises(SiteswapError, match="longer than 4 throw pairs"):
        validate_state("00001|11100", 4)


def test_sync_suggestions_analyse_explain_and_lead_from_the_state() -> None:
    answer = sync_suggest("(6x,2x)", {"balls": 4, "state": "1100|1100", "sync": True})
    typed = answer["suggestions"][0]
    assert answer["problem"] is None and typed["pattern"] == "(6x,2x)"
    assert (typed["balls"], typed["period"], typed["state"], typed["ground"]) == (4, 1, "100|111", False)
    assert typed["transition"] == ["(4x,6)"]  # docs/siteswap.md: (4,4) -> (6x,2x) via (4x,6)
    vanilla_now = sync_suggest("(4,4)", {"balls": 4, "state": "111100000", "sync": False})
    assert "starts over" in vanilla_now["suggestions"][0]["restart"]
    bad = sync_suggest("(4,4x)", {"balls": 4})
    assert bad["suggestions"] == [] and "the 4x thrown by the right hand at beat 0" in bad["problem"]


def test_sync_generator_is_the_cores_enumeration_within_the_robots_throws() -> None:
    assert sync_generator([4], 8, 2, False, False, False) == enumerate_sync_patterns(4, 8, 2)
    excited = sync_generator([4], 8, 2, False, False, True)
    assert excited == enumerate_sync_patterns(4, 8, 2, excited=True) and "(6x,2x)" in excited and "(4,4)" not in excited
    with pytest.raises(SiteswapError, match="even heights 2 to 8"):
        sync_generator([4], 10, 2, False, False, False)
