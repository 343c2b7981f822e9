"""The numba options of stridyn's kernels (the ``*_jit.py`` modules), and the guard that keeps their
disk cache true to the sources.

numba's ``cache=True`` keys a kernel's cached machine code on its own file only (path, modification
time, size). A kernel that calls a kernel of another file has the callee compiled into it, so after
the callee's file changes (an edit, or stridyn upgraded in place) numba still loads the caller's old
machine code: a wrong answer with no error. So on first import this module hashes every
``*_jit.py`` source of the package and, in each folder numba may cache them in (``__pycache__``
beside the source, ``$NUMBA_CACHE_DIR``, the user-wide numba cache), removes the kernels' cache files
when the hash stored there is not the current one; the kernels then compile afresh from the current
sources (``stridyn warmup`` does it up front).
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

#: Options of every ``@njit`` kernel: cached on disk, releasing the GIL, numpy's error model.
JIT = dict(cache=True, nogil=True, error_model="numpy")

#: Name of the file, in each cache folder, holding the hash of the kernel sources its files came from.
STAMP = "stridyn-kernels.sha256"


def kernel_sources(root: Path | None = None) -> list[Path]:
    """The package's kernel modules (``*_jit.py`` below ``root``, default the installed package), sorted."""
    return sorted((root or Path(__file__).resolve().parent).rglob("*_jit.py"))


def digest(sources: Iterable[Path]) -> str:
    """sha256 over the sources' paths (relative to their common root) and bytes."""
    sources = list(sources)
    root = Path(os.path.commonpath([str(s.parent) for s in sources])) if sources else Path()
    h = hashlib.sha256()
    for s in sources:
        h.update(str(s.relative_to(root)).encode() + b"\0" + s.read_bytes() + b"\0")
    return h.hexdigest()


def cache_folders(source: Path) -> list[Path]:
    """Every folder numba may keep ``source``'s cache files in, the one it writes first: ``$NUMBA_CACHE_DIR``
    when set, else ``__pycache__`` beside the source, else the user-wide numba cache (numba's locators,
    in the order it tries them)."""
    from numba.core import caching, config

    sub = caching.UserWideCacheLocator.get_suitable_cache_subpath(str(source))
    folders = [Path(config.CACHE_DIR) / sub] if config.CACHE_DIR else []
    folders.append(source.parent / "__pycache__")
    try:
        from numba.misc.appdirs import AppDirs

        folders.append(Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / sub)
    except ImportError:  # pragma: no cover - a numba without its vendored appdirs
        pass
    return folders


def _stamp(folder: Path, current: str) -> None:
    tmp = folder / f"{STAMP}.{os.getpid()}"
    tmp.write_text(current + "\n")
    os.replace(tmp, folder / STAMP)


def clear_stale(sources: list[Path], folders_of=cache_folders) -> list[Path]:
    """Remove the cache files of ``sources`` from every cache folder whose stamp is not their current
    digest (a folder with files and no stamp included: nothing says what they were compiled from), then
    stamp it; returns the removed files. The folder numba will write first (the first of
    ``folders_of(source)`` that can be created) is created and stamped now, before numba writes into it,
    so that what this version compiles is never taken for stale; folders numba will not use are only
    cleared if they exist (nothing is created in the user-wide cache when numba writes elsewhere)."""
    if not sources:
        return []
    current = digest(sources)
    stems = {s.stem for s in sources}
    folders = {s: folders_of(s) for s in sources}
    removed, primary = [], set()
    for candidates in folders.values():
        for folder in candidates:
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError:
                continue
            if os.access(folder, os.W_OK):
                primary.add(folder)
                break
    for folder in dict.fromkeys(f for candidates in folders.values() for f in candidates):
        stamp = folder / STAMP
        try:
            if not folder.is_dir() or (stamp.is_file() and stamp.read_text().strip() == current):
                continue
            for f in folder.iterdir():
                if f.suffix in (".nbi", ".nbc") and f.name.split(".", 1)[0] in stems:
                    f.unlink(missing_ok=True)
                    removed.append(f)
            if folder in primary or stamp.is_file():
                _stamp(folder, current)
        except OSError:
            continue
    return removed


clear_stale(kernel_sources())
