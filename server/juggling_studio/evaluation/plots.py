"""Figures from run results: touchdown error per throw height (paper Fig. 7), the (previous,
incoming, next) throw combinations met (Fig. 6), consecutive catches per run."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, never a window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from juggling_studio.paths import results_dir  # noqa: E402
from juggling_studio.siteswap.combinations import VANILLA_ROBOT_THROWS  # noqa: E402

THROWS = tuple(sorted(VANILLA_ROBOT_THROWS))  # 0, 2..9


def load_results(directory: Path | None = None) -> list[dict]:
    directory = directory or results_dir()
    out = []
    for f in sorted(directory.glob("run-*.json")):
        try:
            out.append(json.loads(f.read_text()))
        except (OSError, json.JSONDecodeError):
            continue  # a file being replaced right now
    return out


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return path


def _pooled(results: list[dict], key: str) -> tuple[list[int], list[float], list[float]]:
    sums: Counter = Counter()
    counts: Counter = Counter()
    maxima: dict[int, float] = {}
    for r in results:
        for a, s in r.get(key, {}).items():
            a = int(a)
            sums[a] += s["mean"] * s["count"]
            counts[a] += s["count"]
            maxima[a] = max(maxima.get(a, 0.0), s["max"])
    heights = sorted(counts)
    return heights, [sums[a] / counts[a] for a in heights], [maxima[a] for a in heights]


def plot_touchdown_error(results: list[dict], path: Path) -> Path:
    """Fig. 7: per throw height, the touchdown predicted from the simulated ball vs the nominal point,
    and the ball-to-hand offset at the nominal touchdown time (mean bars, max ticks), over all runs."""
    fig, ax = plt.subplots(figsize=(6.5, 3.5))
    for key, dx, colour, label in (("touchdown_error_mm", -0.2, "tab:blue", "predicted vs nominal"),
                                   ("catch_offset_mm", 0.2, "tab:orange", "ball vs hand at touchdown")):
        heights, means, maxima = _pooled(results, key)
        if heights:
            xs = [h + dx for h in heights]
            ax.bar(xs, means, width=0.38, color=colour, label=f"{label} (mean)")
            ax.plot(xs, maxima, "k_", markersize=10)
    ax.set_xlabel("throw height")
    ax.set_ylabel("mm (ticks: max)")
    ax.set_xticks(list(range(2, 10)))
    kinds = sorted({r.get("config", {}).get("kind", "") for r in results})
    ax.set_title(f"Touchdown error per throw height (Fig. 7): {len(results)} {'/'.join(kinds)} run(s)",
                 fontsize=10)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_combinations(results: list[dict], path: Path) -> Path:
    """Fig. 6: one panel per incoming throw, previous x next throw, cells = times met (log)."""
    count: Counter = Counter()
    for r in results:
        for c in r.get("combos", []):
            count[(c["prev"], c["incoming"], c["next"])] += c["count"]
    fig, axes = plt.subplots(1, len(THROWS), figsize=(2.0 * len(THROWS), 2.6), sharey=True)
    idx = {a: i for i, a in enumerate(THROWS)}
    for ax, inc in zip(axes, THROWS):
        grid = np.zeros((len(THROWS), len(THROWS)))
        for (p, i, n), c in count.items():
            if i == inc and p in idx and n in idx:
                grid[idx[n], idx[p]] = c
        ax.imshow(np.log10(grid + 1), origin="lower", cmap="viridis", vmin=0)
        ax.set_title(f"incoming {inc}", fontsize=9)
        ax.set_xticks(range(len(THROWS)), THROWS, fontsize=7)
        ax.set_yticks(range(len(THROWS)), THROWS, fontsize=7)
        ax.set_xlabel("previous", fontsize=8)
    axes[0].set_ylabel("next", fontsize=8)
    fig.suptitle(f"(previous, incoming, next) combinations met: {len(count)} (Fig. 6)", fontsize=10)
    return _save(fig, path)


def plot_catches(results: list[dict], path: Path) -> Path:
    """Consecutive catches per run (log scale), drops in red."""
    rows = [(r["config"].get("kind", ""), " ".join(r["config"].get("patterns", [])) or
             f"walk b{r['config'].get('balls')}", r["preset"], r["catches"], bool(r["drops"])) for r in results]
    fig, ax = plt.subplots(figsize=(max(6, 0.35 * len(rows)), 3.5))
    ax.bar(range(len(rows)), [max(c, 0.8) for *_, c, _ in rows],
           color=["tab:red" if d else "tab:green" for *_, d in rows])
    ax.set_yscale("log")
    ax.set_xticks(range(len(rows)), [f"{label} ({preset})" for _, label, preset, _, _ in rows],
                  rotation=70, fontsize=7)
    ax.set_ylabel("consecutive catches")
    ax.set_title("Runs: green = reached the target, red = dropped")
    return _save(fig, path)


def figure_runs(results: list[dict], preset: str = "full") -> list[dict]:
    """The runs behind Figs. 6 and 7: the paper draws them from a random five-ball sequence under its
    full constraint set, so the `preset` walks if there are any, else every run of that preset. (Pooling
    ablation runs in would put their drops' predicted touchdowns, metres off, into the maxima.)"""
    same = [r for r in results if r.get("preset") == preset]
    walks = [r for r in same if r.get("config", {}).get("kind") == "walk"]
    return walks or same


def make_plots(directory: Path | None = None, preset: str = "full") -> list[Path]:
    results = load_results(directory)
    out = (directory or results_dir()) / "plots"
    chosen = figure_runs(results, preset)
    return [plot_touchdown_error(chosen, out / "touchdown_error.png"),
            plot_combinations(chosen, out / "combinations.png"),
            plot_catches(results, out / "catches.png")]


def plot_memory(result: dict, path: Path, label: str = "") -> Path:
    """The soak's curve: resident memory sampled at each checkpoint (every 1000 catches) of a run, one
    line per segment (each process that ran part of it), with the slope of its second half."""
    fig, ax = plt.subplots(figsize=(6.4, 3.2))
    for i, seg in enumerate(result.get("extra", {}).get("segments", [])):
        pts = np.asarray(seg.get("rss_mb", []), dtype=float)
        if len(pts) < 2:
            continue
        half = pts[len(pts) // 2:]
        slope = np.polyfit(half[:, 0], half[:, 1], 1)[0] * 1e5 if len(half) > 1 else 0.0
        ax.plot(pts[:, 0], pts[:, 1], marker=".", ms=3, label=f"segment {i + 1}: {slope:+.1f} MB per 100,000 catches "
                                                               "(second half)")
    ax.set_xlabel("catches")
    ax.set_ylabel("resident memory (MB)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    ax.set_title(label or "resident memory of a long run", fontsize=9)
    return _save(fig, path)
