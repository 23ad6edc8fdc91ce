#!/usr/bin/python3
"""docs/reproduction.md and its figures (docs/reproduction/*.png), from the
committed summaries in campaigns/results/ alone.

    /usr/bin/python3 campaigns/report.py

In two steps. First every number and verdict the document states is
computed from the summaries into docs/reproduction/results.json: per
section, the template it takes and the values of its slots. Then the
document is filled from that file alone, section by section, from the
templates in campaigns/templates/ (template.py: a slot without a value, or
a value without a slot, is an error). The document is written whole, each
section between markers of its own. docs/speed-accuracy.md sets the same
checks at the paper's setting beside the trade study: when the document
written is docs/reproduction.md, bench/trade_study_report.py remakes it
from the new results file.
"""
import argparse
import json
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bases_report  # noqa: E402
import flowline_report  # noqa: E402
import froude_report  # noqa: E402
import longbase_report  # noqa: E402
import longbase_rest_report  # noqa: E402
import onset_report  # noqa: E402
import paper_checks_report  # noqa: E402
import profiles_report  # noqa: E402
import size_check_report  # noqa: E402
import stress_sweep_report  # noqa: E402
import stationarity_report  # noqa: E402
import table_report  # noqa: E402
import template  # noqa: E402
from report_common import ROOT, load_summaries, plain  # noqa: E402

ORDER = ("table", "flowline", "onset", "froude", "stationarity", "profiles", "size_check", "longbase", "longbase_rest",
         "stress_sweep", "bases", "paper_checks")


def block(name, body):
    return f"<!-- {name}: made by campaigns/report.py -->\n\n{body}\n\n<!-- /{name} -->"


def compute(results, figures):
    """{section: {"template": name, "values": {slot: value}}} from the
    summaries in `results`; draws the figures into `figures` on the way."""
    sections = {}
    sections[flowline_report.NAME], said, fit, flow_points, flow_summaries, flow_hinges = flowline_report.report(
        results, figures)
    print(f"report: flow line: {said}")
    sections[onset_report.NAME], said, onset_points, onset_rows = onset_report.report(results, fit)
    print(f"report: onset: {said}")
    sections[stationarity_report.NAME], said, stationarity = stationarity_report.report(results, figures)
    print(f"report: stationarity: {said}")
    passes = {r["point"]: stationarity_report.passes(r) for r in stationarity if r["state"] != "at_rest"}
    sections[froude_report.NAME], said, froude = froude_report.report(results, figures, fit, flow_points,
                                                                      onset_points, passes)
    print(f"report: flow rule: {said}")
    sections[profiles_report.NAME], said, profiles = profiles_report.report(results, figures, fit, passes)
    print(f"report: profiles: {said}")
    sections[size_check_report.NAME], said, size_rows = size_check_report.report(
        results, figures, stationarity_report.test_labels(size_check_report.NAME, load_summaries(results / "size_check")))
    print(f"report: size check: {said}")
    thickest = max(onset_report.combined(onset_points).items(), default=(None, None))[1]
    sections[longbase_report.NAME], said, longbase = longbase_report.report(
        results, figures, fit, (thickest[1][0], thickest[0][0]) if thickest else None)
    print(f"report: long base: {said}")
    sections[longbase_rest_report.NAME], said = longbase_rest_report.report(results, figures)
    print(f"report: long base from rest: {said}")
    sections[stress_sweep_report.NAME], said = stress_sweep_report.report(results, figures, fit)
    print(f"report: stress sweep: {said}")
    sections[bases_report.NAME], said, base_groups = bases_report.report(results)
    print(f"report: bases: {said}")
    sections[paper_checks_report.NAME], said = paper_checks_report.report(results)
    print(f"report: the paper's setting: {said}")
    sections[table_report.NAME], _ = table_report.report(fit, flow_summaries, froude, onset_points, base_groups,
                                                         stationarity, onset_rows + profiles["rows"] + size_rows + longbase.get("rows", []),
                                                         bases_report.other_pours_at_24(results), flow_hinges)
    return {name: sections[name] for name in ORDER}


def document(computed):
    """The document from the results file's contents alone."""
    blocks = []
    for name in ORDER:
        section = computed[name]
        blocks.append(block(name, template.fill(template.load(section["template"]), section["values"],
                                                section["template"])))
    return template.fill(template.load("header"), {}, "header") + "\n\n" + "\n\n".join(blocks) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=str(HERE / "results"), help="the campaigns' summaries")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "reproduction.md"))
    ap.add_argument("--figures", default=str(ROOT / "docs" / "reproduction"),
                    help="the figures and the results file (results.json)")
    args = ap.parse_args()
    results, figures, doc = pathlib.Path(args.results), pathlib.Path(args.figures), pathlib.Path(args.doc)
    numbers = figures / "results.json"
    numbers.parent.mkdir(parents=True, exist_ok=True)
    numbers.write_text(json.dumps(plain(compute(results, figures)), indent=1, sort_keys=True, ensure_ascii=False)
                       + "\n")
    doc.write_text(document(json.loads(numbers.read_text())))
    print(f"report: wrote {numbers}, {doc} and the figures in {figures}")
    trade_study = ROOT / "bench" / "trade-study"
    if doc.resolve() == (ROOT / "docs" / "reproduction.md").resolve() and (trade_study / "paper").is_dir():
        subprocess.run([sys.executable, str(ROOT / "bench" / "trade_study_report.py"), "--data", str(trade_study),
                        "--out", str(ROOT / "docs")], check=True, cwd=ROOT)
        print("report: remade docs/speed-accuracy.md (its paper-setting section is this results file's)")


if __name__ == "__main__":
    main()
