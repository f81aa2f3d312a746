"""Closest approach of two balls in free flight: exact, in closed form, and vectorized.

Two balls under the same gravity have a relative position that is linear in time: with
b_i(t) = p_i + v_i (t - t_i) + g (t - t_i)^2 / 2, the quadratic terms differ only by g (t_j - t_i) t plus a
constant. So the distance over the common flight time [max t0, min t1] is smallest at the clamped
minimizer of a linear function's norm: no sampling, no missed pass between samples.

An `Arc` is one planned flight: takeoff time and touchdown time (absolute, s), the takeoff point and
velocity. Everything here works on arrays of arcs (leading dimensions broadcast), so the placement
search (`avoidance.py`) scores hundreds of candidate throws against every arc in one numpy call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from juggling_studio.siteswap.timing import GRAVITY

BALL_DIAMETER = 0.075      # m (the scene's balls; docs/robot.md)


@dataclass(frozen=True)
class Arc:
    """One planned ball flight: from takeoff (t0, p, v) to touchdown at t1 (absolute times, s)."""

    t0: float
    t1: float
    p: np.ndarray
    v: np.ndarray

    def at(self, t: float | np.ndarray) -> np.ndarray:
        dt = np.asarray(t, float)[..., None] - self.t0
        return self.p + self.v * dt + 0.5 * GRAVITY * dt ** 2


def closest_approach(t0a, t1a, pa, va, t0b, t1b, pb, vb) -> tuple[np.ndarray, np.ndarray]:
    """(distance, time) of the closest approach of arcs a and b over their common flight time.

    Scalars or arrays (times (...), points and velocities (..., 3), broadcast against each other).
    Where the flights do not overlap the distance is inf and the time nan."""
    t0a, t1a, t0b, t1b = (np.asarray(x, float) for x in (t0a, t1a, t0b, t1b))
    pa, va, pb, vb = (np.asarray(x, float) for x in (pa, va, pb, vb))
    g = GRAVITY
    # r(t) = r0 + r1 t, the relative position b_a(t) - b_b(t)
    r0 = (pa - va * t0a[..., None] + 0.5 * g * t0a[..., None] ** 2) - (pb - vb * t0b[..., None] + 0.5 * g * t0b[..., None] ** 2)
    r1 = (va - g * t0a[..., None]) - (vb - g * t0b[..., None])
    lo, hi = np.maximum(t0a, t0b), np.minimum(t1a, t1b)
    rr = np.einsum("...i,...i->...", r1, r1)
    t = -np.einsum("...i,...i->...", r0, r1) / np.maximum(rr, 1e-18)
    t = np.clip(t, lo, np.maximum(lo, hi))
    d = np.linalg.norm(r0 + r1 * t[..., None], axis=-1)
    overlap = hi > lo
    return np.where(overlap, d, np.inf), np.where(overlap, t, np.nan)


def slack_matrix(t0a, t1a, pa: np.ndarray, va: np.ndarray, ea: float,
                 t0b: np.ndarray, t1b: np.ndarray, pb: np.ndarray, vb: np.ndarray, eb: np.ndarray,
                 base: float) -> np.ndarray:
    """(m, n): the smallest over the common flight time of distance minus the required clearance
    base + ea (t - t0a) + eb (t - t0b), of m arcs a ((m, 3) points and velocities; their times one for
    all or (m,)) against n arcs b (times (n,)). ea, eb: how fast each ball may stray from its arc (m/s,
    the launch errors); inf where the flights do not overlap.

    With r(t) = r0 + r1 t (A = |r1|^2, B = r0.r1, C = |r0|^2) and c = ea + eb, f(t) = |r(t)| - c t is
    convex; f' = 0 at t* = (-B + c sqrt((AC - B^2) / (A - c^2))) / A where A > c^2, else f falls all
    along and its minimum is at the end. Written with matrix products: the placement search calls it
    with ~100 x 3000 pairs per throw."""
    g = GRAVITY
    t0a = np.broadcast_to(np.asarray(t0a, float), (len(pa),))
    t1a = np.broadcast_to(np.asarray(t1a, float), (len(pa),))
    a0 = pa - va * t0a[:, None] + 0.5 * g * t0a[:, None] ** 2          # r(t) = (a0 - b0) + (a1 - b1) t
    a1 = va - g * t0a[:, None]
    b0 = pb - vb * t0b[:, None] + 0.5 * g * t0b[:, None] ** 2
    b1 = vb - g * t0b[:, None]
    dot = lambda x, y: x @ y.T                            # noqa: E731
    sq = lambda x: np.einsum("ij,ij->i", x, x)            # noqa: E731
    cc = sq(a0)[:, None] + sq(b0)[None] - 2 * dot(a0, b0)
    bb = np.einsum("ij,ij->i", a0, a1)[:, None] + np.einsum("ij,ij->i", b0, b1)[None] - dot(a0, b1) - dot(a1, b0)
    aa = np.maximum(sq(a1)[:, None] + sq(b1)[None] - 2 * dot(a1, b1), 1e-18)
    c = np.broadcast_to(ea + np.asarray(eb, float), (1, len(t0b)))
    lo, hi = np.maximum(t0a[:, None], t0b[None]), np.minimum(t1a[:, None], t1b[None])
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.maximum(aa * cc - bb * bb, 0.0) / (aa - c * c))
        t = np.where(aa > c * c, (-bb + c * root) / aa, np.inf)
    t = np.clip(t, lo, np.maximum(lo, hi))
    d = np.sqrt(np.maximum(cc + 2 * t * bb + t * t * aa, 0.0))
    slack = d - (base + ea * (t - t0a[:, None]) + np.asarray(eb, float)[None] * (t - t0b[None]))
    return np.where(hi > lo, slack, np.inf)


def closest_matrix(t0a: float, t1a: float, pa: np.ndarray, va: np.ndarray,
                   t0b: np.ndarray, t1b: np.ndarray, pb: np.ndarray, vb: np.ndarray) -> np.ndarray:
    """Closest-approach distances (m, n) of m arcs a against n arcs b (`slack_matrix` with no margin)."""
    return slack_matrix(t0a, t1a, pa, va, 0.0, t0b, t1b, pb, vb, np.zeros(len(t0b)), 0.0)


def arc_pair(a: Arc, b: Arc) -> tuple[float, float]:
    """Closest approach (m) of two arcs and when (s); (inf, nan) if they are never in flight together."""
    d, t = closest_approach(a.t0, a.t1, a.p, a.v, b.t0, b.t1, b.p, b.v)
    return float(d), float(t)


def every_pair(arcs: list[Arc]) -> list[tuple[int, int, float, float]]:
    """(i, j, distance, time), i < j, for every pair of arcs that are in flight together."""
    out = []
    for i, a in enumerate(arcs):
        for j in range(i + 1, len(arcs)):
            d, t = arc_pair(a, arcs[j])
            if np.isfinite(d):
                out.append((i, j, d, t))
    return out
