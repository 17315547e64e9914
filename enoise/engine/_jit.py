"""Compilation of the engine's inner loop with Numba (https://numba.pydata.org).

Two decorators:

- :func:`jitable`: the scalar physics kernels (gas properties, components, map
  interpolation).  They stay ordinary Python functions for Python callers and are compiled
  into the kernels that call them (``numba.extending.register_jitable``): one source for
  both.
- :func:`overload`: a compiled implementation of a small helper whose Python version uses
  other data types (e.g. a table row: a tuple in Python, an array row when compiled).
- :func:`kernel`: the compiled entry points (the matching residuals and the Newton solver of
  off_design.py), ``numba.njit`` with ``error_model="numpy"`` (a division by zero or a
  domain error gives inf/NaN, which the solver treats as a failed iterate, as it treats the
  Python exceptions) and no fast-math (IEEE arithmetic in the written order).

Compiled code is cached on disk so that a process compiles each kernel once per source
version.  Numba's own cache locators key the cache by each file's modification time and
path, which (a) changes with every extraction of an FMU into a fresh folder and (b) misses
edits of the files a kernel calls into; the locator here keys it by a SHA-256 of every
source file of this package, the constants module and the engine's data files (any edit
invalidates all kernels) and stores it under the
user's cache folder, ``$ENOISE_NUMBA_CACHE_DIR`` if set, else
``$XDG_CACHE_HOME/enoise/numba/<hash>`` (``~/.cache`` when unset).  Where no such folder
is writable (a read-only home), the kernels are compiled in memory on first use (a few
seconds) and nothing is written.
"""

from __future__ import annotations

import hashlib
import sys
import tempfile
from pathlib import Path

import numba
from numba.core import caching as _caching
from numba.extending import overload, register_jitable

from ..compile_cache import cache_root

_PACKAGE_DIR = Path(__file__).resolve().parent


def _source_hash() -> str:
    """SHA-256 (hex, 20 characters) of every .py file of this package, of the constants
    module and of the engine's data files (compiled code keeps module-level constants and
    arrays as literals), Numba's and Python's version."""
    h = hashlib.sha256()
    h.update(f"numba {numba.__version__} python {sys.version}".encode())
    enoise_dir = _PACKAGE_DIR.parent
    paths = (sorted(_PACKAGE_DIR.glob("*.py")) + [enoise_dir / "constants.py"]
             + sorted(p for p in (enoise_dir / "data" / "f100").rglob("*") if p.is_file()))
    for path in paths:
        h.update(str(path.relative_to(enoise_dir)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:20]


_SOURCE_HASH = _source_hash()


def _cache_dir() -> Path | None:
    """The writable cache folder of this source version, or None."""
    path = cache_root() / _SOURCE_HASH
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return None
    return path


_CACHE_DIR = _cache_dir()


class _SourceHashLocator(_caching._CacheLocator):
    """Cache locator keyed by the package's source hash (module docstring)."""

    def __init__(self, py_func, py_file):
        self._lineno = py_func.__code__.co_firstlineno

    def ensure_cache_path(self):
        pass   # created and tested by _cache_dir

    def get_cache_path(self):
        return str(_CACHE_DIR)

    def get_source_stamp(self):
        return _SOURCE_HASH

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if _CACHE_DIR is None or Path(py_file).resolve().parent != _PACKAGE_DIR:
            return None
        return cls(py_func, py_file)


class _CacheImpl(_caching.CompileResultCacheImpl):
    _locator_classes = [_SourceHashLocator]


class _FunctionCache(_caching.FunctionCache):
    _impl_class = _CacheImpl


def kernel(func):
    """Compile func with numba.njit (module docstring), cached by source hash when possible."""
    dispatcher = numba.njit(error_model="numpy")(func)
    if _CACHE_DIR is not None:
        dispatcher._cache = _FunctionCache(func)
    return dispatcher


__all__ = ["kernel", "jitable", "overload"]


def jitable(func):
    """Mark a scalar kernel as callable from compiled code; it stays a Python function."""
    return register_jitable(func)
