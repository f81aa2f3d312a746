"""Where the planner's warm starts come from: its library (one solution per throw triple, preset and switches,
solved from the nominal start and cached on disk), the recent solutions of each triple, the nearest other
triples' as homotopy seeds, and the scenario balls the library's entries were solved for.

`WarmStartStore` is a part of `Planner` (solver.py), apart from the solve chain that uses it: it reads the
planner's side, hand, problem, LQ guess and cache key, and its `recent` and `failed`.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from juggling_studio.planner import BallArc, CycleRequest
from juggling_studio.planner.hand import HandModel, from_robot
from juggling_studio.planner.timing import T_TD
from juggling_studio.planner.warm_starts import (
    Solution, bounds_hash, is_sync_key, load_entries, load_failures, save_entries, triple_distance,
)
from juggling_studio.paths import cache_dir
from juggling_studio.robot.switches import crossing_geometry_key
from juggling_studio.siteswap.throws import throw_height

if TYPE_CHECKING:
    from juggling_studio.planner.problem import Problem

# start-state distance for picking one of them: q (rad), qd (rad/s) and qdd (rad/s^2) of typical spread
Z0_SCALE = np.array([1.0] * 4 + [0.2] * 4 + [0.02] * 4)


def start_distance2(sol: Solution, z0: np.ndarray) -> float:
    """Squared scaled distance (Z0_SCALE) between a stored solution's start state and z0."""
    return float(np.sum(((sol.z0 - z0) * Z0_SCALE) ** 2))


@functools.lru_cache(maxsize=2)
def robot_hand(side: str) -> HandModel:
    return from_robot(side)


class WarmStartStore:
    """The warm-start half of `Planner`: the library, the recent solutions and the seeds (see the module)."""

    problem: Problem
    recent: dict
    failed: dict

    def _seed_triple(self, req: CycleRequest, inc) -> None:
        """Solve a triple from its nominal start (the previous throw's ideal takeoff, the incoming ball on its
        nominal arc, no other balls) from the LQ guess and save it as the library's warm start; a run goes on
        as if it had loaded it (its own solution is not among the recent ones)."""
        from juggling_studio.robot import switches
        from juggling_studio.siteswap.timing import Timing

        arc = None
        if inc:
            thrower = switches.thrower_side(self.side, inc)
            arc = BallArc(T_TD - Timing().flight_time(throw_height(inc)), switches.takeoff_pos(thrower, inc),
                          switches.takeoff_velocity(thrower, inc))
        q0, qd0, qdd0 = self.nominal_start(req.prev_throw)
        recent, self.recent = self.recent, {}
        try:
            self.plan(CycleRequest(self.side, q0, qd0, qdd0, req.prev_throw, req.next_throw, arc, [],
                                   preset=req.preset, disabled=req.disabled, incoming_throw=inc or None), warm="lq")
        finally:
            self.recent = recent
        self.save_library()

    def _nearest_recent(self, key: tuple, z0: np.ndarray) -> Solution | None:
        """Of the triple's last RECENT_KEPT solutions, the one solved from the start state nearest this
        one: the start states of one triple differ from cycle to cycle (the previous plan's end), and
        the SQP converges from near ones (walk requests the newest one failed on: docs/planner.md)."""
        sols = self.recent.get(key)
        if not sols:
            return None
        return min(sols, key=lambda s: start_distance2(s, z0))

    def _neighbours(self, key: tuple, skip, n: int = 3) -> list[Solution]:
        """Library solutions of the nearest other triples of the same preset (a homotopy seed when
        the LQ guess fails: e.g. 2-then-8 solves from 2-then-7's solution). A vanilla triple's are
        vanilla triples only (as before the sync throws came); a sync triple's any, by height and crossing."""
        sync = is_sync_key(key)
        # the same switches first; then the preset's others (an approach repair's key, with pre-touchdown off, has
        # next to no entries of its own: the library is built with every constraint of the preset on)
        near = sorted(((k[4:] != key[4:], triple_distance(k, key), k)
                       for k in self.library if k[3] == key[3] and k != key
                       and (k[1] == 0) == (key[1] == 0) and (sync or not is_sync_key(k))), key=lambda t: t[:2])
        return [self.library[k] for *_, k in near[:n] if self.library[k] is not skip]

    def _scenario_ball(self, key: tuple) -> np.ndarray | None:
        """The incoming ball (b, v at t = 0) a library entry of a vanilla triple was solved for: its
        scenario's, all throws ideal (bench.build_library), for entries stored without it. None for a
        sync triple or a hand that is not the robot's."""
        if key[:3] not in self._scenario_balls:
            from juggling_studio.planner.scenarios import ball_arcs, scenarios

            vanilla = not is_sync_key(key) and self.problem.grid.is_default   # the scenarios are 0.48 s cycles
            sc = scenarios().get(key[:3]) if vanilla else None
            ball = None
            if sc is not None and self._robot_hands():
                other = "left" if self.side == "right" else "right"
                inc, _ = ball_arcs(sc, {self.side: self.hand, other: robot_hand(other)}, self.side)
                ball = None if inc is None else np.concatenate(inc.at(0.0))
            self._scenario_balls[key[:3]] = ball
        return self._scenario_balls[key[:3]]

    def _robot_hands(self) -> bool:
        """Whether this planner's hand is the robot's (then the scenarios' balls are its library's)."""
        if self._is_robot_hand is None:
            robot = robot_hand(self.side)
            self._is_robot_hand = bool(self.hand.fingerprint() == robot.fingerprint()
                                       and np.allclose(self.hand.b_takeoff, robot.b_takeoff)
                                       and np.allclose(self.hand.b_touchdown, robot.b_touchdown))
        return self._is_robot_hand

    @property
    def library(self) -> dict[tuple, Solution]:
        """(prev, incoming, next, preset, disabled) -> solution from the nominal start state."""
        return self._library

    @library.setter
    def library(self, value: dict) -> None:
        """Replacing the library (a session restoring a snapshot) also forgets the recent solutions,
        so a run depends only on the library it starts from."""
        self._library = value
        self.recent = {}

    def _build_library(self, preset: str, sync: bool = False) -> None:
        """Solve every throw triple of `preset` (cold, ~15 s) and save; see `bench.build_library`."""
        self.auto_library = False
        self.build_library(preset, sync)

    def build_library(self, preset: str, sync: bool = False) -> None:
        """The library's missing entries of `preset`: the vanilla triples, or with `sync` the sync ones."""
        from juggling_studio.planner.bench import build_library

        hands = {s: (self.hand if s == self.side else from_robot(s)) for s in ("left", "right")}
        # The build's own solutions (from the nominal start) must not become the run's warm starts: a run
        # that builds the library mid-way then goes on exactly as one that loaded it from the cache.
        recent, self.recent = self.recent, {}
        try:
            build_library(self, hands, preset, sync=sync)
        finally:
            self.recent = recent

    def has_sync_library(self, preset: str) -> bool:
        """Whether the library holds the sync triples of `preset` (a sync run builds them first)."""
        from juggling_studio.planner.sync_scenarios import sync_scenarios

        return all((*k, preset, ()) in self.library for k in sync_scenarios(self.side))

    def _library_file(self, sync: bool = False):
        """The vanilla triples' file, or the sync triples' (those with a crossing even): apart, so that
        code that knows no crossing evens never reads one; the sync file's name carries the crossing
        geometry and the sync-only bounds its solutions were made for."""
        if sync:
            tag = f"{crossing_geometry_key()}{bounds_hash(sync_only=True)}"
            return cache_dir() / "planner" / f"library_sync{tag}_{self._library_key}.npz"
        return cache_dir() / "planner" / f"library_{self._library_key}.npz"

    def _load_library(self) -> None:
        for sync in (False, True):   # vanilla first: the vanilla entries keep their order in the dict
            self.library.update(load_entries(self._library_file(sync)))
            self.failed.update(load_failures(self._library_file(sync)))

    def save_library(self, sync: bool | None = None) -> None:
        """Write the vanilla triples' file, the sync triples' (`sync`), or both (None). A sync build writes
        the sync file only: the vanilla file, which other code versions read too, stays as it was."""
        for which in ((False, True) if sync is None else (sync,)):
            entries = {k: sol for k, sol in self.library.items() if is_sync_key(k) == which}
            failed = {k: status for k, status in self.failed.items() if is_sync_key(k) == which}
            if entries or failed or not which:
                save_entries(self._library_file(which), entries, failed)
