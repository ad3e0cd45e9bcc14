"""The test suite's own rules: no deck text repeated across test files (a deck fragment that
two files need lives in tests/helpers.py), and every test under tests/regress carries the
regress mark (make test deselects it)."""

import ast
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

TESTS = Path(__file__).resolve().parent
WINDOW = 3          # consecutive YAML lines: two ("parts:", "  plate:") are mere structure


def deck_windows(source: str, window: int = WINDOW):
    """The runs of `window` consecutive non-blank lines, each a YAML key line ("key: ..."),
    of the multi-line string constants (f-string pieces included) of a Python source."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and "\n" in node.value:
            lines = [ln.rstrip() for ln in node.value.splitlines() if ln.strip()]
            for i in range(len(lines) - window + 1):
                run = tuple(lines[i:i + window])
                if all(":" in ln for ln in run):
                    yield run


def repeated_deck_text(files, root: Path = TESTS):
    """{run of deck lines: the files (relative to root) that hold it} for the runs in
    more than one file."""
    seen = defaultdict(set)
    for p in files:
        for run in deck_windows(p.read_text()):
            seen[run].add(p.relative_to(root).as_posix())
    return {run: sorted(names) for run, names in seen.items() if len(names) > 1}


def test_the_check_can_fail(tmp_path):
    deck = '"""afpform: 1\nmaterials:\n  steel: {E: 210}\n"""\n'
    (tmp_path / "a.py").write_text("A = " + deck)
    (tmp_path / "b.py").write_text("def f(x):\n    return x + " + deck)
    (tmp_path / "c.py").write_text('C = """afpform: 1\nparts:\n"""\nD = f"""{C}materials:\n'
                                   '  steel: {{E: 210}}\nparts:\n"""\n')
    found = repeated_deck_text(sorted(tmp_path.glob("*.py")), tmp_path)
    assert found == {("afpform: 1", "materials:", "  steel: {E: 210}"): ["a.py", "b.py"]}


def test_no_deck_text_repeated_across_test_files():
    found = repeated_deck_text(sorted(TESTS.rglob("*.py")))
    assert not found, "deck text in several test files (move it to tests/helpers.py):\n" + \
        "\n".join(f"{names}: {run}" for run, names in found.items())


def test_regress_tests_are_deselected_by_make_test():
    """tests/regress collected with make test's options selects nothing; with -m regress
    it selects its tests (the conftest marks them)."""
    def collect(*opts):
        r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                            "-p", "no:cacheprovider", str(TESTS / "regress"), *opts],
                           capture_output=True, text=True, cwd=TESTS.parent)
        return [ln for ln in r.stdout.splitlines() if "::" in ln]
    assert collect() == []
    assert len(collect("-m", "regress")) >= 8
