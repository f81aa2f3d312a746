"""`juggling-studio report`: docs/results.md and its figures, made from the ledger and the saved results.

Every number in the report is read from a campaign's ledger rows (or the result files they name);
the paper's numbers it compares with are quoted from its text (PAPER). A campaign not in the
ledger is shown as "not run yet". For each configuration the report takes the run with the
highest target of catches (the newest of those), so a short trial and a full campaign never mix.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from juggling_studio.evaluation.campaign import CAMPAIGNS, table1_patterns, transition_pairs
from juggling_studio.evaluation.ledger import DONE, Ledger
from juggling_studio.evaluation.provenance import REPO_DIR, code_commit
from juggling_studio.evaluation.stats import summarize
from juggling_studio.sim.runs import WORLD_DEFAULTS

# The paper's numbers (section III), quoted, with where they stand.
PAPER = {
    "table1_entries": 98, "baseline_stable": 10, "stable_catches": 1000, "transition_pairs": 203,
    "ablations": {"no-rollout": 57, "no-premature-contact": 7}, "ablation_seeds": 500,
}
PRESET_TEXT = {
    "full": "every constraint, with the approach repair",
    "baseline": "[1] plus this project's (4') and (7')",
    "baseline-paper": "[1] exactly: (2)-(6), (8)",
    "no-rollout": "full without roll-out (12)",
    "no-premature-contact": "full without (9)-(11)",
    "no-takeoff-axis": "full without (4')",
    "no-touchdown-axis": "full without (7')",
    "no-repair": "full without the approach repair",
}
NOT_RUN = "not run yet"


@dataclass
class Evidence:
    """The best row per configuration of one campaign name, and the campaigns they came from."""

    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    campaigns: dict[str, dict[str, Any]] = field(default_factory=dict)

    def get(self, **config: Any) -> dict[str, Any] | None:
        return self.rows.get(_key(config))

    def of_preset(self, preset: str) -> list[dict[str, Any]]:
        return [r for r in self.rows.values() if r["preset"] == preset]


def _key(config: dict[str, Any]) -> str:
    """A configuration without its target: the thing a table has one cell for."""
    fields = ("kind", "patterns", "balls", "max_height", "preset", "seed", *CELL_DEFAULTS)
    return json.dumps([list(config[f]) if f == "patterns" else config.get(f, CELL_DEFAULTS.get(f)) for f in fields])


CELL_DEFAULTS = {**WORLD_DEFAULTS, "ball_collisions": False}   # options a cell has unless it says otherwise


def gather(ledger: Ledger, name: str) -> Evidence:
    ev = Evidence()
    for c in ledger.list(name, limit=1000):
        full = ledger.get(c["id"])
        assert full is not None
        for run in full["runs"]:
            row = run["row"]
            if run["status"] != DONE or row is None:
                continue
            key = _key({**run["config"], "patterns": run["config"]["patterns"]})
            old = ev.rows.get(key)
            if old is None or (row["target"], run["finished"]) > (old["target"], old["_finished"]):
                ev.rows[key] = {**row, "config": run["config"], "_finished": run["finished"], "_campaign": c["id"]}
    used = {r["_campaign"] for r in ev.rows.values()}
    for c in ledger.list(name, limit=1000):
        if c["id"] in used:
            ev.campaigns[c["id"]] = c
    return ev


def provenance(ev: Evidence) -> str:
    """Which commands and commits the rows of a section came from, with wall time and workers."""
    if not ev.campaigns:
        return ""
    lines = []
    for c in ev.campaigns.values():
        n = sum(1 for r in ev.rows.values() if r["_campaign"] == c["id"])
        sessions = "; ".join(f"`{s['command']}` at commit {s['commit_id']}, {s['executor']} x {s['workers']}, "
                             f"{(s['finished'] or time.time()) - s['started']:.0f} s"
                             for s in c["sessions"])
        lines.append(f"- campaign {c['id']} ({c['status']}, {n} rows used): {sessions}")
    commits: dict[str, int] = {}
    for r in ev.rows.values():
        commits[r.get("commit", "unknown")] = commits.get(r.get("commit", "unknown"), 0) + 1
    lines.append("- the rows ran on commit " + ", ".join(f"{c} ({n} rows)" for c, n in sorted(commits.items())))
    return "Source:\n\n" + "\n".join(lines) + "\n"


def _mark(row: dict[str, Any] | None) -> str:
    if row is None:
        return NOT_RUN
    if row["completed"]:
        return f"yes ({row['catches']})"
    why = "planning failed" if row["outcome"] == "planning failure" else (row["drop"] or row["outcome"]).split(": ")[-1]
    return f"no: {row['catches']} ({why})"


def table1_section(ev: Evidence, presets: tuple[str, ...]) -> str:
    pats = table1_patterns()
    from juggling_studio.siteswap.notation import Siteswap

    out = ["## Table I (paper III-B)\n",
           f"The paper: all {PAPER['table1_entries']} entries juggle {PAPER['stable_catches']} consecutive catches "
           f"with its full set; {PAPER['baseline_stable']} of them with the baseline [1] (which ten is lost in the "
           "text extraction, so the baseline columns are compared by count only). Here: the 95 extracted entries "
           "plus `60`. A cell: reached the target (catches) or dropped after n catches (why).\n"]
    totals = []
    for p in presets:
        rows = [ev.get(kind="pattern", patterns=[x], balls=None, max_height=9, preset=p, seed=0) for x in pats]
        have = [r for r in rows if r]
        totals.append(f"- `{p}` ({PRESET_TEXT.get(p, p)}): " + (
            f"{sum(r['completed'] for r in have)} of {len(have)} run reach their target "
            f"({', '.join(sorted({str(r['target']) for r in have}))} catches)" + (
                f"; {len(pats) - len(have)} {NOT_RUN}" if len(have) < len(pats) else "") if have else NOT_RUN))
    out.append("\n".join(totals) + "\n")
    if not ev.rows:
        return "\n".join(out) + f"\nEvery cell: {NOT_RUN} (`juggling-studio campaign table1`).\n"
    base = {p: ev.get(kind="pattern", patterns=[p], balls=None, max_height=9, preset="baseline", seed=0) for p in pats}
    paper = {p: ev.get(kind="pattern", patterns=[p], balls=None, max_height=9, preset="baseline-paper", seed=0)
             for p in pats}
    both = [p for p in pats if base[p] and paper[p]]
    if both:
        gain = [p for p in both if base[p]["completed"] and not paper[p]["completed"]]
        loss = [p for p in both if paper[p]["completed"] and not base[p]["completed"]]
        out.append(f"`baseline` and `baseline-paper` differ only in (4') takeoff-axis and (7') touchdown-axis; of "
                   f"the {len(both)} patterns run with both, {len(gain)} hold only with them"
                   f"{': ' + ', '.join(gain) if gain else ''}, {len(loss)} only without them"
                   f"{': ' + ', '.join(loss) if loss else ''}.\n")
    head = "| pattern | balls | " + " | ".join(f"`{p}`" for p in presets) + " | differs from the paper |"
    out += [head, "|" + " --- |" * (len(presets) + 3)]
    for x in pats:
        rows = {p: ev.get(kind="pattern", patterns=[x], balls=None, max_height=9, preset=p, seed=0) for p in presets}
        diff = []
        full = rows.get("full")
        if full is not None and not full["completed"]:
            diff.append(f"paper: stable with full; here dropped after {full['catches']}")
        if full is not None and full["target"] < PAPER["stable_catches"]:
            diff.append(f"target {full['target']}, the paper's {PAPER['stable_catches']}")
        if x in ("60",):
            diff.append("not in the extracted table (the paper lists 98)")
        out.append(f"| {x} | {Siteswap.parse(x).balls} | " + " | ".join(_mark(rows[p]) for p in presets)
                   + f" | {'; '.join(diff)} |")
    return "\n".join(out) + "\n\n" + provenance(ev)


def collisions_section(ev: Evidence) -> str:
    """Table I with ball-ball contacts on (issue 12): `full` (before) against `full+avoid` (after the
    placement of throws, planner/avoidance.py), per pattern."""
    from juggling_studio.siteswap.notation import Siteswap

    pats, presets = table1_patterns(), CAMPAIGNS["collisions"].presets
    out = ["## Balls that collide (issue 12)\n",
           "Table I with ball-ball contacts on (the paper's simulation has none): `full` plans as if balls passed "
           "through each other; `full+avoid` first places every throw's takeoff and touchdown so that each pair of "
           "planned arcs keeps a clearance (docs/planner.md). A cell: reached the target (catches) or dropped after "
           "n catches (why).\n"]
    cells = {(x, p): ev.get(kind="pattern", patterns=[x], balls=None, max_height=9, preset=p, seed=0,
                             ball_collisions=True) for x in pats for p in presets}
    totals = []
    for p in presets:
        have = [cells[x, p] for x in pats if cells[x, p]]
        totals.append(f"- `{p}`: " + (f"{sum(r['completed'] for r in have)} of {len(have)} run reach their target"
                                      + (f"; {len(pats) - len(have)} {NOT_RUN}" if len(have) < len(pats) else "")
                                      if have else NOT_RUN))
    out.append("\n".join(totals) + "\n")
    if not ev.rows:
        return "\n".join(out) + f"\nEvery cell: {NOT_RUN} (`juggling-studio campaign collisions`).\n"
    out += ["| pattern | balls | " + " | ".join(f"`{p}`" for p in presets) + " |", "|" + " --- |" * (len(presets) + 2)]
    out += [f"| {x} | {Siteswap.parse(x).balls} | " + " | ".join(_mark(cells[x, p]) for p in presets) + " |"
            for x in pats]
    return "\n".join(out) + "\n\n" + provenance(ev)


def transitions_section(ev: Evidence, figure: str | None) -> str:
    from juggling_studio.siteswap import TABLE_I

    pairs = transition_pairs()
    rows = {pair: ev.get(kind="between", patterns=list(pair), balls=None, max_height=9, preset="full", seed=0)
            for pair in pairs}
    have = {p: r for p, r in rows.items() if r}
    out = ["## Transitions (paper III-B)\n",
           f"Pairs counted: unordered pairs of the 95 extracted Table I entries with the same number of balls whose "
           f"state loops share no state (the shortest transition is not empty): {len(pairs)}. The paper reports "
           f"{PAPER['transition_pairs']} without its rule (docs/siteswap.md: no variant computed here gives 203; "
           "with `60` added there would be 15 more). Each pair is juggled back and forth (`between`), each pattern for "
           "at least 8 beats between the transitions, with `full`.\n"]
    if not have:
        return "\n".join(out) + f"\n{NOT_RUN} (`juggling-studio campaign transitions`).\n"
    held = sum(r["completed"] for r in have.values())
    targets = ", ".join(sorted({str(r["target"]) for r in have.values()}))
    out.append(f"**{held} of {len(have)} pairs run hold** their target ({targets} catches; the paper: all "
               f"{PAPER['transition_pairs']} for {PAPER['stable_catches']})"
               + (f"; {len(pairs) - len(have)} pairs {NOT_RUN}" if len(have) < len(pairs) else "") + ".\n")
    if figure:
        out.append(f"![transition matrix]({figure})\n")
    out.append("Matrix per ball count (row, column: a pair; `Y` held, `n` dropped, `.` not run yet, `=` the loops "
               "share a state, no transition needed):\n")
    for balls, pats in TABLE_I.items():
        if len(pats) < 2:
            continue
        out += [f"\n{balls} balls:\n", "```", "      " + " ".join(f"{p:>5}" for p in pats)]
        for a in pats:
            cells = []
            for b in pats:
                pair = (a, b) if (a, b) in rows else (b, a)
                r = rows.get(pair, "trivial") if a != b else None
                cells.append("" if r is None else "=" if r == "trivial" else "." if not r else "Y" if r["completed"] else "n")
            out.append(f"{a:>5} " + " ".join(f"{c:>5}" for c in cells))
        out.append("```")
    dropped = [(p, r) for p, r in have.items() if not r["completed"]]
    if dropped:
        out += ["\n| pair | catches | why |", "| --- | --- | --- |"]
        out += [f"| {a} <-> {b} | {r['catches']} | {r['drop'] or r['outcome']} |" for (a, b), r in dropped]
    return "\n".join(out) + "\n\n" + provenance(ev)


def walk_stats_table(ev: Evidence, presets: tuple[str, ...], paper: dict[str, int] | None = None) -> str:
    head = ("| preset | what | seeds | target | mean catches before the end [95 % CI] | median [95 % CI] | "
            "reached the target | drops | planning failures | mean of the runs that dropped |")
    lines = [head + (" paper | differs |" if paper else ""), "|" + " --- |" * (10 + 2 * bool(paper))]
    for p in presets:
        rows = [r for r in ev.of_preset(p) if r["kind"] == "walk"]
        s = summarize([r["catches"] for r in rows])
        if s is None:
            lines.append(f"| `{p}` | {PRESET_TEXT.get(p, p)} | {NOT_RUN} |" + " |" * 7
                         + (f" {paper.get(p, '-')} | |" if paper else ""))
            continue
        drops = [r for r in rows if r["outcome"] == "drop"]
        dropped = summarize([r["catches"] for r in drops])
        cells = [f"`{p}`", PRESET_TEXT.get(p, p), str(s.n), ", ".join(sorted({str(r["target"]) for r in rows})),
                 f"{s.mean:.1f} [{s.mean_low:.1f}, {s.mean_high:.1f}]",
                 f"{s.median:g} [{s.median_low:g}, {s.median_high:g}]",
                 str(sum(r["completed"] for r in rows)), str(len(drops)),
                 str(sum(r["outcome"] == "planning failure" for r in rows)),
                 "-" if dropped is None else f"{dropped.mean:.1f}"]
        if paper:
            ref = paper.get(p)
            cells.append("-" if ref is None else str(ref))
            cells.append("-" if ref is None else ("within the interval" if s.mean_low <= ref <= s.mean_high else
                                                  f"yes: {s.mean:.1f} here"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def walks_section(evs: dict[str, Evidence]) -> str:
    out = ["## Walks (paper III-C)\n",
           "Random walks on the 5-ball height-9 graph (each throw uniform among those allowed), stopped at the first "
           "drop or planning failure. Catches before the end: consecutive catches until then (a walk that reached its "
           "target counts its target). The paper's walk: 1,000,000 catches without a drop (issue 16 runs it).\n"]
    must = evs["must-show"]
    walk = [r for r in must.rows.values() if r["kind"] == "walk"]
    if walk:
        out.append(walk_stats_table(must, ("full",)))
        out.append(provenance(must))
    add = evs["additions"]
    out.append("\n### Without this project's additions (`additions`)\n")
    out.append(walk_stats_table(add, CAMPAIGNS["additions"].presets) + "\n" + provenance(add))
    return "\n".join(out)


def ablations_section(ev: Evidence) -> str:
    return ("## Ablations (paper III-C)\n\n"
            f"The paper: walks fail after {PAPER['ablations']['no-rollout']} catches on average without roll-out (12) "
            f"and after {PAPER['ablations']['no-premature-contact']} without premature-contact avoidance (9)-(11), "
            f"over {PAPER['ablation_seeds']} seeds each. 95 % intervals: percentile bootstrap (10,000 resamples). "
            "Planning failures (no plan found: the run ends before a ball falls) are counted apart from drops; the "
            "mean includes both, as an end of the walk.\n\n"
            + walk_stats_table(ev, CAMPAIGNS["ablations"].presets, PAPER["ablations"]) + "\n" + provenance(ev))


def campaigns_section(evs: dict[str, Evidence], ledger: Ledger) -> str:
    """Every campaign in the ledger (wall time, executor and workers of each session), and which ones
    the tables below draw on."""
    lines = ["## Campaigns\n", "| campaign | id | options | status | sessions: executor x workers, wall time, commit | "
             "rows in the report |", "| --- | --- | --- | --- | --- | --- |"]
    for name, ev in evs.items():
        every = ledger.list(name, limit=1000)
        if not every:
            lines.append(f"| `{name}` | | | {NOT_RUN} | | |")
        for c in every:
            sessions = "; ".join(f"{s['executor']} x {s['workers']}, {(s['finished'] or time.time()) - s['started']:.0f} s, "
                                 f"{s['commit_id']}" for s in c["sessions"])
            used = sum(1 for r in ev.rows.values() if r["_campaign"] == c["id"])
            lines.append(f"| `{name}` | {c['id']} | `{json.dumps(c['options'])}` | {c['status']} "
                         f"({c['counts']['done']}/{c['total']}) | {sessions} | {used} |")
    return "\n".join(lines) + "\n"


def default_out_dir() -> Path:
    return REPO_DIR / "docs"


def write_report(out: Path, ledger: Ledger | None = None) -> list[Path]:
    """Write `out/results.md` and `out/figures/results_*.png`; answers the files written."""
    from juggling_studio.evaluation.report_figures import figures
    from juggling_studio.evaluation.robustness import plot_robustness, robustness_section

    ledger = ledger or Ledger()
    names = ("table1", "transitions", "ablations", "additions", "robustness", "collisions", "must-show")
    evs = {n: gather(ledger, n) for n in names}
    figs = figures(evs, out / "figures")
    robust = list(evs["robustness"].rows.values())
    if robust:
        figs["robustness"] = plot_robustness(robust, out / "figures" / "results_robustness.png")
    rel = {k: f"figures/{p.name}" for k, p in figs.items() if isinstance(p, Path)}
    text = [
        "# Results: the paper's section III, measured here\n",
        f"Generated by `juggling-studio report` at commit {code_commit()} from the campaign ledger "
        "(`results/campaigns.sqlite` under the studio home) and the run results it names. No number in this file is "
        "typed by hand: run the campaigns (`juggling-studio campaign NAME`), then `juggling-studio report`. "
        "Campaigns not in the ledger are marked *not run yet*.\n",
        campaigns_section(evs, ledger),
        table1_section(evs["table1"], CAMPAIGNS["table1"].presets),
        transitions_section(evs["transitions"], rel.get("transitions")),
        walks_section(evs),
        ablations_section(evs["ablations"]),
        robustness_section(robust, "figures/results_robustness.png" if robust else None,
                           provenance(evs["robustness"])),
        collisions_section(evs["collisions"]),
        "## Figures 6 and 7\n",
    ]
    if "fig6" in rel:
        text.append(f"From the `full` walks in the report ({figs['fig6_source']}).\n\n"
                    f"![Fig. 7: touchdown error per throw height]({rel['fig7']})\n"
                    f"![Fig. 6: (previous, incoming, next) combinations met]({rel['fig6']})\n")
    else:
        text.append(f"{NOT_RUN}: no `full` walk in the ledger (the must-show or additions campaigns have them).\n")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(text))
    tmp.replace(path)
    return [path, *(p for k, p in figs.items() if isinstance(p, Path))]


