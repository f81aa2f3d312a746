"""Which patterns and transitions stay feasible within the WAM's actuator limits (issue 12, item 2).

Each arm's `full+limits` planner (motor torque and speed rows at the knots) solves every throw triple
(prev, incoming, next) a pattern or a between run meets, from the nominal takeoff state with the ideal
balls: the warm-start library build (`planner.bench.build_library`, resumable), so the answer is the
library a run of that preset starts from. A triple that finds no solution is beyond the robot there. Of
the solved ones, the plan is sampled every millisecond and its joint torques taken by Pinocchio's RNEA
with the ball seated (`planner.limits_bench.cycle_load`): the peak torque per joint, and per motor the
fraction of its limit used (torque with the rotors, and speed), the largest of which is where the limits
bind; these over the triples of the hand assignments that solve (none for a pattern beyond the limits). The
rows act at the knots, so between them a usage can pass 1 by a little.

Beats alternate hands, and which hand throws the even beats depends on how a run enters the pattern,
so both hand assignments ("phases") are checked; for an odd period they are the same. A pattern is
`feasible` in every phase, `one phase` when only one assignment solves, else `beyond`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from juggling_studio.planner.limits_bench import CycleLoad, Triple

PRESET = "full+limits"
SIDES = ("right", "left")
START_BEATS = 9        # the run's start-up beats, left out (as limits_bench.triples_of)


@dataclass
class Subject:
    """A pattern or a between run, and the triples each phase gives each hand."""

    name: str
    kind: str                                   # "pattern" or "between"
    phases: list[dict[str, set[Triple]]] = field(default_factory=list)

    def triples(self, side: str | None = None) -> set[Triple]:
        """Every triple `side` meets in some phase (None: either hand)."""
        return set().union(*(t for ph in self.phases for sd, t in ph.items() if side in (None, sd)))


def beat_triples(throws: list[int], skip: int = START_BEATS) -> tuple[set[Triple], set[Triple]]:
    """The (prev, incoming, next) of the even and of the odd beats k >= skip of a throw sequence."""
    lands = {j + a: a for j, a in enumerate(throws) if a}
    out: tuple[set[Triple], set[Triple]] = (set(), set())
    for k in range(skip, len(throws) - 2):
        out[k % 2].add((throws[k], lands.get(k + 2, 0), throws[k + 2]))
    return out


def _subject(name: str, kind: str, throws: list[int]) -> Subject:
    even, odd = beat_triples(throws)
    phases = [{"right": even, "left": odd}] + ([{"right": odd, "left": even}] if even != odd else [])
    return Subject(name, kind, phases)


def pattern_subject(text: str) -> Subject:
    """A pattern's loop, long enough that every beat of both hands occurs past the start-up."""
    from juggling_studio.siteswap import Siteswap

    throws = list(Siteswap.parse(text).throws)
    return _subject(text, "pattern", throws * (-(-(24 + START_BEATS) // len(throws)) * 2))


def between_subject(a: str, b: str) -> Subject:
    """A between run's throws (the sim's own stream: a's loop, the transitions back and forth, b's loop)."""
    from juggling_studio.sim.runs import BEATS_EACH
    from juggling_studio.sim.schedule import ThrowStream
    from juggling_studio.siteswap import Siteswap

    stream = ThrowStream(Siteswap.parse(a).balls)
    stream.request_sequence([a, b], BEATS_EACH)
    return _subject(f"{a} <-> {b}", "between", [stream.next_throw() for _ in range(240)])


def check_subjects(subjects: list[Subject]) -> None:
    """ValueError naming each triple no scenario has (a throw the robot does not make)."""
    from juggling_studio.planner.scenarios import scenarios

    table = scenarios()
    for s in subjects:
        missing = sorted(t for t in s.triples() if t not in table)
        if missing:
            raise ValueError(f"{s.name}: the triple(s) {missing[:5]} are not among the robot's (throws 0, 2..9, "
                             "no 1: the funnel cannot pass a ball across)")


def solve_side(side: str, triples: set[Triple], progress_factory=None) -> dict[Triple, CycleLoad | str]:
    """Each triple's load (solved) or the solver's status (no solution) with `side`'s full+limits planner."""
    from juggling_studio.planner import CycleRequest
    from juggling_studio.planner.bench import build_library
    from juggling_studio.planner.dynamics_constraints import LIMITS, limits_planner
    from juggling_studio.planner.hand import from_robot
    from juggling_studio.planner.limits_bench import cycle_load
    from juggling_studio.planner.scenarios import ball_arcs, scenarios
    from juggling_studio.robot.dynamics import ArmDynamics

    hands = {s: from_robot(s) for s in SIDES}
    planner = limits_planner(side, hand=hands[side], compiled="wait")
    keys = sorted(triples)
    todo = sum((*k, PRESET, ()) not in planner.library and (*k, PRESET, ()) not in planner.failed for k in keys)
    bar = progress_factory(todo, f"solve {side}") if progress_factory else None
    try:
        build_library(planner, hands, PRESET, bar.update if bar else None, keys=keys)
    finally:
        if bar:
            bar.close()
    dyn, table, out = ArmDynamics(side), scenarios(), {}
    for key in keys:
        lib_key = (*key, PRESET, ())
        if lib_key not in planner.library:
            out[key] = planner.failed.get(lib_key, "not solved")
            continue
        sc = table[key]
        inc, others = ball_arcs(sc, hands, side)
        q0, qd0, qdd0 = planner.nominal_start(sc.prev)
        # the library's own solution again (the SQP from it converges at once): the plan to sample
        plan = planner.plan(CycleRequest(side, q0, qd0, qdd0, sc.prev, sc.next, inc, others, preset=PRESET,
                                         incoming_throw=sc.incoming or None), warm="library")
        out[key] = cycle_load(plan, dyn, LIMITS, key) if plan.success else plan.status
    return out


def verdict(subject: Subject, results: dict[str, dict[Triple, CycleLoad | str]]) -> dict:
    """The subject's answer from both arms' triples: feasible or not, what fails, the peaks and the binding."""
    from juggling_studio.planner.dynamics_constraints import LIMITS

    phases = []
    for ph in subject.phases:
        failing = sorted(({"side": side, "triple": list(t), "status": results[side][t]}
                          for side in ph for t in ph[side] if not isinstance(results[side][t], CycleLoad)),
                         key=lambda f: (f["side"], f["triple"]))
        phases.append({side: sorted(map(list, ph[side])) for side in ph} | {"failing": failing})
    ok = [not ph["failing"] for ph in phases]
    # the peaks of the plans it would be juggled with: the triples of its feasible phases
    loads = sorted({(side, t): results[side][t] for ph, good in zip(subject.phases, ok) if good
                    for side in ph for t in ph[side]}.items())
    loads = [(side, ld) for (side, _), ld in loads]
    out = {"name": subject.name, "kind": subject.kind,
           "verdict": "feasible" if all(ok) else "one phase" if any(ok) else "beyond",
           "failing": sorted({(f["side"], tuple(f["triple"])): f for ph in phases for f in ph["failing"]}.values(),
                             key=lambda f: (f["triple"], f["side"])),
           "phases": phases, "peak_torque": None, "peak_torque_at": None, "binding": None}
    if not loads:
        return out
    per_joint = [max(loads, key=lambda sl: sl[1].torque[j]) for j in range(4)]
    out["peak_torque"] = [ld.torque[j] for j, (_, ld) in enumerate(per_joint)]
    out["peak_torque_at"] = [{"side": s, "triple": list(ld.triple)} for s, ld in per_joint]
    out["peak_speed"] = [max(ld.speed[j] for _, ld in loads) for j in range(4)]
    out["torque_usage"] = [max(ld.torque_usage[m] for _, ld in loads) for m in range(4)]
    out["speed_usage"] = [max(ld.speed_usage[m] for _, ld in loads) for m in range(4)]
    out["binding"] = {what: _largest(loads, what) for what in ("torque", "speed")}
    out["torque_limit"] = LIMITS.joint_torque_box().tolist()
    return out


MOTOR_JOINTS = ("J1", "J2/J3", "J2/J3", "J4")   # the shoulder differential drives J2 and J3 with M2 and M3


def _largest(loads: list[tuple[str, CycleLoad]], what: str) -> dict:
    """The motor whose torque (or speed) comes nearest its limit (or passes it most), and where."""
    usage, m, side, ld = max(((getattr(ld, f"{what}_usage")[m], m, s, ld) for s, ld in loads for m in range(4)),
                             key=lambda c: c[0])
    return {"motor": f"M{m + 1}", "joints": MOTOR_JOINTS[m], "usage": usage, "side": side, "triple": list(ld.triple)}


def measure(subjects: list[Subject], sides: tuple[str, ...] = SIDES, progress_factory=None) -> dict:
    """Solve every triple the subjects need with each arm; their verdicts, the limits and the triples' loads."""
    from juggling_studio.planner.dynamics_constraints import LIMITS

    check_subjects(subjects)
    if len(sides) == 1:   # one arm: it is asked every triple of both hands (the other arm is not measured)
        subjects = [Subject(s.name, s.kind, [{sides[0]: s.triples()}]) for s in subjects]
    results = {side: solve_side(side, set().union(*(s.triples(side) for s in subjects)), progress_factory)
               for side in sides}
    rows = [verdict(s, results) for s in subjects]
    return {
        "preset": PRESET, "sides": list(sides),
        "limits": {"motor_torque_nm": LIMITS.motor_torque.tolist(), "motor_speed_rad_s": LIMITS.motor_speed.tolist(),
                   "joint_torque_box_nm": LIMITS.joint_torque_box().tolist(), "rotor_inertia": LIMITS.rotor_inertia},
        "subjects": rows,
        "triples": {side: {",".join(map(str, t)): (asdict(v) if isinstance(v, CycleLoad) else {"status": v})
                           for t, v in sorted(results[side].items())} for side in sides},
    }
