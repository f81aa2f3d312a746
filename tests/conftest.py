"""Shared fixtures: a real studio (`juggling-studio serve`) on 127.0.0.1, its home in a tmp dir."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable, Iterator

import httpx
import pytest

REPO = Path(__file__).resolve().parents[1]
ARTIFACTS = REPO / "tests" / "artifacts"


class Studio:
    """One `juggling-studio serve --port 0` process; `restart()` keeps its home (and so its runs)."""

    def __init__(self, home: Path, args: list[str]) -> None:
        self.home, self.args = home, args
        self.proc: subprocess.Popen | None = None
        self.url = ""
        self.log = home / "serve.log"

    def start(self, timeout: float = 90.0) -> "Studio":
        env = dict(os.environ, JUGGLING_STUDIO_HOME=str(self.home), PYTHONUNBUFFERED="1")
        self._log_file = open(self.log, "a")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "juggling_studio", "serve", "--port", "0", *self.args],
            cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=self._log_file, text=True,
        )
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()  # the address line comes first, before the services start
        match = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if not match:
            self.stop()
            raise RuntimeError(f"serve printed {line!r}; log:\n{self.log.read_text()}")
        self.url = f"http://127.0.0.1:{match.group(1)}"
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"serve exited with {self.proc.returncode}; log:\n{self.log.read_text()}")
            try:
                if httpx.get(self.url + "/api/health", timeout=2).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        self.stop()
        raise RuntimeError(f"serve did not answer within {timeout} s; log:\n{self.log.read_text()}")

    def stop(self) -> None:
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)  # uvicorn shuts down cleanly (lifespan stops the services)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self.proc = None

    def restart(self) -> "Studio":
        self.stop()
        return self.start()

    def get(self, path: str, **kw) -> httpx.Response:
        return httpx.get(self.url + path, timeout=30, **kw)

    def post(self, path: str, **kw) -> httpx.Response:
        return httpx.post(self.url + path, timeout=30, **kw)

    def delete(self, path: str, **kw) -> httpx.Response:
        return httpx.delete(self.url + path, timeout=30, **kw)


@pytest.fixture
def start_studio(tmp_path: Path) -> Iterator[Callable[..., Studio]]:
    """Start studios (each with `args` for serve); all are stopped at the end of the test."""
    started: list[Studio] = []

    def start(*args: str, home: Path | None = None) -> Studio:
        studio = Studio(home or tmp_path / "home", list(args))
        studio.home.mkdir(parents=True, exist_ok=True)
        started.append(studio)
        return studio.start()

    yield start
    for studio in started:
        studio.stop()


@pytest.fixture(scope="session")
def planner_ready() -> None:
    """Build the juggler once in this process, so that the planner's compiled functions are on disk
    before a studio or a run worker needs them (a cold cache costs minutes, once per machine)."""
    from juggling_studio.sim.juggler import Juggler

    Juggler().start("3")


@pytest.fixture(scope="session")
def sync_planner_ready(planner_ready: None) -> None:
    """The same for sync patterns: their warm-start libraries are built at the first sync plan on a machine
    (a minute or more on a loaded core), which a studio's first sync switch would otherwise wait for."""
    from juggling_studio.sim.juggler import SIDES, default_planner_factory

    make = default_planner_factory("full", sync=True)   # builds the sync triples once and saves them
    assert all(make(side).has_sync_library("full") for side in SIDES)


@pytest.fixture(scope="module")
def live_studio(tmp_path_factory: pytest.TempPathFactory, planner_ready: None) -> Iterator[Studio]:
    """One studio with the live view, shared by a module's tests (starting one costs seconds)."""
    studio = Studio(tmp_path_factory.mktemp("live-home"), [])
    studio.start()
    yield studio
    studio.stop()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS
