"""The campaign engine on real (short) runs: executors agree, a killed campaign resumes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from juggling_studio.evaluation.campaign import CampaignSpec, campaign_spec, transition_pairs
from juggling_studio.sim.runs import RunConfig, RunResult

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[1]


def _deterministic(ledger, cid: str, results: Path) -> list[dict]:
    out = []
    for run in ledger.get(cid)["runs"]:
        assert run["status"] == "done", run
        saved = json.loads((results / run["result_file"]).read_text())
        assert saved.pop("campaign")["run_id"] == run["run_id"]
        out.append(RunResult(**saved).deterministic_part())
    return out


def test_local_and_ray_executors_give_the_same_rows(tmp_path, monkeypatch, planner_ready) -> None:
    pytest.importorskip("ray", reason="the Ray executor is the optional extra: pip install -e '.[ray]'")
    from juggling_studio.evaluation.engine import run_spec
    from juggling_studio.evaluation.ledger import Ledger

    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path))
    spec = CampaignSpec("tiny", {}, (RunConfig("pattern", ("3",), catches=6), RunConfig("pattern", ("423",), catches=6),
                                      RunConfig("walk", (), balls=3, max_height=5, catches=6, seed=2)))
    ledger = Ledger()
    local = run_spec(spec, "local", workers=2, ledger=ledger)
    ray = run_spec(spec, "ray", workers=2, ledger=ledger, fresh=True)
    assert local["id"] != ray["id"] and local["status"] == ray["status"] == "done"
    results = tmp_path / "results"
    a, b = _deterministic(ledger, local["id"], results), _deterministic(ledger, ray["id"], results)
    assert [r["catches"] for r in a] == [r["catches"] for r in b] and sum(r["catches"] for r in a) > 0
    assert a == b  # every field but the wall clock's, bit for bit
    assert [s["executor"] for s in ledger.get(ray["id"])["sessions"]] == ["ray"]
    # the same spec again resumes the newest campaign of its key: done, nothing runs
    again = run_spec(spec, "local", workers=1, ledger=ledger)
    assert again["id"] == ray["id"] and len(ledger.get(ray["id"])["sessions"]) == 1


def _children(pid: int) -> list[int]:
    try:
        return [int(p) for p in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (ProcessLookupError, OSError):
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def test_a_killed_campaign_resumes_without_rerunning_finished_runs(tmp_path, planner_ready) -> None:
    from juggling_studio.evaluation.ledger import Ledger

    env = dict(os.environ, JUGGLING_STUDIO_HOME=str(tmp_path), PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "juggling_studio", "campaign", "must-show", "--catches", "2", "--workers", "2"]
    spec = campaign_spec("must-show", 2)
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    db = tmp_path / "results" / "campaigns.sqlite"
    deadline = time.monotonic() + 240
    before = None
    busy = status = None
    while time.monotonic() < deadline and proc.poll() is None:
        if db.exists():
            c = next(iter(Ledger(db).list("must-show")), None)
            if c and busy is None and c["counts"]["running"] >= 1:
                # while it runs a second driver of the same campaign is refused, and --status reads it
                # (checked first: each is a new process, and the campaign must not end meanwhile)
                busy = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
                status = subprocess.run([*cmd[:5], "--catches", "2", "--status"], cwd=REPO, env=env,
                                        capture_output=True, text=True, timeout=120)
                continue
            if c and busy is not None and c["counts"]["done"] >= 3 and c["counts"]["running"] >= 1:
                workers = _children(proc.pid)
                proc.send_signal(signal.SIGKILL)
                proc.wait(timeout=30)
                before = Ledger(db).get(c["id"])
                break
        time.sleep(0.3)
    assert before is not None, f"the campaign never had 3 runs done and one running; stderr: {proc.stderr.read()}"
    assert busy.returncode == 2 and "is being run by" in busy.stderr, busy.stderr
    assert status.returncode == 0 and "running" in status.stdout, status.stdout
    done_before = {r["idx"]: r for r in before["runs"] if r["status"] == "done"}
    unfinished = {r["idx"] for r in before["runs"] if r["status"] != "done"}
    assert len(done_before) >= 3 and unfinished
    files = {i: (tmp_path / "results" / r["result_file"]).stat().st_mtime_ns for i, r in done_before.items()}

    deadline = time.monotonic() + 30  # the killed driver's workers notice it is gone and end themselves
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert workers and not any(_alive(w) for w in workers), workers

    resumed = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=400)
    assert resumed.returncode == 0, resumed.stderr
    after = Ledger(db).get(before["id"])
    assert after["status"] == "done" and after["counts"]["done"] == after["total"] == len(spec.configs)
    for run in after["runs"]:
        if run["idx"] in done_before:  # kept as they were: not run again
            old = done_before[run["idx"]]
            assert (run["attempts"], run["finished"], run["row"]) == (1, old["finished"], old["row"])
            assert (tmp_path / "results" / run["result_file"]).stat().st_mtime_ns == files[run["idx"]]
    assert any(r["attempts"] == 2 for r in after["runs"] if r["idx"] in unfinished)  # the one in flight ran again
    assert len(after["sessions"]) == 2 and after["sessions"][0]["finished"] is not None


def test_named_campaigns_of_section_iii() -> None:
    table1 = campaign_spec("table1")
    assert len(table1.configs) == 3 * 96 and table1.presets == ["baseline", "baseline-paper", "full"]
    assert sum(c.patterns == ("60",) for c in table1.configs) == 3
    assert len(transition_pairs()) == 291
    transitions = campaign_spec("transitions")
    assert len(transitions.configs) == 291 and {c.kind for c in transitions.configs} == {"between"}
    ablations = campaign_spec("ablations")
    assert len(ablations.configs) == 1000 and {(c.balls, c.max_height) for c in ablations.configs} == {(5, 9)}
    additions = campaign_spec("additions", seeds=3)
    assert [c.preset for c in additions.configs[::3]] == ["full", "no-takeoff-axis", "no-touchdown-axis", "no-repair"]
    assert campaign_spec("table1", 500).key != table1.key == campaign_spec("table1", 1000).key
    for bad, words in ((dict(name="table1", seeds=3), "no seeded walks"), (dict(name="nope"), "unknown campaign"),
                       (dict(name="must-show", presets=["full"]), "fixed presets"),
                       (dict(name="table1", presets=["fast"]), "unknown preset"),
                       (dict(name="ablations", catches=0), "positive")):
        with pytest.raises(ValueError, match=words):
            campaign_spec(**bad)
