"""Headless Chromium (Debian's) driven over its DevTools protocol with
aiohttp's WebSocket client: just what the dashboard's tests need (open a
page, evaluate JavaScript, click, type, take a screenshot)."""
import asyncio
import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import aiohttp


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    """One headless Chromium with a fresh profile; `page()` is its first tab."""

    def __init__(self, width=1280, height=800):
        self.width, self.height = width, height

    async def __aenter__(self):
        # Chromium's helpers may still write into the profile as it is removed.
        self.profile = tempfile.TemporaryDirectory(prefix="chute-web-chromium.", ignore_cleanup_errors=True)
        args = [find_chromium(), "--headless=new", "--remote-debugging-port=0",
                f"--user-data-dir={self.profile.name}", f"--window-size={self.width},{self.height}",
                "--no-first-run", "--no-default-browser-check", "--disable-gpu", "--disable-extensions",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--no-proxy-server", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run its sandbox as root
        self.log = open(Path(self.profile.name) / "chromium.log", "w")
        self.process = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        active = Path(self.profile.name) / "DevToolsActivePort"
        deadline = time.monotonic() + 30
        while not (active.exists() and len(active.read_text().split()) >= 2):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"chromium did not start (see {self.log.name})")
            await asyncio.sleep(0.1)
        port = active.read_text().split()[0]
        self.session = aiohttp.ClientSession()
        for _ in range(100):
            async with self.session.get(f"http://127.0.0.1:{port}/json/list") as r:
                pages = [t for t in await r.json() if t["type"] == "page"]
            if pages:
                break
            await asyncio.sleep(0.1)
        self.page = Page(await self.session.ws_connect(pages[0]["webSocketDebuggerUrl"], max_msg_size=0))
        self.page.start()
        await self.page.send("Page.enable")
        await self.page.send("Runtime.enable")
        return self

    async def __aexit__(self, *exc):
        await self.page.close()
        await self.session.close()
        self.log.close()
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.profile.cleanup()


class Page:
    def __init__(self, ws):
        self.ws, self.next_id, self.pending, self.events = ws, 1, {}, []

    def start(self):
        self.reader = asyncio.get_running_loop().create_task(self._read())

    async def _read(self):
        async for msg in self.ws:
            m = json.loads(msg.data)
            if "id" in m and m["id"] in self.pending:
                self.pending.pop(m["id"]).set_result(m)
            elif "method" in m:
                self.events.append(m)
                del self.events[:-500]

    async def send(self, method, **params):
        i = self.next_id
        self.next_id += 1
        future = asyncio.get_running_loop().create_future()
        self.pending[i] = future
        await self.ws.send_str(json.dumps({"id": i, "method": method, "params": params}))
        reply = await asyncio.wait_for(future, 30)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply["result"]

    async def goto(self, url):
        await self.send("Page.navigate", url=url)
        await self.wait_for("document.readyState === 'complete' && location.href !== 'about:blank'", 30)

    async def evaluate(self, expression):
        result = await self.send("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    async def wait_for(self, expression, timeout, what=None):
        """The value of `expression` once it is truthy; AssertionError after `timeout` s."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                value = await self.evaluate(expression)
            except RuntimeError:
                value = None
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"not within {timeout} s: {what or expression}")
            await asyncio.sleep(0.1)

    async def set_value(self, selector, text):
        await self.evaluate(f"(() => {{ const e = document.querySelector({json.dumps(selector)}); e.focus(); "
                            f"e.value = {json.dumps(text)}; e.dispatchEvent(new Event('input')); }})()")

    async def click(self, selector):
        """A real mouse click at the element's centre (Input.dispatchMouseEvent), not element.click()."""
        box = await self.evaluate(f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                                  ".getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()")
        for kind in ("mousePressed", "mouseReleased"):
            await self.send("Input.dispatchMouseEvent", type=kind, x=box[0], y=box[1], button="left", clickCount=1)

    async def screenshot(self, path):
        data = await self.send("Page.captureScreenshot", format="png")
        Path(path).write_bytes(base64.b64decode(data["data"]))

    async def close(self):
        await self.ws.close()
        self.reader.cancel()
