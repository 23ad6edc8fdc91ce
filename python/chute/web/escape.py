"""Log lines that a client's strings cannot forge or flood, as chuted's log
(server/chuted/log.cpp, printable): every byte outside printable ASCII is
written escaped (\\n, \\r, \\t, \\xNN, a backslash as \\\\) and a line is cut
at 1000 bytes with its full length noted."""
import logging
import sys
import time

MAX_LINE_BYTES = 1000
_NAMED = {0x0A: "\\n", 0x0D: "\\r", 0x09: "\\t", 0x5C: "\\\\"}


def printable(text, max_bytes=MAX_LINE_BYTES):
    data = text.encode("utf-8", "surrogateescape") if isinstance(text, str) else bytes(text)
    out, used = [], 0
    size = 0
    for used, c in enumerate(data):
        piece = _NAMED.get(c) or (chr(c) if 0x20 <= c < 0x7F else f"\\x{c:02x}")
        if size + len(piece) > max_bytes:
            break
        out.append(piece)
        size += len(piece)
    else:
        return "".join(out)
    return "".join(out) + f"... (cut: {len(data)} bytes in all)"


class EscapedFormatter(logging.Formatter):
    """chuted's line shape: `2024-05-01T12:00:00 chute-web warn: text`, the text escaped."""

    LEVELS = {"WARNING": "warn", "ERROR": "error", "INFO": "info", "DEBUG": "debug", "CRITICAL": "error"}

    def format(self, record):
        stamp = time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(record.created))
        text = record.getMessage()
        if record.exc_info:
            text += "\n" + self.formatException(record.exc_info)
        return f"{stamp} chute-web {self.LEVELS.get(record.levelname, 'info')}: {printable(text)}"


def setup_logging(level=logging.INFO):
    """Every logger (aiohttp's access and error logs too) writes escaped lines on stderr."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(EscapedFormatter())
    root = logging.getLogger()
    root.handlers[:] = [handler]
    root.setLevel(level)
