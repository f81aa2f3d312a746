"""REST runs against a real `juggling-studio serve` on 127.0.0.1 (API only: --no-live)."""

from __future__ import annotations

import time

import pytest

pytestmark = pytest.mark.slow


def wait_for(studio, run_ids, statuses=("done", "failed", "cancelled"), timeout=240.0) -> dict[str, dict]:
    deadline = time.monotonic() + timeout
    runs: dict[str, dict] = {}
    while time.monotonic() < deadline:
        runs = {i: studio.get(f"/api/runs/{i}").json() for i in run_ids}
        if all(r["status"] in statuses for r in runs.values()):
            return runs
        time.sleep(0.5)
    raise AssertionError(f"runs not finished in {timeout} s: { {i: r['status'] for i, r in runs.items()} }")


def test_bad_input_gets_422_with_the_explanation(start_studio) -> None:
    studio = start_studio("--no-live")
    cases = [
        ({"kind": "pattern", "patterns": ["432"]}, "both land at beat 4"),
        ({"kind": "pattern", "patterns": ["51"]}, "1-throw"),
        ({"kind": "between", "patterns": ["3", "4"]}, "same number of balls"),
        ({"kind": "between", "patterns": ["5", "(6,4)"]}, "a ball would reach the left hand at a takeoff"),
        ({"kind": "walk"}, "balls"),
        ({"kind": "pattern", "patterns": ["3"], "preset": "fastest"}, "unknown preset"),
        ({"kind": "dance", "patterns": ["3"]}, "kind"),
        ({"kind": "pattern", "patterns": ["3"], "catches": 0}, "catches"),
        ({"kind": "pattern", "patterns": ["3"], "path": "/etc/passwd"}, "path"),
        ({"kind": "pattern", "patterns": ["3"], "catches": "5"}, "catches"),  # a string is not a count
        ({"kind": "pattern", "patterns": ["3"], "catches": True}, "catches"),
        ({"kind": "walk", "balls": 2, "patterns": ["3"]}, "walk takes balls"),
    ]
    for body, words in cases:
        r = studio.post("/api/runs", json=body)
        assert r.status_code == 422, (body, r.status_code, r.text)
        assert words in r.json()["detail"], (body, r.json())
    assert studio.post("/api/runs", content=b"{not json", headers={"content-type": "application/json"}).status_code == 422
    assert studio.get("/api/runs/nosuchrun").status_code == 404
    r = studio.get("/api/runs", params={"status": "finished"})
    assert r.status_code == 422 and "unknown status" in r.json()["detail"], r.text
    assert studio.get("/api/runs", params={"status": "done"}).status_code == 200
    assert studio.delete("/api/runs/nosuchrun").status_code == 404
    assert studio.get("/api/runs").json()["runs"] == []  # nothing bad was stored


def test_runs_are_submitted_listed_run_and_cancelled(start_studio, planner_ready) -> None:
    studio = start_studio("--no-live", "--workers", "1")
    t0 = time.monotonic()
    short = studio.post("/api/runs", json={"kind": "pattern", "patterns": ["3"], "catches": 6})
    answered = time.monotonic() - t0
    assert short.status_code == 202 and short.json()["status"] in ("queued", "running")
    assert answered < 5, f"POST /api/runs must answer at once, took {answered:.1f} s"
    long = studio.post("/api/runs", json={"kind": "walk", "balls": 3, "catches": 100000, "seed": 3}).json()
    queued = studio.post("/api/runs", json={"kind": "pattern", "patterns": ["423"], "catches": 100000}).json()

    listed = studio.get("/api/runs").json()
    assert {r["id"] for r in listed["runs"]} == {short.json()["id"], long["id"], queued["id"]}
    assert listed["workers"] == 1

    # The third waits behind the others (one worker): cancelling it is immediate.
    cancelled = studio.delete(f"/api/runs/{queued['id']}").json()
    assert cancelled["status"] == "cancelled"

    done = wait_for(studio, [short.json()["id"]])[short.json()["id"]]
    assert done["status"] == "done", done
    assert done["progress"] == 1.0 and done["result"]["config"]["patterns"] == ["3"]
    # the 3 cascade juggles its 6 catches (measured: every time, full preset): a drop or a short count is a defect
    assert done["result"]["catches"] == 6 and done["result"]["drops"] == 0 and done["result"]["drop_events"] == [] and done["result"]["completed"], done

    # The walk is running now; a cancel ends it (cooperatively, or by ending its process).
    wait_for(studio, [long["id"]], statuses=("running",), timeout=60)
    assert studio.delete(f"/api/runs/{long['id']}").status_code == 200
    ended = wait_for(studio, [long["id"]], timeout=60)[long["id"]]
    assert ended["status"] == "cancelled", ended
    assert studio.get("/api/runs", params={"status": "cancelled"}).json()["counts"]["cancelled"] == 2


def test_queued_and_running_runs_survive_a_restart(start_studio, planner_ready) -> None:
    studio = start_studio("--no-live", "--workers", "1")
    ids = [
        studio.post("/api/runs", json={"kind": "pattern", "patterns": [p], "catches": 4}).json()["id"]
        for p in ("3", "423", "522")
    ]
    wait_for(studio, ids[:1], statuses=("running",), timeout=60)
    studio.restart()  # one run was running, two were queued: none may be lost
    runs = wait_for(studio, ids)
    assert [runs[i]["status"] for i in ids] == ["done"] * 3, runs
    assert runs[ids[0]]["attempts"] == 2  # it ran again after the restart
    assert sorted(r["id"] for r in studio.get("/api/runs").json()["runs"]) == sorted(ids)
