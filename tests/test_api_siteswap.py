"""REST routes of the siteswap core through FastAPI's TestClient: fields, and 422 for bad input."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from juggling_studio.api.app import create_app


@pytest.fixture(scope="module")
def client() -> TestClient:
    return TestClient(create_app(), base_url="http://127.0.0.1")


def test_siteswap(client: TestClient) -> None:
    r = client.get("/api/siteswaps/423")
    assert r.status_code == 200
    data = r.json()
    assert (data["balls"], data["period"], data["max_throw"], data["valid"], data["error"]) == (3, 3, 4, True, None)


def test_patterns(client: TestClient) -> None:
    r = client.get("/api/patterns", params={"balls": "3-9", "max_height": 9, "max_period": 3, "exclude": "1"})
    assert r.status_code == 200 and len(r.json()) == 71
    r = client.get("/api/patterns", params={"balls": 3, "max_period": 2, "excited": "true"})
    assert [p["pattern"] for p in r.json()] == ["51", "60"], r.text
    # 51 has a 1-throw (the robot refuses it, as `run 51` does); 60 it juggles.
    assert [p["robot_juggles"] for p in r.json()] == [False, True]
    assert "1-throw" in r.json()[0]["robot_problem"] and r.json()[1]["robot_problem"] is None
    r = client.get("/api/patterns", params={"balls": 3, "max_height": 5, "robot": "true"})
    assert [p["pattern"] for p in r.json()] == ["3", "42", "423", "504", "522"]


def test_siteswap_says_whether_the_robot_juggles_it(client: TestClient) -> None:
    assert client.get("/api/siteswaps/531").json()["robot_juggles"] is False
    assert "1-throw" in client.get("/api/siteswaps/531").json()["robot_problem"]
    assert "above the highest throw 9" in client.get("/api/siteswaps/b").json()["robot_problem"]
    assert client.get("/api/siteswaps/97531").json()["robot_juggles"] is False
    assert client.get("/api/siteswaps/75751").json()["robot_juggles"] is False
    assert client.get("/api/siteswaps/645").json()["robot_juggles"] is True


def test_graph_and_transitions(client: TestClient) -> None:
    r = client.get("/api/graph", params={"balls": 3, "max_height": 4})
    assert r.status_code == 200 and len(r.json()["nodes"]) == 4
    r = client.get("/api/transitions", params={"from": "3", "to": "9300", "max_height": 9})
    data = r.json()
    assert r.status_code == 200 and data["from"] == "3" and len(data["throws"]) == 1 and data["back"]


@pytest.mark.parametrize(
    ("url", "params", "needle"),
    [
        ("/api/siteswaps/432", {}, "both land at beat 4"),
        ("/api/siteswaps/32", {}, "average 2.5 is not a whole number of balls"),
        ("/api/siteswaps/4-3", {}, "position 2"),
        ("/api/patterns", {"balls": 3, "max_period": 50}, "max_period: Input should be less than or equal to 8"),
        ("/api/patterns", {"balls": 3, "max_height": 1000}, "max_height: Input should be less than or equal to 35"),
        ("/api/patterns", {"balls": 5, "max_height": 30, "max_period": 8}, "result limit"),
        ("/api/patterns", {"balls": 3, "ground": "true", "excited": "true"}, "exclude each other"),
        ("/api/patterns", {}, "balls"),
        ("/api/patterns", {"balls": "three"}, "balls: String should match pattern"),
        ("/api/patterns", {"balls": "3,,4"}, "not understood"),
        ("/api/patterns", {"balls": "99999999999999999999"}, "at most 9 balls"),
        ("/api/graph", {"balls": 10, "max_height": 30}, "limit of 20000 graph nodes"),
        ("/api/graph", {"balls": 99, "max_height": 30}, "balls: Input should be less than or equal to 35"),
        ("/api/graph", {"balls": 3, "max_height": "x"}, "max_height"),
        ("/api/transitions", {"from": "3", "to": "53"}, "cannot add or remove balls"),
        ("/api/transitions", {"from": "3"}, "to"),
        ("/api/transitions", {"from": "3", "to": "441", "exclude": "1"}, "excluded"),
    ],
)
def test_bad_input_is_422_with_the_explanation(client: TestClient, url: str, params: dict, needle: str) -> None:
    r = client.get(url, params=params)
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert isinstance(detail, str) and needle in detail


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    st.text(alphabet="0123456789abz[]1 ,-x", min_size=1, max_size=8),
    st.text(alphabet="0123456789abz[]1 ,-x", min_size=1, max_size=8),
    st.one_of(st.none(), st.integers(-3, 40)),
)
def test_any_input_answers_200_or_422(client: TestClient, source: str, target: str, height: int | None) -> None:
    params = {"from": source, "to": target} | ({} if height is None else {"max_height": height})
    for r in (client.get("/api/transitions", params=params), client.get(f"/api/siteswaps/{source.strip() or 'x'}")):
        assert r.status_code in (200, 422), r.text
        if r.status_code == 422:
            assert isinstance(r.json()["detail"], str)


# Sync notation (issue 13): the same routes, told apart by the text or by sync=true.

@pytest.mark.parametrize(("pattern", "balls", "period", "ground"),
                         [("(4,4)", 4, 1, True), ("(6x,4)*", 5, 2, True), ("(4,2x)*", 3, 2, True),
                          ("(6,4x)(4x,6)", 5, 2, True), ("(8,8)", 8, 1, True), ("(6x,2x)", 4, 1, False)])
def test_sync_siteswap(client: TestClient, pattern: str, balls: int, period: int, ground: bool) -> None:
    from juggling_studio.siteswap.sync import analyze_sync

    r = client.get(f"/api/siteswaps/{pattern}")
    assert r.status_code == 200, r.text
    data = r.json()
    assert data["sync"] is True and (data["balls"], data["period"], data["ground"]) == (balls, period, ground)
    assert data["states"] == analyze_sync(pattern).states() and data["valid"] is True
    assert (data["robot_juggles"], data["robot_problem"]) == (True, None)


def test_sync_patterns_graph_and_transitions(client: TestClient) -> None:
    from juggling_studio.siteswap.sync import enumerate_sync_patterns, sync_transition

    r = client.get("/api/patterns", params={"balls": 4, "max_height": 8, "max_period": 2, "sync": "true"})
    assert r.status_code == 200 and [p["pattern"] for p in r.json()] == enumerate_sync_patterns(4, 8, 2)
    assert len(r.json()) == 51 and all(p["robot_juggles"] and p["robot_problem"] is None for p in r.json())
    r = client.get("/api/patterns", params={"balls": 4, "max_height": 6, "max_period": 1, "sync": "true",
                                            "exclude": "6x"})
    assert [p["pattern"] for p in r.json()] == ["(4,4)", "(4x,4x)", "(6,2)"]
    r = client.get("/api/patterns", params={"balls": 4, "max_height": 10, "max_period": 2, "sync": "true", "robot": "true"})
    everything = client.get("/api/patterns", params={"balls": 4, "max_height": 10, "max_period": 2, "sync": "true"})
    assert r.status_code == 200 and {p["pattern"] for p in r.json()} == {
        p["pattern"] for p in everything.json() if "a" not in p["pattern"]}   # no 10 (a): the robot throws up to 8
    assert "(a,2)(2,2)" in {p["pattern"] for p in everything.json()} and len(r.json()) == 51
    r = client.get("/api/graph", params={"balls": 4, "max_height": 8, "sync": "true"})
    data = r.json()
    assert r.status_code == 200 and data["sync"] is True and (len(data["nodes"]), len(data["edges"])) == (70, 440)
    r = client.get("/api/transitions", params={"from": "(4,4)", "to": "(6x,2x)"})
    data = r.json()
    assert r.status_code == 200 and (data["throws"], data["back"]) == (["(4x,6)"], ["(2,4x)"])
    assert data["from_state"] == "1100|1100" and data["to_state"] == "1000|1110"
    r = client.get("/api/transitions", params={"from": "(4,4)", "to": "(8,8)"})  # 4 vs 8 balls
    assert r.status_code == 422 and "cannot add or remove balls" in r.json()["detail"]
    there = sync_transition("[1101|1100]", "(6x,4)*")
    r = client.get("/api/transitions", params={"from": "[1101|1100]", "to": "(6x,4)*"})
    assert r.json()["notation"] == there.notation and r.json()["states"] == there.states


@pytest.mark.parametrize(
    ("url", "params", "needle"),
    [
        ("/api/siteswaps/(4,4x)", {}, "both land in the left hand at beat 4"),
        ("/api/siteswaps/(3,4)", {}, "is odd"),
        ("/api/siteswaps/(4,4)[44]", {}, "multiplex"),
        ("/api/transitions", {"from": "3", "to": "(4,4)"}, "not supported yet"),
        ("/api/transitions", {"from": "[1100|1100]", "to": "[1111]"}, "half a cycle"),
        ("/api/transitions", {"from": "(4,4)", "to": "(6x,2x)", "exclude": "4x,6"}, "excluded"),
        ("/api/patterns", {"balls": 4, "sync": "true", "max_period": 8}, "sync enumeration period limit"),
        ("/api/patterns", {"balls": "3", "sync": "true", "exclude": "3xx"}, "not understood"),
        ("/api/graph", {"balls": 9, "max_height": 6, "sync": "true"}, "do not fit"),
        ("/api/graph", {"balls": 12, "max_height": 30, "sync": "true"}, "limit of 20000 graph nodes"),
    ],
)
def test_bad_sync_input_is_422_with_the_explanation(client: TestClient, url: str, params: dict, needle: str) -> None:
    r = client.get(url, params=params)
    assert r.status_code == 422 and needle in r.json()["detail"], r.text
