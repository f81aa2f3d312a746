"""CLI: `juggling-studio limits ...`: which patterns and between runs stay feasible within the WAM's torque
and speed limits (the `full+limits` planner), which triple fails, and the peak torque per joint
(evaluation/limits_feasibility.py)."""

from __future__ import annotations

import argparse
import json

from juggling_studio.cli import UsageError


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    c = commands.add_parser(
        "limits", help="which patterns and transitions stay within the WAM's torque and speed limits",
        description="Each arm's full+limits planner solves every (prev, incoming, next) throw triple of the "
                    "patterns and between runs from the nominal takeoff state (its warm-start library, built "
                    "resumably: a stopped run continues where it was); a pattern is feasible when every triple "
                    "solves, and its solved plans give the peak torque per joint and the motor that binds.")
    c.add_argument("patterns", nargs="*", help="vanilla siteswap patterns, e.g. 3 423")
    c.add_argument("--between", nargs=2, action="append", default=[], metavar=("A", "B"),
                   help="a between run, back and forth between A and B (the sim's own throws); repeatable")
    c.add_argument("--table1", action="store_true",
                   help="every Table I pattern (the table1 campaign's 96) and the must-show between runs")
    c.add_argument("--side", choices=("both", "right", "left"), default="both",
                   help="the arms to solve with (default both: they are not mirror images)")
    c.add_argument("--json", action="store_true", help="print the whole answer, with every triple's load, as JSON")
    c.set_defaults(func=_limits)


def _subjects(args: argparse.Namespace) -> list:
    from juggling_studio.evaluation.limits_feasibility import between_subject, pattern_subject
    from juggling_studio.siteswap.errors import SiteswapError

    patterns, pairs = list(args.patterns), [tuple(p) for p in args.between]
    if args.table1:
        from juggling_studio.evaluation.campaign import BETWEEN, table1_patterns

        patterns += [p for p in table1_patterns() if p not in patterns]
        pairs += [p for p in BETWEEN if p not in pairs]
    if not patterns and not pairs:
        raise UsageError("give patterns (e.g. `juggling-studio limits 3 423`), --between A B, or --table1")
    for text in patterns + [t for p in pairs for t in p]:
        if "(" in text or "[" in text:
            raise UsageError(f"{text!r}: only vanilla siteswaps (the limits planner's triples are the vanilla ones)")
    out = []
    try:
        for text in patterns:
            out.append(pattern_subject(text))
        for a, b in pairs:
            out.append(between_subject(a, b))
    except SiteswapError as exc:
        raise UsageError(str(exc)) from None
    return out


def _limits(args: argparse.Namespace) -> int:
    from juggling_studio.cli.progress import progress_bar
    from juggling_studio.evaluation.limits_feasibility import SIDES, measure
    from juggling_studio.evaluation.provenance import code_commit, command_line

    provenance = {"commit": code_commit(), "command": command_line()}   # the code it starts on
    subjects = _subjects(args)
    sides = SIDES if args.side == "both" else (args.side,)
    try:
        answer = measure(subjects, sides, lambda total, desc: progress_bar(total, desc, "triple", mininterval=1.0))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    answer |= provenance
    if args.json:
        print(json.dumps(answer, indent=1))
    else:
        print(table(answer))
    return 0


def _triple(t) -> str:
    return "(" + ",".join(map(str, t)) + ")"


def table(answer: dict) -> str:
    """The answer as a readable table: a row per pattern or between run."""
    box = answer["limits"]["joint_torque_box_nm"]
    lines = [f"preset {answer['preset']}, arms: {', '.join(answer['sides'])}; peak |torque| per joint (Nm) of "
             f"the plans of a feasible hand assignment, against one joint's limit {' / '.join(f'{b:.1f}' for b in box)} Nm",
             f"{'pattern':>14} {'verdict':>9} {'J1':>6} {'J2':>6} {'J3':>6} {'J4':>6}  largest motor usage: torque, speed (motor usage arm(triple)) "
             "| failing triples (arm: triple status)"]
    for r in answer["subjects"]:
        peaks = r["peak_torque"] or [None] * 4
        cells = " ".join(f"{'-' if p is None else f'{p:.1f}':>6}" for p in peaks)
        binds = "; ".join(f"{w} {b['motor']} {b['usage']:.2f} {b['side'][0].upper()}{_triple(b['triple'])}"
                          for w, b in r["binding"].items()) if r["binding"] else "-"
        fails = "; ".join(f"{f['side']}: {_triple(f['triple'])} {f['status']}" for f in r["failing"][:4])
        more = f" (+{len(r['failing']) - 4} more)" if len(r["failing"]) > 4 else ""
        lines.append(f"{r['name']:>14} {r['verdict']:>9} {cells}  {binds}" + (f" | {fails}{more}" if fails else ""))
    pats = [r for r in answer["subjects"] if r["kind"] == "pattern"]
    if pats:
        ok = [r["name"] for r in pats if r["verdict"] == "feasible"]
        one = [r["name"] for r in pats if r["verdict"] == "one phase"]
        lines.append(f"patterns feasible: {len(ok)} of {len(pats)} {' '.join(ok)}"
                     + (f"; in one phase only: {' '.join(one)}" if one else ""))
    for side, triples in answer["triples"].items():
        solved = sum("status" not in v for v in triples.values())
        lines.append(f"{side} arm: {solved} of {len(triples)} triples solve within the limits")
    lines.append(f"commit {answer['commit']}: {answer['command']}")
    return "\n".join(lines)
