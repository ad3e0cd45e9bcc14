"""Frame output: VTK XML UnstructuredGrid (.vtu) files and a ParaView .pvd series.

Written by our own vectorised writer (no per-cell Python loops, no XML tree): every
DataArray is inline binary (base64), ``header_type="UInt64"``, little endian, optionally
zlib-compressed in 32 KiB blocks the way VTK itself writes them. Read by ParaView/VTK and by
``meshio.read``.

Each frame is written to a temporary file in the same folder and moved into place with
``os.replace``; the .pvd is rewritten the same way after every frame, so a crashed run leaves
a valid series of all frames written so far.
"""

from __future__ import annotations

import base64
import os
import xml.etree.ElementTree as ET
import zlib
from collections.abc import Mapping
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

__all__ = ["FrameWriter", "read_pvd", "frame_cells", "VTK_TRIANGLE", "VTK_QUAD"]

VTK_TRIANGLE = 5
VTK_QUAD = 9

#: uncompressed size of one zlib block (VTK's default)
_BLOCK = 32768

_VTK_TYPES = {
    np.dtype("int8"): "Int8",
    np.dtype("uint8"): "UInt8",
    np.dtype("int16"): "Int16",
    np.dtype("uint16"): "UInt16",
    np.dtype("int32"): "Int32",
    np.dtype("uint32"): "UInt32",
    np.dtype("int64"): "Int64",
    np.dtype("uint64"): "UInt64",
    np.dtype("float32"): "Float32",
    np.dtype("float64"): "Float64",
}


def _as_le(a: np.ndarray) -> tuple[np.ndarray, str]:
    """Array in a VTK-supported little-endian dtype, C-contiguous, and its VTK type name."""
    a = np.asarray(a)
    kind = a.dtype.kind
    if kind == "b":
        a = a.astype(np.uint8)
    elif kind == "f" and a.dtype.itemsize < 4:
        a = a.astype(np.float32)
    elif kind not in "iuf":
        raise TypeError(f"cannot write arrays of dtype {a.dtype} to VTK")
    native = a.dtype.newbyteorder("=")
    vtk_type = _VTK_TYPES[native]
    le = a.dtype.newbyteorder("<")
    return np.ascontiguousarray(a, dtype=le), vtk_type


class FrameWriter:
    """Writes frames ``outdir/frames/<name>_<k:05d>.vtu`` and the series ``outdir/<name>.pvd``.

    ``conn`` is the (e, 4) 0-based connectivity; a row whose 4th node equals its 3rd is a
    triangle (written as VTK_TRIANGLE with 3 nodes), any other row a VTK_QUAD. An (e, 3)
    array is all triangles. With ``compress=True`` the arrays are zlib-compressed
    (``compressor="vtkZLibDataCompressor"``, level ``compression_level``).

    The .pvd written by this writer lists only the frames this writer wrote; older frame
    files of an earlier run in the same folder are left alone (and overwritten as the new
    run reaches their numbers).
    """

    def __init__(self, outdir: Path, name: str, conn: np.ndarray, compress: bool = False,
                 compression_level: int = 6):
        self.outdir = Path(outdir)
        self.name = str(name)
        if not self.name or "/" in self.name or "\\" in self.name:
            raise ValueError(f"invalid frame series name {name!r}")
        self.compress = bool(compress)
        self.compression_level = int(compression_level)
        conn = np.asarray(conn)
        if conn.ndim != 2 or conn.shape[1] not in (3, 4):
            raise ValueError(f"conn must have shape (e, 4) or (e, 3), got {conn.shape}")
        if conn.dtype.kind not in "iu":
            raise TypeError(f"conn must be an integer array, got {conn.dtype}")
        conn = conn.astype(np.int64, copy=False)
        ne = conn.shape[0]
        if ne and conn.min() < 0:
            raise ValueError("conn has negative node indices")
        if conn.shape[1] == 3:
            tri = np.ones(ne, dtype=bool)
            flat = conn.ravel()
        else:
            tri = conn[:, 3] == conn[:, 2]
            keep = np.ones(conn.shape, dtype=bool)
            keep[:, 3] = ~tri
            flat = conn[keep]  # row-major: each cell's nodes stay together and in order
        npe = np.where(tri, 3, 4).astype(np.int64)
        self.n_cells = ne
        self.n_triangles = int(tri.sum())
        self.n_quads = ne - self.n_triangles
        self._max_node = int(conn.max()) if ne else -1
        self._connectivity = flat.astype("<i8")
        self._offsets = np.cumsum(npe).astype("<i8")
        self._types = np.where(tri, VTK_TRIANGLE, VTK_QUAD).astype(np.uint8)
        # the cell arrays never change: encode them once
        self._cells_xml = (
            self._data_array("connectivity", self._connectivity, "Int64", None)
            + self._data_array("offsets", self._offsets, "Int64", None)
            + self._data_array("types", self._types, "UInt8", None)
        )
        self.frames: list[tuple[float, str]] = []
        (self.outdir / "frames").mkdir(parents=True, exist_ok=True)

    @property
    def pvd_path(self) -> Path:
        return self.outdir / f"{self.name}.pvd"

    # ------------------------------------------------------------------ encoding
    def _encode(self, a: np.ndarray) -> bytes:
        raw = a.tobytes()
        if not self.compress:
            return base64.b64encode(np.uint64(len(raw)).astype("<u8").tobytes() + raw)
        nblocks = -(-len(raw) // _BLOCK)
        last = len(raw) - (nblocks - 1) * _BLOCK if nblocks else 0
        lvl = self.compression_level
        blocks = [zlib.compress(raw[i:i + _BLOCK], lvl) for i in range(0, len(raw), _BLOCK)]
        header = np.array([nblocks, _BLOCK, last] + [len(b) for b in blocks], dtype="<u8")
        # VTK convention for compressed inline data: header and blocks base64-encoded apart
        return base64.b64encode(header.tobytes()) + base64.b64encode(b"".join(blocks))

    def _data_array(self, name: str, a: np.ndarray, vtk_type: str, ncomp: int | None,
                    extra: str = "") -> bytes:
        nc = f' NumberOfComponents="{ncomp}"' if ncomp is not None else ""
        head = (f'<DataArray type="{vtk_type}" Name={quoteattr(name)}{nc}{extra} '
                f'format="binary">').encode()
        return head + self._encode(a) + b"</DataArray>\n"

    def _field(self, name: str, data, nrows: int, where: str) -> bytes:
        a = np.asarray(data)
        if a.ndim == 0 or a.shape[0] != nrows:
            raise ValueError(f"{where} {name!r}: shape {a.shape}, expected ({nrows}, ...)")
        a, vtk_type = _as_le(a)
        ncomp = None
        if a.ndim >= 2:
            ncomp = int(np.prod(a.shape[1:]))
            a = a.reshape(nrows, ncomp)
        return self._data_array(str(name), a, vtk_type, ncomp)

    # ------------------------------------------------------------------ writing
    def write(self, time: float, points: np.ndarray,
              point_data: Mapping[str, np.ndarray] | None = None,
              cell_data: Mapping[str, np.ndarray] | None = None) -> str:
        """Write the next frame; returns its path relative to ``outdir`` ("frames/...")."""
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] not in (2, 3):
            raise ValueError(f"points must have shape (n, 3), got {pts.shape}")
        n = pts.shape[0]
        if pts.shape[1] == 2:
            pts = np.hstack([pts, np.zeros((n, 1))])
        if self._max_node >= n:
            raise ValueError(f"conn refers to node {self._max_node} but only {n} points given")
        pts = np.ascontiguousarray(pts, dtype="<f8")

        parts = [
            b'<?xml version="1.0"?>\n',
            ('<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
             'header_type="UInt64"'
             + (' compressor="vtkZLibDataCompressor"' if self.compress else "")
             + ">\n<UnstructuredGrid>\n<FieldData>\n").encode(),
            self._data_array("TimeValue", np.array([time], dtype="<f8"), "Float64", None,
                             ' NumberOfTuples="1"'),
            f'</FieldData>\n<Piece NumberOfPoints="{n}" NumberOfCells="{self.n_cells}">\n'
            .encode(),
        ]
        if point_data:
            parts.append(b"<PointData>\n")
            parts += [self._field(k, v, n, "point_data") for k, v in point_data.items()]
            parts.append(b"</PointData>\n")
        if cell_data:
            parts.append(b"<CellData>\n")
            parts += [self._field(k, v, self.n_cells, "cell_data") for k, v in cell_data.items()]
            parts.append(b"</CellData>\n")
        parts += [
            b"<Points>\n",
            self._data_array("Points", pts, "Float64", 3),
            b"</Points>\n<Cells>\n",
            self._cells_xml,
            b"</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n",
        ]

        k = len(self.frames)
        rel = f"frames/{self.name}_{k:05d}.vtu"
        _atomic_write(self.outdir / rel, b"".join(parts))
        self.frames.append((float(time), rel))
        self._write_pvd()
        return rel

    def resume(self, frames: list[tuple[float, str]]) -> None:
        """Take over the frames (time, path relative to outdir) of the run a resumed run goes
        on from: the .pvd lists them, and the next frame takes the next number."""
        self.frames = [(float(t), str(f)) for t, f in frames]
        self._write_pvd()

    def _write_pvd(self) -> None:
        lines = [
            '<?xml version="1.0"?>',
            '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
            "<Collection>",
        ]
        lines += [f'<DataSet timestep="{t!r}" group="" part="0" file={quoteattr(f)}/>'
                  for t, f in self.frames]
        lines += ["</Collection>", "</VTKFile>", ""]
        _atomic_write(self.pvd_path, "\n".join(lines).encode())


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def read_pvd(path) -> list[tuple[float, str]]:
    """(time, file) of every DataSet of a .pvd, in file order; ``file`` as written in the
    .pvd (relative to the .pvd's folder for files written by :class:`FrameWriter`)."""
    root = ET.parse(os.fspath(path)).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise ValueError(f"{path}: not a VTK Collection (.pvd) file")
    return [(float(ds.get("timestep", "0")), ds.get("file", ""))
            for ds in root.iter("DataSet")]


def frame_cells(mesh) -> np.ndarray:
    """The cells of a frame read back with meshio as one (e, 4) int64 array in the order of the
    cell arrays (meshio splits a file into blocks of one cell type; a triangle becomes a
    degenerate quad, its 3rd node repeated, as in the solver's conn). Raises ValueError for
    cells other than quads and triangles."""
    blocks = []
    for b in mesh.cells:
        d = np.asarray(b.data, dtype=np.int64)
        if b.type == "triangle":
            d = np.hstack([d, d[:, 2:3]])
        elif b.type != "quad":
            raise ValueError(f"unexpected cell type {b.type!r} (quads and triangles expected)")
        blocks.append(d)
    return np.vstack(blocks) if blocks else np.zeros((0, 4), dtype=np.int64)
