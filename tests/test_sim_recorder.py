"""A run's recording and statistics stay bounded however long the run: the recording keeps a window
of the last frames (and its events), the statistics keep tallies, not every figure."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from juggling_studio.sim import recorder as rec
from juggling_studio.sim.recorder import Replay, replay_path
from juggling_studio.sim.runs import RunConfig, execute_run, results_dir
from juggling_studio.sim.stats import RunStats, Tally

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _home(tmp_path, monkeypatch):
    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path))


def test_a_run_longer_than_the_window_records_its_last_frames_and_counts_every_catch(monkeypatch) -> None:
    monkeypatch.setattr(rec, "BLOCK_FRAMES", 64)
    monkeypatch.setattr(rec, "MAX_FRAMES", 256)
    result = execute_run(RunConfig(kind="pattern", patterns=["3"], catches=60, seed=2))
    assert result.completed and result.catches == 60
    replay = Replay(replay_path(results_dir() / result.file))
    assert 256 - 64 <= len(replay.t) <= 256 + 64            # a window, not the whole run
    assert replay.meta["frames_before"] > 0 and replay.start > 1.0
    assert replay.start == pytest.approx(replay.meta["frames_before"] * rec.FRAME_S, abs=0.05)
    np.testing.assert_allclose(np.diff(replay.t), rec.FRAME_S, atol=1e-9)   # no gap inside the window
    assert replay.duration == pytest.approx(result.sim_seconds, abs=rec.FRAME_S + 1e-6)
    assert replay.catches_until(float("inf")) == result.catches   # those before the window are counted
    assert replay.catches_until(replay.start) == replay.meta["catches_before"] > 0
    assert (replay.throws[:, 0] >= replay.start).all() and (replay.catches[:, 0] >= replay.start).all()


def test_a_short_run_keeps_every_frame_from_its_start() -> None:
    result = execute_run(RunConfig(kind="pattern", patterns=["3"], catches=12, seed=2))
    replay = Replay(replay_path(results_dir() / result.file))
    assert replay.start <= rec.FRAME_S and replay.meta["frames_before"] == 0   # the first physics chunk
    assert abs(len(replay.t) - result.sim_seconds / rec.FRAME_S) <= 1
    assert replay.catches_until(float("inf")) == 12


def test_the_statistics_keep_tallies_whose_pickle_does_not_grow_with_catches() -> None:
    def pickled(n: int) -> int:
        stats = RunStats()
        for i in range(n):
            stats.touchdown(3, 1e-3 * (i % 7))
            stats.catch_offset(3, 2e-3)
            stats.launch(3, 1e-3)
        return len(pickle.dumps(stats))

    assert pickled(20_000) - pickled(300) <= 8   # the counts take a byte or two more, nothing else
    t = Tally()
    for v in (1.0, 4.0, 2.5):
        t.add(v)
    assert t.summary() == {"count": 3, "mean": 2.5, "max": 4.0}
    assert Tally().summary() == {"count": 0, "mean": 0.0, "max": 0.0}


def test_a_juggler_nobody_polls_keeps_only_its_newest_events(monkeypatch) -> None:
    """A run never polls the live view's events: they are bounded, not kept for the whole run."""
    from juggling_studio.sim import juggler as jmod

    monkeypatch.setattr(jmod, "EVENTS_KEPT", 6)
    j = jmod.Juggler(preset="full")
    j.start("3")
    j.advance(4.0)
    assert j.catches >= 10 and len(j._events) == 6
    newest = j.poll_events()
    assert len(newest) == 6 and newest[-1].time >= newest[0].time and not j.poll_events()


def test_parked_balls_stay_where_they_are_parked() -> None:
    """The balls a session does not juggle float in place (gravity compensated, no contacts). Compiled
    without any gravcomp, MuJoCo ignored the run-time setting: they fell for the whole run, and a 3-ball
    walk's physics was reset at 45,152 s when their height passed 1e10 m."""
    from juggling_studio.sim import juggler as jmod

    j = jmod.Juggler(preset="full")
    j.start("3")
    assert j.model.ngravcomp > 0
    parked = [b for b in range(j.scene.n_balls) if b >= 3]
    z0 = {b: float(j.data.qpos[j.scene.ball_qpos[b] + 2]) for b in parked}
    j.advance(3.0)
    assert j.catches >= 8 and not j.drops
    for b in parked:
        assert j.data.qpos[j.scene.ball_qpos[b] + 2] == pytest.approx(z0[b], abs=1e-9)
        assert np.all(j.data.qvel[j.scene.ball_dof[b]:j.scene.ball_dof[b] + 6] == 0.0)
