"""Result output: HDF5 time histories (:class:`HistoryWriter`) and VTK frames
(:class:`FrameWriter`, :func:`read_pvd`). The file layout is described in
docs/results-format.md."""

from afpform.output.hdf5 import HistoryWriter, read_consistent, read_histories
from afpform.output.vtu import FrameWriter, read_pvd

__all__ = ["HistoryWriter", "FrameWriter", "read_consistent", "read_histories", "read_pvd"]
