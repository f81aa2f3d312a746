"""What the physics says about the balls between takeoffs: floor hits, mid-flight contacts, balls that left
their funnel, the closest approach to the catching hand, launch errors and tracking error. A mixin of
sim.juggler.Juggler; the catch itself is judged at the takeoff (Juggler._catch_and_throw)."""

from __future__ import annotations

import math

import mujoco
import numpy as np

from juggling_studio.robot.scene import SceneParams
from juggling_studio.siteswap.throws import throw_height
from juggling_studio.siteswap.timing import GRAVITY, hand_of_beat
from juggling_studio.sim.scene import BALL_RADIUS, SIDES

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
_DIVERGED = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL)


class BallWatch:
    """The checks of the balls every few steps and at each takeoff (see sim/juggler.py)."""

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

