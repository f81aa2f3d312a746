"""The running start of a juggling session: the physics reset once to a state as if the robot had been
juggling (sim/start.py's virtual past), the unused balls parked, the avoidance's placer primed. A mixin of
sim.juggler.Juggler; writing this state is the only write of arm or ball state in a session."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from juggling_studio.sim.contacts import BallEncounters, set_ball_contacts
from juggling_studio.sim.events import Drop, Flight
from juggling_studio.sim.schedule import ThrowStream
from juggling_studio.sim.start import sync_virtual_past, virtual_past
from juggling_studio.sim.stats import PlanLike, RunStats
from juggling_studio.sim.throw_geometry import TIMING
from juggling_studio.sim.timeline import timeline_for


class SessionStart:
    """Set-up of a session's first state (see sim/juggler.py)."""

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
        self.plan_cpu = 0.0   # the process's CPU seconds in planning (bench sim: robust to the machine's load)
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

