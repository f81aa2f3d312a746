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

import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import asdict
from typing import Any

import mujoco
import numpy as np

from juggling_studio.planner.constraints import places_throws
from juggling_studio.siteswap.notation import Siteswap
from juggling_studio.siteswap.states import state_to_str
from juggling_studio.siteswap.sync.notation import is_sync_text
from juggling_studio.siteswap.timing import GRAVITY, hand_of_beat
from juggling_studio.sim.ball_watch import (FLIGHT_GUARD, FLOOR_Z, IN_HAND, RIM_REACH, WRONG_HAND,
                                             BallWatch)
from juggling_studio.sim.contacts import BallEncounters, ContactMaps
from juggling_studio.sim.controller import ComputedTorque, discrete_reference
from juggling_studio.sim.events import Drop, Flight, SimEvent
from juggling_studio.sim.planners import default_planner_factory, long_cycle_planner, switch_points
from juggling_studio.sim.scene import SIDES, Scene, load_scene
from juggling_studio.sim.schedule import MAX_HEIGHT, ThrowStream
from juggling_studio.sim.session_start import SessionStart
from juggling_studio.sim.start import ArmKinematics, ballistic
from juggling_studio.sim.stats import PlanLike, RunStats
from juggling_studio.sim.sync_schedule import SyncThrowStream
from juggling_studio.sim.throw_geometry import TIMING, ThrowGeometry
from juggling_studio.sim.timeline import VanillaTimeline
from juggling_studio.sim.world import LIMITS_PRESET, World, WorldOptions, apply_torque_limits

CHECK_EVERY = 20  # steps between floor / in-hand checks (cheap: vectorized over the balls)
EVENTS_KEPT = 10_000  # events kept for a poller between polls (a few minutes of juggling)
T_TD = TIMING.t_cycle - TIMING.dwell  # nominal touchdown, in cycle time (0.24 s)


class Juggler(SessionStart, ThrowGeometry, BallWatch):
    """One juggling session on one MuJoCo scene. Thread-safe: every public method takes the lock. Its set-up,
    throw geometry and ball checks are mixins (sim/session_start.py, throw_geometry.py, ball_watch.py)."""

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
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            if long and side not in self.long_planners:
                self.long_planners[side] = self._long_factory(side)
            plan = (self.long_planners if long else self.planners)[side].plan(req)
        finally:
            self._last_plan_wall = time.perf_counter() - t0
            self.plan_wall += self._last_plan_wall
            self.plan_cpu += time.process_time() - c0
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


__all__ = ["Juggler", "SimEvent", "Drop", "Flight", "RunStats", "TIMING", "asdict", "default_planner_factory",
           "long_cycle_planner", "switch_points", "SIDES"]
