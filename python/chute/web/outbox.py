"""What one browser connection has yet to be sent, bounded whatever the
browser does: a slot per key that a newer message replaces (a profile, a
trace, the runs table: only the latest matters to a page that lags), and
a short bounded list for the rare messages each of which counts (applied
commands, status events). A browser that reads slowly or not at all
(a paused tab) costs the gateway this much memory and no more; the page
sees what it missed in the sequence numbers."""
import asyncio

RARE_KINDS = ("command", "status")
MAX_RARE = 256  # pending rare messages per connection before the oldest go


class Outbox:
    def __init__(self, send):
        self._send = send          # async: sends one text frame, waits while the browser lags
        self._slots = {}           # key -> JSON text, in the order to send
        self._rare = {}            # the rare messages' keys among the slots, oldest first
        self._rare_count = 0
        self._ready = asyncio.Event()
        self.dropped = 0           # messages replaced before they were sent

    def put(self, key, text, rare=False):
        if rare:
            self._rare_count += 1
            key = ("rare", self._rare_count, key)
            if len(self._rare) >= MAX_RARE:
                oldest = next(iter(self._rare))
                del self._rare[oldest], self._slots[oldest]
                self.dropped += 1
            self._rare[key] = None
        elif self._slots.pop(key, None) is not None:
            self.dropped += 1
        self._slots[key] = text
        self._ready.set()

    async def pump(self):
        """Sends until cancelled or the connection fails (the caller closes it)."""
        while True:
            await self._ready.wait()
            self._ready.clear()
            while self._slots:
                key = next(iter(self._slots))
                self._rare.pop(key, None)
                await self._send(self._slots.pop(key))
