"""PNG of matplotlib figures: as bytes (for pages that embed them) and as a file."""

from __future__ import annotations

import io
from pathlib import Path

from .atomic import write_bytes_atomic


def png_bytes(figure, dpi: float | None = None, compress_level: int = 6) -> bytes:
    """The PNG of a matplotlib figure (at ``dpi``, default the figure's own; ``compress_level`` 0-9 of
    zlib: lower is faster and larger)."""
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi, pil_kwargs={"compress_level": compress_level})
    return buf.getvalue()


def write_png(path: Path, figure, compress_level: int = 6) -> None:
    write_bytes_atomic(Path(path), png_bytes(figure, compress_level=compress_level))
