"""chuted's messages as the page's JSON: the few fields it draws, in short
names, with non-finite numbers as null (JSON has no NaN). Every field here
is the server's own number: the page computes only the stress ratio
(main.js says why), nothing is recomputed from commands."""
import math

from google.protobuf import json_format

from chute.client import BODY_KINDS
from chute.v1 import run_pb2, stream_pb2


def finite(x):
    return x if math.isfinite(x) else None


def series(values):
    return [v if math.isfinite(v) else None for v in values]


def _optional(message, field):
    return finite(getattr(message, field)) if message.HasField(field) else None


def profile(p):
    """Whole stress (kinetic + contact) as chute.analysis' stress ratio takes it."""
    sk, sc = p.stress_kinetic, p.stress_contact
    return {
        "start_step": p.start_step, "end_step": p.end_step, "start_time": p.start_time, "end_time": p.end_time,
        "samples": p.samples, "z": series(p.z), "phi": series(p.volume_fraction), "vx": series(p.velocity_x),
        "tx": series(p.temperature_x),
        "sxz": series(a + b for a, b in zip(sk.xz, sc.xz)) if len(sk.xz) == len(sc.xz) else series(sc.xz),
        "szz": series(a + b for a, b in zip(sk.zz, sc.zz)) if len(sk.zz) == len(sc.zz) else series(sc.zz),
        "min_tilt_deg": _optional(p, "min_tilt_deg"), "max_tilt_deg": _optional(p, "max_tilt_deg"),
    }


def trace(t):
    return {"ke": finite(t.kinetic_energy_per_particle), "vx": finite(t.mean_velocity_x),
            "tilt_deg": _optional(t, "tilt_deg"), "height": finite(t.height), "mobile": t.mobile_count}


def status(s):
    return {"event": stream_pb2.RunStatus.Event.Name(s.event),
            "flow_state": run_pb2.FlowState.Name(s.flow_state).removeprefix("FLOW_STATE_"),
            "reason": s.reason}


def command(record):
    request = json_format.MessageToDict(record.command, preserving_proto_field_name=True)
    request.pop("request_id", None)
    return {"step": record.step, "wall_time_unix_ns": record.wall_time_unix_ns, "request": request}


BODIES = {"profile": profile, "trace": trace, "status": status, "applied_command": command}


def stream_message(m, received_ms):
    """(kind, dict) of a chute.v1.StreamMessage; `received_ms` is the gateway's
    wall clock when it came, which the page's latency is measured from."""
    body_name = m.WhichOneof("body")
    h = m.header
    return BODY_KINDS[body_name], {
        "type": "stream", "run": h.run_id, "kind": BODY_KINDS[body_name], "seq": h.sequence,
        "instance": str(h.server_instance), "step": h.step, "time": h.time, "received_ms": received_ms,
        "body": BODIES[body_name](getattr(m, body_name))}


def run_info(r):
    """What the runs table shows of a chute.v1.RunInfo (not its whole scene)."""
    return {
        "run_id": r.run_id, "label": r.label, "phase": run_pb2.RunPhase.Name(r.phase).removeprefix("RUN_PHASE_"),
        "step": r.step, "time": r.time, "tilt_deg": finite(r.tilt_deg),
        "flow_state": run_pb2.FlowState.Name(r.flow_state).removeprefix("FLOW_STATE_"),
        "run_time": r.run_time if r.HasField("run_time") else None, "held": r.held,
        "hold_step": r.hold_step if r.HasField("hold_step") else None, "warning": r.warning,
        "failure_reason": r.failure_reason, "queue_position": r.queue_position,
        "pile_count": r.scene.pile_count, "time_step": r.scene.time_step,
        "flow_window_tau": r.flow_window_tau, "flow_trend_window_tau": r.flow_trend_window_tau,
    }
