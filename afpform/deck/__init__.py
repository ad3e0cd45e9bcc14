"""The input-deck layer: load, validate and complete afpform decks (docs/deck-format.md).

    deck = load_deck("plate.yaml", overrides=["control.end_time=5"])
    deck.data["parts"]["plate"]["section"]["thickness"]   # float, deck units

Importing this package is cheap: no numba, and pint only once a unit string is met.
"""

from .loader import Deck, load_deck
from .schema import deck_json_schema

__all__ = ["Deck", "deck_json_schema", "load_deck"]
