"""Filling a document's template with the results: the sentences are a
person's, written in campaigns/templates/*.md with named slots
({theta_1:.2f}, {n_steady}, {verdict}); the numbers and verdicts come from
the results file (docs/reproduction/results.json) and nowhere else.

A slot is Python's format field: a name, and optionally a format spec. Its
value is a number, a string (a phrase chosen by the data, possibly empty),
or a table: a list of rows, each a list of cells, rendered as the rows of a
Markdown table under the header the template writes. A slot the template
names without a value, or a value the template never uses, is an error
naming it: a sentence cannot silently lose its number, nor a number its
sentence. A slot left empty on a line of its own takes its line with it.
"""
import pathlib
import re
import string

TEMPLATES = pathlib.Path(__file__).resolve().parent / "templates"


class TemplateError(ValueError):
    """A template and its values do not match; the message names the slot."""


def slot_names(template):
    """The slot names the template uses, in order of first use."""
    names = []
    for _, field, _, _ in string.Formatter().parse(template):
        if field is None:
            continue
        name = re.split(r"[.\[]", field, maxsplit=1)[0]
        if not name or name.isdigit():
            raise TemplateError(f"a slot without a name ({{{field}}}): name every slot")
        if name not in names:
            names.append(name)
    return names


def table_rows(rows):
    return "\n".join("| " + " | ".join(str(cell) for cell in row) + " |" for row in rows)


def fill(template, values, name="template"):
    """The template with every slot filled from `values` (a dict)."""
    used = slot_names(template)
    missing = [n for n in used if n not in values]
    if missing:
        raise TemplateError(f"{name}: no value for slot {', '.join('{' + n + '}' for n in missing)}")
    unused = sorted(set(values) - set(used))
    if unused:
        raise TemplateError(f"{name}: value never used, no slot {', '.join('{' + n + '}' for n in unused)}")
    rendered = {k: table_rows(v) if isinstance(v, list) else v for k, v in values.items()}
    # A line that is one empty slot goes (an optional paragraph left out), and
    # with it the blank line it leaves: the document has no runs of blank lines.
    lines = [line for line in template.split("\n")
             if not (re.fullmatch(r"\{(\w+)\}", line) and rendered[line[1:-1]] == "")]
    formatter, text = string.Formatter(), []
    for literal, field, spec, conversion in formatter.parse("\n".join(lines)):
        text.append(literal)
        if field is None:
            continue
        value = None
        try:
            value, _ = formatter.get_field(field, (), rendered)
            text.append(formatter.format_field(formatter.convert_field(value, conversion), spec))
        except (ValueError, TypeError, KeyError, IndexError, AttributeError) as e:
            slot = field + (":" + spec if spec else "")
            raise TemplateError(f"{name}: slot {{{slot}}} cannot be filled with {value!r}: {e}") from e
    text = "".join(text)
    return re.sub(r"\n{3,}", "\n\n", text).strip("\n")


def load(section):
    """campaigns/templates/SECTION.md, without its trailing newline."""
    return (TEMPLATES / f"{section}.md").read_text().rstrip("\n")
