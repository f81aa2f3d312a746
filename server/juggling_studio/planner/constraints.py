"""The paper's constraints (eqs. 2-12) and the joint limits, each one small named object.

A constraint has a name, the paper's equation label, a structural window (the knots where it can act),
a residual builder (CasADi, at one knot) and a bounds builder (numbers, per request and knot). The
problem keeps every row of every constraint in one fixed structure; a constraint that is switched off
by the preset, or does not apply to this cycle (no ball caught, no ball released), gets the bounds
(-inf, inf). So one compiled solver serves every cycle, preset and ablation.

The sign-free equalities of the paper admit unphysical optima (facts.md, "Pitfalls"): the hand pushing
into the released ball, meeting the incoming ball head-on, the funnel tilted far out. The one-sided rows
added here fix that: e_h . (x_dd - g) <= 0 after takeoff, x_d . b_d >= 0 before touchdown, and the
funnel axis within 15 deg of the takeoff velocity (`takeoff-axis`). Cross products are written with
their x and y components only: for a near-vertical axis these two rows already force collinearity, and
the third (dependent) row would make the Jacobian rank deficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import casadi as ca
import numpy as np

from juggling_studio.planner.timing import (
    DWELL_KNOTS, GRAVITY, K_TD, K_TO, KNOT_TIMES, N_STEPS, POST_TAKEOFF_KNOTS, PRE_TOUCHDOWN_KNOTS,
    T_TD, TOUCHDOWN_AXIS_KNOTS, VACANT_KNOTS, Grid,
)

INF = np.inf
N_BALL_SLOTS = 5            # slot 0: the incoming ball; 1..4: the nearest other balls in flight
ALPHA = math.radians(20.0)  # funnel slope angle (paper III-A)
ROLLOUT_MARGIN = 1.0        # m/s^2 of pull into the funnel kept beyond the edge of (12): a 2 caught at
                            # zero relative speed, held exactly at the edge, drifted out (walk seed 3)
# A flat catch (the sync 2x, 65-75 deg from the vertical at its touchdown; every vanilla throw arrives within
# 44 deg of it) is made with the funnel tilted ~60 deg, where gravity alone pulls a ball down the lower wall
# at ~1.7 m/s^2 (g cos 80 deg) and the optimum holds (12) at its edge all dwell. The ball rebounds off the seat at up to
# ~0.6 m/s (a 3.6-4 m/s catch), and at that pull it climbed 40 mm up the wall and was still moving at the
# release (the 2x left 0.47 m/s off, a 6 0.17 m/s: sync walks, docs/simulation.md). FLAT_ROLLOUT_MARGIN brings
# a 0.6 m/s rebound back to the seat within the dwell (2 * 0.6 / 0.24 s = 5 m/s^2 along a wall 20 deg off).
FLAT_CATCH_DEG = 55.0       # incoming ball this far or more from the vertical at its touchdown: a flat catch
FLAT_ROLLOUT_MARGIN = 6.0   # m/s^2: (12)'s margin over the dwell of a flat catch
# Bounds no vanilla library triple meets (its nominal arrivals are all below FLAT_CATCH_DEG: a test checks it):
# they key the sync triples' library only (warm_starts.bounds_hash), so the vanilla one stays as it is.
SYNC_ONLY_BOUNDS = frozenset({"FLAT_CATCH_DEG", "FLAT_ROLLOUT_MARGIN"})
ROLLOUT_EPS = 1e-2          # (m/s^2)^2: smoothed |g - x_dd|, defined where x_dd = g (facts.md)
TAKEOFF_AXIS_DEG = 15.0     # funnel axis within this of the takeoff velocity
# Approach axis (7'): the ball's velocity relative to the hand within this of -e_h before touchdown.
# A ball that comes in within 20 deg (the wall angle) of the axis, aimed at the site, meets no wall
# before it is seated. The sim helper's experiment used 10 deg; with 10 deg 5 of the 422 throw
# triples failed to solve (from warm starts), with 15 deg none of them (docs/planner.md).
TOUCHDOWN_AXIS_DEG = 10.0
REL_SPEED_EPS = 1e-4        # (m/s)^2: smoothed |x_d - b_d| (a relative speed of ~1-5 m/s here)
JOINT_MARGIN = 0.01         # rad kept from each joint range end (the cubic between knots may bulge)
QD_MAX = 20.0               # rad/s, every joint (a 3-to-9 transition needs ~14 rad/s at joint 2)

# Premature-contact schedule d(t) (9): at most D_CONTACT; for the ball to be caught it shrinks to 0 at
# touchdown like APPROACH_FRACTION |b_d(t_TD)| (t_TD - t): a hand waiting at the touchdown point keeps
# twice that, a hand rushing at the ball (head-on) violates it. For a ball that starts in the hand (the
# one just released) it grows from 0 like J_DEPART t^3 / 6 (the hand leaves it along the axis, eq. 6).
D_CONTACT = 0.15            # m, ball centre to hand site: funnel radius 0.05 + ball radius 0.0375 + margin
APPROACH_FRACTION = 0.5
J_DEPART = 1000.0           # m/s^3
D_IN_HAND = 0.10            # m: the just-released ball clears the rim: its edge is 55.8 mm from the site, plus
                            # the ball radius 0.0375 = 93.3 mm, plus 6.7 mm (at 0.09 a ball held at the bound
                            # towards the edge touched it: the walk drop of docs/simulation.md; the sim hit
                            # a rising 2-ball at 70 mm with 0.06)
D_NEAR = 0.10               # a ball closer than this to the hand at t = 0 is "in the hand"
# Incoming-3 schedules (10)(11): the hand stays below the incoming 3-ball and horizontally within
# D_HORZ_0 + S_HORZ (t_TD - t) of it, so it goes under it, never over and around.
D_VERT = 0.0                # m
D_HORZ_0 = 0.15             # m
S_HORZ = 2.0                # m/s


@dataclass
class KnotSymbols:
    """Symbolic quantities at one knot: joint state, hand kinematics and the problem parameters."""

    k: int
    t: float
    q: ca.SX
    qd: ca.SX
    qdd: ca.SX
    x: ca.SX
    xd: ca.SX
    xdd: ca.SX
    e: ca.SX
    balls: list[tuple[ca.SX, ca.SX]]   # (p0, v0) at t = 0 per slot
    takeoff_dir: ca.SX                  # unit takeoff velocity of the next throw

    def ball(self, slot: int) -> tuple[ca.SX, ca.SX]:
        p0, v0 = self.balls[slot]
        g = ca.DM(GRAVITY)
        return p0 + v0 * self.t + 0.5 * g * self.t**2, v0 + g * self.t


@dataclass
class CycleContext:
    """Numbers the bounds of one request need (built by the solver from a CycleRequest)."""

    prev_throw: int
    incoming_throw: int | None
    next_throw: int
    b_takeoff: np.ndarray
    v_takeoff: np.ndarray           # zero for a 0-throw: the empty hand waits at the takeoff point
    slot_active: np.ndarray         # (N_BALL_SLOTS,) bool
    slot_in_hand: np.ndarray        # (N_BALL_SLOTS,) bool: ball within D_NEAR of the hand at t = 0
    q_lower: np.ndarray
    q_upper: np.ndarray
    touchdown_speed: float = 0.0    # |b_d| of the incoming ball at the nominal touchdown
    touchdown_descent: float = 0.0  # deg between b_d there and straight down (0: falling vertically)

    @property
    def catches(self) -> bool:
        return self.incoming_throw is not None

    @property
    def throws(self) -> bool:
        return self.next_throw != 0


Bounds = tuple[np.ndarray, np.ndarray]


def _eq(target) -> Bounds:
    t = np.asarray(target, float)
    return t, t.copy()


def _margin_default(r: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> float:
    """Smallest slack over the active components; an equality gives -|residual|."""
    out = []
    for ri, li, ui in zip(r, lb, ub):
        if li == ui:
            out.append(-abs(ri - li))
        else:
            if li > -INF:
                out.append(ri - li)
            if ui < INF:
                out.append(ui - ri)
    return float(min(out)) if out else INF


def _margin_distance(r: np.ndarray, lb: np.ndarray, ub: np.ndarray) -> float:
    """Rows are squared distances bounded below (9) or above (11): the margin in metres."""
    out = []
    for ri, li, ui in zip(r, lb, ub):
        d = math.sqrt(max(ri, 0.0))
        if li > -INF:
            out.append(d - math.sqrt(li))
        if ui < INF:
            out.append(math.sqrt(ui) - d)
    return float(min(out)) if out else INF


@dataclass(frozen=True)
class Constraint:
    """One constraint: rows residual(knot) in bounds(ctx, k), over the knots of its window.

    kind "g": general rows of the NLP; kind "x": simple bounds on a joint-state block ("q" or "qd"),
    which IPOPT handles as variable bounds (cheaper than rows)."""

    name: str
    label: str
    knots: tuple[int, ...]
    dim: int
    bounds: Callable[[CycleContext, int], Bounds | None]
    residual: Callable[[KnotSymbols], ca.SX] | None = None
    kind: str = "g"
    block: str = ""
    margin: Callable[[np.ndarray, np.ndarray, np.ndarray], float] = _margin_default
    window: str = ""              # the window in words, for docs and the browser
    units: str = ""
    extra: dict = field(default_factory=dict)
    # also enforced half-way through each step between two knots of the window: the hand's acceleration
    # is not linear between knots (velocity-product terms at ~14 rad/s), and a knot-only (12) was met
    # at every knot and broken by up to 60 m/s^2 between them (a walk's 9 lifted off and bounced out)
    midpoints: bool = False


def _xy_cross(a: ca.SX, b: ca.SX) -> ca.SX:
    """x and y components of a x b."""
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2])


# ---- residuals -------------------------------------------------------------------------------------

def _catch(s: KnotSymbols) -> ca.SX:
    b, _ = s.ball(0)
    return s.x - b


def _post_takeoff(s: KnotSymbols) -> ca.SX:
    rel = s.xdd - ca.DM(GRAVITY)
    return ca.vertcat(_xy_cross(rel, s.e), ca.dot(s.e, rel))


def _pre_touchdown(s: KnotSymbols) -> ca.SX:
    _, bd = s.ball(0)
    return ca.vertcat(_xy_cross(s.xd, bd), ca.dot(s.xd, bd))


def _touchdown_axis(s: KnotSymbols) -> ca.SX:
    """e_h . r - cos(theta) |r| >= 0 with r = x_d - b_d: the one-sided, angle-bounded form of (7)
    (the exact (x_d - b_d) x e_h = 0 is what [1] found hard to optimize; a cone of directions is also
    what the funnel tolerates). Written without dividing by |r| and with a smoothed norm."""
    _, bd = s.ball(0)
    r = s.xd - bd
    return ca.dot(s.e, r) - math.cos(math.radians(TOUCHDOWN_AXIS_DEG)) * ca.sqrt(ca.dot(r, r) + REL_SPEED_EPS)


def _premature(s: KnotSymbols) -> ca.SX:
    rows = []
    for slot in range(N_BALL_SLOTS):
        b, _ = s.ball(slot)
        d = s.x - b
        rows.append(ca.dot(d, d))
    return ca.vertcat(*rows)


def _vertical(s: KnotSymbols) -> ca.SX:
    b, _ = s.ball(0)
    return s.x[2] - b[2]


def _horizontal(s: KnotSymbols) -> ca.SX:
    b, _ = s.ball(0)
    d = s.x[:2] - b[:2]
    return ca.dot(d, d)


def _rollout(s: KnotSymbols) -> ca.SX:
    """e_h . w + sin(alpha) |w| <= 0 with w = g - x_dd, i.e. angle(e_h, w) >= 90 deg + alpha, written
    without dividing by |w| (better conditioned where the hand falls at nearly g) and with a smoothed
    norm (differentiable at w = 0, where it demands a little pull into the funnel)."""
    w = ca.DM(GRAVITY) - s.xdd
    return ca.dot(s.e, w) + math.sin(ALPHA) * ca.sqrt(ca.dot(w, w) + ROLLOUT_EPS)


# ---- bounds ----------------------------------------------------------------------------------------

def _catch_bounds(c: CycleContext, k: int) -> Bounds | None:
    return _eq(np.zeros(3)) if c.catches else None


def _throw_pos_bounds(c: CycleContext, k: int) -> Bounds | None:
    return _eq(c.b_takeoff)


def _throw_vel_bounds(c: CycleContext, k: int) -> Bounds | None:
    return _eq(c.v_takeoff)


def _throw_acc_bounds(c: CycleContext, k: int) -> Bounds | None:
    return _eq(GRAVITY if c.throws else np.zeros(3))


def _axis_bounds(c: CycleContext, k: int) -> Bounds | None:
    if not c.throws:
        return None
    return np.array([math.cos(math.radians(TAKEOFF_AXIS_DEG))]), np.array([INF])


def _post_takeoff_bounds(c: CycleContext, k: int) -> Bounds | None:
    if c.prev_throw == 0:
        return None
    return np.array([0.0, 0.0, -INF]), np.array([0.0, 0.0, 0.0])


def _pre_touchdown_bounds(c: CycleContext, k: int) -> Bounds | None:
    if not c.catches:
        return None
    return np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, INF])


def _touchdown_axis_bounds(c: CycleContext, k: int) -> Bounds | None:
    if not c.catches:
        return None
    return np.array([0.0]), np.array([INF])


def contact_distance(c: CycleContext, slot: int, t: float) -> float:
    """The schedule d(t) of (9) for one ball slot (0 = the ball caught at touchdown)."""
    d = D_CONTACT
    if slot == 0:
        if t >= KNOT_TIMES[PRE_TOUCHDOWN_KNOTS[0]] - 1e-9:
            # from the pre-touchdown window on, the approach is (7') and (8)'s business: a (9) bound
            # there held the hand back from a falling 9-ball (0.094 m at 20 ms before the touchdown)
            # and pushed it off the approach axis (9 and 97 dropped at the rim after 19 and 9 catches)
            return 0.0
        d = min(d, APPROACH_FRACTION * c.touchdown_speed * max(T_TD - t, 0.0))
    if c.slot_in_hand[slot]:
        d = min(d, D_IN_HAND, J_DEPART * t**3 / 6.0)
    return d


def _premature_bounds(c: CycleContext, k: int) -> Bounds | None:
    lb = np.full(N_BALL_SLOTS, -INF)
    t = KNOT_TIMES[k]
    for slot in range(N_BALL_SLOTS):
        if c.slot_active[slot]:
            d = contact_distance(c, slot, t)
            if d > 0:
                lb[slot] = d * d
    if np.all(lb == -INF):
        return None
    return lb, np.full(N_BALL_SLOTS, INF)


def _incoming3(c: CycleContext) -> bool:
    return c.incoming_throw == 3


def horizontal_distance(t: float) -> float:
    """The schedule d_horz(t) of (11)."""
    return D_HORZ_0 + S_HORZ * max(T_TD - t, 0.0)


def _vertical_bounds(c: CycleContext, k: int) -> Bounds | None:
    return (np.array([-INF]), np.array([D_VERT])) if _incoming3(c) else None


def _horizontal_bounds(c: CycleContext, k: int) -> Bounds | None:
    if not _incoming3(c):
        return None
    return np.array([-INF]), np.array([horizontal_distance(KNOT_TIMES[k]) ** 2])


def descent_deg(b_d: np.ndarray) -> float:
    """Angle between a ball's velocity and straight down, deg (0: falling vertically, 90: flying level)."""
    return math.degrees(math.atan2(float(np.linalg.norm(b_d[:2])), -float(b_d[2])))


def _rollout_bounds(c: CycleContext, k: int) -> Bounds | None:
    if not c.catches:
        return None
    flat = c.touchdown_descent >= FLAT_CATCH_DEG
    return np.array([-INF]), np.array([-(FLAT_ROLLOUT_MARGIN if flat else ROLLOUT_MARGIN)])


def _joint_pos_bounds(c: CycleContext, k: int) -> Bounds | None:
    return c.q_lower + JOINT_MARGIN, c.q_upper - JOINT_MARGIN


def _joint_vel_bounds(c: CycleContext, k: int) -> Bounds | None:
    return np.full(4, -QD_MAX), np.full(4, QD_MAX)


ALL_KNOTS = tuple(range(1, N_STEPS + 1))

CONSTRAINTS: tuple[Constraint, ...] = (
    Constraint("catch", "(2)", (K_TD,), 3, _catch_bounds, _catch,
               window="at the nominal touchdown t = 0.24 s", units="m"),
    Constraint("throw-position", "(3)", (K_TO,), 3, _throw_pos_bounds, lambda s: s.x,
               window="at the takeoff t = 0.48 s", units="m"),
    Constraint("throw-velocity", "(4)", (K_TO,), 3, _throw_vel_bounds, lambda s: s.xd,
               window="at the takeoff (zero for a 0-throw: the empty hand waits)", units="m/s"),
    Constraint("throw-acceleration", "(5)", (K_TO,), 3, _throw_acc_bounds, lambda s: s.xdd,
               window="at the takeoff (zero for a 0-throw)", units="m/s^2"),
    Constraint("takeoff-axis", "(4')", (K_TO,), 1, _axis_bounds, lambda s: ca.dot(s.e, s.takeoff_dir),
               margin=_margin_default, window="at the takeoff: cos(e_h, v_TO) >= cos 15 deg", units="1"),
    Constraint("post-takeoff", "(6)", POST_TAKEOFF_KNOTS, 3, _post_takeoff_bounds, _post_takeoff,
               window="3 steps after the takeoff just done (0.06 s), if a ball was released",
               units="m/s^2"),
    Constraint("pre-touchdown", "(8)", PRE_TOUCHDOWN_KNOTS, 3, _pre_touchdown_bounds, _pre_touchdown,
               window="2 steps before the touchdown (0.04 s)", units="m^2/s^2"),
    Constraint("touchdown-axis", "(7')", TOUCHDOWN_AXIS_KNOTS, 1, _touchdown_axis_bounds, _touchdown_axis,
               window="2 steps before the touchdown and at it (0.04 s): angle(e_h, x_d - b_d) <= 10 deg",
               units="m/s"),
    Constraint("premature-contact", "(9)", VACANT_KNOTS, N_BALL_SLOTS, _premature_bounds, _premature,
               margin=_margin_distance, window="vacant time, every ball in flight", units="m"),
    Constraint("incoming3-vertical", "(10)", VACANT_KNOTS, 1, _vertical_bounds, _vertical,
               window="vacant time, incoming 3-balls", units="m"),
    Constraint("incoming3-horizontal", "(11)", VACANT_KNOTS, 1, _horizontal_bounds, _horizontal,
               margin=_margin_distance, window="vacant time, incoming 3-balls", units="m"),
    Constraint("roll-out", "(12)", DWELL_KNOTS, 1, _rollout_bounds, _rollout,
               window="dwell time [t_TD, t_TO), while a ball is held (at the knots and half-way between)",
               units="m/s^2", midpoints=True),
    Constraint("joint-position", "limits", ALL_KNOTS, 4, _joint_pos_bounds, kind="x", block="q",
               window="every knot", units="rad"),
    Constraint("joint-velocity", "limits", ALL_KNOTS, 4, _joint_vel_bounds, kind="x", block="qd",
               window="every knot", units="rad/s"),
)

BY_NAME = {c.name: c for c in CONSTRAINTS}


def retimed(constraints: tuple[Constraint, ...], grid: Grid) -> tuple[Constraint, ...]:
    """The constraints on another knot grid: the takeoff's rows at its last knot, roll-out over its dwell,
    the limits at every knot. The vacant windows (after the takeoff, before and at the touchdown) are the
    same on every grid. The default grid gets the very same objects (its compiled problem is unchanged)."""
    if grid.is_default:
        return constraints
    windows = {(K_TO,): (grid.k_to,), DWELL_KNOTS: grid.dwell_knots, ALL_KNOTS: grid.all_knots}
    out = []
    for c in constraints:
        knots = windows.get(c.knots, c.knots)
        window = c.window.replace(f"t = {K_TO * KNOT_TIMES[1]:.2f} s", f"t = {grid.duration:.2f} s")
        out.append(c if knots == c.knots else replace(c, knots=knots, window=window))
    return tuple(out)
_ALL = frozenset(BY_NAME)
_NOVEL_CONTACT = frozenset({"premature-contact", "incoming3-vertical", "incoming3-horizontal"})

PRESETS: dict[str, frozenset[str]] = {
    "full": _ALL,
    "baseline": _ALL - _NOVEL_CONTACT - {"roll-out"},   # [1] plus (4') and (7'): (2)-(8) and limits
    "no-rollout": _ALL - {"roll-out"},
    "no-premature-contact": _ALL - _NOVEL_CONTACT,
    # [1] exactly, (2)-(6), (8) and limits: `baseline` without this project's additions (4') and (7')
    "baseline-paper": _ALL - _NOVEL_CONTACT - {"roll-out", "takeoff-axis", "touchdown-axis"},
    # `full` without one of this project's additions (the `additions` campaign); no-repair: see solver
    "no-takeoff-axis": _ALL - {"takeoff-axis"},
    "no-touchdown-axis": _ALL - {"touchdown-axis"},
    "no-repair": _ALL,
}

# ---- issue 12: optional constraints (planner/dynamics_constraints.py), registered here by name only. They are
# not in CONSTRAINTS (the default problem): only a planner built with them (`limits_planner`) can enforce them.
OPTIONAL_NAMES = frozenset({"motor-torque", "motor-speed"})
PRESETS["full+limits"] = _ALL | OPTIONAL_NAMES
_ALL = _ALL | OPTIONAL_NAMES
# Choices made before the optimizer, by name: no rows, they set the targets of rows that exist.
# "ball-clearance": each throw's takeoff and touchdown points are placed so that balls in flight keep a
# ball diameter and a margin apart (planner/avoidance.py; the sim places the throws, the cycle's rows
# (3)-(4) then pin the placed point and velocity).
CHOICE_NAMES = frozenset({"ball-clearance"})
PRESETS["full+avoid"] = PRESETS["full"] | CHOICE_NAMES
PRESETS["full+limits+avoid"] = PRESETS["full+limits"] | CHOICE_NAMES
_ALL = _ALL | CHOICE_NAMES
# ---- end issue 12


def constraint_names(preset: str = "full", disabled: frozenset[str] | set[str] = frozenset()) -> frozenset[str]:
    """The names a preset enforces, minus `disabled`; unknown names raise ValueError naming the fix."""
    if preset not in PRESETS:
        raise ValueError(f"unknown preset {preset!r}: use one of {', '.join(PRESETS)}")
    unknown = set(disabled) - _ALL
    if unknown:
        raise ValueError(f"unknown constraint name(s) {sorted(unknown)}: use names from {sorted(_ALL)}")
    return PRESETS[preset] - frozenset(disabled)


def places_throws(preset: str, disabled: frozenset[str] = frozenset()) -> bool:
    """Whether `preset` asks for ball-ball avoidance (the "ball-clearance" choice, planner/avoidance.py):
    the juggler then places every throw before it plans."""
    return preset in PRESETS and bool(constraint_names(preset, disabled) & CHOICE_NAMES)
