#!/usr/bin/python3
"""docs/reproduction.md and its figures (docs/reproduction/*.png), from the
committed summaries in campaigns/results/ alone.

    /usr/bin/python3 campaigns/report.py

Each section of the document sits between markers of its own and is
rewritten in place; text outside the markers is kept.
"""
import argparse
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bases_report  # noqa: E402
import flowline_report  # noqa: E402
import froude_report  # noqa: E402
import onset_report  # noqa: E402
import table_report  # noqa: E402
from report_common import ROOT  # noqa: E402

HEADER = ("# Reproducing Silbert, Landry and Grest (2003)\n\nEach section is made from committed summaries "
          "by the command it names; the paper's numbers stand beside ours.\n")


def put_section(text, name, body):
    begin, end = f"<!-- {name}: made by campaigns/report.py -->", f"<!-- /{name} -->"
    block = f"{begin}\n\n{body}\n\n{end}"
    if begin in text:
        return text[:text.index(begin)] + block + text[text.index(end) + len(end):]
    return text.rstrip("\n") + "\n\n" + block + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=str(HERE / "results"), help="the campaigns' summaries")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "reproduction.md"))
    ap.add_argument("--figures", default=str(ROOT / "docs" / "reproduction"))
    args = ap.parse_args()
    results, figures, doc = pathlib.Path(args.results), pathlib.Path(args.figures), pathlib.Path(args.doc)
    text = doc.read_text() if doc.exists() else HEADER
    body, said, fit = flowline_report.report(results, figures)
    text = put_section(text, flowline_report.NAME, body)
    print(f"report: flow line: {said}")
    flow_points = flowline_report.load_summaries(results / "flowline")
    body, said, onset_points = onset_report.report(results)
    text = put_section(text, onset_report.NAME, body)
    print(f"report: onset: {said}")
    body, said, froude = froude_report.report(results, figures, fit, flow_points, onset_points)
    text = put_section(text, froude_report.NAME, body)
    print(f"report: flow rule: {said}")
    body, said, base_groups = bases_report.report(results)
    text = put_section(text, bases_report.NAME, body)
    print(f"report: bases: {said}")
    body, _ = table_report.report(fit, froude, onset_points, base_groups)
    text = put_section(text, table_report.NAME, body)
    doc.write_text(text)
    print(f"report: wrote {doc} and the figures in {figures}")


if __name__ == "__main__":
    main()
