#!/usr/bin/python3
"""A notebook-style walk through chute.client: start a run held at its first
step, subscribe to its traces, schedule a tilt, let it go, and average what
came. Start a server first (build/server/chuted, defaults 5555/5556), then:

    PYTHONPATH=python:build/python /usr/bin/python3 examples/python_client.py

(build/python holds chute.v1, the schema compiled by CMake.) About 10 s.
"""
import sys

import numpy as np

from chute.client import Client, Gap

commands = sys.argv[1] if len(sys.argv) > 1 else "tcp://127.0.0.1:5555"

with Client(commands, timeout=10) as c:
    # A small pile on the standard chute's base, fast preset, held at step 0
    # so that no trace is missed while we subscribe.
    run = c.start({"length_x": 10, "length_y": 10, "pile_count": 500, "tilt_deg": 22, "accuracy": "fast"},
                  run_time=10.0, hold_at_start=True).run_id
    print(f"started {run}")

    traces = []
    stream = c.subscribe(run, ("trace", "command", "status"), timeout=60)
    # A tilt to 26 deg at 4 tau of simulated time, then release the hold.
    print(f"tilt applies after step {c.tilt(run, 26.0, at_time=4.0)}")
    c.hold(run)
    for m in stream:
        if isinstance(m, Gap):
            print(f"missed {m.kind} messages {m.first}-{m.last}")
        elif m.kind == "trace":
            traces.append((m.header.time, m.body.kinetic_energy_per_particle, m.body.mean_velocity_x))
        elif m.kind == "command":
            print(f"applied at step {m.body.step}: {m.body.command.WhichOneof('command')}")
        elif m.kind == "status":
            print(f"status: {m.body.DESCRIPTOR.fields_by_name['event'].enum_type.values_by_number[m.body.event].name}")

t, ke, vx = np.array(traces).T
late = t > 6.0
print(f"{len(t)} traces; after 6 tau: kinetic energy {ke[late].mean():.3g} m g d per particle, "
      f"mean v_x {vx[late].mean():.3g} sqrt(g d)")
