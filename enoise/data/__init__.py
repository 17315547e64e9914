"""Reader of the data tables packaged with E-NoiSE (``enoise/data/<folder>/<name>.csv``).

Every table file is plain CSV text: ``#`` comment lines naming its source (report, table,
page), one header line of column names, then rows of comma-separated values.  Blank lines
are ignored.  The files are read through :mod:`importlib.resources`, so they are found in a
checkout, an installed package and inside an FMU's bundled copy of ``enoise`` alike.

- :func:`read_text` -- the file's text;
- :func:`split_rows` / :func:`read_rows` -- (comment lines, rows of stripped cells);
- :func:`read_table` -- (column names, read-only float array), cached;
- :func:`read_quantities` -- a two-column ``quantity, value`` table as ``{name: float}``.
"""

from __future__ import annotations

from functools import lru_cache
from importlib.resources import files

import numpy as np

__all__ = ["read_text", "split_rows", "read_rows", "read_table", "read_quantities"]


def read_text(folder: str, name: str) -> str:
    """Text of ``enoise/data/<folder>/<name>`` (UTF-8)."""
    return (files("enoise") / "data" / folder / name).read_text(encoding="utf-8")


def split_rows(text: str) -> tuple[list[str], list[list[str]]]:
    """(comments without their ``#``, rows of cells) of a table file's text.

    Comment lines start with ``#`` (after leading blanks); cells are split at commas and
    stripped; blank lines are skipped.  The first row is the header.
    """
    comments, rows = [], []
    for line in text.splitlines():
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            comments.append(s[1:].strip())
            continue
        rows.append([c.strip() for c in s.split(",")])
    return comments, rows


def read_rows(folder: str, name: str) -> list[list[str]]:
    """Rows of cells (header first, comments and blank lines dropped) of a packaged table."""
    rows = split_rows(read_text(folder, name))[1]
    if not rows:
        raise ValueError(f"{folder}/{name}: no data")
    return rows


@lru_cache(maxsize=None)
def read_table(folder: str, name: str) -> tuple[tuple[str, ...], np.ndarray]:
    """(column names, float array (n_rows, n_columns), read-only) of a numeric table."""
    rows = read_rows(folder, name)
    header = tuple(rows[0])
    data = np.array(rows[1:], dtype=float)
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ValueError(f"{folder}/{name}: malformed table")
    data.setflags(write=False)
    return header, data


def read_quantities(folder: str, name: str) -> dict[str, float]:
    """``{quantity: value}`` of a table whose first two columns are a name and a number
    (further columns, e.g. unit and source, are ignored)."""
    return {r[0]: float(r[1]) for r in read_rows(folder, name)[1:]}
