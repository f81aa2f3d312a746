"""`juggling-studio report` from a ledger with a few real runs: what ran is shown, the rest is not invented."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from juggling_studio.evaluation.campaign import CampaignSpec, campaign_spec
from juggling_studio.evaluation.stats import summarize
from juggling_studio.sim.runs import RunConfig

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[1]


def test_report_shows_what_ran_and_marks_the_rest_not_run(tmp_path, monkeypatch, planner_ready) -> None:
    from juggling_studio.evaluation.engine import run_spec
    from juggling_studio.evaluation.ledger import Ledger

    monkeypatch.setenv("JUGGLING_STUDIO_HOME", str(tmp_path / "home"))
    ledger = Ledger()
    # two Table I cells (a campaign of that name with only these runs) and three `full` walks of `additions`
    # (`full` only: its warm-start libraries are the ones every other test needs too)
    run_spec(CampaignSpec("table1", {"trial": True}, (RunConfig("pattern", ("3",), catches=4),
                                                      RunConfig("pattern", ("423",), catches=4))), workers=2)
    walks = run_spec(campaign_spec("additions", catches=8, seeds=3, presets=["full"]), workers=2)
    # three cells of the robustness map: the idealized corner and the camera with noise and latency
    run_spec(CampaignSpec("robustness", {"trial": True}, (
        RunConfig("pattern", ("3",), catches=4), RunConfig("pattern", ("3",), catches=4, tracker_noise_mm=5.0),
        RunConfig("pattern", ("3",), catches=4, tracker_noise_mm=2.0, tracker_latency_ms=30.0))), workers=2)
    # one cell of Table I with ball-ball contacts on (before the avoidance)
    run_spec(CampaignSpec("collisions", {"trial": True}, (
        RunConfig("pattern", ("3",), catches=4, ball_collisions=True),)), workers=1)
    out = tmp_path / "docs"
    env = dict(os.environ, JUGGLING_STUDIO_HOME=str(tmp_path / "home"))
    done = subprocess.run([sys.executable, "-m", "juggling_studio", "report", "--out", str(out)], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    text = (out / "results.md").read_text()

    assert "`full` (every constraint, with the approach repair): 2 of 2 run reach their target (4 catches); 94 not run yet" in text
    assert "| 423 | 3 | yes (4) | not run yet | not run yet | target 4, the paper's 1000 |" in text
    assert "| 9 | 9 | not run yet | not run yet | not run yet |  |" in text
    assert "not run yet (`juggling-studio campaign transitions`)" in text
    s = summarize([r["catches"] for r in walks["runs"]])
    assert s is not None and s.n == 3
    assert f"| `full` | every constraint, with the approach repair | 3 | 8 | {s.mean:.1f} [{s.mean_low:.1f}, " in text
    assert "| `no-touchdown-axis` | full without (7') | not run yet |" in text
    assert "| `no-rollout` | full without roll-out (12) | not run yet | | | | | | | | 57 | |" in text
    assert f"commit {walks['runs'][0]['commit']}" in text  # the source of each table is named
    assert "From the `full` walks in the report (3 walk(s) of `additions`" in text
    assert (out / "figures" / "results_fig7_touchdown_error.png").stat().st_size > 1000
    robust = text[text.index("## Robustness map"):]
    assert "| 0 ms | **4** | not run yet | **4** | not run yet | | not run yet |" in robust
    assert "| 30 ms | not run yet | **4** | not run yet |" in robust
    assert (out / "figures" / "results_robustness.png").stat().st_size > 1000
    collide = text[text.index("## Balls that collide"):]
    assert "- `full`: 1 of 1 run reach their target; 95 not run yet" in collide
    assert "- `full+avoid`: not run yet" in collide
    assert "| 3 | 3 | yes (4) | not run yet |" in collide
    assert str(tmp_path) not in text
    bad = subprocess.run([sys.executable, "-m", "juggling_studio", "report", "--out", str(out / "results.md")],
                         cwd=REPO, env=env, capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "give a folder" in bad.stderr


def test_intervals_are_reproducible_and_contain_the_mean() -> None:
    values = [0, 3, 5, 8, 12, 13, 21, 40, 2, 7]
    a, b = summarize(values), summarize(values)
    assert a == b and a is not None
    assert a.mean_low <= a.mean == sum(values) / len(values) <= a.mean_high
    assert a.median_low <= a.median <= a.median_high and (a.minimum, a.maximum) == (0, 40)
    assert summarize([]) is None


def test_the_robustness_map_spans_noise_latency_and_limits_from_the_idealized_corner() -> None:
    from juggling_studio.evaluation.robustness import LATENCY_MS, NOISE_MM, ROBUST_PATTERNS

    spec = campaign_spec("robustness")
    subjects = len(ROBUST_PATTERNS) + 1   # and one walk seed
    assert len(spec.configs) == subjects * 2 * len(LATENCY_MS) * len(NOISE_MM)
    assert all(c.catches == 300 for c in spec.configs)
    first = spec.configs[0].to_dict()   # every option off: the same configuration as an idealized run
    assert first == RunConfig("pattern", ("3",), catches=300).to_dict()
    assert {(c.tracker_noise_mm, c.tracker_latency_ms, c.torque_limits) for c in spec.configs
            if c.patterns == ("423",)} == {(n, lat, lim) for n in NOISE_MM for lat in LATENCY_MS for lim in (False, True)}
    with pytest.raises(ValueError, match="positive whole number"):
        campaign_spec("robustness", seeds=0)


def test_the_soak_plot_draws_each_segments_memory_with_its_slope(tmp_path) -> None:
    from juggling_studio.evaluation.plots import plot_memory

    seg = lambda a, b, mb0, slope: {"rss_mb": [[c, mb0 + slope * c] for c in range(a, b, 1000)]}  # noqa: E731
    result = {"extra": {"segments": [seg(1000, 50_000, 300.0, 0.0), seg(50_000, 90_000, 310.0, 1e-4)]}}
    out = plot_memory(result, tmp_path / "soak.png", "test")
    assert out.stat().st_size > 5000
