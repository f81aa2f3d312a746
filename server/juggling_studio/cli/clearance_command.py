"""CLI: `juggling-studio clearance ...`: the closest approach of every pair of planned ball arcs of a pattern,
a walk segment or all of Table I, before and after the ball-ball avoidance (sim/clearance_report.py)."""

from __future__ import annotations

import argparse
import json

from juggling_studio.cli import UsageError


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    c = commands.add_parser(
        "clearance", help="closest approach of every pair of planned ball arcs, before/after the avoidance",
        description="The arcs a run plans (its start, entry and loop, or a walk), placed at the nominal switch "
                    "points (before) and by the ball-ball avoidance of the full+avoid preset (after); every "
                    "pair of arcs in flight together, checked exactly over their common flight time.")
    c.add_argument("patterns", nargs="*", help="a siteswap pattern, e.g. 423")
    c.add_argument("--walk", action="store_true", help="a seeded random walk (with --balls, --max-height, --seed)")
    c.add_argument("--balls", type=int, help="balls of a --walk")
    c.add_argument("--max-height", type=int, default=9, help="highest throw (default 9)")
    c.add_argument("--seed", type=int, default=0, help="the walk's seed (as `run --walk --seed`)")
    c.add_argument("--from", dest="first", type=int, metavar="BEAT",
                   help="first beat of the segment (default: 24 for a pattern, past its entry; 0 for a walk)")
    c.add_argument("--beats", type=int, help="beats in the segment (default: two periods, at least 24; a walk 200)")
    c.add_argument("--table1", action="store_true", help="every Table I pattern (the table1 campaign's 96)")
    c.add_argument("--pairs", type=int, default=5, help="closest pairs to list (default 5)")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=_clearance)


def _configs(args: argparse.Namespace) -> list:
    from juggling_studio.sim.runs import RunConfig

    if args.table1:
        if args.patterns or args.walk:
            raise UsageError("--table1 takes no patterns and no --walk")
        from juggling_studio.evaluation.campaign import table1_patterns

        return [RunConfig("pattern", (p,), max_height=args.max_height) for p in table1_patterns()]
    if args.walk:
        if args.patterns:
            raise UsageError("--walk takes --balls, not patterns (e.g. clearance --walk --balls 5 --seed 1)")
        return [RunConfig("walk", (), balls=args.balls, max_height=args.max_height, seed=args.seed)]
    if len(args.patterns) != 1:
        raise UsageError("give one pattern (e.g. `juggling-studio clearance 423`), --walk or --table1")
    return [RunConfig("pattern", tuple(args.patterns), max_height=args.max_height)]


def _clearance(args: argparse.Namespace) -> int:
    from juggling_studio.sim.clearance_report import report
    from juggling_studio.sim.runs import RunConfigError

    for name in ("first", "beats"):
        v = getattr(args, name)
        if v is not None and (v < 0 or (name == "beats" and v < 1)):
            raise UsageError(f"--{'from' if name == 'first' else name} must be {'>= 0' if name == 'first' else '>= 1'}")
    if args.pairs < 0:
        raise UsageError("--pairs must be >= 0")
    try:
        rows = [report(c, args.first, args.beats) for c in _configs(args)]
    except RunConfigError as exc:
        raise UsageError(str(exc)) from exc
    for r in rows:
        for side in ("before", "after"):
            r[side]["closest"] = r[side]["closest"][:args.pairs]
    if args.json:
        print(json.dumps(rows if args.table1 else rows[0], indent=1))
        return 0
    if args.table1:
        _print_table(rows)
    else:
        _print_one(rows[0])
    return 0


def _print_one(r: dict) -> None:
    print(f"{r['label']}: beats {r['beats'][0]}-{r['beats'][1]}, every pair of planned arcs in flight together "
          f"(ball {r['ball_diameter_mm']:.0f} mm across; the avoidance keeps {r['clearance_mm']:.0f} mm)")
    print(f"{'':8} {'pairs':>6} {'closest':>10} {'< 1 ball':>9} {'< target':>9}")
    for side in ("before", "after"):
        s = r[side]
        closest = "-" if s["closest_mm"] is None else f"{s['closest_mm']:.1f} mm"
        print(f"{side:8} {s['pairs']:>6} {closest:>10} {s['below_diameter']:>9} {s['below_clearance']:>9}")
    for side in ("before", "after"):
        for p in r[side]["closest"]:
            (a, b), (ta, tb), (ha, hb) = p["beats"], p["throws"], p["hands"]
            print(f"  {side}: the {ta} of beat {a} ({ha}) and the {tb} of beat {b} ({hb}): {p['distance_mm']:.1f} mm "
                  f"at t = {p['time_s']:.3f} s, at {p['point_m']}")


def _print_table(rows: list[dict]) -> None:
    print(f"{'pattern':>8} {'before (mm)':>12} {'after (mm)':>11}")
    for r in rows:
        b, a = r["before"]["closest_mm"], r["after"]["closest_mm"]
        print(f"{r['label']:>8} {'-' if b is None else f'{b:.1f}':>12} {'-' if a is None else f'{a:.1f}':>11}")
    n = len(rows)
    for side in ("before", "after"):
        keep = sum(r[side]["below_diameter"] == 0 for r in rows)
        target = sum(r[side]["below_clearance"] == 0 for r in rows)
        print(f"{side}: {keep} of {n} patterns keep one ball diameter between every two balls in flight, "
              f"{target} of {n} keep {rows[0]['clearance_mm']:.0f} mm")
