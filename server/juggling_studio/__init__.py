"""Juggling Studio: siteswap planning, catch-and-throw optimization and MuJoCo juggling.

Packages depend one way: siteswap <- robot <- planner <- sim <- evaluation <- api/viewer <- cli.
"""

import os
import sys
from pathlib import Path

# One BLAS thread, set before numpy loads (overridable): every matrix here is small (at most ~500 x 500),
# and OpenBLAS's threaded LU, spinning for its helper threads on this 2-core machine under load, held
# the live view's planner set-up for over 4 minutes in 2 of 4 fresh starts (gdb: dgetrf_parallel in
# numpy.linalg.inv); with one thread the studio juggled 11 s after `serve` (docs/planner.md).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
if "numpy" in sys.modules and os.environ["OPENBLAS_NUM_THREADS"] == "1":
    # numpy came first (a script, a notebook, a test runner): its OpenBLAS already started its threads,
    # and with two of them one 96 x 96 eigh in the planner took 8-125 ms of CPU under load, not 0.7
    from threadpoolctl import threadpool_limits

    threadpool_limits(1, user_api="blas")

REPO_ROOT = Path(__file__).resolve().parents[2]  # server/juggling_studio/__init__.py
ASSETS_DIR = REPO_ROOT / "assets"
WEB_DIR = REPO_ROOT / "web"

__version__ = "0.1.0"
