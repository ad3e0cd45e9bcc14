"""The model of a deck, ready to run: model.build assembles it (pure array assembly), and
the setup steps that need the solver's kernels run here (the removal of initial
penetrations, which moves nodes before the rest of the build uses their coordinates)."""

from __future__ import annotations

from ..model.build import assemble_model
from ..model.model import Model
from .penetrations import remove_initial_penetrations


def build_model(deck) -> Model:
    """The Model of a validated deck (model.build.assemble_model), the slave nodes of contact
    pairs with ``initial: remove`` moved onto their masters (solver.penetrations). Raises
    DeckError as assemble_model does."""
    return assemble_model(deck, remove_initial_penetrations)
