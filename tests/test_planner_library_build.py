"""The warm-start library build is resumable: it saves as it goes, with the triples that found no solution,
and a build stopped part way and started again makes the library one straight build makes."""

from __future__ import annotations

import numpy as np
import pytest

from juggling_studio.planner.bench import build_library
from juggling_studio.planner.warm_starts import Solution, load_entries, load_failures, save_entries

KEYS = [(3, 3, 3), (5, 5, 5), (4, 4, 4), (3, 3, 4), (3, 3, 5)]   # solved in this order
GIVEN_UP = (5, 5, 5, "full", ())       # a triple an earlier build found no solution for


class Stopped(Exception):
    """What a Ctrl-C is to the build."""


@pytest.fixture(scope="module")
def setup():
    from juggling_studio.planner.hand import from_robot
    from juggling_studio.planner.solver import Planner

    hands = {s: from_robot(s) for s in ("left", "right")}
    return hands, Planner("right", hand=hands["right"])


def _fresh(planner, path):
    """The planner with an empty library whose files are `path` (not the shared cache's)."""
    planner._library_file = lambda sync=False: path.with_name(path.stem + ("_sync" if sync else "") + ".npz")
    planner.library, planner.failed = {}, {GIVEN_UP: "Infeasible_Problem_Detected"}


def _same(a: dict, b: dict) -> bool:
    return list(a) == list(b) and all(
        np.array_equal(getattr(a[k], f), getattr(b[k], f)) for k in a for f in ("w", "lam_g", "lam_x", "z0", "ball"))


def test_a_stopped_build_resumes_to_the_library_of_a_straight_build(setup, tmp_path):
    hands, planner = setup
    straight, stopped = tmp_path / "straight.npz", tmp_path / "stopped.npz"
    _fresh(planner, straight)
    build_library(planner, hands, "full", keys=KEYS, save_every_s=0.0)
    whole = load_entries(straight)
    assert [k[:3] for k in whole] == [k for k in KEYS if k != GIVEN_UP[:3]]   # the given-up triple is not tried
    assert load_failures(straight) == {GIVEN_UP: "Infeasible_Problem_Detected"}

    _fresh(planner, stopped)
    seen: list[int] = []

    def stop_after_three(k: int) -> None:
        seen.append(k)
        assert len(load_entries(stopped)) == len(seen)   # saved as it goes (here after every triple)
        if len(seen) == 3:
            raise Stopped

    with pytest.raises(Stopped):
        build_library(planner, hands, "full", progress=stop_after_three, keys=KEYS, save_every_s=0.0)
    assert len(load_entries(stopped)) == 3                  # saved on the way out
    planner.library, planner.failed = {}, {}                # a new process: only what is on disk
    planner._load_library()
    assert len(planner.library) == 3 and GIVEN_UP in planner.failed
    resumed: list[int] = []
    build_library(planner, hands, "full", progress=resumed.append, keys=KEYS, save_every_s=0.0)
    assert len(resumed) == 1                                # only the triple still missing is solved
    assert _same(load_entries(stopped), whole)
    assert load_failures(stopped) == load_failures(straight)


def test_failure_records_round_trip_and_give_way_to_a_solution(tmp_path):
    f = tmp_path / "lib.npz"
    sol = Solution(np.arange(3.0), np.zeros(2), np.ones(1), np.zeros(12), None)
    solved, failed = (3, 3, 3, "full+limits", ()), (4, 4, 4, "full+limits", ())
    save_entries(f, {solved: sol}, {failed: "Infeasible_Problem_Detected", solved: "Maximum_Iterations_Exceeded"})
    assert load_failures(f) == {failed: "Infeasible_Problem_Detected"}   # a solved triple is no failure
    assert list(load_entries(f)) == [solved]
    assert not list(tmp_path.glob("tmp*"))                                # written atomically, nothing left over
