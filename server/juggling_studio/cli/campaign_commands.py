"""CLI: `juggling-studio campaign NAME ...` (run, resume or watch a campaign) and `report`."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from typing import Any

from juggling_studio.cli import UsageError


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    from juggling_studio.evaluation.campaign import CAMPAIGNS

    names = "; ".join(f"{n}: {k.description}" for n, k in CAMPAIGNS.items())
    camp = commands.add_parser(
        "campaign", help="run (or resume, or watch) a named campaign of runs on a pool of workers",
        description="Runs a named list of runs on local worker processes or Ray. Each run's status is kept "
                    "in results/campaigns.sqlite under the studio home: the same command again resumes a stopped "
                    f"or killed campaign, keeping its finished runs. Campaigns: {names}.")
    camp.add_argument("name", help=", ".join(CAMPAIGNS))
    camp.add_argument("--catches", type=int, help="target per run (default 1000, robustness 300; must-show's walk: 10x)")
    camp.add_argument("--seeds", type=int, help="seeds of the walks (ablations 500, additions 100, no-rollout and "
                                                "no-premature-contact 10)")
    camp.add_argument("--presets", nargs="+", metavar="PRESET", help="only these presets (table1, transitions, "
                                                                     "ablations, additions)")
    camp.add_argument("--workers", type=int, help="parallel runs (default: the number of cores; Ray: its CPUs)")
    camp.add_argument("--executor", choices=("local", "ray"), default="local",
                      help="local worker processes (default) or Ray (pip install -e '.[ray]')")
    camp.add_argument("--address", help="a Ray cluster's address (default: start a Ray instance here)")
    camp.add_argument("--fresh", action="store_true", help="start the campaign again instead of resuming it")
    camp.add_argument("--status", action="store_true", help="show its progress and rows; run nothing")
    camp.add_argument("--json", action="store_true")
    camp.add_argument("--no-progress", action="store_true", help="no progress bar or lines")
    camp.set_defaults(func=_campaign)

    report = commands.add_parser("report", help="write docs/results.md and its figures from the saved campaigns",
                                 description="Tables and figures of section III from the ledger and the saved "
                                             "results (campaigns not run yet are shown as such).")
    report.add_argument("--out", help="folder for results.md and figures/ (default: the checkout's docs/)")
    report.set_defaults(func=_report)


def _spec(args: argparse.Namespace):
    from juggling_studio.evaluation.campaign import campaign_spec, check_spec

    try:
        spec = campaign_spec(args.name, args.catches, args.seeds, args.presets)
        check_spec(spec)
        return spec
    except ValueError as exc:
        raise UsageError(str(exc)) from exc


def _campaign(args: argparse.Namespace) -> int:
    spec = _spec(args)
    if args.status:
        return _status(spec, args.json)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers must be at least 1, got {args.workers}")
    if args.address and args.executor != "ray":
        raise UsageError("--address is the address of a Ray cluster: add --executor ray")
    from juggling_studio.evaluation.engine import open_campaign, run_spec
    from juggling_studio.evaluation.executors_ray import RayUnavailable
    from juggling_studio.evaluation.ledger import CampaignBusy

    stop = {"asked": False}

    def ask_stop(signum: int, _frame: Any) -> None:
        if stop["asked"]:
            raise KeyboardInterrupt
        stop["asked"] = True
        print(f"\nstopping ({signal.Signals(signum).name}): finished runs are kept; the same command resumes",
              file=sys.stderr, flush=True)

    old = {s: signal.signal(s, ask_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    campaign = open_campaign(spec, fresh=args.fresh)
    show = Progress(spec.name, campaign["total"], enabled=not args.no_progress)
    try:
        summary = run_spec(spec, args.executor, args.workers, args.address, campaign_id=campaign["id"],
                           on_event=show, should_stop=lambda: stop["asked"])
    except (CampaignBusy, RayUnavailable) as exc:
        raise UsageError(str(exc)) from exc
    finally:
        show.close()
        for s, handler in old.items():
            signal.signal(s, handler)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        _print_rows(summary["runs"])
        print(f"{summary['name']} ({summary['id']}): {summary['status']}, {len(summary['runs'])} of {summary['total']} "
              f"runs done, {summary['completed']} reached their target, {len(summary['failed'])} failed; "
              f"{summary['wall_seconds']:.0f} s of wall time; results/{summary['file']}")
        for f in summary["failed"]:
            print(f"  failed: {f['label']}: {f['error']}")
    if summary["status"] == "stopped":
        return 130 if stop["asked"] else 1
    return 1 if summary["failed"] else 0


def _print_rows(rows: list[dict[str, Any]]) -> None:
    for r in rows:
        label = r["label"] if r["kind"] != "walk" else f"walk seed {r['seed']}"
        print(f"{label:>18} {r['preset']:>20} {r['catches']:>7} / {r['target']:<7} "
              f"{'ok' if r['completed'] else r['drop']}")


def _status(spec, as_json: bool) -> int:
    from juggling_studio.evaluation.ledger import Ledger

    ledger = Ledger()
    same = [c for c in ledger.list(spec.name) if c["key"] == spec.key]
    if not same:
        others = ledger.list(spec.name)
        hint = "".join(f"\n  {c['id']}: options {json.dumps(c['options'])}, {c['status']}" for c in others)
        print(f"campaign {spec.name} with options {json.dumps(spec.options)} has not been started"
              + (f"; other runs of it:{hint}" if others else ""))
        return 0
    c = ledger.get(same[0]["id"])
    assert c is not None
    if as_json:
        print(json.dumps(c, indent=1))
        return 0
    counts = c["counts"]
    print(f"{c['name']} ({c['id']}): {c['status']}{' (driver alive: ' + c['owner'] + ')' if c['alive'] else ''}; "
          f"{counts['done']} of {c['total']} runs done, {counts['running']} running, {counts['failed']} failed, "
          f"{counts['pending']} pending; options {json.dumps(c['options'])}")
    for s in c["sessions"]:
        end = time.strftime("%H:%M:%S", time.localtime(s["finished"])) if s["finished"] else "now"
        print(f"  session {time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(s['started']))} - {end}: "
              f"{s['executor']} x {s['workers']}, commit {s['commit_id']}, {s['runs_done']} runs; {s['command']}")
    for r in c["runs"]:
        if r["status"] == "running":
            print(f"  running: {_label(r)} [{r['config']['preset']}] {r['catches']} / {r['config']['catches']}")
    _print_rows([r["row"] for r in c["runs"] if r["row"]])
    return 0


def _label(run: dict[str, Any]) -> str:
    from juggling_studio.sim.runs import RunConfig

    config = RunConfig.from_dict(run["config"])
    return config.label if config.kind != "walk" else f"walk seed {config.seed}"


class Progress:
    """The engine's events on the terminal: a tqdm bar on a tty, plain lines otherwise."""

    def __init__(self, name: str, total: int, enabled: bool = True) -> None:
        self.name, self.total, self.enabled = name, total, enabled
        self.tty = enabled and sys.stderr.isatty()
        self.bar = None
        self.done = 0
        self.flying: dict[str, list] = {}

    def __call__(self, kind: str, info: dict[str, Any]) -> None:
        if not self.enabled:
            return
        if kind == "start":
            c = info["campaign"]
            self.done = c["counts"]["done"]
            where = f" on {info['executor']} x {info['workers']}" if "workers" in info else ""
            self._line(f"{self.name} ({c['id']}): {self.done} of {self.total} runs done, {info['pending']} to run{where}")
            if self.tty and info["pending"]:
                from tqdm import tqdm

                self.bar = tqdm(total=self.total, initial=self.done, desc=self.name, unit="run", file=sys.stderr)
        elif kind == "warning":
            self._line(f"warning: {info['text']}")
        elif kind == "prepare":
            self._line(f"preparing the planners' warm-start libraries for {', '.join(info['presets'])}")
        elif kind == "submitted":
            self.flying[info["run_id"]] = [info["label"], 0]
        elif kind == "progress" and info["run_id"] in self.flying:
            self.flying[info["run_id"]][1] = info["catches"]
        elif kind == "done":
            self.flying.pop(info["run_id"], None)
            self.done += 1
            row = info["row"]
            what = (f"FAILED: {info['error']}" if row is None else
                    f"{row['catches']} / {row['target']} {'ok' if row['completed'] else row['drop']} "
                    f"({row['wall_seconds']:.0f} s)")
            label = info["label"] if row is None or row["kind"] != "walk" else f"walk seed {row['seed']}"
            preset = "" if row is None else f" [{row['preset']}]"
            self._line(f"[{self.done}/{self.total}] {label}{preset}: {what}")
            if self.bar is not None:
                self.bar.update(1)
        if self.bar is not None and kind in ("progress", "submitted", "done"):
            self.bar.set_postfix_str(", ".join(f"{lab} {n}" for lab, n in self.flying.values())[:80])

    def _line(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from juggling_studio.evaluation.report import default_out_dir, write_report

    out = Path(args.out) if args.out else default_out_dir()
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} is a file: give a folder")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot write to {out} ({exc.strerror}): give a writable folder with --out") from None
    for path in write_report(out):
        print(path)
    return 0
