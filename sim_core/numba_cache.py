"""Keep numba's on-disk cache honest across modules.

numba's ``cache=True`` keys a cached kernel on its *own* source file only: if a kernel calls a jitted function
from another module (e.g. ``sim_core.properties.thermo``) and that module changes, the stale machine code (with the old
callee inlined) is loaded silently. ``guard`` stores a hash of the callee modules' sources next to the cache and
flushes the caller's cache entries when the hash changes.
"""
from __future__ import annotations

import hashlib
import inspect
from pathlib import Path


def _sources_hash(modules) -> str:
    h = hashlib.sha256()
    for m in modules:
        try:
            h.update(Path(inspect.getfile(m)).read_bytes())
        except (OSError, TypeError):
            h.update(getattr(m, "__name__", repr(m)).encode())
    return h.hexdigest()


def guard(tag: str, dispatchers, modules) -> None:
    """Flush the disk cache of ``dispatchers`` when the sources of ``modules`` differ from the last run."""
    digest = _sources_hash(modules)
    for d in dispatchers:
        cache = getattr(d, "_cache", None)
        path = getattr(cache, "cache_path", None)
        if path is None:
            continue
        stamp = Path(path) / f"{tag}.{d.__name__}.deps-sha256"
        try:
            if stamp.is_file() and stamp.read_text() == digest:
                continue
            cache.flush()
            stamp.parent.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:      # read-only location: numba falls back to compiling; nothing to keep in step
            pass
