"""Two WAMs juggling in MuJoCo, catch by catch (paper III-A).

Loop, beat by beat (one beat = 0.24 s = 240 steps of 1 ms):
  1. at the takeoff of beat k the hand of that beat checks its ball: it must rest in this funnel
     (a catch) or the run has a drop; the ball then leaves with throw a_k;
  2. the hand replans its next cycle (takeoff to takeoff, 0.48 s) from its measured joint state
     and the touchdown of its next ball predicted ballistically from that ball's simulated
     position and velocity (simulated time stands still while it plans);
  3. the plan is sampled once for the whole cycle on the 1 ms grid, and the controller steps the
     physics through the beat with joint torques only.
Floor hits are checked every few steps; everything else is judged at takeoffs by the physics.

Sync patterns (`(4,4)`): both hands take off at the same instant, every other beat; the beat's slots
(sim/timeline.py: right hand even, left odd) are handled together: both catch and throw first, then both
plan, so that each plan sees the ball the other hand has just released.
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass
from typing import Any

import mujoco
import numpy as np

from juggling_studio.planner.constraints import places_throws
from juggling_studio.robot.scene import SceneParams
from juggling_studio.siteswap.notation import Siteswap
from juggling_studio.siteswap.states import state_to_str
from juggling_studio.siteswap.sync.notation import is_sync_text
from juggling_studio.siteswap.throws import is_crossing_even, throw_height
from juggling_studio.siteswap.timing import GRAVITY, Timing, hand_of_beat
from juggling_studio.sim.contacts import BallEncounters, ContactMaps, set_ball_contacts
from juggling_studio.sim.controller import ComputedTorque, discrete_reference
from juggling_studio.sim.scene import BALL_RADIUS, SIDES, Scene, load_scene
from juggling_studio.sim.schedule import MAX_HEIGHT, ThrowStream
from juggling_studio.sim.start import ArmKinematics, ballistic, sync_virtual_past, virtual_past
from juggling_studio.sim.stats import PlanLike, RunStats
from juggling_studio.sim.sync_schedule import SyncThrowStream
from juggling_studio.sim.timeline import VanillaTimeline, timeline_for
from juggling_studio.sim.world import LIMITS_PRESET, World, WorldOptions, apply_torque_limits

IN_HAND = 0.02  # m: ball centre within this of the hand site = resting in the funnel
WRONG_HAND = 0.03
FLOOR_Z = BALL_RADIUS + 0.01
# A ball whose centre came this close to the site touched the funnel: the rim edge's distance from
# the site (50 mm radius, ~25 mm above a resting ball's centre: 55.8 mm) plus the ball radius.
_P = SceneParams()
RIM_REACH = math.hypot(_P.funnel_diameter / 2, _P.rim_axial - _P.ball_centre_axial) + BALL_RADIUS
FLIGHT_GUARD = 0.04  # s after takeoff before a contact counts as mid-flight (the ball is leaving)
APPROACH_GUARD = 0.06  # s before touchdown from which a contact is the catch's (rim) business
LAUNCH_CLEARANCE = 0.15  # m from both hand sites for a flight to count as free (launch errors)
CHECK_EVERY = 20  # steps between floor / in-hand checks (cheap: vectorized over the balls)
EVENTS_KEPT = 10_000  # events kept for a poller between polls (a few minutes of juggling)
TIMING = Timing()
_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL)
T_TD = TIMING.t_cycle - TIMING.dwell  # nominal touchdown, in cycle time (0.24 s)


@dataclass
class SimEvent:
    kind: str  # "throw" | "catch" | "drop"
    time: float
    beat: int
    hand: str
    ball: int | None
    throw: int | None
    reason: str | None = None


@dataclass
class Drop:
    time: float
    beat: int
    ball: int
    throw: int  # the height of the throw that failed to arrive
    thrown_beat: int
    hand: str  # the hand that should have caught it
    reason: str
    kind: str = "drop"  # "drop" (a ball's), "planning" (no plan for a cycle) or "physics" (diverged)


@dataclass
class Flight:
    """A ball's current throw: from slot `thrown` to slot `due` (touchdown one dwell earlier; a slot is a
    beat in vanilla, sim/timeline.py)."""

    ball: int
    throw: int | str   # a robot throw: a vanilla height, or a sync crossing even "4x"
    thrown: int
    due: int
    seen_in_hand: bool = False
    closest: float = float("inf")
    last_rel: np.ndarray | None = None  # ball minus catching-hand position at the previous check
    hit: tuple[float, str] | None = None  # first arm/funnel contact in mid-flight: (time, side)
    left_hand: bool = False  # seen out of its thrower's funnel, touching no arm (it flew)


def switch_points(side: str) -> tuple[np.ndarray, np.ndarray]:
    """Nominal (takeoff, touchdown) points of a hand: the robot package's contact switches."""
    from juggling_studio.robot import switches

    return switches.takeoff_pos(side), switches.touchdown_pos(side)


_PLANNERS: dict[tuple[str, int, bool, str | None], tuple[Any, dict]] = {}


def default_planner_factory(preset: str, compiled: str | None = None, sync: bool = False) -> Callable[[str], Any]:
    """Real planners, one per hand and thread, built once (loading the compiled solver takes
    seconds). Why the library reset: the planner keeps the first solution of each throw combination
    as a warm start; starting every session from the same library snapshot keeps a run a function
    of its configuration and seed (a library saved to disk in between still changes it). `sync`: a
    sync session's planners hold the sync triples' library too (built once, ~40 s a hand, then cached)."""

    def make(side: str) -> Any:
        from juggling_studio.planner.dynamics_constraints import needs_limits, planner_for_preset

        # `compiled` is in the key: the live view's "background" planners (SX-evaluated until the compiled
        # library is built, whose last bits differ) are never handed to a run that expects compiled ones.
        key = (side, threading.get_ident(), needs_limits(preset), compiled)
        if key not in _PLANNERS:
            planner = planner_for_preset(side, preset, compiled=compiled)  # full+limits: its own problem
            _PLANNERS[key] = (planner, dict(getattr(planner, "library", {})))
        planner, snapshot = _PLANNERS[key]
        if sync and hasattr(planner, "has_sync_library") and not planner.has_sync_library(preset):
            planner.library = dict(snapshot)
            planner.build_library(preset, sync=True)   # adds the sync triples only: vanilla keys keep theirs
            snapshot = dict(planner.library)
            _PLANNERS[key] = (planner, snapshot)
        if hasattr(planner, "library"):
            planner.library = dict(snapshot)
        return planner

    return make


def long_cycle_planner(side: str, preset: str) -> Any:
    """The planner of a switch's 0.72 s cycle (planner.timing.LONG_GRID), one per hand and thread, its library
    reset to the snapshot it was built with (as `default_planner_factory` does): its triples are solved from the
    LQ guess on first use and saved, so a run is the same whether it found them on disk or made them."""
    from juggling_studio.planner.solver import Planner
    from juggling_studio.planner.timing import LONG_GRID

    key = (side, threading.get_ident(), "long", None)
    if key not in _PLANNERS:
        planner = Planner(side, grid=LONG_GRID)
        _PLANNERS[key] = (planner, dict(planner.library))
    planner, snapshot = _PLANNERS[key]
    planner.library = dict(snapshot)
    return planner


class Juggler:
    """One juggling session on one MuJoCo scene. Thread-safe: every public method takes the lock."""

    def __init__(self, preset: str = "full", seed: int = 0, scene: Scene | None = None,
                 planner_factory: Callable[[str], Any] | None = None,
                 disabled: Iterable[str] = (), ball_collisions: bool = False,
                 world: WorldOptions | None = None, sync: bool = False) -> None:
        """`sync`: the session juggles sync patterns, so the default planners load (or build) the sync
        triples' warm-start library too."""
        world = world or WorldOptions()
        if world.torque_limits and preset in ("full", "full+avoid"):
            # the robot's limits in the scene need a planner that keeps to them
            preset = LIMITS_PRESET + preset[len("full"):]
        self.preset, self.seed = preset, seed
        self.ball_collisions = ball_collisions
        self.disabled = frozenset(disabled)
        self.scene = scene or load_scene()
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.h = float(self.model.opt.timestep)
        self.spb = int(round(TIMING.beat / self.h))
        if abs(self.spb * self.h - TIMING.beat) > 1e-9:
            raise ValueError(f"timestep {self.h} does not divide the beat {TIMING.beat} s")
        self.controller = ComputedTorque(self.scene, self.data)
        self.world = World(world, self.h)  # issue 12's options: no-ops when off (sim/world.py)
        if world.torque_limits:
            apply_torque_limits(self.model, self.scene.arm_act, self.scene.order)
        self._ctrlrange = self.model.actuator_ctrlrange[self.scene.arm_act].copy()
        self.kin = {s: ArmKinematics(self.scene, s) for s in SIDES}
        self.contact_maps = ContactMaps(self.scene)
        self.points = {s: switch_points(s) for s in SIDES}
        self.timeline = VanillaTimeline(TIMING, self.spb)   # the session's (_begin): sync or vanilla
        factory = planner_factory or default_planner_factory(preset, sync=sync)
        self.planners = {s: factory(s) for s in SIDES}
        self.long_planners: dict[str, Any] = {}   # a switch's 0.72 s cycles (made on first use)
        self._long_factory: Callable[[str], Any] = lambda side: long_cycle_planner(side, preset)
        self.lock = threading.RLock()
        self.encounters = BallEncounters(self.contact_maps, [], ball_collisions)
        self.avoid = places_throws(preset, self.disabled)  # ball-ball avoidance: throws placed (planner/avoidance.py)
        self.placer: Any = None
        self.stream: ThrowStream | None = None
        # the newest events for a poller (the live view drains them every frame); a run that never polls
        # keeps only these: unbounded, they grew a million-catch walk by ~300 bytes a catch
        self._events: deque[SimEvent] = deque(maxlen=EVENTS_KEPT)
        self.pattern: str | None = None
        self._make_stream: Callable[[], ThrowStream] | None = None
        self.recorder: Any = None  # a run's trajectory recorder (sim/recorder.py), sampled every chunk

    # ------------------------------------------------------------------ public API
    @staticmethod
    def _parse(pattern: str) -> tuple[Any, type]:
        """The parsed pattern of either notation and the stream class that juggles it."""
        if is_sync_text(pattern):
            from juggling_studio.siteswap.sync.pattern import SyncSiteswap

            return SyncSiteswap.parse(pattern), SyncThrowStream
        return Siteswap.parse(pattern), ThrowStream

    def start(self, pattern: str) -> None:
        """Start (or restart) juggling a pattern, vanilla or sync: ground state, the shortest entry, then its loop."""
        siteswap, stream_class = self._parse(pattern)
        target = str(siteswap)

        def make() -> ThrowStream:
            stream = stream_class(siteswap.balls)
            stream.request_pattern(target)
            return stream

        self.start_stream(make, target)

    def start_stream(self, make_stream: Callable[[], ThrowStream], label: str) -> None:
        """Start from the ground state with a throw stream made by `make_stream` (runs: walks,
        sequences); `restart()` calls it again for a clean start."""
        with self.lock:
            stream = make_stream()
            self._check_balls(stream.balls)
            self.pattern, self._make_stream = label, make_stream
            self._begin(stream)

    def restart(self) -> None:
        """A clean start of the current session after a drop: ground state again, same target."""
        with self.lock:
            if self._make_stream is None:
                raise RuntimeError("nothing to restart: call start() first")
            self._begin(self._make_stream())

    def request_pattern(self, pattern: str) -> list:
        """Shortest transition from the state after the committed throws, then the pattern's loop.
        A pattern with another ball count, or of the other notation, starts afresh (a transition keeps
        the balls, and the hands' phases: vanilla and sync differ by half a cycle in the left hand's)."""
        siteswap, stream_class = self._parse(pattern)
        with self.lock:
            if self.stream is None or siteswap.balls != self.stream.balls or not isinstance(self.stream, stream_class):
                self.start(str(siteswap))
                return []
            throws = self.stream.request_pattern(str(siteswap))
            target = str(siteswap)

            def make() -> ThrowStream:
                stream = stream_class(siteswap.balls)
                stream.request_pattern(target)
                return stream

            self.pattern, self._make_stream = target, make
            return throws

    def request_state(self, state: str) -> list[int]:
        with self.lock:
            self._require_stream()
            return self.stream.request_state(state)  # type: ignore[union-attr]

    def advance(self, sim_seconds: float) -> None:
        """Physics, control and planning for `sim_seconds` of simulated time (stops at a drop)."""
        with self.lock:
            self._require_stream()
            end = self.step + int(round(sim_seconds / self.h))
            while self.step < end and not self.drops:
                if self.step == self.timeline.step(self.beat):
                    self._on_beat()
                    if self.drops:
                        break
                stop = min(end, self.timeline.step(self.beat))
                self._run_steps(stop - self.step)

    def run_until(self, should_continue: Callable[[], bool]) -> None:
        """Advance beat by beat while `should_continue()` and no drop (runs use this)."""
        while should_continue() and not self.drops:
            self.advance(TIMING.beat)

    @property
    def time(self) -> float:
        return self.step * self.h

    @property
    def current_state(self) -> str:
        """The siteswap state before the next takeoff (leftmost = that beat)."""
        with self.lock:
            mask = 0
            if self.timeline.sync_at(self.beat):   # a sync state: bit 2j + hand (left 0), j throw pairs on
                from juggling_studio.siteswap.sync.states import sync_state_to_str

                first = self.timeline.first_slot(self.beat)
                for slot in self.due:
                    mask |= 1 << (slot - first - slot % 2 + (slot % 2 == 0))
                return f"[{sync_state_to_str(mask, self.stream.width)}]"  # type: ignore[union-attr]
            for beat, _ball in self.due.items():
                mask |= 1 << (beat - self.beat)
            return f"[{state_to_str(mask, MAX_HEIGHT)}]"

    @property
    def upcoming_throws(self) -> list[tuple[int, str, int]]:
        """(beat, hand, throw) of the committed throws not yet made."""
        with self.lock:
            return [(b, hand_of_beat(b), a) for b, a in sorted(self.throws.items()) if b >= self.beat]

    @property
    def current_plans(self) -> dict[str, PlanLike]:
        with self.lock:
            return dict(self.plans)

    def poll_events(self) -> list[SimEvent]:
        with self.lock:
            out = list(self._events)
            self._events.clear()
            return out

    @property
    def events(self) -> list[SimEvent]:
        """Catch, drop and throw events since the last poll (reading clears them)."""
        return self.poll_events()

    def ball_arcs(self, dt: float = 0.02) -> dict[int, np.ndarray]:
        """Ballistic arcs (points, (n, 3)) of the balls in flight from now to their touchdown."""
        with self.lock:
            out = {}
            now = self.time
            for ball, fl in self.flights.items():
                t_td = self._touchdown_time(fl)
                if t_td <= now or self.timeline.step(fl.thrown) >= self.step:
                    continue
                p, v = self._ball_state(ball)
                ts = np.arange(0.0, t_td - now + 1e-9, dt)
                out[ball] = p + v * ts[:, None] + 0.5 * GRAVITY * ts[:, None] ** 2
            return out

    # ------------------------------------------------------------------ set-up
    def _check_balls(self, balls: int) -> None:
        if balls > self.scene.n_balls:
            raise ValueError(f"{balls} balls but the scene has {self.scene.n_balls}")

    def _require_stream(self) -> None:
        if self.stream is None:
            raise RuntimeError("call start(pattern) first")

    def _begin(self, stream: ThrowStream) -> None:
        """Reset the physics once to the running start (see server/juggling_studio/sim/start.py)."""
        self.stream = stream
        b = stream.balls
        m, d = self.model, self.data
        self._park_unused(b)
        mujoco.mj_resetData(m, d)
        self.step = 0
        self.beat = 0
        self.catches = 0
        self.drops: list[Drop] = []
        self._events.clear()
        sync = getattr(stream, "sync", False)
        if sync and self.avoid:
            raise ValueError("ball-clearance (the avoidance of presets '...+avoid') places the throws of vanilla "
                             "patterns only: juggle a sync pattern with a preset without it, e.g. 'full'")
        # a stream between the notations has its own timeline (sim/between.py: switches it decides)
        own = getattr(stream, "timeline", None)
        self.timeline = own(TIMING, self.spb) if own is not None else timeline_for(sync, TIMING, self.spb)
        self.throws: dict[int, int | str] = {k: stream.next_throw() for k in range(3)}
        # the virtual past before t = 0 (start.virtual_past): ball j is due (thrown next) at beat j,
        # thrown at a virtual beat < 0 with a throw the arms can make (never the 1-ball cascade's 1);
        # in sync at slot j (the right-heavy ground state: slots 0..b-1), after a sync ground loop
        past = (sync_virtual_past(b, stream.max_height, self.timeline.lands) if sync
                else virtual_past(b, stream.max_height))
        self.placer = self._place_start(past, stream.max_height) if self.avoid else None
        self.due: dict[int, int] = {j: j for j in range(b)}
        self.flights: dict[int, Flight] = {j: Flight(j, past.throw_of(j), past.thrown(j), j) for j in range(b)}
        self.active = list(range(b))
        self.encounters = BallEncounters(self.contact_maps, self.active, self.ball_collisions)
        self.controller.after_step = self.encounters.after_step if self.ball_collisions else None
        self.plans: dict[str, PlanLike] = {}
        self.ref: dict[str, tuple[int, np.ndarray, np.ndarray, np.ndarray]] = {}
        self.stats = RunStats()
        self.plan_wall = 0.0
        self.world.reset()
        self.controller.max_error = 0.0
        # right hand: takeoff of beat 0 (throw a_0) with its ball moving along
        a0 = self.throws[0]
        q_r, qd_r, qdd_r = self._takeoff_state("right", 0, a0)
        self._start_left = None
        if sync:   # the left hand too: at its takeoff of slot 1, at t = 0, planned at that slot like the right
            self._start_left = self._takeoff_state("left", 1, self.throws[1])
            q_l, qd_l, qdd_l = self._start_left
            self._write_start({"right": (q_r, qd_r - 0.5 * self.h * qdd_r), "left": (q_l, qd_l - 0.5 * self.h * qdd_l)},
                              past, {0: ("right", q_r, qd_r), 1: ("left", q_l, qd_l)})
            self._start_right = (q_r, qd_r, qdd_r)
            return
        # left hand: its virtual takeoff at beat -1, cycle planned to its beat-1 takeoff
        prev_l = past.at(-1)
        q_l, qd_l, qdd_l = self._takeoff_state("left", -1, prev_l)
        incoming_l = None
        if b > 1:  # the ball the left hand catches at t = 0, on its arc at the cycle's start
            incoming_l = self._arc_at(self._nominal_arc(past.thrown(1), past.throw_of(1)), -TIMING.beat)
        try:
            plan_l = self._plan("left", q_l, qd_l, qdd_l, prev=prev_l, nxt=self.throws[1], incoming=incoming_l,
                                inc_throw=past.throw_of(1) if b > 1 else None, others=[], beat=1)
            self._require_converged(plan_l, prev_l, past.throw_of(1) if b > 1 else 0, self.throws[1])
            self._set_reference("left", plan_l, start_step=-self.spb, q_before=None)
        except Exception as exc:  # noqa: BLE001 - the run ends with its reason before anything moves
            self._fail(None, "left", f"planning failed: {type(exc).__name__}: {exc}")
            return
        ql0, qdl0, _ = self.ref_rows("left", 0)
        self._write_start({"right": (q_r, qd_r - 0.5 * self.h * qdd_r), "left": (ql0, qdl0)}, past,
                          {0: ("right", q_r, qd_r)})
        self._start_right = (q_r, qd_r, qdd_r)

    def _write_start(self, side_q: dict, past, in_hand: dict[int, tuple]) -> None:
        """Write the start state (the only write of arm/ball state in a session): the arms' joints, the
        balls `in_hand` (ball -> (side, q, qd)) resting in their funnels and moving with them, the others
        on their arcs from the virtual past."""
        d = self.data
        for s, (q, qd) in side_q.items():
            sl = self.scene.side_dofs(s)
            d.qpos[self.scene.arm_qpos[sl]] = q
            d.qvel[self.scene.arm_dof[sl]] = qd
        for j in range(self.stream.balls):  # type: ignore[union-attr]
            p, v = self._arc_at(self._nominal_arc(past.thrown(j), past.throw_of(j)), 0.0)
            if j in in_hand:  # resting in the hand at its takeoff: moving with the hand
                # 0.5 mm off the funnel floor along e_h: set exactly at the site, the floor contact
                # kicked it by ~6 N for 2 ms (0.1 m/s: a first 9 landed 28 cm off, 744/9/97/633 dropped)
                side, q, qd = in_hand[j]
                site, e_h = self.kin[side].pose(q)
                p, v = site + 5e-4 * e_h, self.kin[side].jacobian(q) @ qd
            self._set_ball(j, p, v)
            if j not in in_hand:  # the virtual past's balls in flight: their tracks start from their arcs
                self.world.thrown(j, 0.0, p, v)
        mujoco.mj_forward(self.model, d)

    def _park_unused(self, balls: int) -> None:
        """Take the balls this session does not juggle out of the physics: they keep their parking
        place (the model's qpos0), with no contacts and no gravity. Why: resting on the floor, the
        unused balls of a 3-ball pattern were a third of the collision work of every step.

        Ball-ball contacts are off unless `ball_collisions` (choice, docs/simulation.md): the paper's
        ball schedule ignores inter-ball collisions, and in this scene an incoming 3 crosses the
        thrower's takeoff point just as that hand sends up a 4 (423, and every start into a pattern
        whose first throw is even). Removing the bits a ball's contype shares with its conaffinity
        keeps ball-floor and ball-robot contacts and drops ball-ball; adding them puts ball-ball in."""
        sc = self.scene
        if not hasattr(self, "_ball_contact0"):
            self._ball_contact0 = [(int(self.model.geom_contype[g]), int(self.model.geom_conaffinity[g]))
                                   for g in sc.ball_geom]
        set_ball_contacts(sc, balls, self.ball_collisions, self._ball_contact0)

    def _place_start(self, past: Any, max_height: int) -> Any:
        """A new session's throw placer, with the virtual past and the three committed throws placed
        in beat order (as a running juggler would have placed them)."""
        from juggling_studio.planner.avoidance import ThrowPlacer

        placer = ThrowPlacer(max_height)
        for beat in range(-len(past.loop) - max(past.loop), 0):
            placer.place(beat, past.at(beat))
        for beat in sorted(self.throws):
            placer.place(beat, self.throws[beat])
        return placer

    def _takeoff_arc(self, beat: int) -> Any:
        """The placed takeoff of the throw of `beat` as the planner takes it (None: the nominal one)."""
        if self.placer is None or self.placer.placement(beat) is None:
            return None
        from juggling_studio.planner import BallArc

        p, v = self._takeoff(beat, self.placer.placed[beat][0])
        return BallArc(TIMING.t_cycle, p, v)

    def _takeoff_state(self, side: str, beat: int, throw: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint state at the end of an ideal throw: the planner's own when it has one (so the first
        cycle starts where its warm starts were made), else from the hand kinematics (a 0-throw: at
        rest in the pose of a 2)."""
        nominal = getattr(self.planners[side], "nominal_start", None)
        if nominal is not None:
            placed = self._takeoff_arc(beat)
            out = nominal(throw) if placed is None else nominal(throw, placed)
            return tuple(np.asarray(x, float).copy() for x in out)  # type: ignore[return-value]
        if throw == 0:
            q, _, _ = self.kin[side].takeoff_state(*self._takeoff(beat, 2))
            return q, np.zeros_like(q), np.zeros_like(q)
        return self.kin[side].takeoff_state(*self._takeoff(beat, throw))

    def _takeoff(self, beat: int, throw: int | str) -> tuple[np.ndarray, np.ndarray]:
        """Takeoff point and velocity (eq. 1) of `throw` at slot `beat`: nominal, or as placed."""
        placed = self.placer.placement(beat) if self.placer is not None else None
        if placed is not None:
            return np.array(placed.takeoff), placed.velocity(throw, TIMING)
        side = hand_of_beat(beat)
        catcher = hand_of_beat(self.timeline.lands(beat, throw))
        if is_crossing_even(throw):   # a sync crossing flies in front of or behind the points (robot/switches.py)
            from juggling_studio.robot import switches

            to, td = switches.takeoff_pos(side, throw), switches.touchdown_pos(catcher, throw)
        else:
            to, td = self.points[side][0], self.points[catcher][1]
        return to, TIMING.takeoff_velocity(throw_height(throw), to, td)

    def _touchdown_point(self, side: str, throw: int | str, ball: int | None = None) -> np.ndarray:
        """Where an incoming `throw` caught by `side` was aimed: the nominal touchdown point, or where
        the avoidance placed `ball`'s throw."""
        placed = (self.placer.placement(self.flights[ball].thrown)
                  if self.placer is not None and ball is not None else None)
        if placed is not None:
            return np.array(placed.touchdown)
        if is_crossing_even(throw):
            from juggling_studio.robot import switches

            return switches.touchdown_pos(side, throw)
        return self.points[side][1]

    def _nominal_arc(self, beat: int, throw: int | str) -> tuple[float, np.ndarray, np.ndarray]:
        p, v = self._takeoff(beat, throw)
        return self.timeline.time(beat), p, v

    @staticmethod
    def _arc_at(arc: tuple[float, np.ndarray, np.ndarray], t: float) -> tuple[np.ndarray, np.ndarray]:
        t0, p, v = arc
        return ballistic(p, v, t - t0)

    def _set_ball(self, ball: int, p: np.ndarray, v: np.ndarray) -> None:
        a, dof = self.scene.ball_qpos[ball], self.scene.ball_dof[ball]
        self.data.qpos[a:a + 3] = p
        self.data.qpos[a + 3:a + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qvel[dof:dof + 3] = v
        self.data.qvel[dof + 3:dof + 6] = 0.0

    # ------------------------------------------------------------------ planning
    def _plan(self, side: str, q0, qd0, qdd0, prev: int, nxt: int, incoming, inc_throw: int | None,
              others: list, beat: int, long: bool = False) -> PlanLike:
        """Plan the cycle of `side` that ends with the takeoff of `beat` (throw `nxt`); `long`: a switch's
        0.72 s cycle, planned by the long-cycle planner."""
        from juggling_studio.planner import BallArc, CycleRequest  # the planner package is heavy: load on use

        arc = BallArc(0.0, incoming[0], incoming[1]) if incoming is not None else None
        # The schedule knows the incoming throw's height; a planner that takes it need not infer it
        # from the fall speed (which misreads a ball slowed by a rim hit, e.g. as a 1).
        extra = {"incoming_throw": inc_throw} if "incoming_throw" in CycleRequest.__dataclass_fields__ else {}
        placed = self._takeoff_arc(beat)
        if placed is not None:
            extra["takeoff"] = placed
        req = CycleRequest(side=side, q0=np.asarray(q0, float), qd0=np.asarray(qd0, float),
                           qdd0=np.asarray(qdd0, float), prev_throw=prev, next_throw=nxt, incoming=arc,
                           others=[BallArc(0.0, p, v) for p, v in others], preset=self.preset,
                           disabled=self.disabled, **extra)
        t0 = time.perf_counter()
        try:
            if long and side not in self.long_planners:
                self.long_planners[side] = self._long_factory(side)
            plan = (self.long_planners if long else self.planners)[side].plan(req)
        finally:
            self._last_plan_wall = time.perf_counter() - t0
            self.plan_wall += self._last_plan_wall
        self.stats.plan(plan)
        return plan

    @staticmethod
    def _require_converged(plan: PlanLike, prev: int, incoming: int, nxt: int) -> None:
        """An unconverged plan is no plan: executed, one had 2000 m/s^2 swings and sent the hand half a
        metre off its catch (walk seed 1, a (2, 2, 8) cycle)."""
        if not plan.success:
            raise RuntimeError(f"{getattr(plan, 'status', 'no solution')} for the cycle ({prev}, {incoming}, "
                               f"{nxt}), largest violation {getattr(plan, 'max_violation', float('nan')):.2g}")

    def _set_reference(self, side: str, plan: PlanLike, start_step: int, q_before: np.ndarray | None) -> None:
        """Sample the whole cycle once on the step grid (see controller.discrete_reference)."""
        # the cycle's steps (0.48 s, or a switch's 0.72 s), with a planning latency the plan past its end too
        n = int(round(getattr(plan, "duration", TIMING.t_cycle) / self.h)) + self.world.extra_steps
        ts = np.arange(-1, n + 1) * self.h
        q, _, _ = plan.sample_many(ts)
        q0, qd0, qdd0 = plan.sample_many(np.array([0.0]))
        # the plan holds its start before t = 0; the discrete chain needs the true past point
        q[0] = q0[0] - self.h * qd0[0] + 0.5 * self.h ** 2 * qdd0[0] - self.h ** 3 / 6 * plan.jerk[0]
        rq, rqd, rqdd = discrete_reference(q, self.h)
        if not np.all(np.isfinite(rqdd)):
            raise ValueError("the plan is not finite")
        if self.world.extra_steps and side in self.ref and start_step == self.step:
            # planning latency: the previous reference drives the arm until the new plan is computed
            lat = self.world.latency_steps_of(self._last_plan_wall)
            for new, old in zip((rq, rqd, rqdd), self._ref_block(side, start_step, lat)):
                new[:lat] = old
        self.ref[side] = (start_step, rq, rqd, rqdd)
        self.plans[side] = plan

    def ref_rows(self, side: str, step: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference (q, qd, qdd) of a hand at a step."""
        start, rq, rqd, rqdd = self.ref[side]
        i = step - start
        return rq[i], rqd[i], rqdd[i]

    def _ref_block(self, side: str, step: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        start, rq, rqd, rqdd = self.ref[side]
        i = step - start
        return rq[i:i + count], rqd[i:i + count], rqdd[i:i + count]

    # ------------------------------------------------------------------ the beat
    def _ball_state(self, ball: int) -> tuple[np.ndarray, np.ndarray]:
        a, dof = self.scene.ball_qpos[ball], self.scene.ball_dof[ball]
        return self.data.qpos[a:a + 3].copy(), self.data.qvel[dof:dof + 3].copy()

    def _site(self, side: str) -> np.ndarray:
        return self.data.site_xpos[self.scene.hand_site[side]]

    def _on_beat(self) -> None:
        """The takeoffs of this instant: one slot in vanilla, both hands' in sync. Every hand catches and
        throws before any plans, so that a plan sees the balls the other hand has just released."""
        slots = self.timeline.slots_at(self.beat)
        released: list[int | None] = []
        for k in slots:
            released.append(self._catch_and_throw(k))
            if self.drops:
                return
        for k, ball in zip(slots, released):
            self._plan_next(k, ball, [b for b in released if b is not None and b != ball])
            if self.drops:
                return
            self.beat += 1

    def _catch_and_throw(self, k: int) -> int | None:
        """Slot k's hand: its due ball must rest in its funnel (a catch) or the run has a drop; the ball then
        leaves with the slot's throw. Returns the ball thrown (None for an empty hand)."""
        side = hand_of_beat(k)
        other = "left" if side == "right" else "right"
        now = self.time
        a = self.throws.pop(k)
        if self.timeline.is_hole(k):   # no takeoff here (a switch to sync): the hand is mid-cycle, holding
            return None
        ball = self.due.pop(k, None)
        if ball is not None:
            fl = self.flights[ball]
            p, _ = self._ball_state(ball)
            dist = float(np.linalg.norm(p - self._site(side)))
            never_left = fl.thrown >= 0 and not fl.left_hand
            if dist < IN_HAND and not never_left:
                if fl.thrown < 0:  # the start's virtual throws are not catches
                    pass
                elif fl.hit is not None:  # in the funnel, but not a clean catch: reported apart
                    self.stats.touched(fl.throw, caught=True)
                    self._events.append(SimEvent("touched", now, k, side, ball, fl.throw,
                                                 f"touched by the {fl.hit[1]} arm in flight at t = {fl.hit[0]:.2f} s"))
                else:
                    self.catches += 1
                    self.stats.catch(fl.throw)
                    self._events.append(SimEvent("catch", now, k, side, ball, fl.throw))
            elif never_left and dist < IN_HAND:
                self._drop(ball, side, f"never left the {hand_of_beat(fl.thrown)} hand (its {fl.throw}-throw failed)")
                return None
            else:
                if p[2] < FLOOR_Z:
                    reason = "hit the floor"
                elif np.linalg.norm(p - self._site(other)) < WRONG_HAND:
                    reason = f"landed in the wrong hand ({other})"
                elif fl.hit is not None:
                    self.stats.touched(fl.throw, caught=False)
                    reason = f"hit by the {fl.hit[1]} arm in flight at t = {fl.hit[0]:.2f} s"
                elif fl.seen_in_hand:
                    reason = "bounced out of the funnel"
                elif fl.closest < RIM_REACH:
                    reason = f"bounced off the funnel rim (closest {1000 * fl.closest:.0f} mm)"
                else:
                    reason = f"missed the funnel (closest {1000 * fl.closest:.0f} mm)"
                self._drop(ball, side, reason)
                return None
            lands = self.timeline.lands(k, a)
            self.due[lands] = ball
            self.flights[ball] = Flight(ball, a, k, lands)
            self.world.thrown(ball, now, *self._takeoff(k, a))
            self._events.append(SimEvent("throw", now, k, side, ball, a))
        return ball

    def _plan_next(self, k: int, ball: int | None, beside: list[int]) -> None:
        """Slot k's hand plans its next cycle (to its next takeoff: slot k + 2, or k + 4 over a switch's hole)
        from its measured state; `beside`: the balls the other hand released at this instant (sync), which its
        plan must keep clear of too."""
        if self.timeline.is_hole(k):
            return
        side = hand_of_beat(k)
        now = self.time
        a = self.flights[ball].throw if ball is not None else 0
        self._measure_launches(k, now)
        # commit the throws up to the hand's next takeoff (two beats ahead): the hand plans for it now
        # (the stream hands out one throw per slot, from slot 0: the start commits slots 0..2 at once, and in sync
        # the other slot of this instant is already thrown)
        nt = self.timeline.next_takeoff(k)
        for j in range(self.stream.handed_out, nt + 1):  # type: ignore[union-attr]
            self.throws[j] = self.stream.next_throw()  # type: ignore[union-attr]
            if self.placer is not None:
                self.placer.place(j, self.throws[j])
        nxt = self.throws[nt]
        inc_ball = self.due.get(nt)
        incoming = self._ball_state(inc_ball) if inc_ball is not None else None
        inc_throw = self.flights[inc_ball].throw if inc_ball is not None else None
        if incoming is not None:
            pred, _ = ballistic(incoming[0], incoming[1], T_TD)
            self.stats.touchdown(inc_throw, float(np.linalg.norm(
                pred - self._touchdown_point(side, inc_throw, inc_ball))))
            incoming = self._seen(inc_ball, now, incoming)  # what the camera made of it (exact when off)
        # the other balls in flight (for premature-contact avoidance), the one just thrown first
        first = self.timeline.first_slot(k)
        others = [self._seen(b, now) for b in self.active if b not in (inc_ball, ball)
                  and self.flights[b].thrown < first and now < self._touchdown_time(self.flights[b])]
        for b in reversed(beside):
            if b != inc_ball:
                others.insert(0, self._seen(b, now))
        if ball is not None and ball != inc_ball:
            others.insert(0, self._seen(ball, now))
        start = {0: self._start_right, 1: self._start_left}.get(k)
        if start is not None:
            q0, qd0, qdd0 = start
        else:
            sl = self.scene.side_dofs(side)
            q0 = self.data.qpos[self.scene.arm_qpos[sl]].copy()
            _, _, qdd0 = self.ref_rows(side, self.step - 1)  # the acceleration the arm was commanded
            # MuJoCo's qvel is the backward-difference velocity: shift it to the continuous one
            qd0 = self.data.qvel[self.scene.arm_dof[sl]].copy() + 0.5 * self.h * qdd0
        self.stats.combo(a, inc_throw or 0, nxt)
        culprit = inc_ball if inc_ball is not None else ball
        try:
            long = self.timeline.time(nt) - self.timeline.time(k) > 1.25 * TIMING.t_cycle
            plan = self._plan(side, q0, qd0, qdd0, prev=a, nxt=nxt, incoming=incoming, inc_throw=inc_throw,
                              others=others, beat=nt, long=long)
            self._require_converged(plan, a, inc_throw or 0, nxt)
            self._set_reference(side, plan, start_step=self.step, q_before=None)
        except Exception as exc:  # noqa: BLE001 - a run ends with a result that says why, never a traceback
            self._fail(culprit, side, f"planning failed: {type(exc).__name__}: {exc}")

    def _seen(self, ball: int, now: float, exact: tuple[np.ndarray, np.ndarray] | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """A ball's state as the planner gets it: MuJoCo's, or the tracker's estimate (sim/world.py)."""
        exact = exact if exact is not None else self._ball_state(ball)
        if not self.world.tracking:
            return exact
        fl = self.flights[ball]
        return self.world.estimate(now, ball, exact, self._arc_at(self._nominal_arc(fl.thrown, fl.throw), now))

    def _measure_launches(self, k: int, now: float) -> None:
        """Each ball thrown one beat ago, now in free flight: its launch velocity (the flight traced back
        to the takeoff) against the nominal v_TO (eq. 1), per throw height. Why: the contact release
        adds an error the planner does not model (~0.13 m/s for a 9, which then lands 25 cm off; the
        paper's Fig. 7 sees the same growth with height); this separates it from the flight itself."""
        sites = [self._site(s) for s in SIDES]
        measured = self.timeline.launch_slots(k)   # vanilla: one beat ago; sync: the previous instant
        for b in self.active:
            fl = self.flights[b]
            if fl.thrown not in measured or fl.thrown < 0 or throw_height(fl.throw) < 3 or fl.hit is not None:
                continue
            p, v = self._ball_state(b)
            if min(float(np.linalg.norm(p - site)) for site in sites) < LAUNCH_CLEARANCE:
                continue   # touching or about to touch a hand: not a free flight
            v_launch = v - GRAVITY * (now - self.timeline.time(fl.thrown))
            _, v_nominal = self._takeoff(fl.thrown, fl.throw)
            self.stats.launch(fl.throw, float(np.linalg.norm(v_launch - v_nominal)))

    def _touchdown_time(self, fl: Flight) -> float:
        return self.timeline.touchdown_time(fl.thrown, fl.due, fl.throw)

    def _fail(self, ball: int | None, side: str, reason: str, kind: str = "planning") -> None:
        """A failure that is not a ball's own (planning, physics): it ends the run like a drop and is
        reported as one, with its kind, so results can count drops and planning failures apart."""
        if ball is None or ball not in self.flights:
            self.drops.append(Drop(self.time, self.beat, -1, 0, self.beat, side, reason, kind))
            self._events.append(SimEvent("drop", self.time, self.beat, side, None, None, reason))
        else:
            self._drop(ball, side, reason, kind)

    def _drop(self, ball: int, side: str, reason: str, kind: str = "drop") -> None:
        fl = self.flights[ball]
        drop = Drop(self.time, self.beat, ball, fl.throw, fl.thrown, side, reason, kind)
        self.drops.append(drop)
        self._events.append(SimEvent("drop", self.time, self.beat, side, ball, fl.throw, reason))

    def _run_steps(self, n: int) -> None:
        """n physics steps under torque control, checking the balls every CHECK_EVERY steps."""
        order = self.scene.order
        while n > 0:
            c = min(n, CHECK_EVERY)
            rows = [self._ref_block(s, self.step, c) for s in order]
            q = np.concatenate([rows[0][0], rows[1][0]], axis=1)
            qd = np.concatenate([rows[0][1], rows[1][1]], axis=1)
            qdd = np.concatenate([rows[0][2], rows[1][2]], axis=1)
            if self.world.tracking:
                self._run_with_camera(q, qd, qdd)
            else:
                self.controller.run(q, qd, qdd)
            self.step += c
            self.world.check_saturation(self.data.ctrl[self.scene.act_slice], self._ctrlrange)
            n -= c
            self._sample_tracking_error()
            self._check_balls_now()
            if self.recorder is not None:
                self.recorder.sample(self)
            if self.drops:
                return

    def _run_with_camera(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> None:
        """The same steps as one controller.run, cut at the camera's frames to show it the balls in
        flight (cutting a block changes no number: the controller works row by row)."""
        base, i, guard = self.step, 0, int(round(FLIGHT_GUARD / self.h))
        sc = self.scene
        while i < len(q):
            frame = self.world.next_frame_step(base + i)
            j = min(len(q), frame - base)
            self.controller.run(q[i:j], qd[i:j], qdd[i:j])
            i = j
            if base + i == frame:
                t = frame * self.h
                for b in self.active:
                    fl = self.flights[b]
                    if self.timeline.step(fl.thrown) + guard <= frame and t < self._touchdown_time(fl):
                        self.world.observe(t, b, self.data.qpos[sc.ball_qpos[b]:sc.ball_qpos[b] + 3])

    def _sample_tracking_error(self) -> None:
        """Joint tracking error every CHECK_EVERY steps (the per-step check costs a numpy op a step)."""
        err = 0.0
        for s in self.scene.order:
            start, rq, _, _ = self.ref[s]
            i = self.step - start
            if i < len(rq):
                sl = self.scene.side_dofs(s)
                err = max(err, float(np.max(np.abs(self.data.qpos[self.scene.arm_qpos[sl]] - rq[i]))))
        self.controller.max_error = max(self.controller.max_error, err)

    def _scan_flight_contacts(self, now: float) -> set[tuple[int, str]]:
        """Remember a ball touched by an arm or funnel in mid-flight (what constraints (9)-(11) are
        for). Contacts last several milliseconds, so a scan every CHECK_EVERY steps sees most.
        Returns the (ball, side) pairs in contact now."""
        touching = set(self.contact_maps.ball_arm(self.data))
        for ball, side in touching:
            fl = self.flights.get(ball)
            if fl is None:
                continue
            t_off = self.timeline.time(fl.thrown)
            if fl.hit is None and t_off + FLIGHT_GUARD < now < self._touchdown_time(fl) - APPROACH_GUARD:
                fl.hit = (now, side)
                self.world.hit(ball)
        return touching

    def _check_balls_now(self) -> None:
        d, sc = self.data, self.scene
        now = self.time
        # after mj_step the body and site poses are those of the step's start (mj_step1 computed them
        # before the integration): at 9 m/s the hand site lagged its ball by 9 mm. Recompute (~5 us).
        mujoco.mj_kinematics(self.model, d)
        # MuJoCo resets the state by itself when it diverges: that must end the run, loudly
        if any(d.warning[w].number for w in _DIVERGED):
            self._fail(None, "right", "the physics diverged (MuJoCo reset the state)", kind="physics")
            return
        touching = self._scan_flight_contacts(now)
        self.encounters.check(np.array([d.qpos[sc.ball_qpos[b]:sc.ball_qpos[b] + 3] for b in self.active]))
        for b in self.active:
            z = d.qpos[sc.ball_qpos[b] + 2]
            fl = self.flights[b]
            if z < FLOOR_Z:
                how = (f"hit the floor after being hit by the {fl.hit[1]} arm in flight at t = {fl.hit[0]:.2f} s"
                       if fl.hit is not None else
                       "hit the floor after bouncing out of the funnel" if fl.seen_in_hand else
                       f"hit the floor after bouncing off the funnel rim (closest {1000 * fl.closest:.0f} mm)"
                       if fl.closest < RIM_REACH else "hit the floor")
                if fl.hit is not None:
                    self.stats.touched(fl.throw, caught=False)
                self._drop(b, hand_of_beat(fl.due), how)
                return
            thrown_step = self.timeline.step(fl.thrown)
            if not fl.left_hand and fl.thrown >= 0 and thrown_step < self.step:
                # out of the thrower's funnel and touching no arm: the ball flies (a failed even throw
                # stays in its funnel and would otherwise be "caught" at its due beat)
                thrower = hand_of_beat(fl.thrown)
                away = float(np.linalg.norm(d.qpos[sc.ball_qpos[b]:sc.ball_qpos[b] + 3] - self._site(thrower)))
                fl.left_hand = away > IN_HAND and not any(ball == b for ball, _ in touching)
            if now >= self._touchdown_time(fl) - 0.03 and thrown_step < self.step:
                rel = d.qpos[sc.ball_qpos[b]:sc.ball_qpos[b] + 3] - self._site(hand_of_beat(fl.due))
                dist = float(np.linalg.norm(rel))
                if fl.last_rel is not None:  # closest point of the straight path since the last check
                    seg = rel - fl.last_rel
                    u = float(np.clip(-np.dot(fl.last_rel, seg) / max(float(np.dot(seg, seg)), 1e-12), 0, 1))
                    fl.closest = min(fl.closest, float(np.linalg.norm(fl.last_rel + u * seg)))
                fl.last_rel = rel.copy()
                fl.closest = min(fl.closest, dist)
                if abs(now - self._touchdown_time(fl)) < 0.5 * self.h:  # checks fall on touchdowns
                    self.stats.catch_offset(fl.throw, dist)
                fl.seen_in_hand |= dist < IN_HAND


__all__ = ["Juggler", "SimEvent", "Drop", "RunStats", "asdict"]
