#!/usr/bin/python3
"""How long each campaign's points took to run, from the campaign state that
`chutectl campaign run` keeps in campaigns/work/NAME/out/ (this machine's
runs only: the state is not committed).

    /usr/bin/python3 campaigns/cost.py [NAME ...]

campaigns/run.py runs one point at a time, so a point's cost is the time
from the previous point's end (or its own submission, for the first) to
its own end: scene building, the run and the recording included. Gaps of
more than an hour (the campaign stopped and resumed later) are left out.
"""
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
GAP = 3600.0


def cost(state_path):
    points = json.loads(state_path.read_text()).get("points", [])
    ended = sorted((int(p["ended_unix"]), int(p["submitted_unix"])) for p in points
                   if p.get("status") == "DONE" and p.get("ended_unix") and p.get("submitted_unix"))
    total, previous = 0.0, None
    for end, submitted in ended:
        start = submitted if previous is None else max(previous, submitted)
        if end - start <= GAP:
            total += end - start
        previous = end
    return len(ended), total


def main(names):
    names = names or sorted(p.name for p in (HERE / "work").iterdir() if p.is_dir())
    for name in names:
        state = HERE / "work" / name / "out" / "campaign-state.json"
        if not state.exists():
            print(f"{name}: no campaign state here")
            continue
        n, total = cost(state)
        print(f"{name}: {n} points done, {total / 60:.1f} min")


if __name__ == "__main__":
    main(sys.argv[1:])
