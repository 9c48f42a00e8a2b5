"""Output paths checked before any work: a command refuses a path it could not write at
the end (a directory given for a file, a file for a directory, a read-only place, a name
of the wrong kind), naming the option, before it computes or overwrites anything.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from .errors import InputError


def _writable_dir(path: Path, param: str, what: str) -> None:
    """The nearest existing ancestor of ``path`` (itself included) is a writable directory."""
    here = path
    while not here.exists():
        if here.parent == here:
            break
        here = here.parent
    if not here.is_dir():
        raise InputError(f"cannot create {what} {str(path)!r}: {str(here)!r} is a file, not a directory", param=param)
    if not os.access(here, os.W_OK | os.X_OK):
        why = "on a read-only file system" if _read_only_fs(here) else "permission denied"
        raise InputError(f"cannot write {what} {str(path)!r}: {str(here)!r} is not writable ({why})", param=param)


def _read_only_fs(path: Path) -> bool:
    try:
        return bool(os.statvfs(path).f_flag & os.ST_RDONLY)
    except (OSError, AttributeError):  # pragma: no cover - no statvfs
        return False


def check_output_file(path: str | Path | None, param: str, suffixes: Sequence[str] = ()) -> None:
    """Refuse an output file that could not be written: a directory, a read-only place,
    or (given ``suffixes``, e.g. ``(".parquet", ".csv")``) a name of another kind.

    Examples
    --------
    >>> check_output_file("h.txt", "history", (".parquet", ".csv"))
    Traceback (most recent call last):
    ...
    rfbi_cli.errors.InputError: history: expected a .parquet or .csv file name, got 'h.txt'
    """
    if path is None:
        return
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        kinds = " or ".join(suffixes)
        raise InputError(f"expected a {kinds} file name, got {path.name!r}", param=param)
    if path.is_dir():
        raise InputError(f"expected a file name, got the directory {str(path)!r}", param=param)
    if path.exists() and not os.access(path, os.W_OK) and not os.access(path.parent, os.W_OK):
        raise InputError(f"cannot replace {str(path)!r} (permission denied)", param=param)
    _writable_dir(path.parent if str(path.parent) else Path("."), param, "the file")


def check_output_dir(path: str | Path, param: str) -> None:
    """Refuse a results directory that could not be written: an existing file, a read-only
    directory (or one inside a read-only place)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"expected a directory, got the file {str(path)!r}", param=param)
    _writable_dir(path, param, "the directory")


def check_input_dirs(paths: Sequence[str | Path], param: str) -> None:
    """No path is a file (the results directories a command reads; a missing one is
    the reader's to report)."""
    for p in paths:
        p = Path(p)
        if p.exists() and not p.is_dir():
            raise InputError(f"expected a results directory, got the file {str(p)!r}", param=param)
