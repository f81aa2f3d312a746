"""`juggling-studio limits`: real full+limits solves (IPOPT) of a feasible and an infeasible pattern in a
fresh library, the answer as JSON and as a table, a second run that solves nothing again, and input errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow


def run(*args: str, cache: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, **({"JUGGLING_STUDIO_CACHE": str(cache)} if cache else {}))
    return subprocess.run([sys.executable, "-m", "juggling_studio", "limits", *args], capture_output=True,
                          text=True, timeout=600, env=env)


@pytest.fixture
def fresh_cache(tmp_path: Path) -> Path:
    """A cache with the compiled solvers (linked: no minute of gcc) and no warm-start library."""
    from juggling_studio.paths import cache_dir

    folder = tmp_path / "cache" / "planner"
    folder.mkdir(parents=True)
    for so in (cache_dir() / "planner").glob("*.so"):
        (folder / so.name).symlink_to(so)
    return folder.parent


def test_limits_solves_each_triple_once_and_tells_feasible_from_beyond(fresh_cache: Path) -> None:
    out = run("3", "42", "--side", "right", "--json", cache=fresh_cache)
    assert out.returncode == 0, out.stderr
    answer = json.loads(out.stdout)
    rows = {r["name"]: r for r in answer["subjects"]}
    three, four_two = rows["3"], rows["42"]
    assert three["verdict"] == "feasible" and not three["failing"]
    assert all(0 < t < box for t, box in zip(three["peak_torque"], answer["limits"]["joint_torque_box_nm"]))
    # the rows act at the knots: between them a motor may pass its limit by a little, never by much
    assert 0.9 < three["binding"]["torque"]["usage"] < 1.05 and three["binding"]["speed"]["usage"] < 1.05
    assert four_two["verdict"] == "beyond" and four_two["peak_torque"] is None
    failing = {tuple(f["triple"]): f["status"] for f in four_two["failing"]}
    assert (4, 4, 4) in failing and set(failing) <= {(4, 4, 4), (2, 2, 2)} and all(failing.values())
    assert answer["triples"]["right"]["4,4,4"] == {"status": failing[(4, 4, 4)]}
    assert "solve right: 3/3" in out.stderr                       # the progress bar, every triple solved

    again = run("3", "42", "--side", "right", cache=fresh_cache)  # the library kept the failures too
    assert again.returncode == 0, again.stderr
    assert "solve right: 0/0" in again.stderr
    lines = {line.split()[0]: line for line in again.stdout.splitlines()[2:] if line.strip()}
    assert lines["3"].split()[1] == "feasible" and lines["42"].split()[1] == "beyond"
    assert "(4,4,4)" in lines["42"] and "patterns feasible: 1 of 2 3" in again.stdout


@pytest.mark.parametrize("args, message", [
    ((), "give patterns"),
    (("51",), "not among the robot's"),
    (("--between", "3", "44"), "has 4 balls"),
    (("(4,4)",), "only vanilla siteswaps"),
    (("432",), "both land"),
])
def test_limits_refuses_bad_input_with_the_fix(args: tuple, message: str) -> None:
    out = run(*args)
    assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr


def test_a_pattern_whose_hands_solve_in_one_assignment_only_is_told_apart() -> None:
    """42 (right 4s, left 2s, or the other way round): the verdict per hand assignment, the peaks from the
    assignment that solves, the binding motor with its arm and triple."""
    from juggling_studio.evaluation.limits_feasibility import pattern_subject, verdict
    from juggling_studio.planner.limits_bench import CycleLoad

    def load(t, j2):
        return CycleLoad(t, True, [10.0, j2, 5.0, 1.0], [1.0] * 4, [0.5, j2 / 84, 0.2, 0.1], [0.3] * 4)

    subject = pattern_subject("42")
    assert len(subject.phases) == 2
    results = {"right": {(4, 4, 4): load((4, 4, 4), 60.0), (2, 2, 2): "Infeasible_Problem_Detected"},
               "left": {(4, 4, 4): "Maximum_Iterations_Exceeded", (2, 2, 2): load((2, 2, 2), 30.0)}}
    r = verdict(subject, results)
    assert r["verdict"] == "one phase"
    assert {(f["side"], tuple(f["triple"])) for f in r["failing"]} == {("right", (2, 2, 2)), ("left", (4, 4, 4))}
    assert r["peak_torque"] == [10.0, 60.0, 5.0, 1.0]
    assert r["peak_torque_at"][1] == {"side": "right", "triple": [4, 4, 4]}
    assert r["binding"]["torque"] == {"motor": "M2", "joints": "J2/J3", "usage": 60 / 84, "side": "right",
                                      "triple": [4, 4, 4]}
    results["left"][(4, 4, 4)] = load((4, 4, 4), 70.0)
    assert verdict(subject, results)["verdict"] == "one phase"   # the right arm still fails its 2s
    results["right"][(2, 2, 2)] = load((2, 2, 2), 20.0)
    assert verdict(subject, results)["verdict"] == "feasible"
    results["right"][(4, 4, 4)] = results["left"][(2, 2, 2)] = "Infeasible_Problem_Detected"
    assert verdict(subject, results)["peak_torque"] == [10.0, 70.0, 5.0, 1.0]   # right 2s, left 4s
    results["right"][(2, 2, 2)] = "Infeasible_Problem_Detected"
    beyond = verdict(subject, results)
    assert beyond["verdict"] == "beyond" and beyond["peak_torque"] is None
