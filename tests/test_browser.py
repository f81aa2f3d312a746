"""A person's path through the studio, in Debian's Chromium driven by Playwright (never `playwright install`).

Open `/`, type 423 into the live view and press Juggle: the catch counter rises and a state of 423
is highlighted in the graph; type 432: the explanation shows; click a graph node: the transition
is flown (the path to it is highlighted). A second browser watches at the same time.
"""

from __future__ import annotations

import shutil
import time

import pytest
from playwright import sync_api  # a dependency (pyproject): missing is a failure, not a silent skip

pytestmark = [pytest.mark.browser, pytest.mark.slow]

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
LOOP_423 = {"111000000", "110100000"}


def poll(check, timeout=45.0, every=0.25):
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        last = check()
        if last:
            return last
        time.sleep(every)
    raise AssertionError(f"not seen within {timeout} s (last: {last!r})")


def test_type_click_and_watch(live_studio, artifacts) -> None:
    # The juggler first (without the planner's compiled cache its set-up takes minutes).
    poll(lambda: live_studio.get("/api/live").json().get("simulating"), timeout=400, every=1.0)
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 760})
            page.goto(live_studio.url + "/")
            assert page.get_by_role("link", name="/docs").get_attribute("href") == "/docs"
            view = page.frame_locator("#view")
            siteswap = view.locator("div.mantine-Flex-root:has(label:text-is('Siteswap')) input")
            siteswap.wait_for(timeout=60_000)

            # A second browser at the same time gets its own live view through the same relay.
            other = browser.new_context().new_page()
            other.goto(live_studio.url + "/")
            other.frame_locator("#view").get_by_role("button", name="Juggle").wait_for(timeout=60_000)

            def type_and_juggle(text: str, seen) -> None:
                """As a person does: type, then press Juggle (viser sends the typed value a moment
                after the keystrokes; under load a click can overtake it, so press again if nothing
                happened)."""
                siteswap.fill(text)
                for _ in range(3):
                    page.wait_for_timeout(600)
                    view.get_by_role("button", name="Juggle").click()
                    try:
                        poll(seen, timeout=20)
                        return
                    except AssertionError:
                        continue
                poll(seen, timeout=1)

            # Type 423: it is juggled.
            type_and_juggle("423", lambda: page.locator("#pattern").inner_text() == "423")
            before = int(page.locator("#catches").inner_text())
            poll(lambda: int(page.locator("#catches").inner_text()) >= before + 3)
            poll(lambda: page.locator("#graph circle.node.current").get_attribute("data-state") in LOOP_423
                 and page.locator("#pattern").inner_text() == "423")
            assert page.locator("#graph circle.node.loop").count() >= 2  # 423's loop is highlighted
            assert view.get_by_text("Juggling 423").is_visible()

            # Type 432: the explanation shows, nothing else changes.
            type_and_juggle("432", lambda: view.get_by_text("both land at beat 4").is_visible())
            assert page.locator("#pattern").inner_text() == "423"

            # Click a graph node: the juggler flies there (the path to it is highlighted).
            target = "101010000"
            page.locator(f'#graph circle[data-state="{target}"]').click()
            poll(lambda: "target" in page.locator(f'#graph circle[data-state="{target}"]').get_attribute("class"),
                 timeout=20)
            poll(lambda: page.locator("#graph path.edge.path").count() > 0
                 or live_studio.get("/api/live").json()["target_visits"] > 0, timeout=20)
            page.screenshot(path=str(artifacts / "browser.png"))
            other.screenshot(path=str(artifacts / "browser-second.png"))
            assert live_studio.get("/api/live").json()["clients"] >= 2
        finally:
            if "page" in locals():
                page.screenshot(path=str(artifacts / "browser-last.png"))
            browser.close()
