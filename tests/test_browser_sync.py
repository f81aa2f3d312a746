"""Sync patterns in the studio's page (issue 13 item 4), in Debian's Chromium driven by Playwright.

The siteswap box analyses a sync pattern or shows the core's explanation and juggles it live; the
generator's sync box lists the robot's sync patterns; the graph is the sync state graph while a sync
pattern is juggled, and a click on a state flies there; the ladder draws both hands on one beat, the
crossing throws crossing, `*` patterns expanded, checked arc by arc against the pattern, live and in the
replay of a sync run.
"""

from __future__ import annotations

import re
from urllib.parse import quote

import pytest
from test_browser import attributes, browser, open_page, poll, studio  # noqa: F401 (fixtures)

from juggling_studio.siteswap.sync import analyze_sync
from juggling_studio.viewer.notations import sync_states_along

pytestmark = [pytest.mark.browser, pytest.mark.slow]


@pytest.fixture(scope="module")
def shared_page(browser, studio, sync_planner_ready):  # noqa: F811
    page = open_page(browser, studio)
    yield page
    page.close()


SYNC_RUN = {"kind": "pattern", "patterns": ["(4,2x)*"], "catches": 24, "preset": "full", "seed": 0}


@pytest.fixture(scope="module")
def sync_run(studio) -> str:  # noqa: F811
    """Submitted first (the run pool works while the other tests use the page), replayed last."""
    answer = studio.post("/api/runs", json=SYNC_RUN)
    assert answer.status_code == 202, answer.text
    return answer.json()["id"]


@pytest.fixture
def page(shared_page, sync_run):
    shared_page.locator('#tabs button[data-tab="graph"]').click()
    shared_page.errors.clear()  # type: ignore[attr-defined]
    yield shared_page
    assert not shared_page.errors, shared_page.errors  # type: ignore[attr-defined]


def reached(studio, pattern: str, timeout: float = 90) -> dict:
    return poll(lambda: (s := studio.get("/api/live").json())["goal"]["value"] == pattern
                and s["goal"]["reached"] and s, timeout=timeout)


def juggle_rest(studio, pattern: str) -> dict:
    assert studio.post("/api/live", json={"pattern": pattern}).status_code == 200
    return reached(studio, pattern)


READ_ARCS = """() => [...document.querySelectorAll('#ladder path.arc.made')].map(p => ({
    beat: +p.dataset.beat, hand: p.dataset.hand, throw: p.dataset.throw, lands: +p.dataset.lands,
    to: p.dataset.to, d: p.getAttribute('d')}))"""


def check_throw_pairs(arcs: list[dict]) -> list[tuple[str, str]]:
    """Both hands throw on every other beat; each arc lands where its throw says, drawn across the rails when
    it crosses. Answers the (left, right) throw pairs, beat by beat."""
    beats = sorted({a["beat"] for a in arcs})
    assert len(beats) >= 6 and all(b2 - b1 == 2 for b1, b2 in zip(beats, beats[1:])), beats
    pairs = []
    for b in beats:
        at = {a["hand"]: a for a in arcs if a["beat"] == b}
        assert set(at) == {"left", "right"}, (b, at)  # both hands throw on the same beat
        pairs.append((at["left"]["throw"], at["right"]["throw"]))
        for a in at.values():
            crosses = a["throw"].endswith("x")
            assert a["lands"] == b + int(a["throw"].rstrip("x"))
            assert a["to"] == ({"left": "right", "right": "left"}[a["hand"]] if crosses else a["hand"])
            ys = [float(v) for v in re.findall(r"[-\d.]+", a["d"])[1::2]]
            assert (ys[0] != ys[-1]) == crosses  # a crossing throw is drawn from one rail to the other
    return pairs


def expanded(pattern: str) -> list[tuple[str, str]]:
    """The (left, right) throw pairs of one period, `*` written out: (6x,4)* is (6x,4)(4,6x)."""
    return [tuple(str(t) for t in beat) for beat in analyze_sync(pattern).beats]


def assert_follows(pairs: list[tuple[str, str]], pattern: str) -> None:
    """The throw pairs drawn, beat after beat, are the pattern's from one of its pairs on."""
    loop = expanded(pattern)
    k = loop.index(pairs[0])
    assert pairs == [loop[(k + i) % len(loop)] for i in range(len(pairs))], (pairs, loop)


def options(page) -> dict[str, str]:
    """The suggestions shown: pattern -> the text beside it."""
    return page.evaluate("""() => Object.fromEntries([...document.querySelectorAll('#suggestions li[role=option]')]
        .map(li => [li.dataset.pattern, li.querySelector('.via').textContent]))""")


def test_box_analyses_explains_and_juggles_a_sync_pattern(page, studio, artifacts) -> None:
    box = page.locator("#siteswap")
    box.click()
    box.fill("(6x,4)(4,6x)")  # written out: the core writes it (6x,4)*
    info = studio.get("/api/siteswaps/" + quote("(6x,4)*")).json()
    text = poll(lambda: options(page).get(info["pattern"]), timeout=10)
    assert f"{info['balls']} balls" in text and f"period {info['period']} throw pairs" in text
    assert f"state [{info['states'][0]}]" in text and ("ground" if info["ground"] else "excited") in text
    page.screenshot(path=str(artifacts / "sync-box-analysis.png"))

    box.fill("(4,4x)")  # the 4 and the 4x collide in the left hand
    detail = studio.get("/api/siteswaps/" + quote("(4,4x)")).json()["detail"]
    assert "the 4 thrown by the left hand at beat 0 and the 4x thrown by the right hand at beat 0" in detail
    problem = page.locator("#suggestions li.problem")
    poll(lambda: problem.count() and problem.first.inner_text() == detail, timeout=10)
    page.locator("#juggle-go").click()
    poll(lambda: page.locator("#error").inner_text() == "Not juggled: " + detail, timeout=10)
    assert studio.get("/api/live").json()["goal"]["value"] != "(4,4x)"
    too_high = studio.post("/api/live", json={"pattern": "(a,a)"})  # 10s: above the arms' highest sync throw
    assert too_high.status_code == 422 and "above the highest sync throw 8" in too_high.json()["detail"]

    box.fill("(6x,4)*")
    page.locator("#juggle-go").click()
    live = reached(studio, "(6x,4)*")
    assert live["sync"] and live["balls"] == 5 and page.locator("#error").inner_text() == ""
    poll(lambda: page.locator("#juggling").inner_text() == "(6x,4)*", timeout=10)
    loop = set(analyze_sync("(6x,4)*").states(4))
    poll(lambda: studio.get("/api/live").json()["state"] in loop, timeout=10)
    catches = studio.get("/api/live").json()["catches"]
    poll(lambda: studio.get("/api/live").json()["catches"] >= catches + 10, timeout=30)  # it juggles on
    assert studio.get("/api/live").json()["goal"]["value"] == "(6x,4)*"  # no drop restarted it


def test_ladder_draws_sync_throw_pairs_against_the_pattern(page, studio, artifacts) -> None:
    pattern = "(6x,4)*"
    juggle_rest(studio, pattern)
    since = studio.get("/api/live/ladder").json()["now"]  # on the loop from here (the running start is older)

    def made_since() -> list[dict] | None:
        """The arcs thrown since, read at one moment, once 7 throw pairs are drawn."""
        arcs = [a for a in page.evaluate(READ_ARCS) if a["beat"] >= since]
        return arcs if len({a["beat"] for a in arcs}) >= 7 else None

    arcs = poll(made_since, timeout=30)
    page.screenshot(path=str(artifacts / "sync-ladder.png"))
    # the throw pairs follow the expanded pattern: left 6x right 4, then left 4 right 6x, and again
    assert expanded(pattern) == [("6x", "4"), ("4", "6x")]
    assert_follows(check_throw_pairs(arcs), pattern)


def test_generator_lists_sync_patterns_and_a_click_juggles_one(page, studio, artifacts) -> None:
    page.locator('#tabs button[data-tab="generator"]').click()
    page.locator("#gen-balls").fill("4")
    page.locator("#gen-height").fill("8")
    page.locator("#gen-period").fill("2")
    page.locator("#gen-sync").check()
    buttons = page.locator("#gen-list button")
    poll(lambda: buttons.count() > 10 and all(p.startswith("(") for p in attributes(page, "#gen-list button",
                                                                                 "data-pattern")), timeout=15)
    listed = attributes(page, "#gen-list button", "data-pattern")
    expected = [p["pattern"] for p in
                studio.get("/api/patterns?sync=true&balls=4&max_height=8&max_period=2&robot=true").json()]
    assert listed == expected and "(6x,2x)" in listed
    assert page.locator("#gen-count").inner_text().startswith(f"{len(expected)} patterns")
    for pattern, balls, period, top in zip(listed, attributes(page, "#gen-list button", "data-balls"),
                                           attributes(page, "#gen-list button", "data-period"),
                                           attributes(page, "#gen-list button", "data-max-throw")):
        s = analyze_sync(pattern)
        assert (int(balls), int(period), int(top)) == (s.balls, s.period, s.max_throw)
        assert s.balls == 4 and s.period <= 2 and s.max_throw <= 8
    page.locator("#gen-height").fill("9")  # a bad request: the reason, in the panel
    page.locator("#gen-form button[type=submit]").click()
    poll(lambda: "even heights 2 to 8" in page.locator("#gen-error").inner_text(), timeout=10)
    page.locator("#gen-height").fill("8")
    page.locator("#gen-form button[type=submit]").click()
    poll(lambda: buttons.count() == len(expected), timeout=10)
    page.locator('#gen-list button[data-pattern="(6x,2x)"]').click()
    poll(lambda: page.locator("#siteswap").input_value() == "(6x,2x)", timeout=10)
    live = reached(studio, "(6x,2x)")
    assert live["sync"] and live["balls"] == 4
    page.screenshot(path=str(artifacts / "sync-generator.png"))


def test_graph_is_the_sync_graph_and_a_click_flies_to_a_state(page, studio, artifacts) -> None:
    juggle_rest(studio, "(4,4)")
    graph = page.locator("#graph")
    poll(lambda: graph.get_attribute("data-sync") == "true" and page.locator("#graph circle.node").count() == 70,
         timeout=15)
    assert "sync" in page.locator("#graph-title").inner_text() and page.locator("#graph-sync").is_checked()
    layout = studio.get("/api/live/graph").json()
    assert set(attributes(page, "#graph circle.node", "data-state")) == {n["state"] for n in layout["nodes"]}
    poll(lambda: page.locator('#graph circle.node.current[data-state="1100|1100"]').count() == 1, timeout=10)

    wrong = studio.post("/api/live", json={"state": "1100|1000"})  # 3 balls: not a state of this graph
    assert wrong.status_code == 422 and "holds 3 balls but the juggler juggles 4" in wrong.json()["detail"]
    target = "1110|1000"  # excited, not on the loop of (4,4)
    page.locator(f'#graph circle[data-state="{target}"]').click()
    done = page.locator("#reached")
    poll(lambda: done.count() and f"[{target}]" in done.inner_text(), timeout=30)
    goal = studio.get("/api/live").json()["goal"]
    assert goal["kind"] == "state" and goal["sync"] and goal["reached"]
    assert goal["transition"]["throws"], goal  # from (4,4)'s state a transition is needed
    loop = re.findall(r"\([^)]*\)", goal["loop"])
    states = sync_states_along(target, loop)  # the named loop leads back to the clicked state
    assert states[0] == states[-1] == target and goal["name"] == f"{goal['loop']} through [{target}]"
    transition = page.locator("#transition-throws").inner_text()
    assert transition.startswith("(4,4) →") and " ".join(goal["transition"]["throws"]) in transition
    poll(lambda: page.locator("#graph circle.node.loop").count() == len(set(states)), timeout=10)
    page.screenshot(path=str(artifacts / "sync-graph.png"))

    page.locator("#graph-sync").uncheck()  # the other notation's graph, on request (the juggler goes on in sync)
    poll(lambda: graph.get_attribute("data-sync") == "false" and page.locator("#graph circle.node").count() == 126,
         timeout=10)
    assert studio.get("/api/live").json()["sync"]
    vanilla = "111010000"  # a click there starts over in vanilla, then flies to it
    page.locator(f'#graph circle[data-state="{vanilla}"]').click()
    poll(lambda: done.count() and f"[{vanilla}]" in done.inner_text(), timeout=60)
    live = studio.get("/api/live").json()
    assert not live["sync"] and live["goal"]["value"] == vanilla and not live["goal"]["sync"]
    assert graph.get_attribute("data-sync") == "false"  # the graph follows the notation juggled


def test_replay_of_a_sync_run_draws_its_throw_pairs(page, studio, artifacts, sync_run) -> None:
    run = poll(lambda: (r := studio.get(f"/api/runs/{sync_run}").json())["status"] in ("done", "failed") and r,
               timeout=400, every=1.0)
    assert run["status"] == "done" and run["result"]["drops"] == 0, run
    replay = studio.get(f"/api/runs/{sync_run}/replay").json()
    end = replay["duration_s"]
    assert studio.post("/api/live/replay", json={"run_id": sync_run, "t": end, "playing": False}).status_code == 200
    poll(lambda: "replay" in page.locator("#ladder-title").inner_text(), timeout=15)
    page.screenshot(path=str(artifacts / "sync-replay-ladder.png"))
    arcs = poll(lambda: (a := page.evaluate(READ_ARCS)) and len({x["beat"] for x in a}) >= 8 and a, timeout=15)
    # the last 4 s are (4,2x)* itself (its running start and transition are older): 4 and 2x, mirrored in turn
    last = max(a["beat"] for a in arcs)
    assert_follows(check_throw_pairs([a for a in arcs if a["beat"] > last - 16]), "(4,2x)*")
    assert studio.post("/api/live/replay", json={"stop": True}).status_code == 200
    poll(lambda: studio.get("/api/live").json()["replay"] is None, timeout=10)
