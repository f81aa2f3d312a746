"""CLI: `juggling-studio run ...` (simulated juggling runs), `plots` and `bench sim` (`campaign`: campaign_commands)."""

from __future__ import annotations

import argparse
import json
import sys

from juggling_studio.cli import UsageError


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    """Add `run` and the `bench sim` target."""
    run = commands.add_parser(
        "run", help="juggle in MuJoCo until N consecutive catches or the first drop",
        description="Juggle a pattern, a sequence of patterns, back and forth between two patterns, or a "
                    "random walk, counting catches by the physics. Stops at the first drop.")
    run.add_argument("patterns", nargs="*", help="siteswap pattern(s), e.g. 423, or sync ones such as \"(4,4)\"")
    kind = run.add_mutually_exclusive_group()
    kind.add_argument("--between", action="store_true", help="back and forth between two patterns")
    kind.add_argument("--sequence", action="store_true", help="the patterns in turn, with transitions")
    kind.add_argument("--walk", action="store_true", help="seeded random walk on the (balls, max height) graph")
    run.add_argument("--balls", type=int, help="balls of a --walk")
    run.add_argument("--sync", action="store_true",
                     help="a --walk on the sync state graph (both hands throw at once; even throws, max height 8); "
                          "sync patterns such as (4,4) or (6x,4)* are told by their text")
    run.add_argument("--max-height", type=int, default=9, help="highest throw (default 9)")
    run.add_argument("--catches", type=int, default=1000, help="stop after this many catches (default 1000)")
    run.add_argument("--preset", default="full", help="constraint preset: full, full+avoid (ball-ball avoidance), baseline, no-rollout, "
                                                      "no-premature-contact")
    run.add_argument("--seed", type=int, default=0)
    run.add_argument("--ball-collisions", action="store_true",
                     help="let balls collide with each other (off by default, see docs/simulation.md)")
    world = run.add_argument_group("beyond the idealized world (issue 12; each off by default, docs/simulation.md)")
    world.add_argument("--tracker-noise", type=float, default=0.0, metavar="MM",
                       help="plan from a simulated camera + Kalman filter with this position noise (sigma, mm)")
    world.add_argument("--tracker-latency", type=float, default=0.0, metavar="MS",
                       help="camera frames reach the filter this late (ms)")
    world.add_argument("--camera-hz", type=float, default=None, metavar="HZ",
                       help="camera rate (default 150 Hz once the tracker is on)")
    world.add_argument("--planning-latency", default="0", metavar="MS|measured",
                       help="a new plan acts only this many ms after its takeoff, the arm following its previous "
                            "reference meanwhile; 'measured' uses each solve's wall time (not reproducible)")
    world.add_argument("--torque-limits", action="store_true",
                       help="the WAM's motor limits: actuator ctrlrange in the scene and the full+limits planner")
    run.add_argument("--checkpoint-every", type=int, default=1000, metavar="N",
                     help="write a checkpoint every N catches and at a stop (default 1000), see --resume")
    run.add_argument("--resume", metavar="RUN_ID",
                     help="continue a stopped or killed run from its last checkpoint (its configuration is "
                          "the checkpoint's: give no patterns); the code must be the one it started on")
    run.add_argument("--json", action="store_true", help="print the result as JSON")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    run.set_defaults(func=_run)

    plots = commands.add_parser("plots", help="figures (Fig. 6, Fig. 7, catches) from the saved run results")
    plots.set_defaults(func=_plots)

    b = bench.add_parser("sim", help="real-time factor of the whole loop vs raw mj_step, for 3, 5 and 9 balls")
    b.add_argument("--seconds", type=float, default=6.0, help="simulated seconds per measurement")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=_bench)


def _config_from_args(args: argparse.Namespace):
    from juggling_studio.sim.runs import RunConfig
    from juggling_studio.siteswap.sync.notation import is_sync_text

    if args.walk:
        if args.patterns:
            raise UsageError("--walk takes --balls, not patterns (e.g. run --walk --balls 5 --max-height 9)")
        kind = "walk"
    elif args.between:
        kind = "between"
    elif args.sequence:
        kind = "sequence"
    else:
        kind = "pattern"
        if len(args.patterns) > 1:
            raise UsageError("several patterns: add --sequence (in turn) or --between (two, back and forth)")
    if args.sync and kind != "walk" and not all(is_sync_text(p) for p in args.patterns):
        raise UsageError("--sync is for walks (run --walk --sync --balls 4 --max-height 8); sync patterns are told by "
                         "their text, e.g. run \"(4,4)\"")
    if kind != "walk" and not args.patterns:
        raise UsageError("give a pattern, e.g. `juggling-studio run 423 --catches 100`")
    return RunConfig(kind=kind, patterns=tuple(args.patterns), balls=args.balls, max_height=args.max_height,
                     catches=args.catches, preset=args.preset, seed=args.seed,
                     ball_collisions=args.ball_collisions, tracker_noise_mm=args.tracker_noise,
                     tracker_latency_ms=args.tracker_latency, camera_hz=args.camera_hz,
                     planning_latency=_planning_latency(args.planning_latency), torque_limits=args.torque_limits,
                     sync=args.sync and kind == "walk")


def _planning_latency(text: str) -> float | str:
    if text.strip().lower() == "measured":
        return "measured"
    try:
        return float(text)
    except ValueError:
        raise UsageError(f"--planning-latency takes a number of ms or 'measured', got {text!r}") from None


def _run(args: argparse.Namespace) -> int:
    from juggling_studio.sim.checkpoint import CheckpointError, RunCheckpoints
    from juggling_studio.sim.runs import RunConfig, RunConfigError, check_config, execute_run, new_run_id

    if args.checkpoint_every < 1:
        raise UsageError("--checkpoint-every must be a positive number of catches")
    if args.resume:
        if args.patterns or args.walk or args.between or args.sequence:
            raise UsageError("--resume takes the run's configuration from its checkpoint: give no patterns or kind")
        try:
            _, saved = RunCheckpoints.load(args.resume)
        except CheckpointError as exc:
            raise UsageError(str(exc)) from exc
        config, run_id = RunConfig.from_dict(saved["config"]), args.resume
        print(f"resuming run {run_id} at catch {saved['session']['juggler']['catches']}", file=sys.stderr)
    else:
        config, run_id = _config_from_args(args), new_run_id()
    try:
        check_config(config)
    except RunConfigError as exc:
        raise UsageError(str(exc)) from exc
    if not args.resume:
        print(f"run id {run_id} (stop with Ctrl-C; continue with --resume {run_id})", file=sys.stderr)
    bar = None
    if not args.no_progress:
        from juggling_studio.cli.progress import progress_bar

        bar = progress_bar(config.catches, config.label[:60], "catch")

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.n = done
            bar.refresh()

    stop = _StopOnSignal()
    try:
        result = execute_run(config, progress=progress, should_stop=stop, run_id=run_id,
                             checkpoint_every=args.checkpoint_every, resume=bool(args.resume))
    except CheckpointError as exc:
        raise UsageError(str(exc)) from exc
    finally:
        stop.restore()
        if bar is not None:
            bar.close()
    if args.json:
        print(json.dumps(result.to_dict(), indent=1))
    else:
        status = "completed" if result.completed else "DROP" if result.drops else "stopped"
        print(f"{config.label} [{config.preset}, seed {config.seed}]: {result.catches} consecutive catches, "
              f"{status}; {result.sim_seconds:.1f} s simulated in {result.wall_seconds:.1f} s "
              f"({result.realtime_factor:.1f}x real time), planning {result.planning_ms['mean']:.1f} ms mean")
        for d in result.drop_events:
            print(f"  drop at t = {d['time']:.2f} s (beat {d['beat']}): ball {d['ball']}, its {d['throw']}-throw "
                  f"of beat {d['thrown_beat']} to the {d['hand']} hand: {d['reason']}")
        if result.touches_in_flight.get("count"):
            print(f"  touched by an arm in flight (no catch): {result.touches_in_flight['count']}")
        print(f"  ball-ball {'contacts' if config.ball_collisions else 'pass-throughs'}: {result.ball_contacts}")
        world = {k: result.extra[k] for k in ("tracker_fallbacks", "planning_latency_ms", "torque_saturated_checks")
                 if k in result.extra}
        if world:
            print(f"  world: {json.dumps(world)}")
        if result.stopped:
            print(f"  stopped at a checkpoint: continue with `juggling-studio run --resume {run_id}`")
        from juggling_studio.paths import results_dir

        print(f"  result: {results_dir() / result.file}")
    return 0 if result.completed or not result.drops else 1


class _StopOnSignal:
    """SIGINT / SIGTERM ask the run to stop at the next beat (it then writes a checkpoint); a second
    SIGINT interrupts at once. Why: a clean stop of a long run loses nothing."""

    def __init__(self) -> None:
        import signal

        self.requested = False
        self._old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        for s in self._old:
            signal.signal(s, self._handle)

    def _handle(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        print("\nstopping at the next beat (writing a checkpoint)...", file=sys.stderr)

    def __call__(self) -> bool:
        return self.requested

    def restore(self) -> None:
        import signal

        for s, h in self._old.items():
            signal.signal(s, h)


def _plots(args: argparse.Namespace) -> int:
    from juggling_studio.evaluation.plots import load_results, make_plots
    from juggling_studio.paths import results_dir

    if not load_results():
        raise UsageError(f"no run results in {results_dir()}: run `juggling-studio run 423` or a campaign first")
    for path in make_plots():
        print(path)
    return 0


def _bench(args: argparse.Namespace) -> int:
    from juggling_studio.sim.bench import bench_sim

    if args.seconds <= 0:
        raise UsageError("--seconds must be positive")
    rows = bench_sim(seconds=args.seconds)
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    print(f"{'pattern':>8} {'balls':>5} {'loop x RT':>10} {'raw mj_step x RT':>17} {'ratio':>6} {'cpu ratio':>9} "
          f"{'plan ms':>8} {'ctrl+phys us/step':>18} {'catches':>8} {'drops':>6}   CPU ms a beat: raw / plan / rest")
    for r in rows:
        b = r["beat_cpu_ms"]
        print(f"{r['pattern']:>8} {r['balls']:>5} {r['loop_rtf']:>10.1f} {r['raw_rtf']:>17.1f} "
              f"{r['ratio']:>6.2f} {r['cpu_ratio']:>9.2f} {r['plan_ms_mean']:>8.1f} {r['step_us']:>18.1f} {r['catches']:>8} "
              f"{r['drops']:>6}   {b['raw_physics']:.1f} / {b['planning']:.1f} / {b['control_and_checks']:.1f}")
    return 0
