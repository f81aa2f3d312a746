"""Resumable runs: a run stopped (or killed) and resumed from its checkpoint ends exactly like the same
run made straight through, and only the code it started on may resume it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from juggling_studio.sim.checkpoint import (CheckpointError, checkpoint_path, read_checkpoint,
                                            write_checkpoint)
from juggling_studio.sim.runs import RunConfig, execute_run, resume_run

pytestmark = pytest.mark.slow
WALK = RunConfig(kind="walk", balls=3, max_height=5, catches=40, seed=4)


@pytest.fixture(autouse=True)
def _home(tmp_path, monkeypatch):
    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path))


@pytest.fixture(scope="module")
def straight():
    """The walk run straight through, from complete warm-start libraries: a library that another
    process completes between two runs (a cold cache) would give the two runs different warm starts."""
    from juggling_studio.evaluation.executors import prepare_planners

    prepare_planners(["full"])
    return execute_run(WALK, write=False)


def _stop_at(catches: int):
    seen = {"n": 0}
    return (lambda done, total: seen.__setitem__("n", done)), (lambda: seen["n"] >= catches)


def test_a_walk_stopped_and_resumed_ends_in_the_state_of_the_straight_walk(straight) -> None:
    progress, stop = _stop_at(17)
    first = execute_run(WALK, write=False, run_id="walk-a", checkpoint_every=10, progress=progress,
                        should_stop=stop)
    assert first.stopped and first.catches == 17
    assert read_checkpoint(checkpoint_path("walk-a"))["session"]["juggler"]["catches"] == 17
    resumed = resume_run("walk-a", write=False)
    assert resumed.catches == straight.catches == 40 and resumed.drops == straight.drops
    assert resumed.extra["final_state_sha256"] == straight.extra["final_state_sha256"]
    assert resumed.deterministic_part() == straight.deterministic_part()
    assert [s["from_catch"] for s in resumed.extra["segments"]] == [0, 17]
    # each checkpoint samples resident memory (the soak's curve): at 10 and the stop at 17, then 20-40
    assert [c for c, _ in resumed.extra["segments"][0]["rss_mb"]] == [10, 17]
    assert [c for c, _ in resumed.extra["segments"][1]["rss_mb"]] == [20, 30, 40]
    assert all(mb > 50 for seg in resumed.extra["segments"] for _, mb in seg["rss_mb"])
    with pytest.raises(CheckpointError, match="has ended"):
        resume_run("walk-a", write=False)


def test_a_resume_refuses_other_code() -> None:
    progress, stop = _stop_at(5)
    execute_run(WALK, write=False, run_id="walk-b", checkpoint_every=10, progress=progress, should_stop=stop)
    path = checkpoint_path("walk-b")
    payload = read_checkpoint(path)
    payload["code"] = {**payload["code"], "files": "0123456789abcdef"}
    write_checkpoint(path, {k: v for k, v in payload.items() if k != "format"})
    with pytest.raises(CheckpointError, match="must run the code it started on"):
        resume_run("walk-b", write=False)


def test_a_checkpoint_holding_other_objects_is_refused(tmp_path) -> None:
    import pickle

    path = checkpoint_path("evil")
    path.write_bytes(pickle.dumps({"format": 1, "x": os.system}))
    with pytest.raises(CheckpointError, match="which no checkpoint is made of"):
        read_checkpoint(path)
    with pytest.raises(CheckpointError, match="not valid"):
        checkpoint_path("../../etc/passwd")


def test_a_killed_run_resumes_from_its_last_checkpoint(tmp_path, straight) -> None:
    env = {**os.environ, "JUGGLING_STUDIO_HOME": str(tmp_path)}
    cmd = [sys.executable, "-m", "juggling_studio", "run", "--walk", "--balls", "3", "--max-height", "5",
           "--catches", "40", "--seed", "4", "--checkpoint-every", "10", "--no-progress"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ckpts = tmp_path / "checkpoints"
    deadline = time.monotonic() + 300
    saved = 0
    while time.monotonic() < deadline and proc.poll() is None:
        files = list(ckpts.glob("*.ckpt")) if ckpts.exists() else []
        if files:
            saved = read_checkpoint(files[0])["session"]["juggler"]["catches"]
            if saved >= 20:
                break
        time.sleep(0.2)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    (path,) = ckpts.glob("*.ckpt")
    run_id = path.stem
    last = read_checkpoint(path)  # the run may have written one more checkpoint before the kill landed
    saved = last["session"]["juggler"]["catches"]
    assert last["finished"] is None and saved in (20, 30)
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "run", "--resume", run_id, "--json",
                          "--no-progress"], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert f"resuming run {run_id} at catch {saved}" in out.stderr
    result = json.loads(out.stdout)
    assert result["catches"] == 40 and result["drops"] == 0 and result["run_id"] == run_id
    # the reference is the same command run straight through in a process of its own: like the resumed
    # one, it starts from the libraries on disk (an in-process planner keeps the snapshot it was made with,
    # which on a cold cache another test may have completed since)
    whole = subprocess.run(cmd + ["--json"], env={**env, "JUGGLING_STUDIO_HOME": str(tmp_path / "straight")},
                           capture_output=True, text=True, timeout=600)
    assert whole.returncode == 0, whole.stderr
    reference = json.loads(whole.stdout)
    assert reference["catches"] == 40
    assert result["extra"]["final_state_sha256"] == reference["extra"]["final_state_sha256"]
    assert result["extra"]["segments"][-1]["from_catch"] == saved
    again = subprocess.run([sys.executable, "-m", "juggling_studio", "run", "--resume", run_id, "--no-progress"],
                           env=env, capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and "has ended" in again.stderr and "Traceback" not in again.stderr


def test_a_run_between_the_notations_resumes_past_its_switches() -> None:
    """4 <-> (4,4) stopped after its first switch (the 0.72 s cycle's planner in the checkpoint) and resumed
    through the next three: the state of the straight run (the stream rebuilt with its switches)."""
    config = RunConfig(kind="between", patterns=("4", "(4,4)"), catches=40)
    straight = execute_run(config, write=False)
    progress, stop = _stop_at(20)
    first = execute_run(config, write=False, run_id="between-a", checkpoint_every=10, progress=progress,
                        should_stop=stop)
    assert first.stopped and first.catches == 20
    assert "left" in read_checkpoint(checkpoint_path("between-a"))["session"]["long_planners"]
    resumed = resume_run("between-a", write=False)
    assert resumed.catches == straight.catches == 40 and resumed.drops == straight.drops == 0
    assert resumed.extra["final_state_sha256"] == straight.extra["final_state_sha256"]
    assert resumed.deterministic_part() == straight.deterministic_part()
