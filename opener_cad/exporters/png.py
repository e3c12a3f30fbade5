"""PNG of matplotlib figures: as bytes (for pages that embed them) and as a file."""

from __future__ import annotations

import io
from pathlib import Path

from .atomic import write_bytes_atomic


def png_bytes(figure, dpi: float | None = None) -> bytes:
    """The PNG of a matplotlib figure (at ``dpi``, default the figure's own)."""
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def write_png(path: Path, figure) -> None:
    write_bytes_atomic(Path(path), png_bytes(figure))
