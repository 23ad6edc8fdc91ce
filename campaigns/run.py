#!/usr/bin/python3
"""Runs the reproduction campaigns and keeps a small summary of each point.

    campaigns/run.sh flowline [--port 5655] [--parallel 2] [--threads 1]
    campaigns/run.sh all        # every reproduction campaign in turn

For campaigns/NAME.toml: starts a private chuted (loopback only), runs the
points that have no summary in campaigns/results/NAME/ yet through
`chutectl campaign run`, and writes each point's summary there as soon as
the point is done (campaigns/summarize.py). Recordings, checkpoints and
the campaign's state live in campaigns/work/NAME/ (not in git): on the same
machine a stopped campaign continues where it was; on a fresh machine the
committed summaries say which points are done, and only the others run.
"""
import argparse
import hashlib
import json
import pathlib
import re
import signal
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
STATES = HERE / "states"  # committed states, xz-compressed, and the README with their sha256
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(HERE))

import summarize  # noqa: E402  (campaigns/summarize.py)


def planned_points(build, toml_path):
    """The campaign's points as chutectl reads them, {name: recipe} in file
    order (`chutectl campaign plan FILE --json`: the grids expanded, each
    scene over the defaults): this script expands nothing itself. A recipe
    holds what a [[point]] takes: scene, protocol, and run_time, from,
    from_step and from_state (an absolute path) where given."""
    out = subprocess.run(chutectl(build, "--json", "campaign", "plan", str(toml_path)),
                         capture_output=True, text=True, cwd="/tmp")
    if out.returncode != 0:
        raise SystemExit(f"run.py: chutectl cannot read {toml_path}: {out.stderr.strip()}")
    plan = json.loads(out.stdout)
    points = {}
    for p in plan.get("points", []):
        recipe = {"scene": p.get("scene", {}), "protocol": p["protocol"]}
        for key in ("run_time", "from", "from_step", "from_state"):
            if key in p:
                recipe[key] = int(p[key]) if key == "from_step" else p[key]
        points[p["name"]] = recipe
    return plan["campaign"], points


def with_sources(todo, points):
    """The points to run plus the sources their forks start from (at any depth),
    summarised or not: chutectl forks a run of its own campaign state, so a
    source it has already run is skipped, and on a fresh machine it runs
    again (the same bits: same scene, seed and commands)."""
    plan = dict(todo)
    pending = [r["from"] for r in todo.values() if "from" in r]
    while pending:
        source = pending.pop()
        if source not in points:
            raise SystemExit(f"run.py: a fork starts from '{source}', which the campaign does not name")
        if source not in plan:
            plan[source] = points[source]
            if "from" in points[source]:
                pending.append(points[source]["from"])
    return {n: plan[n] for n in points if n in plan}  # in the campaign file's order


def recorded_sha256(states=STATES):
    """{path under `states`: sha256 of the uncompressed file}, from the
    lines "sha256 of PATH (uncompressed): HEX" of its README.md."""
    text = (states / "README.md").read_text()
    return dict(re.findall(r"sha256 of (\S+) \(uncompressed\): ([0-9a-f]{64})", text))


def file_sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def unpack_states(points, states=STATES):
    """Makes each state file a point starts from (from_state) exist: a state
    committed as FILE.xz under `states` is unpacked to FILE (ignored by git)
    when FILE is missing or not the bits its README records. A state file
    elsewhere is the user's own and must exist; a committed one whose
    sha256 is not recorded, or does not match once unpacked, is refused."""
    sums = None
    for name, recipe in points.items():
        if "from_state" not in recipe:
            continue
        path = pathlib.Path(recipe["from_state"])
        packed = path.with_name(path.name + ".xz")
        if not packed.exists():
            if not path.exists():
                raise SystemExit(f"run.py: point {name}: from_state {path}: no such file (nor {packed.name})")
            continue
        if not path.is_relative_to(states):
            raise SystemExit(f"run.py: point {name}: {packed} is not under {states}, whose README records "
                             "the sha256 of each committed state")
        if sums is None:
            sums = recorded_sha256(states)
        key = str(path.relative_to(states))
        if key not in sums:
            raise SystemExit(f"run.py: point {name}: no sha256 of {key} in {states / 'README.md'}")
        if path.exists() and file_sha256(path) == sums[key]:
            continue
        print(f"run.py: unpacking {packed}", file=sys.stderr)
        subprocess.run(["xz", "--decompress", "--keep", "--force", str(packed)], check=True)
        got = file_sha256(path)
        if got != sums[key]:
            raise SystemExit(f"run.py: point {name}: {path} unpacked has sha256 {got}, "
                             f"{states / 'README.md'} records {sums[key]}")


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def write_plan(path, name, output, points):
    """A campaign file of `points` alone (each recipe whole, no defaults)."""
    lines = ["# Written by campaigns/run.py: the points of the campaign without a summary yet.",
             "[campaign]", f"name = {toml_value(name)}", f"output = {toml_value(str(output))}"]
    for point, recipe in points.items():
        lines += ["", "[[point]]", f"name = {toml_value(point)}"]
        for k, v in recipe.items():
            if k == "protocol":
                lines.append('protocol = """\n' + v.strip("\n") + '\n"""')
            else:
                lines.append(f"{k} = {toml_value(v)}")
    path.write_text("\n".join(lines) + "\n")


def chutectl(build, *args):
    """chutectl's command line: the binary of `build`, then `args`."""
    return [str(build / "client" / "chutectl"), *args]


def local_endpoint(port):
    """The private server's ZeroMQ endpoint on `port` (its commands; port + 1: its stream)."""
    return f"tcp://127.0.0.1:{port}"


def endpoints(port):
    """chuted's and chutectl's options for the private server on `port`."""
    return ["--commands", local_endpoint(port), "--stream", local_endpoint(port + 1)]


LIVE_PHASES = ("RUN_PHASE_PREPARING", "RUN_PHASE_RUNNING", "RUN_PHASE_PAUSED", "RUN_PHASE_QUEUED")


def stop_orphans(build, port, campaign_name, planned):
    """Stops the server's live runs of this campaign whose points are not in
    the plan (summarised since they started): chuted resumes every run it
    checkpointed, but no client drives or records such a run, so it would
    hold the queue forever (a point already summarised while it ran).
    Returns the points stopped."""
    out = subprocess.run(chutectl(build, *endpoints(port), "--json", "list"), capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"run.py: chutectl list failed: {out.stderr.strip()}")
    stopped = []
    for line in out.stdout.splitlines():
        run = json.loads(line)
        campaign, _, point = run.get("label", "").partition("/")
        if campaign == campaign_name and point not in planned and run.get("phase") in LIVE_PHASES:
            subprocess.run(chutectl(build, *endpoints(port), "--quiet", "stop", run["run_id"]), check=True,
                           capture_output=True)
            print(f"run.py: {point}: stopped its run {run['run_id']}, which the server had resumed: the point is "
                  "summarised", file=sys.stderr)
            stopped.append(point)
    return stopped


def ended_points(state_path):
    """{name: (status, recording, reason)} of the points that are DONE or FAILED."""
    try:
        state = json.loads(state_path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return {}
    return {p["name"]: (p["status"], p.get("recording"), p.get("reason", ""))
            for p in state.get("points", []) if p.get("status") in ("DONE", "FAILED")}


def running_elsewhere(state_path, commands, points):
    """{name: endpoint} of the given points that the campaign state has
    running on another server than `commands`: chutectl resumes a point on
    the server it started on, so a private server on another port would
    leave them unreachable (and failed)."""
    try:
        state = json.loads(state_path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return {}
    return {p["name"]: p.get("commands", "") for p in state.get("points", [])
            if p.get("name") in points and p.get("status") == "RUNNING" and p.get("commands", commands) != commands}


def server_unreachable(reason):
    """Whether a point failed because chutectl could not reach its server
    (command_client.cpp's message): not the run's failure, and not the same
    for the same scene, seed and commands."""
    return "is chuted running?" in reason


def write_failure(point, reason, out_path):
    """A failed point's summary: the run failed deterministically (same scene,
    seed and commands fail the same way), so it is recorded, not retried."""
    out_path.write_text(json.dumps({"point": point, "failed": reason}, indent=1, sort_keys=True) + "\n")


# The reproduction campaigns in the order `all` runs them, each with the
# summary its points get (campaigns/summarize.py).
CAMPAIGNS = {"flowline": "flowline", "flowline_held": "flowline", "froude": "profiles", "froude_steady": "profiles", "froude_long": "profiles", "froude_paper": "profiles", "bases": "steady", "onset": "onset", "onset_flowed": "onset", "stops": "steady",
             "stops_held": "steady", "bases_held": "steady", "stops_paper": "steady", "seeds": "steady", "stops_pours": "steady", "longbase": "transient",
             "longbase_rest": "transient", "longbase_paper": "transient", "flowline_paper": "flowline", "size_check": "profiles", "stress_sweep": "sweep"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("campaign", help="NAME of campaigns/NAME.toml, the path of a campaign file, or 'all' "
                                     f"({', '.join(CAMPAIGNS)} in turn)")
    ap.add_argument("--results", help="where the summaries go (default campaigns/results/NAME)")
    ap.add_argument("--work", help="recordings, runs and state (default campaigns/work/NAME)")
    ap.add_argument("--summary", choices=sorted(summarize.KINDS),
                    help="what each summary measures (default: the campaign's own, else flowline)")
    ap.add_argument("--build-dir", default=str(ROOT / "build"))
    ap.add_argument("--port", type=int, default=5655, help="chuted's command port (stream: port + 1)")
    ap.add_argument("--threads", type=int, default=1, help="threads of each run")
    ap.add_argument("--parallel", type=int, default=2,
                    help="points run at once, each with --threads threads (2 x 1 thread keeps both cores busy "
                         "through the serial parts of building a scene: 0.63 times the wall time of one point "
                         "at a time on 2 threads, campaigns/README.md)")
    args = ap.parse_args()
    if args.parallel < 1 or args.threads < 1:
        raise SystemExit("run.py: --parallel and --threads must be at least 1")
    if args.campaign != "all":
        return run_campaign(args.campaign, args)
    if args.results or args.work:
        raise SystemExit("run.py: --results and --work name one campaign's folders, not all's")
    for name in CAMPAIGNS:
        code = run_campaign(name, args)
        if code != 0:
            return code
    return 0


def run_campaign(campaign_name, args):
    toml_path = pathlib.Path(campaign_name)
    if not toml_path.suffix:
        toml_path = HERE / f"{campaign_name}.toml"
    if not toml_path.exists():
        raise SystemExit(f"run.py: no campaign {toml_path}")
    toml_path = toml_path.resolve()
    name = toml_path.stem
    build = pathlib.Path(args.build_dir).resolve()
    kind = args.summary or CAMPAIGNS.get(name, "flowline")
    plan_name, points = planned_points(build, toml_path)
    results = pathlib.Path(args.results) if args.results else HERE / "results" / name
    results.mkdir(parents=True, exist_ok=True)
    todo = {n: r for n, r in points.items() if not (results / f"{n}.json").exists()}
    print(f"run.py: {name}: {len(points) - len(todo)} of {len(points)} points summarised", file=sys.stderr)
    if not todo:
        return 0

    work = (pathlib.Path(args.work) if args.work else HERE / "work" / name).resolve()
    (work / "runs").mkdir(parents=True, exist_ok=True)
    plan = work / "plan.toml"
    planned = with_sources(todo, points)
    elsewhere = running_elsewhere(work / "out" / "campaign-state.json", local_endpoint(args.port), planned)
    if elsewhere:
        where = ", ".join(f"{p} on {c}" for p, c in sorted(elsewhere.items()))
        raise SystemExit(f"run.py: {name}: running points are on another port ({where}, in "
                         f"{work / 'out' / 'campaign-state.json'}): run it with that --port")
    unpack_states(planned)
    write_plan(plan, plan_name, work / "out", planned)
    server = subprocess.Popen([str(build / "server" / "chuted"), *endpoints(args.port), "--run-dir", str(work / "runs"),
                               "--threads", str(args.threads), "--max-runs", str(args.parallel)],
                              stderr=open(work / "chuted.log", "a"))
    try:
        for _ in range(100):
            probe = chutectl(build, *endpoints(args.port), "--timeout", "1", "--quiet", "list")
            if subprocess.run(probe, capture_output=True).returncode == 0:
                break
            if server.poll() is not None:
                raise SystemExit(f"run.py: chuted exited (see {work / 'chuted.log'})")
            time.sleep(0.2)
        stop_orphans(build, args.port, plan_name, planned)
        runner = subprocess.Popen(chutectl(build, "campaign", "run", str(plan), "--servers", f"127.0.0.1:{args.port}"),
                                  cwd=str(work))
        summarised = set()
        while True:
            finished = runner.poll() is not None
            for point, (status, recording, reason) in ended_points(work / "out" / "campaign-state.json").items():
                if point in todo and point not in summarised:
                    summarised.add(point)
                    if status == "FAILED" and server_unreachable(reason):
                        print(f"run.py: {point}: not summarised, its server was unreachable ({reason}); "
                              "chutectl runs it again next time", file=sys.stderr)
                        continue
                    if status == "FAILED":
                        write_failure(point, reason, results / f"{point}.json")
                        print(f"run.py: {point}: failed: {reason}", file=sys.stderr)
                        continue
                    try:
                        summarize.write_summary(kind, point, recording, results / f"{point}.json")
                    except (ValueError, KeyError, OSError) as e:  # the point stays unsummarised: it reruns
                        print(f"run.py: {point}: no summary: {e}", file=sys.stderr)
                        continue
                    print(f"run.py: {point}: summary in {results / (point + '.json')}", file=sys.stderr)
            if finished:
                break
            time.sleep(10)
        return runner.returncode
    finally:
        server.send_signal(signal.SIGTERM)
        try:
            server.wait(timeout=60)
        except subprocess.TimeoutExpired:
            server.kill()


if __name__ == "__main__":
    sys.exit(main())
