"""The input-deck layer: load, validate and complete afpform decks (docs/deck-format.md).

    deck = load_deck("plate.yaml", overrides=["control.end_time=5"])
    deck.data["parts"]["plate"]["section"]["thickness"]   # float, deck units

Loading a deck compiles nothing: the schema is built from the material laws' modules, which
import numba to declare their kernels (about 0.4 s); pint is imported only once a unit
string is met.
"""

__all__ = ["Deck", "deck_json_schema", "load_deck"]

_WHERE = {"Deck": "loader", "load_deck": "loader", "deck_json_schema": "schema"}


def __getattr__(name: str):
    # the loader and the schema are imported on first use, so that a module that only needs
    # deck.schema_builders (the material laws, the tool surfaces) does not import them: the
    # schema reads those modules' declarations, and an eager import here would be a cycle
    if name in _WHERE:
        from importlib import import_module
        return getattr(import_module(f"{__name__}.{_WHERE[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
