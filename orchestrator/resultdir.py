"""The result folder of a run: created and probed for writing before any FMU is loaded, locked
while a run writes it, and a fallback folder when writing fails after the run.

- :func:`prepare_result_dir` creates the folder (with its parents) and writes and removes a
  probe file in it, so that a read-only folder, a path through a file, an existing file or a
  name longer than the file system allows is reported as bad input
  (:class:`~enoise.errors.ScenarioError`, naming the folder and the reason) before a run
  starts, not after it.
- :class:`ResultDirLock` holds an exclusive ``flock`` on ``.enoise.lock`` in the folder while a
  run writes it; a second run into the same folder is refused (:class:`ResultDirBusy`) instead
  of mixing its files with the first run's. The lock file is removed when the lock is released.
- :func:`safe_result_path` places an FMU's output file (a String parameter whose name ends
  with one of :data:`OUTPUT_PATH_SUFFIXES`) inside the result folder and refuses one that
  would leave it.
- :func:`fallback_result_dir` is where results go when the result folder cannot be written
  after the run (disk full, folder removed or made read-only): a new folder under
  ``$ENOISE_FALLBACK_DIR``, else ``$XDG_CACHE_HOME/enoise/unsaved-results`` (``~/.cache``
  when unset), else the system's temporary folder.
"""

from __future__ import annotations

import errno
import fcntl
import os
import tempfile
import time
from pathlib import Path

from enoise.errors import ScenarioError

__all__ = ["LOCK_NAME", "OUTPUT_PATH_SUFFIXES", "ResultDirBusy", "ResultDirLock", "prepare_result_dir",
           "fallback_result_dir", "safe_result_path"]

#: Name of the lock file a running case keeps in its result folder.
LOCK_NAME = ".enoise.lock"

#: String parameters with these name endings are output files placed in the result folder.
OUTPUT_PATH_SUFFIXES = ("result_path", "output_path")


def safe_result_path(result_dir: Path, relative: str | os.PathLike) -> Path:
    """``result_dir / relative``, resolved; raise ScenarioError if it would leave ``result_dir``.

    Absolute paths are accepted only if they lie inside ``result_dir``; ``..`` components and
    symbolic links are resolved before the check.
    """
    base = Path(result_dir).resolve()
    rel = Path(relative)
    if str(relative).strip() == "":
        raise ScenarioError(f"output path {relative!r} is empty")
    candidate = (rel if rel.is_absolute() else base / rel).resolve()
    if candidate != base and base not in candidate.parents:
        raise ScenarioError(
            f"output path {str(relative)!r} resolves to {candidate}, outside the result folder {base}"
        )
    if candidate == base:
        raise ScenarioError(f"output path {str(relative)!r} is the result folder itself, not a file in it")
    return candidate


def _reason(exc: OSError) -> str:
    if exc.errno == errno.ENAMETOOLONG:
        return "a name in the path is longer than the file system allows"
    if exc.errno in (errno.ENOTDIR, errno.EEXIST):
        return "a part of the path is an existing file, not a folder"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "no permission to write there"
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    return exc.strerror or str(exc)


def prepare_result_dir(path: str | os.PathLike, what: str = "result folder") -> Path:
    """Create ``path`` (and its parents) and prove that a file can be written in it.

    Returns the resolved folder; raises ScenarioError naming the folder and why it cannot be
    used (an existing file, a path through a file, no permission, a name too long, ...).
    """
    folder = Path(path)
    if str(path).strip() == "":
        raise ScenarioError(f"{what} '' is empty: name a folder")
    try:
        folder = folder.resolve()
        if folder.exists() and not folder.is_dir():
            raise ScenarioError(f"{what} {folder}: cannot be written: it is an existing file, not a folder")
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".enoise-probe-", dir=folder)
        try:
            os.write(fd, b"probe")
            os.fsync(fd)
        finally:
            os.close(fd)
            os.unlink(probe)
    except ScenarioError:
        raise
    except OSError as exc:
        raise ScenarioError(f"{what} {folder}: cannot be written: {_reason(exc)} ({exc.strerror or exc})") from None
    return folder


class ResultDirBusy(ScenarioError):
    """Another run holds the lock of the result folder."""


class ResultDirLock:
    """Exclusive lock of a result folder for the duration of a run (context manager).

    ``acquire`` raises :class:`ResultDirBusy` (a ScenarioError naming the folder and the
    process that holds it) when another run writes the folder.
    """

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None

    def acquire(self) -> "ResultDirLock":
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise ScenarioError(f"result folder {self.folder}: cannot create its lock file: {_reason(exc)}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "another process"
                os.close(fd)
                raise ResultDirBusy(
                    f"result folder {self.folder} is being written by another run (process {holder});"
                    " wait for it to end or choose another folder (--result-dir)"
                ) from None
            # the holder before us may have removed the file between our open and our lock:
            # then we hold a lock on a file nobody else sees; open the path again
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
                self._fd = fd
                return self
            os.close(fd)

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            os.unlink(self.path)
        except OSError:
            pass  # the folder went away or became read-only: the lock ends with the descriptor
        os.close(self._fd)
        self._fd = None

    def __enter__(self) -> "ResultDirLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def _fallback_roots() -> list[Path]:
    roots = []
    if os.environ.get("ENOISE_FALLBACK_DIR"):
        roots.append(Path(os.environ["ENOISE_FALLBACK_DIR"]))
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    roots.append(Path(cache) / "enoise" / "unsaved-results")
    roots.append(Path(tempfile.gettempdir()) / f"enoise-unsaved-results-{os.getuid()}")
    return roots


def fallback_result_dir(name: str) -> Path:
    """A new, writable folder for results that could not be written where they were meant to
    go (see the module docstring for where); raises OSError if none can be created."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)[:80] or "run"
    last: OSError | None = None
    for root in _fallback_roots():
        try:
            root.mkdir(parents=True, exist_ok=True)
            return Path(tempfile.mkdtemp(prefix=f"{safe}-{stamp}-", dir=root))
        except OSError as exc:
            last = exc
    raise last if last is not None else OSError("no fallback folder")
