"""Tables as CSV and JSON text, and folders of tables and figures written all or nothing.

The map's grid is large (a 200 x 200 map with three boundaries has 120 000 rows), so its columns
are formatted in one pass of C-level ``%`` formatting (:func:`float_columns_csv`,
:func:`json_array`), not value by value.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from .atomic import staged_folder, write_text_atomic
from .png import write_png


def csv_text(header, rows) -> str:
    """A small CSV table of mixed values; floats with 10 significant digits, NaN as an empty cell."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for row in rows:
        w.writerow(["" if isinstance(v, float) and not math.isfinite(v) else
                    (f"{v:.10g}" if isinstance(v, float) else v) for v in (_plain(x) for x in row)])
    return buf.getvalue()


def _plain(v):
    return v.item() if hasattr(v, "item") else v


def _formatted(values: np.ndarray, formats: list[str], sep: str, row_start: str, row_end: str) -> str:
    """Rows of ``values`` (n, k) as text, column j with printf format ``formats[j]``, in one ``%``."""
    row = row_start + sep.join(formats) + row_end
    return (row * values.shape[0]) % tuple(values.reshape(-1).tolist())


def float_columns_csv(header, columns, digits: int = 9) -> str:
    """A CSV table of equal-length columns: integer columns as integers, float columns with ``digits``
    significant digits (NaN and infinities as empty cells), text columns (dtype object, e.g. the few
    values of a grid's axis formatted once by :func:`formatted_values`) as they are."""
    cols = [np.asarray(c).reshape(-1) for c in columns]
    formats = ["%s" if c.dtype == object else "%d" if np.issubdtype(c.dtype, np.integer) or c.dtype == bool
               else f"%.{digits}g" for c in cols]
    dtype = object if any(c.dtype == object for c in cols) else float
    table = np.empty((len(cols[0]), len(cols)), dtype=dtype)
    for j, c in enumerate(cols):
        table[:, j] = c if c.dtype == object else c.astype(float)
    text = _formatted(table, formats, ",", "", "\n")
    for bad in ("-inf", "inf", "nan"):
        text = text.replace(bad, "")
    return ",".join(header) + "\n" + text


def formatted_values(values, digits: int = 9) -> np.ndarray:
    """``values`` as text with ``digits`` significant digits, an object array of their shape."""
    a = np.asarray(values, dtype=float)
    return np.array([f"%.{digits}g" % v for v in a.reshape(-1)], dtype=object).reshape(a.shape)


def json_array(values, digits: int = 9) -> str:
    """A numeric array of any shape as JSON (nested lists); NaN and infinities as null."""
    a = np.asarray(values)
    integer = np.issubdtype(a.dtype, np.integer) or a.dtype == bool
    if a.ndim == 0:
        return json.dumps(_plain(a)) if integer or np.isfinite(a) else "null"
    if a.ndim == 1:
        if a.size == 0:
            return "[]"
        text = _formatted(a.astype(float)[None, :], ["%d" if integer else f"%.{digits}g"] * a.size, ",", "[", "]")
        for bad in ("-inf", "inf", "nan"):
            text = text.replace(bad, "null")
        return text
    return "[" + ",".join(json_array(sub, digits) for sub in a) + "]"


def json_text(data: dict, raw: dict[str, str] | None = None) -> str:
    """JSON of the mapping ``data`` (numpy scalars as plain numbers), then the members ``raw`` whose values
    are JSON text already (made by :func:`json_array`)."""
    text = json.dumps(data, indent=1, allow_nan=False, default=_plain)
    if raw:
        members = ",\n".join(f" {json.dumps(k)}: {v}" for k, v in raw.items())
        text = (text[:-2] + ",\n" if data else "{\n") + members + "\n}"
    return text + "\n"


#: zlib level of the map's PNG files: 1 draws them faster than matplotlib's default 6, the files ~25 % larger.
PNG_COMPRESS_LEVEL = 1


def write_folder(out_dir: Path, texts: dict, figures, force: bool = False) -> list[str]:
    """A folder of text files ({name: str}) and PNG figures (``(stem, matplotlib Figure)`` pairs, each saved
    before the next is taken), all or nothing; the names of the files, figures first."""
    names = []
    with staged_folder(Path(out_dir), force=force) as stage:
        for stem, fig in figures:
            write_png(stage / f"{stem}.png", fig, compress_level=PNG_COMPRESS_LEVEL)
            names.append(f"{stem}.png")
        for name, text in texts.items():
            write_text_atomic(stage / name, text)
            names.append(name)
    return names
