"""Where the page may write and what it may download: only inside the output folder the user named.

Save writes ``OUT/<name>.toml``, Build writes the build folder ``OUT/<name>/``; ``<name>`` is a
design name (letters, digits, ``-``, ``_``, ``.``, not starting with ``.``: :class:`Design` refuses
anything else, ``../..`` included, with the CLI's message), and the resolved path must lie in
``OUT`` (so neither a name nor a link leads out of it). The downloads of a build folder
(``opener.step``, the STL files as one zip, the review's files) are read from ``OUT/<name>/`` under
the same checks; the zip is made in memory. Files are written through opener_cad/exporters/
(atomically; an existing one only when replacing was asked for, as ``--force``).
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

from ..design import Design
from ..errors import OutputError, ParameterError


def checked_name(name) -> str:
    """``name`` if it is a design name (:class:`Design`'s rule); the CLI's error for ``--name`` otherwise."""
    if not isinstance(name, str):
        raise ParameterError("name", name, "expected a design name as text")
    return Design(name=name).name


def inside(out_dir: Path, *parts: str) -> Path:
    """``out_dir / parts``, refused unless it resolves to a path inside ``out_dir``."""
    root = Path(out_dir).resolve()
    target = Path(out_dir).joinpath(*parts)
    resolved = target.resolve()
    if resolved == root or root not in resolved.parents:
        raise OutputError(str(target), f"outside the output folder {out_dir}")
    return target


def design_file_target(out_dir: Path, name: str) -> Path:
    """Where Save writes the design ``name``: ``OUT/<name>.toml``."""
    return inside(out_dir, checked_name(name) + ".toml")


def save_design(design: Design, out_dir: Path, force: bool = False) -> Path:
    """Write ``design`` as a design file (:meth:`Design.to_toml`, as ``build`` writes design.toml) into
    ``out_dir``; an existing file only with ``force``."""
    from ..exporters.atomic import write_output_file

    target = design_file_target(out_dir, design.name)
    write_output_file(target, design.to_toml(), force=force)
    return target


def build_folder_target(out_dir: Path, name: str, force: bool) -> Path:
    """Where Build writes the build folder of ``name``: ``OUT/<name>/``, refused before any work when it
    exists (unless ``force``) or cannot be written."""
    from ..exporters.atomic import check_writable_target

    target = inside(out_dir, checked_name(name))
    check_writable_target(target, force)
    return target


#: The files of a build folder the page offers: {URL name: (path in the folder, content type)}.
DOWNLOADS = {"opener.step": ("opener.step", "application/step"),
             "report.json": ("report.json", "application/json"),
             "report.md": ("report.md", "text/markdown; charset=utf-8")}
STL_ZIP = "stl.zip"


def download(out_dir: Path, name: str, file: str) -> tuple[bytes, str, str]:
    """(bytes, content type, file name) of a download of the build folder ``OUT/<name>/``: one of
    :data:`DOWNLOADS`, :data:`STL_ZIP` (every STL of the folder, zipped here) or ``review/<file>``, a file
    of its review (whose page links to ``../report.json`` and ``../opener.step``, which resolve here)."""
    folder = inside(out_dir, checked_name(name))
    if not (folder / "report.json").is_file():
        raise OutputError(str(folder), "not a build folder written by this server (no report.json)")
    if file == STL_ZIP:
        return stl_zip(folder), "application/zip", f"{name}-stl.zip"
    if file in DOWNLOADS:
        path, kind = DOWNLOADS[file]
        return (folder / path).read_bytes(), kind, path
    if not file.startswith("review/"):
        raise OutputError(str(folder / file), f"not a download of a build folder (they are {', '.join(DOWNLOADS)}, "
                                              f"{STL_ZIP} and review/...)")
    review = inside(folder, *file.split("/"))
    if not review.is_file():
        raise OutputError(str(review), "no such file in the build folder's review")
    return review.read_bytes(), _content_type(review.name), review.name


def stl_zip(folder: Path) -> bytes:
    """Every ``*.stl`` of a build folder in one zip archive (in memory)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        for path in sorted(Path(folder).glob("*.stl")):
            archive.write(path, arcname=path.name)
    return buf.getvalue()


def _content_type(name: str) -> str:
    import mimetypes

    return {".glb": "model/gltf-binary", ".json": "application/json"}.get(
        Path(name).suffix, mimetypes.guess_type(name)[0] or "application/octet-stream")
