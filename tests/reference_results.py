"""Stored reference histories of the short deck variants (tests/reference/<name>.h5) and
the check of a new run against them (afpform diff's assert_matches).

The references hold only /histories of a run of the short variant on this code. Regenerate
them after a deliberate change of results with ``make references`` (the tests then write
instead of compare: AFPFORM_UPDATE_REFERENCES=1). A missing reference fails the test."""

from __future__ import annotations

import fnmatch
import os
from pathlib import Path

import h5py
import pytest

from afpform.post.history_diff import assert_matches

REF = Path(__file__).resolve().parent / "reference"


def check_reference(out, name: str, series: list[str], tolerances: dict | None = None,
                    rtol: float = 0.02):
    """Compare the histories `series` (names or patterns) of out/results.h5 with
    tests/reference/<name>.h5 (or write that file when AFPFORM_UPDATE_REFERENCES is set)."""
    new = Path(out) / "results.h5"
    ref = REF / f"{name}.h5"
    if os.environ.get("AFPFORM_UPDATE_REFERENCES"):
        REF.mkdir(exist_ok=True)
        with h5py.File(new, "r") as src, h5py.File(ref, "w") as dst:
            for k, v in src.attrs.items():
                dst.attrs[k] = v
            h = src["histories"]
            g = dst.create_group("histories")
            for k, v in h.attrs.items():
                g.attrs[k] = v
            n = int(h.attrs.get("nrows", h["time"].shape[0]))
            names = []
            h.visititems(lambda name, obj: names.append(name)
                         if isinstance(obj, h5py.Dataset) else None)
            for name in names:           # only time and the compared series, compressed
                if name == "time" or any(fnmatch.fnmatchcase(name, p) for p in series):
                    ds = g.create_dataset(name, data=h[name][:n], compression="gzip")
                    for k, v in h[name].attrs.items():
                        ds.attrs[k] = v
        return
    if not ref.exists():
        pytest.fail(f"no reference histories {ref}: run make references")
    assert_matches(new, ref, tolerances=tolerances, series=series, rtol=rtol)
