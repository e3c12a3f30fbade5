"""PDF of a matplotlib figure, one page of the figure's size (the drawing sheet of ``review/``)."""

from __future__ import annotations

import io
from typing import Mapping


def pdf_bytes(figure, metadata: Mapping[str, str] | None = None) -> bytes:
    """One page of ``figure``'s size; text stays text (Type 3 fonts, matplotlib's default for PDF)."""
    import matplotlib

    buf = io.BytesIO()
    with matplotlib.rc_context({"pdf.fonttype": 3}):
        figure.savefig(buf, format="pdf", metadata=dict(metadata or {}))
    return buf.getvalue()


def pdf_pages_bytes(figures, metadata: Mapping[str, str] | None = None) -> bytes:
    """One PDF of several pages, each of its figure's size (the workshop's parts.pdf); text stays text."""
    import matplotlib
    from matplotlib.backends.backend_pdf import PdfPages

    buf = io.BytesIO()
    with matplotlib.rc_context({"pdf.fonttype": 3}), PdfPages(buf, metadata=dict(metadata or {})) as pages:
        for figure in figures:
            pages.savefig(figure)
    return buf.getvalue()
