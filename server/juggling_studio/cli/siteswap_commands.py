"""CLI commands of the siteswap core: check, patterns, transition, graph, and `bench siteswap`.

Each takes vanilla (`423`) and sync (`(4,4)`, `(6x,4)*`) patterns: `check` and `transition` tell them apart by
the text, `patterns` and `graph` take `--sync`. Each prints readable text, or JSON with `--json`. Bad input
raises UsageError (exit 2, message on stderr).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Callable
from itertools import combinations

from juggling_studio.cli import UsageError
from juggling_studio.siteswap import (
    TABLE_I,
    SiteswapError,
    analyze,
    analyze_sync,
    cached_state_graph,
    state_graph,
    throws_to_str,
    transition,
)
from juggling_studio.siteswap import limits
from juggling_studio.siteswap.sync import is_sync_text
from juggling_studio.siteswap.sync.either import (
    check_either,
    graph_either,
    patterns_either,
    transition_both_ways,
)
from juggling_studio.siteswap.sync.limits import MAX_SYNC_PERIOD

BENCH_PAIR = ("645", "933")
"""Two 5-ball Table I patterns whose loops share no state (the transition is one 7)."""


def _print_json(obj: object) -> None:
    print(json.dumps(obj, indent=2))


def _exclude_text(values: list[str] | None) -> str:
    """`--exclude` as one text (repeatable: `--exclude 1 --exclude 0` is "1,0"), read by either notation."""
    return ",".join(values or [])


def _guard(func: Callable[[argparse.Namespace], int]) -> Callable[[argparse.Namespace], int]:
    """Turn the core's explanations into usage errors (exit 2, stderr)."""

    def run(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except SiteswapError as exc:
            raise UsageError(str(exc)) from None

    return run


def _robot_fields(pattern: str | None, sync: bool = False) -> dict:
    """What the robot makes of a valid pattern (the simulation's own check, as `run` applies it)."""
    from juggling_studio.sim.runs import robot_fields

    if sync:
        return robot_fields(analyze_sync(pattern) if pattern is not None else None)
    return robot_fields(analyze(pattern) if pattern is not None else None)


def _throws_text(throws: list, sync: bool) -> str:
    """Throws as a juggler writes them: `4 5 3`, or throw pairs run together, `(4x,6)(2,4x)`."""
    return "".join(throws) if sync else " ".join(map(str, throws))


def _cmd_check(args: argparse.Namespace) -> int:
    sync = is_sync_text(args.pattern)
    result = check_either(args.pattern)
    result.update(_robot_fields(result["pattern"] if result["valid"] else None, sync))
    if args.json:
        _print_json(result)
    if not result["valid"]:
        raise UsageError(result["error"])
    if not args.json:
        kind = "ground" if result["ground"] else "excited"
        prime = "prime" if result["prime"] else "not prime"
        entry, exit_ = (
            "not computed (state graph above the size limit)"
            if throws is None
            else (_throws_text(throws, True) if sync else throws_to_str(throws)) or "none needed"
            for throws in (result["entry"], result["exit"])
        )
        period = f"period {result['period']}" + (" throw pairs" if sync else "")
        print(f"{result['pattern']}: valid{', sync' if sync else ''}, {result['balls']} balls, {period}, "
              f"highest throw {result['max_throw']}, {kind}, {prime}, canonical {result['canonical']}")
        print(f"states{' (left|right)' if sync else ''}: {' '.join(result['states'])}")
        print(f"entry from the ground state: {entry}; exit to it: {exit_}")
        print("the robot juggles it" if result["robot_juggles"] else f"the robot cannot: {result['robot_problem']}")
    return 0


def _cmd_patterns(args: argparse.Namespace) -> int:
    found = patterns_either(args.balls, args.max_height, args.max_period, _exclude_text(args.exclude), args.sync,
                            prime=args.prime, ground=args.ground, excited=args.excited)
    extra = {"sync": True} if args.sync else {}
    rows = [{"pattern": p, **extra, **_robot_fields(p, args.sync)} for p in found]
    if args.robot:
        rows = [r for r in rows if r["robot_juggles"]]
    if args.json:
        _print_json(rows)
        return 0
    width = max((len(r["pattern"]) for r in rows), default=0) + 1
    for r in rows:
        why = r["robot_problem"] or ""
        print(r["pattern"] if r["robot_juggles"]
              else f"{r['pattern']:<{max(width, 10)}} robot cannot: {why.removeprefix(r['pattern'] + ' ')}")
    return 0


def _cmd_transition(args: argparse.Namespace) -> int:
    both = transition_both_ways(args.source, args.target, args.max_height, _exclude_text(args.exclude))
    if args.json:
        _print_json(both)
        return 0
    sync = both.get("sync", False)
    back_states = both["back_states"]
    legs = ((both["from"], both["to"], both["throws"], both["from_state"], both["to_state"]),
            (both["to"], both["from"], both["back"], back_states[0], back_states[-1]))
    for source, target, throws, first, last in legs:
        text = _throws_text(throws, sync) or "none (the loops share a state)"
        print(f"{source} -> {target}: {text}  [{first} -> {last}]")
    return 0


def _cmd_graph(args: argparse.Namespace) -> int:
    graph = graph_either(args.balls, args.max_height, _exclude_text(args.exclude), args.sync)
    if args.json:
        _print_json(graph)
        return 0
    kind = "sync states (left|right)" if args.sync else "states"
    moves = "throw pairs" if args.sync else "throws"
    print(f"{len(graph['nodes'])} {kind}, {len(graph['edges'])} {moves} "
          f"({args.balls} balls, max height {args.max_height})")
    for edge in graph["edges"]:
        also = [t for t in edge.get("throws", []) if t != edge["throw"]]
        print(f"{edge['from']} --{edge['throw']}--> {edge['to']}" + (f"  (also {' '.join(also)})" if also else ""))
    return 0


def _median_seconds(func: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _cmd_bench(args: argparse.Namespace) -> int:
    if not 1 <= args.repeat <= 100_000:
        raise UsageError("--repeat must be between 1 and 100000")
    graph_s = _median_seconds(lambda: state_graph(5, 9), args.repeat)
    cached_state_graph.cache_clear()
    start = time.perf_counter()
    transition(*BENCH_PAIR)
    cold_s = time.perf_counter() - start
    warm_s = _median_seconds(lambda: transition(*BENCH_PAIR), args.repeat)
    start = time.perf_counter()
    pairs = [pair for pats in TABLE_I.values() for pair in combinations(pats, 2)]
    nontrivial = sum(bool(transition(a, b).throws) for a, b in pairs)
    all_pairs_s = time.perf_counter() - start
    result = {
        "repeat": args.repeat,
        "graph_5_balls_height_9_median_ms": graph_s * 1e3,
        "transition_pair": list(BENCH_PAIR),
        "transition_first_call_ms": cold_s * 1e3,
        "transition_median_ms": warm_s * 1e3,
        "table_i_pairs": len(pairs),
        "table_i_nontrivial_pairs": nontrivial,
        "table_i_all_pairs_s": all_pairs_s,
    }
    if args.json:
        _print_json(result)
        return 0
    print(f"state graph, 5 balls, max height 9 (126 states): median {graph_s * 1e3:.3f} ms over {args.repeat} builds")
    print(f"transition {BENCH_PAIR[0]} -> {BENCH_PAIR[1]}: first call {cold_s * 1e3:.3f} ms (builds the graph), "
          f"median {warm_s * 1e3:.3f} ms over {args.repeat}")
    print(f"all {len(pairs)} same-ball Table I pairs: {nontrivial} non-trivial, {all_pairs_s * 1e3:.1f} ms in total")
    return 0


def _add_exclude(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--exclude", action="append", metavar="THROWS",
                        help="throws not to use, e.g. 1 or 0,1 (repeatable); in sync 2 or 4x (crossing only)")


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    """Add check, patterns, transition, graph and the bench target `siteswap`."""
    p = commands.add_parser("check", help="validate a siteswap (vanilla or sync) and show its properties")
    p.add_argument("pattern", help="throws 0-9 and a-z (10-35), e.g. 423, or sync throw pairs (left,right), "
                   "e.g. '(4,4)' or '(6x,4)*' (quote them for the shell)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_check)

    p = commands.add_parser(
        "patterns",
        help="list siteswaps, one per rotation, each with whether the robot juggles it",
        description=f"Limits: max height <= {limits.MAX_HEIGHT}, max period <= {limits.MAX_PERIOD} "
        f"({MAX_SYNC_PERIOD} throw pairs with --sync), at most {limits.MAX_PATTERNS} patterns and "
        f"{limits.MAX_SEARCH_STEPS} search steps.",
    )
    p.add_argument("--sync", action="store_true",
                   help="synchronous patterns ((4,4), (6x,4)*): periods count throw pairs, odd heights are skipped")
    p.add_argument("--balls", required=True, help="a count, a range like 3-9, or a list like 3,5")
    p.add_argument("--max-height", type=int, default=9)
    p.add_argument("--max-period", type=int, default=3)
    _add_exclude(p)
    p.add_argument("--prime", action="store_true", help="only patterns whose loop visits no state twice")
    p.add_argument("--robot", action="store_true",
                   help="only patterns the robot juggles (no 1-throws, throws up to 9; sync: up to 8)")
    kind = p.add_mutually_exclusive_group()
    kind.add_argument("--ground", action="store_true", help="only patterns through the ground state")
    kind.add_argument("--excited", action="store_true", help="only patterns not through the ground state")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_guard(_cmd_patterns))

    p = commands.add_parser(
        "transition",
        help="shortest throws from one pattern (or [state]) to another, and back",
        description=f"Endpoints are patterns (423) or states in brackets ([11010]), or both sync: patterns "
        f"('(4,4)') or sync states ('[1100|1100]'); vanilla to sync is not supported yet. "
        f"Limit: state graphs of at most {limits.MAX_GRAPH_NODES} states.",
    )
    p.add_argument("source", metavar="FROM")
    p.add_argument("target", metavar="TO")
    p.add_argument("--max-height", type=int, default=None,
                   help="highest throw (default 9, 8 in sync, or the highest throw of the patterns)")
    _add_exclude(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_guard(_cmd_transition))

    p = commands.add_parser(
        "graph",
        help="the state graph for a number of balls and a max height",
        description=f"Limit: at most {limits.MAX_GRAPH_NODES} states (C(max height, balls)).",
    )
    p.add_argument("--balls", type=int, required=True)
    p.add_argument("--max-height", type=int, required=True)
    p.add_argument("--sync", action="store_true", help="the sync state graph: states left|right, throw pairs")
    _add_exclude(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_guard(_cmd_graph))

    p = bench.add_parser("siteswap", help="time the state graph and transitions")
    p.add_argument("--repeat", type=int, default=1000)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_guard(_cmd_bench))
