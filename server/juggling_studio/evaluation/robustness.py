"""The robustness map (issue 12, item 4): how many catches the juggler keeps before its first drop when
its camera is noisy and late and its motors are limited, as a lab would want to know before trying
the planner on a real robot.

The grid: camera noise (sigma per coordinate) x camera latency x the WAM's torque limits (off / on),
over three patterns of rising difficulty and walks on the 5-ball height-9 graph. The corner with every
option off is the idealized run of the rest of the project (the tracker off: exact ball states), so the
map's first cell reproduces today's results exactly. Noise 0 with a latency is the camera without noise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from juggling_studio.sim.runs import RunConfig

ROBUST_PATTERNS = ("3", "423", "5")
NOISE_MM = (0.0, 2.0, 5.0, 10.0)
LATENCY_MS = (0.0, 30.0, 60.0)
LIMITS = (False, True)
ROBUST_WALK = {"balls": 5, "max_height": 9}
ROBUST_CATCHES = 300   # catches per run: a cell says "held 300" or how many came before the first drop


def robustness_configs(catches: int, seeds: int) -> list[RunConfig]:
    """Every cell of the map for each pattern and each walk seed; the limits need the `full` preset."""
    subjects = [RunConfig("pattern", (p,), catches=catches) for p in ROBUST_PATTERNS]
    subjects += [RunConfig("walk", (), catches=catches, seed=s, **ROBUST_WALK) for s in range(seeds)]
    out = []
    for base in subjects:
        for limits in LIMITS:
            for latency in LATENCY_MS:
                for noise in NOISE_MM:
                    out.append(RunConfig(**{**_fields(base), "tracker_noise_mm": noise,
                                            "tracker_latency_ms": latency, "torque_limits": limits}))
    return out


def _fields(config: RunConfig) -> dict[str, Any]:
    return {k: getattr(config, k) for k in config.__dataclass_fields__}


def subject(row_config: dict[str, Any]) -> str:
    """What a run juggled: the pattern, or `walk s<seed>`."""
    if row_config["kind"] == "walk":
        return f"walk b={row_config.get('balls')} s{row_config.get('seed', 0)}"
    return " ".join(row_config["patterns"])


def cells(rows: list[dict[str, Any]]) -> dict[tuple[str, bool, float, float], dict[str, Any]]:
    """(subject, limits, latency, noise) -> the run's row (rows carry their configuration in `config`)."""
    out = {}
    for r in rows:
        c = r["config"]
        out[(subject(c), bool(c.get("torque_limits", False)), float(c.get("tracker_latency_ms", 0.0)),
             float(c.get("tracker_noise_mm", 0.0)))] = r
    return out


def _cell_text(r: dict[str, Any] | None) -> str:
    if r is None:
        return "not run yet"
    if r["completed"]:
        return f"**{r['catches']}**"
    return f"{r['catches']}" + (" (plan)" if r["outcome"] == "planning failure" else "")


def robustness_section(rows: list[dict[str, Any]], figure: str | None, source: str) -> str:
    """The map as tables (one per subject: latency x noise, limits off | on) and its figure."""
    text = ["## Robustness map (issue 12)\n",
            "Catches before the first drop (bold: the run reached its target without a drop; \"(plan)\": the "
            "planner found no plan within the limits, before any ball fell). Camera: 150 Hz, Gaussian noise per "
            "coordinate, frames seen by the Kalman filter that many ms after they were taken; limits: the WAM's "
            "continuous motor torques as actuator ranges and as planner constraints (docs/robot.md). The top-left "
            "cell of \"limits off\" is the idealized run (exact ball states). In the figure a run of 0 catches sits on "
            "the bottom edge of the log axis.\n"]
    if not rows:
        return "\n".join(text) + "\nnot run yet: `juggling-studio campaign robustness`, then `juggling-studio report`.\n"
    grid = cells(rows)
    for subj in dict.fromkeys(k[0] for k in grid):
        text.append(f"\n### {subj}\n")
        head = "| latency \\ noise | " + " | ".join(f"{n:g} mm" for n in NOISE_MM)
        text.append(head + " | | " + " | ".join(f"{n:g} mm, limits" for n in NOISE_MM) + " |")
        text.append("|" + " --- |" * (2 * len(NOISE_MM) + 2))
        for lat in LATENCY_MS:
            off = [_cell_text(grid.get((subj, False, lat, n))) for n in NOISE_MM]
            on = [_cell_text(grid.get((subj, True, lat, n))) for n in NOISE_MM]
            text.append(f"| {lat:g} ms | " + " | ".join(off) + " | | " + " | ".join(on) + " |")
    if figure:
        text.append(f"\n![Robustness map: catches before the first drop]({figure})\n")
    return "\n".join(text) + "\n" + source


def plot_robustness(rows: list[dict[str, Any]], path: Path) -> Path:
    """One panel per subject: catches before the first drop against camera noise, a line per latency,
    solid without limits, dashed with them."""
    from juggling_studio.evaluation.plots import _save, plt

    grid = cells(rows)
    subjects = list(dict.fromkeys(k[0] for k in grid))
    fig, axes = plt.subplots(1, len(subjects), figsize=(3.6 * len(subjects), 3.4), squeeze=False, sharey=True)
    colours = dict(zip(LATENCY_MS, ("tab:blue", "tab:orange", "tab:red")))
    for ax, subj in zip(axes[0], subjects):
        for limits in LIMITS:
            for lat in LATENCY_MS:
                pts = [(n, grid[(subj, limits, lat, n)]["catches"]) for n in NOISE_MM if (subj, limits, lat, n) in grid]
                if pts:
                    xs, ys = zip(*pts)
                    ax.plot(xs, [max(y, 0.8) for y in ys], "--" if limits else "-", marker="o", ms=3,
                            color=colours[lat], label=f"{lat:g} ms" + (", limits" if limits else ""))
        ax.set_yscale("log")
        ax.set_title(subj, fontsize=9)
        ax.set_xlabel("camera noise (mm, sigma)")
        ax.set_xticks(NOISE_MM)
    axes[0][0].set_ylabel("catches before the first drop")
    axes[0][-1].legend(fontsize=6, title="camera latency", title_fontsize=6)
    fig.suptitle("Robustness: a noisy, late camera and the WAM's torque limits", fontsize=10)
    return _save(fig, path)
