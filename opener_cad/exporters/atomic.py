"""Writing files and folders so that a crash or an error leaves nothing half-written.

The one temporary-file-and-rename sequence of the program (:func:`atomic_path`):
every file is written under a temporary name in its own folder and renamed into
place when complete. :func:`staged_folder` does the same for a whole folder
(:func:`write_folder`: a folder of files given in memory), and
:func:`check_writable_target` refuses a target before any expensive work.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator, Mapping

from ..errors import OutputError, OutputExistsError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def publish_mode(path: Path, directory: bool = False) -> None:
    """Give a temporary file or folder the mode an ordinary one would have (mkstemp makes them private)."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


@contextlib.contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """A temporary path beside ``path`` for a writer to fill; renamed to ``path`` when the block succeeds.

    For writers that want a file name (OCCT's STEP writer); on any error the
    temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        publish_mode(Path(tmp))
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def write_text_atomic(path: Path, text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))


def check_output_file(path: Path, force: bool = False) -> None:
    """Refuse an output file before any expensive work: it exists (unless ``force``), it is a folder, or
    the nearest existing folder above it cannot be written."""
    path = Path(path)
    if path.exists() and not force:
        raise OutputExistsError(str(path))
    if path.is_dir():
        raise OutputError(str(path), "it is a folder, not a file")
    _check_parent_writable(path)


def _check_parent_writable(path: Path) -> None:
    """Refuse ``path`` when the nearest existing folder above it is not a folder or cannot be written."""
    probe = path.parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise OutputError(str(path), f"{probe} is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(str(path), f"no permission to write in {probe}")


def write_output_file(path: Path, text: str, force: bool = False) -> None:
    """One output file a person asked for (``--out FILE``): refused as :func:`check_output_file` says;
    its folder is made if needed. Errors are :class:`OutputError`."""
    path = Path(path)
    check_output_file(path, force)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, text)
    except OSError as exc:
        raise OutputError(str(path), exc.strerror or str(exc)) from None


def write_into_folder(folder: Path, files: Mapping[str, str | bytes]) -> None:
    """Write each ``{name: text or bytes}`` into ``folder`` (made if needed), each file atomically.

    The names are plain file names (no folder, no leading dot)."""
    folder = Path(folder)
    for name in files:
        if Path(name).name != name or name.startswith("."):
            raise ValueError(f"not a plain file name: {name!r}")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for name, data in files.items():
            write_bytes_atomic(folder / name, data.encode("utf-8") if isinstance(data, str) else data)
    except OSError as exc:
        raise OutputError(str(folder), exc.strerror or str(exc)) from None


def write_folder(out_dir: Path, files: Mapping[str, str | bytes], force: bool = False) -> Path:
    """A whole folder of ``files`` (:func:`write_into_folder`) published by :func:`staged_folder`:
    nothing appears at ``out_dir`` unless every file was written; an existing one is replaced only
    when ``force``."""
    with staged_folder(Path(out_dir), force=force) as stage:
        write_into_folder(stage, files)
    return Path(out_dir)


def check_writable_target(out_dir: Path, force: bool) -> None:
    """Refuse an existing ``out_dir`` unless ``force``; refuse a parent that cannot be written."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not force:
        raise OutputExistsError(str(out_dir))
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputError(str(out_dir), "it is a file, not a folder")
    _check_parent_writable(out_dir)


def remove_folder(path: Path) -> None:
    """Remove a folder this program staged and abandoned (a killed run's ``.<name>.*.partial``)."""
    shutil.rmtree(path, ignore_errors=True)


@contextlib.contextmanager
def staged_folder(out_dir: Path, force: bool = False, tag: str | None = None) -> Iterator[Path]:
    """A temporary folder beside ``out_dir`` that replaces it only when the block succeeds.

    On any error the temporary folder is removed and ``out_dir`` (if it existed)
    is left as it was. ``tag`` goes into the temporary folder's name,
    ``.<name>.<tag>.<random>.partial`` (``dem run`` puts its process id there, to find the
    folders of killed runs).
    """
    out_dir = Path(out_dir)
    check_writable_target(out_dir, force)
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        prefix = f".{out_dir.name}.{tag}." if tag else f".{out_dir.name}."
        stage = Path(tempfile.mkdtemp(prefix=prefix, suffix=".partial", dir=out_dir.parent))
        publish_mode(stage, directory=True)
    except OSError as exc:
        raise OutputError(str(out_dir), exc.strerror or str(exc)) from None
    try:
        yield stage
        old = None
        if out_dir.exists():
            if not force:  # appeared while we worked
                raise OutputExistsError(str(out_dir))
            old = out_dir.with_name(f".{out_dir.name}.old-{os.getpid()}")
            os.replace(out_dir, old)
        os.replace(stage, out_dir)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
