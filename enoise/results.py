"""Atomic result-file writing: CSV time series, ``.npz`` arrays and JSON metadata.

Every writer writes to a temporary file in the destination folder (same file system), flushes
and fsyncs it, then renames it over the destination with :func:`os.replace`, which is atomic on
POSIX and Windows. A reader therefore sees either the previous complete file or the new
complete file, never a half-written one, even if the writer is killed or interrupted.

Used by the master (``orchestrator/master.py``: ``timeseries.csv``, ``timeseries.npz``,
``metadata.json``) and by FMUs that write a file at ``terminate`` (the demonstration observer,
the JetNoise FMU's ``result_path``).

numpy only; no FMI imports.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = [
    "atomic_open",
    "write_bytes_atomic",
    "write_text_atomic",
    "write_json_atomic",
    "write_npz_atomic",
    "write_csv_atomic",
    "read_csv",
]


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", encoding: str | None = "utf-8") -> Iterator[IO]:
    """Open a temporary file next to ``path``; on a clean exit rename it onto ``path``.

    Parameters
    ----------
    path : destination file; its parent folder is created if missing.
    mode : ``"w"`` (text) or ``"wb"`` (binary).
    encoding : text encoding (ignored in binary mode).

    On any exception (including KeyboardInterrupt) the temporary file is removed and the
    destination is left untouched.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_open mode must be 'w' or 'wb', not {mode!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    tmp = Path(tmp_name)
    try:
        if mode == "wb":
            f = os.fdopen(fd, "wb")
        else:
            f = os.fdopen(fd, "w", encoding=encoding, newline="")
        with f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        # mkstemp creates the file 0600; give it the usual permissions of a new file
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns ``Path(path)``."""
    with atomic_open(path, "wb") as f:
        f.write(data)
    return Path(path)


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns ``Path(path)``."""
    with atomic_open(path, "w") as f:
        f.write(text)
    return Path(path)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    raise TypeError(f"object of type {type(obj).__name__} is not JSON serialisable")


def write_json_atomic(path: str | os.PathLike, obj: Any, compact: bool = False) -> Path:
    """Write ``obj`` as indented JSON to ``path`` atomically (``compact``: without indents
    or spaces, for large files such as GeoJSON geometry: a tenth of the size, written by
    the json module's C encoder).

    Paths, numpy scalars and arrays are converted; non-finite floats are written as ``null``
    (JSON has no NaN), so the file is strict JSON any tool can read.
    """

    def clean(o: Any) -> Any:
        if isinstance(o, float) and not math.isfinite(o):
            return None
        if isinstance(o, Mapping):
            return {str(k): clean(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        return o

    layout = dict(separators=(",", ":")) if compact else dict(indent=2)
    text = json.dumps(clean(obj), default=_json_default, allow_nan=False, **layout)
    return write_text_atomic(path, text + "\n")


def write_npz_atomic(path: str | os.PathLike, **arrays: Any) -> Path:
    """Write arrays to an uncompressed ``.npz`` at ``path`` atomically (``numpy.savez``).

    The file name is kept as given (numpy would append ``.npz`` to a bare name; this does not).
    """
    buffer = io.BytesIO()
    np.savez(buffer, **{k: np.asarray(v) for k, v in arrays.items()})
    return write_bytes_atomic(path, buffer.getvalue())


def write_csv_atomic(
    path: str | os.PathLike,
    columns: Mapping[str, Sequence[float] | np.ndarray],
    header_comment: str | None = None,
) -> Path:
    """Write equal-length columns as a comma-separated file at ``path`` atomically.

    Parameters
    ----------
    columns : column name -> 1-D values (floats, ints or Booleans); written in the given order.
    header_comment : optional text written first, each line prefixed with ``# ``.

    Floats are written with 17 significant digits (``repr`` precision), so the CSV holds the
    same numbers as the ``.npz``. Booleans are written as 0/1.
    """
    names = list(columns)
    data = [np.asarray(columns[n]) for n in names]
    lengths = {len(d) for d in data}
    if len(lengths) > 1:
        raise ValueError(f"CSV columns have different lengths: {dict(zip(names, map(len, data)))}")
    for n in names:
        if "," in n or "\n" in n:
            raise ValueError(f"CSV column name {n!r} contains a comma or newline")
    n_rows = lengths.pop() if lengths else 0
    with atomic_open(path, "w") as f:
        if header_comment:
            for line in header_comment.splitlines():
                f.write(f"# {line}\n")
        f.write(",".join(names) + "\n")
        if n_rows and data:
            table = np.column_stack([d.astype(float) for d in data])
            np.savetxt(f, table, delimiter=",", fmt="%.17g")
    return Path(path)


def read_csv(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a CSV written by :func:`write_csv_atomic` into column name -> float array."""
    with open(path, encoding="utf-8") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    names = lines[0].rstrip("\n").split(",")
    if len(lines) == 1:
        return {n: np.zeros(0) for n in names}
    table = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return {n: table[:, i] for i, n in enumerate(names)}
