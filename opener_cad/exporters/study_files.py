"""The files a study's simulation writes beside its run table: the table's lock, the runs' logs and
the Slurm job scripts.

The run table itself is replaced through :func:`~.atomic.write_text_atomic`; this module adds what
that cannot do: an advisory lock held while the table is read and rewritten (:func:`held_lock`),
a log file a child process writes into while it runs (:func:`open_log`), and executable scripts
(:func:`write_scripts`).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path
from typing import IO, Iterator, Mapping, Sequence

from ..errors import OutputError
from .atomic import write_text_atomic


@contextlib.contextmanager
def held_lock(path: Path) -> Iterator[None]:
    """Hold an exclusive advisory lock on ``path`` (the file is made when missing, left empty)."""
    try:
        fh = open(path, "a+")
    except OSError as exc:
        raise OutputError(str(path), exc.strerror or str(exc)) from None
    with fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def open_log(path: Path, first_line: str) -> IO[str]:
    """``path`` opened afresh for a child process's output (its folder made if needed), with
    ``first_line`` written and flushed; the caller closes it."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fh = open(path, "w", encoding="utf-8")
        fh.write(first_line.rstrip("\n") + "\n")
        fh.flush()
    except OSError as exc:
        raise OutputError(str(path), exc.strerror or str(exc)) from None
    return fh


def write_scripts(folder: Path, scripts: Mapping[str, str], folders: Sequence[Path] = ()) -> list[Path]:
    """Each ``{name: text}`` written atomically into ``folder`` as an executable script (mode 755);
    ``folders`` are made too (a scheduler writes its logs there but does not make them)."""
    folder = Path(folder)
    paths = []
    try:
        for f in (folder, *folders):
            Path(f).mkdir(parents=True, exist_ok=True)
        for name, text in scripts.items():
            write_text_atomic(folder / name, text)
            os.chmod(folder / name, 0o755)
            paths.append(folder / name)
    except OSError as exc:
        raise OutputError(str(folder), exc.strerror or str(exc)) from None
    return paths
