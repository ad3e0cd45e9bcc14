"""Every shipped deck (a YAML file under decks/ with a top-level `afpform:` or `title:`; the
material cards, calibration and sweep files have neither) loads and validates as shipped; the foil-wrapped hemisphere places its films between the tools
and the plies without overlap."""

from pathlib import Path

import pytest

from afpform.deck import load_deck

ROOT = Path(__file__).resolve().parents[2]
DECKS = [p for p in sorted((ROOT / "decks").rglob("*.yaml"))
         if any(line.startswith(("afpform:", "title:")) for line in p.read_text().splitlines())]


@pytest.mark.parametrize("path", DECKS, ids=[str(p.relative_to(ROOT)) for p in DECKS])
def test_shipped_deck_validates(path):
    load_deck(path)


def test_foil_wrap_clears_tools_and_plies():
    """The film and ply faces (mid-surface -+ half thickness) from the die (z = 0) up to the
    punch's pole and the blankholder: each surface above the one below."""
    d = load_deck(ROOT / "decks/validation/hemisphere_quarter_foil.yaml").data
    parts = d["parts"]

    def faces(name):
        z = parts[name]["mesh"]["plate"]["origin"][2]
        h = 0.5 * parts[name]["section"]["thickness"]
        return z - h, z + h

    stack = [faces(n) for n in ("foil_bot", "ply1", "ply2", "ply3", "ply4", "foil_top")]
    assert stack[0][0] > 0.0                                   # above the die's top
    for (_, top), (bottom, _) in zip(stack[:-1], stack[1:], strict=True):
        assert bottom > top
    punch = parts["punch"]["rigid"]["surface"]["hemisphere_punch"]["origin"][2]
    holder = parts["blankholder"]["rigid"]["surface"]["annular_blankholder"]["origin"][2]
    assert punch > stack[-1][1] and holder > stack[-1][1]
