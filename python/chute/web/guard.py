"""What the gateway lets in (safe by default, as Jupyter): a random token
that the page, the WebSocket and every command need; same-origin
WebSockets and commands only; bounded rates. The sizes are bounded where
the server is made (app.py)."""
import hmac
import os
import secrets
import time
from pathlib import Path
from urllib.parse import urlsplit

TOKEN_HEADER = "X-Chute-Token"


def new_token():
    return secrets.token_hex(24)


def read_or_make_token(path):
    """The token kept in `path`; a new one written there (owner-only) when it
    does not exist yet."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        token = Path(path).read_text(encoding="ascii").strip()
        if len(token) < 32 or not token.isalnum():
            raise ValueError(f"{path}: not a token (32 or more letters and digits)") from None
        return token
    token = new_token()
    with os.fdopen(fd, "w", encoding="ascii") as f:
        f.write(token + "\n")
    return token


def token_matches(expected, given):
    # Constant time: the comparison does not tell how much of a guess was right.
    return bool(given) and hmac.compare_digest(expected.encode(), given.encode("utf-8", "replace"))


def same_origin(request):
    """True when the request carries no Origin (not a browser's cross-site
    request: curl, a test) or an Origin whose host:port is the one the
    request was sent to. A page of another site that opens a WebSocket
    here sends its own Origin, and the browser sends that cookie along,
    so the token alone would not stop it from riding a logged-in browser."""
    origin = request.headers.get("Origin")
    if origin is None:
        return True
    parts = urlsplit(origin)
    return parts.scheme in ("http", "https") and parts.netloc.lower() == request.host.lower()


class RateLimit:
    """A token bucket: `rate` events a second on average, bursts of `burst`."""

    def __init__(self, rate, burst, clock=time.monotonic):
        self.rate, self.burst, self.clock = float(rate), float(burst), clock
        self.tokens, self.last = float(burst), clock()

    def allow(self):
        now = self.clock()
        self.tokens = min(self.burst, self.tokens + (now - self.last) * self.rate)
        self.last = now
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        return False


class RateLimits:
    """One bucket per peer address, forgotten after a minute unused, at most
    `max_peers` kept (past that the oldest go: a flood of addresses cannot
    grow the table)."""

    def __init__(self, rate, burst, max_peers=1024, clock=time.monotonic):
        self.rate, self.burst, self.max_peers, self.clock = rate, burst, max_peers, clock
        self._buckets = {}

    def allow(self, peer):
        bucket = self._buckets.pop(peer, None) or RateLimit(self.rate, self.burst, self.clock)
        self._buckets[peer] = bucket  # most recently used last
        while len(self._buckets) > self.max_peers:
            self._buckets.pop(next(iter(self._buckets)))
        return bucket.allow()


class LogLimit:
    """At most `per_second` refusal lines a second; the next line logged says
    how many were not (chuted's RefusalLog)."""

    def __init__(self, log, per_second=10, clock=time.monotonic):
        self.log, self.per_second, self.clock = log, per_second, clock
        self.second_start, self.in_this_second, self.dropped = clock(), 0, 0

    def refused(self, text):
        now = self.clock()
        if now - self.second_start >= 1.0:
            self.second_start, self.in_this_second = now, 0
        if self.in_this_second >= self.per_second:
            self.dropped += 1
            return
        self.in_this_second += 1
        if self.dropped:
            text += f" (and {self.dropped} refusals before it not logged: more than {self.per_second} a second)"
            self.dropped = 0
        self.log.warning("%s", text)
