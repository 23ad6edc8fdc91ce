"""The dashboard (chute-web) in Debian's headless Chromium against a real
chuted running a short small scene: the page shows profiles that update,
its tilt control changes the run's tilt in Status, a refusal shows its
reason; the gateway refuses what comes without the token and cross-origin
WebSockets; a page reconnects by itself after the gateway restarts and
shows the gap, and follows the run through a restart of chuted. Prints the latency from a profile frame leaving chuted (and
from its receipt at the gateway) to its drawing in the page, and keeps a
screenshot under the build folder (its path printed)."""
import asyncio
import json
import statistics
import tempfile
import unittest
from pathlib import Path

import aiohttp
import numpy as np

from chute.analysis.profiles import stress_ratio
from chute.client import Client

from cdp import Browser, find_chromium
from harness import BUILD, RUN_TIME, SCENE, STATIC, Chuted, Gateway, free_port
from stream_clock import FrameClock

OUT = BUILD / "browser"
SKIP = 77  # ctest's SKIP_RETURN_CODE for this suite: no chromium or no page


def profiles_drawn(page):
    return page.evaluate("window.chuteWeb && window.chuteWeb.profilesDrawn")


@unittest.skipUnless(find_chromium(), "no chromium (deploy/install-deps.sh installs it)")
@unittest.skipUnless((STATIC / "index.html").is_file(), f"the page is not built ({STATIC})")
class DashboardTest(unittest.IsolatedAsyncioTestCase):
    @classmethod
    def setUpClass(cls):
        OUT.mkdir(parents=True, exist_ok=True)
        cls.tmp = tempfile.TemporaryDirectory(prefix="chute-web-test.")
        cls.chuted = Chuted(cls.tmp.name)
        with Client(cls.chuted.commands) as c:
            cls.run_id = c.start(SCENE, run_time=RUN_TIME, label="browser-test").run_id
        cls.gateway = Gateway(cls.chuted, OUT / "chute-web.log")

    @classmethod
    def tearDownClass(cls):
        cls.gateway.stop()
        with Client(cls.chuted.commands) as c:
            c.stop(cls.run_id)
        cls.chuted.stop()
        cls.tmp.cleanup()

    async def asyncSetUp(self):
        # The test's own waits on subprocesses are short; asyncio's debug mode
        # (on in these tests) would report each over 0.1 s.
        asyncio.get_running_loop().slow_callback_duration = 2.0

    def status(self):
        with Client(self.chuted.commands) as c:
            return c.status(self.run_id)

    async def test_profiles_update_and_the_tilt_control_steers_the_run(self):
        async with Browser(1280, 800) as b:
            page = b.page
            await page.goto(self.gateway.url)
            self.assertNotIn("token=", await page.evaluate("location.href"), "the token stays in the address bar")
            await page.wait_for(f"window.chuteWeb.state.run === {json.dumps(self.run_id)}", 10, "the run selected")
            first = await page.wait_for("window.chuteWeb.profilesDrawn >= 1 && "
                                        "document.getElementById('frame-line').textContent", 10, "a profile drawn")
            await page.wait_for("window.chuteWeb.profilesDrawn >= 10", 15, "ten profile frames drawn")
            later = await page.evaluate("document.getElementById('frame-line').textContent")
            self.assertNotEqual(first, later, "the profiles did not update")
            points = await page.evaluate("document.querySelectorAll('#profiles canvas').length")
            self.assertEqual(points, 4, "four profile plots")

            # The page's stress ratio is chute.analysis' definition.
            sxz, szz = [-1.0, -2.0, 0.5, None, -1.0], [2.0, 4.0, 1.0, 1.0, 0.0]
            ours = await page.evaluate(f"window.chuteWeb.stressRatio({json.dumps(sxz)}, {json.dumps(szz)})")
            theirs = stress_ratio(np.array(sxz, dtype=float), np.array(szz, dtype=float))
            for a, t in zip(ours, theirs):
                self.assertTrue((a is None and not np.isfinite(t)) or a == t, f"{ours} against {theirs}")

            # Set a tilt with the page's control: the run's tilt in Status follows.
            await page.set_value("#tilt", "24.5")
            await page.set_value("#rate", "")
            await page.click("#set-tilt")
            reply = await page.wait_for("(t => t.includes('ok') && t)(document.getElementById('reply').textContent)",
                                        10, "the reply shown")
            self.assertRegex(reply, r"tilt: ok, applies after step \d+")
            for _ in range(50):
                if self.status().tilt_deg == 24.5:
                    break
                await asyncio.sleep(0.1)
            self.assertEqual(self.status().tilt_deg, 24.5)
            await page.wait_for("document.getElementById('commands').textContent.includes('tilt_deg=24.5')", 10,
                                "the applied command listed")
            await page.wait_for("[...document.querySelectorAll('#runs td')].some(td => td.textContent === '24.5')",
                                5, "the runs table's tilt")

            # A refusal shows the service's field and reason.
            await page.set_value("#tilt", "95")
            await page.click("#set-tilt")
            refused = await page.wait_for("(t => t.includes('refused') && t)"
                                          "(document.getElementById('reply').textContent)", 10, "a refusal shown")
            self.assertIn("set_tilt.tilt_deg", refused)

            # The latency of a profile frame: from leaving chuted (its receipt by
            # a subscriber of chuted's own, FrameClock) and from its receipt at
            # the gateway, to its drawing in the page.
            clock = FrameClock(self.chuted.stream, self.run_id)
            try:
                # At least 5 s, and until 21 frames were both clocked and drawn
                # (a slow build, a sanitizer's, draws fewer per second), at most 60 s.
                for waited in range(1, 121):
                    await asyncio.sleep(0.5)
                    drawn = await page.evaluate("window.chuteWeb.drawn")
                    from_chuted = [at - clock.received[seq] for seq, at in drawn if seq in clock.received]
                    if waited >= 10 and len(from_chuted) > 20:
                        break
                latencies = await page.evaluate("window.chuteWeb.latencies")
            finally:
                clock.close()
            self.assertGreater(len(latencies), 20)
            self.assertGreater(len(from_chuted), 20, "frames seen both by the clock and drawn")

            def figures(values):
                return {"frames": len(values), "median_ms": statistics.median(values),
                        "p95_ms": float(np.percentile(values, 95)), "max_ms": max(values)}
            report = {"from_chuted": figures(from_chuted), "from_gateway": figures(latencies)}
            (OUT / "latency.json").write_text(json.dumps(report, indent=1) + "\n")
            for key, what in (("from_chuted", "leaving chuted"), ("from_gateway", "received by chute-web")):
                r = report[key]
                print(f"\nlatency, profile frame {what} -> drawn in the page: {r['frames']} frames, "
                      f"median {r['median_ms']:.1f} ms, 95th percentile {r['p95_ms']:.1f} ms, max {r['max_ms']:.1f} ms")
            print(f"({OUT / 'latency.json'})")
            self.assertLess(report["from_chuted"]["median_ms"], 250)

            shot = OUT / "dashboard-1280x800.png"
            await page.screenshot(shot)
            print(f"screenshot: {shot}")
        async with Browser(390, 844) as b:  # a phone's screen
            await b.page.goto(self.gateway.url)
            await b.page.wait_for("window.chuteWeb.profilesDrawn >= 2", 15, "profiles on a phone-sized page")
            wide = await b.page.evaluate("document.documentElement.scrollWidth <= window.innerWidth + 1")
            self.assertTrue(wide, "the page is wider than a phone's screen")
            shot = OUT / "dashboard-phone.png"
            await b.page.screenshot(shot)
            print(f"screenshot: {shot}")

    async def test_without_the_token_everything_is_refused(self):
        base, token = self.gateway.base, self.gateway.token
        tilt = self.status().tilt_deg
        # unsafe: the jar keeps cookies of an IP address's site (the gateway's, 127.0.0.1).
        async with aiohttp.ClientSession(cookie_jar=aiohttp.CookieJar(unsafe=True)) as s:
            for path in ("/", "/?token=wrong" + token[5:], "/static/main.js", "/api/runs", "/ws"):
                async with s.get(base + path, allow_redirects=False) as r:
                    self.assertEqual(r.status, 403, path)
            with self.assertRaises(aiohttp.WSServerHandshakeError) as refused:
                await s.ws_connect(f"{base}/ws?token=x{token}")
            self.assertEqual(refused.exception.status, 403)
            command = {"run": self.run_id, "command": "tilt", "tilt_deg": 20.0}
            async with s.post(base + "/api/command", json=command) as r:
                self.assertEqual(r.status, 403)
            async with s.post(base + "/api/command", json=command, headers={"X-Chute-Token": token[:-1]}) as r:
                self.assertEqual(r.status, 403)
            # The cookie of a page opened with the token is not enough for a command: it needs the header.
            async with s.get(f"{base}/?token={token}", allow_redirects=False) as r:
                self.assertEqual(r.status, 303)
            async with s.get(base + "/static/main.js") as r:
                self.assertEqual(r.status, 200, "the cookie lets the page's own files in")
            async with s.post(base + "/api/command", json=command) as r:
                self.assertEqual(r.status, 403)
            # Sizes: a command body past 16 KiB is refused before it is read.
            async with s.post(base + "/api/command", data=b"{" + b" " * 20000 + b"}",
                              headers={"X-Chute-Token": token, "Content-Type": "application/json"}) as r:
                self.assertEqual(r.status, 413)
        self.assertEqual(self.status().tilt_deg, tilt, "a refused command changed the run")
        async with Browser(800, 600) as b:
            await b.page.goto(self.gateway.base + "/")
            text = await b.page.evaluate("document.body.innerText")
            self.assertIn("a token is needed", text)

    async def test_a_page_follows_the_run_through_a_chuted_restart(self):
        # chuted checkpoints its run on SIGTERM and resumes it when started
        # again on the same run directory and ports: the page draws the
        # resumed run's frames by itself and says that chuted restarted.
        async with Browser(1280, 800) as b:
            await b.page.goto(self.gateway.url)
            await b.page.wait_for("window.chuteWeb.profilesDrawn >= 2", 15, "profiles drawn")
            await asyncio.to_thread(self.chuted.stop)
            await asyncio.sleep(1.0)
            drawn = await profiles_drawn(b.page)
            await asyncio.to_thread(self.chuted.start)
            await b.page.wait_for(f"window.chuteWeb.profilesDrawn > {drawn + 2}", 30,
                                  "profiles of the resumed run after chuted's restart")
            gaps = await b.page.evaluate("document.getElementById('gaps').textContent")
            self.assertIn("chuted restarted 1x", gaps)
            print(f"\nafter a chuted restart the page says: {gaps}")

    async def test_cross_origin_websockets_and_commands_are_refused(self):
        base, token = self.gateway.base, self.gateway.token
        async with aiohttp.ClientSession() as s:
            with self.assertRaises(aiohttp.WSServerHandshakeError) as refused:
                await s.ws_connect(f"{base}/ws?token={token}", origin="http://attacker.invalid")
            self.assertEqual(refused.exception.status, 403)
            async with s.post(base + "/api/command", json={"run": self.run_id, "command": "pause"},
                              headers={"X-Chute-Token": token, "Origin": "http://attacker.invalid"}) as r:
                self.assertEqual(r.status, 403)
            # The same origin is let in, and a late joiner gets the latest frame at once.
            async with s.ws_connect(f"{base}/ws?token={token}", origin=base) as ws:
                await ws.send_json({"type": "watch", "run": self.run_id})
                kinds = set()
                async with asyncio.timeout(2):
                    while "profile" not in kinds:
                        m = await ws.receive_json()
                        kinds.add(m.get("kind") or m["type"])
                self.assertIn("history", kinds)

    async def test_a_page_reconnects_after_the_gateway_restarts_and_shows_the_gap(self):
        port, token_file = free_port(), Path(self.tmp.name) / "token"
        gateway = await asyncio.to_thread(Gateway, self.chuted, OUT / "chute-web-restart.log", port, token_file)
        try:
            async with Browser(1280, 800) as b:
                await b.page.goto(gateway.url)
                await b.page.wait_for("window.chuteWeb.profilesDrawn >= 2", 15, "profiles drawn")
                await asyncio.to_thread(gateway.stop)
                await b.page.wait_for("document.getElementById('connection').textContent.includes('lost')", 10,
                                      "the page saying the gateway is gone")
                await asyncio.sleep(1.0)
                drawn = await profiles_drawn(b.page)
                gateway = await asyncio.to_thread(Gateway, self.chuted, OUT / "chute-web-restart.log", port,
                                                  token_file)
                await b.page.wait_for(f"window.chuteWeb.profilesDrawn > {drawn + 2}", 20,
                                      "profiles again after the restart")
                gaps = await b.page.evaluate("document.getElementById('gaps').textContent")
                self.assertRegex(gaps, r"missed: .*\d+ profile")
                self.assertRegex(gaps, r"gateway lost at .*, back after [\d.]+ s")
                print(f"\nafter a gateway restart the page says: {gaps}")
        finally:
            await asyncio.to_thread(gateway.stop)


if __name__ == "__main__":
    unittest.main()
