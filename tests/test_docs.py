"""The documentation and the comments stay usable: every relative link of README.md and
docs/**/*.md resolves to a file, no shipped deck carries more than 20 comment lines before
`afpform:`, no comment or docstring under afpform/ carries a date or a commit hash (the
story of a change belongs in its commit message and in docs/notebook/), and no reference doc
(README.md, docs/*.md) carries a date outside code and links into docs/notebook/ (the
reference docs say what is true now; dated findings are notebook notes)."""
import ast
import io
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
DECKS = sorted((ROOT / "decks").rglob("*.yaml"))
SOURCES = sorted((ROOT / "afpform").rglob("*.py"))
REFERENCE_DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

MAX_HEADER = 20
LINK = re.compile(r"!?\[[^\]\n]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.S | re.M)
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1", re.S)
DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")
LINK_PARTS = re.compile(r"!?\[([^\]\n]*)\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
NOTEBOOK = re.compile(r"(?:^|/)notebook/")
HEXWORD = re.compile(r"(?<![\w.])[0-9a-f]{7,40}(?![\w])")


def relative_links(text):
    """The link targets of a Markdown text outside code blocks and code spans, without the
    external ones (a scheme or mailto) and the pure anchors."""
    text = CODE_SPAN.sub("", FENCE.sub("", text))
    for target in LINK.findall(text):
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target) or target.startswith("#"):
            continue
        yield target.split("#", 1)[0]


def header_comment_lines(text):
    """Comment lines before the `afpform:` key; in a deck without one (an included card, a
    sweep or calibration file) the comment lines before the first YAML line."""
    lines = text.splitlines()
    stop = next((i for i, ln in enumerate(lines) if ln.startswith("afpform:")), None)
    if stop is None:
        stop = next((i for i, ln in enumerate(lines)
                     if ln.strip() and not ln.lstrip().startswith("#")), len(lines))
    return sum(1 for ln in lines[:stop] if ln.lstrip().startswith("#"))


def reference_dates(text):
    """The dates of a reference doc outside code blocks, code spans and the targets of links
    into docs/notebook/ (a link's text may name its note, date and all)."""
    def keep(m):
        label, target = m.group(1), m.group(2)
        if not NOTEBOOK.search(target):
            return m.group(0)
        return DATE.sub(lambda d: "" if d.group(0) in target else d.group(0), label)
    return DATE.findall(LINK_PARTS.sub(keep, CODE_SPAN.sub("", FENCE.sub("", text))))


def is_commit_hash(word):
    """A lower-case hex word of 7-40 characters with a letter and a digit: a plain number,
    an English word of the letters a-f ('defaced') and a float such as 1000e10 are none."""
    return (bool(re.search(r"[a-f]", word)) and bool(re.search(r"\d", word))
            and not re.fullmatch(r"\d+e\d+", word))


def comments(source):
    """(line, text) of every # comment and every docstring of a Python source."""
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            yield tok.start[0], tok.string
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                yield body[0].lineno, body[0].value.value


def offences(text):
    found = DATE.findall(text)
    found += [w for w in HEXWORD.findall(text) if is_commit_hash(w)]
    return found


def test_the_checks_can_fail():
    assert list(relative_links("[a](docs/x.md#s) ![i](img/p.png) [w](https://e.org) [s](#top)"
                               " `[c](no.md)`")) == ["docs/x.md", "img/p.png"]
    assert header_comment_lines("# a\n# b\n\n# c\nafpform: 1\n# d\n") == 3
    assert header_comment_lines("# a\n# b\nmaterials:\n# c\n") == 2
    assert offences("fixed in 874c6d9 (2026-12-24)") == ["2026-12-24", "874c6d9"]
    assert reference_dates("fixed 2026-12-20 ([notes](notebook/2026-12-20-x.md)),"
                           " [2026-12-21 run](notebook/2026-12-20-x.md),"
                           " [n](docs/notebook/2026-12-22-y.md) [o](other-2026-12-23.md)"
                           " `2025-03-01T14:02:11` [p](https://e.org/2026-12-24)\n"
                           "```\n2026-12-25\n```\n") == [
        "2026-12-20", "2026-12-21", "2026-12-23", "2026-12-24"]
    for fine in ("1234567", "defaced", "0x1f2e3d4c", "1000e10", "dt_e1a2b3c4",
                 "3.1e-5", "sha256"):
        assert offences(fine) == [], fine


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(doc):
    broken = [t for t in relative_links(doc.read_text()) if not (doc.parent / t).exists()]
    assert not broken, f"{doc.relative_to(ROOT)}: {broken}"


def test_deck_headers_are_short():
    long = {str(d.relative_to(ROOT)): n for d in DECKS
            if (n := header_comment_lines(d.read_text())) > MAX_HEADER}
    assert not long, f"comment lines before afpform: (at most {MAX_HEADER}): {long}"


def test_code_comments_carry_no_dates_or_commit_hashes():
    found = []
    for src in SOURCES:
        for line, text in comments(src.read_text()):
            for hit in offences(text):
                found.append(f"{src.relative_to(ROOT)}:{line}: {hit}")
    assert not found, "dates or commit hashes in comments:\n" + "\n".join(found)


@pytest.mark.parametrize("doc", REFERENCE_DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_reference_docs_carry_no_dates(doc):
    found = reference_dates(doc.read_text())
    assert not found, (f"{doc.relative_to(ROOT)}: dates {found}; a dated finding belongs in"
                       " docs/notebook/YYYY-MM-DD-topic.md, linked from the reference doc")
