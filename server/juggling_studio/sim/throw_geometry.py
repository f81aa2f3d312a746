"""Where and how each throw leaves and arrives: the nominal or placed takeoff, its arc, the touchdown point,
and the MuJoCo ball state they are read from and written to. A mixin of sim.juggler.Juggler: it reads the
session's scene, timeline, placer and planners."""

from __future__ import annotations

from typing import Any

import numpy as np

from juggling_studio.siteswap.throws import is_crossing_even, throw_height
from juggling_studio.siteswap.timing import Timing, hand_of_beat
from juggling_studio.sim.start import ballistic

TIMING = Timing()


class ThrowGeometry:
    """Takeoffs, arcs and touchdowns of a session's throws (see sim/juggler.py)."""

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

    def _ball_state(self, ball: int) -> tuple[np.ndarray, np.ndarray]:
        a, dof = self.scene.ball_qpos[ball], self.scene.ball_dof[ball]
        return self.data.qpos[a:a + 3].copy(), self.data.qvel[dof:dof + 3].copy()

    def _site(self, side: str) -> np.ndarray:
        return self.data.site_xpos[self.scene.hand_site[side]]

