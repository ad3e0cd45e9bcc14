"""The input-deck layer: load, validate and complete afpform decks (docs/deck-format.md).

    deck = load_deck("plate.yaml", overrides=["control.end_time=5"])
    deck.data["parts"]["plate"]["section"]["thickness"]   # float, deck units

Loading a deck compiles nothing: the schema is built from the material laws' modules, which
import numba to declare their kernels (about 0.4 s); pint is imported only once a unit
string is met.
"""

from .loader import Deck, load_deck
from .schema import deck_json_schema

__all__ = ["Deck", "deck_json_schema", "load_deck"]
