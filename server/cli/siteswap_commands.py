"""CLI commands: siteswap_commands (placeholder until its owner fills it in)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    """Add this module's sub-commands (and bench targets)."""
