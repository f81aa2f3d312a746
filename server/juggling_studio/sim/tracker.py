"""A camera that is noisy and late (issue 12, item 3): simulated ball tracking for the planner.

The camera samples each ball's centre every 1/rate s with Gaussian noise (sigma per axis) and delivers
each frame `latency` s after it was taken. A Kalman filter per ball on the ballistic model (state p, v;
constant gravity, no drag: what the planner assumes) fuses the frames that have arrived; the state the
planner gets at time t is the filter's estimate at the newest arrived frame, predicted forward to t
(latency is compensated by prediction, not hidden). A ball whose contact changed its motion (a catch, a
rim hit) breaks the ballistic model: `reset(ball)` restarts its filter, and the estimate is then only as
good as the frames seen since.

`TrackerConfig()` is off: `estimate` returns the exact state it is given, so today's runs are unchanged.
Seeded: the noise of a run is a function of its seed.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class TrackerConfig:
    """Camera and filter settings. `enabled=False` (default): exact states, no noise, no latency."""

    enabled: bool = False
    rate_hz: float = 150.0           # camera frames per second
    noise_m: float = 0.003           # sigma of each position coordinate
    latency_s: float = 0.030         # frame taken -> frame available
    # m/s^2, white-acceleration process noise: the scene's balls fly without drag, so only the 1 ms
    # integrator's model error is left. At 2 m/s^2 the filter forgot its frames after ~0.1 s: 25 mm/s
    # median velocity error at 2 mm noise 0.4 s into a flight, against 3.5 mm/s at 0.1 (docs/simulation.md)
    accel_noise: float = 0.1
    init_speed_sigma: float = 5.0    # m/s, prior on the velocity of a ball first seen
    seed: int = 0

    def __post_init__(self) -> None:
        if self.rate_hz <= 0 or self.noise_m < 0 or self.latency_s < 0 or self.accel_noise < 0:
            raise ValueError("tracker: rate_hz must be > 0 and noise_m, latency_s, accel_noise >= 0 "
                             f"(got {self.rate_hz}, {self.noise_m}, {self.latency_s}, {self.accel_noise})")


def _transition(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """State matrix and gravity input of the ballistic model over dt (state [p, v], 6)."""
    f = np.eye(6)
    f[:3, 3:] = np.eye(3) * dt
    u = np.concatenate([0.5 * GRAVITY * dt * dt, GRAVITY * dt])
    return f, u


def _process_noise(dt: float, q: float) -> np.ndarray:
    """Discrete white-noise-acceleration covariance (per axis [[dt^4/4, dt^3/2], [dt^3/2, dt^2]] q^2)."""
    a = np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]]) * q * q
    return np.kron(a, np.eye(3))


@dataclass
class BallFilter:
    """Kalman filter of one ball: state x = [p, v] at time t, covariance P."""

    t: float | None = None
    x: np.ndarray = field(default_factory=lambda: np.zeros(6))
    cov: np.ndarray = field(default_factory=lambda: np.eye(6))

    def predict(self, t: float, accel_noise: float) -> tuple[np.ndarray, np.ndarray]:
        """(x, P) at time t (no update)."""
        dt = t - self.t
        f, u = _transition(dt)
        return f @ self.x + u, f @ self.cov @ f.T + _process_noise(abs(dt), accel_noise)

    def update(self, t: float, z: np.ndarray, cfg: TrackerConfig) -> None:
        r = np.eye(3) * max(cfg.noise_m, 1e-6) ** 2
        if self.t is None:
            self.t, self.x = t, np.concatenate([z, np.zeros(3)])
            self.cov = np.diag([r[0, 0]] * 3 + [cfg.init_speed_sigma**2] * 3)
            return
        x, cov = self.predict(t, cfg.accel_noise)
        h = np.hstack([np.eye(3), np.zeros((3, 3))])
        s = h @ cov @ h.T + r
        k = np.linalg.solve(s, h @ cov).T
        self.x = x + k @ (z - h @ x)
        self.cov = (np.eye(6) - k @ h) @ cov
        self.t = t


class BallTracker:
    """Camera + filters for a set of balls. Feed it the true states as simulated time advances
    (`observe(t, ball, p)` at any rate: it keeps the frames on its own grid), ask `estimate(t, ball)`."""

    def __init__(self, cfg: TrackerConfig | None = None):
        self.cfg = cfg or TrackerConfig()
        self.rng = np.random.default_rng(self.cfg.seed)
        self.period = 1.0 / self.cfg.rate_hz
        self._pending: dict[int, deque] = {}     # ball -> frames (t_taken, z) not yet arrived at the filter
        self._filters: dict[int, BallFilter] = {}
        self._next_frame: dict[int, float] = {}

    def reset(self, ball: int) -> None:
        """Forget a ball's track (its motion stopped being ballistic: caught, hit)."""
        self._filters.pop(ball, None)
        self._pending.pop(ball, None)
        self._next_frame.pop(ball, None)

    def observe(self, t: float, ball: int, p: np.ndarray) -> None:
        """The true position of `ball` at time t; a frame is taken if one is due (on the camera grid)."""
        if not self.cfg.enabled:
            return
        due = self._next_frame.get(ball)
        if due is None:
            due = np.ceil(t / self.period - 1e-9) * self.period
        if t + 1e-12 < due:
            return
        z = np.asarray(p, float) + self.rng.normal(0.0, self.cfg.noise_m, 3)
        self._pending.setdefault(ball, deque()).append((t, z))
        self._next_frame[ball] = (np.floor(t / self.period + 1e-9) + 1) * self.period   # next grid time after t

    def _absorb(self, t: float, ball: int) -> BallFilter | None:
        """Feed the filter every frame of `ball` that has arrived by time t."""
        frames = self._pending.get(ball)
        filt = self._filters.setdefault(ball, BallFilter())
        while frames and frames[0][0] + self.cfg.latency_s <= t + 1e-12:
            taken, z = frames.popleft()
            filt.update(taken, z, self.cfg)
        return filt if filt.t is not None else None

    def estimate(self, t: float, ball: int, exact: tuple[np.ndarray, np.ndarray] | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The (position, velocity) the planner would use at time t. Off: `exact`, unchanged. On: the
        filter's estimate predicted to t; raises LookupError if no frame of the ball has arrived yet."""
        if not self.cfg.enabled:
            if exact is None:
                raise ValueError("tracker off: pass the exact state to estimate()")
            return exact
        filt = self._absorb(t, ball)
        if filt is None:
            raise LookupError(f"no camera frame of ball {ball} has arrived by t = {t:.3f} s "
                              f"(latency {self.cfg.latency_s * 1e3:.0f} ms)")
        x, _ = filt.predict(t, self.cfg.accel_noise)
        return x[:3].copy(), x[3:].copy()

    def covariance(self, t: float, ball: int) -> np.ndarray:
        """The filter's 6x6 covariance predicted to t (how sure the estimate is)."""
        filt = self._absorb(t, ball)
        if filt is None:
            raise LookupError(f"no camera frame of ball {ball} yet")
        return filt.predict(t, self.cfg.accel_noise)[1]
