"""The closest approach of every pair of planned ball arcs of a run, before and after the avoidance.

A run's planned arcs are a function of its throws alone: the start's virtual past (`start.virtual_past`),
then the throw stream (the shortest entry and the pattern's loop, or a walk), each throw placed as the
juggler places it: at the nominal switch points, or by `planner.avoidance.ThrowPlacer` under a preset with
"ball-clearance". So this report is what the runs plan, not a model of it (the physics then adds launch
errors: 9s land ~25 cm off, docs/simulation.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from juggling_studio.planner.avoidance import CLEARANCE, ThrowPlacer
from juggling_studio.planner.clearance import BALL_DIAMETER, Arc, arc_pair, closest_matrix
from juggling_studio.planner.timing import BEAT
from juggling_studio.sim.runs import RunConfig, check_config, make_stream_factory
from juggling_studio.sim.start import virtual_past
from juggling_studio.siteswap.timing import hand_of_beat

STEADY_FROM = 24   # beats: a pattern's report starts here, past its entry from the ground state


@dataclass(frozen=True)
class PairApproach:
    """Two planned arcs' closest approach: thrown at beats a and b (a < b), heights, distance, when, where."""

    beat_a: int
    throw_a: int
    beat_b: int
    throw_b: int
    distance: float    # m, centre to centre
    time: float        # s after the takeoff of beat 0
    point: tuple[float, float, float]   # midway between the two centres then

    def to_dict(self) -> dict:
        return {"beats": [self.beat_a, self.beat_b], "throws": [self.throw_a, self.throw_b],
                "hands": [hand_of_beat(self.beat_a), hand_of_beat(self.beat_b)],
                "distance_mm": round(1000 * self.distance, 1), "time_s": round(self.time, 4),
                "point_m": [round(c, 3) for c in self.point]}


def planned_throws(config: RunConfig, beats: int) -> list[tuple[int, int]]:
    """(beat, throw) of a run's first `beats` beats, from the first beat of its virtual past on."""
    parsed = check_config(config)
    stream = make_stream_factory(config, parsed)()
    past = virtual_past(stream.balls, stream.max_height)
    out = [(b, past.at(b)) for b in range(-len(past.loop) - max(past.loop), 0)]
    return out + [(b, stream.next_throw()) for b in range(beats)]


def planned_arcs(throws: list[tuple[int, int]], avoid: bool, max_height: int) -> dict[int, Arc]:
    """Beat -> planned arc (0-throws have none), placed as a run with (avoid) or without the avoidance."""
    placer = ThrowPlacer(max_height, choose=avoid)
    arcs = {}
    for beat, throw in throws:
        if placer.place(beat, throw) is not None:
            arcs[beat] = placer.arc(beat)
    return arcs


def pair_approaches(arcs: dict[int, Arc], first: int, last: int) -> list[PairApproach]:
    """Every pair of arcs in flight together, one of them thrown in [first, last], closest first."""
    beats = sorted(arcs)
    out = []
    for i, a in enumerate(beats):
        others = [b for b in beats[i + 1:] if arcs[b].t0 < arcs[a].t1]
        others = [b for b in others if first <= a <= last or first <= b <= last]
        if not others:
            continue
        A = arcs[a]
        B = [arcs[b] for b in others]
        d = closest_matrix(A.t0, A.t1, A.p[None], A.v[None], np.array([x.t0 for x in B]), np.array([x.t1 for x in B]),
                           np.array([x.p for x in B]), np.array([x.v for x in B]))[0]
        for b, arc, dist in zip(others, B, d):
            if not np.isfinite(dist):
                continue
            t = arc_pair(A, arc)[1]
            mid = 0.5 * (A.at(t) + arc.at(t))
            out.append(PairApproach(a, _height(A), b, _height(arc), float(dist), t, tuple(float(c) for c in mid)))
    return sorted(out, key=lambda p: p.distance)


def _height(arc: Arc) -> int:
    """The siteswap height of an arc from its flight time ((a - 1) beats at r = 0.5)."""
    return int(round((arc.t1 - arc.t0) / BEAT + 1))


def report(config: RunConfig, first: int | None = None, beats: int | None = None) -> dict:
    """Before/after the avoidance, for the beats [first, first + beats) of a run (default: a pattern's
    steady part, two periods and at least 24 beats; a walk's first 200 beats)."""
    parsed = check_config(config)
    if first is None:
        first = STEADY_FROM if config.kind != "walk" else 0
    if beats is None:
        beats = 200 if config.kind == "walk" else max(24, 2 * sum(len(p.throws) for p in parsed))
    throws = planned_throws(config, first + beats + 2 * config.max_height)
    out = {"label": config.label, "beats": [first, first + beats - 1], "ball_diameter_mm": 1000 * BALL_DIAMETER,
           "clearance_mm": round(1000 * CLEARANCE, 1)}
    for name, avoid in (("before", False), ("after", True)):
        pairs = pair_approaches(planned_arcs(throws, avoid, config.max_height), first, first + beats - 1)
        out[name] = {"pairs": len(pairs),
                     "closest_mm": round(1000 * pairs[0].distance, 1) if pairs else None,
                     "below_diameter": sum(p.distance < BALL_DIAMETER for p in pairs),
                     "below_clearance": sum(p.distance < CLEARANCE for p in pairs),
                     "closest": [p.to_dict() for p in pairs]}
    return out
