"""Where compiled (Numba) code of E-NoiSE is cached on disk.

One root for every compiled module: ``$ENOISE_NUMBA_CACHE_DIR`` when set, else
``$XDG_CACHE_HOME/enoise/numba`` (``~/.cache/enoise/numba`` when that is unset).  Each
compiled module keeps its code in a subfolder named by a hash of the sources it is compiled
from (:mod:`enoise.engine._jit`, :mod:`enoise.noise.compiled`), so an edit gets a new cache
and an unchanged source at any path (e.g. a freshly extracted FMU) reuses it; nothing is
written next to the sources.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    """The root folder of the compile caches (module docstring), not created here."""
    base = os.environ.get("ENOISE_NUMBA_CACHE_DIR")
    if base:
        return Path(base)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "enoise" / "numba"
