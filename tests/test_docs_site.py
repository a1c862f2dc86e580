"""The built documentation site in a real browser, opened from ``site/index.html`` as a file
(no server, no network): clicking the navigation goes from page to page, the maths is typeset
by the bundled MathJax and the offline search finds a page. Needs mkdocs and a Chromium
(``apt-get install chromium``); skipped where either is missing."""

from __future__ import annotations

import asyncio
import json
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no chromium to open the site with")


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("mkdocs")
    out = tmp_path_factory.mktemp("site")
    subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        check=True,
        capture_output=True,
        timeout=600,
    )
    return out


def _port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class _Page:
    """One Chromium tab driven over the DevTools protocol (tornado's websocket client)."""

    def __init__(self, ws: Any) -> None:
        self.ws, self.n = ws, 0

    async def call(self, method: str, **params: Any) -> dict[str, Any]:
        self.n += 1
        await self.ws.write_message(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            message = json.loads(await self.ws.read_message())
            if message.get("id") == self.n:
                return message.get("result", {})

    async def js(self, expression: str) -> Any:
        out = await self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return out.get("result", {}).get("value")

    async def wait(self, expression: str, seconds: float = 20.0) -> Any:
        """The value of ``expression`` once truthy (polled), or its last value."""
        value = None
        for _ in range(int(seconds / 0.25)):
            value = await self.js(expression)
            if value:
                break
            await asyncio.sleep(0.25)
        return value


def _browse(site: Path, steps: Any) -> Any:
    websocket = pytest.importorskip("tornado.websocket")
    port = _port()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", f"--remote-debugging-port={port}"]
    proc = subprocess.Popen(
        [str(BROWSER), *flags, "about:blank"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        for _ in range(100):
            try:
                tabs = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json"))
                break
            except OSError:
                time.sleep(0.1)
        url = next(t["webSocketDebuggerUrl"] for t in tabs if t["type"] == "page")

        async def run() -> Any:
            page = _Page(await websocket.websocket_connect(url, max_message_size=2**26))
            await page.call("Page.enable")
            await page.call("Page.navigate", url=(site / "index.html").as_uri())
            await page.wait("document.readyState === 'complete'")
            return await steps(page)

        return asyncio.run(run())
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def test_navigation_between_pages_and_rendered_maths(site):
    async def steps(page: _Page) -> list[tuple[str, int, int]]:
        seen = []
        for text in ("Getting started", "Algorithm (design document)", "Command line"):
            await page.js(
                "[...document.querySelectorAll('nav.md-nav--primary a')]"
                f".find(a => a.textContent.trim() === {text!r}).click()"
            )
            await page.wait(f"document.title.startsWith({text!r})")
            await page.wait("document.readyState === 'complete'")
            await page.wait(
                "!document.querySelector('.arithmatex') || "
                "document.querySelectorAll('mjx-container svg').length > 0"
            )
            rendered = await page.js("document.querySelectorAll('mjx-container svg').length")
            raw = await page.js(
                "[...document.querySelectorAll('.arithmatex')]"
                ".filter(e => !e.querySelector('mjx-container')).length"
            )
            seen.append((await page.js("location.href"), rendered, raw))
        return seen

    pages = _browse(site, steps)
    assert [href.rsplit("/", 2)[-2:] for href, _, _ in pages] == [
        [site.name, "getting-started.html"],
        [site.name, "algorithm.html"],
        ["api", "cli.html"],
    ]
    _, rendered, raw = pages[1]
    assert rendered >= 30 and raw == 0  # every formula of the design document typeset


def test_search_works_offline(site):
    async def steps(page: _Page) -> Any:
        await page.call("Page.navigate", url=(site / "index.html").as_uri() + "?q=certificate")
        meta = "document.querySelector('.md-search-result__meta')?.textContent.trim() || ''"
        return await page.wait(f"({meta}).includes('matching') && ({meta})") or await page.js(meta)

    meta = _browse(site, steps)
    assert meta and "matching document" in meta
