#!/usr/bin/env python3
"""chute-run's JSON summary (the file named) without what differs from run to
run or with the rank count (its speed, its ranks), keys sorted: two runs of
the same trajectory print the same line."""
import json
import sys

summary = json.load(open(sys.argv[1]))
for key in ("steps_per_second", "particle_steps_per_second", "ranks"):
    summary.pop(key)
print(json.dumps(summary, sort_keys=True))
