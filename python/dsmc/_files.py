"""Files written whole or not at all: each is written to a temporary name beside its final one
and renamed into place (``os.replace``, atomic on one file system), so that Ctrl-C or a full disk
in the middle of a write leaves the previous file, or none, never a truncated one."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

__all__ = ["write_atomically"]


def write_atomically(path: str | Path, write: Callable[[Path], object]) -> Path:
    """Calls ``write(temporary)`` to write the file, then renames it to ``path`` (its directory
    created if missing); on any exception, Ctrl-C included, removes the temporary file and
    re-raises. Returns ``path`` as a Path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        write(temporary)
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    return path
