"""What the page and the API send: design values as text with units, read exactly as the CLI reads them.

A design from the page is :func:`opener_cad.design.design_from_mapping` of the values over the
server's base design (the design file, the command line's design options), so a bad value gets the
CLI's error, turned into the CLI's one line by :func:`error_line`. The design is then kept to the
precision of a design file (:func:`canonical`): what the page shows is what Save writes and what
``opener-cad build`` of that file rebuilds.
"""

from __future__ import annotations

import dataclasses
import tomllib
from typing import Any, Mapping

from ..design import Design, design_from_mapping
from ..errors import ParameterError

#: Where a value typed into the page came from, in error messages (the CLI says "command line").
PAGE_SOURCE = "page"


def error_line(exc: Exception) -> str:
    """The CLI's one line for an error (``opener-cad: error: ...``, as opener_cad/cli/common.py prints it)."""
    return f"opener-cad: error: {exc}"


def page_design(values: Any, base: Design, name: Any = None) -> Design:
    """The design of ``values`` ({parameter key: "value unit"} or a number in the listed unit) over ``base``;
    ``name`` (None: the base's). A :class:`~opener_cad.errors.ParameterError` names the offender."""
    if not isinstance(values, Mapping):
        raise ParameterError("values", type(values).__name__, "expected an object of parameter keys and values "
                                                              "such as {\"disk_diameter\": \"344 mm\"}")
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise ParameterError(str(key), value, "expected a value such as \"4 mm\" (text with its unit)")
    if name is not None and not isinstance(name, str):
        raise ParameterError("name", name, "expected a design name as text")
    return canonical(design_from_mapping(dict(values), base=base, source=PAGE_SOURCE,
                                         name=None if name in (None, "") else name))


def canonical(design: Design) -> Design:
    """``design`` as its design file holds it (:meth:`Design.to_toml`'s six significant digits)."""
    data = tomllib.loads(design.to_toml())
    name = data.pop("name")
    kept = design_from_mapping(data, base=Design(), source=PAGE_SOURCE, name=name)
    return design if kept == design else dataclasses.replace(design, **kept.values())


def value_texts(design: Design) -> dict[str, str]:
    """Every value of ``design`` as the text the page's fields show ("344 mm"), as a design file writes it."""
    data = tomllib.loads(design.to_toml())
    data.pop("name")
    return data
