"""Where compiled (Numba) code of E-NoiSE is cached on disk.

One root for every compiled module: ``$ENOISE_NUMBA_CACHE_DIR`` when set, else
``$XDG_CACHE_HOME/enoise/numba`` (``~/.cache/enoise/numba`` when that is unset).  Each
compiled module keeps its code in a subfolder named by a hash of the sources it is compiled
from (:mod:`enoise.engine._jit`; :mod:`enoise.noise.compiled` and
:mod:`enoise.flight.compiled` through :func:`register_module`), so an edit gets a new cache
and an unchanged source at any path (e.g. a freshly extracted FMU) reuses it; nothing is
written next to the sources.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core import caching


def cache_root() -> Path:
    """The root folder of the compile caches (module docstring), not created here."""
    base = os.environ.get("ENOISE_NUMBA_CACHE_DIR")
    if base:
        return Path(base)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "enoise" / "numba"


def module_cache_dir(module_file, depends_on=()) -> str:
    """Cache folder of a compiled module: ``<stem>-<hash>`` under :func:`cache_root`, the hash
    a SHA-256 of the module's content and of the files its compiled code reads constants or
    functions from (``depends_on``); not created here."""
    h = hashlib.sha256()
    for path in (module_file, *depends_on):
        h.update(Path(path).read_bytes())
    return os.path.join(cache_root(), f"{Path(module_file).stem}-{h.hexdigest()[:16]}")


#: module file (absolute) -> its cache folder (register_module)
_MODULES: dict[str, str] = {}


class _ContentCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator of a registered module's functions: the folder depends on the
    sources' content, not on where the file lies (:func:`register_module`)."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = _MODULES[os.path.abspath(py_file)]

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.abspath(py_file) not in _MODULES:
            return None
        return super().from_function(py_func, py_file)


def register_module(module_file, depends_on=()) -> str:
    """Make ``numba.njit(cache=True)`` of the functions in ``module_file`` keep their code in
    :func:`module_cache_dir` (numba's own locators key it by the file's folder, which changes
    with every extraction of an FMU and is read-only in an installed one).  Where that folder
    cannot be created numba's default locators apply.  Returns the folder."""
    folder = module_cache_dir(module_file, depends_on)
    _MODULES[os.path.abspath(module_file)] = folder
    if _ContentCacheLocator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, _ContentCacheLocator)
    return folder
