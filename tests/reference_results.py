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
import numpy as np
import pytest

from afpform.post.history_diff import assert_matches
from tests.helpers import REFERENCE_DIR

REF = REFERENCE_DIR


def copy_histories(src_path, dst_path, series: list[str], until: float | None = None):
    """Write dst_path with the file attributes, /histories/time and the histories `series`
    (names or patterns) of src_path, compressed; only the rows with time <= until when
    until is given."""
    with h5py.File(src_path, "r") as src:
        h = src["histories"]
        n = int(h.attrs.get("nrows", h["time"].shape[0]))
        if until is not None:
            n = int(np.searchsorted(h["time"][:n], until, side="right"))
        names = []
        h.visititems(lambda name, obj: names.append(name)
                     if isinstance(obj, h5py.Dataset) else None)
        data = {name: (h[name][:n], dict(h[name].attrs)) for name in names
                if name == "time" or any(fnmatch.fnmatchcase(name, p) for p in series)}
        attrs, hattrs = dict(src.attrs), dict(h.attrs)
    with h5py.File(dst_path, "w") as dst:
        dst.attrs.update(attrs)
        g = dst.create_group("histories")
        g.attrs.update(hattrs)
        if "nrows" in hattrs:
            g.attrs["nrows"] = n
        for name, (values, a) in data.items():
            ds = g.create_dataset(name, data=values, compression="gzip")
            ds.attrs.update(a)


def check_reference(out, name: str, series: list[str], tolerances: dict | None = None,
                    rtol: float = 0.02, until: float | None = None):
    """Compare the histories `series` (names or patterns) of out/results.h5 with
    tests/reference/<name>.h5 (or write that file when AFPFORM_UPDATE_REFERENCES is set).

    until (time): the reference keeps only the rows up to it, and the comparison runs over
    the common time range, so up to it; for coarse decks whose late motion (a flange
    snapping through) moves under rounding-level changes of the code."""
    new = Path(out) / "results.h5"
    ref = REF / f"{name}.h5"
    if os.environ.get("AFPFORM_UPDATE_REFERENCES"):
        REF.mkdir(exist_ok=True)
        copy_histories(new, ref, series, until)
        return
    if not ref.exists():
        pytest.fail(f"no reference histories {ref}: run make references")
    if until is not None:
        with h5py.File(ref, "r") as f:
            t = f["histories/time"]
            last = float(t[int(f["histories"].attrs.get("nrows", t.shape[0])) - 1])
        assert last <= until * (1 + 1e-9), f"reference {ref} runs past until = {until}"
    assert_matches(new, ref, tolerances=tolerances, series=series, rtol=rtol)
