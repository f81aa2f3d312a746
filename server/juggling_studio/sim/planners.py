"""The real planners a juggling session uses, built once per hand and thread and reset per session."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np


def switch_points(side: str) -> tuple[np.ndarray, np.ndarray]:
    """Nominal (takeoff, touchdown) points of a hand: the robot package's contact switches."""
    from juggling_studio.robot import switches

    return switches.takeoff_pos(side), switches.touchdown_pos(side)


_PLANNERS: dict[tuple[str, int, bool, str | None], tuple[Any, dict]] = {}


def default_planner_factory(preset: str, compiled: str | None = None, sync: bool = False) -> Callable[[str], Any]:
    """Real planners, one per hand and thread, built once (loading the compiled solver takes
    seconds). Why the library reset: the planner keeps the first solution of each throw combination
    as a warm start; starting every session from the same library snapshot keeps a run a function
    of its configuration and seed (a library saved to disk in between still changes it). `sync`: a
    sync session's planners hold the sync triples' library too (built once, ~40 s a hand, then cached)."""

    def make(side: str) -> Any:
        from juggling_studio.planner.dynamics_constraints import needs_limits, planner_for_preset

        # `compiled` is in the key: the live view's "background" planners (SX-evaluated until the compiled
        # library is built, whose last bits differ) are never handed to a run that expects compiled ones.
        key = (side, threading.get_ident(), needs_limits(preset), compiled)
        if key not in _PLANNERS:
            planner = planner_for_preset(side, preset, compiled=compiled)  # full+limits: its own problem
            _PLANNERS[key] = (planner, dict(getattr(planner, "library", {})))
        planner, snapshot = _PLANNERS[key]
        if sync and hasattr(planner, "has_sync_library") and not planner.has_sync_library(preset):
            planner.library = dict(snapshot)
            planner.build_library(preset, sync=True)   # adds the sync triples only: vanilla keys keep theirs
            snapshot = dict(planner.library)
            _PLANNERS[key] = (planner, snapshot)
        if hasattr(planner, "library"):
            planner.library = dict(snapshot)
        return planner

    return make


def long_cycle_planner(side: str, preset: str) -> Any:
    """The planner of a switch's 0.72 s cycle (planner.timing.LONG_GRID), one per hand and thread, its library
    reset to the snapshot it was built with (as `default_planner_factory` does): its triples are solved from the
    LQ guess on first use and saved, so a run is the same whether it found them on disk or made them."""
    from juggling_studio.planner.solver import Planner
    from juggling_studio.planner.timing import LONG_GRID

    key = (side, threading.get_ident(), "long", None)
    if key not in _PLANNERS:
        planner = Planner(side, grid=LONG_GRID)
        _PLANNERS[key] = (planner, dict(planner.library))
    planner, snapshot = _PLANNERS[key]
    planner.library = dict(snapshot)
    return planner

