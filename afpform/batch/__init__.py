"""Batch runs of afpform decks: parameter sweeps (``afpform sweep``, :mod:`afpform.batch.sweep`)."""
