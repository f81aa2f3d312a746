"""Where the studio keeps its files: one home folder, never a path taken from a request.

`JUGGLING_STUDIO_HOME` overrides the default `~/.juggling-studio` (tests point it at a tmp dir).
The compile cache is separate (`JUGGLING_STUDIO_CACHE`, default `~/.cache/juggling-studio`) so that a
fresh studio home, as every test server gets, does not recompile the planner's functions.
"""

from __future__ import annotations

import os
from pathlib import Path


def studio_home() -> Path:
    home = Path(os.environ.get("JUGGLING_STUDIO_HOME", Path.home() / ".juggling-studio"))
    home.mkdir(parents=True, exist_ok=True)
    return home


def cache_dir() -> Path:
    """Compiled CasADi functions and solution libraries (safe to delete)."""
    path = Path(os.environ.get("JUGGLING_STUDIO_CACHE", Path.home() / ".cache" / "juggling-studio"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def results_dir() -> Path:
    """Run results (JSON, written atomically) and the runs database."""
    path = studio_home() / "results"
    path.mkdir(parents=True, exist_ok=True)
    return path
