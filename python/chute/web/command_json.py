"""A page's command, as JSON, checked for its shape and turned into the
chute.client call that sends it. The server checks the ranges (tilt, ramp
rate) and says why it refuses; this only keeps what is not a command from
reaching it."""
import math
import re

RUN_ID = re.compile(r"[A-Za-z0-9._-]{1,64}")  # chuted's run ids (server/README.md)


def _number(body, key, required):
    value = body.get(key)
    if value is None and not required:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{key} must be a finite number")
    return float(value)


def command_call(body):
    """(run, command, the Commands.call arguments) of a command's JSON. The
    server checks the ranges (tilt, ramp rate) and says why it refuses."""
    if not isinstance(body, dict):
        raise ValueError("expected a JSON object")
    run, name = body.get("run"), body.get("command")
    if not isinstance(run, str) or not RUN_ID.fullmatch(run):
        raise ValueError("run must be a run id (1-64 of A-Z a-z 0-9 . _ -)")
    if name == "tilt":
        tilt, rate = _number(body, "tilt_deg", True), _number(body, "rate", False)
        return run, name, ("tilt", run, tilt, rate)
    if name in ("pause", "resume", "checkpoint", "stop"):
        return run, name, (name, run)
    raise ValueError("command must be tilt, pause, resume, checkpoint or stop")
