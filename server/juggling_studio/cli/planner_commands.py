"""CLI of the catch-and-throw planner: `plan` (one cycle) and `bench planner` (every throw triple)."""

from __future__ import annotations

import argparse
import json

from juggling_studio.cli import UsageError


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    """Add `plan` and the `bench planner` target."""
    from juggling_studio.planner.constraints import PRESETS

    p = commands.add_parser("plan", help="plan one hand cycle (takeoff to takeoff) and print its constraints")
    p.add_argument("--prev", type=_throw_arg, required=True, help="the throw just done (0, 2..9; with --sync 4x too)")
    p.add_argument("--incoming", type=_throw_arg, required=True, help="the throw caught in this cycle (0: none)")
    p.add_argument("--next", type=_throw_arg, required=True, help="the throw closing this cycle (0, 2..9)")
    p.add_argument("--sync", action="store_true", help="a cycle of a sync pattern (both hands throw at once; "
                                                       "crossing evens 2x-8x)")
    p.add_argument("--side", choices=("left", "right"), default="right")
    p.add_argument("--preset", choices=sorted(PRESETS), default="full")
    p.add_argument("--disable", action="append", default=[], metavar="NAME", help="switch a constraint off")
    p.add_argument("--json", action="store_true", help="print the whole plan as JSON")
    p.set_defaults(func=_plan)

    b = bench.add_parser("planner", help="solve every (prev, incoming, next) throw triple; print time and success")
    b.add_argument("--preset", choices=sorted(PRESETS), default="full")
    b.add_argument("--side", choices=("left", "right"), default="right")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--sync", action="store_true",
                   help="the triples of sync patterns (throws 0, 2, 4, 6, 8, 2x, 4x, 6x, 8x) instead")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=_bench)


def _throw_arg(text: str):
    from juggling_studio.siteswap.throws import parse_robot_throw

    try:
        return parse_robot_throw(text.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a throw: give 0, 2..9 or a crossing even 2x, 4x, 6x, 8x") from None


def _triple(args) -> tuple:
    from juggling_studio.planner.bench import scenario_table

    key = (args.prev, args.incoming, args.next)
    table, _ = scenario_table(args.side, args.sync)
    if args.sync and key not in table:
        raise UsageError(
            f"(prev {args.prev}, incoming {args.incoming}, next {args.next}) does not occur in sync siteswaps with "
            "throws 0, 2, 4, 6, 8, 2x, 4x, 6x, 8x: run `juggling-studio bench planner --sync` for the list")
    if key not in table:
        raise UsageError(
            f"(prev {args.prev}, incoming {args.incoming}, next {args.next}) does not occur in vanilla siteswaps "
            "with throws 0, 2..9 (e.g. an incoming 2 needs prev 2, no catch means next 0, an N-throw is never "
            "followed by an N-2 from the same hand): run `juggling-studio bench planner` for the list")
    return key, table[key]


def _plan(args: argparse.Namespace) -> int:
    from juggling_studio.planner import CycleRequest, PlanningError
    from juggling_studio.planner.bench import scenario_table
    from juggling_studio.planner.hand import from_robot
    from juggling_studio.planner.solver import default_planner

    from juggling_studio.planner.constraints import constraint_names

    try:
        constraint_names(args.preset, frozenset(args.disable))   # before the seconds of start-up
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    key, sc = _triple(args)
    planner = default_planner(args.side)
    hands = {s: from_robot(s) for s in ("left", "right")}
    inc, others = scenario_table(args.side, args.sync)[1](sc, hands, args.side)
    q0, qd0, qdd0 = planner.nominal_start(args.prev)
    try:
        plan = planner.plan(CycleRequest(args.side, q0, qd0, qdd0, args.prev, args.next, inc, others,
                                         preset=args.preset, disabled=frozenset(args.disable),
                                         incoming_throw=args.incoming or None))
    except PlanningError as exc:
        raise UsageError(str(exc)) from None
    if args.json:
        print(json.dumps(plan.to_dict()))
        return 0 if plan.success else 1
    print(f"{args.side} hand, prev {args.prev}, incoming {args.incoming}, next {args.next}, preset {args.preset}")
    print(f"success {plan.success} ({plan.status}), {plan.iterations} iterations, {plan.solve_ms:.1f} ms, "
          f"cost {plan.cost:.1f}, max violation {plan.max_violation:.2e}, warm start {plan.warm_start}")
    print(f"hand leaves at {plan.xd[-1].round(3).tolist()} m/s")
    print(f"{'constraint':22s} {'eq':7s} {'on':3s} {'steps':>9s} {'min margin':>11s} units")
    for r in plan.constraints:
        steps = f"{r.steps[0]}-{r.steps[-1]}" if len(r.steps) > 1 else str(r.steps[0])
        print(f"{r.name:22s} {r.label:7s} {'yes' if r.enforced else 'no':3s} {steps:>9s} {min(r.margins):11.4g} {r.units}")
    return 0 if plan.success else 1


def _bench(args: argparse.Namespace) -> int:
    from juggling_studio.cli.progress import progress_bar
    from juggling_studio.planner import bench

    def bar(total: int, desc: str):
        return progress_bar(total, desc, "cycle", mininterval=1.0)

    result = bench.run(args.preset, args.side, seed=args.seed, progress_factory=bar, sync=args.sync)
    d = result.to_dict()
    if args.json:
        print(json.dumps(d, indent=1))
        return 0
    print(f"preset {d['preset']}, {d['side']} hand, one core" + (", sync triples" if d["sync"] else ""))
    print(f"combos         {d['combos']}")
    print(f"success_rate   {d['success_rate']:.4f}")
    print(f"max_violation  {d['max_violation']:.2e}")
    print(f"median_ms      {d['median_ms']:.2f}   (solver calls: SQP, IPOPT where it falls back; median {d['median_iterations']:.0f} iterations)")
    print(f"p95_ms         {d['p95_ms']:.2f}")
    print(f"max_ms         {d['max_ms']:.2f}")
    print(f"cpu_ms         {d['median_cpu_ms']:.2f}   (median CPU time of the solver calls)")
    print(f"eval_ms        {d['median_eval_ms']:.2f}   (median, IPOPT's compiled evaluations inside it; 0 where the SQP solved)")
    print(f"overhead_ms    {d['median_overhead_ms']:.2f}   (median, bounds + parameters + evaluation in Python)")
    print(f"library        built in {d['library_build_s']:.1f} s (0 when cached)")
    for f in d["failures"][:20]:
        print(f"failed {f['combo']}: {f['status']} (violation {f['violation']:.2e})")
    return 0
