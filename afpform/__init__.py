"""afpform: explicit finite-element forming solver for AFP laminates."""

__version__ = "0.1.0"
