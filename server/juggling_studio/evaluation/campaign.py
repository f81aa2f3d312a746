"""Campaigns: the named lists of runs of the paper's section III (and this project's checks).

A campaign is a name, its options (catches per run, seeds of its walks, presets) and the run
configurations they give; `juggling_studio.evaluation.engine` executes it on a pool of workers and
keeps each run's status in the ledger, so that it can be stopped and resumed.

- `table1`: every Table I entry as extracted (95) plus `60` (the period-2 pattern the extraction
  lost): 96 patterns, with `full`, `baseline` (the paper's [1] plus this project's (4') and (7'))
  and `baseline-paper` ([1] exactly: (2)-(6) and (8)).
- `transitions`: every pair of Table I entries of one ball count whose state loops share no state
  (291, docs/siteswap.md), back and forth, with `full`.
- `ablations`: the paper's III-C walks (5 balls, height 9) without roll-out (12) and without the
  premature-contact constraints (9)-(11), 500 seeds each.
- `additions`: the same walks with `full` and with `full` minus each of this project's additions:
  (4'), (7') and the approach repair.
- `robustness`: camera noise x latency x torque limits (issue 12, `evaluation/robustness.py`).
- `collisions`: Table I (the 96 above) with ball-ball contacts on, with `full` (before) and `full+avoid`
  (after the avoidance, planner/avoidance.py).
- `must-show`, `baseline`, `no-rollout`, `no-premature-contact`: the earlier checks.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from dataclasses import dataclass
from itertools import combinations
from typing import Any

from juggling_studio.sim.runs import PRESET_NAMES, RunConfig, RunResult

MUST_SHOW = ("3", "42", "423", "504", "5", "633", "744", "8040", "9", "97")
BETWEEN = (("3", "423"), ("5", "744"))
WALK = {"balls": 5, "max_height": 9}  # paper III-C: the five-ball graph of height 9
MISSING_FROM_TABLE_I = ("60",)  # valid, period 2, in the paper's exhaustive list, lost in the extraction


@dataclass(frozen=True)
class CampaignKind:
    description: str
    presets: tuple[str, ...] = ()  # the default presets (empty: fixed by the campaign)
    seeds: int | None = None  # the default number of walk seeds (None: the campaign has no seeded walks)
    catches: int = 1000  # the default target of catches per run


CAMPAIGNS: dict[str, CampaignKind] = {
    "table1": CampaignKind("the 96 Table I patterns (95 extracted + 60), 1000 catches each",
                           ("full", "baseline", "baseline-paper")),
    "transitions": CampaignKind("the 291 non-trivial Table I transition pairs, back and forth", ("full",)),
    "ablations": CampaignKind("5-ball height-9 walks without roll-out / without premature contact",
                              ("no-rollout", "no-premature-contact"), seeds=500),
    "additions": CampaignKind("5-ball height-9 walks, full and full without (4'), (7'), the repair",
                              ("full", "no-takeoff-axis", "no-touchdown-axis", "no-repair"), seeds=100),
    "robustness": CampaignKind("camera noise x latency x torque limits over 3, 423, 5 and a 5-ball walk",
                               seeds=1, catches=300),
    "collisions": CampaignKind("the 96 Table I patterns with ball-ball contacts on, before (full) and after "
                               "(full+avoid) the avoidance, 1000 catches each", ("full", "full+avoid")),
    "must-show": CampaignKind("the must-show patterns, two transitions, one 10x walk (full)"),
    "baseline": CampaignKind("the must-show patterns with the baseline preset"),
    "no-rollout": CampaignKind("5-ball height-9 walks without roll-out (12)", seeds=10),
    "no-premature-contact": CampaignKind("5-ball height-9 walks without (9)-(11)", seeds=10),
}


def table1_patterns() -> list[str]:
    """The campaign's Table I: the extracted entries, by balls, with `60` among the 3-ball ones."""
    from juggling_studio.siteswap.catalog import TABLE_I

    return [p for balls in sorted(TABLE_I)
            for p in TABLE_I[balls] + tuple(m for m in MISSING_FROM_TABLE_I if balls == 3)]


def transition_pairs() -> list[tuple[str, str]]:
    """Unordered pairs of Table I entries (as extracted) with the same balls whose loops share no
    state, i.e. whose shortest transition is not empty: 291 (docs/siteswap.md)."""
    from juggling_studio.siteswap import TABLE_I, transition

    return [(a, b) for pats in TABLE_I.values() for a, b in combinations(pats, 2) if transition(a, b, 9).throws]


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign as the engine sees it: its identity (name + options) and its runs, in order."""

    name: str
    options: dict[str, Any]
    configs: tuple[RunConfig, ...]

    @property
    def key(self) -> str:
        """Same name and options: the same campaign (started again, it resumes)."""
        body = json.dumps({"name": self.name, "options": self.options}, sort_keys=True)
        if self.name not in CAMPAIGNS:  # an ad-hoc list of runs: its runs are its identity
            body += json.dumps([c.to_dict() for c in self.configs], sort_keys=True)
        return hashlib.sha256(body.encode()).hexdigest()[:16]

    @property
    def presets(self) -> list[str]:
        return sorted({c.preset for c in self.configs})


def campaign_spec(name: str, catches: int | None = None, seeds: int | None = None,
                  presets: list[str] | tuple[str, ...] | None = None) -> CampaignSpec:
    """A named campaign; ValueError naming the problem and the fix for bad options."""
    kind = CAMPAIGNS.get(name)
    if kind is None:
        raise ValueError(f"unknown campaign {name!r}: use one of {', '.join(CAMPAIGNS)}")
    catches = kind.catches if catches is None else catches
    if not isinstance(catches, int) or isinstance(catches, bool) or catches < 1:
        raise ValueError(f"catches must be a positive whole number, got {catches!r}")
    if seeds is not None and kind.seeds is None:
        raise ValueError(f"campaign {name} has no seeded walks: --seeds applies to "
                         f"{', '.join(n for n, k in CAMPAIGNS.items() if k.seeds)}")
    seeds = kind.seeds if seeds is None else seeds
    if seeds is not None and (not isinstance(seeds, int) or isinstance(seeds, bool) or seeds < 1):
        raise ValueError(f"seeds must be a positive whole number, got {seeds!r}")
    if presets is not None and not kind.presets:
        raise ValueError(f"campaign {name} has fixed presets; --presets applies to "
                         f"{', '.join(n for n, k in CAMPAIGNS.items() if k.presets)}")
    chosen = tuple(dict.fromkeys(presets)) if presets else kind.presets
    unknown = [p for p in chosen if p not in PRESET_NAMES]
    if unknown:
        raise ValueError(f"unknown preset(s) {', '.join(unknown)}: use {', '.join(PRESET_NAMES)}")
    options: dict[str, Any] = {"catches": catches}
    if seeds is not None:
        options["seeds"] = seeds
    if kind.presets:
        options["presets"] = list(chosen)
    return CampaignSpec(name, options, tuple(_configs(name, catches, seeds or 0, chosen)))


def check_spec(spec: CampaignSpec) -> None:
    """Refuse, before anything runs, a run the robot cannot do (RunConfigError, a ValueError)."""
    from juggling_studio.sim.runs import check_config
    from juggling_studio.sim.scene import load_scene

    balls = load_scene().n_balls
    for config in spec.configs:
        check_config(config, balls)


def _configs(name: str, catches: int, seeds: int, presets: tuple[str, ...]) -> list[RunConfig]:
    if name == "table1":
        return [RunConfig("pattern", (p,), catches=catches, preset=pr) for pr in presets for p in table1_patterns()]
    if name == "collisions":
        return [RunConfig("pattern", (p,), catches=catches, preset=pr, ball_collisions=True)
                for pr in presets for p in table1_patterns()]
    if name == "transitions":
        return [RunConfig("between", pair, catches=catches, preset=pr) for pr in presets for pair in transition_pairs()]
    if name in ("ablations", "additions"):
        return [RunConfig("walk", (), catches=catches, preset=pr, seed=s, **WALK) for pr in presets for s in range(seeds)]
    if name == "robustness":
        from juggling_studio.evaluation.robustness import robustness_configs

        return robustness_configs(catches, seeds)
    if name in ("no-rollout", "no-premature-contact"):  # paper III-C: walks fail after 57 and 7 catches
        return [RunConfig("walk", (), catches=catches, preset=name, seed=s, **WALK) for s in range(seeds)]
    if name == "baseline":
        return [RunConfig("pattern", (p,), catches=catches, preset="baseline") for p in MUST_SHOW]
    runs = [RunConfig("pattern", (p,), catches=catches) for p in MUST_SHOW]  # must-show
    runs += [RunConfig("between", pair, catches=catches) for pair in BETWEEN]
    runs.append(RunConfig("walk", (), catches=10 * catches, seed=1, **WALK))
    return runs


def campaign_configs(name: str, catches: int = 1000, seeds: int | None = None) -> list[RunConfig]:
    """The runs of a named campaign with its default presets."""
    kind = CAMPAIGNS.get(name)
    return list(campaign_spec(name, catches, seeds if kind is None or kind.seeds else None).configs)


def drop_events(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The drops of a result as a list: `drop_events` (`drops` is their count), or `drops` in results
    written before that change."""
    events = result.get("drop_events")
    if events is None:
        events = result["drops"] if isinstance(result.get("drops"), list) else []
    return events


def outcome(result: dict[str, Any]) -> str:
    """How a run ended: completed, drop, planning failure (the planner found no plan: apart from a
    drop, as the paper's ablations count them) or stopped."""
    if result["completed"]:
        return "completed"
    drops = drop_events(result)
    if drops:
        return "planning failure" if str(drops[0]["reason"]).startswith("planning failed") else "drop"
    return "stopped"


def summary_row(config: RunConfig, r: RunResult | dict[str, Any]) -> dict[str, Any]:
    """One line of a campaign: what the report and the status table show of a run."""
    d = r.to_dict() if isinstance(r, RunResult) else r
    events = drop_events(d)
    drop = events[0] if events else None
    approach = d.get("extra", {}).get("approach_check", {})
    return {
        "label": config.label, "kind": config.kind, "patterns": list(config.patterns), "preset": config.preset,
        "seed": config.seed, "target": config.catches, "catches": d["catches"], "completed": d["completed"],
        "outcome": outcome(d),
        "drop": None if drop is None else f"beat {drop['beat']}: {drop['throw']}-throw to {drop['hand']}: "
                                          f"{drop['reason']}",
        "sim_seconds": d["sim_seconds"], "wall_seconds": round(d["wall_seconds"], 2),
        "realtime_factor": round(d["realtime_factor"], 2), "plan_ms_mean": round(d["planning_ms"]["mean"], 2),
        "repaired": approach.get("repaired"), "file": d.get("file", ""),
    }


def run_campaign(name: str, configs: list[RunConfig] | None = None,
                 progress: Callable[[int, int, str], None] | None = None,
                 should_stop: Callable[[], bool] | None = None, workers: int = 1) -> dict[str, Any]:
    """Execute a named campaign (default options) or an ad-hoc list of runs named `name` on local
    workers; answers the summary that is also written to `results/campaign-<name>.json`."""
    from juggling_studio.evaluation.engine import run_spec

    spec = campaign_spec(name) if configs is None else CampaignSpec(name, {}, tuple(configs))
    return run_spec(spec, workers=workers, should_stop=should_stop,
                    on_event=None if progress is None else _legacy_progress(progress, len(spec.configs)))


def _legacy_progress(progress: Callable[[int, int, str], None], total: int):
    done = [0]

    def on_event(kind: str, info: dict[str, Any]) -> None:
        if kind == "done":
            done[0] += 1
            progress(done[0] - 1, total, info.get("label", ""))

    return on_event
