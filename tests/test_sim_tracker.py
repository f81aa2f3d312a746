"""The simulated camera + Kalman filter on its own, on ballistic arcs (no MuJoCo)."""

from __future__ import annotations

import numpy as np
import pytest

from juggling_studio.sim.tracker import GRAVITY, BallTracker, TrackerConfig

P0, V0 = np.array([0.8, -0.25, 1.186]), np.array([0.0, 0.5, 6.0])


def _arc(t: float) -> np.ndarray:
    return P0 + V0 * t + 0.5 * GRAVITY * t * t


def _vel(t: float) -> np.ndarray:
    return V0 + GRAVITY * t


def _track(cfg: TrackerConfig, until: float, dt: float = 0.001) -> BallTracker:
    """Feed the true positions every simulation step (1 ms) up to `until`."""
    tr = BallTracker(cfg)
    for t in np.arange(0.0, until + 1e-9, dt):
        tr.observe(float(t), 0, _arc(float(t)))
    return tr


def _errors(cfg: TrackerConfig, t: float) -> tuple[float, float]:
    p, v = _track(cfg, t).estimate(t, 0)
    return float(np.linalg.norm(p - _arc(t))), float(np.linalg.norm(v - _vel(t)))


def test_off_returns_the_exact_state():
    tr = _track(TrackerConfig(), 0.3)
    exact = (_arc(0.3), _vel(0.3))
    p, v = tr.estimate(0.3, 0, exact)
    assert p is exact[0] and v is exact[1]


def test_estimate_converges_on_a_ballistic_arc():
    cfg = TrackerConfig(enabled=True, rate_hz=150, noise_m=0.003, latency_s=0.03, seed=1)
    early = np.mean([_errors(TrackerConfig(**{**cfg.__dict__, "seed": s}), 0.06)[1] for s in range(5)])
    late = np.mean([_errors(TrackerConfig(**{**cfg.__dict__, "seed": s}), 0.5)[1] for s in range(5)])
    assert late < 0.25 * early          # velocity error shrinks as frames accumulate
    pe, ve = np.mean([_errors(TrackerConfig(**{**cfg.__dict__, "seed": s}), 0.5) for s in range(6)], axis=0)
    one_frame = np.sqrt(3) * cfg.noise_m    # the 3-D error of a single raw frame
    assert pe < 0.75 * one_frame and ve < 0.1   # filtered and predicted 30 ms ahead: better than a frame


def test_error_scales_with_noise():
    """At a fixed process noise the steady-state filter's error grows about as sqrt(sigma): measured
    2.5 / 3.5 / 5.1 mm at sigma = 2 / 4 / 8 mm (8 seeds, 150 Hz, 30 ms)."""
    def mean_err(noise):
        return np.mean([_errors(TrackerConfig(enabled=True, noise_m=noise, accel_noise=2.0, seed=s), 0.4)[0]
                        for s in range(8)])
    errs = [mean_err(n) for n in (0.002, 0.004, 0.008)]
    assert errs[0] < errs[1] < errs[2]
    assert 1.5 < errs[2] / errs[0] < 3.0
    # without process noise (a pure ballistic fit) it is linear in sigma
    lin = [np.mean([_errors(TrackerConfig(enabled=True, noise_m=n, accel_noise=0.0, seed=s), 0.4)[0]
                    for s in range(8)]) for n in (0.002, 0.008)]
    assert 3.5 < lin[1] / lin[0] < 4.5


def test_the_default_filter_remembers_its_frames_over_a_flight():
    """The default process noise suits the scene's drag-free balls: 0.4 s into a flight at 2 mm of noise
    the velocity error is a few mm/s (at 2 m/s^2 it was ~25 mm/s, the filter forgetting its frames)."""
    def vel_err(**kw):
        return np.mean([_errors(TrackerConfig(enabled=True, noise_m=0.002, seed=s, **kw), 0.4)[1] for s in range(8)])
    assert vel_err() < 0.010
    assert vel_err(accel_noise=2.0) > 2 * vel_err()


def test_latency_is_compensated_by_prediction():
    """With 50 ms latency and no noise the estimate at t is the arc at t, not the arc 50 ms ago."""
    cfg = TrackerConfig(enabled=True, noise_m=0.0, latency_s=0.05, accel_noise=0.0)
    tr = _track(cfg, 0.4)
    p, v = tr.estimate(0.4, 0)
    assert np.linalg.norm(p - _arc(0.4)) < 1e-4
    assert np.linalg.norm(p - _arc(0.35)) > 0.1        # the stale frame is 0.1 m behind
    # the newest frame used is at least the latency old
    assert np.linalg.norm(v - _vel(0.4)) < 1e-3


def test_nothing_arrives_before_the_latency():
    cfg = TrackerConfig(enabled=True, latency_s=0.04)
    tr = _track(cfg, 0.03)
    with pytest.raises(LookupError, match="no camera frame"):
        tr.estimate(0.03, 0)


def test_camera_rate_and_reset():
    cfg = TrackerConfig(enabled=True, rate_hz=100, latency_s=0.0, noise_m=0.0)
    tr = _track(cfg, 0.2)
    assert len(tr._pending[0]) == 21          # frames at 0, 10, ..., 200 ms
    tr.reset(0)
    with pytest.raises(LookupError):
        tr.estimate(0.2, 0)


def test_seeded_noise_is_reproducible():
    cfg = TrackerConfig(enabled=True, seed=7)
    a = _track(cfg, 0.3).estimate(0.3, 0)
    b = _track(cfg, 0.3).estimate(0.3, 0)
    c = _track(TrackerConfig(enabled=True, seed=8), 0.3).estimate(0.3, 0)
    assert np.array_equal(a[0], b[0]) and not np.array_equal(a[0], c[0])


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match="rate_hz"):
        TrackerConfig(enabled=True, rate_hz=0)
