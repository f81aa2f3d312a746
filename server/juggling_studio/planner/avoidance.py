"""Ball-ball avoidance (issue 12): where each throw leaves and where it is aimed, chosen before the
optimizer runs so that every pair of balls in flight keeps CLEARANCE between their centres.

Why a choice and not rows of the NLP: a throw's arc is fixed by its takeoff point and velocity, which the
cycle's rows (3)-(4) pin; what a hand can still choose is which point and, through the touchdown point it
aims at, which velocity (eq. 1). All switch points lie on one lateral line, so every arc lies in the
vertical plane x = 0.8 m and crossing arcs meet (docs/robot.md: 32 of 95 Table I patterns pass closer than
one ball diameter). Moving a takeoff point up or down, or either point in or out, changes where and when
a ball passes the places where others are.

The candidates (`Candidates`: a grid of offsets, TAKEOFF_OFFSETS and TOUCHDOWN_OFFSETS) keep every arc in
that plane. Tried in the sim and dropped (docs/planner.md): arcs moved back met the forearm of the hand
they passed over (the arms reach down to their hands from behind and above); a hand moved forward put its
own forearm under balls passing over it; catches moved forward (0.85 m) made 6s of 663, 633 and 936 land
ever farther out until a catch could not be planned. A candidate is kept if the hand reaches the takeoff
point with its funnel axis within AXIS_LIMIT_DEG of the velocity (IK; the planner's row allows 15 deg)
and the catching hand reaches the touchdown point inside its joint ranges.

The choice (`ThrowPlacer.place`), made when a throw is committed (two beats ahead), from the planned arcs
of every throw placed so far, each pair checked exactly over its common flight time (`clearance.py`):
1. hard: how far its smallest clearance to the placed arcs in flight with it falls short of CLEARANCE,
   or, if larger, how far it falls short against itself repeated by this hand every two beats (a steady
   chain of equal throws);
2. soft: for each throw not committed yet that will fly with it (each beat before its touchdown, each
   height the siteswap still allows there), how far that throw's best candidate, against this one and
   the placed arcs, falls short. Why: a ball arriving at a hand is thrown before the ball that hand
   sends up just before the arrival (423: the 3 before the 4), and the later throw, near its own
   takeoff, has little room to dodge;
3. the move from this hand's last placement of the same throw, plus NOMINAL_PULL times the move from the
   nominal points, plus AXIS_WEIGHT per degree of axis error.
Candidates are ranked by (1), then (2), then (3), each in whole millimetres. The choice depends only on the
throws and the earlier choices, never on the physics: `juggling-studio clearance` shows the placements a
run uses.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import os
import tempfile
from dataclasses import dataclass

import numpy as np

from juggling_studio.planner.clearance import BALL_DIAMETER, Arc, slack_matrix
from juggling_studio.robot.switches import catching_side
from juggling_studio.siteswap.timing import GRAVITY, Timing, hand_of_beat

CLEARANCE = BALL_DIAMETER + 0.025   # m between centres at the takeoff: a diameter and 25 mm
# Offsets (m) of the candidates from the nominal points along x (forward), y (outward, away from the other
# hand) and z (up). None along x: every arc stays in the plane of the switch points (module docstring).
TAKEOFF_OFFSETS = ((0.0,), (-0.05, 0.0, 0.05), (-0.1, -0.05, 0.0, 0.05))
TOUCHDOWN_OFFSETS = ((0.0,), (-0.1, -0.05, 0.0, 0.05, 0.1), (0.0,))
AXIS_LIMIT_DEG = 8.0   # takeoff: funnel axis within this of the velocity (IK), half the planner's 15 deg
AXIS_WEIGHT = 0.005    # m of move per degree of axis error, in the ranking
# The ranking's cost: the move from the placement this hand gave its last throw of the same height, plus
# NOMINAL_PULL times the move from the nominal points. Why the last one: a steady pattern then settles on
# one placement per throw (its plans warm-start from the previous cycle's), and a chain of equal throws
# keeps its spacing (8s of one hand, 0.48 s apart on one parabola: moved each its own way, the greedy
# choice brought them to 65 mm where all moved alike keep 106 mm).
NOMINAL_PULL = 0.25
TABLE_VERSION = 1      # bump when the feasibility test changes (the disk cache is keyed by it)


@dataclass(frozen=True)
class Placement:
    """Where a throw leaves (takeoff point) and where it is aimed (touchdown point), world frame, m."""

    takeoff: tuple[float, float, float]
    touchdown: tuple[float, float, float]

    def velocity(self, throw: int, timing: Timing = Timing()) -> np.ndarray:
        """Eq. (1) between the two points."""
        return timing.takeoff_velocity(throw, np.array(self.takeoff), np.array(self.touchdown))


def _outward(side: str) -> np.ndarray:
    """Offset axes of a hand: x forward, y away from the other hand, z up."""
    return np.array([1.0, 1.0 if side == "left" else -1.0, 1.0])


def _nominal_points() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    from juggling_studio.robot import switches

    return {s: (switches.takeoff_pos(s), switches.touchdown_pos(s)) for s in ("left", "right")}


class Candidates:
    """The candidate placements of each (side, throw) and which of them the arms can make."""

    def __init__(self, timing: Timing = Timing()) -> None:
        self.timing = timing
        self.points = _nominal_points()
        grid = np.array(list(itertools.product(*TAKEOFF_OFFSETS, *TOUCHDOWN_OFFSETS)), float)
        self.offsets = grid
        self.move = np.abs(grid).sum(axis=1)
        self._disk = _load_table(self._key())
        self._groups: dict[tuple[str, int], tuple[np.ndarray, ...]] = {}

    def _key(self) -> str:
        body = json.dumps({"v": TABLE_VERSION, "axis": AXIS_LIMIT_DEG, "grid": self.offsets.tolist(),
                           "points": {s: [p.tolist() for p in pts] for s, pts in sorted(self.points.items())},
                           "timing": [self.timing.t_cycle, self.timing.dwell_ratio]}, sort_keys=True)
        return hashlib.sha256(body.encode()).hexdigest()[:16]

    def points_of(self, side: str, throw: int) -> tuple[np.ndarray, np.ndarray]:
        """(takeoff points, touchdown points), (n, 3) each, of every candidate."""
        catcher = catching_side(side, throw)
        to = self.points[side][0] + self.offsets[:, :3] * _outward(side)
        td = self.points[catcher][1] + self.offsets[:, 3:] * _outward(catcher)
        return to, td

    def group(self, side: str, throw: int) -> tuple[np.ndarray, ...]:
        """(takeoff points, velocities, touchdown points, rank cost, feasible) of the candidates."""
        key = (side, throw)
        if key not in self._groups:
            to, td = self.points_of(side, throw)
            t = self.timing.flight_time(throw)
            v = (td - to - 0.5 * GRAVITY * t ** 2) / t   # eq. (1), per row
            axis, ok = self._feasibility(side, throw, to, v, td)
            cost = self.move + AXIS_WEIGHT * np.where(np.isfinite(axis), axis, 90.0)
            self._groups[key] = (to, v, td, cost, ok & (axis <= AXIS_LIMIT_DEG))
        return self._groups[key]

    def feasible(self, side: str, throw: int) -> tuple[np.ndarray, np.ndarray]:
        """(takeoff points, velocities) of the candidates the arms can make."""
        key = ("ok", side, throw)
        if key not in self._groups:
            to, v, _, _, ok = self.group(side, throw)
            self._groups[key] = (to[ok], v[ok])
        return self._groups[key]

    def pair_slack(self, side: str, throw: int, delta: int, later: int) -> np.ndarray:
        """(every candidate of a `throw` from `side`) x (every feasible candidate of a `later` throw made
        `delta` beats after it): the slack of the pair (`pair_slack`). Arcs depend on their beat only
        through time, so this is geometry, computed once per (side, throw, delta, later)."""
        key = ("pair", side, throw, delta, later)
        if key not in self._groups:
            to, v, _, _, _ = self.group(side, throw)
            yto, yv = self.feasible(hand_of_beat(delta) if side == "right" else hand_of_beat(delta + 1), later)
            tb = np.full(len(yto), self.timing.time_of_beat(delta))
            sl = pair_slack(0.0, self.timing.flight_time(throw), to, v, tb, tb + self.timing.flight_time(later), yto, yv)
            self._groups[key] = (sl.astype(np.float32),)
        return self._groups[key][0]

    def repeat_slack(self, side: str, throw: int, delta: int) -> np.ndarray:
        """Per candidate: the slack between it and the same throw, placed alike, `delta` beats later."""
        key = ("repeat", side, throw, delta)
        if key not in self._groups:
            to, v, _, _, _ = self.group(side, throw)
            flight, tb = self.timing.flight_time(throw), self.timing.time_of_beat(delta)
            sl = pair_slack(0.0, flight, to, v, np.full(len(to), tb), np.full(len(to), tb + flight), to, v)
            self._groups[key] = (np.diagonal(sl).copy(),)
        return self._groups[key][0]

    def nominal(self, side: str, throw: int) -> tuple[list[float], list[float]]:
        """The nominal (takeoff, touchdown) points of a throw (the scene's switch points)."""
        return ([float(c) for c in self.points[side][0]],
                [float(c) for c in self.points[catching_side(side, throw)][1]])

    def nominal_index(self) -> int:
        return int(np.flatnonzero(self.move == 0)[0])

    def _feasibility(self, side, throw, to, v, td) -> tuple[np.ndarray, np.ndarray]:
        name = f"{side}_{throw}"
        if name in self._disk:
            axis, ok = self._disk[name]
            return np.array(axis, float), np.array(ok, bool)
        axis, ok = _solve_feasibility(side, throw, to, v, td)
        self._disk[name] = (axis.tolist(), ok.tolist())
        _save_table(self._key(), self._disk)
        return axis, ok


def pair_slack(t0a, t1a, pa, va, t0b, t1b, pb, vb) -> np.ndarray:
    """(m, n): distance minus CLEARANCE, smallest over the common flight time, of m arcs a (one flight
    time) against n arcs b. A constant margin: one that grew with the launch errors (3s: ~0.03 m/s, 9s:
    ~0.15 m/s, times each ball's time in flight) asked for moves the planner could not follow
    (docs/planner.md)."""
    return slack_matrix(t0a, t1a, pa, va, 0.0, t0b, t1b, pb, vb, np.zeros(len(t0b)), CLEARANCE)


def _solve_feasibility(side, throw, to, v, td) -> tuple[np.ndarray, np.ndarray]:
    """IK of each candidate: the takeoff (axis angle to the velocity, within the joint ranges) and the
    catch (the catching hand reaches the touchdown point within its joint ranges)."""
    from juggling_studio.robot import switches
    from juggling_studio.robot.kinematics import hand_kinematics

    hk, catcher = hand_kinematics(side), catching_side(side, throw)
    seed = [switches.takeoff_configuration(side, throw).q]
    axis, ok = np.full(len(to), np.inf), np.zeros(len(to), bool)
    for i in range(len(to)):
        sol = switches.solve_ik(hk, to[i], v[i], seeds=seed)
        catch = _catch_reach(catcher, tuple(np.round(td[i], 9)))
        axis[i], ok[i] = sol.axis_angle_deg, sol.ok and catch
    return axis, ok


@functools.lru_cache(maxsize=64)
def _catch_reach(side: str, point: tuple) -> bool:
    """The hand reaches the point inside its joint ranges (funnel up: the catch's own axis is the
    planner's (7') business, which the hand's motion, not its posture, meets)."""
    from juggling_studio.robot import switches
    from juggling_studio.robot.kinematics import hand_kinematics

    sol = switches.solve_ik(hand_kinematics(side), np.array(point), np.array([0.0, 0.0, 1.0]),
                            seeds=[switches.touchdown_configuration(side).q])
    return bool(sol.ok)


def _table_path(key: str):
    from juggling_studio.paths import cache_dir

    return cache_dir() / "planner" / f"placements_{key}.json"


def _load_table(key: str) -> dict:
    try:
        return {k: tuple(v) for k, v in json.loads(_table_path(key).read_text()).items()}
    except (OSError, ValueError):
        return {}


def _save_table(key: str, table: dict) -> None:
    """Atomic (tmp + rename): the cache is shared by processes; a lost race only recomputes."""
    path = _table_path(key)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".json")
    with os.fdopen(fd, "w") as f:
        json.dump({k: list(v) for k, v in table.items()}, f)
    os.replace(tmp, path)


@functools.lru_cache(maxsize=2)
def candidates() -> Candidates:
    """The scene's candidates (one per process: the IK table is loaded or solved once)."""
    return Candidates()


class ThrowPlacer:
    """Places the throws of one juggling session in beat order (see the module docstring)."""

    def __init__(self, max_height: int = 9, cands: Candidates | None = None, choose: bool = True) -> None:
        """choose=False places every throw at the nominal points (the arcs of a run without avoidance)."""
        self.max_height, self.choose = max_height, choose
        self.cands = cands or candidates()
        self.timing = self.cands.timing
        self.placed: dict[int, tuple[int, Placement]] = {}   # beat -> (throw, placement); 0-throws absent
        self.last_beat: int | None = None
        self.last: dict[tuple[str, int], int] = {}   # (side, throw) -> candidate index last chosen

    # ---- arcs ----------------------------------------------------------------------------
    def arc(self, beat: int) -> Arc:
        throw, pl = self.placed[beat]
        t0 = self.timing.time_of_beat(beat)
        return Arc(t0, t0 + self.timing.flight_time(throw), np.array(pl.takeoff), pl.velocity(throw, self.timing))

    def placement(self, beat: int) -> Placement | None:
        return self.placed[beat][1] if beat in self.placed else None

    # ---- the choice ------------------------------------------------------------------------
    def place(self, beat: int, throw: int) -> Placement | None:
        """Choose and record the placement of the throw at `beat` (beats in increasing order)."""
        if self.last_beat is not None and beat <= self.last_beat:
            raise ValueError(f"throws are placed in beat order: beat {beat} after beat {self.last_beat}")
        self.last_beat = beat
        if throw == 0:
            return None
        side = hand_of_beat(beat)
        if not self.choose:
            to, td = self.cands.nominal(side, throw)
            return self._record(beat, throw, Placement(tuple(to), tuple(td)))
        to, v, td, cost, ok = self.cands.group(side, throw)
        hard = np.maximum(-self._known_slack(beat, throw, to, v), 0.0)
        soft = self._future_shortfall(beat, throw)
        mm = lambda x: np.round(x * 1000.0)   # noqa: E731 - rank in whole millimetres
        moved = np.abs(self.cands.offsets - self.cands.offsets[self.last.get((side, throw), self.cands.nominal_index())])
        cost = cost * NOMINAL_PULL + moved.sum(axis=1)
        chain = self._repeat_shortfall(side, throw)
        order = np.lexsort((mm(cost), mm(soft), mm(np.maximum(hard, chain)), ~ok))
        i = int(order[0]) if ok[order[0]] else self.cands.nominal_index()
        self.last[(side, throw)] = i
        return self._record(beat, throw, Placement(tuple(float(c) for c in to[i]), tuple(float(c) for c in td[i])))

    def _record(self, beat: int, throw: int, pl: Placement) -> Placement:
        self.placed[beat] = (throw, pl)
        self._forget_before(self.timing.time_of_beat(beat))
        return pl

    def _known_slack(self, beat: int, throw: int, to: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Per candidate of a throw at `beat`: its smallest slack to the placed arcs of earlier beats."""
        t0 = self.timing.time_of_beat(beat)
        return self._slack_to_placed(np.full(len(to), t0), np.full(len(to), t0 + self.timing.flight_time(throw)),
                                     to, v, before=beat)

    def _slack_to_placed(self, t0, t1, to, v, before: int) -> np.ndarray:
        """Per arc (times (n,), points, velocities): its smallest slack to the arcs placed before a beat."""
        known = [a for a in (self.arc(b) for b in self.placed if b < before) if a.t1 > t0.min()]
        if not known:
            return np.full(len(to), np.inf)
        at0, at1 = np.array([a.t0 for a in known]), np.array([a.t1 for a in known])
        ap, av = np.array([a.p for a in known]), np.array([a.v for a in known])
        return pair_slack(t0, t1, to, v, at0, at1, ap, av).min(axis=1)

    def _future_shortfall(self, beat: int, throw: int) -> np.ndarray:
        """Sum over the throws still to come that fly with this one (beats beat+1 .. before its touchdown,
        every height still allowed there) of how far the slack of their best candidate, against this one
        and against the arcs already placed, stays below zero."""
        landing = {b + a for b, (a, _) in self.placed.items()} | {beat + throw}
        side = hand_of_beat(beat)
        groups = []   # (pair slack (n_X, n_Y), start, stop) per future (beat, height)
        parts = []
        n = 0
        for b in range(beat + 1, beat + throw - 1):
            tb = self.timing.time_of_beat(b)
            for h in range(2, self.max_height + 1):
                if b + h in landing:
                    continue
                yto, yv = self.cands.feasible(hand_of_beat(b), h)
                if len(yto):
                    groups.append((self.cands.pair_slack(side, throw, b - beat, h), n, n + len(yto)))
                    parts.append((np.full(len(yto), tb), np.full(len(yto), tb + self.timing.flight_time(h)), yto, yv))
                    n += len(yto)
        total = np.zeros(len(self.cands.offsets))
        if not groups:
            return total
        t0, t1, yto, yv = (np.concatenate(c) for c in zip(*parts))
        others = self._slack_to_placed(t0, t1, yto, yv, before=beat)   # every future candidate vs the placed arcs
        for pair, i, j in groups:
            best = np.minimum(pair, others[None, i:j]).max(axis=1)
            total += np.maximum(-best, 0.0)
        return total

    def _repeat_shortfall(self, side: str, throw: int) -> np.ndarray:
        """Per candidate: the largest shortfall between it and the same throw repeated as placed by this
        hand every two beats while it flies (a steady pattern's chain of equal throws). Ranked with the
        hard shortfall (the larger of the two), not after it: where the arcs of the entry from the ground
        state allowed only short 8s (0.22 m from takeoff to touchdown), 86's chain of 8s, 0.48 s apart on
        one parabola, settled at 65 mm for good; a transient shortfall against the entry is the lesser
        harm than a permanent one."""
        out = np.zeros(len(self.cands.offsets))
        for delta in range(2, throw - 1, 2):
            out = np.maximum(out, -self.cands.repeat_slack(side, throw, delta))
        return out

    def _forget_before(self, t: float) -> None:
        """Drop the placements whose flights ended long before t (a walk runs for hours)."""
        horizon = t - 4 * self.timing.beat * self.max_height
        for b in [b for b in self.placed if self.timing.time_of_beat(b) < horizon]:
            del self.placed[b]

    # ---- checkpoints (plain data) ------------------------------------------------------------
    def state(self) -> dict:
        return {"placed": {b: (a, pl.takeoff, pl.touchdown) for b, (a, pl) in self.placed.items()},
                "last_beat": self.last_beat, "last": dict(self.last)}

    def restore(self, state: dict) -> None:
        self.placed = {int(b): (int(a), Placement(tuple(to), tuple(td))) for b, (a, to, td) in state["placed"].items()}
        self.last_beat, self.last = state["last_beat"], dict(state["last"])
