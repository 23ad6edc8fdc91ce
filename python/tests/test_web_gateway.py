"""chute.web's parts that need no server: the log's escaping (as chuted's),
the token file, the rate limits, a browser's bounded outbox and the shape
check of a page's command."""
import asyncio
import logging
import os
import tempfile
import unittest

from chute.web.command_json import command_call
from chute.web.escape import printable
from chute.web.guard import LogLimit, RateLimit, RateLimits, read_or_make_token, token_matches
from chute.web.outbox import MAX_RARE, Outbox


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


class EscapeTest(unittest.TestCase):
    def test_control_and_non_ascii_bytes_are_escaped_as_chuteds_log_does(self):
        self.assertEqual(printable("a\nb\r\t\x01\\z"), "a\\nb\\r\\t\\x01\\\\z")
        self.assertEqual(printable("é"), "\\xc3\\xa9")
        self.assertEqual(printable(b"\xff\x7f"), "\\xff\\x7f")

    def test_a_long_line_is_cut_at_1000_bytes_with_its_length(self):
        out = printable("x" * 1500)
        self.assertEqual(out, "x" * 1000 + "... (cut: 1500 bytes in all)")
        # An escape is never split.
        out = printable("\n" * 600)
        self.assertTrue(out.startswith("\\n" * 500 + "..."))


class GuardTest(unittest.TestCase):
    def test_token_compare(self):
        self.assertTrue(token_matches("abc", "abc"))
        self.assertFalse(token_matches("abc", "abd"))
        self.assertFalse(token_matches("abc", None))
        self.assertFalse(token_matches("abc", ""))
        self.assertFalse(token_matches("abc", "abcé"))

    def test_the_token_file_is_made_owner_only_and_read_back(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "token")
            first = read_or_make_token(path)
            self.assertEqual(os.stat(path).st_mode & 0o777, 0o600)
            self.assertEqual(read_or_make_token(path), first)
            with open(path, "w") as f:
                f.write("short\n")
            with self.assertRaises(ValueError):
                read_or_make_token(path)

    def test_rate_limit_allows_its_burst_then_its_rate(self):
        clock = Clock()
        limit = RateLimit(rate=2, burst=3, clock=clock)
        self.assertEqual([limit.allow() for _ in range(4)], [True, True, True, False])
        clock.now = 0.5
        self.assertEqual([limit.allow(), limit.allow()], [True, False])

    def test_rate_limits_keep_a_bounded_table_of_peers(self):
        limits = RateLimits(rate=1, burst=1, max_peers=10, clock=Clock())
        for i in range(100):
            self.assertTrue(limits.allow(f"10.0.0.{i}"))
        self.assertEqual(len(limits._buckets), 10)
        self.assertFalse(limits.allow("10.0.0.99"))

    def test_refusals_are_logged_at_most_so_many_a_second(self):
        clock, lines = Clock(), []

        class Log:
            def warning(self, fmt, text):
                lines.append(text)

        log = LogLimit(Log(), per_second=2, clock=clock)
        for _ in range(5):
            log.refused("no token")
        clock.now = 1.5
        log.refused("no token")
        self.assertEqual(len(lines), 3)
        self.assertIn("and 3 refusals before it not logged", lines[-1])


class OutboxTest(unittest.IsolatedAsyncioTestCase):
    async def test_a_browser_that_does_not_read_costs_one_slot_per_kind(self):
        sent, gate = [], asyncio.Event()

        async def send(text):
            await gate.wait()  # the browser reads nothing until the gate opens
            sent.append(text)

        box = Outbox(send)
        pump = asyncio.get_running_loop().create_task(box.pump())
        box.put(("run", "profile"), "p0")
        await asyncio.sleep(0)  # p0 is being sent, and waits
        for i in range(1, 10001):
            box.put(("run", "profile"), f"p{i}")
            box.put(("run", "trace"), f"t{i}")
        for i in range(MAX_RARE + 50):
            box.put(("run", "command"), f"c{i}", rare=True)
        self.assertEqual(len(box._slots), 2 + MAX_RARE)
        gate.set()
        for _ in range(50):
            await asyncio.sleep(0)
        pump.cancel()
        self.assertEqual(sent[:3], ["p0", "p10000", "t10000"])
        self.assertEqual(sent[3], "c50")  # the oldest rare ones went first
        self.assertEqual(len(sent), 3 + MAX_RARE)
        self.assertEqual(box.dropped, 2 * (10000 - 1) + 50)  # p0 had left its slot


class CommandJsonTest(unittest.TestCase):
    def test_commands_and_their_calls(self):
        self.assertEqual(command_call({"run": "run-1", "command": "tilt", "tilt_deg": 24}),
                         ("run-1", "tilt", ("tilt", "run-1", 24.0, None)))
        self.assertEqual(command_call({"run": "r.2", "command": "tilt", "tilt_deg": 20.5, "rate": 0.5}),
                         ("r.2", "tilt", ("tilt", "r.2", 20.5, 0.5)))
        self.assertEqual(command_call({"run": "r", "command": "stop"}), ("r", "stop", ("stop", "r")))

    def test_what_is_not_a_command_is_refused_before_the_server(self):
        for bad in ([], {"run": "r"}, {"run": "r", "command": "shutdown"}, {"run": "a/b", "command": "stop"},
                    {"run": "x" * 65, "command": "stop"}, {"run": "r", "command": "tilt"},
                    {"run": "r", "command": "tilt", "tilt_deg": "24"}, {"run": "r", "command": "tilt", "tilt_deg": True},
                    {"run": "r", "command": "tilt", "tilt_deg": float("nan")},
                    {"run": "r", "command": "tilt", "tilt_deg": 24, "rate": float("inf")}):
            with self.assertRaises(ValueError, msg=repr(bad)):
                command_call(bad)


if __name__ == "__main__":
    logging.disable(logging.CRITICAL)
    unittest.main()
