"""Soil files (``soils/*.toml``, format 1): the one loader, shared by the analytic force model and the DEM.

A soil file holds named sections of constants, each written as
``key = { value = "<number> <unit>", source = "...", judgement = true|false, calibrated = true|false }``::

    format = 1
    name = "saline-alkali"          # optional; default: the file's stem
    description = "..."
    [mechanics]                     # read by `opener-cad forces` (opener_cad/forces)
    cohesion = { value = "15 kPa", source = "...", judgement = true }
    [dem]                           # read by `opener-cad dem run` (opener_cad/dem/soilmodel.py)
    contact_model = "..."           # a line of text, declared as such (kind TEXT) by its reader
    [dem.calibration]               # a free-form sub-table, declared as such by its reader

Each reader passes the schema of the sections it reads (``load_soil(path, sections={"mechanics":
MECHANICS_KEYS})``): whether a file is valid for a reader depends only on the file and that
reader's schema. In a requested section every constant's unit is checked (the kinds of
:data:`opener_cad.units.KINDS`, through the one parser), an unknown key is refused with "did you
mean", and a missing required key is refused; sections nobody requested are kept as read, for
their own readers. The file is hashed (sha256) for provenance. Errors are :class:`SoilFileError`
with the file, the line and the reason (the CLI turns them into one line and exit code 2).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

from .errors import InputFileError, did_you_mean
from .tomlfile import shipped_folder
from .units import KINDS, QuantityError, to_internal

FORMAT_VERSION = 1
TOP_KEYS = ("format", "name", "description")
ENTRY_KEYS = ("value", "source", "judgement", "calibrated", "note")
#: The kind of a :class:`SoilKey` that is a free-form sub-table (``[dem.calibration]``), kept as read.
TABLE = "table"
#: The kind of a :class:`SoilKey` that is a line of text (``contact_model = "..."``), kept as read.
TEXT = "text"


class SoilFileError(InputFileError):
    """A soil file cannot be read or is malformed (unknown key, wrong unit, missing value, ...)."""


@dataclass(frozen=True)
class SoilKey:
    """A key a reader reads from its section: a constant of a kind of quantity, or a free-form sub-table."""

    name: str
    kind: str  # a key of opener_cad.units.KINDS ('pressure', 'density', 'angle', 'ratio', ...), or TABLE
    required: bool
    meaning: str

    @property
    def unit(self) -> str:
        return "" if self.kind in (TABLE, TEXT) else KINDS[self.kind].unit


@dataclass(frozen=True)
class SoilConstant:
    key: str
    text: str  # the value as written, "15 kPa"
    magnitude: float  # in the kind's internal unit (Pa, kg/m^3, deg, a plain number, ...)
    unit: str
    source: str
    judgement: bool
    calibrated: bool
    line: int | None

    def to_dict(self) -> dict:
        return {"value": self.magnitude, "unit": self.unit, "as_written": self.text, "source": self.source,
                "judgement": self.judgement, "calibrated": self.calibrated}


@dataclass(frozen=True)
class Soil:
    name: str
    description: str
    path: str
    sha256: str
    sections: Mapping[str, Mapping[str, SoilConstant]]  # the requested sections, checked
    tables: Mapping[str, Mapping[str, object]] = field(default_factory=dict)  # 'dem.calibration' -> as read
    texts: Mapping[str, str] = field(default_factory=dict)  # 'dem.contact_model' -> the text
    text_lines: Mapping[str, int | None] = field(default_factory=dict)  # 'dem.contact_model' -> its line
    other: Mapping[str, Mapping[str, object]] = field(default_factory=dict)  # sections not requested, as read

    def section(self, name: str) -> Mapping[str, SoilConstant]:
        return self.sections.get(name, {})

    def value(self, section: str, key: str) -> float:
        return self.sections[section][key].magnitude

    def text(self, section: str, key: str) -> str:
        return self.texts[f"{section}.{key}"]

    def line(self, section: str, key: str) -> int | None:
        """The line of a constant or a text of a requested section."""
        c = self.sections.get(section, {}).get(key)
        return c.line if c is not None else self.text_lines.get(f"{section}.{key}")

    def provenance(self) -> dict:
        return {"name": self.name, "path": self.path, "sha256": self.sha256}


#: The folder of the soils shipped with opener-cad (soils/ at the top of the repository).
SOIL_DIR = shipped_folder("soils", "soils")
DEFAULT_SOIL = "default"


def resolve_soil_path(name_or_path: str | Path | None) -> Path:
    """A path as given, or a shipped soil by name (soils/<name>.toml); None: the default soil."""
    if name_or_path is None:
        return SOIL_DIR / f"{DEFAULT_SOIL}.toml"
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists() or "/" in str(name_or_path):
        return p
    shipped = SOIL_DIR / f"{name_or_path}.toml"
    if shipped.is_file():
        return shipped
    known = sorted(q.stem for q in SOIL_DIR.glob("*.toml"))
    raise SoilFileError(str(name_or_path), f"no such soil file or shipped soil{did_you_mean(str(p), known)}; "
                        f"shipped: {', '.join(known)}")


def load_soil(name_or_path: str | Path | None = None,
              sections: Mapping[str, Sequence[SoilKey]] | None = None) -> Soil:
    """Read a soil file (a path, or the name of a shipped soil; None: soils/default.toml) and check the
    ``sections`` asked for against their keys (module docstring)."""
    from .tomlfile import TomlLines, read_toml

    path = resolve_soil_path(name_or_path)
    shown = str(path)
    text, data = read_toml(path, "soil file", lambda reason, line: SoilFileError(shown, reason, line))
    lines = TomlLines(text)

    def err(reason: str, section: str = "", key: str | None = None) -> SoilFileError:
        return SoilFileError(shown, reason, lines.line((section,) if section else (), key))

    for k, v in data.items():
        if not isinstance(v, dict) and k not in TOP_KEYS:
            raise err(f"unknown top-level key '{k}'{did_you_mean(k, TOP_KEYS)}", "", k)
    if data.get("format") != FORMAT_VERSION:
        raise err(f"format = {data.get('format')!r}: this program reads format = {FORMAT_VERSION}", "", "format")
    for k in ("name", "description"):
        if k in data and not isinstance(data[k], str):
            raise err(f"{k}: expected text in quotes", "", k)
    schema = {sec: {k.name: k for k in keys} for sec, keys in (sections or {}).items()}
    checked: dict[str, dict[str, SoilConstant]] = {}
    tables: dict[str, Mapping[str, object]] = {}
    texts: dict[str, str] = {}
    text_lines: dict[str, int | None] = {}
    for sec, declared in schema.items():
        table = data.get(sec)
        if not isinstance(table, dict):
            needed = ", ".join(k.name for k in declared.values() if k.required)
            raise err(f"no [{sec}] section: it needs {needed}")
        checked[sec] = {}
        for key, entry in table.items():
            spec = declared.get(key)
            if spec is None:
                raise err(f"[{sec}] unknown key '{key}'{did_you_mean(key, declared)}; known: "
                          f"{', '.join(declared)}", sec, key)
            if spec.kind == TABLE:
                if not isinstance(entry, dict):
                    raise err(f"[{sec}] {key}: expected a table [{sec}.{key}]", sec, key)
                tables[f"{sec}.{key}"] = entry
                continue
            if spec.kind == TEXT:
                if not isinstance(entry, str) or not entry.strip():
                    raise err(f"[{sec}] {key}: expected text in quotes ({spec.meaning})", sec, key)
                texts[f"{sec}.{key}"] = entry.strip()
                text_lines[f"{sec}.{key}"] = lines.line((sec,), key)
                continue
            checked[sec][key] = _constant(sec, key, entry, spec, lambda reason: err(reason, sec, key),
                                          lines.line((sec,), key))
        missing = [k for k in declared.values() if k.required and k.name not in table]
        if missing:
            k = missing[0]
            raise err(f"[{sec}] missing required key '{k.name}' ({k.meaning}, {_kind_words(k)})", sec)
    other = {sec: table for sec, table in data.items() if isinstance(table, dict) and sec not in schema}
    return Soil(name=str(data.get("name") or path.stem), description=str(data.get("description", "")),
                path=shown, sha256=hashlib.sha256(text.encode("utf-8")).hexdigest(), sections=checked,
                tables=tables, texts=texts, text_lines=text_lines, other=other)


def _kind_words(spec: SoilKey) -> str:
    if spec.kind in (TABLE, TEXT):
        return f"a {spec.kind}"
    return KINDS[spec.kind].example


def _constant(section: str, key: str, entry, spec: SoilKey, err, line: int | None) -> SoilConstant:
    where = f"[{section}] {key}"
    if not isinstance(entry, dict):
        raise err(f"{where}: expected {{ value = \"<number> <unit>\", source = \"...\" }}")
    unknown = [k for k in entry if k not in ENTRY_KEYS]
    if unknown:
        raise err(f"{where}: unknown field '{unknown[0]}'{did_you_mean(unknown[0], ENTRY_KEYS)}")
    raw = entry.get("value")
    if raw is None:
        raise err(f"{where}: no value (write value = \"<number> <unit>\")")
    if isinstance(raw, bool) or not isinstance(raw, (str, int, float)):
        raise err(f"{where}: value must be text such as \"15 kPa\" or a number")
    for flag in ("judgement", "calibrated"):
        if flag in entry and not isinstance(entry[flag], bool):
            raise err(f"{where}: {flag} must be true or false")
    source = entry.get("source", "")
    if not isinstance(source, str) or not source.strip():
        raise err(f"{where}: every constant needs a source (say 'judgement' and set judgement = true "
                  "where it is one)")
    text = str(raw).strip()
    try:
        magnitude = to_internal(raw, spec.kind, bare_number=False)
    except QuantityError as exc:
        raise err(f"{where} = \"{text}\": {exc.reason}") from None
    return SoilConstant(key=key, text=text, magnitude=magnitude, unit=spec.unit, source=source,
                        judgement=bool(entry.get("judgement", False)),
                        calibrated=bool(entry.get("calibrated", False)), line=line)
