"""`juggling-studio check/patterns/transition/graph` and `bench siteswap`: JSON, text, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from juggling_studio.cli import main
from juggling_studio.siteswap import TABLE_I, analyze


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_check_json_and_text(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "check", "423", "--json")
    data = json.loads(out)
    assert code == 0
    assert {k: data[k] for k in ("pattern", "valid", "balls", "period", "max_throw", "ground", "prime", "error")} == {
        "pattern": "423", "valid": True, "balls": 3, "period": 3, "max_throw": 4, "ground": True, "prime": False,
        "error": None,
    }
    assert data["states"] == ["1110", "1101", "1110"]
    code, out, _ = run(capsys, "check", "51")
    assert code == 0 and "3 balls" in out and "excited" in out
    code, out, _ = run(capsys, "check", "kk2")  # 14 balls, height 20: entry and exit graphs are too large
    assert code == 0 and "not computed" in out


def test_check_invalid_exits_2_with_the_explanation(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "check", "432", "--json")
    assert code == 2
    assert json.loads(out)["valid"] is False
    assert "the 4 thrown at beat 0 and the 3 thrown at beat 1 both land at beat 4" in err
    code, out, err = run(capsys, "check", "4-3")
    assert code == 2 and out == "" and "'-' at position 2" in err


def test_patterns_reproduce_the_facts_counts(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "patterns", "--balls", "3-9", "--max-height", "9", "--max-period", "3",
                       "--exclude", "1", "--json")
    found = [row["pattern"] for row in json.loads(out)]
    assert code == 0 and len(found) == 71
    assert all(row["robot_juggles"] for row in json.loads(out))  # no 1s, throws up to 9
    assert [sum(analyze(p).balls == b for p in found) for b in range(3, 10)] == [10, 15, 17, 15, 9, 4, 1]
    code, out, _ = run(capsys, "patterns", "--balls", "5", "--max-period", "3", "--exclude", "1", "--ground")
    assert out.split() == [p for p in TABLE_I[5] if analyze(p).is_ground]


def test_transition_both_ways(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "transition", "3", "423", "--max-height", "9", "--json")
    data = json.loads(out)
    assert code == 0 and data["from"] == "3" and data["to"] == "423" and data["throws"] == [] and data["back"] == []
    code, out, _ = run(capsys, "transition", "3", "9300", "--json")
    data = json.loads(out)
    assert len(data["throws"]) == 1 and data["back"]
    assert data["to_state"] in analyze("9300").states(9) and data["back_states"][-1] == "111000000"
    code, out, _ = run(capsys, "transition", "3", "9300")
    assert "3 -> 9300" in out and "9300 -> 3" in out


def test_graph_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "graph", "--balls", "3", "--max-height", "4", "--json")
    data = json.loads(out)
    assert code == 0 and len(data["nodes"]) == 4 and len(data["edges"]) == 7
    assert {"from": "1110", "to": "1101", "throw": 4} in data["edges"]


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["patterns", "--balls", "3", "--max-period", "9"], "period limit"),
        (["patterns", "--balls", "3", "--max-height", "40"], "limit of 35"),
        (["patterns", "--balls", "x"], "not understood"),
        (["graph", "--balls", "12", "--max-height", "30"], "limit of 20000 graph nodes"),
        (["transition", "3", "53"], "cannot add or remove balls"),
        (["transition", "3", "43a"], "average"),
        (["transition", "[1102]", "3"], "is not a state"),
    ],
)
def test_bad_input_exits_2(capsys: pytest.CaptureFixture[str], argv: list[str], needle: str) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2 and needle in err and "Traceback" not in err


def test_bench_siteswap_prints_figures(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "bench", "siteswap", "--repeat", "5", "--json")
    data = json.loads(out)
    assert code == 0 and data["graph_5_balls_height_9_median_ms"] > 0 and data["transition_median_ms"] > 0
    assert data["table_i_nontrivial_pairs"] == 291


def test_console_command_exit_status_and_stderr() -> None:
    """The real process: status 2, the explanation on stderr, no traceback."""
    proc = subprocess.run([sys.executable, "-m", "juggling_studio", "check", "432"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "432: the 4 thrown at beat 0" in proc.stderr and "Traceback" not in proc.stderr


def test_check_and_patterns_say_whether_the_robot_juggles_it() -> None:
    import json

    out = subprocess.run([sys.executable, "-m", "juggling_studio", "check", "531"], capture_output=True, text=True)
    assert out.returncode == 0 and "valid" in out.stdout and "the robot cannot" in out.stdout and "1-throw" in out.stdout
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "check", "645", "--json"], capture_output=True,
                         text=True)
    assert json.loads(out.stdout)["robot_juggles"] is True
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "patterns", "--balls", "3", "--max-height", "5",
                          "--json"], capture_output=True, text=True)
    rows = {r["pattern"]: r for r in json.loads(out.stdout)}
    assert rows["531"]["robot_juggles"] is False and "1-throw" in rows["531"]["robot_problem"]
    assert rows["423"]["robot_juggles"] is True and rows["423"]["robot_problem"] is None
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "patterns", "--balls", "3", "--max-height", "5",
                          "--robot"], capture_output=True, text=True)
    assert out.stdout.split() == ["3", "42", "423", "504", "522"]


# Sync notation (issue 13): the same commands, told apart by the text or by --sync.


def _cli(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "juggling_studio", *argv], capture_output=True, text=True)


def test_check_takes_sync_patterns_in_the_real_process() -> None:
    out = _cli("check", "(6x,4)*", "--json")
    data = json.loads(out.stdout)
    assert out.returncode == 0, out.stderr
    assert (data["sync"], data["balls"], data["period"], data["states"]) == (True, 5, 2, ["111|110", "110|111"])
    assert data["throw_pairs"] == ["(6x,4)", "(4,6x)"] and data["canonical"] == "(6x,4)*"
    assert data["robot_juggles"] is True and data["robot_problem"] is None
    out = _cli("check", "(6x,2x)")
    assert out.returncode == 0 and "valid, sync, 4 balls" in out.stdout and "excited" in out.stdout
    assert "entry from the ground state: (4x,6); exit to it: (2,4x)" in out.stdout
    assert "the robot juggles it" in out.stdout
    out = _cli("check", "(a,a)", "--json")   # a = 10: above the robot's highest sync throw
    data = json.loads(out.stdout)
    assert data["robot_juggles"] is False and "above the highest sync throw 8" in data["robot_problem"]
    out = _cli("check", "(4,4x)")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "the 4 thrown by the left hand at beat 0 and the 4x thrown by the right hand at beat 0 both land in the " \
           "left hand at beat 4" in out.stderr


def test_patterns_sync_lists_the_generators_patterns(capsys: pytest.CaptureFixture[str]) -> None:
    from juggling_studio.siteswap.sync import enumerate_sync_patterns

    code, out, _ = run(capsys, "patterns", "--sync", "--balls", "3-5", "--max-height", "8", "--max-period", "2",
                       "--json")
    rows = json.loads(out)
    assert code == 0 and [r["pattern"] for r in rows] == enumerate_sync_patterns([3, 4, 5], 8, 2)
    assert len(rows) == (3 + 27) + (5 + 46) + (4 + 42)  # the counts table of docs/siteswap.md
    assert all(r["sync"] and r["robot_juggles"] is True for r in rows)   # throws up to 8, balls up to 5
    assert {"(4,4)", "(6x,2x)", "(6x,4)*", "(4,2x)*"} <= {r["pattern"] for r in rows}
    code, out, _ = run(capsys, "patterns", "--sync", "--balls", "4", "--max-height", "6", "--max-period", "1",
                       "--exclude", "2", "--exclude", "6x")
    assert code == 0 and [line.split()[0] for line in out.splitlines()] == ["(4,4)", "(4x,4x)"]
    code, out, _ = run(capsys, "patterns", "--sync", "--balls", "4", "--max-height", "10", "--max-period", "2",
                       "--robot", "--json")
    robot = [r["pattern"] for r in json.loads(out)]
    assert code == 0 and robot == enumerate_sync_patterns(4, 8, 2)   # no 10 (a): the robot's highest is 8


def test_transition_between_sync_patterns(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "transition", "(4,4)", "(6x,2x)", "--json")
    data = json.loads(out)
    assert code == 0 and data["sync"] is True and data["max_height"] == 8
    assert (data["throws"], data["back"]) == (["(4x,6)"], ["(2,4x)"])
    assert data["from_state"] == "1100|1100" and data["back_states"][-1] == "1100|1100"
    code, out, _ = run(capsys, "transition", "[1101|1100]", "(6x,4)*")
    assert code == 0 and "[1101|1100] -> (6x,4)*: (" in out and "(6x,4)* -> [1101|1100]: (" in out
    code, out, _ = run(capsys, "transition", "(4,4)", "(4x,4x)")
    assert code == 0 and out.count("none (the loops share a state)") == 2


def test_graph_sync(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "graph", "--sync", "--balls", "4", "--max-height", "8", "--json")
    data = json.loads(out)
    assert code == 0 and data["sync"] is True  # the must-show walk's graph (docs/siteswap.md)
    assert (len(data["nodes"]), len(data["edges"]), sum(len(e["throws"]) for e in data["edges"])) == (70, 440, 665)
    assert data["nodes"][0] == "1100|1100"
    code, out, _ = run(capsys, "graph", "--sync", "--balls", "2", "--max-height", "4", "--exclude", "4x")
    assert code == 0 and out.startswith("6 sync states (left|right), ") and "--(4x," not in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["transition", "3", "(4,4)"], "transitions between vanilla and sync patterns are not supported yet"),
        (["transition", "(4,4)", "[11110]"], "half a cycle"),
        (["transition", "(4,4)", "(6x,4)*"], "cannot add or remove balls"),
        (["transition", "(4,4)", "(6x,2x)", "--exclude", "6x"], "excluded"),
        (["check", "(3,4)"], "is odd"),
        (["check", "(4,4"], "ends with ')'"),
        (["patterns", "--sync", "--balls", "4", "--max-period", "7"], "sync enumeration period limit"),
        (["patterns", "--sync", "--balls", "4", "--exclude", "4y"], "not understood"),
        (["graph", "--sync", "--balls", "9", "--max-height", "6"], "do not fit"),
        (["graph", "--sync", "--balls", "9", "--max-height", "30"], "limit of 20000 graph nodes"),
    ],
)
def test_bad_sync_input_exits_2(argv: list[str], needle: str) -> None:
    out = _cli(*argv)
    assert out.returncode == 2 and needle in out.stderr and "Traceback" not in out.stderr, out.stderr
