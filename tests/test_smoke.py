"""The package imports and the console command lists every command the README documents."""

import subprocess
import sys

COMMANDS = ("bench", "check", "patterns", "transition", "graph", "plan", "run", "campaign", "plots", "serve", "limits",
            "report", "clearance")


def test_cli_help_lists_commands() -> None:
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    missing = [c for c in COMMANDS if f"    {c} " not in out.stdout and f"    {c}\n" not in out.stdout]
    assert not missing, (missing, out.stdout)


def test_unknown_command_exits_2_without_traceback() -> None:
    out = subprocess.run([sys.executable, "-m", "juggling_studio", "juggle"], capture_output=True, text=True)
    assert out.returncode == 2
    assert "invalid choice" in out.stderr and "Traceback" not in out.stderr


def test_one_blas_thread_even_when_numpy_came_first() -> None:
    """A script that imports numpy before the package still plans with one BLAS thread (two made the
    planner's small eigh 10-100x slower under load)."""
    code = ("import numpy, juggling_studio\n"
            "from threadpoolctl import threadpool_info\n"
            "print(sorted({d['num_threads'] for d in threadpool_info() if d['user_api'] == 'blas'}))\n")
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[1]", out.stdout
