"""What the report sections' tests share: a section made from summaries
written to a temporary results folder, as campaigns/report.py makes it."""
import json
import pathlib
import tempfile


def section_of(module, summaries):
    """module.report(results, figures) over `summaries` written to
    results/<module.NAME>/<point>.json: (its return value, the names of the
    figures it drew)."""
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        (root / module.NAME).mkdir()
        for s in summaries:
            (root / module.NAME / f"{s['point']}.json").write_text(json.dumps(s))
        made = module.report(root, root)
        return made, sorted(p.name for p in root.glob("*.png"))
