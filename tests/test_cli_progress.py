"""Progress off a terminal: a line at the start and at each tenth, a heartbeat line on long runs between tenths,
one at the end."""

from __future__ import annotations

import io

from juggling_studio.cli import progress


def test_plain_bar_writes_tenths_and_the_end() -> None:
    out = io.StringIO()
    bar = progress.progress_bar(100, "walk", "catch", file=out)
    for _ in range(100):
        bar.update()
    bar.close()
    lines = out.getvalue().splitlines()
    assert [ln.split()[1] for ln in lines] == [f"{n}/100" for n in (1, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100)]


def test_plain_bar_writes_a_heartbeat_between_tenths(monkeypatch) -> None:
    clock = [0.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = progress.PlainProgress(1_000_000, "walk", "catch", out)
    bar.update(5)                  # the start's line
    bar.update(5)                  # no tenth yet, no time gone: nothing more
    assert out.getvalue().splitlines() == ["walk: 5/1000000 catch (0 %, 0.0 s)"]
    clock[0] = progress.HEARTBEAT_S + 1.0
    bar.update(5)                  # still before the first tenth, but ten minutes on: a line
    assert out.getvalue().splitlines()[1:] == [f"walk: 15/1000000 catch (0 %, {progress.HEARTBEAT_S + 1.0:.1f} s)"]
    bar.update(5)                  # just written: no other line at once
    assert len(out.getvalue().splitlines()) == 2
