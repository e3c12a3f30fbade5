"""Reading the TOML files a person writes (design files, levels files, rule decks), with one-line reasons."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Callable

_AT_LINE = re.compile(r"\s*\(at line (\d+), column \d+\)")


def read_toml(path: str | Path, what: str, error: Callable[[str, int | None], Exception]) -> tuple[str, dict]:
    """(text, data) of the TOML file at ``path``; else raises ``error(reason, line)``.

    ``what`` names the file in the reason ("design file", "rule deck"). A missing
    file: "no such <what>"; an unreadable one: "cannot read the <what> (...)"; bad
    TOML: "TOML syntax error: ..." with the line tomllib reports.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"cannot read the {what}: no such {what}", None) from None
    except (OSError, UnicodeDecodeError) as exc:
        detail = getattr(exc, "strerror", None) or exc
        raise error(f"cannot read the {what} ({exc.__class__.__name__}: {detail})", None) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _AT_LINE.search(msg)
        raise error(f"TOML syntax error: {_AT_LINE.sub('', msg)}",
                    int(m.group(1)) if m else None) from None
    return text, data


_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+)\s*=")
_PART = re.compile(r"\s*(\"[^\"]*\"|'[^']*'|[^.\s\"']+)\s*(?:\.|$)")


def table_name(header: str) -> tuple[str, ...]:
    """The dotted name of a table header as its parts: 'override."a.b"' -> ('override', 'a.b')."""
    return tuple(m.group(1).strip("\"'") for m in _PART.finditer(header) if m.group(1))


class TomlLines:
    """Where the table headers and keys of a TOML text stand (1-based lines), for error messages.

    tomllib gives no lines, so a light scan of the text finds them (one key per line, as people
    write these files). A table is named by the parts of its header (``('dem', 'calibration')``;
    ``()`` for the top level) and, for an array of tables (``[[rule]]``), its index.
    """

    def __init__(self, text: str):
        self.headers: dict[tuple, int] = {}  # (table, index) -> line
        self.keys: dict[tuple, int] = {}  # (table, index, key) -> line
        counts: dict[tuple, int] = {}
        table: tuple = ((), None)
        for n, line in enumerate(text.splitlines(), start=1):
            h = _HEADER.match(line)
            if h:
                name = table_name(h.group(2))
                index = None
                if h.group(1) == "[[":
                    index = counts[name] = counts.get(name, -1) + 1
                table = (name, index)
                self.headers.setdefault(table, n)
                continue
            k = _KEY.match(line)
            if k:
                self.keys.setdefault(table + (k.group(1).strip("\"'"),), n)

    def line(self, table: tuple = (), key: str | None = None, index: int | None = None) -> int | None:
        """The line of ``key`` in ``table`` (its header's line where the key is not found or not given)."""
        if key is not None and (table, index, key) in self.keys:
            return self.keys[(table, index, key)]
        return self.headers.get((table, index))


def shipped_folder(checkout: str, installed: str) -> Path:
    """A folder of the TOML files opener-cad ships (its ``default.toml`` the marker): ``checkout`` at the top
    of a source checkout (``rules``, ``soils``), else ``opener_cad/<installed>``, where setuptools installs
    it as package data (pyproject.toml, ``[tool.setuptools.package-dir]``)."""
    package = Path(__file__).resolve().parent  # opener_cad/
    folder = package.parent / checkout
    if (folder / "default.toml").is_file():
        return folder
    return package / installed
