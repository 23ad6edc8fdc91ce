#!/usr/bin/python3
"""How long each campaign's points took to run, from the campaign state that
`chutectl campaign run` keeps in campaigns/work/NAME/out/ (this machine's
runs only: the state is not committed).

    /usr/bin/python3 campaigns/cost.py [NAME ...]

A campaign's cost is the wall time during which at least one of its points
was running: from the first submission to the last end, less the gaps of
more than an hour between one point's end and the next one's (the campaign
stopped and resumed later). One point at a time (campaigns/run.py's
default) or several (--parallel), scene building, runs and recordings
included.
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
