"""docs/reproduction.md's section on the paper's setting where a verdict
hinges, from the committed summaries in campaigns/results/stops_paper/ (the
marginal stop tests run again at the paper's setting, held 1000 tau) beside
the same points at `fast`: their 300-tau stop tests (campaigns/results/stops,
or the slab rows of campaigns/results/bases) and their held runs
(campaigns/results/stops_held). Every verdict is the one stop rule's
(chute.analysis.stop_rule), as the flow line takes it. Made by
campaigns/report.py."""
from bases_report import stop_test_verdict
from report_common import load_summaries

NAME = "paper_checks"


def key(s):
    return s["settings"]["pile_count"], s["tilt_deg"]


def verdict_text(s):
    """'stopped', 'flowing' or 'marginal (provisionally ...)', or a dash when not run."""
    if s is None:
        return "-"
    v = stop_test_verdict(s)
    if v.marginal:
        return f"marginal (provisionally {'stopped' if v.stopped else 'flowing'})"
    return v.verdict


def kinetic_text(s):
    """The window's mean kinetic energy per particle with its block error."""
    if s is None:
        return "-"
    ke = s["kinetic_energy"]
    return f"{ke['mean']:.3g} +- {ke['error']:.2g}" if ke.get("error") is not None else f"{ke['mean']:.3g}"


def same_call(a, b):
    return stop_test_verdict(a).stopped == stop_test_verdict(b).stopped


def differences_text(rows):
    """Which points change their call at the paper's setting, and what that moves."""
    done = [(n, t, held, paper) for n, t, _, held, paper in rows if paper is not None and held is not None]
    if not done:
        return "No point has run at the paper's setting yet."
    changed = [(n, t, held, paper) for n, t, held, paper in done if not same_call(held, paper)]
    undecided = [(n, t) for n, t, _, paper in done if stop_test_verdict(paper).marginal]
    out = [f"Points run at both settings: {len(done)}. Of these, {len(done) - len(changed)} have the same call "
           "(stopped or flowing, provisional where marginal) at the paper's setting as at `fast` held as long."]
    if changed:
        listed = "; ".join(f"N = {n} at {t:g} deg: {verdict_text(h)} at `fast`, {verdict_text(p)} at `paper`"
                           for n, t, h, p in changed)
        out.append(f"The call changes at {listed}. Each such point is a stop test that brackets theta_r at "
                   "its height: the flow line's bracket there (and so the eq. (7) fit) rests on a verdict "
                   "that the step size decides, and the flow-line section's fit with that verdict flipped "
                   "is the one the paper's setting would give.")
    else:
        out.append("No conclusion of the flow line changes at these points: its brackets there stand at "
                   "the paper's setting.")
    if undecided:
        out.append("Still marginal at the paper's setting after 1000 tau: "
                   + ", ".join(f"N = {n} at {t:g} deg" for n, t in undecided) + ".")
    return " ".join(out)


def section(paper, stops, held):
    if not paper:
        return {"template": "paper_checks_not_run", "values": {}}
    by_key = lambda runs: {key(s): s for s in runs}  # noqa: E731
    short, longer = by_key(stops), by_key(held)
    rows = []
    for s in sorted(paper, key=key):
        n, t = key(s)
        rows.append((n, t, short.get((n, t)), longer.get((n, t)), s))
    st = paper[0]["settings"]
    table = [[n, f"{t:g}", verdict_text(a), verdict_text(h), kinetic_text(h), verdict_text(p), kinetic_text(p)]
             for n, t, a, h, p in rows]
    return {"template": "paper_checks", "values": {
        "time_step": st.get("time_step"), "skin": st.get("skin"), "held": f"{paper[0]['simulated_time'] - 10.0:g}",
        "rows": table, "differences": differences_text(rows)}}


def report(results):
    paper = load_summaries(results / "stops_paper")
    stops = load_summaries(results / "stops") + [s for s in load_summaries(results / "bases")
                                                 if s["point"].startswith("slab-")]
    held = load_summaries(results / "stops_held")
    return section(paper, stops, held), f"{len(paper)} points at the paper's setting"
