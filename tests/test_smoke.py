"""The package imports and the console command answers."""

import subprocess
import sys


def test_cli_help_lists_commands() -> None:
    out = subprocess.run([sys.executable, "-m", "server", "--help"], capture_output=True, text=True)
    assert out.returncode == 0
    assert "bench" in out.stdout
