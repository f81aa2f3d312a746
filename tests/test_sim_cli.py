"""`juggling-studio run` refuses what the robot cannot do before anything runs, and answers --json."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from juggling_studio.sim.runs import RunConfig, RunConfigError, check_config
from juggling_studio.sim.schedule import ThrowStream


def _cli(*args: str, env_home: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "JUGGLING_STUDIO_HOME": env_home}
    return subprocess.run([sys.executable, "-m", "juggling_studio", *args], capture_output=True, text=True, env=env,
                          timeout=600)


@pytest.mark.parametrize("args, words", [
    (["run", "531"], ["1-throw"]),
    (["run", "a"], ["above the highest throw 9"]),  # a = 10
    (["run", "cccccccccccc"], ["above the highest throw"]),
    (["run", "--walk", "--balls", "13"], ["scene has only 12"]),
    (["run", "--between", "3", "4"], ["same number of balls"]),
    (["run", "3", "423"], ["--sequence", "--between"]),
    (["run", "3a"], ["not a whole number"]),
    (["run", "423", "--preset", "fast"], ["unknown preset", "baseline"]),
    (["run", "423", "--catches", "0"], ["positive"]),
    (["run", "423", "--catches", "99999999999999999999"], ["above the limit"]),
    (["run"], ["give a pattern"]),
    (["run", "--sequence", "(4,4)", "4"], ["share a notation", "half a cycle"]),
    (["run", "(a,a)"], ["above the highest sync throw 8"]),
    (["run", "--between", "(4,4)", "(4,2x)*"], ["same number of balls"]),
    (["run", "--between", "5", "(6,4)"], ["ground state", "3 to 4 balls"]),   # between the notations: 3 or 4 balls
    (["run", "--walk", "--sync", "--balls", "8", "--max-height", "8"], ["sync max height above 8"]),
    (["run", "--sync", "423"], ["--sync is for walks"]),
    (["run", "(4,4x)"], ["both land in the left hand at beat 4"]),
])
def test_refusals_name_the_reason(tmp_path, args, words) -> None:
    out = _cli(*args, "--no-progress", env_home=str(tmp_path))
    assert out.returncode == 2, out
    for w in words:
        assert w in out.stderr, out.stderr
    assert "Traceback" not in out.stderr
    assert not list(tmp_path.glob("results/*.json"))  # nothing was written for a refused run


@pytest.mark.parametrize("args", [["run", "3", "--catches", "2", "--no-progress"], ["plots"],
                                  ["serve", "--port", "0", "--no-live"]])
def test_an_unusable_home_is_named(tmp_path, args) -> None:
    (tmp_path / "file").write_text("")
    out = _cli(*args, env_home=str(tmp_path / "file" / "home"))  # a folder under a file cannot be made
    assert out.returncode == 2, out
    assert "JUGGLING_STUDIO_HOME" in out.stderr and "Traceback" not in out.stderr, out.stderr


def test_plots_without_results_say_how_to_get_them(tmp_path) -> None:
    out = _cli("plots", env_home=str(tmp_path))
    assert out.returncode == 2 and "no run results" in out.stderr and "Traceback" not in out.stderr, out
    assert not list(tmp_path.glob("results/plots/*.png"))


def test_more_balls_than_the_scene_is_refused() -> None:
    with pytest.raises(RunConfigError, match="scene has only 4"):
        check_config(RunConfig(patterns=("5",)), scene_balls=4)


@pytest.mark.slow
def test_run_json_reports_the_contract_fields(tmp_path) -> None:
    out = _cli("run", "3", "--catches", "8", "--seed", "2", "--json", env_home=str(tmp_path))
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    for key in ("catches", "drops", "preset", "seed", "sim_seconds", "wall_seconds"):
        assert key in result
    assert result["catches"] == 8 and result["drops"] == 0 and result["drop_events"] == [] and result["seed"] == 2
    assert "catch" in out.stderr  # the tqdm bar went to stderr
    paths = result["planning_ms"]["paths"]   # every plan counted by the way it was found, e.g. "previous:sqp"
    assert sum(paths.values()) == result["planning_ms"]["count"] > 0
    assert all(k.split(":")[1] in ("sqp", "ipopt", "failed") for k in paths), paths
    saved = json.loads((tmp_path / "results" / result["file"]).read_text())  # file: a name in the results folder
    assert saved["catches"] == 8


@pytest.mark.slow
def test_one_ball_runs_juggle_from_the_cli(tmp_path) -> None:
    out = _cli("run", "20", "--catches", "4", "--no-progress", "--json", env_home=str(tmp_path))
    assert out.returncode == 0 and "Traceback" not in out.stderr, out.stderr
    assert json.loads(out.stdout)["catches"] == 4


def test_a_resume_of_an_unknown_run_is_named(tmp_path) -> None:
    out = _cli("run", "--resume", "nosuchrun", "--no-progress", env_home=str(tmp_path))
    assert out.returncode == 2 and "no checkpoint nosuchrun.ckpt" in out.stderr and "Traceback" not in out.stderr
    out = _cli("run", "3", "--resume", "nosuchrun", env_home=str(tmp_path))
    assert out.returncode == 2 and "give no patterns" in out.stderr


def test_throw_streams_follow_requests() -> None:
    s = ThrowStream(3)
    assert [s.next_throw() for _ in range(3)] == [3, 3, 3]
    entry = s.request_pattern("504")
    seq = [s.next_throw() for _ in range(len(entry) + 6)]
    assert seq[:len(entry)] == entry and "".join(map(str, seq[len(entry):len(entry) + 3])) in ("504", "045", "450")
    a, b = ThrowStream(5), ThrowStream(5)
    a.request_walk(1)
    b.request_walk(1)
    walk = [a.next_throw() for _ in range(50)]
    assert walk == [b.next_throw() for _ in range(50)] and 1 not in walk and max(walk) <= 9
    c = ThrowStream(5)
    c.request_walk(2)
    assert [c.next_throw() for _ in range(50)] != walk
    one = ThrowStream(1)  # no request: the shortest 1-free loop through the ground state, never the 1 cascade
    assert [one.next_throw() for _ in range(4)] == [2, 0, 2, 0] and one.handed_out == 4


def test_bench_sim_accounts_for_the_loop(tmp_path) -> None:
    """`bench sim` replays the very steps raw and splits the loop's CPU a beat into physics, planning and the rest."""
    from juggling_studio.sim.bench import bench_sim

    (row,) = bench_sim(seconds=0.96, patterns=("3",))
    assert row["catches"] > 0 and row["drops"] == 0
    assert 0.0 < row["ratio"] and 0.0 < row["cpu_ratio"] < 1.0   # the loop does the physics and more
    beat = row["beat_cpu_ms"]
    assert beat["raw_physics"] > 0.0 and beat["planning"] > 0.0
    # the three parts add up to the loop's CPU a beat: the raw physics over it is the CPU ratio
    assert abs(beat["raw_physics"] / sum(beat.values()) - row["cpu_ratio"]) < 0.02 or beat["control_and_checks"] == 0.0
